# The tests' configuration: a few seconds of work per engine.
engines: [native, yade, liggghts]
scenes:
  - scenes/verification/oblique_sliding.yaml
  - scenes/verification/two_disks.yaml
  - scenes/small/fig09_root12_v04.yaml
  - scenes/small/fig13_root12_v08.yaml
expected: scenes/verification/expected.yaml
studies:
  work_precision:
    fractions: [0.8, 0.4, 0.2, 0.1, 0.05, 0.025]
    replicas: 4
    scenes:
      - {file: scenes/verification/oblique_sliding.yaml, measures: [vy, omega]}
    plateaus:             # size: arm contact_point less arm radius at 1/80 of the bound (config/config.yaml)
      oblique_sliding.omega: {cause: "contact-point arm r - overlap/2 against the analytic answer's r", size: 5.6e-4}
  stability: true
  extreme_cases: false
  bench: false
