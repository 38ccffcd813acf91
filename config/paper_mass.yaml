# The sensitivity set of the element mass (README "Element mass"): the paper's simple-soil and 12 mm
# root cuts per metre of depth (disk 1 m thick) and as spheres, beside the default 42 mm disk.
# The sphere scenes take dt: auto (5.3e-7 s): about 7 minutes each on one thread.
engines: [native]
scenes:
  - scenes/paper/fig12_simple_soil.yaml
  - scenes/paper/fig09_root12_v04.yaml
  - scenes/paper_mass/disk1m_fig12_simple_soil.yaml
  - scenes/paper_mass/disk1m_fig09_root12_v04.yaml
  - scenes/paper_mass/sphere_fig12_simple_soil.yaml
  - scenes/paper_mass/sphere_fig09_root12_v04.yaml
expected: scenes/verification/expected.yaml
studies:
  work_precision: null
  stability: false
  extreme_cases: false
  bench: false
