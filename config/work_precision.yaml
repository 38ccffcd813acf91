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
    plateaus:
      omega: "contact-point arm r - overlap/2 against the analytic answer's r"
      oblique_sticking.vx: "contact-point arm r - overlap/2 against the analytic answer's r"
      rolling.vx: "contact-point arm: the final rolling state is set by momentum about the contact point at any dt"
    cut: {scene: scenes/small/cut_no_tension_sphere.yaml, factors: [3, 2, 1, 0.5], reference_factor: 0.25,
          packings: 8}
