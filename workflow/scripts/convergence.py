"""Error against run time over a dt sweep, verification scenes, every engine (snakemake script)."""
import sys
sys.stderr = open(snakemake.log[0], "w")
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import yaml  # noqa: E402

conv = snakemake.params.conv
expected = yaml.safe_load(open(snakemake.params.expected))
rows = []
for path in snakemake.input:
    p = Path(path).parent
    engine, sid = p.name, p.parent.name
    base, factor = sid.split("__dt")
    name = base.split("_", 1)[1]
    meta = json.loads((p / "meta.json").read_text())
    f0 = pd.read_csv(p / "final.csv").iloc[0]
    exp = expected[name]
    vscale = abs(exp["vx"]) + abs(exp["vy"])
    err = max(abs(f0["vx"] - exp["vx"]) / vscale, abs(f0["vy"] - exp["vy"]) / vscale,
              abs(f0["omega"] - exp["omega"]) / max(abs(exp["omega"]), vscale / 1e-3))
    rows.append({"scene": name, "engine": engine, "dt_factor": float(factor), "dt": meta["dt"],
                 "wall_seconds": meta["wall_seconds"], "error": err})
df = pd.DataFrame(rows).sort_values(["scene", "engine", "dt"])
orders = []
for (s, e), g in df.groupby(["scene", "engine"]):
    ok = g["error"] > 0
    if ok.sum() >= 2:
        slope = np.polyfit(np.log(g["dt"][ok]), np.log(g["error"][ok]), 1)[0]
    else:
        slope = float("nan")
    orders.append({"scene": s, "engine": e, "observed_order": slope})
df = df.merge(pd.DataFrame(orders), on=["scene", "engine"])
# Pareto front per scene: no other run is both faster and more accurate
df["pareto"] = False
for s, g in df.groupby("scene"):
    for k, r in g.iterrows():
        dominated = ((g["wall_seconds"] <= r["wall_seconds"]) & (g["error"] <= r["error"])
                     & ((g["wall_seconds"] < r["wall_seconds"]) | (g["error"] < r["error"]))).any()
        df.loc[k, "pareto"] = not dominated
df.to_csv(snakemake.output.table, index=False)
scenes = sorted(df["scene"].unique())
fig, axes = plt.subplots(1, len(scenes), figsize=(5.5 * len(scenes), 4.2), squeeze=False)
for ax, s in zip(axes[0], scenes):
    g = df[df["scene"] == s]
    for e, ge in g.groupby("engine"):
        ax.loglog(ge["wall_seconds"], ge["error"].clip(lower=1e-16), "o-",
                  label=f"{e} (order {ge['observed_order'].iloc[0]:.2f})")
    front = g[g["pareto"]].sort_values("wall_seconds")
    ax.loglog(front["wall_seconds"], front["error"].clip(lower=1e-16), "k--", lw=0.8, label="Pareto front")
    ax.set_xlabel("wall time (s)")
    ax.set_ylabel("relative error of the final velocities")
    ax.set_title(f"{s}: dt x {', '.join(f'{f:g}' for f in conv['dt_factors'])}", fontsize=9)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(snakemake.output.plot, dpi=120)
