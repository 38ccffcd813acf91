"""Fail the workflow, after the summary is built, when a run was recorded as failed (snakemake script).

Under --keep-going a failed run is a row of the summary (workflow/scripts/record_failure.py); this
job then fails naming each one, so that the pipeline does not end green.  Its output is written
only when every run finished."""
import sys
sys.stderr = open(snakemake.log[0], "w")
from pathlib import Path

import pandas as pd

table = pd.read_csv(snakemake.input[0])
bad = table[table["status"].isin(["failed", "unstable"])] if "status" in table else table.iloc[:0]
if len(bad):
    lines = [f"{r.scene} on {r.engine}: {getattr(r, 'message', '')}" for r in bad.itertuples()]
    msg = (f"{len(bad)} run(s) failed (their rows in results/compare/summary.html say so):\n  " + "\n  ".join(lines)
           + "\nfix the scene, or rerun those runs: snakemake --forcerun results/SCENE/ENGINE/meta.json")
    print(msg, file=sys.stderr)
    print(msg, file=sys.__stderr__)
    sys.exit(1)
Path(snakemake.output[0]).write_text(f"{len(table)} runs finished\n")
