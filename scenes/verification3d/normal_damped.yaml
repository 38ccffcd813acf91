# Written by scenes/make_verification3d.py; analytic answer in expected.yaml
name: normal_damped
dimensions: 3
gravity: [0.0, 0.0, 0.0]
time: {dt: 1.5107635413443771e-06, duration: 0.00048344433323020073}
output: {every: 1.2086108330755019e-05}
materials:
  soil: {density: 2650.0, kn: 1200.0, ks: 300.0, eta_n: 0.06924829980901669, eta_s: 0.0,
    mu: 0.3}
  wall: {kn: 1200.0, ks: 300.0, eta_n: 0.06924829980901669, eta_s: 0.0, mu: 0.3}
checks: {initial_overlap_tolerance: 0.05}
tangential: {arm: contact_point, slider_limits: spring}
particles:
- {x: 0.0, y: 0.0, z: 0.0010001, r: 0.001, material: soil, vz: -0.05}
walls:
- kind: plane
  point: [0.0, 0.0, 0.0]
  normal: [0.0, 0.0, 1.0]
  material: wall
