# The native engine.


rule native_consolidate:
    """One consolidation for scenes that differ only in the cut (e.g. a speed sweep), or a copy of a
    smaller c_d's state when that one cut no link (the states it tries first)."""
    input:
        scene=lambda wc: scene_yaml(state_owner(wc.sig)[0]),
        below=lambda wc: [f"results/states/{s}.npz" for s in state_owner(wc.sig)[1]],
    output:
        "results/states/{sig}.npz",
    log:
        "results/logs/native_consolidate_{sig}.log",
    params:
        py=PY,
        shared=lambda wc, input: f"--shared-state {' '.join(input.below)}" if input.below else "",
    conda:
        "../envs/python.yaml"
    shell:
        "{params.py} -m native_model run {input.scene} --consolidate-only {output} {params.shared} 2> {log} "
        "|| (cat {log} >&2; exit 1)"


rule run_native:
    input:
        scene=lambda wc: scene_yaml(wc.scene),
        state=lambda wc: [f"results/states/{s}.npz" for s in states_of(wc.scene)],
    output:
        timeseries="results/{scene}/native/timeseries.csv",
        final="results/{scene}/native/final.csv",
        meta="results/{scene}/native/meta.json",
    log:
        "results/logs/native_{scene}.log",
    benchmark:                 # the whole process (start-up, scene, output): process_seconds
        "results/benchmarks/{scene}/native.tsv"
    params:
        py=PY,
        resume=lambda wc, input: f"--shared-state {' '.join(input.state)}" if input.state else "",
    conda:
        "../envs/python.yaml"
    shell:
        "{params.py} -m native_model run {input.scene} --out results/{wildcards.scene}/native {params.resume} "
        "--quiet 2> {log} || {params.py} workflow/scripts/record_failure.py "
        "native results/{wildcards.scene}/native {log} $?"


rule resolve_scene:
    """The scene with every element written out: what YADE and LIGGGHTS read."""
    input:
        lambda wc: scene_yaml(wc.scene),
    output:
        "results/{scene}/scene.json",
    log:
        "results/logs/resolve_{scene}.log",
    params:
        py=PY,
    conda:
        "../envs/python.yaml"
    shell:
        "{params.py} -m native_model resolve {input} --out {output} 2> {log} || (cat {log} >&2; exit 1)"


rule native:
    """Every configured scene on the native engine alone."""
    input:
        [result(sid, "native") for sid in SCENES],
