"""One scene, every engine that ran it: metrics table and an overview figure (snakemake script)."""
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

from native_model import energy_residual  # noqa: E402
from postprocess import analysis, plots  # noqa: E402
from postprocess.io import load_run  # noqa: E402

scene = snakemake.wildcards.scene
engines = snakemake.params.engines
runs = {e: load_run(Path(f"results/{scene}/{e}")) for e in engines}
# a run recorded as failed (snakemake --keep-going, workflow/scripts/record_failure.py): a row that says so
failed = {e: r for e, r in runs.items() if r.meta.get("status") == "failed" or r.timeseries.empty or r.final.empty}
runs = {e: r for e, r in runs.items() if e not in failed}
expected = {}
if snakemake.params.expected and Path(snakemake.params.expected).exists():
    expected = yaml.safe_load(open(snakemake.params.expected)).get(scene.split("_", 1)[1], {})

rows = []
for e, run in runs.items():
    ts = run.timeseries
    row = {"engine": e, "status": run.meta.get("status"), "wall_seconds": run.meta.get("wall_seconds"),
           "steps": run.meta.get("steps"), "n_particles": run.meta.get("n_particles"),
           "n_links_broken": int(ts["n_links_broken"].iloc[-1])}
    row["energy_residual"] = energy_residual(*(ts[c].to_numpy(float) for c in (
        "kinetic_energy", "elastic_energy", "potential_energy", "dissipated_energy", "external_work")))
    # native says why a budget drifts past 1 % and which dt closes it (native_model/sanity.py)
    row["energy_closes_at_dt"] = (run.meta.get("energy_budget") or {}).get("closes_at_dt", float("nan"))
    if run.has_blade:
        row.update(analysis.draft(run))
    pack = run.meta.get("packing") or {}            # native: the packing before the cut (or at the end)
    for k in ("consolidated_height", "mean_overlap_ratio", "max_overlap_ratio", "coordination_number"):
        if k in pack:
            row[k] = pack[k]
    if "max_pair_overlap_ratio" in run.meta:
        row["max_pair_overlap_ratio_run"] = run.meta["max_pair_overlap_ratio"]
    f0 = run.final.iloc[0]
    for k in (("vx", "vy", "omega") if run.dimensions == 2 else ("vx", "vy", "vz", "wx", "wy", "wz")):
        row[f"final_{k}"] = float(f0[k])
        if k in expected:
            ref = expected[k]
            scale = max(abs(ref), 1e-3 * (abs(expected.get("vx", 0)) + abs(expected.get("vy", 0))) / (1e-3 if k == "omega" else 1))
            row[f"error_{k}"] = abs(float(f0[k]) - ref) / scale
    rows.append(row)
for e, run in failed.items():
    rows.append({"engine": e, "status": run.meta.get("status", "failed"),
                 "message": run.meta.get("message", "no results")})
df = pd.DataFrame(rows)
if "native" in runs:
    ref = df[df["engine"] == "native"].iloc[0]
    for col in ("mean_draft", "peak_draft", "final_vx", "final_omega", "n_links_broken"):
        if col in df:
            df[f"{col}_vs_native"] = (df[col] - ref[col]) / (abs(ref[col]) if ref[col] else 1.0)
df.to_csv(snakemake.output.metrics, index=False)

# a 3D cut with snapshots through it gets a panel from above (the crescent of a narrow blade)
tops = [r for r in runs.values() if r.dimensions == 3 and r.has_blade and r.snapshots is not None]
fig, axes = plt.subplots(1, 1 + len(runs) + len(tops[:1]), figsize=(5 * (1 + len(runs) + len(tops[:1])), 4),
                         squeeze=False)
axes = axes[0]
ax = axes[0]
if not runs:
    ax.text(0.5, 0.5, "every engine failed:\n" + "\n".join(f"{e}: {r.meta.get('message', '')[:80]}"
                                                          for e, r in failed.items()),
            ha="center", va="center", transform=ax.transAxes, fontsize=8, wrap=True)
    ax.set_axis_off()
    fig.suptitle(scene)
    fig.savefig(snakemake.output.overview, dpi=120)
    sys.exit(0)
if any(r.has_blade for r in runs.values()):
    for e, run in runs.items():
        cut = run.timeseries[run.timeseries["stage"] == "cutting"]
        if len(cut):
            d = (cut["blade_x"] - cut["blade_x"].iloc[0]) * 1e3
            ax.plot(d, analysis.smooth(-cut["blade_fx"].to_numpy(), 15), label=f"{e}")
    first = next(iter(runs.values()))
    plots.draft_window(ax, first)
    ax.set_xlabel("blade displacement (mm)")
    ax.set_ylabel(f"draft, smoothed (N{plots.per_depth(first)})")
    ax.set_title("force curves")
else:
    for e, run in runs.items():
        ts = run.timeseries
        ax.plot(ts["t"], ts["kinetic_energy"], label=e)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("kinetic energy (J)")
    ax.set_title("kinetic energy")
ax.legend()
ax.grid(alpha=0.3)
# the final state of each engine, side by side, on the same axes limits
# (a 3D run from the side: x and z)
allx = np.concatenate([r.final["x"].to_numpy() for r in runs.values()])
ally = np.concatenate([r.side_view()["y"].to_numpy() for r in runs.values()])
rmax = max(float(r.final["r"].max()) for r in runs.values())
for ax, (e, run) in zip(axes[1:], runs.items()):
    plots.draw_elements(ax, run.side_view())
    ax.set_xlim(allx.min() - 3 * rmax, allx.max() + 3 * rmax)
    ax.set_ylim(ally.min() - 3 * rmax, ally.max() + 3 * rmax)
    ax.set_aspect("equal")
    ax.set_title(f"{e}: final state")
if tops:
    sc = plots.top_view(axes[-1], tops[0])
    if sc is not None:
        fig.colorbar(sc, ax=axes[-1], shrink=0.8, label="displacement (mm)")
    else:
        axes[-1].set_axis_off()
fig.suptitle(scene)
fig.tight_layout()
fig.savefig(snakemake.output.overview, dpi=120)
