# Per scene: the engines side by side; then one table over all scenes.


rule compare_scene:
    input:
        lambda wc: [result(wc.scene, e) for e in engines_for(wc.scene)],
    output:
        metrics=report("results/compare/{scene}/metrics.csv", caption="../report/metrics.rst",
                       category="Scenes", subcategory="{scene}", labels={"scene": "{scene}", "figure": "metrics"}),
        overview=report("results/compare/{scene}/overview.png", caption="../report/overview.rst",
                        category="Scenes", subcategory="{scene}", labels={"scene": "{scene}", "figure": "overview"}),
    log:
        "results/logs/compare_{scene}.log",
    params:
        engines=lambda wc: engines_for(wc.scene),
        expected=config.get("expected"),
    conda:
        "../envs/python.yaml"
    script:
        "../scripts/compare_scene.py"


rule summary_table:
    input:
        [f"results/compare/{sid}/metrics.csv" for sid in SCENES if engines_for(sid)],
    output:
        csv="results/compare/summary.csv",
        html=report("results/compare/summary.html", caption="../report/summary.rst", category="Summary",
                    labels={"table": "agreement"}),
    log:
        "results/logs/summary_table.log",
    params:
        skipped=lambda wc: {sid: {e: can_run(e, sid)[1] for e in ENGINES if not can_run(e, sid)[0]}
                            for sid in SCENES},
    conda:
        "../envs/python.yaml"
    script:
        "../scripts/summary_table.py"


rule check_runs:
    """The last job: fails, naming them, when runs were recorded as failed (snakemake --keep-going)."""
    input:
        "results/compare/summary.csv",
    output:
        "results/compare/runs_ok.txt",
    log:
        "results/logs/check_runs.log",
    conda:
        "../envs/python.yaml"
    script:
        "../scripts/check_runs.py"
