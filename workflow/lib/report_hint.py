"""The report's command, said when it is asked for with another configuration than the last run's."""
import json
import shlex
from pathlib import Path


def hint(last_file, configfiles, argv):
    """A note naming the command that builds the last run's report, or "" (no last run recorded, or the
    same config files)."""
    try:
        last = json.loads(Path(last_file).read_text())
    except (OSError, ValueError):
        return ""
    if sorted(last) == sorted(configfiles):
        return ""
    report = next((argv[k + 1] for k, a in enumerate(argv[:-1]) if a == "--report"), "results/report.zip")
    extra = " ".join(f"--configfile {shlex.quote(f)}" for f in last)
    given = ", ".join(configfiles) or "config/config.yaml (the default)"
    return (f"note: the last run used {', '.join(last) or 'config/config.yaml'} and this report asks for "
            f"{given}; its report is: snakemake --report {report} {extra}".rstrip())
