# Written by scenes/make_scenes.py (sandy_loam); edit that script, not this file.
# Mass: disk 0.042 m thick (Table 3's element mass, 3.5e-4 kg at r = 1 mm; see make_scenes.py).
name: sandy_loam_calibration_start
mass: {model: disk, thickness: 0.042}
gravity: [0.0, -9.81]
time: {dt: 1.0e-05}
materials:
  soil: {density: 2650, kn: 1200, ks: 300, eta_n: 1.3, eta_s: 0.65, mu: 0.75, kt: 800,
    cd: 0.11, kr: 0.0006, mu_r: 0.4}
  root: {density: 2650, kn: 1300, ks: 350, eta_n: 1.35, eta_s: 0.7, mu: 0.75, kt: 12500,
    cd: 0.11, kr: 0.0006, mu_r: 0.4}
  wall: {kn: 12000, ks: 3000, eta_n: 4.1, eta_s: 2.05, mu: 0.287}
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
- {kind: consolidation, duration: 1.0, output_every: 0.01}
- {kind: form_links, tolerance: 0.02}
- {kind: settle, duration: 0.05, output_every: 0.01, snapshot_every: 0.025}
- {kind: cutting, output_every: 0.001, snapshot_every: 0.05}
