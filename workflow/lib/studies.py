"""The studies' checks, runs, targets and variant scenes, from the configuration's ``studies``."""
from pathlib import Path

import yaml

from . import ConfigError
from .scenes import dump, scene_id, with_packing

SWEEP_MEASURES = ("mean_draft", "peak_draft", "links_broken")
LAB_OPTIONS = {"samples": "--samples", "jitter": "--jitter", "size": "--size", "rate": "--rate",
               "strain_max": "--strain-max", "pressures": "--pressures", "material": "--material",
               "tests": "--tests", "rate_check": "--rate-check",
               "seat_window": "--seat-window"}


def check_theory(theory, sweeps):
    """studies.theory: each names sweeps of the depth alone (blade.depth) and lab options the lab knows."""
    for name, th in theory.items():
        where = f"studies.theory.{name}"
        if name in sweeps:
            raise ConfigError(f"{where}: the name is a sweep's too (they share results/studies/{name}/); rename it")
        if not isinstance(th, dict) or not th.get("sweeps"):
            raise ConfigError(f"{where}: give sweeps: [names of studies.sweeps that vary blade.depth]")
        for sw in th["sweeps"]:
            if sw not in sweeps:
                raise ConfigError(f"{where}.sweeps: {sw!r} is not a sweep; use one of: {', '.join(sweeps) or '(none)'}")
            if list(sweeps[sw]["vary"]) != ["blade.depth"]:
                raise ConfigError(f"{where}.sweeps: {sw!r} varies {list(sweeps[sw]['vary'])}; the theory "
                                  "study compares draft against depth: vary blade.depth alone")
        for key in th.get("lab") or {}:
            if key not in LAB_OPTIONS:
                raise ConfigError(f"{where}.lab: unknown option {key!r}; use some of: {', '.join(LAB_OPTIONS)}")
        tests = (th.get("lab") or {}).get("tests", ["biaxial", "tension", "interface"])
        if not {"biaxial", "interface"} <= set(tests):
            raise ConfigError(f"{where}.lab.tests: the equation needs phi and c (biaxial) and delta (interface); "
                              "list both")


def lab_options(lab):
    """A theory study's ``lab`` mapping as soil_lab options."""
    out = []
    for key, value in (lab or {}).items():
        if isinstance(value, (list, tuple)):
            value = ",".join(v if isinstance(v, str) else f"{v:g}" for v in value)
        out.append(f"{LAB_OPTIONS[key]} {value}")
    return " ".join(out)


def sweep_measures(study):
    return list(study.get("measures", SWEEP_MEASURES))


def bench_options(bench):
    """studies.bench: true (the quick bench) or {full: true, repeat_external: 3} (config/bench.yaml)."""
    if not isinstance(bench, dict):
        return ""
    return (" --full" if bench.get("full") else "") + f" --repeat-external {int(bench.get('repeat_external', 1))}"


def packing_runs(path, packings):
    """The runs of one findings (or root-density) scene: the scene itself (packing 0: as configured,
    the hex lattice, run beside and never pooled) and its seeded variants {scene}__p{k}, k = 1 ...
    packings, which the study pools."""
    sid = scene_id(path)
    return [sid] + [f"{sid}__p{k}" for k in range(1, int(packings) + 1)]


def findings_folder(findings):
    """The folder under results/studies/ a findings study writes (its ``folder``, default findings)."""
    return (findings or {}).get("folder", "findings")


