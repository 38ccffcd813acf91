# Written by scenes/make_scenes.py (sandy_loam); edit that script, not this file.
# Mass: disk 0.042 m thick (Table 3's element mass, 3.5e-4 kg at r = 1 mm; see make_scenes.py).
name: sandy_loam_root12_v04
mass: {model: disk, thickness: 0.042}
gravity: [0.0, -9.81]
time: {dt: auto}
materials:
  soil: {density: 2650, kn: 127627.0, ks: 31906.7, eta_n: 13.4068, eta_s: 6.70338,
    mu: 0.75, kt: 35000.0, cd: 0.11, kr: 0.0638134, mu_r: 0.4}
  root: {density: 2650, kn: 138263.0, ks: 37224.5, eta_n: 13.9224, eta_s: 7.21902,
    mu: 0.75, kt: 546875.0, cd: 0.11, kr: 0.0638134, mu_r: 0.4}
  wall: {kn: 1276270.0, ks: 319067.0, eta_n: 42.2828, eta_s: 21.1414, mu: 0.37643}
block:
  packing: poured
  size: [0.12, 0.08]
  radius: 0.001
  material: soil
  container: {material: wall}
  fixed_base: true
  seed: 0
  polydispersity: 0.15
roots: {material: root, diameter: 0.004, spacing: 0.012, orientation: vertical, form: lattice}
blade: {material: wall, thickness: 0.005, tip_angle: 11.3, depth: 0.035, speed: 0.4,
  start_gap: 0.003}
stages:
- {kind: consolidation, duration: 0.4, output_every: 0.01}
- {kind: form_links, tolerance: 0.02}
- {kind: settle, duration: 0.05, output_every: 0.01, snapshot_every: 0.025}
- {kind: cutting, output_every: 0.001, snapshot_every: 0.05}
