"""Command line: python -m native_model {run,resolve,bounds,compile,schema,reference,lab} ...

(The benchmarks drive the engine from outside it: python -m benchmarks bench; ``lab`` hands its
arguments to the soil laboratory, python -m soil_lab, which does too.)

Exit codes: 0 finished, 2 the scene (or an option) was refused (one line on
stderr naming the file, the key and the fix), 3 the run went unstable (results
written with status "unstable"), 4 the results could not be written (a full
disk, a read-only directory, a file-size limit: one line naming the file),
130 interrupted.
"""
import argparse
import json
import math
import os
import signal
import sys
from pathlib import Path

from . import __version__
from .errors import SceneError, UnstableRun


def _load(path, allow_unstable_dt=False, progress=False, threads=1):
    from .scene import load_scene
    from .simulation import Simulation
    from .simulation3d import Simulation3D
    scene = load_scene(path)
    engine = Simulation3D if getattr(scene, "dimensions", 2) == 3 else Simulation
    return engine(scene, allow_unstable_dt=allow_unstable_dt, progress=progress, threads=threads)


def _check_threads(args):
    import numba
    most = numba.config.NUMBA_NUM_THREADS
    if not 1 <= args.threads <= most:
        raise SceneError(args.scene, "--threads", f"{args.threads} is not between 1 and the {most} threads "
                         f"Numba has here ({os.cpu_count()} cores)", f"give --threads 1 to {most}")


def _shared(sim, args):
    """The state of --shared-state to resume from (None: this scene consolidates itself); what was
    chosen and why the others were not goes into meta.json (``consolidation``)."""
    from .run.saved_state import usable_state
    if args.resume:
        raise SceneError(args.scene, "--shared-state", "given with --resume", "give one of the two")
    chosen, refused = usable_state(sim, args.shared_state)
    sim.consolidation = {"shared_state": chosen, "refused": refused,
                         "consolidated": "from the shared state" if chosen else "by this run"}
    if not args.quiet:
        for path, why in refused.items():
            print(f"[native] {sim.scene.name}: the state {path} {why}", file=sys.stderr)
    return chosen


def cmd_run(args):
    _check_threads(args)
    if args.out is not None and args.out.strip() in ("", "."):
        raise SceneError(args.scene, "--out", f"{args.out!r} is not a result directory name (an unset variable?)",
                         "give --out a directory of its own, e.g. results/mine")
    if args.out is None and not args.consolidate_only:
        raise SceneError(args.scene, "--out", "no result directory given", "add --out DIR")
    sim = _load(args.scene, args.allow_unstable_dt, progress=not args.quiet, threads=args.threads)
    for w in sim.warnings:
        print(f"warning: {args.scene}: {w}", file=sys.stderr)
    resume = _shared(sim, args) if args.shared_state else args.resume
    if args.consolidate_only and args.shared_state and resume:
        from .run.saved_state import copy_state
        copy_state(resume, args.consolidate_only)
        if not args.quiet:
            print(f"[native] {sim.scene.name}: the consolidation in {resume} holds this scene's "
                  f"-> {args.consolidate_only}", file=sys.stderr)
        return 0
    if args.consolidate_only:
        sim.run(None, save_state=args.consolidate_only, stop_at_cut=True)
        if not args.quiet:
            print(f"[native] {sim.scene.name}: state before cutting -> {args.consolidate_only}", file=sys.stderr)
        return 0
    res = sim.run(args.out, save_state=args.save_state, resume=resume)
    if not args.quiet:
        m = res.meta
        print(f"[native] {m['scene']}: {m['status']}, {m['steps']} steps of {m['dt']:.3g} s "
              f"in {m['wall_seconds']:.2f} s -> {args.out}", file=sys.stderr)
    return 0


def cmd_resolve(args):
    from .resolve import resolved_scene
    sim = _load(args.scene, allow_unstable_dt=True)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(resolved_scene(sim), indent=1) + "\n")
    return 0


def cmd_bounds(args):
    sim = _load(args.scene, allow_unstable_dt=True)
    print(f"{'contact':28s} {'kind':10s} {'k (N/m)':>10s} {'eta (N s/m)':>11s} {'m_eff (kg)':>11s} "
          f"{'zeta':>8s} {'dt bound (s)':>13s}")
    for b in sorted(sim.bounds, key=lambda b: b.dt_bound):
        c = "inf" if math.isinf(b.c) else f"{b.c:.4g}"
        print(f"{b.contact:28s} {b.kind:10s} {b.k:10.4g} {c:>11s} {b.m_eff:11.4g} {b.zeta:8.3g} "
              f"{b.dt_bound:13.4g}")
    print(f"scene dt = {sim.dt:.4g} s ({'auto' if sim.dt_auto else 'given'}), "
          f"{sim.dt / sim.dt_bound:.3g} of the smallest bound")
    return 0


