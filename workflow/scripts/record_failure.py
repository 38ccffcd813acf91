"""A run that failed: fail the job, or, under ``snakemake --keep-going``, record the failure as the
run's result so that the comparison, the summary and the report still get built.

    python workflow/scripts/record_failure.py ENGINE OUT LOG EXIT_CODE      (RMS_RECORD_FAILURES=1 under -k)

Called by the run rules when the engine exits non-zero.  Without --keep-going: prints the
engine's error lines and exits 1 (the job fails as before).  With it: leaves an engine's own
"unstable" result as it is, otherwise writes meta.json (status "failed", the error line, the exit
code) and header-only timeseries.csv / final.csv, and exits 0; the rule ``check_runs`` then fails
the workflow at its end, after the summary, naming every failed run.
"""
import json
import os
import re
import sys
from pathlib import Path

engine, out, log, code = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3]), sys.argv[4]
text = log.read_text(errors="replace") if log.exists() else ""
errors = [ln for ln in text.splitlines() if re.match(r"^(error|unstable)\b", ln)]
if os.environ.get("RMS_RECORD_FAILURES") != "1":
    print("\n".join(errors) or text[-2000:], file=sys.stderr)
    sys.exit(1)
meta_path = out / "meta.json"
try:
    kept = json.loads(meta_path.read_text()).get("status") == "unstable"
except (OSError, ValueError):
    kept = False
if not kept:
    out.mkdir(parents=True, exist_ok=True)
    message = errors[-1] if errors else (text.strip().splitlines() or [f"exit {code}"])[-1]
    (out / "timeseries.csv").write_text("t,kinetic_energy,elastic_energy,potential_energy,dissipated_energy,"
                                        "external_work,n_contacts,n_links,n_links_broken,max_overlap_ratio\n")
    (out / "final.csv").write_text("id,material,x,y,r,vx,vy,omega,theta,fixed\n")
    meta_path.write_text(json.dumps({"engine": engine, "status": "failed", "exit_code": int(code),
                                     "message": message[:500], "log": str(log)}, indent=2) + "\n")
print(f"[keep-going] {engine} run in {out} failed (exit {code}): recorded as a failed row", file=sys.stderr)
