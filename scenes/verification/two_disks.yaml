# The contract's minimal scene: an element hits a fixed one; soil parameters of
# the paper's Table 3 (with a tension link), sphere mass, dt well inside the bound.
name: two_disks
mass: {model: sphere}
gravity: [0.0, 0.0]
time: {dt: 1.0e-6, duration: 2.0e-2}
output: {every: 1.0e-5}
materials:
  soil: {density: 2650, kn: 1200, ks: 300, eta_n: 1.30, eta_s: 0.65, mu: 0.75,
         kt: 800, eta_t: .inf, cd: 0.125}
  wall: {kn: 12000, ks: 3000, eta_n: 4.10, eta_s: 2.05, mu: 0.75}
particles:
  - {x: 0.0, y: 0.0, r: 1.0e-3, material: soil, vx: 0.1, vy: 0.0, omega: 0.0}
  - {x: 0.0025, y: 0.0, r: 1.0e-3, material: soil, fixed: true}
walls:
  - {from: [-0.01, -0.0011], to: [0.01, -0.0011], material: wall}
