# The tests too long for the default run (pytest's `slow` mark: paper-scale or long checks), as a
# target of their own: snakemake --cores 2 results/checks/slow_tests.xml (not in `all`).


rule slow_tests:
    """Every test marked slow, on this checkout: a JUnit XML of their outcomes (pytest's own)."""
    output:
        "results/checks/slow_tests.xml",
    log:
        "results/logs/slow_tests.log",
    threads: 2
    params:
        py=PY,
    conda:
        "../envs/python.yaml"
    shell:
        "{params.py} -m pytest -m slow -n {threads} -p no:cacheprovider --junitxml {output} > {log} 2>&1 "
        "|| (tail -20 {log} >&2; exit 1)"
