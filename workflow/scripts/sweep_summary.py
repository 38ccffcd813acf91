"""A sweep's table and summary (snakemake script): one row per variant and packing with the varied
keys as columns (named as the keys, e.g. blade.tip_angle); then per variant n_seeds and, for each
measure, <measure>_mean and <measure>_ci95 (Student-t half-width over the packings); the units of
every column in summary.units.csv (postprocess/measures.py); with a reference variant
(studies.sweeps.NAME.reference), each other variant's paired difference from it over the packings
(comparison.csv: mean, 95 % interval, p, Holm's adjusted p over the study's comparisons, verdict)."""
import sys
sys.stderr = open(snakemake.log[0], "w")
import json
from pathlib import Path

import pandas as pd

from native_model import scene_keys
from postprocess.analysis import summary
from postprocess.io import load_run
from postprocess.measures import run_depth, write_units
from postprocess.stats import mean_ci
from postprocess.sweeps import compare_to_reference

variants, measures = snakemake.params.variants, snakemake.params.measures
reference = snakemake.params.reference
rows = []
depth = None
for sid, spec in variants.items():
    path = Path("results") / sid / "native"
    meta = json.loads((path / "meta.json").read_text())
    depth = depth or run_depth(meta)
    row = {"scene": sid, **spec["values"], "packing": spec["packing"], "status": meta.get("status")}
    s = summary(load_run(path)) if meta.get("status") == "ok" else {}
    missing = [m for m in measures if s and m not in s]
    if missing:
        raise SystemExit(f"error: studies.sweeps: measure {missing[0]!r} is not measured on {sid}; use one of: "
                         + ", ".join(k for k in s if isinstance(s[k], (int, float))))
    row.update({m: s.get(m, float("nan")) for m in measures})
    rows.append(row)
table = pd.DataFrame(rows)
table.to_csv(snakemake.output.table, index=False)
keys = list(next(iter(variants.values()))["values"])
out = []
for values, grp in table.groupby(keys, sort=False):
    values = values if isinstance(values, tuple) else (values,)
    rec = dict(zip(keys, values))
    rec["n_seeds"] = int((grp["status"] == "ok").sum())
    for m in measures:
        mean, ci, _ = mean_ci(pd.to_numeric(grp[m], errors="coerce").tolist())
        rec[f"{m}_mean"], rec[f"{m}_ci95"] = mean, ci
    out.append(rec)
summ = pd.DataFrame(out)
summ.to_csv(snakemake.output.summary, index=False)
varied = []
for k in keys:
    key = scene_keys.dotted_key(k)
    varied.append((k, key.unit if key else "", f"the scene key varied ({key.doc})" if key else "the scene key varied"))
write_units(snakemake.output.summary, list(summ.columns), depth, varied)
comparison = compare_to_reference(table, keys, measures, reference)
comparison.to_csv(snakemake.output.comparison, index=False)
