"""Cutting scene: error of the smoothed force curve and of the mean draft against a fine-dt
import sys
sys.stderr = open(snakemake.log[0], "w")
native reference, against wall time, per engine (snakemake script)."""
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from postprocess import analysis  # noqa: E402
from postprocess.io import load_run  # noqa: E402

conv = snakemake.params.conv
runs = [load_run(Path(p).parent) for p in snakemake.input]
ref = runs[-1]


def curve(run):
    cut = run.timeseries[run.timeseries["stage"] == "cutting"]
    d = (cut["blade_x"] - cut["blade_x"].iloc[0]).to_numpy()
    return d, analysis.smooth(-cut["blade_fx"].to_numpy(), 15)


d_ref, f_ref = curve(ref)
grid = np.linspace(0, d_ref.max() * 0.95, 200)
f_ref_g = np.interp(grid, d_ref, f_ref)
draft_ref = analysis.draft(ref)["mean_draft"]
rows = []
for run in runs[:-1]:
    d, f = curve(run)
    err = float(np.sqrt(np.mean((np.interp(grid, d, f) - f_ref_g) ** 2)) / abs(draft_ref))
    rows.append({"engine": run.path.name, "scene": run.path.parent.name, "dt": run.meta["dt"],
                 "wall_seconds": run.meta["wall_seconds"], "curve_error": err,
                 "mean_draft": analysis.draft(run)["mean_draft"],
                 "mean_draft_error": abs(analysis.draft(run)["mean_draft"] - draft_ref) / abs(draft_ref)})
df = pd.DataFrame(rows)
df.to_csv(snakemake.output.table, index=False)
fig, axes = plt.subplots(1, 2, figsize=(11, 4))
for e, g in df.groupby("engine"):
    axes[0].loglog(g["wall_seconds"], g["curve_error"], "o-", label=e)
    axes[1].loglog(g["wall_seconds"], g["mean_draft_error"].clip(lower=1e-6), "o-", label=e)
axes[0].set_ylabel("RMS error of the smoothed force curve / mean draft")
axes[1].set_ylabel("relative error of the mean draft")
for ax in axes:
    ax.set_xlabel("wall time (s)")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
fig.suptitle(f"{Path(conv['cut_scene']).stem}: against native at dt x {conv['cut_reference_factor']:g} "
             f"(mean draft {draft_ref:.3g} N)")
fig.tight_layout()
fig.savefig(snakemake.output.plot, dpi=120)
