# The tests' configuration: a few seconds of work per engine.
engines: [native, yade, liggghts]
scenes:
  - scenes/verification/oblique_sliding.yaml
  - scenes/verification/two_disks.yaml
  - scenes/small/fig09_root12_v04.yaml
  - scenes/small/fig13_root12_v08.yaml
expected: scenes/verification/expected.yaml
studies:
  convergence:
    scenes: [scenes/verification/oblique_sliding.yaml]
    dt_factors: [1.0, 0.5]
    cut_scene: null
  stability: true
  extreme_cases: false
  bench: false
