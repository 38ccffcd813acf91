"""Benchmark: the same scenes on native (1 and 2 threads), YADE and LIGGGHTS, in one run.

    python -m benchmarks bench [--out results/bench/bench.csv] [--ceiling-out results/bench/ceiling.csv]
                                 [--steps 2000] [--full] [--repeat 3] [--repeat-external 1]

Every engine runs as its own process through its real command line; element-steps/s come
from each engine's own loop time (native: meta.json minus the first call, which holds a cold
compile; YADE: meta.json; LIGGGHTS: its "Loop time"); peak memory is the process's maximum
resident set (wait4).  Ratios are taken within this one run: the machines are shared and
noisy, so the absolute rates are context only.  Each native run (a few seconds) is repeated
``repeat`` times, its 1- and 2-thread runs interleaved, and the median run is reported (the
column ``runs`` says how many); YADE and LIGGGHTS run ``repeat_external`` times (default once: a
run is 5-35 s long, and YADE's rate moved 8.4e5-1.16e6 between runs here).

What a second thread can give on this machine while the bench runs: after each 2-thread native run
a loop with nothing serial in it is timed on 1 and 2 threads (benchmarks/machine.py); the median of
those ratios stands beside the engine's (columns machine_*_2_over_1 of its 2-thread rows).

How close the native step is to this machine's limit on each 2856-element scene: a bare linear
kernel on the contacts of the scene's end state (benchmarks/ceiling.py, its own process), written
to its own CSV (by default ceiling.csv beside the main one), with what each piece of the native
contact law costs added to the bare kernel alone (benchmarks/ablation.py: columns over_bare_<piece>);
on the two 3D scenes of the full bench, the bare sphere kernel (benchmarks/ceiling3d.py; no
ablation columns)."""
import csv
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "scenes" / "bench"


def _popen_rusage(cmd, cwd=None):
    """Run cmd; return (returncode, stdout, stderr, wall seconds, peak RSS in MB) of that process alone."""
    t0 = time.perf_counter()
    with tempfile.TemporaryFile("w+") as fo, tempfile.TemporaryFile("w+") as fe:
        proc = subprocess.Popen(cmd, cwd=cwd or ROOT, stdout=fo, stderr=fe, text=True)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - t0
        fo.seek(0)
        fe.seek(0)
        rc = os.waitstatus_to_exitcode(status)
        return rc, fo.read(), fe.read(), wall, usage.ru_maxrss / 1024.0


def native(scene, out, threads):
    rc, _, err, wall, rss = _popen_rusage([sys.executable, "-m", "native_model", "run", str(scene), "--out",
                                           str(out), "--quiet", "--threads", str(threads)])
    if rc != 0:
        raise RuntimeError(err)
    m = json.loads((out / "meta.json").read_text())
    loop = m["step_seconds"]     # the step loop (the compile, rows and output left out)
    return {"steps": m["steps"] - 1, "n": m["n_particles"], "loop_seconds": loop, "peak_rss_mb": rss,
            "compile_seconds": m["compile_seconds"], "process_seconds": wall}


def yade(scene_json, out):
    rc, _, err, wall, rss = _popen_rusage(["yade", "-n", "-x", str(ROOT / "yade_scripts" / "run_scene.py"),
                                           str(scene_json), "--out", str(out)])
    if rc != 0:
        raise RuntimeError(err[-500:])
    m = json.loads((out / "meta.json").read_text())
    # YADE's O.run alone (the adapter's rows between runs left out, as native's and LIGGGHTS' are)
    return {"steps": m["steps"], "n": m["n_particles"], "loop_seconds": m["step_seconds"], "peak_rss_mb": rss,
            "compile_seconds": 0.0, "process_seconds": wall}


def liggghts(scene_json, out):
    rc, _, err, wall, rss = _popen_rusage([sys.executable, "-m", "liggghts_scripts", "run", str(scene_json),
                                           "--out", str(out)])
    if rc != 0:
        raise RuntimeError(err[-500:])
    m = json.loads((out / "meta.json").read_text())
    # LIGGGHTS' own "Loop time" lines, summed by the adapter (liggghts_scripts: loop_seconds)
    return {"steps": m["steps"], "n": m["n_particles"], "loop_seconds": m["step_seconds"], "peak_rss_mb": rss,
            "compile_seconds": 0.0, "process_seconds": wall}


