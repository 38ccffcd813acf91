# Scenes, engines and what each engine can express.  Read at DAG-building time.
import functools
import json
import os
import sys
from pathlib import Path

import yaml

from native_model import Simulation, load_scene
from native_model.resolve import resolved_scene
from native_model.runner import signature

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

ENGINES = list(config["engines"])
STUDIES = config.get("studies") or {}
CAPS = {e: json.loads(Path(f"{e}_scripts/capabilities.json").read_text()) for e in ("yade", "liggghts")}


def scene_id(path):
    p = Path(path)
    return f"{p.parent.name}_{p.stem}"


SCENE_FILES = {scene_id(p): p for p in config["scenes"]}
SCENES = {sid: load_scene(p) for sid, p in SCENE_FILES.items()}
_CONV = STUDIES.get("convergence") or {}
# the findings study (config/paper.yaml): each comparison's scenes over several packings
FINDINGS = STUDIES.get("findings") or {}
FINDING_FILES = list(dict.fromkeys([f for c in FINDINGS.get("comparisons", []) for f in (c["a"], c.get("b")) if f]
                                   + FINDINGS.get("scenes", [])))
# scenes the studies vary (they need not be among the configured scenes)
BASE_FILES = {**SCENE_FILES, **{scene_id(p): p for p in _CONV.get("scenes", []) + [_CONV.get("cut_scene")]
                                + FINDING_FILES if p}}
_LOADED = dict(SCENES)


def scene_yaml(sid):
    """The YAML of a configured scene, or of a generated study variant (results/scenes/)."""
    return SCENE_FILES.get(sid) or BASE_FILES.get(sid) or f"results/scenes/{sid}.yaml"


def base_scene(sid):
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
for _sid, _sc in SCENES.items():
    if any(st["kind"] == "cutting" for st in _sc.stages) and len(_sc.stages) > 1:
        _GROUPS.setdefault(signature(_sc)[:16], []).append(_sid)
STATE_OF = {sid: sig for sig, members in _GROUPS.items() if len(members) > 1 for sid in members}
STATE_OWNER = {sig: members[0] for sig, members in _GROUPS.items() if len(members) > 1}


def has_blade(sid):
    return base_scene(sid).blade is not None


def study_targets():
    t = []
    conv = STUDIES.get("convergence")
    if conv:
        t.append("results/studies/convergence/error_vs_time.png")
        if conv.get("cut_scene"):
            t.append("results/studies/convergence/cut_error_vs_time.png")
    if STUDIES.get("stability"):
        t.append("results/studies/stability/map.png")
    if STUDIES.get("extreme_cases"):
        t.append("results/studies/extreme_cases.html")
    if FINDINGS:
        t.append("results/studies/findings/table.csv")
    if STUDIES.get("paper_figures"):
        t.append("docs/figures/index.txt")
    if STUDIES.get("bench"):
        t += ["results/bench/bench.csv", "results/bench/ceiling.csv"]
    return t


def packing_runs(path):
    """The runs of one findings scene: the scene itself (packing 0: as configured, the hex lattice)
    and its seeded variants {scene}__p{k} (results/scenes/, workflow/scripts/make_packing.py)."""
    sid = scene_id(path)
    return [sid] + [f"{sid}__p{k}" for k in range(1, int(FINDINGS["packings"]))]


def findings_inputs(wc):
    sids = {sid for f in FINDING_FILES for sid in packing_runs(f)}
    return sorted(result(sid, "native") for sid in sids)


def all_targets():
    return ([f"results/compare/{sid}/metrics.csv" for sid in SCENES if engines_for(sid)]
            + ["results/compare/summary.html", "results/compare/runs_ok.txt"] + study_targets())


def conv_inputs(wc):
    conv = STUDIES["convergence"]
    bases = [scene_id(p) for p in conv["scenes"]]
    return [result(f"{b}__dt{f:g}", e) for b in bases for f in conv["dt_factors"] for e in engines_for(b)]


def cut_inputs(wc):
    conv = STUDIES["convergence"]
    base = scene_id(conv["cut_scene"])
    runs = [result(f"{base}__dt{f:g}", e, "timeseries.csv") for f in conv["cut_dt_factors"] for e in engines_for(base)]
    return runs + [result(f"{base}__dt{conv['cut_reference_factor']:g}", "native", "timeseries.csv")]


wildcard_constraints:
    scene=r"[A-Za-z0-9_.\-]+",
    engine="native|yade|liggghts",
