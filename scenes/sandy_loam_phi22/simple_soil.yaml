# Written by scenes/make_scenes.py (sandy_loam_phi22); edit that script, not this file.
# Mass: disk 0.042 m thick (Table 3's element mass, 3.5e-4 kg at r = 1 mm; see make_scenes.py).
name: sandy_loam_phi22_simple_soil
mass: {model: disk, thickness: 0.042}
gravity: [0.0, -9.81]
time: {dt: auto}
materials:
  soil: {density: 2650, kn: 174528.0, ks: 43632.0, eta_n: 15.6778, eta_s: 7.8389,
    mu: 0.75, kt: 33614.3, cd: 0.11, kr: 0.087264, mu_r: 0.102102}
  root: {density: 2650, kn: 189072.0, ks: 50904.0, eta_n: 16.2808, eta_s: 8.44189,
    mu: 0.75, kt: 525223.0, cd: 0.11, kr: 0.087264, mu_r: 0.102102}
  wall: {kn: 1745280.0, ks: 436320.0, eta_n: 49.4454, eta_s: 24.7227, mu: 0.287}
block:
  packing: poured
  size: [0.12, 0.08]
  radius: 0.001
  material: soil
  container: {material: wall}
  fixed_base: true
  seed: 0
  polydispersity: 0.15
blade: {material: wall, thickness: 0.005, tip_angle: 11.3, depth: 0.035, speed: 0.4,
  start_gap: 0.003}
stages:
- {kind: consolidation, duration: 0.4, output_every: 0.01}
- {kind: form_links, tolerance: 0.02}
- {kind: settle, duration: 0.05, output_every: 0.01, snapshot_every: 0.025}
- {kind: cutting, output_every: 0.001, snapshot_every: 0.05}
