# Written by scenes/make_verification3d.py; analytic answer in expected.yaml
name: two_disks
dimensions: 3
gravity: [0.0, 0.0, 0.0]
time: {dt: 1.0e-06, duration: 0.02}
output: {every: 1.0e-05}
materials:
  soil: {density: 2650, kn: 1200, ks: 300, eta_n: 1.3, eta_s: 0.65, mu: 0.75, kt: 800,
    eta_t: .inf, cd: 0.125}
  wall: {kn: 12000, ks: 3000, eta_n: 4.1, eta_s: 2.05, mu: 0.75}
particles:
- {x: 0.0, y: 0.0, z: 0.0, r: 0.001, material: soil, vx: 0.1}
- {x: 0.0025, y: 0.0, z: 0.0, r: 0.001, material: soil, fixed: true}
walls:
- kind: plane
  point: [0.0, 0.0, -0.0011]
  normal: [0.0, 0.0, 1.0]
  material: wall
