# The project's pipeline: every scene on every engine that can express it, compared.
#
#   snakemake --cores 2                                   # default: verification + small scenes
#   snakemake --cores 2 --configfile config/paper.yaml    # paper-size scenes
#   snakemake --cores 2 --config 'engines=[yade]'         # one engine alone (and what depends on it)
#   snakemake --report results/report.zip                 # the report
import json
import os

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


validate(config, "workflow/schemas/config.schema.yaml")


include: "workflow/rules/common.smk"
include: "workflow/rules/native.smk"
include: "workflow/rules/yade.smk"
include: "workflow/rules/liggghts.smk"
include: "workflow/rules/compare.smk"
include: "workflow/rules/studies.smk"
include: "workflow/rules/lab.smk"
include: "workflow/rules/report.smk"


onstart:
    os.environ["RMS_RECORD_FAILURES"] = "1" if workflow.execution_settings.keep_going else "0"


rule all:
    input:
        all_targets(),
    default_target: True
