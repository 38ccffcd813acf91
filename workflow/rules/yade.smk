# YADE 2023.02a (Debian), headless, on the system Python.


rule run_yade:
    input:
        "results/{scene}/scene.json",
    output:
        timeseries="results/{scene}/yade/timeseries.csv",
        final="results/{scene}/yade/final.csv",
        meta="results/{scene}/yade/meta.json",
    log:
        "results/logs/yade_{scene}.log",
    benchmark:                 # the whole process (start-up, scene, output): process_seconds
        "results/benchmarks/{scene}/yade.tsv"
    params:
        py=PY,
    conda:
        "../envs/yade.yaml"
    shell:
        "yade -n -x yade_scripts/run_scene.py {input} --out results/{wildcards.scene}/yade > {log} 2>&1 "
        "|| {params.py} workflow/scripts/record_failure.py yade "
        "results/{wildcards.scene}/yade {log} $?"


rule yade:
    """Every configured scene YADE can express, on YADE alone."""
    input:
        [result(sid, "yade") for sid in SCENES if can_run("yade", sid)[0]],
