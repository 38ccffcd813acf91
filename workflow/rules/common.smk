# Scenes, engines and what each engine can express.  Read at DAG-building time.
# The logic is workflow/lib/ (imported as ``pipeline``, unit-tested in tests/test_pipeline_lib.py);
# this file binds it to the configuration and declares what the rules ask for.
import functools
import json
import re
import math
import os
import sys
from pathlib import Path

from snakemake.exceptions import WorkflowError

from native_model import SceneError, Simulation, Simulation3D, consolidation_key, load_scene, resolved_scene, scene_from_dict, signature
from pipeline import ConfigError
from pipeline import engines as _engines, scenes as _scenes, studies as _studies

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


scene_id = _scenes.scene_id
with_packing = _scenes.with_packing
SWEEP_MEASURES = _studies.SWEEP_MEASURES
LAB_OPTIONS = _studies.LAB_OPTIONS


def config_error(exc):
    """A mistake in the configuration: one line on stderr and exit code 2, no traceback (raised as a
    WorkflowError, Snakemake would print a header and the line of this file above it)."""
    print(f"error: {exc}", file=sys.stderr)
    sys.exit(2)


def _validated(d, where):
    try:
        return scene_from_dict(d, where)
    except SceneError as exc:
        raise ConfigError(str(exc)) from None


try:
    SCENE_FILES = _scenes.unique_ids(config["scenes"], "scenes")
    SCENES = {sid: load_scene(p) for sid, p in SCENE_FILES.items()}
    # the work-precision study: verification scenes over a dt sweep from the stable bound down, the
    # cut over packings (studies/work_precision.py)
    WP = STUDIES.get("work_precision") or {}
    WP_SCENES = {scene_id(s["file"]): s for s in WP.get("scenes", [])}
    WP_CUT = WP.get("cut") or {}
    # the findings study (config/paper.yaml): each comparison's scenes over several packings
    FINDINGS = STUDIES.get("findings") or {}
    FINDINGS_FOLDER = _studies.findings_folder(FINDINGS)
    FINDING_FILES = list(dict.fromkeys([f for c in FINDINGS.get("comparisons", []) for f in (c["a"], c.get("b"))
                                        if f] + FINDINGS.get("scenes", [])))
    # the root-density study (config/real_roots.yaml): straight and grown roots over packings
    ROOT_STUDY = STUDIES.get("root_density") or {}
    ROOT_FILES = list(dict.fromkeys(ROOT_STUDY.get("straight", []) + ROOT_STUDY.get("grown", [])))
    # scenes the studies vary (they need not be among the configured scenes)
    _STUDY_FILES = [p for p in [s["file"] for s in WP.get("scenes", [])] + [WP_CUT.get("scene")] + FINDING_FILES
                    + ROOT_FILES if p]
    BASE_FILES = _scenes.unique_ids(list(config["scenes"]) + _STUDY_FILES, "scenes and studies")
    _LOADED = dict(SCENES)
    SWEEPS = STUDIES.get("sweeps") or {}
    SWEEP_VARIANTS = {name: _scenes.sweep_variants(name, st, _validated) for name, st in SWEEPS.items()}
    for _v in SWEEP_VARIANTS.values():
        _LOADED.update({sid: var.pop("scene") for sid, var in _v.items()})
    THEORY = STUDIES.get("theory") or {}
    _studies.check_theory(THEORY, SWEEPS)
except ConfigError as exc:
    config_error(exc)
# the {study} of the sweeps' rules is one of the configured sweeps' names, so that their outputs
# (results/studies/{study}/table.csv, {measure}.png) never claim another study's files (the findings')
SWEEP_NAME = "|".join(re.escape(n) for n in SWEEPS) or "(?!)"
SWEEP_OF = {sid: name for name, v in SWEEP_VARIANTS.items() for sid in v}


def packing_yaml(base, k):
    """The YAML of the findings study's variant {base}__p{k}."""
    findings = base in {scene_id(f) for f in FINDING_FILES}
    study = FINDINGS if findings else ROOT_STUDY
    try:
        return _scenes.packing_yaml(BASE_FILES[base], k, study.get("jitter", 0.05),
                                    "studies.findings" if findings else "studies.root_density")
    except ConfigError as exc:
        raise WorkflowError(str(exc)) from None


