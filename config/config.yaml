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
expected: scenes/verification/expected.yaml
studies:
  convergence:
    scenes: [scenes/verification/oblique_sliding.yaml, scenes/verification/normal_damped.yaml]
    dt_factors: [1.0, 0.5, 0.25, 0.125]
    cut_scene: scenes/small/cut_no_tension.yaml   # force-curve error against a fine-dt native reference
    cut_dt_factors: [1.0, 0.5]
    cut_reference_factor: 0.25
  stability: true
  extreme_cases: true
  bench: true