def _json_tool(module, *args):
    """Run ``python -m module args`` as its own process; its last line of output, read as JSON."""
    rc, out, err, _, _ = _popen_rusage([sys.executable, "-m", module, *args])
    if rc != 0:
        raise RuntimeError(err[-500:])
    return json.loads(out.strip().splitlines()[-1])


def machine():
    """The machine's own 2-thread bound right now (benchmarks/machine.py)."""
    return _json_tool("benchmarks.machine", "--reps", "3")


def ceiling(scene_file, three=False):
    """The native pair pass + kick against a bare kernel at the scene's end state (2D:
    benchmarks/ceiling.py; 3D: the bare sphere kernel, benchmarks/ceiling3d.py)."""
    return _json_tool("benchmarks.ceiling3d" if three else "benchmarks.ceiling", str(scene_file))


def ablation(scene_file):
    """The bare kernel plus one piece of the native law at a time (benchmarks/ablation.py): each
    variant's time over the bare kernel's, as columns over_bare_<piece>."""
    r = _json_tool("benchmarks.ablation", str(scene_file))
    return {f"over_bare_{k}": v for k, v in r["over_bare"].items() if k not in ("bare", "native")}


# the scenes timed against the bare kernel (no rolling resistance: the bare kernel has none); the 3D
# ones against the bare sphere kernel, without the piece-by-piece ablation (a 2D tool)
CEILING_CASES = ("settle_2856", "cut_bonded_2856", "cut_cohesionless_2856")
CEILING_CASES_3D = ("settle3d_63504", "cut3d_63504")
ABLATION_PIECES = ("arm", "materials", "new_contact", "dashpot", "energy", "dashpot+energy", "all")
CEILING_COLUMNS = ["scene", "n", "pairs", "touching", "native_us_per_step", "bare_us_per_step", "native_over_bare",
                   "bare_element_steps_per_s"] + [f"over_bare_{k}" for k in ABLATION_PIECES]


def shorten_stages(d, steps):
    """A staged scene cut down for timing: steps / 2 of consolidation, steps / 10 of settling and
    the blade's first 0.4 * steps steps into the block, outputs every steps / 10."""
    dt = d["time"]["dt"]
    share = {"consolidation": 0.5, "settle": 0.1, "cutting": 0.4}
    for st in d["stages"]:
        if st["kind"] in share:
            st["duration"] = share[st["kind"]] * steps * dt
            st["output_every"] = steps * dt / 10
            st.pop("snapshot_every", None)


def _median_run(runs):
    """The run with the median rate (the middle one of an odd count, the slower middle one of an
    even count), with its rate and the number of runs."""
    rate = [r["n"] * r["steps"] / r["loop_seconds"] for r in runs]
    med = statistics.median_low(rate)
    r = dict(runs[rate.index(med)])
    r["runs"] = len(runs)
    r["element_steps_per_s"] = med
    return r


