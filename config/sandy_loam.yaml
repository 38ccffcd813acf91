# The calibrated sandy loam (issue: a real soil; docs/sandy_loam.md): the soil's lab readings over 8
# packings, the cut against the earthmoving equation at three depths over 4 packings, and the paper's
# claims on the real soil over 8 packings (poured blocks, seeds 1-8; the scene's own pour, seed 0, run
# beside and not pooled).
#   .venv/bin/snakemake --cores 2 --configfile config/sandy_loam.yaml
# writes results/studies/sandy-loam-vs-theory/ (theory.csv, theory.md, lab.md, draft-vs-depth.png),
# results/lab/sandy-loam-vs-theory/ (the lab) and results/studies/sandy-loam-findings/ (table.md).
engines: [native]
# the grown wheat mat (14 days) on the sandy loam: run once beside (its draft against the simple soil's packing 0)
scenes: [scenes/sandy_loam/simple_soil.yaml, scenes/sandy_loam/wheat_14d.yaml]
studies:
  sweeps:
    depth-sandy-loam:
      base: scenes/sandy_loam/simple_soil.yaml
      vary:
        blade.depth: [0.015, 0.025, 0.035]
      packings: 4
      measures: [mean_draft, peak_draft, links_broken]
  theory:
    sandy-loam-vs-theory:
      sweeps: [depth-sandy-loam]
      # the calibration's protocol (scenes/sandy_loam/calibration/target.json) on 8 packings a stress,
      # the interface test for delta and c_a, the rate checked at half; seated on the mean reading of
      # 10 servo intervals (a stiff poured sample's wall chatters: 1 interval in 7 reads 8 % high)
      lab: {samples: 8, pressures: [1000, 4000, 16000], size: [0.04, 0.04], strain_max: 0.15, rate: 0.5,
            rate_check: 0.5, seat_window: 10}
  findings:
    folder: sandy-loam-findings
    packings: 8
    comparisons:
      - {finding: "Fig. 12 on the sandy loam: roots raise the cutting resistance", measure: mean_draft,
         a: scenes/sandy_loam/root12_v04.yaml, b: scenes/sandy_loam/simple_soil.yaml, expect: greater}
      - {finding: "Fig. 13 on the sandy loam: 0.8 m/s draws more than 0.4 m/s", measure: mean_draft,
         a: scenes/sandy_loam/root12_v08.yaml, b: scenes/sandy_loam/root12_v04.yaml, expect: greater}
      - {finding: "Fig. 14 on the sandy loam: roots 8 mm apart draw more than 20 mm apart", measure: mean_draft,
         a: scenes/sandy_loam/root08_v04.yaml, b: scenes/sandy_loam/root20_v04.yaml, expect: greater}
      # the same claims on the peak draft: in a soil this strong the failure wedge reaches some 80 mm ahead
      # of the blade at 35 mm and the 120 mm block without roots is pushed off its free far side as a
      # whole after 35-40 mm of travel (docs/sandy_loam.md), so the window's mean says when the block
      # let go as much as how hard it was to cut; its peak is the soil's resistance before it did
      - {finding: "Fig. 12 on the sandy loam, peak: roots raise the cutting resistance", measure: peak_draft,
         a: scenes/sandy_loam/root12_v04.yaml, b: scenes/sandy_loam/simple_soil.yaml, expect: greater}
      - {finding: "Fig. 13 on the sandy loam, peak: 0.8 m/s draws more than 0.4 m/s", measure: peak_draft,
         a: scenes/sandy_loam/root12_v08.yaml, b: scenes/sandy_loam/root12_v04.yaml, expect: greater}
      - {finding: "Fig. 14 on the sandy loam, peak: roots 8 mm apart draw more than 20 mm apart", measure: peak_draft,
         a: scenes/sandy_loam/root08_v04.yaml, b: scenes/sandy_loam/root20_v04.yaml, expect: greater}
