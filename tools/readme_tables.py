"""Copy tables the pipeline wrote into the README and the docs/ pages, between markers that name the file:

    <!-- table: results/studies/findings/table.md -->
    ... (replaced) ...
    <!-- end table -->

    python tools/readme_tables.py            # after the pipeline run that wrote the tables
    python tools/readme_tables.py --check    # exit 1 naming a marker whose file is missing
    python tools/readme_tables.py docs/sandy_loam.md   # one page (its config's run alone)

The README's tables of results are never typed by hand: they are these files, and the line
after the closing marker says which run made them (commit and date of the copy).
"""
import re
import subprocess
import sys
from datetime import date
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BLOCK = re.compile(r"(<!-- table: (?P<file>\S+) -->\n)(?P<body>.*?)(<!-- end table -->\n)", re.S)


def commit():
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def main(argv):
    named = [ROOT / a for a in argv if a.endswith(".md")]        # pages named: those only
    pages = named or [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md"))
    for page in pages:
        missing = [m["file"] for m in BLOCK.finditer(page.read_text()) if not (ROOT / m["file"]).is_file()]
        if missing:
            print(f"error: {page.relative_to(ROOT)}: no pipeline output {', '.join(missing)}; run the pipeline "
                  "that writes it first", file=sys.stderr)
            return 1
    if "--check" in argv:
        return 0
    for page in pages:
        fill_page(page)
    return 0


def fill_page(readme):
    text = readme.read_text()
    stamp = f"(copied from the pipeline's `{{}}` at commit {commit()}, {date.today().isoformat()})\n"

    def fill(m):
        body = (ROOT / m["file"]).read_text()
        if m["body"].startswith(body + "\n(copied from"):      # unchanged: keep the stamp of the run that made it
            return m.group(0)
        return m.group(1) + body + "\n" + stamp.format(m["file"]) + m.group(4)

    new, n = BLOCK.subn(fill, text)
    readme.write_text(new)
    if n:
        print(f"{readme.relative_to(ROOT)}: {n} table(s) copied")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
