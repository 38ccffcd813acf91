"""The paper's findings over several packings (snakemake script): per comparison the mean and
95 % interval of each side and of the paired difference over packings of one kind (the seeds 1 ... P
of the scene's generator: a hex lattice jittered, a poured block poured), the verdict that interval
supports, the two-sided p-value and the verdict after Holm's correction over the whole table, the
packings a row still inconclusive would need, and the perfect lattice's own reading beside them (never
pooled: it is not a draw of the jittered generator); per scene the measures a reader of the paper's
Table/figures looks for (postprocess/stats.py)."""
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
from postprocess.measures import run_depth  # noqa: E402
from postprocess.stats import holm, mean_ci, packings_needed, paired, verdict_at  # noqa: E402

F = snakemake.params.findings
IDS = snakemake.params.scene_ids
P = int(F["packings"])
POOLED = list(range(1, P + 1))        # seeds 1 ... P of the scene's generator; 0 is the scene as written
ALPHA, POWER = 0.05, 0.8
out = snakemake.output


def run_id(sid, k):
    return sid if k == 0 else f"{sid}__p{k}"


def measure_runs():
    rows = []
    for f, sid in IDS.items():
        for k in [0] + POOLED:
            path = Path("results") / run_id(sid, k) / "native"
            meta = json.loads((path / "meta.json").read_text())
            row = {"scene": sid, "packing": k, "status": meta.get("status"),
                   "model_depth_m": run_depth(meta)}
            if meta.get("status") == "ok":
                row.update({key: v for key, v in summary(load_run(path)).items() if key not in ("scene", "status")})
            if row["model_depth_m"]:          # the drafts per metre of blade width, beside per model depth
                for key in ("mean_draft", "peak_draft"):
                    if key in row:
                        row[f"{key}_per_m"] = row[key] / row["model_depth_m"]
            rows.append(row)
    return pd.DataFrame(rows)


def values(runs, sid, measure, packings=POOLED):
    """The measure of scene sid on the given packings (nan where the run failed or lacks it)."""
    sel = runs[runs["scene"] == sid].set_index("packing").reindex(packings)
    if measure not in sel:
        raise SystemExit(f"error: studies.findings: measure {measure!r} is not measured on {sid}; use one of: "
                         + ", ".join(c for c in runs.columns if c not in ("scene", "packing", "status")))
    return pd.to_numeric(sel[measure], errors="coerce").to_numpy(float)


def sides(runs, c, packings):
    """The two sides of comparison c on the given packings: (a values, b values, b's label)."""
    a = values(runs, IDS[c["a"]], c["measure"], packings)
    if "below" in c:
        return a, np.full(len(packings), float(c["below"])), f"{c['below']:g}"
    if "b" in c or "measure_b" in c:
        b_sid = IDS[c.get("b", c["a"])]
        b = values(runs, b_sid, c.get("measure_b", c["measure"]), packings)
        return a, b, b_sid + (f" ({c['measure_b']})" if "measure_b" in c else "")
    raise SystemExit(f"error: studies.findings: {c['finding']!r} needs b (a scene), measure_b or below")


def compare(runs, c):
    a, b, b_label = sides(runs, c, POOLED)
    r = paired(a, b, c["expect"])
    la, lb, _ = sides(runs, c, [0])
    return {"finding": c["finding"], "measure": c["measure"], "a": IDS[c["a"]], "b": b_label, "expect": c["expect"],
            **r, "ratio": r["a_mean"] / r["b_mean"] if r["b_mean"] else float("nan"),
            "lattice_a": float(la[0]), "lattice_b": float(lb[0]), "lattice_diff": float(la[0] - lb[0]),
            "a_values": " ".join(f"{v:.4g}" for v in a), "b_values": " ".join(f"{v:.4g}" for v in b)}


def corrected(table):
    """Holm's correction over every row of the table (the family: every claim it makes), the
    verdict at the adjusted p-value, and for a row inconclusive after it the packings the paired t
    test would need to decide it at the observed mean difference and spread (80 % power, two-sided,
    at alpha / m: the level Holm's first step demands of m claims)."""
    table = table.copy()
    table["p_holm"] = holm(table["p"].to_numpy(float))
    table["verdict_holm"] = [verdict_at(r.diff_mean, r.p_holm, r.expect, ALPHA) for r in table.itertuples()]
    m = int(np.isfinite(table["p"]).sum())
    table["packings_needed"] = [packings_needed(r.diff_mean, r.diff_sd, ALPHA / max(m, 1), POWER)
                                if r.verdict_holm == "inconclusive" else float("nan") for r in table.itertuples()]
    return table


def pm(m, h):
    """mean ± half-width, the mean rounded to the interval's second significant digit."""
    if not np.isfinite(m):
        return "-"
    if not np.isfinite(h) or h <= 0:
        return f"{m:.4g}" + ("" if not np.isfinite(h) else " ± 0")
    digits = 1 - int(np.floor(np.log10(h)))
    dec = max(digits, 0)
    return f"{round(m, digits):.{dec}f} ± {round(h, digits):.{dec}f}"


def pval(p):
    return "-" if not np.isfinite(p) else ("< 0.001" if p < 1e-3 else f"{p:.3f}")


