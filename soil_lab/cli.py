"""python -m soil_lab SCENE.yaml --material soil --out DIR  (also: python -m native_model lab ...)
   python -m soil_lab calibrate SCENE.yaml --phi 28 --c 12000 --delta 11,21 --out DIR
       (the springs' stiffness, k_t and mu for a soil, the tool's mu for its delta)
   python -m soil_lab pooled DIR/calibration.json
       (the knobs a fit of all the search's peaks at once gives for the target, with its intervals)
   python -m soil_lab root-stiffness SCENE.yaml --material root
       (a straight root's axial stiffness, 2D or 3D, per metre of root sheet: soil_lab/roots.py)

The scene's material in a virtual soil laboratory: biaxial tests at three confining stresses and a
second rate, direct tension (when the material has links), the soil sliding on the tool's
material.  Writes DIR/lab.json (friction angle, cohesion, tensile strength, bulk density, Young's
modulus, wall friction angle, each with its 95 % interval and the tests it came from), the curves
as CSV and the figures as PNG.  lab.json is written last: a run that fails leaves none.

Exit codes as ``native_model run``: 0 done, 2 the scene or an option refused (one line naming the
file, the key and the fix), 3 a sample blew up or its servo did not seat it, 4 the results could
not be written, 130 interrupted.
"""
import argparse
import json
import math
import os
import sys
from pathlib import Path

import numpy as np

from native_model import SceneError, UnstableRun

from .lab import TESTS, Plan
from .protocols import Settings


def _numbers(text, key, scene, count=None):
    try:
        vals = tuple(float(x) for x in str(text).split(","))
    except ValueError:
        raise SceneError(scene, key, f"{text!r} is not a comma-separated list of numbers", f"e.g. {key} 500,1000,2000")
    if not all(math.isfinite(v) and v > 0 for v in vals) or (count and len(vals) != count):
        raise SceneError(scene, key, f"{text!r}: give {count or 'one or more'} positive finite numbers",
                         f"e.g. {key} " + ("0.04,0.08" if count == 2 else "500,1000,2000"))
    return vals


def _positive(v, key, scene, most=None):
    if not (math.isfinite(v) and v > 0 and (most is None or v <= most)):
        raise SceneError(scene, key, f"{v!r} is not a positive number" + (f" up to {most:g}" if most else ""),
                         f"give {key} a value in (0, {most:g}]" if most else f"give {key} a positive value")
    return v


def plan_from(args):
    s = args.scene
    tests = tuple(t.strip() for t in args.tests.split(","))
    bad = [t for t in tests if t not in TESTS]
    if bad or not tests:
        raise SceneError(s, "--tests", f"unknown test {bad[0] if bad else ''!r}", f"use some of: {', '.join(TESTS)}")
    if args.samples < 1 or args.samples > 30:
        raise SceneError(s, "--samples", f"{args.samples} is not between 1 and 30", "give --samples 3, say")
    if args.out.strip() in ("", "."):
        raise SceneError(s, "--out", f"{args.out!r} is not a result directory name", "give --out a directory of its own")
    if args.jitter is not None and not 0 <= args.jitter < 0.5:
        raise SceneError(s, "--jitter", f"{args.jitter:g} is outside [0, 0.5)", "give --jitter 0.05, say")
    return Plan(material=args.material,
                pressures=_numbers(args.pressures, "--pressures", s) if args.pressures else None,
                samples=args.samples, size=_numbers(args.size, "--size", s),
                rate=_positive(args.rate, "--rate", s, 10.0),
                strain_max=_positive(args.strain_max, "--strain-max", s, 0.6), tests=tests,
                rate_check=_positive(args.rate_check, "--rate-check", s, 1.0) if args.rate_check else 0.0,
                seat_pressure=_positive(args.seat_pressure, "--seat-pressure", s) if args.seat_pressure else None,
                jitter=args.jitter, threads=args.threads, settings=_settings(args))


