# The paper's fig09 cut (120 x 80 mm, Table 3's materials, the paper's blade at 35 mm and 0.4 m/s) with a
# root mat grown by CPlantBox instead of straight columns: spring_barley_CF12.xml, 28 days, plants 40 mm apart along the
# cut and 100 mm across it (README: Real roots)
name: paper_real_roots_spring_barley_28d
mass: {model: disk, thickness: 0.042}
gravity: [0.0, -9.81]
time: {dt: 1.0e-05}
materials:
  soil: {density: 2650, kn: 1200, ks: 300, eta_n: 1.3, eta_s: 0.65, mu: 0.75, kt: 800,
    cd: 0.125}
  root: {density: 2650, kn: 1300, ks: 350, eta_n: 1.35, eta_s: 0.7, mu: 0.75, kt: 12500,
    cd: 0.125}
  wall: {kn: 12000, ks: 3000, eta_n: 4.1, eta_s: 2.05, mu: 0.75}
block:
  packing: hex
  size: [0.12, 0.08]
  radius: 0.001
  material: soil
  container: {material: wall}
  fixed_base: true
  rows: 48
roots: {architecture: cplantbox, material: root, parameters: spring_barley_CF12.xml, age: 28, seed: 1,
  plants: {spacing: [0.04, 0.1], reach: 0.15}}
blade: {material: wall, thickness: 0.005, tip_angle: 11.3, depth: 0.035, speed: 0.4,
  start_gap: 0.003}
stages:
- {kind: consolidation, duration: 1.0, output_every: 0.01}
- {kind: form_links, tolerance: 0.02}
- {kind: settle, duration: 0.05, output_every: 0.01, snapshot_every: 0.025}
- {kind: cutting, output_every: 0.001, snapshot_every: 0.05}
