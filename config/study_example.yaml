# A study of your own, the example: the draft of the small root-matted cut against the blade's tip
# angle and depth, over 3 packings (the scene's hex lattice jittered with seeds 1-3).
#   snakemake --cores 2 --configfile config/study_example.yaml
# writes results/studies/tip-depth/{table,summary,comparison}.csv, summary.units.csv and one plot per
# measure. The variants differ only in the blade, so each packing is consolidated once and shared by
# its six variants.
engines: [native]
scenes: []         # the scenes every engine runs and compares; a config of studies alone needs none
studies:
  sweeps:
    tip-depth:
      base: scenes/small/fig09_root12_v04.yaml
      vary:
        blade.tip_angle: [11.3, 20.0, 30.0]
        blade.depth: [0.010, 0.012]
      packings: 3
      measures: [mean_draft, peak_draft, links_broken]
      # each variant against this one: paired differences over the packings (comparison.csv, the plots' second row)
      reference: {blade.tip_angle: 11.3, blade.depth: 0.012}
