"""The cut against the earthmoving equation (snakemake script): for each sweep of the blade depth,
the DEM's draft per depth (mean and 95 % interval over the packings) beside the equation with that
soil's lab readings (soil_lab/theory.py); the fitted exponent of draft against depth, DEM and theory;
a table (CSV, Markdown) and a plot.  The theory's 95 % band is that of the drafts over joint bootstrap
draws of the lab's readings (the tests resampled within each stress, phi and c refitted together:
soil_lab.theory.reading_draws), not the corners of their separate intervals; the ratio DEM / theory
has the interval of the DEM's mean (its t over the packings) drawn against those draws
(soil_lab.theory.ratio_interval).

The DEM's draft is its mean while the theory's failure wedge still fits in the block: from 5 % of
the block's length past its edge (or the blade's first touch of the soil, if later) until the soil ahead of the blade is shorter than the wedge's
reach d cot(beta) (the block is finite and its far side free; past that point the soil ahead is
pushed off as a whole and the draft falls away, measured).  The whole-cut mean draft of the sweep
is kept beside it (dem_whole_cut_draft)."""
import sys
sys.stderr = open(snakemake.log[0], "w")
import json
import math

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from postprocess.analysis import cutting_window  # noqa: E402
from postprocess.io import load_run  # noqa: E402
from postprocess.stats import mean_ci, t975  # noqa: E402
from soil_lab.fit import shown  # noqa: E402
from soil_lab.theory import (blade_force, central, depth_exponent, draft_band, ratio_interval,  # noqa: E402
                             reading_draws, theory_drafts)

KEY = "blade.depth"
DRAWS = 2000          # bootstrap draws of the lab's readings for the theory's 95 % band
NARROW = 0.025        # m: the paper's blade width (its draft in plane strain is per-m x this)


def theory_draft(lab, g, depth):
    """The equation's draft (N) at this depth with the lab's readings (their point values; the band
    comes from joint draws of them: soil_lab.theory.draft_band)."""
    def pick(key, default=0.0):
        v = lab.get(key)
        return default if v is None else v["value"]
    gamma = pick("bulk_density") * g
    if lab["links"]:
        phi, c = pick("friction_angle_deg"), max(pick("cohesion_pa"), 0.0)
        delta, c_a = pick("wall_friction_angle_deg"), max(pick("wall_adhesion_pa"), 0.0)
    else:              # no links, no tension: the lines through the origin (the secant angles)
        phi, c = pick("friction_angle_c0_deg"), 0.0
        delta, c_a = pick("wall_friction_angle_c0_deg"), 0.0
    phi, delta = min(max(phi, 0.0), 89.0), min(max(delta, 0.0), 89.0)
    return blade_force(depth, gamma, phi, c, delta, c_a, width=lab["depth_m"])


def inputs(lab, g):
    """The readings the equation took (the lines through the origin for a soil without links)."""
    c0 = not lab["links"]
    return {"basis": "c = 0, c_a = 0 (no links: secant angles)" if c0 else "lab phi, c, delta, c_a",
            "phi_deg": lab["friction_angle_c0_deg" if c0 else "friction_angle_deg"]["value"],
            "c_pa": 0.0 if c0 else lab["cohesion_pa"]["value"],
            "delta_deg": lab["wall_friction_angle_c0_deg" if c0 else "wall_friction_angle_deg"]["value"],
            "c_a_pa": 0.0 if c0 else lab["wall_adhesion_pa"]["value"],
            "gamma_n_m3": lab["bulk_density"]["value"] * g}


def wedge_draft(run_dir, depth, beta_deg):
    """Mean draft (N) while the blade's front is between 5 % of the block past its edge (or its first
    touch of the soil, if later: a block without tension slumps back from its edge once the container's
    side is gone) and the point where the soil ahead is shorter than the wedge's reach; nan when the
    blade meets no soil in that window.  Also the window's end (m)."""
    run = load_run(run_dir)
    reach = depth / math.tan(math.radians(beta_deg))
    w = cutting_window(run, 0.05, ahead=reach)
    blk = run.meta["block"]
    touching = np.flatnonzero(w["blade_fx"].to_numpy() != 0.0)
    w = w.iloc[touching[0]:] if len(touching) else w.iloc[:0]
    return (float(-w["blade_fx"].mean()) if len(w) else math.nan), blk["origin"][0] + blk["size"][0] - reach


