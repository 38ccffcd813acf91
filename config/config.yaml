# Default: the verification scenes and the small scenes, on every engine that can express them.
engines: [native, yade, liggghts]
scenes:
  - scenes/verification/normal_damped.yaml
  - scenes/verification/oblique_sliding.yaml
  - scenes/verification/oblique_sticking.yaml
  - scenes/verification/rolling.yaml
  - scenes/verification/two_disks.yaml
  - scenes/small/cut_no_tension.yaml
  - scenes/small/cut_no_tension_sphere.yaml
  - scenes/small/cut_bonded_yade.yaml
  - scenes/small/fig07_no_tension.yaml
  - scenes/small/fig07_tension.yaml
  - scenes/small/fig08_cd04.yaml
  - scenes/small/fig08_cd16.yaml
  - scenes/small/fig09_root12_v04.yaml
  - scenes/small/fig12_simple_soil.yaml
  - scenes/small/fig13_root12_v08.yaml
  - scenes/small/fig14_root08.yaml
  - scenes/small/fig14_root20.yaml
  - scenes/small/rolling_root12_v04.yaml
  - scenes/small3d/slab_cut.yaml              # 3D: a glass-walled slab cut by a plane-strain blade
  - scenes/small3d/slab_cut_roots12.yaml      # 3D: the same with a grid of 4 mm roots
  - scenes/small3d/slab_cut_poured.yaml       # 3D: the same slab poured
  - scenes/small3d/narrow_cut.yaml            # 3D: a 10 mm blade in a block 30 mm wide
expected: scenes/verification/expected.yaml
studies:
  work_precision:       # error against stepping time (docs/pipeline.md); the fuller sweep: config/work_precision.yaml
    fractions: [0.8, 0.4, 0.2, 0.1, 0.05, 0.025]   # dt as fractions of each scene's stable bound
    replicas: 16          # phase copies per run: the error is their median
    repeats: 3            # runs per point for the timing (the median: every verification run is short)
    scenes:               # the first measure is the headline's
      - {file: scenes/verification/normal_damped.yaml, measures: [vy]}
      - {file: scenes/verification/oblique_sliding.yaml, measures: [vy, vx, omega]}
      - {file: scenes/verification/oblique_sticking.yaml, measures: [vy, vx, omega]}
      - {file: scenes/verification/rolling.yaml, measures: [dx, vx, omega]}
      # no analytic answer: native at 1/4 and 1/8 of the finest dt; stopped 1 ms into the contact
      # (by 20 ms the link has brought the pair to rest, and a resting state has no dt error left)
      - {file: scenes/verification/two_disks.yaml, measures: [vx, dx], reference: native, duration: 0.006}
    plateaus:             # why a measure stops falling with dt, and how large that is (a relative error): the
      # contact-point arm r - overlap/2 against the analytic answer's r; size: native's final state with
      # arm: contact_point less the same with arm: radius at 1/80 of the bound (one copy each), which is
      # what the verification scenes' contact-point arm alone changes
      oblique_sliding.omega: {cause: "contact-point arm r - overlap/2 against the analytic answer's r", size: 5.6e-4}
      oblique_sticking.omega: {cause: "contact-point arm r - overlap/2 against the analytic answer's r", size: 5.0e-4}
      oblique_sticking.vx: {cause: "contact-point arm r - overlap/2 against the analytic answer's r", size: 6.9e-4}
      rolling.vx: {cause: "contact-point arm: the final rolling state is set by momentum about the contact point", size: 2.2e-6}
      rolling.omega: {cause: "contact-point arm: the final rolling state is set by momentum about the contact point", size: 1.7e-6}
    cut: {scene: scenes/small/cut_no_tension_sphere.yaml, factors: [2, 1], reference_factor: 0.25, packings: 8}
  stability: true
  extreme_cases: true
  bench: true
