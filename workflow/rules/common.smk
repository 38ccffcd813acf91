# Scenes, engines and what each engine can express.  Read at DAG-building time.
import functools
import json
import re
import math
import os
import sys
from pathlib import Path

import yaml

from snakemake.exceptions import WorkflowError

from native_model import SceneError, Simulation, load_scene, resolved_scene, scene_from_dict, signature

sys.path.insert(0, "yade_scripts")
from bonds import bond_problem  # noqa: E402  (the YADE adapter's own rule for tension as bonds)
from options import option_problem  # noqa: E402  (the adapters' rule for slider and damping options)

PY = sys.executable
# Under --keep-going a failed run becomes a row marked failed (workflow/scripts/record_failure.py).
# Handed to the jobs in the environment (envvars: also to a cluster's job steps), not as a param: a
# param would make every job rerun whenever the flag changes.  The flag is known only once the
# execution starts (onstart, Snakefile); until then it is off.
os.environ.setdefault("RMS_RECORD_FAILURES", "0")


envvars:
    "RMS_RECORD_FAILURES",
    "RMS_CONFIG",

ENGINES = list(config["engines"])
STUDIES = config.get("studies") or {}
CAPS = {e: json.loads(Path(f"{e}_scripts/capabilities.json").read_text()) for e in ("yade", "liggghts")}


def scene_id(path):
    p = Path(path)
    return f"{p.parent.name}_{p.stem}"


def unique_ids(paths, where):
    """scene id -> path; two different files with one id (same folder and file name in two places)
    are an error, not one job."""
    ids = {}
    for p in paths:
        sid = scene_id(p)
        if sid in ids and Path(ids[sid]).resolve() != Path(p).resolve():
            raise WorkflowError(f"config: {where}: {ids[sid]} and {p} are both scene {sid!r} (its id is "
                                "folder_file): rename one of them")
        ids[sid] = p
    return ids


SCENE_FILES = unique_ids(config["scenes"], "scenes")
SCENES = {sid: load_scene(p) for sid, p in SCENE_FILES.items()}
# the work-precision study: verification scenes over a dt sweep from the stable bound down, the cut
# over packings (studies/work_precision.py)
WP = STUDIES.get("work_precision") or {}
WP_SCENES = {scene_id(s["file"]): s for s in WP.get("scenes", [])}
WP_CUT = WP.get("cut") or {}
# the findings study (config/paper.yaml): each comparison's scenes over several packings
FINDINGS = STUDIES.get("findings") or {}
FINDING_FILES = list(dict.fromkeys([f for c in FINDINGS.get("comparisons", []) for f in (c["a"], c.get("b")) if f]
                                   + FINDINGS.get("scenes", [])))
# the root-density study (config/real_roots.yaml): straight and grown roots over packings, against
# root length density
ROOT_STUDY = STUDIES.get("root_density") or {}
ROOT_FILES = list(dict.fromkeys(ROOT_STUDY.get("straight", []) + ROOT_STUDY.get("grown", [])))
# scenes the studies vary (they need not be among the configured scenes)
_STUDY_FILES = [p for p in [s["file"] for s in WP.get("scenes", [])] + [WP_CUT.get("scene")] + FINDING_FILES
                + ROOT_FILES if p]
BASE_FILES = unique_ids(list(config["scenes"]) + _STUDY_FILES, "scenes and studies")
_LOADED = dict(SCENES)
SWEEPS = STUDIES.get("sweeps") or {}
SWEEP_MEASURES = ("mean_draft", "peak_draft", "links_broken")


def _set_key(d, dotted, value, where):
    """Set a dotted scene key (blade.tip_angle) in a scene dict."""
    *path, last = dotted.split(".")
    node = d
    for k in path:
        if not isinstance(node.get(k), dict):
            raise WorkflowError(f"config: {where}: {dotted}: the base scene has no section {k!r}; vary a key "
                                "of a section it has (e.g. blade.tip_angle)")
        node = node[k]
    node[last] = value


def with_packing(d, k, jitter):
    """Scene dict d on packing k: 0 as it is; k >= 1 a hex block jittered with seed k (no overlap
    added, the count kept: native_model.builders.jitter_block), a poured block poured with seed k;
    a grown root mat is grown anew (its seed + 1000 k: plant j of it takes seed + 1000 k + j)."""
    roots = d.get("roots")
    if k and isinstance(roots, dict) and roots.get("architecture") == "cplantbox":
        roots["seed"] = int(roots.get("seed", 1)) + 1000 * int(k)
    if k and d["block"].get("packing") == "hex":
        d["block"].update(jitter=float(jitter), seed=k)
    elif k:
        d["block"]["seed"] = k
    return d


