"""python -m liggghts_scripts run SCENE.json --out DIR"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

from .deck3d import deck3
from .template import base_commands, blade_commands, deck, stl, staged_deck

ROOT = Path(__file__).resolve().parent.parent
from engine_rules.adapter_io import fmt, num, refuse  # noqa: E402  (the rules every engine shares)
from engine_rules.options import option_problem  # noqa: E402
from engine_rules.placement import base_elements, blade_start, cutting_duration  # noqa: E402
from engine_rules.units import FINAL_COLUMNS, FINAL_COLUMNS_3D, out_of_plane_depth, units_block  # noqa: E402

CAPABILITIES = json.loads((Path(__file__).parent / "capabilities.json").read_text())
SUPPORTED_LAWS = set(CAPABILITIES["laws"])
COLUMNS = ("t", "kinetic_energy", "elastic_energy", "potential_energy", "dissipated_energy",
           "external_work", "n_contacts", "n_links", "n_links_broken", "max_overlap_ratio", "stage")
BLADE_COLUMNS = ("blade_x", "blade_y", "blade_fx", "blade_fy")
STAGE_KINDS = ("consolidation", "form_links", "settle", "cutting")


def capabilities(path, scene):
    """Refuse, with one line, what this adapter cannot express."""
    if scene.get("dimensions", 2) not in CAPABILITIES["dimensions"]:
        refuse(path, f"dimensions {scene['dimensions']!r} is not one this adapter runs", "give a 2D or 3D scene")
    missing = [law for law in scene["laws"] if law not in SUPPORTED_LAWS]
    if missing:
        refuse(path, f"scene uses {', '.join(missing)}: this LIGGGHTS build has no breakable bonds or tension "
               "(only bond_style harmonic)", "run it on the native engine or YADE")
    if scene["mass"]["model"] != "sphere":
        refuse(path, f"mass model {scene['mass']['model']!r}: LIGGGHTS' inertia is always that of a sphere",
               "compare LIGGGHTS only on sphere-mass scenes")
    why = option_problem(scene, CAPABILITIES)
    if why:
        refuse(path, f"LIGGGHTS cannot run this scene: {why}", "run it on the native engine")
    for k, st in enumerate(scene.get("stages") or ()):
        if st["kind"] not in STAGE_KINDS:
            refuse(path, f"stages[{k}].kind {st['kind']!r} is not known to the LIGGGHTS adapter",
                   f"use one of {', '.join(STAGE_KINDS)}")
    if scene.get("blade") and scene["blade"].get("ramp", 0.0) > 0:
        refuse(path, "blade.ramp > 0: the LIGGGHTS adapter moves the blade at constant speed (move/mesh linear)",
               "set blade.ramp: 0 for a LIGGGHTS cross-check")
    if scene.get("dimensions", 2) == 3:
        moving = [p["id"] for p in scene["particles"]
                  if p["fixed"] and (p["vx"] or p["vy"] or p["vz"] or any(p["omega"]))]
    else:
        moving = [p["id"] for p in scene["particles"] if p["fixed"] and (p["vx"] or p["vy"] or p["omega"])]
    if moving:
        refuse(path, f"fixed elements with a prescribed velocity (particles[{moving[0]}])",
               "give fixed elements zero velocity for LIGGGHTS")


THERMO_NAMES = ("Step", "Time", "KinEng", "rke", "ncont", "pe", "blade_fx", "blade_fz")  # template.THERMO


def parse_thermo(log):
    """The thermo blocks of the log, one per ``run``: [[{column: value}]], columns named by their
    position in the deck's thermo_style (LIGGGHTS truncates long headers)."""
    blocks, reading = [], False
    for line in Path(log).read_text().splitlines():
        parts = line.split()
        if parts[:2] == ["Step", "Time"]:
            reading = True
            blocks.append([])
            continue
        if reading:
            if parts and parts[0] == "Loop":
                reading = False
                continue
            try:
                blocks[-1].append(dict(zip(THERMO_NAMES, map(float, parts))))
            except ValueError:
                continue
    return blocks


def loop_seconds(log):
    """LIGGGHTS' own timer: the sum of its "Loop time of T on N procs for S steps" lines, one per run."""
    total = 0.0
    for line in Path(log).read_text().splitlines():
        if line.startswith("Loop time of "):
            total += float(line.split()[3])
    return total


