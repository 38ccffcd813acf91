# The cut against soil-mechanics theory (issue: virtual soil laboratory, item 3): the cohesionless
# cut and the linked paper soil at three depths over 4 packings each (the hex lattice jittered with
# seeds 1-4), the virtual lab on each soil, and the earthmoving equation with the lab's readings.
#   snakemake --cores 2 results/studies/cut-vs-theory/theory.csv --configfile config/theory.yaml
# (about 15 min on 2 cores) writes results/studies/cut-vs-theory/{theory.csv,theory.md,
# exponents.csv,draft-vs-depth.png} and the labs in results/lab/cut-vs-theory/.
engines: [native]
scenes: [scenes/paper/cut_no_tension.yaml]    # compared on its own too (a config lists at least one scene)
studies:
  sweeps:
    depth-cohesionless:
      base: scenes/paper/cut_no_tension.yaml
      vary:
        blade.depth: [0.015, 0.025, 0.035]
      packings: 4
      measures: [mean_draft, peak_draft]
    depth-paper-soil:
      base: scenes/paper/fig12_simple_soil.yaml
      vary:
        blade.depth: [0.015, 0.025, 0.035]
      packings: 4
      measures: [mean_draft, peak_draft, links_broken]
  theory:
    cut-vs-theory:
      sweeps: [depth-cohesionless, depth-paper-soil]
      lab: {samples: 3, jitter: 0.05}