rows, exps = [], []
fig, ax = plt.subplots(figsize=(7, 4.5))
for k, (sweep, summ_f, table_f, lab_f, g) in enumerate(zip(snakemake.params.sweeps, snakemake.input.summaries,
                                                           snakemake.input.tables, snakemake.input.labs,
                                                           snakemake.params.gravity)):
    lab = json.loads(open(lab_f).read())
    draws = reading_draws(lab, DRAWS, seed=0)       # joint: phi and c (and delta, c_a) refitted together
    summ = pd.read_csv(summ_f).sort_values(KEY)
    table = pd.read_csv(table_f)
    label = f"{sweep} ({lab['material']}, {'linked' if lab['links'] else 'no links'})"
    per_run = []
    for sid, d in snakemake.params.variants[sweep].items():
        th = theory_draft(lab, g, d)
        f, end = wedge_draft(f"results/{sid}/native", d, th["beta_deg"])
        per_run.append({"depth": d, "draft": f, "window_end": end})
    per_run = pd.DataFrame(per_run)
    dem = []
    for _, r in summ.iterrows():
        d = float(r[KEY])
        th = theory_draft(lab, g, d)
        th_draws = theory_drafts(lab, g, d, draws)
        lo, hi = central(th_draws)
        sel = per_run[np.isclose(per_run["depth"], d)]
        mean, ci, n = mean_ci(sel["draft"].tolist())
        r_lo, r_hi = ratio_interval(sel["draft"].tolist(), th_draws)
        dem.append((d, mean, ci))
        rows.append({"sweep": sweep, "depth": d, "n_seeds": n, "dem_draft": mean, "dem_ci95": ci,
                     "model_depth_m": lab["depth_m"], "dem_draft_per_m": mean / lab["depth_m"],
                     "dem_ci95_per_m": ci / lab["depth_m"], "theory_draft_per_m": th["draft"] / lab["depth_m"],
                     "window_end_x": float(sel["window_end"].iloc[0]),
                     "dem_whole_cut_draft": r["mean_draft_mean"], "dem_whole_cut_ci95": r["mean_draft_ci95"],
                     "theory_draft": th["draft"], "theory_low": lo, "theory_high": hi,
                     "dem_over_theory": mean / th["draft"], "dem_over_theory_low": r_lo,
                     "dem_over_theory_high": r_hi, "failure_plane_deg": th["beta_deg"],
                     **inputs(lab, g)})
    ok = per_run[np.isfinite(per_run["draft"]) & (per_run["draft"] > 0)]
    b, se = depth_exponent(ok["depth"], ok["draft"]) if len(ok) >= 2 else (math.nan, math.nan)
    half = t975(len(ok) - 2) * se if len(ok) > 2 else math.nan
    depths = np.linspace(summ[KEY].min(), summ[KEY].max(), 30)
    th = [theory_draft(lab, g, d)["draft"] for d in depths]
    bt, _ = depth_exponent(depths, th)
    exps.append({"sweep": sweep, "dem_exponent": b, "dem_exponent_ci95": half, "theory_exponent": bt,
                 "runs": len(ok)})
    dem = pd.DataFrame(dem, columns=["depth", "mean", "ci"])
    col = f"C{k}"
    ax.errorbar(dem["depth"] * 1e3, dem["mean"], yerr=dem["ci"].fillna(0), fmt="o",
                color=col, capsize=4, label=f"DEM {label}: depth^{b:.2f} +- {half:.2f}")
    ax.plot(ok["depth"] * 1e3, ok["draft"], ".", color=col, alpha=0.35, ms=4)
    ax.plot(summ[KEY] * 1e3, summ["mean_draft_mean"], "x", color=col, ms=6, alpha=0.6)
    ax.plot(depths * 1e3, th, "-", color=col, label=f"theory: depth^{bt:.2f}")
    band = np.array([draft_band(lab, g, d, draws) for d in depths])
    ax.fill_between(depths * 1e3, band[:, 0], band[:, 1], color=col, alpha=0.12, lw=0)
ax.plot([], [], "kx", alpha=0.6, label="DEM, whole-cut mean (the wedge no longer fits)")
ax.set(xlabel="blade depth (mm)", ylabel="mean draft (N per model depth)",
       title="DEM draft against the earthmoving equation (lab phi, c, delta, c_a, gamma)")
ax.grid(alpha=0.3)
ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(snakemake.output.plot, dpi=130)

