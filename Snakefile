# The project's pipeline: every scene on every engine that can express it, compared.
#
#   snakemake --cores 2                                   # default: verification + small scenes
#   snakemake --cores 2 --configfile config/paper.yaml    # paper-size scenes
#   snakemake --cores 2 --config 'engines=[yade]'         # one engine alone (and what depends on it)
#   snakemake --report results/report.zip                 # the report
import json
import os
import sys
from pathlib import Path

from snakemake.utils import min_version, validate

min_version("9.0")


configfile: "config/config.yaml"


# Snakemake hands a cluster's job steps --configfiles but not --replace-workflow-config
# (snakemake/spawn_jobs.py), so a job step would merge config/config.yaml back into a config that
# replaced it (and ask for inputs the main process never made); the main process hands the config it
# runs to its jobs in the environment (envvars, common.smk).
if workflow.is_main_process:
    os.environ["RMS_CONFIG"] = json.dumps(config)
elif os.environ.get("RMS_CONFIG"):
    config.clear()
    config.update(json.loads(os.environ["RMS_CONFIG"]))


# the names a configuration uses (engines, scene files, sweeps' keys and measures), each mistake one
# line with the closest valid name; then the schema for the rest (workflow/lib/checks.py)
from native_model.scene_keys import dotted_key  # noqa: E402
from pipeline import ConfigError  # noqa: E402
from pipeline.checks import check_config  # noqa: E402
from postprocess.measures import numeric as _measures  # noqa: E402

try:
    check_config(config, _measures(), dotted_key)
except ConfigError as exc:
    sys.stderr.write(f"error: {exc}\n")
    sys.exit(2)
validate(config, "workflow/schemas/config.schema.yaml")


include: "workflow/rules/common.smk"
include: "workflow/rules/native.smk"
include: "workflow/rules/yade.smk"
include: "workflow/rules/liggghts.smk"
include: "workflow/rules/compare.smk"
include: "workflow/rules/studies.smk"
include: "workflow/rules/lab.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/checks.smk"


onstart:
    os.environ["RMS_RECORD_FAILURES"] = "1" if workflow.execution_settings.keep_going else "0"


# The report is built from a configuration's own outputs: a report asked for without the --configfile
# its run had fails on the first file it lacks.  The last successful run's config files are kept, and a
# report asked for with others is told the command that builds it (workflow/lib/report_hint.py).
LAST_CONFIG = "results/.last_run_configfiles.json"


onsuccess:
    if not workflow.output_settings.dryrun:
        Path(LAST_CONFIG).parent.mkdir(parents=True, exist_ok=True)
        Path(LAST_CONFIG).write_text(json.dumps([os.path.relpath(f) for f in workflow.overwrite_configfiles]))


if workflow.is_main_process and "--report" in sys.argv:
    from pipeline.report_hint import hint  # noqa: E402

    _hint = hint(LAST_CONFIG, [os.path.relpath(f) for f in workflow.overwrite_configfiles], sys.argv)
    if _hint:
        sys.stderr.write(_hint + "\n")


rule all:
    input:
        all_targets(),
    default_target: True
