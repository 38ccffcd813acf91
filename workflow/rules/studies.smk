# Studies: error against run time over a dt sweep, stability map, extreme cases.


rule wp_variant:
    """A work-precision variant {base}__{spec}: wp{fraction} (phase copies of a verification scene at
    dt = fraction x its stable bound; _r{k}: a timing repeat) or wc{factor}_p{k} (the cut on packing k
    at dt x factor)."""
    output:
        "results/scenes/{base}__{spec}.yaml",
    log:
        "results/logs/wp_variant_{base}__{spec}.log",
    wildcard_constraints:
        base=r"[A-Za-z0-9_\-]+",
        spec=r"w[pc][0-9.e\-]+(_[rp][0-9]+)?",
    params:
        text=lambda wc: wp_yaml(wc.base, wc.spec),
    conda:
        "../envs/python.yaml"
    script:
        "../scripts/write_text.py"


rule packing_variant:
    """A seeded packing of a scene (the variant {base}__p{k}): a hex block jittered with seed k,
    a poured block poured with seed k."""
    input:
        lambda wc: BASE_FILES[wc.base],
    output:
        "results/scenes/{base}__p{k}.yaml",
    log:
        "results/logs/packing_variant_{base}__p{k}.log",
    wildcard_constraints:
        base=r"[A-Za-z0-9_\-]+",
        k=r"[0-9]+",
    params:
        text=lambda wc: packing_yaml(wc.base, wc.k),
    conda:
        "../envs/python.yaml"
    script:
        "../scripts/write_text.py"


rule findings:
    """The paper's findings over several packings: mean and 95 % interval of each measure, and
    the verdict the interval of the paired difference supports."""
    input:
        findings_inputs,
    output:
        table=report(f"results/studies/{FINDINGS_FOLDER}/table.csv", caption="../report/findings.rst",
                     category="Paper findings", labels={"table": "findings"}),
        markdown=f"results/studies/{FINDINGS_FOLDER}/table.md",
        scenes_md=f"results/studies/{FINDINGS_FOLDER}/scenes.md",
        runs=f"results/studies/{FINDINGS_FOLDER}/runs.csv",
        plot=report(f"results/studies/{FINDINGS_FOLDER}/findings.png", caption="../report/findings.rst",
                    category="Paper findings", labels={"figure": "findings"}),
    log:
        f"results/logs/{FINDINGS_FOLDER}.log",
    params:
        findings=FINDINGS,
        scene_ids={f: scene_id(f) for f in FINDING_FILES},
    conda:
        "../envs/python.yaml"
    script:
        "../scripts/findings.py"


rule root_density:
    """Straight roots (the paper's spacings) and grown root mats (CPlantBox) over packings: draft, links
    broken and loosening against root length density, one axis for both kinds."""
    input:
        root_density_inputs,
    output:
        table="results/studies/root_density/table.csv",
        summary=report("results/studies/root_density/summary.csv", caption="../report/root_density.rst",
                       category="Real roots", labels={"table": "root density"}),
        plot=report("results/studies/root_density/measures_vs_rld.png", caption="../report/root_density.rst",
                    category="Real roots", labels={"figure": "measures against root length density"}),
        snapshots=report("results/studies/root_density/snapshots.png", caption="../report/root_snapshots.rst",
                         category="Real roots", labels={"figure": "grown root mats cut"}),
        markdown="results/studies/root_density/summary.md",
    log:
        "results/logs/root_density.log",
    params:
        study=ROOT_STUDY,
        scene_ids={f: scene_id(f) for f in ROOT_FILES},
    conda:
        "../envs/python.yaml"
    script:
        "../scripts/root_density.py"


rule paper_figures:
    """The README's figures (docs/figures/) from the paper-size runs on the hex lattice."""
    input:
        findings_inputs,
    output:
        "docs/figures/index.txt",
    log:
        "results/logs/paper_figures.log",
    params:
        scene_ids={f: scene_id(f) for f in FINDING_FILES},
    conda:
        "../envs/python.yaml"
    script:
        "../scripts/paper_figures.py"


