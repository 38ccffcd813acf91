# The paper's Table 3 with sphere mass at the paper's dt = 1e-5 s: beyond the
# stable limit of the overdamped contacts. The engine must refuse it.
name: table3_sphere_dt1e-5
mass: {model: sphere}
gravity: [0.0, -9.81]
time: {dt: 1.0e-5, duration: 1.0e-2}
output: {every: 1.0e-3}
materials:
  soil: {density: 2650, kn: 1200, ks: 300, eta_n: 1.30, eta_s: 0.65, mu: 0.75, kt: 800, cd: 0.125}
  root: {density: 2650, kn: 1300, ks: 350, eta_n: 1.35, eta_s: 0.70, mu: 0.75, kt: 12500, cd: 0.125}
  wall: {kn: 12000, ks: 3000, eta_n: 4.10, eta_s: 2.05, mu: 0.75}
particles:
  - {x: 0.0, y: 1.0e-3, r: 1.0e-3, material: soil}
  - {x: 2.0e-3, y: 1.0e-3, r: 1.0e-3, material: root}
walls:
  - {from: [-0.01, 0.0], to: [0.01, 0.0], material: wall}
