# The bench alone, as the speed issue asks for it: native 1 and 2 threads (medians of 3 interleaved
# runs), YADE and LIGGGHTS as medians of 3, and the paper's whole fig09 schedule.  About 7 minutes.
#   snakemake --cores 2 --configfile config/bench.yaml && python tools/readme_tables.py
engines: [native, yade, liggghts]
scenes: [scenes/verification/two_disks.yaml]
expected: scenes/verification/expected.yaml
studies:
  bench: {full: true, repeat_external: 3}
