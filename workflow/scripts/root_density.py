"""Root-density study (snakemake script): per run its root length density and the cut's measures, per
scene their mean and 95 % interval over the packings, the measures plotted against root length density
(straight and grown roots on one axis), and snapshots of the grown mats."""
import sys
sys.stderr = open(snakemake.log[0], "w")
import json  # noqa: E402
from pathlib import Path  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from postprocess import plots  # noqa: E402
from postprocess.analysis import summary  # noqa: E402
from postprocess.io import load_run  # noqa: E402
from postprocess.stats import mean_ci  # noqa: E402

S = snakemake.params.study
IDS = snakemake.params.scene_ids
P = int(S["packings"])
GROWN = {IDS[f] for f in S.get("grown", [])}
MEASURES = (("mean_draft", "mean draft (N per 42 mm)"), ("links_broken", "links broken in the cut"),
            ("porosity_after", "porosity of the cut zone after the cut"))

rows = []
for f, sid in IDS.items():
    for k in range(P + 1):          # 0: the scene as written (the lattice), beside; 1 ... P: pooled
        path = Path("results") / (sid if k == 0 else f"{sid}__p{k}") / "native"
        meta = json.loads((path / "meta.json").read_text())
        roots = meta.get("roots") or {}
        if roots and "root_length_density_cm_per_cm3" not in roots:
            raise SystemExit(f"error: {path}: meta.json has no root length density (a run made before it was "
                             "measured); rerun it: snakemake --forcerun run_native ...")
        row = {"scene": sid, "kind": "grown" if sid in GROWN else ("straight" if roots else "none"),
               "packing": k, "status": meta.get("status"),
               "root_length_density": float(roots.get("root_length_density_cm_per_cm3", 0.0)),
               "root_elements": int(roots.get("elements", 0)),
               "architecture": roots.get("architecture", "straight" if roots else "none"),
               "plant": roots.get("parameters", ""), "age_days": roots.get("age"),
               "cplantbox": roots.get("cplantbox", "")}
        if meta.get("status") == "ok":
            m = summary(load_run(path))
            row.update({q: m.get(q) for q, _ in MEASURES})
        rows.append(row)
runs = pd.DataFrame(rows)
runs.to_csv(snakemake.output.table, index=False)

out = []
for sid, g in runs[runs["packing"] > 0].groupby("scene", sort=False):
    r = {"scene": sid, "kind": g["kind"].iloc[0], "n_packings": int((g["status"] == "ok").sum())}
    for q in ("root_length_density", "root_elements") + tuple(q for q, _ in MEASURES):
        m, h, _ = mean_ci(pd.to_numeric(g[q], errors="coerce"))
        r[f"{q}_mean"], r[f"{q}_ci95"] = m, h
    out.append(r)
summ = pd.DataFrame(out).sort_values(["kind", "root_length_density_mean"])
summ.to_csv(snakemake.output.summary, index=False)
lines = ["| scene | kind | root length density (cm/cm^3) | root elements | mean draft (N per 42 mm of depth) | links broken | "
         "porosity after |", "|---|---|---|---|---|---|---|"]
for _, r in summ.iterrows():
    lines.append(f"| {r['scene']} | {r['kind']} | {r['root_length_density_mean']:.3g} | "
                 f"{r['root_elements_mean']:.0f} | {r['mean_draft_mean']:.3g} ± {r['mean_draft_ci95']:.2g} | "
                 f"{r['links_broken_mean']:.0f} ± {r['links_broken_ci95']:.2g} | "
                 f"{r['porosity_after_mean']:.3f} ± {r['porosity_after_ci95']:.2g} |")
lines.append(f"\n(mean ± 95 % interval over {P} packings of one kind, seeds 1-{P}: the hex lattice jittered, the grown "
             "mats regrown from another seed on each; the scene as written, packing 0, is in runs.csv, not pooled)")
Path(snakemake.output.markdown).write_text("\n".join(lines) + "\n")

fig, axes = plt.subplots(1, len(MEASURES), figsize=(5.2 * len(MEASURES), 4.2))
STYLE = {"straight": ("o", "C0", "straight 4 mm roots (20, 12, 8 mm apart)"), "none": ("D", "k", "no roots"),
         "grown": ("s", "C3", "grown mats (CPlantBox)")}
for ax, (q, label) in zip(axes, MEASURES):
    for kind, g in summ.groupby("kind"):
        mk, c, lab = STYLE[kind]
        ax.errorbar(g["root_length_density_mean"], g[f"{q}_mean"], yerr=g[f"{q}_ci95"],
                    xerr=g["root_length_density_ci95"].fillna(0), fmt=mk, color=c, capsize=3, label=lab)
        if kind == "grown":
            for _, r in g.iterrows():
                ax.annotate(r["scene"].replace("paper_real_roots_", ""), (r["root_length_density_mean"], r[f"{q}_mean"]),
                            fontsize=7, textcoords="offset points", xytext=(4, 4))
    ax.set_xlabel("root length density (cm / cm^3, in the 42 mm slab)")
    ax.set_ylabel(label)
    ax.grid(alpha=0.3)
axes[0].legend(fontsize=7)
fig.suptitle(f"mean and 95 % interval over {P} packings (seeds 1-{P})", fontsize=9)
fig.tight_layout()
fig.savefig(snakemake.output.plot, dpi=110)

grown = [sid for sid in IDS.values() if sid in GROWN]
fig, axes = plt.subplots(len(grown), 2, figsize=(11, 3.3 * len(grown)), squeeze=False)
for row, sid in zip(axes, grown):
    run = load_run(Path("results") / sid / "native")
    cut = run.snapshots[run.snapshots["stage"] == "cutting"]
    for ax, idx in zip(row, (cut["index"].iloc[0], cut["index"].iloc[len(cut) // 2])):
        plots.snapshot_panel(ax, run, idx)
        ax.set_title(f"{sid.replace('paper_real_roots_', '')}: {ax.get_title()}", fontsize=8)
fig.tight_layout()
fig.savefig(snakemake.output.snapshots, dpi=100)