def run_bench(out_csv, ceiling_csv, steps=2000, full=False, engines=("native", "yade", "liggghts"), repeat=3,
              repeat_external=1, only=None):
    """Writes out_csv (the engines' runs) and ceiling_csv (the bare-kernel comparison); returns their rows.
    ``only``: the case names to run (None: all)."""
    from native_model import Simulation, Simulation3D, resolved_scene, scene_from_dict
    import yaml
    rows = []
    bounds = []
    work = Path(tempfile.mkdtemp(prefix="bench-"))
    paper = ROOT / "scenes" / "paper"
    # (name, scene, engines, steps: 5 x steps at 2856 elements, as long as the cuts' runs: 2000 steps
    # of settle_2856 were 0.16 s on two threads, too short a run to time two threads on)
    cases = [("settle_2856", BENCH / "settle_2856.yaml", ("native1", "native2", "yade", "liggghts"), 5 * steps),
             # the paper-size cuts, stages shortened (the bench times a loop, not a result):
             # YADE-compatible bonds on YADE, the cohesionless sphere-mass cut on LIGGGHTS
             ("cut_bonded_2856", paper / "cut_bonded_yade.yaml", ("native1", "native2", "yade"), 5 * steps),
             ("cut_cohesionless_2856", paper / "cut_no_tension_sphere.yaml",
              ("native1", "native2", "yade", "liggghts"), 5 * steps),
             ("settle_45984", BENCH / "settle_45984.yaml", ("native1", "native2"), steps)]
    if full:
        cases.append(("paper_fig09_full", ROOT / "scenes" / "paper" / "fig09_root12_v04.yaml", ("native1", "native2"),
                      None))
        # the 3D bench: the paper's block 40 mm across, 63,504 spheres in FCC, dense from the first step
        # (its walls carry the soil's values, which YADE's own rule gives: no per-step override)
        cases.append(("settle3d_63504", BENCH / "settle3d_63504.yaml", ("native1", "native2", "yade", "liggghts"),
                      steps))
        # and the dense 3D cut: a plane-strain blade (an STL box) pushed through the same block
        cases.append(("cut3d_63504", BENCH / "cut3d_63504.yaml", ("native1", "native2", "yade", "liggghts"), steps))
    if only is not None:
        unknown = sorted(set(only) - {c[0] for c in cases})
        if unknown:
            raise SystemExit(f"benchmarks bench: --only {','.join(unknown)}: no such case (the cases: "
                             f"{', '.join(c[0] for c in cases)}{'' if full else '; the 3D ones need --full'})")
        cases = [c for c in cases if c[0] in only]
    for name, path, which, nsteps in cases:
        d = yaml.safe_load(path.read_text())
        for w in d.get("walls", []):        # a mesh's file is relative to its scene: the copy runs elsewhere
            if isinstance(w, dict) and w.get("kind") == "mesh":
                w["file"] = str((path.parent / w["file"]).resolve())
        if "stages" not in d:
            d["time"]["duration"] = nsteps * d["time"]["dt"]
            d["output"]["every"] = d["time"]["duration"] / 4
        elif nsteps is not None:
            shorten_stages(d, nsteps)
        scene_file = work / f"{name}.yaml"
        scene_file.write_text(yaml.safe_dump(d))
        scene_json = work / f"{name}.json"
        engine = Simulation3D if d.get("dimensions", 2) == 3 else Simulation
        scene_json.write_text(json.dumps(resolved_scene(engine(scene_from_dict(d, str(path)),
                                                               allow_unstable_dt=True))))
        runs = {}
        bound = []           # the machine's 2-thread bound, taken after each 2-thread native run
        # the native runs interleaved (1 thread, 2 threads, 1 thread, ...): a slow spell of the
        # machine hits both alike
        order = [e for _ in range(max(1, repeat)) for e in which if e.startswith("native")]
        order += [e for _ in range(max(1, repeat_external)) for e in which if not e.startswith("native")]
        for eng in order:
            base = eng.rstrip("12")
            if base not in engines or (base != "native" and shutil.which(base) is None):
                continue
            print(f"[bench] {name} on {eng} ...", file=sys.stderr, flush=True)
            if base == "native":
                r = native(scene_file, work / f"{name}_{eng}", int(eng[-1]))
                if eng == "native2":
                    bound.append(machine())
            elif base == "yade":
                r = yade(scene_json, work / f"{name}_{eng}")
            else:
                r = liggghts(scene_json, work / f"{name}_{eng}")
            runs.setdefault(eng, []).append(r)
        if name in CEILING_CASES + CEILING_CASES_3D and "native" in engines:
            print(f"[bench] {name}: native step against a bare kernel ...", file=sys.stderr, flush=True)
            bounds.append(dict(ceiling(scene_file, three=name in CEILING_CASES_3D), scene=name))
            if name in CEILING_CASES:
                print(f"[bench] {name}: the bare kernel plus one piece at a time ...", file=sys.stderr, flush=True)
                bounds[-1].update(ablation(scene_file))
        for eng in which:
            if eng not in runs:
                continue
            base = eng.rstrip("12")
            r = _median_run(runs[eng])
            r.update(scene=name, engine=base, threads=int(eng[-1]) if base == "native" else 1)
            if eng == "native2" and bound:
                r["machine_compute_2_over_1"] = statistics.median(b["compute_2_over_1"] for b in bound)
                r["machine_stream_2_over_1"] = statistics.median(b["stream_2_over_1"] for b in bound)
            rows.append(r)
    out_csv = Path(out_csv)
    out_csv.parent.mkdir(parents=True, exist_ok=True)
    cols = ["scene", "engine", "threads", "n", "steps", "loop_seconds", "element_steps_per_s", "runs", "peak_rss_mb",
            "compile_seconds", "process_seconds", "machine_compute_2_over_1", "machine_stream_2_over_1"]
    with open(out_csv, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    Path(ceiling_csv).parent.mkdir(parents=True, exist_ok=True)
    with open(ceiling_csv, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=CEILING_COLUMNS)
        w.writeheader()
        w.writerows(bounds)
    shutil.rmtree(work, ignore_errors=True)
    return rows, bounds


def report(rows, bounds=()):
    lines = [f"{'scene':18s} {'engine':9s} {'thr':>3s} {'elements':>8s} {'steps':>7s} {'el-steps/s':>11s} "
             f"{'runs':>4s} {'peak MB':>8s} {'compile s':>9s}"]
    for r in rows:
        lines.append(f"{r['scene']:18s} {r['engine']:9s} {r['threads']:3d} {r['n']:8d} {r['steps']:7d} "
                     f"{r['element_steps_per_s']:11.3g} {r['runs']:4d} {r['peak_rss_mb']:8.0f} "
                     f"{r['compile_seconds'] or 0:9.2f}")
    rate = {(r["scene"], r["engine"], r["threads"]): r["element_steps_per_s"] for r in rows}
    bound = {r["scene"]: (r["machine_compute_2_over_1"], r["machine_stream_2_over_1"]) for r in rows
             if r.get("machine_stream_2_over_1")}
    for sc in ("settle_2856", "cut_bonded_2856", "cut_cohesionless_2856", "settle3d_63504", "cut3d_63504"):
        n1 = rate.get((sc, "native", 1))
        for other in ("yade", "liggghts"):
            o = rate.get((sc, other, 1))
            if n1 and o:
                lines.append(f"{sc}: native (1 thread) / {other} = {n1 / o:.1f}x")
    for sc in ("settle_2856", "cut_bonded_2856", "cut_cohesionless_2856", "settle_45984", "paper_fig09_full",
               "settle3d_63504", "cut3d_63504"):
        a, b = rate.get((sc, "native", 1)), rate.get((sc, "native", 2))
        if a and b:
            m = bound.get(sc)
            lines.append(f"{sc}: 2 threads / 1 thread = {b / a:.2f}x" + (
                f" (the machine meanwhile: a parallel loop in cache {m[1]:.2f}x, in registers {m[0]:.2f}x)" if m else ""))
    a, b = rate.get(("settle_2856", "native", 1)), rate.get(("settle_45984", "native", 1))
    if a and b:
        lines.append(f"cost per element-step, 45,984 vs 2,856 elements (1 thread): {a / b:.2f}x")
    for c in bounds:
        lines.append(f"{c['scene']} at its end state ({c['pairs']} pairs, {c['touching']} touching): pair pass + kick "
                     f"{c['native_us_per_step']:.0f} us a step, a bare linear kernel {c['bare_us_per_step']:.0f} us "
                     f"({c['native_over_bare']:.2f}x); the bare kernel's bound {c['bare_element_steps_per_s']:.3g} "
                     f"element-steps/s a thread")
        if c.get("over_bare_all"):
            lines.append(f"{c['scene']}: the bare kernel plus " + ", ".join(
                f"{k} {c['over_bare_' + k]:.2f}x" for k in ABLATION_PIECES) + f"; native {c['native_over_bare']:.2f}x")
    return "\n".join(lines)
