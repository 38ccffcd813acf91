"""The cut as an ensemble (snakemake script): per engine and dt the mean draft and peak draft over the
packings, paired with native's fine-dt run of the same packing; the error of the ensemble mean with
the 95 % interval of the paired difference, against the median stepping time of one run."""
import sys
sys.stderr = open(snakemake.log[0], "w")
from pathlib import Path  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from postprocess import analysis, stats  # noqa: E402
from postprocess.io import load_run  # noqa: E402
from studies import work_precision as wp  # noqa: E402

cut = snakemake.params.cut
ref_factor = float(cut["reference_factor"])
rows = []
for key, (factor, k) in snakemake.params.runs.items():
    run = load_run(Path("results") / key)
    ok = run.meta.get("status") == "ok"
    d = analysis.draft(run) if ok else {"mean_draft": float("nan"), "peak_draft": float("nan")}
    rows.append({"engine": key.split("/")[1], "factor": factor, "packing": k, "dt": run.meta["dt"],
                 "step_seconds": run.meta.get("step_seconds", float("nan")), "ok": ok,
                 "mean_draft": d["mean_draft"], "peak_draft": d["peak_draft"]})
runs = pd.DataFrame(rows)
ref = runs[(runs["engine"] == "native") & (runs["factor"] == ref_factor)].set_index("packing")
out = []
for (engine, factor), g in runs[~((runs["engine"] == "native") & (runs["factor"] == ref_factor))].groupby(
        ["engine", "factor"]):
    g = g.set_index("packing")
    g = g.loc[ref.index.intersection(g.index)]
    for q in ("mean_draft", "peak_draft"):
        p = stats.paired(g[q].to_numpy(), ref.loc[g.index, q].to_numpy(), "greater")
        scale = abs(p["b_mean"])
        err, err_ci = abs(p["diff_mean"]) / scale, p["diff_ci"] / scale
        regime = ("unstable" if not g["ok"].all() else
                  "plateau" if np.isfinite(err_ci) and err <= err_ci else "asymptotic")
        out.append({"scene": Path(cut["scene"]).stem, "engine": engine, "measure": q, "dt": g["dt"].iloc[0],
                    "dt_factor": factor, "step_seconds": float(g["step_seconds"].median()),
                    "error": err, "error_ci95": err_ci, "packing_scatter_ci95": p["b_ci"] / scale,
                    "ensemble_mean": p["a_mean"], "reference_mean": p["b_mean"], "n_packings": p["n"],
                    "regime": regime, "plateau_cause": "packing scatter: the paired difference's 95 % interval "
                    "holds its mean's distance from 0" if regime == "plateau" else "",
                    "reference": f"native at dt x {ref_factor:g}, same packings"})
df = pd.DataFrame(out)
orders = []
for (engine, q), g in df.groupby(["engine", "measure"]):
    a = g[g["regime"] == "asymptotic"]
    o, ci = wp.line_fit(np.log(a["dt"]), np.log(a["error"])) if len(a) >= 3 else (float("nan"), float("nan"))
    orders.append({"engine": engine, "measure": q, "observed_order": o, "order_ci95": ci})
df = df.merge(pd.DataFrame(orders), on=["engine", "measure"]) if len(df) else df
df.to_csv(snakemake.output.table, index=False)

fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
for ax, q in zip(axes, ("mean_draft", "peak_draft")):
    g = df[df["measure"] == q]
    for engine, ge in g.groupby("engine"):
        ge = ge.sort_values("step_seconds")
        ax.errorbar(ge["step_seconds"], ge["error"], yerr=ge["error_ci95"], fmt="o-", capsize=3, label=engine)
        for _, r in ge.iterrows():
            ax.annotate(f"dt x {r['dt_factor']:g}", (r["step_seconds"], r["error"]), fontsize=6,
                        textcoords="offset points", xytext=(3, 3))
    if len(g):
        ax.axhline(g["packing_scatter_ci95"].iloc[0], color="grey", ls="--", lw=0.8,
                   label="95 % interval of the reference ensemble's mean")
    ax.set_xscale("log")
    ax.set_yscale("symlog", linthresh=1e-3)
    ax.set_xlabel("stepping time of one run, median over packings (s)")
    ax.set_ylabel(f"|ensemble mean - reference| / reference ({q})")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
fig.suptitle(f"{Path(cut['scene']).stem}: {int(cut['packings'])} packings, against native at dt x {ref_factor:g}",
             fontsize=9)
fig.tight_layout()
fig.savefig(snakemake.output.plot, dpi=110)