def study_targets(studies):
    """The files the configured studies make (the pipeline's default targets beside the comparisons)."""
    t = []
    if studies.get("work_precision"):
        t += ["results/studies/work_precision/table.csv", "results/studies/work_precision/cost.md"]
    if studies.get("stability"):
        t.append("results/studies/stability/map.png")
        t.append("results/studies/stability/map3d.png")
    if studies.get("extreme_cases"):
        t.append("results/studies/extreme_cases.html")
    if studies.get("findings"):
        t.append(f"results/studies/{findings_folder(studies['findings'])}/table.csv")
    if studies.get("root_density"):
        t += ["results/studies/root_density/summary.csv", "results/studies/root_density/measures_vs_rld.png",
              "results/studies/root_density/snapshots.png"]
    for name, sweep in (studies.get("sweeps") or {}).items():
        t += [f"results/studies/{name}/summary.csv"] + [f"results/studies/{name}/{m}.png" for m in sweep_measures(sweep)]
    for name in studies.get("theory") or {}:
        t += [f"results/studies/{name}/theory.csv", f"results/studies/{name}/draft-vs-depth.png"]
    if studies.get("paper_figures"):
        t.append("docs/figures/index.txt")
    if studies.get("bench"):
        t += ["results/bench/bench.csv", "results/bench/ceiling.csv"]
    return t


# ------------------------------------------------------------------ the work-precision study
def wp_fractions(wp, scene_spec):
    """(fractions of the bound the engines run, the native reference's two finer fractions or ())."""
    f = sorted((float(x) for x in wp["fractions"]), reverse=True)
    ref = (f[-1] / 4, f[-1] / 8) if scene_spec.get("reference") == "native" else ()
    return f, ref


def wp_runs(wp, scenes, engines_for):
    """{(sid, engine): (base, engine, fraction, repeat)} of the verification sweep (repeat 0: the run
    the errors come from; 1 ...: timing repeats), the native reference included.  ``scenes``: base id
    -> its entry of work_precision.scenes; ``engines_for(base)``: the engines that can run it."""
    out = {}
    for base, spec in scenes.items():
        f, ref = wp_fractions(wp, spec)
        for fr in f:
            for k in range(int(wp.get("repeats", 1))):
                sid = f"{base}__wp{fr:g}" + (f"_r{k}" if k else "")
                for e in engines_for(base):
                    out[(sid, e)] = (base, e, fr, k)
        for fr in ref:
            out[(f"{base}__wp{fr:g}", "native")] = (base, "native", fr, 0)
    return out


def wp_cut_runs(cut, engines):
    """{(sid, engine): (factor, packing)} of the cut ensembles: every engine at each dt factor, native
    also at the reference factor; packings seeds 1 ... n (one generator, no lattice)."""
    base = scene_id(cut["scene"])
    ref = float(cut["reference_factor"])
    out = {}
    for fac in [float(x) for x in cut["factors"]] + [ref]:
        for k in range(1, int(cut["packings"]) + 1):
            for e in (engines if fac != ref else ["native"]):
                out[(f"{base}__wc{fac:g}_p{k}", e)] = (fac, k)
    return out


def wp_yaml(src, spec, wp, scene_spec, bound):
    """The YAML of a work-precision variant (spec) of scene file src: wp{fraction}[_r{k}]
    (phase copies at dt = fraction x bound, ``bound`` the scene's stable step), wc{factor}_p{k}
    (the cut on packing k at dt x factor)."""
    from studies import work_precision as wpstudy
    d = yaml.safe_load(Path(src).read_text())
    kind, rest = spec[:2], spec[2:]
    number, _, tail = rest.partition("_")
    if kind == "wp":
        f, _ = wp_fractions(wp, scene_spec)
        d = wpstudy.variant(d, float(number), bound, int(wp.get("replicas", 16)), max(f) * bound,
                            f"{d['name']}__{spec}", scene_spec.get("duration"))
        what = f"{wp.get('replicas', 16)} phase copies at dt = {float(number):g} x the stable bound"
    else:
        if d["time"]["dt"] == "auto":
            raise ConfigError(f"{src}: time.dt: the cut's dt sweep needs a numeric dt; give time.dt in s")
        d = with_packing(d, int(tail[1:]), (wp.get("cut") or {}).get("jitter", 0.05))
        d["time"]["dt"] = float(d["time"]["dt"]) * float(number)
        d["name"] = f"{d['name']}__{spec}"
        what = f"packing {tail[1:]}, dt x {float(number):g}"
    return dump(d, f"{src}, {what} (studies.work_precision)")