def packing_yaml(base, k):
    """The YAML of the findings study's variant {base}__p{k}."""
    src = BASE_FILES[base]
    d = yaml.safe_load(Path(src).read_text())
    if not isinstance(d.get("block"), dict):
        raise WorkflowError(f"{src}: block: a packing study needs a block section; add one or drop the scene "
                            "from studies.findings")
    study = FINDINGS if base in {scene_id(f) for f in FINDING_FILES} else ROOT_STUDY
    d = with_packing(d, int(k), study.get("jitter", 0.05))
    d["name"] = f"{d['name']}__p{k}"
    body = yaml.safe_dump(d, sort_keys=False, default_flow_style=None)
    return f"# {src}, packing {k} ({'studies.findings' if study is FINDINGS else 'studies.root_density'})\n{body}"


def sweep_variants(name, study):
    """sid -> {"values": {key: value}, "packing": k, "yaml": text} of one sweep: every combination of
    the varied keys on every packing (0: the base's own, k: jittered or poured with seed k)."""
    import itertools
    base = yaml.safe_load(Path(study["base"]).read_text())
    keys = list(study["vary"])
    out = {}
    for i, combo in enumerate(itertools.product(*(study["vary"][k] for k in keys))):
        n = int(study.get("packings", 1))
        for k in ([0] if n == 1 else range(1, n + 1)):     # one: the base as it is; more: seeds 1 ... n
            d = json.loads(json.dumps(base))
            for key, value in zip(keys, combo):
                _set_key(d, key, value, f"studies.sweeps.{name}.vary")
            d = with_packing(d, k, study.get("jitter", 0.05))
            sid = f"sweep_{name}__v{i:02d}_p{k}"
            d["name"] = sid
            text = (f"# {study['base']} with {dict(zip(keys, combo))}, packing {k} (studies.sweeps.{name})\n"
                    + yaml.safe_dump(d, sort_keys=False, default_flow_style=None))
            try:
                _LOADED[sid] = scene_from_dict(d, f"studies.sweeps.{name} ({dict(zip(keys, combo))}, packing {k})")
            except SceneError as exc:
                raise WorkflowError(str(exc)) from None
            out[sid] = {"values": dict(zip(keys, combo)), "packing": k, "yaml": text}
    return out


SWEEP_VARIANTS = {name: sweep_variants(name, st) for name, st in SWEEPS.items()}
# the {study} of the sweeps' rules is one of the configured sweeps' names, so that their outputs
# (results/studies/{study}/table.csv, {measure}.png) never claim another study's files (the findings')
SWEEP_NAME = "|".join(re.escape(n) for n in SWEEPS) or "(?!)"
SWEEP_OF = {sid: name for name, v in SWEEP_VARIANTS.items() for sid in v}
THEORY = STUDIES.get("theory") or {}
LAB_OPTIONS = {"samples": "--samples", "jitter": "--jitter", "size": "--size", "rate": "--rate",
               "strain_max": "--strain-max", "pressures": "--pressures", "material": "--material",
               "tests": "--tests", "rate_check": "--rate-check"}


def _check_theory():
    """studies.theory: each names sweeps of the depth alone (blade.depth) and lab options the lab knows."""
    for name, th in THEORY.items():
        where = f"studies.theory.{name}"
        if name in SWEEPS:
            raise WorkflowError(f"{where}: the name is a sweep's too (they share results/studies/{name}/); rename it")
        if not isinstance(th, dict) or not th.get("sweeps"):
            raise WorkflowError(f"{where}: give sweeps: [names of studies.sweeps that vary blade.depth]")
        for sw in th["sweeps"]:
            if sw not in SWEEPS:
                raise WorkflowError(f"{where}.sweeps: {sw!r} is not a sweep; use one of: {', '.join(SWEEPS) or '(none)'}")
            if list(SWEEPS[sw]["vary"]) != ["blade.depth"]:
                raise WorkflowError(f"{where}.sweeps: {sw!r} varies {list(SWEEPS[sw]['vary'])}; the theory "
                                    "study compares draft against depth: vary blade.depth alone")
        for key in th.get("lab") or {}:
            if key not in LAB_OPTIONS:
                raise WorkflowError(f"{where}.lab: unknown option {key!r}; use some of: {', '.join(LAB_OPTIONS)}")
        tests = (th.get("lab") or {}).get("tests", ["biaxial", "tension", "interface"])
        if not {"biaxial", "interface"} <= set(tests):
            raise WorkflowError(f"{where}.lab.tests: the equation needs phi and c (biaxial) and delta (interface); "
                                "list both")


_check_theory()


def scene_gravity(path):
    """|g| (m/s^2) of a scene file."""
    return float(math.hypot(*load_scene(path).gravity))


