# Written by scenes/make_verification3d.py; analytic answer in expected.yaml
name: rolling
dimensions: 3
gravity: [0.0, 0.0, -9.81]
time: {dt: 2.0e-06, duration: 0.03}
output: {every: 0.00075}
materials:
  soil: {density: 2650.0, kn: 10000.0, ks: 2500.0, eta_n: 0.3331710377971641, eta_s: 0.08904370533092136,
    mu: 0.3}
  wall: {kn: 10000.0, ks: 2500.0, eta_n: 0.3331710377971641, eta_s: 0.08904370533092136,
    mu: 0.3}
checks: {initial_overlap_tolerance: 0.05}
tangential: {arm: contact_point, slider_limits: spring}
particles:
- {x: 0.0, y: 0.0, z: 0.0009999891106115442, r: 0.001, material: soil, vx: 0.2}
walls:
- kind: plane
  point: [0.0, 0.0, 0.0]
  normal: [0.0, 0.0, 1.0]
  material: wall
