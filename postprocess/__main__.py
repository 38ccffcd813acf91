"""python -m postprocess {figures,summary,compare,measures} ..."""
import argparse
import json
import sys
from pathlib import Path

from . import analysis, measures, plots
from .io import load_run


def cmd_figures(args):
    run = load_run(args.run)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    made = []
    if run.has_blade:
        plots.force_curve([run], out / "force_displacement.png")
        made.append("force_displacement.png")
    if run.snapshots is not None and len(run.snapshots):
        plots.snapshots(run, out / "snapshots_material.png")
        plots.snapshots(run, out / "snapshots_force.png", colour_by="fcontact")
        made += ["snapshots_material.png", "snapshots_force.png"]
        if not args.no_animation:
            made.append(plots.animation(run, out / "cut").name)
    if run.links is not None:
        plots.clod_histogram(run, out / "clods.png")
        plots.crack_map(run, out / "cracks.png")
        made += ["clods.png", "cracks.png"]
    s = with_units(analysis.summary(run), run)
    (out / "summary.json").write_text(json.dumps(s, indent=2) + "\n")
    print(f"[postprocess] {args.run}: wrote {', '.join(made)}, summary.json -> {out}", file=sys.stderr)
    return 0


def cmd_compare(args):
    runs = [load_run(r) for r in args.runs]
    labels = args.labels.split(",") if args.labels else None
    if args.kind == "force":
        plots.force_curve(runs, args.out, labels)
    else:
        plots.rotation_plot(runs, labels or [str(r) for r in args.runs], args.out)
    return 0


def with_units(s, run):
    """The summary with a "units" entry: each measure's unit (a 2D force per the run's out-of-plane
    depth, postprocess/measures.py)."""
    depth = measures.run_depth(run.meta)
    units = {}
    for k in s:
        m = measures.lookup(k)
        if m is not None and m.unit:
            units[k] = measures.unit_of(m, depth)
    return {**s, "units": units}


def cmd_summary(args):
    run = load_run(args.run)
    print(json.dumps(with_units(analysis.summary(run), run), indent=2))
    return 0


def cmd_measures(args):
    text = measures.markdown()
    if args.out:
        Path(args.out).write_text(text)
    else:
        sys.stdout.write(text)
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(prog="postprocess", description=__doc__)
    sub = ap.add_subparsers(dest="cmd", required=True)
    f = sub.add_parser("figures", help="all figures of one run + summary.json")
    f.add_argument("run")
    f.add_argument("--out", required=True)
    f.add_argument("--no-animation", action="store_true")
    f.set_defaults(fn=cmd_figures)
    m = sub.add_parser("measures", help="every summary measure with its unit and definition (Markdown)")
    m.add_argument("--out", help="write it here (docs/measures.md) instead of stdout")
    m.set_defaults(fn=cmd_measures)
    c = sub.add_parser("compare", help="overlay several runs")
    c.add_argument("runs", nargs="+")
    c.add_argument("--out", required=True)
    c.add_argument("--labels")
    c.add_argument("--kind", choices=["force", "rotation"], default="force")
    c.set_defaults(fn=cmd_compare)
    s = sub.add_parser("summary", help="print the measured values of one run")
    s.add_argument("run")
    s.set_defaults(fn=cmd_summary)
    args = ap.parse_args(argv)
    return args.fn(args)


if __name__ == "__main__":
    sys.exit(main())