def lab_options(name):
    """studies.theory.{name}.lab as soil_lab options."""
    out = []
    for key, value in (THEORY[name].get("lab") or {}).items():
        if isinstance(value, (list, tuple)):
            value = ",".join(v if isinstance(v, str) else f"{v:g}" for v in value)
        out.append(f"{LAB_OPTIONS[key]} {value}")
    return " ".join(out)


def scene_yaml(sid):
    """The YAML of a configured scene, or of a generated study variant (results/scenes/)."""
    return SCENE_FILES.get(sid) or BASE_FILES.get(sid) or f"results/scenes/{sid}.yaml"


def base_scene(sid):
    if sid in _LOADED:
        return _LOADED[sid]
    base = sid.split("__")[0]
    if base not in _LOADED:
        _LOADED[base] = load_scene(BASE_FILES[base])
    return _LOADED[base]


@functools.lru_cache(maxsize=None)
def resolved_base(sid):
    """The resolved scene (every element and contact parameter) that the adapters read."""
    return resolved_scene(Simulation(base_scene(sid), allow_unstable_dt=True))


@functools.lru_cache(maxsize=None)
def can_run(engine, sid):
    """(True, "") or (False, why): the capability check the adapters also apply (once per
    engine and scene: the DAG asks many times)."""
    if engine == "native":
        return True, ""
    sc, cap = base_scene(sid), CAPS[engine]
    missing = [law for law in sc.laws if law not in cap["laws"]]
    bond = [law for law in missing if law in cap.get("bond_laws", ())]
    if bond and bond == missing:
        why = bond_problem(resolved_base(sid))
        if why is None:
            missing = []
        else:
            return False, f"uses {', '.join(bond)}, and {why}"
    if missing:
        return False, f"uses {', '.join(missing)}"
    if sc.mass_model not in cap["mass_models"]:
        return False, f"mass model {sc.mass_model}"
    if sc.stages and not cap["stages"]:
        return False, "staged scene"
    if not cap["moving_fixed_elements"] and any(
            f and (vx or vy or w) for f, vx, vy, w in zip(sc.fixed, sc.vx, sc.vy, sc.omega)):
        return False, "fixed elements with a prescribed velocity"
    why = option_problem(resolved_base(sid), cap)
    if why:
        return False, why
    return True, ""


def engines_for(sid):
    return [e for e in ENGINES if can_run(e, sid)[0]]


def result(sid, engine, name="meta.json"):
    return f"results/{sid}/{engine}/{name}"


# scenes that share everything before cutting share one consolidation (results/states/)
_GROUPS = {}
for _sid, _sc in {**SCENES, **{sid: _LOADED[sid] for sid in SWEEP_OF}}.items():
    if any(st["kind"] == "cutting" for st in _sc.stages) and len(_sc.stages) > 1:
        _GROUPS.setdefault(signature(_sc)[:16], []).append(_sid)
STATE_OF = {sid: sig for sig, members in _GROUPS.items() if len(members) > 1 for sid in members}
STATE_OWNER = {sig: members[0] for sig, members in _GROUPS.items() if len(members) > 1}


def has_blade(sid):
    return base_scene(sid).blade is not None


def study_targets():
    t = []
    if WP:
        t += ["results/studies/work_precision/table.csv", "results/studies/work_precision/cost.md"]
    if STUDIES.get("stability"):
        t.append("results/studies/stability/map.png")
    if STUDIES.get("extreme_cases"):
        t.append("results/studies/extreme_cases.html")
    if FINDINGS:
        t.append("results/studies/findings/table.csv")
    if ROOT_STUDY:
        t += ["results/studies/root_density/summary.csv", "results/studies/root_density/measures_vs_rld.png",
              "results/studies/root_density/snapshots.png"]
    for name in SWEEPS:
        t += [f"results/studies/{name}/summary.csv"] + [f"results/studies/{name}/{m}.png" for m in sweep_measures(name)]
    for name in THEORY:
        t += [f"results/studies/{name}/theory.csv", f"results/studies/{name}/draft-vs-depth.png"]
    if STUDIES.get("paper_figures"):
        t.append("docs/figures/index.txt")
    if STUDIES.get("bench"):
        t += ["results/bench/bench.csv", "results/bench/ceiling.csv"]
    return t


def packing_runs(path, study=None):
    """The runs of one findings (or root-density) scene: the scene itself (packing 0: as configured,
    the hex lattice, run beside and never pooled) and its seeded variants {scene}__p{k}, k = 1 ...
    packings (results/scenes/, common.smk: packing_yaml), which the study pools."""
    sid = scene_id(path)
    return [sid] + [f"{sid}__p{k}" for k in range(1, int((study or FINDINGS)["packings"]) + 1)]


