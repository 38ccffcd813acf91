"""All scenes' metrics: the full table (csv) and, for a reader, one styled table per kind of scene
(html): the quantities that matter for that kind only, 3-4 significant digits, units, the tolerance
of each comparison and a pass / fail mark, a link to the scene's figure (snakemake script).

Kinds and their comparisons (the tolerances are the test suite's):
  verification (an analytic answer): final velocities against it, 5e-3 of the velocity scale (1e-2 for
      rolling: tests/test_crosscheck.py), and against native within 1 %;
  cut (a blade): mean and peak draft, links broken; against native on the mean draft within 10 %, a
      tolerance the tests apply to the mean of six packings: on one packing the cut is chaotic (a
      0.1 % change of dt moves a small cut's draft by up to 16 %), so the mark there is "info";
  other scenes (settling, flows): the energy budget's residual and the overlaps.
"""
import sys
sys.stderr = open(snakemake.log[0], "w")
import html
import math
from pathlib import Path

import pandas as pd

frames = []
for path in snakemake.input:
    scene = Path(path).parent.name
    df = pd.read_csv(path)
    df.insert(0, "scene", scene)
    frames.append(df)
table = pd.concat(frames, ignore_index=True)
table.to_csv(snakemake.output.csv, index=False)
skipped = snakemake.params.skipped
failed = table[table["status"].isin(["failed", "unstable"])] if "status" in table else table.iloc[:0]


def num(v, digits=4):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, (int,)) or (isinstance(v, float) and v.is_integer() and abs(v) < 1e6):
        return f"{int(v)}"
    return f"{v:.{digits}g}"


def mark(ok):
    if ok is None:
        return "<td class='info'>info</td>"
    return "<td class='pass'>pass</td>" if ok else "<td class='fail'>FAIL</td>"


def get(r, k):
    v = r.get(k)
    return None if v is None or (isinstance(v, float) and math.isnan(v)) else v


def kind(g):
    if g["scene"].iloc[0].startswith("verification_") and "error_vx" in g and g["error_vx"].notna().any():
        return "verification"
    if "mean_draft" in g and g["mean_draft"].notna().any():
        return "cut"
    return "other"


SECTIONS = {
    "verification": ("Verification scenes: analytic answers",
                     ["final v_x (m/s)", "final v_y (m/s)", "final omega (rad/s)", "error vs analytic",
                      "tolerance", "", "vs native (largest)", "tolerance", "", "energy residual"]),
    "cut": ("Blade cuts", ["mean draft (N; 2D: per depth)", "peak draft (N; 2D: per depth)", "links broken", "mean draft / native", "tolerance", "",
                           "wall time (s)"]),
    "other": ("Other scenes", ["energy residual", "max overlap / r", "coordination", "links broken", "wall time (s)"]),
}


def verification_cells(r, ref):
    tol = 1e-2 if r["scene"].endswith("rolling") else 5e-3
    err = max(get(r, f"error_{k}") or 0.0 for k in ("vx", "vy", "omega"))
    cells = [num(get(r, "final_vx")), num(get(r, "final_vy")), num(get(r, "final_omega"))]
    cells = [f"<td>{c}</td>" for c in cells] + [f"<td>{err:.2e}</td>", f"<td>{tol:g}</td>", mark(err <= tol)]
    if ref is None or r["engine"] == "native":
        return cells + ["<td>-</td><td>-</td><td></td>", energy_cell(r)]
    scale = max(abs(ref["final_vx"]), abs(ref["final_vy"]), 1e-9)
    dev = max(abs(r[f"final_{k}"] - ref[f"final_{k}"]) / max(abs(ref[f"final_{k}"]), 1e-2 * scale) for k in ("vx", "vy"))
    return cells + [f"<td>{dev:.2e}</td>", "<td>1 %</td>", mark(dev <= 1e-2), energy_cell(r)]


def cut_cells(r, ref):
    cells = [f"<td>{num(get(r, 'mean_draft'))}</td>", f"<td>{num(get(r, 'peak_draft'))}</td>",
             f"<td>{num(get(r, 'n_links_broken'))}</td>"]
    if ref is None or r["engine"] == "native" or not get(ref, "mean_draft"):
        cells += ["<td>-</td><td>-</td><td></td>"]
    else:
        cells += [f"<td>{r['mean_draft'] / ref['mean_draft']:.3f}</td>", "<td>10 % (mean of 6 packings)</td>",
                  mark(None)]
    return cells + [f"<td>{num(get(r, 'wall_seconds'), 3)}</td>"]