def cmd_compile(args):
    from .warmup import compile_all
    try:
        compile_all(progress=not args.quiet)
    except RuntimeError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    return 0


def cmd_schema(args):
    from .scene_keys import json_schema
    print(json.dumps(json_schema(), indent=1))
    return 0


def cmd_reference(args):
    from .scene_keys import reference_markdown
    text = reference_markdown()
    if args.out:
        Path(args.out).write_text(text)
    else:
        sys.stdout.write(text)
    return 0


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["lab"]:              # the soil laboratory parses its own options
        from soil_lab.cli import main as lab_main
        return lab_main(argv[1:], prog="native_model lab")
    ap = argparse.ArgumentParser(prog="native_model", description=__doc__.splitlines()[0])
    ap.add_argument("--version", action="version", version=f"native_model {__version__}")
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="run a scene and write timeseries.csv, final.csv, meta.json")
    r.add_argument("scene")
    r.add_argument("--out", help="result directory")
    r.add_argument("--quiet", action="store_true", help="no progress lines")
    r.add_argument("--threads", type=int, default=1,
                   help="threads for the pair loop (default 1); the same count gives bit-identical output")
    r.add_argument("--allow-unstable-dt", action="store_true",
                   help="run even when dt exceeds a contact's stable bound (stability studies)")
    r.add_argument("--save-state", metavar="FILE",
                   help="save the state right before the cutting stage (npz), for --resume")
    r.add_argument("--consolidate-only", metavar="FILE",
                   help="run the stages before cutting, save the state in FILE and stop (no --out needed)")
    r.add_argument("--resume", metavar="FILE",
                   help="start from a state saved by --save-state of a scene that differs at most in "
                        "the blade (speed, tip angle, depth, thickness, bevel side; not its contacts) "
                        "and the cutting stage")
    r.add_argument("--shared-state", metavar="FILE", nargs="+",
                   help="states other scenes consolidated: resume from the first that holds this scene's "
                        "consolidation (a scene that differs at most in the blade and the cut, or also in a "
                        "smaller c_d and cut no link), else consolidate this scene itself (meta.json: "
                        "consolidation); with --consolidate-only FILE the state chosen is copied to FILE")
    r.set_defaults(fn=cmd_run)
    s = sub.add_parser("resolve", help="write the scene with every element and parameter as JSON")
    s.add_argument("scene")
    s.add_argument("--out", required=True)
    s.set_defaults(fn=cmd_resolve)
    b = sub.add_parser("bounds", help="print the stable time step of every contact type")
    b.add_argument("scene")
    b.set_defaults(fn=cmd_bounds)
    w = sub.add_parser("compile", help="compile every step-loop variant into the JIT cache (set-up does this)")
    w.add_argument("--quiet", action="store_true")
    w.set_defaults(fn=cmd_compile)
    j = sub.add_parser("schema", help="print the scene format as a JSON Schema (for editors)")
    j.set_defaults(fn=cmd_schema)
    d = sub.add_parser("reference", help="write the scene reference (every section and key) as Markdown")
    d.add_argument("--out", help="the file (default: standard output); the project's is docs/scene_reference.md")
    d.set_defaults(fn=cmd_reference)
    sub.add_parser("lab", help="the scene's material in the virtual soil lab (python -m soil_lab --help)")
    args = ap.parse_args(argv)
    import numpy as np
    np.seterr(all="ignore")               # absurd values end in a refusal or "unstable", not in numpy's warnings
    if hasattr(signal, "SIGXFSZ"):        # a file-size limit: an OSError (EFBIG) to report, not a kill
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    try:
        return args.fn(args)
    except SceneError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except UnstableRun as exc:
        print(f"unstable: {exc}", file=sys.stderr)
        return 3
    except OSError as exc:                # the output, not the scene: disk full, read-only, EFBIG
        where = exc.filename or "the output"
        print(f"error: cannot write {where}: {exc.strerror or exc}{_partial(exc)}", file=sys.stderr)
        return 4
    except MemoryError:
        print(f"error: {getattr(args, 'scene', '')}: out of memory{_partial(None)}", file=sys.stderr)
        return 4
    except KeyboardInterrupt as exc:
        print(f"interrupted{_partial(exc)}", file=sys.stderr)
        return 130


def _partial(exc):
    where = getattr(exc, "partial_output", None)
    return f" (the unfinished run is in {where}, status running; the earlier result is untouched)" if where else ""


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
