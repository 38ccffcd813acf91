"""All scenes' metrics in one table (csv + html) (snakemake script)."""
import sys
sys.stderr = open(snakemake.log[0], "w")
import html
from pathlib import Path

import pandas as pd

frames = []
for path in snakemake.input:
    scene = Path(path).parent.name
    df = pd.read_csv(path)
    df.insert(0, "scene", scene)
    frames.append(df)
table = pd.concat(frames, ignore_index=True)
table.to_csv(snakemake.output.csv, index=False)
skipped = snakemake.params.skipped
failed = table[table["status"].isin(["failed", "unstable"])] if "status" in table else table.iloc[:0]
lines = ["<html><head><meta charset='utf-8'><title>Agreement</title>",
         "<style>td,th{padding:2px 6px;font:12px sans-serif} .failed{color:#b00;font-weight:bold}</style></head><body>",
         "<h2>Every scene on every engine that can express it</h2>"]
if len(failed):
    lines += [f"<p class='failed'>{len(failed)} run(s) did not finish: "
              + "; ".join(html.escape(f"{r.scene} on {r.engine} ({r.status}: {getattr(r, 'message', '') or ''})")
                          for r in failed.itertuples()) + "</p>"]
lines.append(table.to_html(index=False, float_format=lambda v: f"{v:.4g}", na_rep="-"))
notes = [f"<li>{html.escape(s)}: {html.escape(e)} not run ({html.escape(why)})</li>"
         for s, d in skipped.items() for e, why in d.items()]
if notes:
    lines += ["<h3>Left out (the engine cannot express the scene)</h3><ul>"] + notes + ["</ul>"]
lines.append("</body></html>")
Path(snakemake.output.html).write_text("\n".join(lines))
