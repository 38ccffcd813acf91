# The paper-size cross-check scenes on every engine that can express them.
engines: [native, yade, liggghts]
scenes:
  - scenes/paper/cut_no_tension.yaml
  - scenes/paper/cut_no_tension_sphere.yaml
  - scenes/paper/cut_bonded_yade.yaml
expected: scenes/verification/expected.yaml
studies:
  work_precision: null
  stability: false
  extreme_cases: false
  bench: false