def scene_gravity(path):
    """|g| (m/s^2) of a scene file."""
    return float(math.hypot(*load_scene(path).gravity))


def lab_options(name):
    """studies.theory.{name}.lab as soil_lab options."""
    return _studies.lab_options(THEORY[name].get("lab"))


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
    scene = base_scene(sid)
    engine = Simulation3D if getattr(scene, "dimensions", 2) == 3 else Simulation
    return resolved_scene(engine(scene, allow_unstable_dt=True))


@functools.lru_cache(maxsize=None)
def can_run(engine, sid):
    """(True, "") or (False, why), once per engine and scene (the DAG asks many times)."""
    return _engines.can_run(engine, base_scene(sid), lambda: resolved_base(sid), CAPS.get(engine))


def engines_for(sid):
    return [e for e in ENGINES if can_run(e, sid)[0]]


def result(sid, engine, name="meta.json"):
    return f"results/{sid}/{engine}/{name}"


# scenes that share everything before cutting share one consolidation (results/states/), and a larger
# c_d takes a smaller one's when its consolidation cut no link (workflow/lib/scenes.py); a study's
# packing {base}__p{k} shares as its base does (every base gets the same seed k), state {state}__p{k}
_STATE_OF, _STATE_OWNER, _STATE_TRIES = _scenes.shared_consolidations(
    {**SCENES, **{sid: _LOADED[sid] for sid in SWEEP_OF},
     **{scene_id(f): base_scene(scene_id(f)) for f in FINDING_FILES + ROOT_FILES}}, signature, consolidation_key)


def _packing_of(name):
    """(base, '__p{k}') of a packing variant's id or state key, else (name, '')."""
    base, sep, k = name.rpartition("__p")
    return (base, sep + k) if sep and k.isdigit() else (name, "")


def states_of(sid):
    """The states (keys under results/states/) a run tries, in order: --shared-state."""
    if sid in _STATE_OF:
        return _STATE_OF[sid]
    base, k = _packing_of(sid)
    return [s + k for s in _STATE_OF.get(base, [])] if k else []


def state_owner(key):
    """The scene that makes the state ``key``, and the states it tries first."""
    base, k = _packing_of(key)
    return _STATE_OWNER[base] + k, [s + k for s in _STATE_TRIES[base]]


def has_blade(sid):
    return base_scene(sid).blade is not None


def study_targets():
    return _studies.study_targets(STUDIES)


def packing_runs(path, study=None):
    return _studies.packing_runs(path, (study or FINDINGS)["packings"])


def root_density_inputs(wc):
    return sorted({result(sid, "native") for f in ROOT_FILES for sid in packing_runs(f, ROOT_STUDY)})


def findings_inputs(wc):
    sids = {sid for f in FINDING_FILES for sid in packing_runs(f)}
    return sorted(result(sid, "native") for sid in sids)


def sweep_measures(name):
    return _studies.sweep_measures(SWEEPS[name])


def bench_options():
    return _studies.bench_options(STUDIES.get("bench"))


def all_targets():
    """The comparisons of the configured scenes (none for a config of studies alone) and the studies."""
    compare = [f"results/compare/{sid}/metrics.csv" for sid in SCENES if engines_for(sid)]
    if compare:
        compare += ["results/compare/summary.html", "results/compare/runs_ok.txt"]
    return compare + study_targets()


@functools.lru_cache(maxsize=None)
def wp_bound(base):
    """The scene's stable step (native's bound over its contacts, s): the sweep's dt are fractions of it."""
    return float(Simulation(base_scene(base), allow_unstable_dt=True).dt_bound)


@functools.lru_cache(maxsize=None)
def wp_runs():
    return _studies.wp_runs(WP, WP_SCENES, engines_for)


@functools.lru_cache(maxsize=None)
def wp_cut_runs():
    return _studies.wp_cut_runs(WP_CUT, engines_for(scene_id(WP_CUT["scene"])))


def wp_yaml(base, spec):
    try:
        return _studies.wp_yaml(BASE_FILES[base], spec, WP, WP_SCENES.get(base, {}),
                                wp_bound(base) if spec.startswith("wp") else None)
    except ConfigError as exc:
        raise WorkflowError(str(exc)) from None


wildcard_constraints:
    scene=r"[A-Za-z0-9_.\-]+",
    engine="native|yade|liggghts",