def needed(r):
    if r.verdict_holm != "inconclusive":
        return ""
    n = r.packings_needed
    return "no spread or effect" if not np.isfinite(n) else (f"{int(n)}" if n <= 1000 else "> 1000")


def findings_markdown(table):
    m = int(np.isfinite(table["p"]).sum())
    lines = ["| finding | measure | A | B | A (mean ± 95 %) | B | A − B | p | verdict | Holm p | verdict (Holm) | "
             "packings to decide | lattice A − B |", "|---" * 13 + "|"]
    for r in table.itertuples():
        op = ">" if r.expect == "greater" else "<"
        lines.append(f"| {r.finding} | `{r.measure}`: A {op} B | `{r.a}` | `{r.b}` | {pm(r.a_mean, r.a_ci)} | "
                     f"{pm(r.b_mean, r.b_ci)} | {pm(r.diff_mean, r.diff_ci)} | {pval(r.p)} | {r.verdict} | "
                     f"{pval(r.p_holm)} | **{r.verdict_holm}** | {needed(r)} | {r.lattice_diff:.4g} |")
    lines.append(f"\nOver {P} packings of one kind (seeds 1-{P} of each scene's generator: the hex lattice jittered "
                 f"by {F.get('jitter', 0.05):g} of the radius, a poured block poured); p two-sided (paired t); Holm's "
                 f"step-down correction over the table's {m} claims; packings to decide: the paired t test's "
                 f"{POWER:.0%} power at the observed difference and spread, at {ALPHA:g} / {m} (Holm's first step); "
                 "lattice A − B: the scene as written (the perfect lattice, or the poured seed 0), run beside the "
                 "others and not pooled with them.")
    return "\n".join(lines) + "\n"


SCENE_COLUMNS = [("n_particles", "elements"), ("packing_consolidated_height", "consolidated height (m)"),
                 ("packing_max_overlap_ratio", "max overlap / r before cut"),
                 ("max_pair_overlap_ratio", "max overlap / r in run"),
                 ("cut_mean_overlap_soil_soil", "soil-soil overlap / r mid-cut: mean"),
                 ("cut_max_overlap_soil_soil", "max"),
                 ("cut_mean_overlap_root_root", "root-root overlap / r mid-cut: mean"),
                 ("cut_max_overlap_root_root", "max"),
                 ("mean_draft", "mean draft (N per 42 mm of depth)"), ("mean_draft_per_m", "mean draft (N/m of width)"),
                 ("peak_draft", "peak draft (N per 42 mm of depth)"),
                 ("links_broken", "links broken in the cut"), ("cracks_open", "cracks open after"),
                 ("links_reformed", "re-formed"), ("clods", "clods"),
                 ("detached_elements", "detached"), ("porosity_before", "porosity before"),
                 ("porosity_after", "porosity after"), ("slump", "slump"), ("spread", "spread (m)"),
                 ("wall_seconds", "run time (s)")]


def scenes_markdown(runs):
    cols = [(k, lab) for k, lab in SCENE_COLUMNS if k in runs]
    lines = ["| scene | " + " | ".join(lab for _, lab in cols) + " |", "|---" * (len(cols) + 1) + "|"]
    for sid in IDS.values():
        sel = runs[(runs["scene"] == sid) & runs["packing"].isin(POOLED)]
        cells = []
        for k, _ in cols:
            m, h, _n = mean_ci(pd.to_numeric(sel[k], errors="coerce").to_numpy(float))
            cells.append(pm(m, h))
        lines.append(f"| `{sid}` | " + " | ".join(cells) + " |")
    lines.append(f"\n(mean ± 95 % interval over seeds 1-{P}; the scene as written, packing 0, is in runs.csv)")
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
        ax.plot([0, 1], [r.lattice_a, r.lattice_b], ":", marker="x", color="k", ms=6, lw=0.8)
        ax.errorbar([0, 1], [r.a_mean, r.b_mean], yerr=[np.nan_to_num(r.a_ci), np.nan_to_num(r.b_ci)],
                    fmt="s", color=COLOURS[r.verdict_holm], capsize=5, ms=7)
        ax.set_xticks([0, 1], [r.a.replace("paper_", ""), r.b.replace("paper_", "")], fontsize=7)
        ax.set_xlim(-0.4, 1.4)
        ax.set_ylabel(r.measure, fontsize=8)
        ax.set_title(f"{r.finding}\n{r.verdict} (Holm: {r.verdict_holm})", fontsize=8, color=COLOURS[r.verdict_holm])
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.suptitle(f"grey: each of {P} jittered (or poured) packings, paired; squares: their mean and 95 % interval, "
                 "coloured by the verdict after Holm's correction; black x: the scene as written (lattice), not pooled",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)


runs = measure_runs()
runs.to_csv(out.runs, index=False)
table = corrected(pd.DataFrame([compare(runs, c) for c in F["comparisons"]]))
table.to_csv(out.table, index=False)
Path(out.markdown).write_text(findings_markdown(table))
Path(out.scenes_md).write_text(scenes_markdown(runs))
plot(table, out.plot)