def _settings(args):
    if not 1 <= args.seat_window <= 100:
        raise SceneError(args.scene, "--seat-window", f"{args.seat_window} is not between 1 and 100",
                         "give --seat-window 10, say (1: each servo interval's reading judged alone)")
    if not 0.0 < args.servo_fraction <= 1.0:
        raise SceneError(args.scene, "--servo-fraction", f"{args.servo_fraction:g} is not in (0, 1]",
                         "give --servo-fraction 0.1, say (default 0.5)")
    return Settings(seat_window=args.seat_window, servo_fraction=args.servo_fraction)


def _servo_options(ap):
    ap.add_argument("--seat-window", type=int, default=1,
                    help="seating: judge the mean reading of this many servo intervals (default 1: each "
                    "interval's own); 10 seats a stiff sample whose wall chatters")
    ap.add_argument("--servo-fraction", type=float, default=Settings.servo_fraction,
                    help="of a platen's stress error the servo closes per response time (default "
                    f"{Settings.servo_fraction:g}); 0.1 seats a soft 3D sample (k_n 400 N/m and below) whose top "
                    "and bottom ring")


def write_results(out, lab, curves):
    import pandas as pd
    from .plots import all_figures
    out.mkdir(parents=True, exist_ok=True)
    stale = out / "lab.json"
    if stale.exists():
        stale.unlink()
    for name, rows in curves.items():
        if rows:
            pd.DataFrame(rows).to_csv(out / f"{name}.csv", index=False)
    lab["figures"] = all_figures(lab, curves, out)
    lab["curves"] = [f"{name}.csv" for name, rows in curves.items() if rows]
    tmp = out / "lab.json.part"
    tmp.write_text(json.dumps(lab, indent=1, default=float) + "\n")
    os.replace(tmp, out / "lab.json")


def summary_lines(lab):
    from .fit import shown
    keys = [("friction_angle_deg", "deg", ".1f"), ("cohesion_pa", "Pa", ".0f"), ("tensile_strength_pa", "Pa", ".0f"),
            ("bulk_density", "kg/m^3", ".0f"), ("young_modulus_pa", "Pa", ".3g"),
            ("wall_friction_angle_deg", "deg", ".1f"), ("wall_adhesion_pa", "Pa", ".0f")]
    return [f"  {key:28s} {shown(lab[key], fmt, unit)}" for key, unit, fmt in keys if lab.get(key) is not None]


def _run(fn, scene_path):
    """Run fn() under the lab's exit codes."""
    import numpy as np
    np.seterr(all="ignore")
    from .protocols import NotSeated
    try:
        return fn()
    except SceneError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except (UnstableRun, NotSeated) as exc:
        print(f"unstable: {exc}", file=sys.stderr)
        return 3
    except OSError as exc:
        print(f"error: cannot write {exc.filename or scene_path}: {exc.strerror or exc}", file=sys.stderr)
        return 4
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


def _resumed(args, scene_path, plan, scene):
    """The runs of the record ``--resume`` names, checked against this command's lab flags (a search
    pools runs of one protocol only): each mismatch is one line naming the key."""
    from .lab import resolved
    from .pooled import runs_of
    f = args.resume
    try:
        rec = json.loads(Path(f).read_text())
        old, knob, material = rec["plan"], rec["knobs"][-1], rec["material"]
    except (OSError, ValueError, KeyError, TypeError, IndexError) as exc:
        raise SceneError(f, "--resume", f"not a calibration record ({type(exc).__name__}: {exc})",
                         "give the calibration.json an earlier `soil_lab calibrate` wrote") from None
    now = {"pressures": list(resolved(scene, plan).pressures), "samples": plan.samples, "size": list(plan.size),
           "strain_max": plan.strain_max, "rate": plan.rate}
    for key, flag in (("pressures", "--pressures"), ("samples", "--samples"), ("size", "--size"),
                      ("strain_max", "--strain-max"), ("rate", "--rate")):
        if not np.allclose(np.atleast_1d(old[key]), np.atleast_1d(now[key]), rtol=1e-9, atol=0):
            raise SceneError(f, f"plan.{key}", f"the record's runs used {old[key]}, this command {now[key]}",
                             f"give {flag} as the record has it (its runs are pooled with the new ones)")
    if knob != args.friction_knob or material != args.material:
        raise SceneError(f, "knobs", f"the record searched {material}'s {knob}, this command "
                         f"{args.material}'s {args.friction_knob}", "give the record's --material and --friction-knob")
    runs = runs_of(rec)
    args.resumed_seconds = float(rec.get("wall_seconds", 0.0)) + float(rec.get("wall_seconds_resumed", 0.0))
    for h in runs[len(rec["history"]):]:
        h["role"] = "check"                    # an earlier search's verification: its seeds are used
    if not runs:
        raise SceneError(f, "history", "the record has no lab runs", "give a record with at least one run")
    return runs


