"""The pipeline's logic as plain functions of explicit inputs (the configuration, scene dicts, the
engines' capabilities), imported by ``workflow/rules/common.smk`` as ``pipeline`` (pyproject.toml maps
the name to this folder) and unit-tested in tests/test_pipeline_lib.py without Snakemake running:

* ``scenes``: scene ids, packings, sweep variants, shared consolidations;
* ``engines``: which engine can run which scene, and why not;
* ``studies``: the studies' checks, runs, targets and variant scenes.

A mistake in the configuration is a :class:`ConfigError`: one line naming the key and the fix.
"""


class ConfigError(Exception):
    """A mistake in the pipeline's configuration (common.smk turns it into Snakemake's WorkflowError)."""
