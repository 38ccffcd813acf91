"""python -m benchmarks bench [...]: see benchmarks/bench.py."""
import argparse
import sys
from pathlib import Path


def cmd_bench(args):
    from .bench import report, run_bench
    ceiling_out = args.ceiling_out or Path(args.out).with_name("ceiling.csv")
    rows, bounds = run_bench(args.out, ceiling_out, steps=args.steps, full=args.full,
                             engines=tuple(args.engines.split(",")), repeat=args.repeat,
                             repeat_external=args.repeat_external,
                             only=tuple(args.only.split(",")) if args.only else None)
    text = report(rows, bounds)
    print(text)
    md = Path(args.out).with_name("bench.md")     # the README copies this (tools/readme_tables.py)
    md.write_text("```\n" + text + "\n```\n")
    print(f"-> {args.out}, {ceiling_out}, {md}", file=sys.stderr)
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("bench", help="the same scenes on native (1, 2 threads), YADE and LIGGGHTS: element-steps/s")
    c.add_argument("--out", default="results/bench/bench.csv")
    c.add_argument("--ceiling-out", help="the bare-kernel comparison's CSV (default: ceiling.csv beside --out)")
    c.add_argument("--steps", type=int, default=2000)
    c.add_argument("--full", action="store_true", help="also the full paper schedule of fig09 (about a minute)")
    c.add_argument("--engines", default="native,yade,liggghts")
    c.add_argument("--repeat", type=int, default=3,
                   help="runs of each native case, interleaved; the median is reported (default 3)")
    c.add_argument("--repeat-external", type=int, default=1,
                   help="runs of each YADE and LIGGGHTS case; the median is reported (default 1)")
    c.add_argument("--only", help="comma-separated case names to run (e.g. settle3d_63504,cut3d_63504; "
                                  "--full for the 3D ones); default: every case")
    c.set_defaults(fn=cmd_bench)
    args = ap.parse_args(argv)
    return args.fn(args)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
