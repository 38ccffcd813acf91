# The fuller work-precision study (docs/pipeline.md): 9 steps over 2.4 decades of dt, 32 phase copies,
# timing as the median of 3 runs, the cut over 8 packings at 4 dt. 15 min on 2 cores (measured at 0b074e3).
#   snakemake --cores 2 --configfile config/work_precision.yaml
engines: [native, yade, liggghts]
scenes: [scenes/verification/normal_damped.yaml]
expected: scenes/verification/expected.yaml
studies:
  work_precision:
    fractions: [0.8, 0.4, 0.2, 0.1, 0.05, 0.025, 0.0125, 0.00625, 0.003125]
    replicas: 32
    repeats: 3
    scenes:
      - {file: scenes/verification/normal_damped.yaml, measures: [vy]}
      - {file: scenes/verification/oblique_sliding.yaml, measures: [vy, vx, omega]}
      - {file: scenes/verification/oblique_sticking.yaml, measures: [vy, vx, omega]}
      - {file: scenes/verification/rolling.yaml, measures: [dx, vx, omega]}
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
    cut: {scene: scenes/small/cut_no_tension_sphere.yaml, factors: [3, 2, 1, 0.5], reference_factor: 0.25,
          packings: 8}
