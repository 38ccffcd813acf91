"""The command line every scene-writing script shares: write the files, or check them.

    python scenes/make_scenes.py            # (re)write the files that differ
    python scenes/make_scenes.py --check    # compare only; exit 1 naming each file that differs
"""
import argparse
import sys
from pathlib import Path


def main(description, files, argv=None):
    """files: {path: text}, what the generator makes.  Returns the exit code."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--check", action="store_true",
                    help="compare the generated text with the files on disk and write nothing; "
                         "exit 1 if any file differs or is missing")
    args = ap.parse_args(argv)
    stale = [Path(p) for p, text in files.items() if not Path(p).is_file() or Path(p).read_text() != text]
    if args.check:
        for p in stale:
            print(f"differs from its generator: {p}", file=sys.stderr)
        print(f"{len(files) - len(stale)} of {len(files)} files up to date", file=sys.stderr)
        return 1 if stale else 0
    for p in stale:
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(files[p] if p in files else files[str(p)])
    print(f"wrote {len(stale)} of {len(files)} files ({len(files) - len(stale)} already up to date)", file=sys.stderr)
    return 0