def root_density_inputs(wc):
    return sorted({result(sid, "native") for f in ROOT_FILES for sid in packing_runs(f, ROOT_STUDY)})


def findings_inputs(wc):
    sids = {sid for f in FINDING_FILES for sid in packing_runs(f)}
    return sorted(result(sid, "native") for sid in sids)


def sweep_measures(name):
    return list(SWEEPS[name].get("measures", SWEEP_MEASURES))


def bench_options():
    """studies.bench: true (the quick bench) or {full: true, repeat_external: 3} (config/bench.yaml)."""
    b = STUDIES.get("bench")
    if not isinstance(b, dict):
        return ""
    return (" --full" if b.get("full") else "") + f" --repeat-external {int(b.get('repeat_external', 1))}"


def all_targets():
    return ([f"results/compare/{sid}/metrics.csv" for sid in SCENES if engines_for(sid)]
            + ["results/compare/summary.html", "results/compare/runs_ok.txt"] + study_targets())


@functools.lru_cache(maxsize=None)
def wp_bound(base):
    """The scene's stable step (native's bound over its contacts, s): the sweep's dt are fractions of it."""
    return float(Simulation(base_scene(base), allow_unstable_dt=True).dt_bound)


def wp_fractions(base):
    """(fractions of the bound the engines run, the native reference's two finer fractions or ())."""
    f = sorted((float(x) for x in WP["fractions"]), reverse=True)
    ref = (f[-1] / 4, f[-1] / 8) if WP_SCENES[base].get("reference") == "native" else ()
    return f, ref


@functools.lru_cache(maxsize=None)
def wp_runs():
    """{(sid, engine): (base, engine, fraction, repeat)} of the verification sweep (repeat 0: the run
    the errors come from; 1 ...: timing repeats), the native reference included (built once: the rules'
    inputs and params all ask for it)."""
    out = {}
    for base in WP_SCENES:
        f, ref = wp_fractions(base)
        for fr in f:
            for k in range(int(WP.get("repeats", 1))):
                sid = f"{base}__wp{fr:g}" + (f"_r{k}" if k else "")
                for e in engines_for(base):
                    out[(sid, e)] = (base, e, fr, k)
        for fr in ref:
            out[(f"{base}__wp{fr:g}", "native")] = (base, "native", fr, 0)
    return out


@functools.lru_cache(maxsize=None)
def wp_cut_runs():
    """{(sid, engine): (factor, packing)} of the cut ensembles: every engine at each dt factor, native
    also at the reference factor."""
    base = scene_id(WP_CUT["scene"])
    out = {}
    for fac in [float(x) for x in WP_CUT["factors"]] + [float(WP_CUT["reference_factor"])]:
        engines = engines_for(base) if fac != float(WP_CUT["reference_factor"]) else ["native"]
        for k in range(1, int(WP_CUT["packings"]) + 1):      # seeds 1 ... n: one generator, no lattice
            for e in engines:
                out[(f"{base}__wc{fac:g}_p{k}", e)] = (fac, k)
    return out


def wp_yaml(base, spec):
    """The YAML of a work-precision variant {base}__{spec}: wp{fraction}[_r{k}] (phase copies at dt =
    fraction x bound), wc{factor}_p{k} (the cut on packing k at dt x factor)."""
    from studies import work_precision as wp
    src = BASE_FILES[base]
    d = yaml.safe_load(Path(src).read_text())
    kind, rest = spec[:2], spec[2:]
    number, _, tail = rest.partition("_")
    if kind == "wp":
        f, _ = wp_fractions(base)
        d = wp.variant(d, float(number), wp_bound(base), int(WP.get("replicas", 16)), max(f) * wp_bound(base),
                       f"{d['name']}__{spec}", WP_SCENES[base].get("duration"))
        what = f"{WP.get('replicas', 16)} phase copies at dt = {float(number):g} x the stable bound"
    else:
        if d["time"]["dt"] == "auto":
            raise WorkflowError(f"{src}: time.dt: the cut's dt sweep needs a numeric dt; give time.dt in s")
        d = with_packing(d, int(tail[1:]), WP_CUT.get("jitter", 0.05))
        d["time"]["dt"] = float(d["time"]["dt"]) * float(number)
        d["name"] = f"{d['name']}__{spec}"
        what = f"packing {tail[1:]}, dt x {float(number):g}"
    body = yaml.safe_dump(d, sort_keys=False, default_flow_style=None)
    return f"# {src}, {what} (studies.work_precision)\n{body}"


wildcard_constraints:
    scene=r"[A-Za-z0-9_.\-]+",
    engine="native|yade|liggghts",
