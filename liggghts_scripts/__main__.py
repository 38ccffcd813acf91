"""python -m liggghts_scripts run SCENE.json --out DIR"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

from .template import deck, stl_rectangle

CAPABILITIES = json.loads((Path(__file__).parent / "capabilities.json").read_text())
SUPPORTED_LAWS = set(CAPABILITIES["laws"])
COLUMNS = ("t", "kinetic_energy", "elastic_energy", "potential_energy", "dissipated_energy",
           "external_work", "n_contacts", "n_links", "n_links_broken", "max_overlap_ratio", "stage")


def refuse(path, what, fix):
    print(f"error: {path}: {what}; {fix}", file=sys.stderr)
    sys.exit(2)


def num(v):
    return float("inf") if v == "inf" else float(v)


def fmt(v):
    if isinstance(v, str):
        return v
    if isinstance(v, int) and not isinstance(v, bool):
        return str(v)
    return "%.17g" % v


def capabilities(path, scene):
    """Refuse, with one line, what this adapter cannot express."""
    missing = [law for law in scene["laws"] if law not in SUPPORTED_LAWS]
    if missing:
        refuse(path, f"scene uses {', '.join(missing)}: this LIGGGHTS build has no breakable bonds or tension "
               "(only bond_style harmonic)", "run it on the native engine or YADE")
    if scene["mass"]["model"] != "sphere":
        refuse(path, f"mass model {scene['mass']['model']!r}: LIGGGHTS' inertia is always that of a sphere",
               "compare LIGGGHTS only on sphere-mass scenes")
    if scene.get("stages"):
        refuse(path, "staged scenes (consolidation, links, cutting) are not implemented in the LIGGGHTS "
               "adapter yet", "run the scene on native or YADE")
    moving = [p["id"] for p in scene["particles"] if p["fixed"] and (p["vx"] or p["vy"] or p["omega"])]
    if moving:
        refuse(path, f"fixed elements with a prescribed velocity (particles[{moving[0]}])",
               "give fixed elements zero velocity for LIGGGHTS")


def parse_thermo(log):
    rows, cols, reading = [], None, False
    for line in Path(log).read_text().splitlines():
        parts = line.split()
        if parts[:2] == ["Step", "Time"]:
            cols, reading = parts, True
            continue
        if reading:
            if parts and parts[0] == "Loop":
                reading = False
                continue
            try:
                rows.append(dict(zip(cols, map(float, parts))))
            except ValueError:
                continue
    return rows


def run(args):
    path = args.scene
    try:
        scene = json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        refuse(path, f"cannot read the resolved scene ({exc})", "write it with python -m native_model resolve")
    capabilities(path, scene)
    exe = shutil.which("liggghts")
    if exe is None:
        refuse(path, "the liggghts binary is not on PATH", "apt-get install liggghts (bash tools/setup.sh)")
    out = Path(args.out)
    work = out / "liggghts"
    work.mkdir(parents=True, exist_ok=True)
    types = sorted({p["material"] for p in scene["particles"]} | {w["material"] for w in scene["walls"]})
    table = {}
    for p in scene["contact_pairs"]:
        a, b = p["materials"]
        table[(a, b)] = table[(b, a)] = {k: num(p[k]) for k in ("kn", "ks", "eta_n", "eta_s", "mu")}
    for p in scene["wall_pairs"]:
        a, w = p["materials"]
        table[(a, w)] = table[(w, a)] = {k: num(p[k]) for k in ("kn", "ks", "eta_n", "eta_s", "mu")}
    for a in types:                      # wall-wall and unused pairs: any positive value
        for b in types:
            table.setdefault((a, b), {"kn": 1.0, "ks": 1.0, "eta_n": 0.0, "eta_s": 0.0, "mu": 0.0})
    rmax = max(p["r"] for p in scene["particles"])
    by_mat = {}
    for w in scene["walls"]:
        by_mat.setdefault(w["material"], []).extend(stl_rectangle(w["from"], w["to"], 3 * rmax))
    wall_files = []
    for k, (mat, facets) in enumerate(by_mat.items()):
        name = f"wall{k}.stl"
        (work / name).write_text(f"solid w{k}\n" + "".join(facets) + f"endsolid w{k}\n")
        wall_files.append((name, mat))
    dt = scene["time"]["dt"]
    steps = max(1, int(round(scene["time"]["duration"] / dt)))
    every = max(1, int(round(scene["output"]["every"] / dt)))
    (work / "in.scene").write_text(deck(scene, types, table, wall_files, dt, steps, every, ""))
    meta = {"engine": "liggghts", "engine_version": "3.8.0", "scene": scene["name"], "dt": dt, "steps": 0,
            "wall_seconds": 0.0, "n_particles": len(scene["particles"]), "status": "running",
            "laws": scene["laws"], "mass_model": "sphere", "threads": 1}
    (out / "meta.json").write_text(json.dumps(meta, indent=2))
    t0 = time.time()
    # LIGGGHTS runs as a singleton MPI process: inside a SLURM job, Open MPI would try to join the
    # job's PMIx server ("OPAL ERROR: Unreachable"), so it gets an environment without SLURM's
    env = {k: v for k, v in os.environ.items() if not k.startswith(("SLURM_", "PMI", "PMIX_", "OMPI_"))}
    proc = subprocess.run([exe, "-in", "in.scene", "-log", "log.liggghts", "-echo", "none"], cwd=work,
                          capture_output=True, text=True, env=env)
    wall = time.time() - t0
    if proc.returncode != 0 or not (work / "final.dump").exists():
        err = [l for l in (proc.stdout + proc.stderr).splitlines() if "ERROR" in l]
        meta.update(status="error", message=err[0] if err else f"liggghts exited {proc.returncode}",
                    wall_seconds=wall)
        (out / "meta.json").write_text(json.dumps(meta, indent=2))
        print(f"error: {path}: liggghts failed: {meta['message']}; see {work / 'log.liggghts'}", file=sys.stderr)
        return 1
    rows = parse_thermo(work / "log.liggghts")
    with open(out / "timeseries.csv", "w") as fh:
        fh.write(",".join(COLUMNS) + "\n")
        for r in rows:
            row = {"t": r["Step"] * dt, "kinetic_energy": r["KinEng"] + r["rke"], "elastic_energy": float("nan"),
                   "potential_energy": r["pe"], "dissipated_energy": float("nan"), "external_work": 0.0,
                   "n_contacts": int(round(r["ncont"] / 2)), "n_links": 0, "n_links_broken": 0,
                   "max_overlap_ratio": float("nan"), "stage": "run"}
            fh.write(",".join(fmt(row[c]) for c in COLUMNS) + "\n")
    lines = (work / "final.dump").read_text().splitlines()
    start = next(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS")) + 1
    atoms = sorted((l.split() for l in lines[start:]), key=lambda a: int(a[0]))
    names = {k + 1: m for k, m in enumerate(types)}
    with open(out / "final.csv", "w") as fh:
        fh.write("id,material,x,y,r,vx,vy,omega,theta,fixed\n")
        for a, p in zip(atoms, scene["particles"]):
            aid, typ, x, z, vx, vz, wy, rad = a
            fh.write(",".join([str(int(aid) - 1), names[int(typ)], x, z, rad, vx, vz, fmt(-float(wy)), "nan",
                               str(int(p["fixed"]))]) + "\n")
    meta.update(status="ok", steps=steps, wall_seconds=wall)
    (out / "meta.json").write_text(json.dumps(meta, indent=2))
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(prog="liggghts_scripts", description=__doc__)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="run a resolved scene (python -m native_model resolve)")
    r.add_argument("scene")
    r.add_argument("--out", required=True)
    r.set_defaults(fn=run)
    args = ap.parse_args(argv)
    return args.fn(args)


if __name__ == "__main__":
    sys.exit(main())
