# The calibrated sandy loam's band (issue: a real soil; docs/sandy_loam.md): does the root effect hold
# across the measured range of sandy loams?  The band's two ends, each calibrated like the target
# (scenes/sandy_loam/calibration/phi22.md: phi 22 deg, c 13.8 kPa; phi35.md: phi 35 deg, c 9.7 kPa),
# cut with and without the 12 mm roots over 8 packings (poured blocks, seeds 1-8; the scene's own
# pour, seed 0, run beside and not pooled), the claims Holm-corrected over this table's 4.
#   .venv/bin/snakemake --cores 2 --configfile config/sandy_loam_band.yaml
# writes results/studies/sandy-loam-band-findings/ (table.md, scenes.md).
engines: [native]
scenes: []
studies:
  findings:
    folder: sandy-loam-band-findings
    packings: 8
    comparisons:
      - {finding: "Fig. 12 on the wet end (22 deg, 13.8 kPa): roots raise the cutting resistance", measure: mean_draft,
         a: scenes/sandy_loam_phi22/root12_v04.yaml, b: scenes/sandy_loam_phi22/simple_soil.yaml, expect: greater}
      - {finding: "Fig. 12 on the dry end (35 deg, 9.7 kPa): roots raise the cutting resistance", measure: mean_draft,
         a: scenes/sandy_loam_phi35/root12_v04.yaml, b: scenes/sandy_loam_phi35/simple_soil.yaml, expect: greater}
      - {finding: "Fig. 12 on the wet end, peak: roots raise the cutting resistance", measure: peak_draft,
         a: scenes/sandy_loam_phi22/root12_v04.yaml, b: scenes/sandy_loam_phi22/simple_soil.yaml, expect: greater}
      - {finding: "Fig. 12 on the dry end, peak: roots raise the cutting resistance", measure: peak_draft,
         a: scenes/sandy_loam_phi35/root12_v04.yaml, b: scenes/sandy_loam_phi35/simple_soil.yaml, expect: greater}
