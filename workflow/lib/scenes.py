"""Scene ids, packings, sweep variants and the consolidations scenes share."""
import itertools
import json
from pathlib import Path

import yaml

from . import ConfigError


def scene_id(path):
    """A scene's id: folder_file (scenes/small/fig09.yaml -> small_fig09)."""
    p = Path(path)
    return f"{p.parent.name}_{p.stem}"


def unique_ids(paths, where):
    """scene id -> path; two different files with one id (same folder and file name in two places)
    are an error, not one job."""
    ids = {}
    for p in paths:
        sid = scene_id(p)
        if sid in ids and Path(ids[sid]).resolve() != Path(p).resolve():
            raise ConfigError(f"config: {where}: {ids[sid]} and {p} are both scene {sid!r} (its id is "
                              "folder_file): rename one of them")
        ids[sid] = p
    return ids


def set_key(d, dotted, value, where):
    """Set a dotted scene key (blade.tip_angle) in a scene dict."""
    *path, last = dotted.split(".")
    node = d
    for k in path:
        if not isinstance(node.get(k), dict):
            raise ConfigError(f"config: {where}: {dotted}: the base scene has no section {k!r}; vary a key "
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


def dump(d, comment):
    """A generated scene's YAML, with a first line saying where it comes from."""
    return f"# {comment}\n" + yaml.safe_dump(d, sort_keys=False, default_flow_style=None)


def packing_yaml(src, k, jitter, study_key):
    """The YAML of the scene file src on packing k (a findings or root-density variant {id}__p{k})."""
    d = yaml.safe_load(Path(src).read_text())
    if not isinstance(d.get("block"), dict):
        raise ConfigError(f"{src}: block: a packing study needs a block section; add one or drop the scene "
                          f"from {study_key}")
    d = with_packing(d, int(k), jitter)
    d["name"] = f"{d['name']}__p{k}"
    return dump(d, f"{src}, packing {k} ({study_key})")


def sweep_variants(name, study, validate):
    """sid -> {"values": {key: value}, "packing": k, "yaml": text, "scene": validated} of one sweep:
    every combination of the varied keys on every packing (one packing: the base as it is; n > 1:
    seeds 1 ... n).  ``validate(dict, where)`` is the engine's scene check (scene_from_dict)."""
    base = yaml.safe_load(Path(study["base"]).read_text())
    keys = list(study["vary"])
    n = int(study.get("packings", 1))
    out = {}
    for i, combo in enumerate(itertools.product(*(study["vary"][k] for k in keys))):
        values = dict(zip(keys, combo))
        for k in ([0] if n == 1 else range(1, n + 1)):
            d = json.loads(json.dumps(base))
            for key, value in values.items():
                set_key(d, key, value, f"studies.sweeps.{name}.vary")
            d = with_packing(d, k, study.get("jitter", 0.05))
            sid = f"sweep_{name}__v{i:02d}_p{k}"
            d["name"] = sid
            scene = validate(d, f"studies.sweeps.{name} ({values}, packing {k})")
            out[sid] = {"values": values, "packing": k, "scene": scene,
                        "yaml": dump(d, f"{study['base']} with {values}, packing {k} (studies.sweeps.{name})")}
    return out


def _cds(scene):
    """Each material's c_d (0 without), in the materials' order."""
    return tuple(float(scene.materials[m].get("cd", 0.0)) for m in sorted(scene.materials))


def shared_consolidations(scenes, signature, key=None):
    """The consolidations staged cuts share (results/states/).  Scenes with one signature
    (native_model.signature: everything before the cut) share one state.  With ``key``
    (native_model.consolidation_key: the signature without c_d) the signature groups of one key are
    ordered by c_d, and a state of a larger c_d is first sought in the states below it (a
    consolidation that cut no link holds every larger c_d's: ``--shared-state``): the smallest c_d's
    group always makes a state, a larger one makes its own only when it has two scenes or more (a
    copy when a state below holds it, a consolidation of its own otherwise), and a single scene above
    the smallest makes none: it tries the states below and consolidates itself when none holds it.

    Returns (sid -> [state keys to try, in order], state key -> the scene that makes it,
    state key -> [state keys its maker tries first])."""
    cutters = {sid: sc for sid, sc in scenes.items()
               if any(st["kind"] == "cutting" for st in sc.stages) and len(sc.stages) > 1}
    by_key = {}
    for sid, sc in cutters.items():
        k = (key or signature)(sc)[:16]
        by_key.setdefault(k, {}).setdefault(signature(sc)[:16], []).append(sid)
    states_of, owner, tries = {}, {}, {}
    for groups in by_key.values():
        if sum(len(m) for m in groups.values()) < 2:
            continue
        order = sorted(groups, key=lambda g: (_cds(cutters[groups[g][0]]), g))
        made = []
        for n, sig in enumerate(order):
            members, cd = groups[sig], _cds(cutters[groups[sig][0]])
            below = [h for h in made if all(a <= b for a, b in zip(_cds(cutters[groups[h][0]]), cd))]
            if n == 0 or len(members) > 1:
                owner[sig], tries[sig] = members[0], below
                made.append(sig)
                for sid in members:
                    states_of[sid] = [sig]
            elif below:
                states_of[members[0]] = below
    return states_of, owner, tries
