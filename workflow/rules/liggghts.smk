# LIGGGHTS 3.8.0 (Debian): scenes without tension, sphere mass, no stages.


rule run_liggghts:
    input:
        "results/{scene}/scene.json",
    output:
        timeseries="results/{scene}/liggghts/timeseries.csv",
        final="results/{scene}/liggghts/final.csv",
        meta="results/{scene}/liggghts/meta.json",
    log:
        "results/logs/liggghts_{scene}.log",
    benchmark:                 # the whole process (start-up, scene, output): process_seconds
        "results/benchmarks/{scene}/liggghts.tsv"
    params:
        py=PY,
    conda:
        "../envs/liggghts.yaml"
    shell:
        "{params.py} -m liggghts_scripts run {input} --out results/{wildcards.scene}/liggghts > {log} 2>&1 "
        "|| {params.py} workflow/scripts/record_failure.py liggghts "
        "results/{wildcards.scene}/liggghts {log} $?"


rule liggghts:
    """Every configured scene LIGGGHTS can express, on LIGGGHTS alone."""
    input:
        [result(sid, "liggghts") for sid in SCENES if can_run("liggghts", sid)[0]],