def read_dump(path):
    """[(id, type, x, z, vx, vz, omegay, radius)] sorted by id, from a write_dump of the deck."""
    lines = Path(path).read_text().splitlines()
    start = next(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS")) + 1
    return sorted((l.split() for l in lines[start:]), key=lambda a: int(a[0]))


def stage(args):
    """Called by the deck through LIGGGHTS' shell: prints the commands of a state-dependent stage
    and writes what it decided to stage<k>.json (for meta.json)."""
    scene = json.loads(Path(args.scene).read_text())
    block, work = scene["block"], Path(args.dump).resolve().parent
    atoms = read_dump(args.dump)
    base_file = work / "base.json"
    base = set(json.loads(base_file.read_text())) if base_file.exists() else set()
    elements = [(float(a[2]), float(a[3]), float(a[7]), p["fixed"] or k in base)
                for k, (a, p) in enumerate(zip(atoms, scene["particles"]))]
    types = material_types(scene)
    info = {}
    if args.kind == "form_links":
        ids = base_elements(elements, block) if block.get("fixed_base") else []
        base_file.write_text(json.dumps(ids))
        cmds = base_commands(scene, int(args.index), ids)
        info.update(links_formed=0, fixed_base_elements=len(ids))
    else:
        bl = scene["blade"]
        top, tip_y, front, pts = blade_start(elements, block, bl)
        rmax = max(p["r"] for p in scene["particles"])
        (work / "blade.stl").write_text(stl("blade", [(pts[k], pts[(k + 1) % len(pts)]) for k in range(len(pts))], 3 * rmax))
        cmds = blade_commands(scene, int(args.index), types.index(bl["material"]) + 1, bl["speed"])
        info.update(blade_x0=front, tip_y=tip_y, surface=top)
    (work / f"stage{args.index}.json").write_text(json.dumps(info))
    print("\n".join(cmds))
    return 0


def material_types(scene):
    """LIGGGHTS atom types 1..n: the scene's element and wall materials, sorted."""
    return sorted({p["material"] for p in scene["particles"]} | {w["material"] for w in scene["walls"]})


def write_timeseries(out, scene, blocks, kinds, work, dt):
    """timeseries.csv from the thermo blocks (one per run, its stage kind in ``kinds``): a row at each
    output step of each stage and one at the end, as the native engine writes them."""
    blade = bool(scene.get("blade")) and "cutting" in kinds
    cols = COLUMNS + (BLADE_COLUMNS if blade else ())
    with open(out / "timeseries.csv", "w") as fh:
        fh.write(",".join(cols) + "\n")
        for b, (rows, kind) in enumerate(zip(blocks, kinds)):
            last = b == len(blocks) - 1
            cut = None
            if kind == "cutting":
                info = json.loads((work / f"stage{stage_index(scene, b)}.json").read_text())
                step0 = rows[0]["Step"]
                cut = {"x0": info["blade_x0"], "y": info["tip_y"], "prev": (step0, 0.0, 0.0)}
            for k, r in enumerate(rows if last else rows[:-1]):
                row = {"t": r["Step"] * dt, "kinetic_energy": r["KinEng"] + r["rke"],
                       "elastic_energy": float("nan"), "potential_energy": r["pe"],
                       "dissipated_energy": float("nan"), "external_work": float("nan") if blade else 0.0,
                       "n_contacts": int(round(r["ncont"] / 2)), "n_links": 0, "n_links_broken": 0,
                       "max_overlap_ratio": float("nan"), "stage": kind}
                if blade:
                    row.update(blade_x=float("nan"), blade_y=float("nan"), blade_fx=0.0, blade_fy=0.0)
                if cut is not None:
                    # f_bladeF: the running mean of the blade's force over the samples since the
                    # stage started (step0 included): its impulse between two rows is the difference
                    # of mean * samples; the row carries the mean over the interval before it
                    n = r["Step"] - step0 + 1
                    imp = (r["blade_fx"] * n * dt, r["blade_fz"] * n * dt)
                    s0, ix, iz = cut["prev"]
                    span = (r["Step"] - s0) * dt
                    row.update(blade_x=cut["x0"] + scene["blade"]["speed"] * (r["Step"] - step0) * dt,
                               blade_y=cut["y"], blade_fx=(imp[0] - ix) / span if span > 0 else 0.0,
                               blade_fy=(imp[1] - iz) / span if span > 0 else 0.0)
                    cut["prev"] = (r["Step"], imp[0], imp[1])
                fh.write(",".join(fmt(row[c]) for c in cols) + "\n")


def stage_index(scene, block):
    """Index in scene['stages'] of the stage that made the block-th thermo block (form_links runs none)."""
    runs = [k for k, st in enumerate(scene["stages"]) if st["kind"] != "form_links"]
    return runs[block]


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
    if work.exists():              # what the stages decided last time must not leak into this run
        shutil.rmtree(work)
    work.mkdir(parents=True)
    types = material_types(scene)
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
    dt = scene["time"]["dt"]
    stages = scene.get("stages") or []
    three_d = scene.get("dimensions", 2) == 3
    if three_d:
        steps = max(1, int(round(scene["time"]["duration"] / dt)))
        every = max(1, int(round(scene["output"]["every"] / dt)))
        files = deck3(scene, types, table, dt, steps, every)
        kinds = ["run"]
    elif stages:
        plan = []
        for st in stages:
            if st["kind"] == "form_links":
                plan.append(("form_links", 0, 0))
                continue
            duration = st["duration"]
            if duration == "auto":
                duration = cutting_duration(scene["block"], scene["blade"])
            plan.append((st["kind"], max(1, int(round(duration / dt))),
                         max(1, int(round(st["output_every"] / dt)))))
        files = staged_deck(scene, types, table, dt, plan, sys.executable, str(Path(path).resolve()))
        steps = sum(n for _, n, _ in plan)
        kinds = [kind for kind, n, _ in plan if n]
    else:
        steps = max(1, int(round(scene["time"]["duration"] / dt)))
        every = max(1, int(round(scene["output"]["every"] / dt)))
        files = deck(scene, types, table, dt, steps, every)
        kinds = ["run"]
    for name, text in files.items():
        (work / name).write_text(text)
    meta = {"engine": "liggghts", "engine_version": "3.8.0", "scene": scene["name"], "dt": dt, "steps": 0,
            "wall_seconds": 0.0, "n_particles": len(scene["particles"]), "status": "running",
            "laws": scene["laws"], "mass_model": "sphere", "threads": 1,
            "units": units_block(COLUMNS + (BLADE_COLUMNS if scene.get("blade") else ()) + FINAL_COLUMNS,
                                 out_of_plane_depth("sphere", None, [p["r"] for p in scene["particles"]]))}
    (out / "meta.json").write_text(json.dumps(meta, indent=2))
    t0 = time.time()
    # LIGGGHTS runs as a singleton MPI process: inside a SLURM job, Open MPI would try to join the
    # job's PMIx server ("OPAL ERROR: Unreachable"), so it gets an environment without SLURM's
    env = {k: v for k, v in os.environ.items() if not k.startswith(("SLURM_", "PMI", "PMIX_", "OMPI_"))}
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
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
    blocks = parse_thermo(work / "log.liggghts")
    if three_d:
        return finish3d(out, scene, blocks, work, types, dt, steps, wall, meta)
    write_timeseries(out, scene, blocks, kinds, work, dt)
    atoms = read_dump(work / "final.dump")
    base = set(json.loads((work / "base.json").read_text())) if (work / "base.json").exists() else set()
    infos = []
    for k, st in enumerate(stages):
        f = work / f"stage{k}.json"
        infos.append({"kind": st["kind"], **(json.loads(f.read_text()) if f.exists() else {})})
    names = {k + 1: m for k, m in enumerate(types)}
    with open(out / "final.csv", "w") as fh:
        fh.write("id,material,x,y,r,vx,vy,omega,theta,fixed\n")
        for k, (a, p) in enumerate(zip(atoms, scene["particles"])):
            aid, typ, x, z, vx, vz, wy, rad = a
            fh.write(",".join([str(int(aid) - 1), names[int(typ)], x, z, rad, vx, vz, fmt(-float(wy)), "nan",
                               str(int(p["fixed"] or k in base))]) + "\n")
    meta.update(status="ok", steps=steps, wall_seconds=wall, step_seconds=loop_seconds(work / "log.liggghts"))
    if stages:
        meta.update(stages=infos, block=scene.get("block"), blade=scene.get("blade"))
    (out / "meta.json").write_text(json.dumps(meta, indent=2))
    return 0


def finish3d(out, scene, blocks, work, types, dt, steps, wall, meta):
    """timeseries.csv (2D's columns but the stage; LIGGGHTS reports no elastic or dissipated energy)
    and final.csv in the 3D layout (x, y, z, v, the spin vector) of a 3D run."""
    cols = COLUMNS[:-1]
    with open(out / "timeseries.csv", "w") as fh:
        fh.write(",".join(cols) + "\n")
        for r in blocks[0]:
            row = {"t": r["Step"] * dt, "kinetic_energy": r["KinEng"] + r["rke"], "elastic_energy": float("nan"),
                   "potential_energy": r["pe"], "dissipated_energy": float("nan"), "external_work": float("nan"),
                   "n_contacts": int(round(r["ncont"] / 2)), "n_links": 0, "n_links_broken": 0,
                   "max_overlap_ratio": float("nan")}
            fh.write(",".join(fmt(row[c]) for c in cols) + "\n")
    names = {k + 1: m for k, m in enumerate(types)}
    with open(out / "final.csv", "w") as fh:
        fh.write(",".join(FINAL_COLUMNS_3D) + "\n")
        for a, p in zip(read_dump(work / "final.dump"), scene["particles"]):
            aid, typ, x, y, z, vx, vy, vz, wx, wy, wz, rad = a
            fh.write(",".join([str(int(aid) - 1), names[int(typ)], x, y, z, rad, vx, vy, vz, wx, wy, wz,
                               str(int(p["fixed"]))]) + "\n")
    meta.update(status="ok", steps=steps, wall_seconds=wall, step_seconds=loop_seconds(work / "log.liggghts"),
                dimensions=3, units=units_block(cols + FINAL_COLUMNS_3D, None))
    (out / "meta.json").write_text(json.dumps(meta, indent=2))
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(prog="liggghts_scripts", description=__doc__)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="run a resolved scene (python -m native_model resolve)")
    r.add_argument("scene")
    r.add_argument("--out", required=True)
    r.set_defaults(fn=run)
    s = sub.add_parser("stage", help="(called by the deck) commands of a state-dependent stage")
    s.add_argument("kind", choices=("form_links", "cutting"))
    s.add_argument("dump")
    s.add_argument("scene")
    s.add_argument("index")
    s.set_defaults(fn=stage)
    args = ap.parse_args(argv)
    return args.fn(args)


if __name__ == "__main__":
    sys.exit(main())
