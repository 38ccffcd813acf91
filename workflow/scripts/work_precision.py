"""Work-precision study of the verification scenes (snakemake script): per scene, engine, measure and
dt the median error over the phase copies against the analytic answer (or native's finer reference),
the stepping time the engine reports, the whole process's time, the regime and the observed order."""
import sys
sys.stderr = open(snakemake.log[0], "w")
import json  # noqa: E402
import textwrap  # noqa: E402
from pathlib import Path  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import yaml  # noqa: E402

from studies import work_precision as wp  # noqa: E402

runs = snakemake.params.runs                # "sid/engine" -> [base, engine, fraction, repeat]
scenes = snakemake.params.scenes            # base -> {file, measures, reference?, bound}
plateaus = snakemake.params.plateaus        # "scene.measure" or "measure" -> {cause, size}: why and where it stops falling
expected = yaml.safe_load(open(snakemake.params.expected)) if snakemake.params.expected else {}


BASES = {b: yaml.safe_load(Path(spec["file"]).read_text()) for b, spec in scenes.items()}


def load(key, repeat):
    """meta.json, the process's time and, for the run the errors come from (repeat 0), the final state
    and the variant scene (the timing repeats are the same run: their states are not read)."""
    sid, engine = key.split("/")
    d = Path("results") / sid / engine
    meta = json.loads((d / "meta.json").read_text())
    bench = Path("results/benchmarks") / sid / f"{engine}.tsv"      # the run rule's benchmark: the whole process
    process = float(pd.read_csv(bench, sep="\t")["s"].iloc[0]) if bench.exists() else float("nan")
    if repeat or meta.get("status") != "ok" or not (d / "final.csv").exists():
        return meta, process, None, None
    return meta, process, pd.read_csv(d / "final.csv"), yaml.safe_load(Path(f"results/scenes/{sid}.yaml").read_text())


rows, values = [], {}
for key, (base, engine, fraction, repeat) in runs.items():
    meta, process, final, variant = load(key, repeat)
    n = len(variant["particles"]) // len(BASES[base]["particles"]) if variant else float("nan")
    if repeat == 0:
        values[(base, engine, fraction)] = wp.values(final, variant, n) if final is not None else None
    rows.append({"scene": base.split("_", 1)[1], "base": base, "engine": engine, "fraction": fraction,
                 "repeat": repeat, "dt": meta["dt"], "step_seconds": meta.get("step_seconds", float("nan")),
                 "process_seconds": process, "status": meta.get("status", "missing"), "n_replicas": n})
runs_df = pd.DataFrame(rows)
# timing: median over repeats; errors from repeat 0 (the repeats are the same run)
timed = (runs_df.groupby(["scene", "base", "engine", "fraction"], as_index=False)
         .agg(dt=("dt", "first"), step_seconds=("step_seconds", "median"), process_seconds=("process_seconds", "median"),
              n_repeats=("repeat", "count"), n_replicas=("n_replicas", "max"),
              status=("status", lambda s: "ok" if (s == "ok").all() else s[s != "ok"].iloc[0])))
timed["n_replicas"] = timed["n_replicas"].astype("Int64")     # from repeat 0 (the repeats' states are not read)

