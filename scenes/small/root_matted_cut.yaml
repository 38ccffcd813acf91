# Small root-matted block (40 x 24 mm, r = 1 mm), vertical 4 mm roots every 12 mm,
# blade at 0.4 m/s, 10 mm deep.  Disk mass of a 1 m thick slice (NOTES.md: the
# paper's dashpots are then ~0.3 of critical and dt = 1e-5 s is stable).
name: small_root_matted_cut
mass: {model: disk, thickness: 1.0}
gravity: [0.0, -9.81]
time: {dt: 1.0e-5}
materials:
  soil: {density: 2650, kn: 1200, ks: 300, eta_n: 1.30, eta_s: 0.65, mu: 0.75, kt: 800, cd: 0.125}
  root: {density: 2650, kn: 1300, ks: 350, eta_n: 1.35, eta_s: 0.70, mu: 0.75, kt: 12500, cd: 0.125}
  wall: {kn: 12000, ks: 3000, eta_n: 4.10, eta_s: 2.05, mu: 0.75}
block:
  packing: hex
  size: [0.040, 0.024]
  radius: 1.0e-3
  material: soil
  container: {material: wall}
roots: {material: root, diameter: 4.0e-3, spacing: 12.0e-3, orientation: vertical}
blade: {material: wall, thickness: 5.0e-3, tip_angle: 11.3, depth: 10.0e-3, speed: 0.4, start_gap: 3.0e-3}
stages:
  - {kind: consolidation, duration: 0.2, output_every: 1.0e-2}
  - {kind: form_links, tolerance: 0.02}
  - {kind: settle, duration: 0.05, output_every: 1.0e-2, snapshot_every: 2.5e-2}
  - {kind: cutting, output_every: 1.0e-3, snapshot_every: 2.5e-2}
