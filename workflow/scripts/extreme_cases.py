"""Named extreme cases, and what each engine does with them: refused with a message, ran stably,
or blew up (snakemake script).  Every engine is run through its real command line."""
import copy
import html
import json
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import yaml

OUT = Path("results/studies/extreme")
OUT.mkdir(parents=True, exist_ok=True)
PY = sys.executable
log = open(snakemake.log[0], "w")


def load(p):
    return yaml.safe_load(open(p))


def no_tension(d):
    for m in d["materials"].values():
        for k in ("kt", "cd", "eta_t"):
            m.pop(k, None)
    return d


def cases():
    out = {}
    d = no_tension(load("scenes/verification/table3_sphere_dt1e-5.yaml"))
    d["tangential"] = {"slider_limits": "spring", "arm": "contact_point"}    # what every engine can run
    out["Table 3, sphere mass, dt = 1e-5 s (no tension)"] = d
    d = load("scenes/small/fig09_root12_v04.yaml")
    d["materials"]["root"]["kt"] *= 10
    out["root k_t x 10 (small root-matted cut)"] = d
    d = load("scenes/verification/oblique_sliding.yaml")
    d["materials"]["wall"]["kn"] *= 100
    out["wall k_n x 100 (oblique impact)"] = d
    d = load("scenes/small/cut_no_tension.yaml")
    d["blade"]["speed"] = 5.0
    out["blade at 5 m/s (small cohesionless cut)"] = d
    d = load("scenes/verification/oblique_sliding.yaml")
    d["particles"][0]["y"] = 0.5e-3
    out["large initial overlap: 50 % of the radius"] = d
    d = load("scenes/verification/oblique_sliding.yaml")
    d["particles"][0].update(r=1e-5, y=1.0001e-5)
    out["tiny element: r = 10 um at the same dt"] = d
    return out


def outcome(cmd, out):
    t0 = time.time()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    except subprocess.TimeoutExpired:
        return "timed out (600 s)", "", 600.0
    wall = time.time() - t0
    log.write(f"$ {' '.join(cmd)}\n{p.stderr}\n")
    lines = [l for l in p.stderr.splitlines() if l.startswith(("error:", "unstable:"))]
    msg = lines[0] if lines else ""
    if p.returncode == 2:
        return "refused", msg, wall
    if p.returncode == 3:
        return "blew up (stopped, status unstable)", msg, wall
    if p.returncode != 0:
        return f"failed (exit {p.returncode})", msg or p.stderr.strip()[-200:], wall
    final = pd.read_csv(Path(out) / "final.csv")
    ts = pd.read_csv(Path(out) / "timeseries.csv")
    ke = ts["kinetic_energy"]
    if not final[["x", "y", "vx", "vy"]].map(lambda v: pd.notna(v) and abs(v) < 1e6).all().all():
        return "blew up (non-finite or runaway result, status ok)", "", wall
    if ke.max() > 100 * max(ke.iloc[0], 1e-30) and ke.iloc[0] > 0:
        return "ran, kinetic energy grew 100x (suspect)", f"max KE {ke.max():.3g} J from {ke.iloc[0]:.3g} J", wall
    return "ran stably", "", wall


rows = []
for k, (name, d) in enumerate(cases().items()):
    scene = OUT / f"case{k}.yaml"
    scene.write_text(yaml.safe_dump(d, sort_keys=False))
    # the other engines get the scene resolved as it is written (overlaps allowed): whether
    # to refuse it is their call
    relaxed = OUT / f"case{k}_resolve.yaml"
    rd = copy.deepcopy(d)
    rd.setdefault("checks", {})["initial_overlap_tolerance"] = 2.0
    relaxed.write_text(yaml.safe_dump(rd, sort_keys=False))
    resolved = OUT / f"case{k}.json"
    r = subprocess.run([PY, "-m", "native_model", "resolve", str(relaxed), "--out", str(resolved)],
                       capture_output=True, text=True)
    for eng in snakemake.params.engines:
        out = OUT / f"case{k}_{eng}"
        if eng == "native":
            cmd = [PY, "-m", "native_model", "run", str(scene), "--out", str(out), "--quiet"]
        elif r.returncode != 0:
            rows.append({"case": name, "engine": eng, "outcome": "refused (scene invalid)",
                         "message": r.stderr.strip().splitlines()[-1], "wall_seconds": 0.0})
            continue
        elif eng == "yade":
            cmd = ["yade", "-n", "-x", "yade_scripts/run_scene.py", str(resolved), "--out", str(out)]
        else:
            cmd = [PY, "-m", "liggghts_scripts", "run", str(resolved), "--out", str(out)]
        what, msg, wall = outcome(cmd, out)
        rows.append({"case": name, "engine": eng, "outcome": what, "message": msg, "wall_seconds": round(wall, 2)})
df = pd.DataFrame(rows)
df.to_csv(snakemake.output.csv, index=False)
Path(snakemake.output.html).write_text(
    "<html><head><meta charset='utf-8'><title>Extreme cases</title></head><body>"
    "<h2>Extreme cases: what each engine does</h2>"
    + df.to_html(index=False, escape=True) + "</body></html>")