def calibrate_main(argv, prog):
    ap = argparse.ArgumentParser(prog=f"{prog} calibrate", description="the springs' stiffness, k_t and mu of a "
                                 "material and the tool's mu for a target friction angle, cohesion and soil-tool "
                                 "friction (the lab's tests in a loop)")
    ap.add_argument("scene")
    ap.add_argument("--material", default="soil")
    ap.add_argument("--phi", type=float, required=True, help="target friction angle (deg)")
    ap.add_argument("--c", type=float, help="target cohesion (Pa of the model's depth); leave it out for a "
                    "material without links (mu alone is searched for phi)")
    ap.add_argument("--delta", help="the soil-tool friction angle's band LO,HI (deg): the tool's mu is searched "
                    "for it with the interface test (linked materials)")
    ap.add_argument("--out", required=True)
    ap.add_argument("--pressures", help="confining stresses (Pa), comma-separated (default 0.5, 1, 2 x the "
                    "block's mean overburden stress)")
    ap.add_argument("--stiffness-scale", type=float, default=1.0,
                    help="every contact spring x S, every dashpot x sqrt(S) to start with (default 1); raised "
                    "by the search when the overlaps at the peaks exceed the bound")
    ap.add_argument("--overlap-bound", default="0.1,0.3",
                    help="MEAN,MAX element-element overlap over the smaller radius at the peaks (default 0.1,0.3)")
    ap.add_argument("--kt", type=float, help="the search's starting k_t (N/m; default the scene's)")
    ap.add_argument("--friction-knob", choices=("mu", "mu_r"), default="mu",
                    help="the knob searched for phi: the element friction mu (default) or the rolling friction mu_r")
    ap.add_argument("--mu", type=float, help="the search's starting value of the friction knob (default the scene's)")
    ap.add_argument("--max-runs", type=int, default=10)
    ap.add_argument("--samples", type=int, default=4, help="packings (seeds 1..N) per stress (default 4)")
    ap.add_argument("--size", default="0.04,0.04",
                    help="sample width,height (m; default 0.04,0.04: 20 elements across, fewer hide mu)")
    ap.add_argument("--jitter", type=float, default=0.05)
    ap.add_argument("--strain-max", type=float, default=0.15,
                    help="axial strain at the end (default 0.15: a sample still hardening there fails at 15 %%, "
                    "the triaxial convention of ASTM D4767)")
    ap.add_argument("--rate", type=float, default=0.25, help="axial strain rate (1/s, default 0.25)")
    _servo_options(ap)
    ap.add_argument("--verify", type=int, default=8,
                    help="read the soil found again on this many other packings a stress (default 8; 0: no "
                    "check): reached only if the target is inside that reading's 95 %% intervals")
    ap.add_argument("--tolerance", type=float, default=0.1,
                    help="stop when c is within this fraction and phi within 20 x it in deg (default 0.1: 10 %%, 2 deg)")
    ap.add_argument("--step", choices=("pooled", "model"), default="pooled",
                    help="what the search steps on: the pooled fit of every peak so far, stopping at a check of "
                    "the settled fit's knobs on packings no run used (default), or each run's own reading "
                    "(model: the power-law model, stopping at a run inside the tolerance)")
    ap.add_argument("--resume", help="a calibration.json of an earlier search with the same lab flags: its runs "
                    "are kept and the search goes on from its last springs, without probes")
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args(argv)

    def go():
        from native_model import load_scene
        from .calibrate import OverlapBound, Target, calibrate, calibrate_friction
        from .cell import check_material
        s = args.scene
        if not (0 < args.phi < 89):
            raise SceneError(s, "--phi", f"{args.phi:g} deg is not a friction angle", "give --phi between 0 and 89")
        if args.c is not None and not (math.isfinite(args.c) and args.c > 0):
            raise SceneError(s, "--c", f"{args.c:g} Pa: the search scales a link strength",
                             "give --c > 0 (Pa), or leave it out for a material without links")
        if not 3 <= args.max_runs <= 50:
            raise SceneError(s, "--max-runs", f"{args.max_runs}: the search needs 3 runs to start", "give 3 to 50")
        if args.samples < 1 or args.samples > 30:
            raise SceneError(s, "--samples", f"{args.samples} is not between 1 and 30", "give --samples 4, say")
        if not 0 <= args.verify <= 30:
            raise SceneError(s, "--verify", f"{args.verify} is not between 0 and 30", "give --verify 8, or 0: no check")
        band = _numbers(args.delta, "--delta", s, 2) if args.delta else None
        if band and not (band[0] < band[1] < 89):
            raise SceneError(s, "--delta", f"{args.delta!r} is not a band LO,HI of angles", "e.g. --delta 11,21")
        bound = OverlapBound(*_numbers(args.overlap_bound, "--overlap-bound", s, 2))
        scale = _positive(args.stiffness_scale, "--stiffness-scale", s, 1e4)
        scene = load_scene(s)
        check_material(scene, args.material)
        if getattr(scene, "dimensions", 2) == 3:
            raise SceneError(s, "dimensions", "the calibration search runs on 2D scenes only so far (its sample "
                             "sizes and rate are 2D's; the 3D lab's rate study comes first)",
                             "run the 3D lab (python -m soil_lab SCENE.yaml --tests biaxial) and set the knobs by hand")
        linked = float(scene.materials[args.material].get("kt", 0.0)) > 0
        if args.c is not None and not linked:
            raise SceneError(s, f"materials.{args.material}.kt", "the material has no links: nothing sets a cohesion",
                             "give it kt and cd, or leave --c out (mu alone is searched for phi)")
        if args.c is None and linked:
            raise SceneError(s, "--c", "the material has links: their strength sets a cohesion",
                             "give the target cohesion --c (Pa)")
        if not linked and (band or scale != 1.0):
            raise SceneError(s, "--delta" if band else "--stiffness-scale", "is for a linked material's search",
                             "leave it out for a material without links")
        m = scene.materials[args.material]
        start = (_positive(args.kt, "--kt", s) if args.kt else float(m.get("kt", 0.0)),
                 _positive(args.mu, "--mu", s) if args.mu else float(m.get(args.friction_knob, 0.0)))
        if linked and not start[1] > 0:
            raise SceneError(s, f"materials.{args.material}.{args.friction_knob}", "the friction knob starts at 0",
                             "give the material the key (rolling friction needs kr too), or --mu")
        plan = Plan(material=args.material, samples=args.samples, size=_numbers(args.size, "--size", s, 2),
                    pressures=_numbers(args.pressures, "--pressures", s) if args.pressures else None,
                    jitter=args.jitter, strain_max=_positive(args.strain_max, "--strain-max", s, 0.6),
                    rate=_positive(args.rate, "--rate", s, 10.0), rate_check=0.0, tests=("biaxial",),
                    settings=_settings(args))
        if args.step == "pooled" and linked and args.verify == 0:
            raise SceneError(s, "--verify", "0: the pooled search stops on a check of the fit's knobs",
                             "give --verify 8, or --step model for a search without a check")
        resumed = _resumed(args, s, plan, scene) if args.resume else ()
        if linked:
            rec = calibrate(scene, args.material, Target(args.phi, args.c, band), plan, args.max_runs, args.tolerance,
                            progress=not args.quiet, stiffness=scale, bound=bound, start=start,
                            friction_knob=args.friction_knob, verify=args.verify, step=args.step, resumed=resumed)
        else:
            rec = calibrate_friction(scene, args.material, args.phi, plan, args.max_runs, args.tolerance,
                                     progress=not args.quiet)
        rec["command"] = " ".join([prog, "calibrate"] + list(argv))
        if args.resume:
            rec["wall_seconds_resumed"] = args.resumed_seconds   # the searches it went on from
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        from .plots import calibration_path
        calibration_path(rec, out / "calibration.png")
        tmp = out / "calibration.json.part"
        tmp.write_text(json.dumps(rec, indent=1, default=float) + "\n")
        os.replace(tmp, out / "calibration.json")
        if linked:
            from .calibrate import markdown
            (out / "calibration.md").write_text(markdown(rec))
        if not args.quiet:
            r = rec["result"]
            print(f"[calibrate] {rec['status']} after {rec['lab_runs']} lab runs: kt {r['kt']:.4g} N/m, "
                  f"{rec['knobs'][-1]} {r[rec['knobs'][-1]]:.4g} "
                  f"-> phi {r['friction_angle_deg']['value']:.1f} deg, c {r['cohesion_pa']['value']:.0f} Pa "
                  f"({out / 'calibration.json'}, {rec['wall_seconds']:.0f} s)", file=sys.stderr)
        return 0
    return _run(go, args.scene)


