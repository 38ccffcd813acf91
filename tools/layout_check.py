"""Fingerprint the engine's outputs, to show that a refactor changed nothing but the layout.

Runs every verification scene and every small scene on one thread (and one jittered packing, two
small scenes on two threads, and the small cut through a saved state and --resume), and writes one line per output file:
``sha256  scene/file``.  Run it on the commit you start from and on your change, then ``diff``:

    python tools/layout_check.py --out /tmp/before.txt          # at the starting commit
    python tools/layout_check.py --out /tmp/after.txt           # at the change
    diff /tmp/before.txt /tmp/after.txt && echo byte-identical

Each scene runs in a fresh process (``python -m native_model run``), as the pipeline runs it.
"""
from __future__ import annotations

import argparse
import hashlib
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FILES = ("final.csv", "timeseries.csv")


def scenes() -> list[Path]:
    out = sorted((ROOT / "scenes" / "verification").glob("*.yaml"))
    out = [p for p in out if p.name != "expected.yaml"]
    return out + sorted((ROOT / "scenes" / "small").glob("*.yaml"))


def jittered(work: Path) -> Path:
    """The small root scene as packing 3 of a study (the packing's seed set, nothing else)."""
    import yaml

    doc = yaml.safe_load((ROOT / "scenes" / "small" / "fig09_root12_v04.yaml").read_text())
    doc["block"]["seed"] = 3
    doc["block"].setdefault("jitter", 0.05)
    path = work / "fig09_root12_v04_seed3.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def run(args: list[str], out: Path | None = None, threads: int = 1) -> int:
    """Run one scene; its exit code (a run stopped as unstable still writes its outputs)."""
    cmd = [sys.executable, "-m", "native_model", "run", "--quiet", "--threads", str(threads), "--allow-unstable-dt",
           *args]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    if done.returncode != 0 and (out is None or not (out / "final.csv").is_file()):
        sys.exit(f"layout_check: {' '.join(args)} failed:\n{done.stderr.strip()}")
    return done.returncode


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="file for the fingerprint lines")
    args = ap.parse_args()
    lines = []
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        cases = [(p.parent.name + "/" + p.stem, [str(p)], 1) for p in scenes()]
        seeded = jittered(work)
        cases.append(("small/" + seeded.stem, [str(seeded)], 1))
        for name in ("fig09_root12_v04", "cut_bonded_yade"):      # the threaded step: its own bits, run to run
            cases.append(("threads2/" + name, [str(ROOT / "scenes" / "small" / f"{name}.yaml")], 2))
        state = work / "cut.npz"
        cut = ROOT / "scenes" / "small" / "fig12_simple_soil.yaml"
        run(["--consolidate-only", str(state), str(cut)])
        cases.append(("resume/fig12_simple_soil", ["--resume", str(state), str(cut)], 1))
        for name, argv, threads in cases:
            out = work / name
            rc = run(["--out", str(out), *argv], out, threads)
            for f in FILES:
                lines.append(f"{digest(out / f)}  {name}/{f}")
            lines.append(f"exit {rc}  {name}")
            print(f"{name}: done", file=sys.stderr, flush=True)
    Path(args.out).write_text("\n".join(lines) + "\n")
    print(f"{len(lines)} fingerprints in {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
