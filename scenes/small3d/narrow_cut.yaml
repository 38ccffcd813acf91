# A narrow blade in 3D: a tine 10 mm wide (5 mm thick, 11.3 deg tip) cuts 8 mm deep at 0.8 m/s
# through the middle of an FCC block 40 x 30 x 16 mm of 1 mm spheres; the soil fails to the blade's
# sides too (the crescent: docs/three_d.md). Snapshots through the cut for the top view.
name: narrow_cut
dimensions: 3
gravity: [0.0, 0.0, -9.81]
time: {dt: auto}
output: {every: 0.005}
materials:
  soil: {density: 2650.0, kn: 1200.0, ks: 300.0, eta_n: 0.01, eta_s: 0.005, mu: 0.5, kt: 600.0, eta_t: 1.0, cd: 0.125}
  wall: {kn: 1200.0, ks: 300.0, eta_n: 0.01, eta_s: 0.005, mu: 0.3}
block:
  packing: fcc
  size: [0.04, 0.03, 0.016]
  radius: 0.001
  material: soil
  jitter: 0.05
  seed: 1
  fixed_base: true
  container: {material: wall}
blade: {material: wall, depth: 0.008, speed: 0.8, thickness: 0.005, height: 0.03, width: 0.01}
stages:
- {kind: consolidation, duration: 0.03}
- {kind: form_links}
- {kind: settle, duration: 0.005}
- {kind: cutting, output_every: 0.002, snapshot_every: 0.0135}
