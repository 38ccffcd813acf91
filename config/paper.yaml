# The paper-size scenes (120 x 80 mm, 2856 elements before roots): about a minute each on native.
engines: [native, yade, liggghts]
scenes:
  - scenes/paper/fig07_no_tension.yaml
  - scenes/paper/fig07_tension.yaml
  - scenes/paper/fig08_cd04.yaml
  - scenes/paper/fig08_cd08.yaml
  - scenes/paper/fig08_cd12.yaml
  - scenes/paper/fig08_cd16.yaml
  - scenes/paper/fig09_root12_v04.yaml
  - scenes/paper/fig12_simple_soil.yaml
  - scenes/paper/fig13_root12_v08.yaml
  - scenes/paper/fig14_root08.yaml
  - scenes/paper/fig14_root20.yaml
  - scenes/paper/rolling_root12_v04.yaml
  - scenes/paper/cut_no_tension.yaml
  - scenes/paper/cut_no_tension_sphere.yaml
  - scenes/paper/cut_bonded_yade.yaml
expected: scenes/verification/expected.yaml
studies:
  # the paper's findings over 8 packings of one kind (each scene's generator with seeds 1-8: the hex
  # lattice jittered by 0.05 r, a poured block poured), the scene as written (the perfect lattice) run
  # beside and not pooled: mean and 95 % interval of each side and of the paired difference, p, the
  # verdict before and after Holm's correction over every row, the packings a row still inconclusive
  # would need (workflow/scripts/findings.py)
  findings:
    packings: 8
    jitter: 0.05
    # measured over the packings too, without a claim: the blade's bevel on each side (README)
    scenes: [scenes/paper/fig12_simple_soil.yaml, scenes/paper_blade/bevel_front_fig12_simple_soil.yaml,
             scenes/paper_blade/bevel_both_fig12_simple_soil.yaml]
    comparisons:
      # (detached elements would say nothing here: without links every element is its own group)
      - {finding: "Fig. 7: without tension the block flows apart (spread past its edges, m)", measure: spread,
         a: scenes/paper/fig07_no_tension.yaml, b: scenes/paper/fig07_tension.yaml, expect: greater}
      - {finding: "Fig. 7: without tension the block slumps", measure: slump,
         a: scenes/paper/fig07_no_tension.yaml, b: scenes/paper/fig07_tension.yaml, expect: greater}
      - {finding: "Fig. 7: with tension the block keeps its shape (slump < 0.1)", measure: slump,
         a: scenes/paper/fig07_tension.yaml, below: 0.1, expect: less}
      # Fig. 7 on the packing a soil bin has: poured (the hex lattice stands by friction alone)
      - {finding: "Fig. 7 (poured): without tension the block flows apart (spread past its edges, m)", measure: spread,
         a: scenes/paper_poured/fig07_no_tension.yaml, b: scenes/paper_poured/fig07_tension.yaml, expect: greater}
      - {finding: "Fig. 7 (poured): without tension the block slumps", measure: slump,
         a: scenes/paper_poured/fig07_no_tension.yaml, b: scenes/paper_poured/fig07_tension.yaml, expect: greater}
      - {finding: "Fig. 7 (poured): with tension the block keeps its shape (slump < 0.1)", measure: slump,
         a: scenes/paper_poured/fig07_tension.yaml, below: 0.1, expect: less}
      - {finding: "Fig. 8: larger c_d, fewer detached elements", measure: detached_elements,
         a: scenes/paper/fig08_cd04.yaml, b: scenes/paper/fig08_cd16.yaml, expect: greater}
      - {finding: "Fig. 8: larger c_d, larger linked groups", measure: largest_group,
         a: scenes/paper/fig08_cd16.yaml, b: scenes/paper/fig08_cd04.yaml, expect: greater}
      - {finding: "Fig. 10: root elements carry larger forces than soil", measure: mean_force_root,
         measure_b: mean_force_soil, a: scenes/paper/fig09_root12_v04.yaml, expect: greater}
      - {finding: "Fig. 12: roots raise the cutting resistance", measure: mean_draft,
         a: scenes/paper/fig09_root12_v04.yaml, b: scenes/paper/fig12_simple_soil.yaml, expect: greater}
      - {finding: "Fig. 13: 0.8 m/s draws more than 0.4 m/s", measure: mean_draft,
         a: scenes/paper/fig13_root12_v08.yaml, b: scenes/paper/fig09_root12_v04.yaml, expect: greater}
      - {finding: "Fig. 13: 0.8 m/s loosens more than 0.4 m/s", measure: porosity_after,
         a: scenes/paper/fig13_root12_v08.yaml, b: scenes/paper/fig09_root12_v04.yaml, expect: greater}
      - {finding: "Fig. 14: roots 8 mm apart draw more than 20 mm apart", measure: mean_draft,
         a: scenes/paper/fig14_root08.yaml, b: scenes/paper/fig14_root20.yaml, expect: greater}
      - {finding: "Sec. 4.2: rolling resistance curbs rotation at the blade", measure: mean_rotation_touching,
         a: scenes/paper/rolling_root12_v04.yaml, b: scenes/paper/fig09_root12_v04.yaml, expect: less}
  paper_figures: true      # docs/figures/ from the hex runs (workflow/scripts/paper_figures.py)
  work_precision: null
  stability: false
  extreme_cases: false
  bench: false
