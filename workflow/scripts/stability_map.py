"""Stable / unstable over dt and damping for the contact types the paper's model uses, with
the predicted bound drawn over each (native engine; snakemake script)."""
import sys

sys.stderr = open(snakemake.log[0], "w")
import math  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from benchmarks import probes  # noqa: E402

PARAMS = {"wall normal": [0.0, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0],
          "wall tangential + rotation": [0.0, 0.3, 1.0, 3.0, 10.0],
          "pair, contact + link": [0.0, 0.3, 1.0, 3.0],
          "Maxwell link": [math.inf, 10.0, 1.0, 0.1, 0.01]}
FRACTIONS = np.round(np.arange(0.6, 1.45, 0.1), 2)
rows = []
for kind, params in PARAMS.items():
    undamped = probes.PROBES[kind](math.inf if kind == "Maxwell link" else 0.0)[1]
    for q in params:
        make, bound = probes.PROBES[kind](q)
        for frac in FRACTIONS:
            rows.append({"contact": kind, "parameter": q, "dt_over_bound": frac,
                         "dt_over_undamped_bound": frac * bound / undamped,
                         "predicted_over_undamped": bound / undamped,
                         "stable": probes.runs_stably(make, frac * bound)})
df = pd.DataFrame(rows)
df.to_csv(snakemake.output.table, index=False)
fig, axes = plt.subplots(1, 4, figsize=(18, 4.2))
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
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("tau / h0 (inf drawn at 1e3)" if kind == "Maxwell link" else "damping ratio (0 drawn at 0.01)")
    ax.set_ylabel("dt / undamped bound")
    ax.set_title(kind)
    ax.grid(alpha=0.3, which="both")
axes[0].legend(fontsize=8)
fig.suptitle("Observed stability against the predicted bound, native engine (r = 1 mm, sphere mass)")
fig.tight_layout()
fig.savefig(snakemake.output.plot, dpi=120)
