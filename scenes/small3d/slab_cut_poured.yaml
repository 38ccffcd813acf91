# scenes/small3d/slab_cut.yaml with a poured block: spheres of r = 1 mm +- 20 % rained into the
# glass-walled bin from a loose grid (0.15 s of consolidation), then linked, settled and cut.
name: slab_cut_poured
dimensions: 3
gravity: [0.0, 0.0, -9.81]
time: {dt: auto}
output: {every: 0.005}
materials:
  soil: {density: 2650.0, kn: 1200.0, ks: 300.0, eta_n: 0.01, eta_s: 0.005, mu: 0.5, kt: 600.0, eta_t: 1.0, cd: 0.04}
  wall: {kn: 1200.0, ks: 300.0, eta_n: 0.01, eta_s: 0.005, mu: 0.3}
  glass: {kn: 1200.0, ks: 300.0, eta_n: 0.01, eta_s: 0.005, mu: 0.0}
block:
  packing: poured
  size: [0.03, 0.008, 0.016]
  radius: 0.001
  polydispersity: 0.2
  material: soil
  seed: 1
  fixed_base: true
  container: {material: wall, across: glass}     # the ends go at form_links, the glass walls stay
blade: {material: wall, depth: 0.008, speed: 0.8, thickness: 0.005, height: 0.03}   # width: the slab's
stages:
- {kind: consolidation, duration: 0.15}
- {kind: form_links}
- {kind: settle, duration: 0.005}
- {kind: cutting, output_every: 0.002}
