# Written by scenes/bench/make_bench.py
name: cut3d_63504
dimensions: 3
gravity: [0.0, 0.0, -9.81]
time: {dt: 1.0e-06, duration: 0.002}
output: {every: 0.0005}
materials:
  soil: {density: 2650, kn: 1200, ks: 300, eta_n: 0.01, eta_s: 0.005, mu: 0.75}
  wall: {kn: 1200, ks: 300, eta_n: 0.01, eta_s: 0.005, mu: 0.75}
tangential: {slider_limits: spring, arm: contact_point}
block:
  packing: fcc
  size: [0.12, 0.04, 0.08]
  radius: 0.001
  material: soil
walls:
- kind: plane
  point: [0.0, 0.0, 0.0]
  normal: [0.0, 0.0, 1.0]
  material: wall
- kind: plane
  point: [0.12, 0.0, 0.0]
  normal: [-1.0, 0.0, 0.0]
  material: wall
- kind: plane
  point: [0.0, 0.0, 0.0]
  normal: [0.0, 1.0, 0.0]
  material: wall
- kind: plane
  point: [0.0, 0.04, 0.0]
  normal: [0.0, -1.0, 0.0]
  material: wall
- kind: mesh
  file: blade_plane_strain.stl
  material: wall
  velocity: [0.8, 0.0, 0.0]