out = []
for base, spec in scenes.items():
    name = base.split("_", 1)[1]
    scale = wp.scales(BASES[base])
    f_ref, ref = [], None
    if spec.get("reference") == "native":
        f_ref = sorted(fr for (b, e, fr) in values if b == base and e == "native")[:2]   # the two finest
        ref = values[(base, "native", f_ref[0])]
        ref2 = values[(base, "native", f_ref[1])]
    for q in spec["measures"]:
        if ref is not None:
            exact = ref[q]
            floor = wp.errors(ref2[q], ref[q], scale[q])     # Richardson: the change between the two finest
            source = f"native at {f_ref[0]:g} x bound (converged to {floor:.2g} against {f_ref[1]:g} x bound)"
        else:
            if q not in expected.get(name, {}):
                raise SystemExit(f"error: {spec['file']}: measure {q}: no analytic answer in {snakemake.params.expected}")
            exact, floor, source = expected[name][q], 0.0, "analytic"
        g = timed[(timed["base"] == base)
                  & ~((timed["engine"] == "native") & timed["fraction"].isin(f_ref))].copy()
        for engine, ge in g.groupby("engine"):
            ge = ge.sort_values("dt", ascending=False)
            err = [wp.errors(values[(base, engine, fr)][q], exact, scale[q])
                   if values.get((base, engine, fr)) is not None else float("nan") for fr in ge["fraction"]]
            named = plateaus.get(f"{name}.{q}") or plateaus.get(q)
            size = float(named["size"]) if named else None
            regime, order, ci, level = wp.classify(ge["dt"], err, ge["status"] == "ok", floor=floor, cause_size=size)
            cause = (f"{named['cause']} (size {size:.2g})" if named and level != floor
                     else "the reference's own error" if floor > 0 else "not named")
            for (_, r), e_, reg in zip(ge.iterrows(), err, regime):
                out.append({"scene": name, "engine": engine, "measure": q, "dt": r["dt"],
                            "dt_fraction_of_bound": r["fraction"], "step_seconds": r["step_seconds"],
                            "process_seconds": r["process_seconds"], "error": e_, "regime": reg,
                            "observed_order": order, "order_ci95": ci, "plateau_level": level,
                            "plateau_cause": cause if reg == "plateau" else (
                                f"no named cause of size {level:.2g}" if reg == "stalled" else ""),
                            "reference": source,
                            "n_replicas": r["n_replicas"], "n_repeats": r["n_repeats"], "status": r["status"],
                            "primary": q == spec["measures"][0]})
df = pd.DataFrame(out)
df.to_csv(snakemake.output.table, index=False)

MARK = {"asymptotic": "o", "plateau": "s", "stalled": "D", "diverging": "v", "unstable": "x", "exact": "^"}
COLOUR = {"native": "C0", "yade": "C1", "liggghts": "C2"}
names = list(dict.fromkeys(df["scene"]))


def panel(ax, g, xcol):
    for engine, ge in g.groupby("engine"):
        ge = ge.sort_values("dt")
        y = ge["error"].clip(lower=1e-16)
        ax.loglog(ge[xcol], y, "-", color=COLOUR.get(engine), lw=1,
                  label=f"{engine}: order {ge['observed_order'].iloc[0]:.2f} ± {ge['order_ci95'].iloc[0]:.2f}"
                  if np.isfinite(ge["observed_order"].iloc[0]) else f"{engine}: no asymptotic range")
        for reg, gr in ge.groupby("regime"):
            ax.loglog(gr[xcol], gr["error"].clip(lower=1e-16), MARK[reg], color=COLOUR.get(engine),
                      mfc="none" if reg != "asymptotic" else COLOUR.get(engine), ms=5)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    lo, hi = g["error"][g["error"] > 0].min(), g["error"].max()
    if np.isfinite(lo) and hi < 10 * lo:         # a flat curve: a decade either way, not 7-digit ticks
        ax.set_ylim(lo / 10 ** 0.5, hi * 10 ** 0.5)
        ax.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())


for out_path, xcol, xlabel in ((snakemake.output.plot, "step_seconds", "stepping time reported by the engine (s)"),
                               (snakemake.output.dt_plot, "dt", "dt (s)")):
    measures = list(dict.fromkeys(df["measure"]))
    fig, axes = plt.subplots(len(names), 1 if xcol == "step_seconds" else 3,
                             figsize=(6 if xcol == "step_seconds" else 15, 3.4 * len(names)), squeeze=False)
    for i, s in enumerate(names):
        gs = df[df["scene"] == s]
        qs = list(dict.fromkeys(gs["measure"]))[: axes.shape[1]]
        for j, ax in enumerate(axes[i]):
            if j >= len(qs):
                ax.axis("off")
                continue
            g = gs[gs["measure"] == qs[j]]
            panel(ax, g, xcol)
            plateau = g[g["regime"] == "plateau"]["plateau_cause"]
            title = f"{s}: {qs[j]}" + (f" (plateau: {plateau.iloc[0]})" if len(plateau) else "")
            ax.set_title("\n".join(textwrap.wrap(title, 60)), fontsize=7.5)
            ax.set_ylabel("median relative error")
            ax.set_xlabel(xlabel)
    fig.suptitle("filled: asymptotic (in the fit), square: plateau (a named cause of its size), diamond: stalled "
                 "(no such cause), down-triangle: diverging, x: unstable, triangle: exact", fontsize=9)
    fig.tight_layout()
    fig.savefig(out_path, dpi=110)
