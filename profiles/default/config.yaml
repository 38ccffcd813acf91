# Used by every plain `snakemake` run in this folder (Snakemake's default workflow profile):
# a pipeline stopped half way (Ctrl-C, SIGTERM, a killed SSH session) reruns, when started again,
# exactly the jobs that did not finish, instead of refusing with IncompleteFilesException.
rerun-incomplete: true
# A config given with --configfile is the whole configuration: it replaces config/config.yaml instead of
# extending it, so studies it does not ask for (the default's work precision, stability, bench) do not run.
replace-workflow-config: true
