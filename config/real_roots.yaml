# Real root architecture (README: Real roots): the paper's straight roots at 20, 12 and 8 mm and no roots,
# beside root mats grown by CPlantBox (wheat and spring barley, 14 and 28 days), each over 4 packings (a
# grown mat regrown from another seed on each): draft, links broken and loosening against root length
# density. About 10 minutes on 2 cores.
#   snakemake --cores 2 --configfile config/real_roots.yaml
engines: [native]
scenes: [scenes/paper_real_roots/wheat_14d.yaml]
studies:
  root_density:
    packings: 4
    jitter: 0.05
    straight: [scenes/paper/fig12_simple_soil.yaml, scenes/paper/fig14_root20.yaml,
               scenes/paper/fig09_root12_v04.yaml, scenes/paper/fig14_root08.yaml]
    grown: [scenes/paper_real_roots/spring_barley_14d.yaml, scenes/paper_real_roots/spring_barley_28d.yaml,
            scenes/paper_real_roots/wheat_14d.yaml, scenes/paper_real_roots/wheat_28d.yaml]