def energy_cell(r):
    """The budget's residual, and beside it native's warning: the dt that closes it within 1 %."""
    close = get(r, "energy_closes_at_dt")
    text = num(get(r, "energy_residual"), 3)
    if close:
        text += f" <span class='fail'>(over 1 %: dt &le; {close:.2g} s closes it; meta.json warnings)</span>"
    return f"<td>{text}</td>"


def other_cells(r, ref):
    return [energy_cell(r)] + [f"<td>{num(get(r, k), 3)}</td>" for k in ("max_overlap_ratio", "coordination_number",
                                                                            "n_links_broken", "wall_seconds")]


CELLS = {"verification": verification_cells, "cut": cut_cells, "other": other_cells}
STYLE = """
body{font:14px/1.4 system-ui,sans-serif;margin:1.5em;max-width:80em;color:#222}
table{border-collapse:collapse;margin:.5em 0 1.5em} th,td{padding:3px 9px;border-bottom:1px solid #ddd;text-align:right}
th{background:#f3f3f3;font-weight:600} td:first-child,td:nth-child(2),th:first-child,th:nth-child(2){text-align:left}
.pass{color:#1a7f37;font-weight:600} .fail{color:#b00;font-weight:700} .info{color:#777}
.failed{color:#b00;font-weight:bold} caption{caption-side:top;text-align:left;color:#555;padding:.3em 0}
"""
lines = ["<!DOCTYPE html><html><head><meta charset='utf-8'><title>Agreement across engines</title>",
         f"<style>{STYLE}</style></head><body>",
         "<h1>Every scene on every engine that can express it</h1>",
         "<p>One table per kind of scene, with the quantities that matter for it. Tolerances are the test "
         "suite's; a blade cut on one packing is chaotic, so its comparison with native is shown, not judged. "
         "The full table with every column: <a href='summary.csv'>summary.csv</a>.</p>"]
if len(failed):
    lines += [f"<p class='failed'>{len(failed)} run(s) did not finish: "
              + "; ".join(html.escape(f"{r.scene} on {r.engine} ({r.status}: {getattr(r, 'message', '') or ''})")
                          for r in failed.itertuples()) + "</p>"]
by_kind = {}
for scene, g in table.groupby("scene", sort=False):
    by_kind.setdefault(kind(g), []).append((scene, g))
for k in ("verification", "cut", "other"):
    if k not in by_kind:
        continue
    title, heads = SECTIONS[k]
    lines.append(f"<h2>{title}</h2><table class='kind-{k}'>")
    lines.append("<tr><th>scene</th><th>engine</th><th>status</th>" + "".join(f"<th>{h}</th>" for h in heads)
                 + "<th>figure</th></tr>")
    for scene, g in by_kind[k]:
        nat = g[g["engine"] == "native"]
        ref = nat.iloc[0].to_dict() if len(nat) and nat.iloc[0].get("status") == "ok" else None
        for _, r in g.iterrows():
            r = r.to_dict()
            fig = f"{scene}/overview.png"
            ok = r.get("status") == "ok"
            body = CELLS[k](r, ref) if ok else [f"<td colspan='{len(heads)}'>{html.escape(str(r.get('message', '')))}</td>"]
            lines.append(f"<tr><td>{html.escape(scene)}</td><td>{html.escape(r['engine'])}</td>"
                         f"<td class='{'pass' if ok else 'fail'}'>{html.escape(str(r.get('status')))}</td>"
                         + "".join(body) + f"<td><a href='{html.escape(fig)}'>overview</a></td></tr>")
    lines.append("</table>")
notes = [f"<li>{html.escape(s)}: {html.escape(e)} not run ({html.escape(why)})</li>"
         for s, d in skipped.items() for e, why in d.items()]
if notes:
    lines += ["<h2>Left out (the engine cannot express the scene)</h2><ul>"] + notes + ["</ul>"]
lines.append("</body></html>")
Path(snakemake.output.html).write_text("\n".join(lines))
