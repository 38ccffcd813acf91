"""The paper's findings over several packings (snakemake script): per comparison the mean and
95 % interval of each side and of the paired difference, and the verdict that interval supports
(postprocess/stats.py); per scene the measures a reader of the paper's Table/figures looks for."""
import sys
sys.stderr = open(snakemake.log[0], "w")
import json
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from postprocess.analysis import summary  # noqa: E402
from postprocess.io import load_run  # noqa: E402
from postprocess.stats import mean_ci, paired  # noqa: E402

F = snakemake.params.findings
IDS = snakemake.params.scene_ids
P = int(F["packings"])
out = snakemake.output


def run_id(sid, k):
    return sid if k == 0 else f"{sid}__p{k}"


def measure_runs():
    rows = []
    for f, sid in IDS.items():
        for k in range(P):
            path = Path("results") / run_id(sid, k) / "native"
            meta = json.loads((path / "meta.json").read_text())
            row = {"scene": sid, "packing": k, "status": meta.get("status")}
            if meta.get("status") == "ok":
                row.update({key: v for key, v in summary(load_run(path)).items() if key not in ("scene", "status")})
            rows.append(row)
    return pd.DataFrame(rows)


def values(runs, sid, measure):
    """The measure of scene sid on packings 0 ... P-1 (nan where the run failed or lacks it)."""
    sel = runs[runs["scene"] == sid].set_index("packing").reindex(range(P))
    if measure not in sel:
        raise SystemExit(f"error: studies.findings: measure {measure!r} is not measured on {sid}; use one of: "
                         + ", ".join(c for c in runs.columns if c not in ("scene", "packing", "status")))
    return pd.to_numeric(sel[measure], errors="coerce").to_numpy(float)


def compare(runs, c):
    a_sid = IDS[c["a"]]
    a = values(runs, a_sid, c["measure"])
    if "below" in c:
        b, b_label = np.full(P, float(c["below"])), f"{c['below']:g}"
    elif "b" in c or "measure_b" in c:
        b_sid = IDS[c.get("b", c["a"])]
        b = values(runs, b_sid, c.get("measure_b", c["measure"]))
        b_label = b_sid + (f" ({c['measure_b']})" if "measure_b" in c else "")
    else:
        raise SystemExit(f"error: studies.findings: {c['finding']!r} needs b (a scene), measure_b or below")
    r = paired(a, b, c["expect"])
    return {"finding": c["finding"], "measure": c["measure"], "a": a_sid, "b": b_label, "expect": c["expect"],
            **r, "ratio": r["a_mean"] / r["b_mean"] if r["b_mean"] else float("nan"),
            "a_values": " ".join(f"{v:.4g}" for v in a), "b_values": " ".join(f"{v:.4g}" for v in b)}


def pm(m, h):
    """mean ± half-width, the mean rounded to the interval's second significant digit."""
    if not np.isfinite(m):
        return "-"
    if not np.isfinite(h) or h <= 0:
        return f"{m:.4g}" + ("" if not np.isfinite(h) else " ± 0")
    digits = 1 - int(np.floor(np.log10(h)))
    dec = max(digits, 0)
    return f"{round(m, digits):.{dec}f} ± {round(h, digits):.{dec}f}"


def findings_markdown(table):
    lines = [f"| finding | measure | A | B | A (mean ± 95 %) | B | A − B | verdict |", "|---|---|---|---|---|---|---|---|"]
    for r in table.itertuples():
        op = ">" if r.expect == "greater" else "<"
        lines.append(f"| {r.finding} | `{r.measure}`: A {op} B | `{r.a}` | `{r.b}` | {pm(r.a_mean, r.a_ci)} | "
                     f"{pm(r.b_mean, r.b_ci)} | {pm(r.diff_mean, r.diff_ci)} | **{r.verdict}** |")
    return "\n".join(lines) + "\n"


SCENE_COLUMNS = [("n_particles", "elements"), ("packing_consolidated_height", "consolidated height (m)"),
                 ("packing_max_overlap_ratio", "max overlap / r before cut"),
                 ("max_pair_overlap_ratio", "max overlap / r in run"),
                 ("mean_draft", "mean draft (N)"), ("peak_draft", "peak draft (N)"),
                 ("link_breaks", "link breaks in cut"), ("cracks_open", "cracks open after"),
                 ("links_reformed", "re-formed"), ("clods", "clods"),
                 ("detached_elements", "detached"), ("porosity_before", "porosity before"),
                 ("porosity_after", "porosity after"), ("slump", "slump"), ("spread", "spread (m)"),
                 ("wall_seconds", "run time (s)")]


def scenes_markdown(runs):
    cols = [(k, lab) for k, lab in SCENE_COLUMNS if k in runs]
    lines = ["| scene | " + " | ".join(lab for _, lab in cols) + " |", "|---" * (len(cols) + 1) + "|"]
    for sid in IDS.values():
        sel = runs[runs["scene"] == sid]
        cells = []
        for k, _ in cols:
            m, h, _n = mean_ci(pd.to_numeric(sel[k], errors="coerce").to_numpy(float))
            cells.append(pm(m, h))
        lines.append(f"| `{sid}` | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


COLOURS = {"reproduced": "tab:green", "not reproduced": "tab:red", "inconclusive": "tab:orange"}


def plot(table, path):
    n = len(table)
    ncol = min(3, n)
    nrow = -(-n // ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.3 * nrow), squeeze=False)
    for ax, r in zip(axes.flat, table.itertuples()):
        a = np.array(r.a_values.split(), float)
        b = np.array(r.b_values.split(), float)
        for k in range(len(a)):
            ax.plot([0, 1], [a[k], b[k]], "-o", color="0.7", ms=4, lw=0.8)
        ax.errorbar([0, 1], [r.a_mean, r.b_mean], yerr=[np.nan_to_num(r.a_ci), np.nan_to_num(r.b_ci)],
                    fmt="s", color=COLOURS[r.verdict], capsize=5, ms=7)
        ax.set_xticks([0, 1], [r.a.replace("paper_", ""), r.b.replace("paper_", "")], fontsize=7)
        ax.set_xlim(-0.4, 1.4)
        ax.set_ylabel(r.measure, fontsize=8)
        ax.set_title(f"{r.finding}\n{r.verdict}", fontsize=8, color=COLOURS[r.verdict])
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.suptitle(f"grey: each of {P} packings (paired); squares: mean and 95 % interval", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)


runs = measure_runs()
runs.to_csv(out.runs, index=False)
table = pd.DataFrame([compare(runs, c) for c in F["comparisons"]])
table.to_csv(out.table, index=False)
Path(out.markdown).write_text(findings_markdown(table))
Path(out.scenes_md).write_text(scenes_markdown(runs))
plot(table, out.plot)