def pooled_main(argv, prog):
    """python -m soil_lab pooled RECORD.json [--phi P --c C] [--out FILE.json]: the knobs a pooled fit of
    a calibration's runs gives for the target (soil_lab/pooled.py), and phi and c there with their intervals."""
    ap = argparse.ArgumentParser(prog=f"{prog} pooled", description=pooled_main.__doc__.split(":", 1)[1].strip())
    ap.add_argument("record", help="a calibration record (calibration.json)")
    ap.add_argument("--phi", type=float, help="target friction angle (deg; default the record's)")
    ap.add_argument("--c", type=float, help="target cohesion (Pa; default the record's)")
    ap.add_argument("--out", help="write the fit as JSON here")
    args = ap.parse_args(argv)
    from .pooled import pooled, pooled_line
    try:
        rec = json.loads(Path(args.record).read_text())
        out = pooled(rec, args.phi, args.c)
    except (OSError, ValueError, KeyError, TypeError) as exc:
        print(f"error: {args.record}: cannot fit ({type(exc).__name__}: {exc}); give a calibration.json that "
              "`soil_lab calibrate` wrote, with three knob pairs at its last springs' scale", file=sys.stderr)
        return 2
    except np.linalg.LinAlgError:
        print(f"error: {args.record}: the runs do not determine the fit (a knob that never moved); give a "
              "record whose runs vary both knobs", file=sys.stderr)
        return 2
    print(pooled_line(out))
    if args.out:
        Path(args.out).write_text(json.dumps(out, indent=1) + "\n")
    return 0


