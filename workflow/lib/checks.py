"""The configuration's names checked before any rule is built: engines, scene files, each sweep's
base, varied keys, reference and measures.  A mistake is one line (ConfigError) naming the key, the
valid choices and the closest one."""
import difflib
from pathlib import Path

import yaml

from . import ConfigError

ENGINE_NAMES = ("native", "yade", "liggghts")


def closest(name, choices):
    """" (closest: X)" for the choice nearest to a misspelt name, or ""."""
    m = difflib.get_close_matches(str(name), [str(c) for c in choices], n=1, cutoff=0.6)
    return f" (closest: {m[0]})" if m else ""


def check_engines(engines):
    for e in engines or ():
        if e not in ENGINE_NAMES:
            raise ConfigError(f"config: engines: {e!r} is not an engine; use some of: {', '.join(ENGINE_NAMES)}"
                              + closest(e, ENGINE_NAMES))


def check_scene_file(path, where):
    p = Path(str(path))
    if not p.is_file():
        near = [str(q) for q in p.parent.glob("*.yaml")] if p.parent.is_dir() else []
        raise ConfigError(f"config: {where}: {path}: no such scene file" + closest(path, near))


def check_sweep_key(base, dotted, where, key_of):
    """A varied key: dotted (section.key), each step a key of the base scene (or, the last, a key the
    scene format knows: ``key_of(dotted)`` is native_model.scene_keys.dotted_key)."""
    parts = str(dotted).split(".")
    if len(parts) < 2:
        near = [f"{sec}.{dotted}" for sec, v in base.items() if isinstance(v, dict) and key_of(f"{sec}.{dotted}")]
        hint = f"; did you mean {' or '.join(near)}?" if near else " such as blade.depth"
        raise ConfigError(f"config: {where}: {dotted!r} is not a dotted scene key (section.key){hint}")
    node, path = base, []
    for k in parts[:-1]:
        if not isinstance(node, dict) or k not in node:
            have = list(node) if isinstance(node, dict) else []
            owner = ".".join(path) or "the base scene"
            raise ConfigError(f"config: {where}: {dotted}: {owner} has no {k!r}; it has: {', '.join(map(str, have))}"
                              + closest(k, have))
        node, path = node[k], path + [k]
    last = parts[-1]
    if not (isinstance(node, dict) and last in node) and key_of(dotted) is None:
        known = [k for k in (node if isinstance(node, dict) else {})]
        raise ConfigError(f"config: {where}: {dotted}: {'.'.join(path)} has no key {last!r} the scene format "
                          f"knows (docs/scene_reference.md)" + closest(last, known))


def check_sweeps(sweeps, measures, key_of):
    """Each sweep: its base file, its varied keys, its reference (one value of each varied key, among
    those it varies) and its measures (postprocess/measures.py)."""
    for name, st in (sweeps or {}).items():
        where = f"studies.sweeps.{name}"
        if not isinstance(st, dict):
            continue                                  # the schema says what a sweep is
        check_scene_file(st.get("base"), f"{where}.base")
        base = yaml.safe_load(Path(st["base"]).read_text())
        vary = st.get("vary") or {}
        for key in vary:
            check_sweep_key(base, key, f"{where}.vary", key_of)
        ref = st.get("reference")
        if ref is not None:
            if not isinstance(ref, dict) or set(ref) != set(vary):
                raise ConfigError(f"config: {where}.reference: give one value of each varied key "
                                  f"({', '.join(vary)}), e.g. reference: {{{next(iter(vary), 'blade.depth')}: ...}}")
            for k, v in ref.items():
                if not any(v == x for x in vary[k]):
                    raise ConfigError(f"config: {where}.reference.{k}: {v!r} is not a value the sweep runs; "
                                      f"use one of: {', '.join(map(str, vary[k]))}")
        for m in st.get("measures") or ():
            if m not in measures:
                raise ConfigError(f"config: {where}.measures: {m!r} is not a measure; use some of: "
                                  f"{', '.join(measures)}" + closest(m, measures))


def check_config(config, measures, key_of):
    """Every name the configuration uses, before the rules are built."""
    check_engines(config.get("engines"))
    for path in config.get("scenes") or ():
        check_scene_file(path, "scenes")
    check_sweeps((config.get("studies") or {}).get("sweeps"), measures, key_of)
