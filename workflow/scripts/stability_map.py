"""Stable / unstable over dt and damping for the contact types the paper's model uses, with
the predicted bound drawn over each (native engine; snakemake script).  ``params.dimensions``:
2 (the 2D engine's one-contact probes, benchmarks/probes.py) or 3 (the same contacts for spheres
and the packed FCC block against its lattice bound, benchmarks/probes3d.py)."""
import sys

sys.stderr = open(snakemake.log[0], "w")
import math  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from benchmarks import probes, probes3d  # noqa: E402

THREE_D = int(snakemake.params.dimensions) == 3
PARAMS = {"wall normal": [0.0, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0],
          "wall tangential + rotation": [0.0, 0.3, 1.0, 3.0, 10.0],
          "pair, contact + link": [0.0, 0.3, 1.0, 3.0],
          "Maxwell link": [math.inf, 10.0, 1.0, 0.1, 0.01]}
if THREE_D:
    PARAMS["FCC block"] = [0.0, 0.1, 0.3, 1.0]
FRACTIONS = np.round(np.arange(0.6, 1.45, 0.1), 2)


def probe(kind, q):
    """(stable(dt), bound) of one probe."""
    if THREE_D:
        return probes3d.PROBES[kind](q)
    make, bound = probes.PROBES[kind](q)
    return (lambda dt: probes.runs_stably(make, dt)), bound


rows = []
for kind, params in PARAMS.items():
    undamped = probe(kind, math.inf if kind == "Maxwell link" else 0.0)[1]
    for q in params:
        stable, bound = probe(kind, q)
        for frac in FRACTIONS:
            rows.append({"contact": kind, "parameter": q, "dt_over_bound": frac,
                         "dt_over_undamped_bound": frac * bound / undamped,
                         "predicted_over_undamped": bound / undamped,
                         "stable": stable(frac * bound)})
df = pd.DataFrame(rows)
df.to_csv(snakemake.output.table, index=False)
fig, axes = plt.subplots(1, len(PARAMS), figsize=(4.5 * len(PARAMS), 4.2))
for ax, kind in zip(axes, PARAMS):
    g = df[df["contact"] == kind]
    x = g["parameter"].replace(np.inf, 1e3).clip(lower=1e-2)
    ok = g["stable"]
    ax.scatter(x[ok], g["dt_over_undamped_bound"][ok], marker="o", c="tab:green", s=18, label="ran stably")
    ax.scatter(x[~ok], g["dt_over_undamped_bound"][~ok], marker="x", c="tab:red", s=18, label="blew up")
    pred = g.drop_duplicates("parameter")
    order = np.argsort(x[pred.index].to_numpy())
    ax.plot(x[pred.index].to_numpy()[order], pred["predicted_over_undamped"].to_numpy()[order], "k-",
            label="predicted bound")
    if kind == "FCC block":         # what the one-contact bound alone would have allowed
        one = [probes3d.fcc_one_contact_bound(q) / undamped for q in pred["parameter"]]
        ax.plot(x[pred.index].to_numpy()[order], np.asarray(one)[order], "k--", label="one-contact bound")
        ax.legend(fontsize=8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("tau / h0 (inf drawn at 1e3)" if kind == "Maxwell link" else
                  "damping ratio of a contact's normal dashpot (0 drawn at 0.01)" if kind == "FCC block" else
                  "damping ratio (0 drawn at 0.01)")
    ax.set_ylabel("dt / undamped bound")
    ax.set_title(kind)
    ax.grid(alpha=0.3, which="both")
axes[0].legend(fontsize=8)
fig.suptitle("Observed stability against the predicted bound, native engine, "
             + ("3D (r = 1 mm spheres; the FCC block against its lattice bound)" if THREE_D
                else "2D (r = 1 mm, sphere mass)"))
fig.tight_layout()
fig.savefig(snakemake.output.plot, dpi=120)