def root_main(argv, prog):
    """python -m soil_lab root-stiffness SCENE.yaml [--material root]: a straight root's axial stiffness EA
    (N per unit strain) and per metre of the root sheet's depth, 2D or 3D (soil_lab/roots.py)."""
    ap = argparse.ArgumentParser(prog=f"{prog} root-stiffness", description=root_main.__doc__.split(":", 1)[1].strip())
    ap.add_argument("scene")
    ap.add_argument("--material", default="root", help="the root material (default root)")
    ap.add_argument("--diameter", type=float, default=0.004, help="the root's diameter (m, default 0.004)")
    ap.add_argument("--height", type=float, default=0.03, help="the sample's length along the pull (m, default 0.03)")
    ap.add_argument("--width", type=float, default=0.042, help="3D: the sheet's width across (m, default 0.042)")
    ap.add_argument("--strain", type=float, default=0.005, help="the slope is read over 0.1 %% .. this (default 0.005)")
    ap.add_argument("--jitter", type=float, default=0.0, help="lattice jitter of the sample (default 0: perfect)")
    ap.add_argument("--out", help="write the reading as JSON here")
    args = ap.parse_args(argv)

    def go():
        from native_model import load_scene
        from .roots import axial_stiffness
        s = args.scene
        for key in ("diameter", "height", "width"):
            _positive(getattr(args, key), f"--{key}", s, 1.0)
        scene = load_scene(s)
        got = axial_stiffness(scene, args.material, args.diameter, args.height, args.width, jitter=args.jitter,
                              strain=args.strain)
        got["scene"], got["material"] = s, args.material
        if args.out:
            out = Path(args.out)
            out.parent.mkdir(parents=True, exist_ok=True)
            tmp = out.with_name(out.name + ".part")
            tmp.write_text(json.dumps(got, indent=1) + "\n")
            os.replace(tmp, out)
        print(f"[root] {s} ({args.material}, {got['dimensions']}D): EA {got['ea']:.4g} N, "
              f"{got['ea_per_m']:.4g} N/m of sheet depth ({got['n_elements']} elements, {got['links']} links, "
              f"{got['links_at_end']} at the end)")
        return 0
    return _run(go, args.scene)