rule work_precision:
    """Error against the engine's own stepping time over a dt sweep from the stable bound down, every
    verification scene on every engine that runs it: regimes, observed order with its interval."""
    input:
        runs=lambda wc: sorted({result(sid, e) for sid, e in wp_runs()} | {result(sid, e, "final.csv") for sid, e in wp_runs()}),
        scenes=lambda wc: sorted({f"results/scenes/{sid}.yaml" for sid, e in wp_runs()}),
    output:
        table="results/studies/work_precision/table.csv",
        plot=report("results/studies/work_precision/work_precision.png", caption="../report/work_precision.rst",
                    category="Studies", subcategory="work precision"),
        dt_plot=report("results/studies/work_precision/error_vs_dt.png", caption="../report/work_precision.rst",
                       category="Studies", subcategory="work precision"),
    log:
        "results/logs/work_precision.log",
    params:
        runs=lambda wc: {f"{sid}/{e}": list(v) for (sid, e), v in wp_runs().items()},
        scenes=lambda wc: {b: dict(s, bound=wp_bound(b)) for b, s in WP_SCENES.items()},
        expected=config.get("expected"),
        plateaus=lambda wc: WP.get("plateaus", {}),
    conda:
        "../envs/python.yaml"
    script:
        "../scripts/work_precision.py"


rule work_precision_cut:
    """The cut as an ensemble: the error of the mean draft over packings against native's fine-dt
    ensemble on the same packings, with its 95 % interval, against the stepping time."""
    input:
        lambda wc: sorted({result(sid, e, n) for sid, e in wp_cut_runs() for n in ("meta.json", "timeseries.csv")}),
    output:
        table="results/studies/work_precision/cut_table.csv",
        plot=report("results/studies/work_precision/cut.png", caption="../report/work_precision_cut.rst",
                    category="Studies", subcategory="work precision"),
    log:
        "results/logs/work_precision_cut.log",
    params:
        runs=lambda wc: {f"{sid}/{e}": list(v) for (sid, e), v in wp_cut_runs().items()},
        cut=WP_CUT,
    conda:
        "../envs/python.yaml"
    script:
        "../scripts/work_precision_cut.py"


rule work_precision_cost:
    """The headline: each engine's stepping time to reach 1 % (or the finest error every engine
    reaches) on each scene."""
    input:
        table="results/studies/work_precision/table.csv",
        cut=lambda wc: ["results/studies/work_precision/cut_table.csv"] if WP_CUT else [],
    output:
        csv=report("results/studies/work_precision/cost.csv", caption="../report/work_precision_cost.rst",
                   category="Studies", subcategory="work precision"),
        markdown="results/studies/work_precision/cost.md",
    log:
        "results/logs/work_precision_cost.log",
    params:
        target=WP.get("target", 0.01),
    conda:
        "../envs/python.yaml"
    script:
        "../scripts/work_precision_cost.py"


rule stability_map:
    output:
        plot=report("results/studies/stability/map.png", caption="../report/stability.rst",
                    category="Studies", subcategory="stability"),
        table="results/studies/stability/map.csv",
    log:
        "results/logs/stability_map.log",
    params:
        dimensions=2,
    conda:
        "../envs/python.yaml"
    script:
        "../scripts/stability_map.py"


rule stability_map_3d:
    """The same map for the 3D engine: the one-contact probes for spheres, and a packed FCC block
    against the FCC lattice's bound."""
    output:
        plot=report("results/studies/stability/map3d.png", caption="../report/stability3d.rst",
                    category="Studies", subcategory="stability"),
        table="results/studies/stability/map3d.csv",
    log:
        "results/logs/stability_map_3d.log",
    params:
        dimensions=3,
    conda:
        "../envs/python.yaml"
    script:
        "../scripts/stability_map.py"


rule extreme_cases:
    output:
        html=report("results/studies/extreme_cases.html", caption="../report/extreme.rst",
                    category="Studies", subcategory="stability"),
        csv="results/studies/extreme_cases.csv",
    log:
        "results/logs/extreme_cases.log",
    params:
        engines=ENGINES,
    conda:
        "../envs/python.yaml"
    script:
        "../scripts/extreme_cases.py"