out = pd.DataFrame(rows)
out.to_csv(snakemake.output.table, index=False)
ex = pd.DataFrame(exps)
ex.to_csv(snakemake.output.exponents, index=False)
lines = ["| sweep | depth (mm) | DEM draft while the wedge fits (N) | whole-cut mean (N) | theory (N) [95 %, joint draws] "
         "| DEM / theory [95 %] |", "|---|---|---|---|---|---|"]
for r in rows:
    lines.append(f"| {r['sweep']} | {1e3 * r['depth']:.0f} | {r['dem_draft']:.3g} +- {r['dem_ci95']:.2g} "
                 f"({r['n_seeds']} packings) | {r['dem_whole_cut_draft']:.3g} +- {r['dem_whole_cut_ci95']:.2g} "
                 f"| {r['theory_draft']:.3g} [{r['theory_low']:.3g}, {r['theory_high']:.3g}] "
                 f"| {r['dem_over_theory']:.2f} [{r['dem_over_theory_low']:.2f}, {r['dem_over_theory_high']:.2f}] |")
lines += ["", f"The same drafts per metre of blade width (a 2D force is spread over the model's depth, "
          f"{1e3 * rows[0]['model_depth_m']:g} mm here), and what a {1e3 * NARROW:g} mm blade would draw if the soil "
          "failed in plane strain across its width only (a narrow tine draws more: the soil fails to its sides too, "
          "the crescent of Godwin and Spoor, which a 2D slice cannot show):", "",
          f"| sweep | depth (mm) | DEM draft (N/m) | theory (N/m) | {1e3 * NARROW:g} mm blade, plane strain: DEM (N) |",
          "|---|---|---|---|---|"] if rows else []
for r in rows:
    lines.append(f"| {r['sweep']} | {1e3 * r['depth']:.0f} | {r['dem_draft_per_m']:.4g} +- {r['dem_ci95_per_m']:.2g} "
                 f"| {r['theory_draft_per_m']:.4g} | {NARROW * r['dem_draft_per_m']:.3g} +- {NARROW * r['dem_ci95_per_m']:.2g} |")
lines += ["", "| sweep | draft ~ depth^b: DEM b (95 %) | theory b |", "|---|---|---|"]
for e in exps:
    lines.append(f"| {e['sweep']} | {e['dem_exponent']:.2f} +- {e['dem_exponent_ci95']:.2f} ({e['runs']} runs) "
                 f"| {e['theory_exponent']:.2f} |")
open(snakemake.output.md, "w").write("\n".join(lines) + "\n")

READINGS = [("friction_angle_deg", "friction angle, peak (deg)", ".1f"), ("cohesion_pa", "cohesion, peak (Pa)", ".0f"),
            ("friction_angle_c0_deg", "friction angle, line through 0 (deg)", ".1f"),
            ("friction_angle_residual_deg", "friction angle, residual (deg)", ".1f"),
            ("cohesion_residual_pa", "cohesion, residual (Pa)", ".0f"),
            ("tensile_strength_pa", "tensile strength (Pa)", ".0f"), ("bulk_density", "bulk density (kg/m^3)", ".0f"),
            ("young_modulus_pa", "Young's modulus E50 (Pa)", ".3g"),
            ("wall_friction_angle_deg", "soil-blade friction angle (deg)", ".1f"),
            ("wall_adhesion_pa", "soil-blade adhesion (Pa)", ".0f"),
            ("wall_friction_angle_c0_deg", "soil-blade angle, line through 0 (deg)", ".1f")]
labs = [json.loads(open(f).read()) for f in snakemake.input.labs]
head = "| reading | " + " | ".join(f"{s} ({l['material']}, {'linked' if l['links'] else 'no links'})"
                                  for s, l in zip(snakemake.params.sweeps, labs)) + " |"
lines = [head, "|---|" + "---|" * len(labs)]
for key, name, fmt in READINGS:
    cells = []
    for lab in labs:
        v = lab.get(key)
        if v is None:
            cells.append("-")
            continue
        cells.append(shown(v, fmt) if v["n"] else f"{v['value']:{fmt}}")
    lines.append(f"| {name} | " + " | ".join(cells) + " |")
lines.append("")
lines.append("Lab runs: " + "; ".join(f"{s}: {len(l['tests']['biaxial'])} biaxial, {len(l['tests']['tension'])} tension, "
                                      f"{len(l['tests']['interface'])} interface tests in {l['wall_seconds']:.0f} s"
                                      for s, l in zip(snakemake.params.sweeps, labs)) + ".")
open(snakemake.output.lab_md, "w").write("\n".join(lines) + "\n")
