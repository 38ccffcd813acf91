"""The work-precision headline (snakemake script): per scene (its primary measure; the cut's mean
draft) each engine's stepping time to reach the target error, 1 % unless some engine never gets
there, then the finest error that every engine reaches."""
import sys
sys.stderr = open(snakemake.log[0], "w")
import pandas as pd  # noqa: E402

from studies import work_precision as wp  # noqa: E402

target = float(snakemake.params.target)
t = pd.read_csv(snakemake.input.table)
parts = [t[t["primary"]]]
if snakemake.input.cut:
    c = pd.read_csv(snakemake.input.cut[0])
    parts.append(c[c["measure"] == "mean_draft"].assign(scene=lambda d: d["scene"] + " (ensemble)"))
rows = []
for part in parts:
    for (scene, q), g in part.groupby(["scene", "measure"], sort=False):
        g = g[g["regime"] != "unstable"]
        best = g.groupby("engine")["error"].min()
        goal = max(target, float(best.max()))
        for engine, ge in g.groupby("engine"):
            noise = (ge["regime"] == "plateau").all()
            rows.append({"scene": scene, "measure": q, "target_error": goal, "engine": engine,
                         "best_error": float(ge["error"].min()),
                         "step_seconds": wp.cost_to_reach(ge["step_seconds"], ge["error"], goal),
                         "note": "every dt within the plateau (" + ge["plateau_cause"].iloc[0] + "): the target "
                         "says nothing about dt" if noise else ""})
df = pd.DataFrame(rows)
df.to_csv(snakemake.output.csv, index=False)
wide = df.pivot_table(index=["scene", "measure", "target_error"], columns="engine", values="step_seconds",
                      sort=False).reset_index()
engines = [e for e in ("native", "yade", "liggghts") if e in wide.columns]
lines = ["| scene | measure | target error | " + " | ".join(f"{e} (s)" for e in engines)
         + "".join(f" | {e} / native" for e in engines if e != "native") + " |",
         "|---|---|---|" + "---|" * (len(engines) + len([e for e in engines if e != "native"]))]
for _, r in wide.iterrows():
    cells = [f"{r[e]:.3g}" if pd.notna(r[e]) else "-" for e in engines]
    ratios = [f"{r[e] / r['native']:.3g}" if pd.notna(r[e]) and pd.notna(r.get("native")) else "-"
              for e in engines if e != "native"]
    lines.append(f"| {r['scene']} | {r['measure']} | {r['target_error']:.2g} | " + " | ".join(cells + ratios) + " |")
notes = df[df["note"] != ""].drop_duplicates("scene")
lines += [f"\n{r['scene']}: {r['note']}." for _, r in notes.iterrows()]
open(snakemake.output.markdown, "w").write("\n".join(lines) + "\n")