rule bench:
    """Native (1, 2 threads) against YADE and LIGGGHTS on the same scenes, in one run."""
    output:
        bench=report("results/bench/bench.csv", caption="../report/bench.rst", category="Studies",
                     subcategory="speed"),
        ceiling=report("results/bench/ceiling.csv", caption="../report/ceiling.rst", category="Studies",
                       subcategory="speed"),
        markdown="results/bench/bench.md",
    log:
        "results/logs/bench.log",
    # the two cores its 2-thread runs use, so that no job runs beside it there (a pipeline run had
    # timed the 2-thread settle_2856 beside other jobs: 2.0e6 element-steps/s against 2.3e7 on one);
    # not workflow.cores, which a cluster run (no --cores) does not define
    threads: 2
    params:
        py=PY,
        engines=",".join(ENGINES),
        options=lambda wc: bench_options(),
    conda:
        "../envs/python.yaml"
    shell:
        "{params.py} -m benchmarks bench --out {output.bench} --ceiling-out {output.ceiling} --engines {params.engines} "
        "{params.options} "
        "> {log} 2>&1 "
        "|| (tail -5 {log} >&2; exit 1)"


rule sweep_variant:
    """One variant of a sweep (studies.sweeps): the base scene with the varied keys set, on one packing."""
    output:
        "results/scenes/sweep_{study}__v{i}_p{k}.yaml",
    log:
        "results/logs/sweep_variant_{study}__v{i}_p{k}.log",
    wildcard_constraints:
        study=SWEEP_NAME,
        i=r"[0-9]+",
        k=r"[0-9]+",
    params:
        text=lambda wc: SWEEP_VARIANTS[wc.study][f"sweep_{wc.study}__v{wc.i}_p{wc.k}"]["yaml"],
    conda:
        "../envs/python.yaml"
    script:
        "../scripts/write_text.py"


rule sweep_summary:
    """A sweep's own table (a row per variant and packing), summary (mean and 95 % interval over the
    packings) and plots (each measure against each varied key)."""
    input:
        lambda wc: [result(sid, "native") for sid in SWEEP_VARIANTS[wc.study]],
    output:
        table="results/studies/{study}/table.csv",
        summary=report("results/studies/{study}/summary.csv", caption="../report/sweep.rst",
                       category="Studies", subcategory="{study}", labels={"study": "{study}", "table": "summary"}),
        units="results/studies/{study}/summary.units.csv",
        comparison="results/studies/{study}/comparison.csv",
    log:
        "results/logs/sweep_summary_{study}.log",
    wildcard_constraints:
        study=SWEEP_NAME,
    params:
        variants=lambda wc: {sid: {k: v for k, v in spec.items() if k != "yaml"}
                             for sid, spec in SWEEP_VARIANTS[wc.study].items()},
        measures=lambda wc: sweep_measures(wc.study),
        reference=lambda wc: SWEEPS[wc.study].get("reference"),
    conda:
        "../envs/python.yaml"
    script:
        "../scripts/sweep_summary.py"


rule sweep_plot:
    """One measure of a sweep against each varied key: mean and 95 % interval over the packings."""
    input:
        table="results/studies/{study}/table.csv",
        summary="results/studies/{study}/summary.csv",
        units="results/studies/{study}/summary.units.csv",
        comparison="results/studies/{study}/comparison.csv",
    output:
        report("results/studies/{study}/{measure}.png", caption="../report/sweep.rst", category="Studies",
               subcategory="{study}", labels={"study": "{study}", "figure": "{measure}"}),
    log:
        "results/logs/sweep_plot_{study}_{measure}.log",
    wildcard_constraints:
        study=SWEEP_NAME,
        measure=r"[a-z_0-9]+",
    params:
        varied=lambda wc: list(SWEEPS[wc.study]["vary"]),
        reference=lambda wc: SWEEPS[wc.study].get("reference"),
    conda:
        "../envs/python.yaml"
    script:
        "../scripts/sweep_plot.py"