def main(argv=None, prog="soil_lab"):
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["root-stiffness"]:
        return root_main(argv[1:], prog)
    if argv[:1] == ["calibrate"]:
        return calibrate_main(argv[1:], prog)
    if argv[:1] == ["pooled"]:
        return pooled_main(argv[1:], prog)
    ap = argparse.ArgumentParser(prog=prog, description=__doc__.splitlines()[0])
    ap.add_argument("scene")
    ap.add_argument("--material", default="soil", help="the element material to test (default soil)")
    ap.add_argument("--out", required=True, help="result directory")
    ap.add_argument("--tests", default=",".join(TESTS), help=f"comma-separated, of {', '.join(TESTS)}")
    ap.add_argument("--pressures", help="confining / normal stresses (Pa), comma-separated "
                                        "(default 0.5, 1, 2 x the block's mean overburden stress)")
    ap.add_argument("--samples", type=int, default=3, help="packings (seeds 1..N) per stress (default 3)")
    ap.add_argument("--size", default="0.04,0.08", help="biaxial and tension sample width,height (m); a 3D "
                    "scene's triaxial sample length,width,height, or width,height for a square section")
    ap.add_argument("--rate", type=float, default=0.25, help="biaxial axial strain rate (1/s, default 0.25)")
    ap.add_argument("--strain-max", type=float, default=0.30, help="biaxial axial strain at the end (default 0.3)")
    ap.add_argument("--rate-check", type=float, default=0.5,
                    help="the second biaxial rate as a fraction of --rate, one sample a stress (default 0.5; 0: none)")
    ap.add_argument("--jitter", type=float, help="hex packings: jitter of the samples (default the block's)")
    ap.add_argument("--seat-pressure", type=float, help="stress the samples are linked at (Pa; default the "
                                                        "block's mean overburden stress)")
    _servo_options(ap)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args(argv)

    def go():
        from native_model import load_scene
        from .lab import run_lab
        plan = plan_from(args)
        scene = load_scene(args.scene)
        lab, curves = run_lab(scene, plan, progress=not args.quiet)
        write_results(Path(args.out), lab, curves)
        if not args.quiet:
            print(f"[lab] {args.scene} ({args.material}) -> {args.out}/lab.json in {lab['wall_seconds']:.0f} s",
                  file=sys.stderr)
            print("\n".join(summary_lines(lab)), file=sys.stderr)
        return 0
    return _run(go, args.out)
