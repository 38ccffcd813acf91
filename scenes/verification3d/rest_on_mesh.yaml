# Written by scenes/make_verification3d.py; analytic answer in expected.yaml
name: rest_on_mesh
dimensions: 3
gravity: [0.0, 0.0, -9.81]
time: {dt: 2.0e-06, duration: 0.02}
output: {every: 0.0005}
materials:
  soil: {density: 2650.0, kn: 10000.0, ks: 2500.0, eta_n: 0.46643945291602973, eta_s: 0.1246611874632899,
    mu: 0.3}
  wall: {kn: 10000.0, ks: 2500.0, eta_n: 0.46643945291602973, eta_s: 0.1246611874632899,
    mu: 0.3}
particles:
- {x: 0.0, y: 0.0, z: 0.001, r: 0.001, material: soil}
walls:
- {kind: mesh, file: floor.stl, material: wall}
