# Studies: error against run time over a dt sweep, stability map, extreme cases.


rule dt_variant:
    """A copy of a scene with dt scaled by a factor (the study variant {base}__dt{factor})."""
    input:
        lambda wc: SCENE_FILES[wc.base],
    output:
        "results/scenes/{base}__dt{factor}.yaml",
    wildcard_constraints:
        base=r"[A-Za-z0-9_\-]+",
        factor=r"[0-9.e\-]+",
    script:
        "../scripts/make_variant.py"


def _conv_inputs(wc):
    conv = STUDIES["convergence"]
    return [result(f"verification_{b}__dt{f:g}", e) for b in conv["scenes"] for f in conv["dt_factors"]
            for e in engines_for(f"verification_{b}")]


rule convergence:
    input:
        _conv_inputs,
    output:
        plot=report("results/studies/convergence/error_vs_time.png", caption="../report/convergence.rst",
                    category="Studies", subcategory="error against run time"),
        table="results/studies/convergence/table.csv",
    params:
        conv=lambda wc: STUDIES["convergence"],
        engines={b: None for b in []},
        expected=config.get("expected"),
    script:
        "../scripts/convergence.py"


def _cut_inputs(wc):
    conv = STUDIES["convergence"]
    base = f"small_{conv['cut_scene']}"
    runs = [result(f"{base}__dt{f:g}", e, "timeseries.csv") for f in conv["cut_dt_factors"] for e in engines_for(base)]
    return runs + [result(f"{base}__dt{conv['cut_reference_factor']:g}", "native", "timeseries.csv")]


rule cut_convergence:
    input:
        _cut_inputs,
    output:
        plot=report("results/studies/convergence/cut_error_vs_time.png", caption="../report/cut_convergence.rst",
                    category="Studies", subcategory="error against run time"),
        table="results/studies/convergence/cut_table.csv",
    params:
        conv=lambda wc: STUDIES["convergence"],
    script:
        "../scripts/cut_convergence.py"


rule stability_map:
    output:
        plot=report("results/studies/stability/map.png", caption="../report/stability.rst",
                    category="Studies", subcategory="stability"),
        table="results/studies/stability/map.csv",
    script:
        "../scripts/stability_map.py"


rule extreme_cases:
    output:
        html=report("results/studies/extreme_cases.html", caption="../report/extreme.rst",
                    category="Studies", subcategory="stability"),
        csv="results/studies/extreme_cases.csv",
    params:
        engines=ENGINES,
    log:
        "results/logs/extreme_cases.log",
    script:
        "../scripts/extreme_cases.py"
