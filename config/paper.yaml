# The paper-size scenes (120 x 80 mm, 2856 elements before roots): about a minute each on native.
engines: [native, yade, liggghts]
scenes:
  - scenes/paper/fig07_no_tension.yaml
  - scenes/paper/fig07_tension.yaml
  - scenes/paper/fig08_cd04.yaml
  - scenes/paper/fig08_cd08.yaml
  - scenes/paper/fig08_cd12.yaml
  - scenes/paper/fig08_cd16.yaml
  - scenes/paper/fig09_root12_v04.yaml
  - scenes/paper/fig12_simple_soil.yaml
  - scenes/paper/fig13_root12_v08.yaml
  - scenes/paper/fig14_root08.yaml
  - scenes/paper/fig14_root20.yaml
  - scenes/paper/rolling_root12_v04.yaml
  - scenes/paper/cut_no_tension.yaml
  - scenes/paper/cut_no_tension_sphere.yaml
  - scenes/paper/cut_bonded_yade.yaml
expected: scenes/verification/expected.yaml
studies:
  convergence: null
  stability: false
  extreme_cases: false
  bench: false
