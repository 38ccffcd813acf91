"""Scene files: load, validate, and resolve to arrays.

A scene is one YAML file (see README "Scene format").  Validation happens
here, in plain Python, before anything is allocated or compiled: every
problem is a :class:`SceneError` whose one-line message names the file, the
key and the fix.  Top-level sections are rows of ``SECTIONS``; a new section
(a generator, a blade, stages) is one parser plus one row.
"""
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import numpy as np
import yaml

from .errors import SceneError
from .laws import ALWAYS, LAWS
from .params import NAMES

MATERIAL_KEYS = ("density",) + NAMES
MASS_MODELS = ("sphere", "disk")


# ----------------------------------------------------------------- YAML reading
class _UniqueKeyLoader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate keys (PyYAML keeps the last silently)."""


def _construct_mapping(loader, node, deep=False):
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", key_node.start_mark)
        seen.add(key)
    return loader.construct_mapping(node, deep)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def read_yaml(path):
    path = Path(path)
    if not path.is_file():
        raise SceneError(path, "(file)", "no such scene file", "check the path")
    try:
        data = yaml.load(path.read_text(), Loader=_UniqueKeyLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else "(yaml)"
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise SceneError(path, where, f"not valid YAML: {problem}", "fix the syntax") from None
    return data


# ----------------------------------------------------------------- the scene
@dataclass
class Scene:
    source: str
    name: str
    mass_model: str
    thickness: Optional[float]
    gravity: np.ndarray
    dt: object                          # float or "auto"
    duration: float
    output_every: float
    materials: Dict[str, dict]
    material_names: List[str]
    # particles
    x: np.ndarray
    y: np.ndarray
    r: np.ndarray
    material: np.ndarray                # int32 index into material_names
    vx: np.ndarray
    vy: np.ndarray
    omega: np.ndarray
    fixed: np.ndarray                   # bool
    # walls
    wall_a: np.ndarray
    wall_b: np.ndarray
    wall_vel: np.ndarray
    wall_material: np.ndarray
    pair_overrides: List[Tuple[Tuple[str, str], dict]] = field(default_factory=list)
    relink: bool = True
    skin: Optional[float] = None
    initial_overlap_tolerance: float = 1.0e-3

    @property
    def n_particles(self):
        return len(self.r)

    @property
    def laws(self):
        """The contact laws this scene uses, in registry order."""
        used = list(ALWAYS)
        names = self.particle_materials()
        if any(float(self.materials[m].get("kt", 0.0)) > 0.0 for m in names):
            used.append("maxwell_tension")
        rolling = names + self.wall_materials()
        if any(float(self.materials[m].get("mu_r", 0.0)) > 0.0 and float(self.materials[m].get("kr", 0.0)) > 0.0
               for m in rolling) or any("kr" in v for _, v in self.pair_overrides):
            used.append("rolling_resistance")
        return [law for law in LAWS if law in used]

    def particle_materials(self):
        return sorted({self.material_names[k] for k in np.unique(self.material)},
                      key=self.material_names.index)

    def wall_materials(self):
        return sorted({self.material_names[k] for k in np.unique(self.wall_material)},
                      key=self.material_names.index)

    def masses(self):
        """(mass, inertia) of every element under the scene's mass model."""
        rho = np.array([float(self.materials[m].get("density", 0.0)) for m in self.material_names])
        dens = rho[self.material]
        if self.mass_model == "sphere":
            m = 4.0 / 3.0 * math.pi * self.r ** 3 * dens
            return m, 0.4 * m * self.r ** 2
        m = math.pi * self.r ** 2 * self.thickness * dens
        return m, 0.5 * m * self.r ** 2


# ----------------------------------------------------------------- validators
class _Ctx:
    def __init__(self, source):
        self.source = source

    def fail(self, key, problem, fix=""):
        raise SceneError(self.source, key, problem, fix)

    def mapping(self, value, key, allowed, required=()):
        if not isinstance(value, dict):
            self.fail(key, f"must be a mapping, got {type(value).__name__}",
                      f"write it as {{{', '.join(allowed)}}}")
        for k in value:
            if k not in allowed:
                self.fail(f"{key}.{k}" if key else str(k), "unknown key",
                          f"use one of: {', '.join(allowed)}")
        for k in required:
            if k not in value:
                self.fail(f"{key}.{k}" if key else k, "missing", f"add {k}")
        return value

    def number(self, value, key, minimum=None, strict=False, allow_inf=False):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(key, f"must be a number, got {value!r}", "write a number in SI units")
        value = float(value)
        if math.isnan(value):
            self.fail(key, "is NaN", "write a finite number")
        if math.isinf(value) and not allow_inf:
            self.fail(key, "is infinite", "write a finite number")
        if minimum is not None:
            if strict and not value > minimum:
                self.fail(key, f"must be > {minimum:g}, got {value:g}", "give a positive value")
            if not strict and value < minimum:
                self.fail(key, f"must be >= {minimum:g}, got {value:g}", "give a non-negative value")
        return value

    def vector2(self, value, key):
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            self.fail(key, f"must be a pair [x, y], got {value!r}", "write [x, y] in metres or m/s")
        return [self.number(v, f"{key}[{c}]") for c, v in enumerate(value)]


# ----------------------------------------------------------------- sections
def _p_name(v, ctx, out):
    if not isinstance(v, str) or not v.strip():
        ctx.fail("name", "must be a non-empty string", "name the scene")
    out["name"] = v


def _p_mass(v, ctx, out):
    ctx.mapping(v, "mass", ("model", "thickness"), ("model",))
    if v["model"] not in MASS_MODELS:
        ctx.fail("mass.model", f"unknown mass model {v['model']!r}", "use sphere or disk")
    if v["model"] == "disk":
        if "thickness" not in v:
            ctx.fail("mass.thickness", "missing for the disk mass model", "add thickness (m)")
        out["thickness"] = ctx.number(v["thickness"], "mass.thickness", 0.0, strict=True)
    elif "thickness" in v:
        ctx.fail("mass.thickness", "only the disk mass model has a thickness", "remove it or use model: disk")
    out["mass_model"] = v["model"]


def _p_gravity(v, ctx, out):
    out["gravity"] = np.array(ctx.vector2(v, "gravity"))


def _p_time(v, ctx, out):
    ctx.mapping(v, "time", ("dt", "duration"), ("dt", "duration"))
    if v["dt"] == "auto":
        out["dt"] = "auto"
    else:
        if isinstance(v["dt"], str):
            ctx.fail("time.dt", f"must be a number or \"auto\", got {v['dt']!r}", "write dt: auto or a step in s")
        out["dt"] = ctx.number(v["dt"], "time.dt", 0.0, strict=True)
    out["duration"] = ctx.number(v["duration"], "time.duration", 0.0, strict=True)


def _p_output(v, ctx, out):
    ctx.mapping(v, "output", ("every",), ("every",))
    out["output_every"] = ctx.number(v["every"], "output.every", 0.0, strict=True)


def _p_materials(v, ctx, out):
    if not isinstance(v, dict) or not v:
        ctx.fail("materials", "must be a non-empty mapping of name -> parameters", "define at least one material")
    mats = {}
    for name, m in v.items():
        key = f"materials.{name}"
        ctx.mapping(m, key, MATERIAL_KEYS, ("kn", "ks", "eta_n", "eta_s", "mu"))
        vals = {}
        for k, val in m.items():
            if k in ("eta_t", "ft_max"):
                vals[k] = ctx.number(val, f"{key}.{k}", 0.0, strict=True, allow_inf=True)
            elif k in ("kn", "density"):
                vals[k] = ctx.number(val, f"{key}.{k}", 0.0, strict=True)
            else:
                vals[k] = ctx.number(val, f"{key}.{k}", 0.0)
        if ("kr" in vals) != ("mu_r" in vals):
            ctx.fail(f"{key}.{'mu_r' if 'kr' in vals else 'kr'}",
                     "missing: rolling resistance needs both kr (N m/rad) and mu_r", "give both or neither")
        if vals.get("kt", 0.0) > 0.0 and "cd" not in vals:
            ctx.fail(f"{key}.cd", "missing: a material with kt needs the coefficient of distance",
                     "add cd (the paper uses 0.125)")
        for k in ("eta_t", "cd", "ft_max"):
            if k in vals and vals.get("kt", 0.0) == 0.0:
                ctx.fail(f"{key}.{k}", "given without kt (a material without kt has no tension)",
                         "add kt or remove " + k)
        mats[str(name)] = vals
    out["materials"] = mats
    out["material_names"] = list(mats)


def _material_ref(val, key, ctx, out):
    if val not in out["materials"]:
        ctx.fail(key, f"unknown material {val!r}", f"use one of: {', '.join(out['materials'])}")
    return out["material_names"].index(val)


PARTICLE_KEYS = ("x", "y", "r", "material", "vx", "vy", "omega", "fixed")


def _p_particles(v, ctx, out):
    if not isinstance(v, list) or not v:
        ctx.fail("particles", "must be a non-empty list", "list elements as {x, y, r, material}")
    n = len(v)
    cols = {k: np.zeros(n) for k in ("x", "y", "r", "vx", "vy", "omega")}
    mat = np.zeros(n, np.int32)
    fixed = np.zeros(n, bool)
    for k, p in enumerate(v):
        key = f"particles[{k}]"
        ctx.mapping(p, key, PARTICLE_KEYS, ("x", "y", "r", "material"))
        for c in ("x", "y", "vx", "vy", "omega"):
            if c in p:
                cols[c][k] = ctx.number(p[c], f"{key}.{c}")
        cols["r"][k] = ctx.number(p["r"], f"{key}.r", 0.0, strict=True)
        mat[k] = _material_ref(p["material"], f"{key}.material", ctx, out)
        if "fixed" in p:
            if not isinstance(p["fixed"], bool):
                ctx.fail(f"{key}.fixed", f"must be true or false, got {p['fixed']!r}", "write fixed: true")
            fixed[k] = p["fixed"]
        if not fixed[k] and "density" not in out["materials"][p["material"]]:
            ctx.fail(f"materials.{p['material']}.density", "missing: free elements need a density",
                     "add density (kg/m^3)")
    out.update(x=cols["x"], y=cols["y"], r=cols["r"], vx=cols["vx"], vy=cols["vy"],
               omega=cols["omega"], material=mat, fixed=fixed)


def _p_walls(v, ctx, out):
    if not isinstance(v, list):
        ctx.fail("walls", "must be a list", "list walls as {from: [x, y], to: [x, y], material}")
    a = np.zeros((len(v), 2))
    b = np.zeros((len(v), 2))
    mat = np.zeros(len(v), np.int32)
    for k, w in enumerate(v):
        key = f"walls[{k}]"
        ctx.mapping(w, key, ("from", "to", "material"), ("from", "to", "material"))
        a[k] = ctx.vector2(w["from"], f"{key}.from")
        b[k] = ctx.vector2(w["to"], f"{key}.to")
        if np.allclose(a[k], b[k], rtol=0.0, atol=0.0):
            ctx.fail(key, "has zero length", "give distinct from and to points")
        mat[k] = _material_ref(w["material"], f"{key}.material", ctx, out)
        if out["materials"][w["material"]].get("kt", 0.0) > 0.0:
            ctx.fail(f"materials.{w['material']}.kt", "a wall material carries no tension",
                     "remove kt (element-wall contacts have no tensile link)")
    out.update(wall_a=a, wall_b=b, wall_vel=np.zeros_like(a), wall_material=mat)


def _p_pairs(v, ctx, out):
    if not isinstance(v, list):
        ctx.fail("pairs", "must be a list", "write pairs: [{materials: [A, B], kn: ...}]")
    overrides = []
    for k, row in enumerate(v):
        key = f"pairs[{k}]"
        ctx.mapping(row, key, ("materials",) + NAMES, ("materials",))
        ms = row["materials"]
        if not isinstance(ms, list) or len(ms) != 2:
            ctx.fail(f"{key}.materials", "must name two materials", "write materials: [A, B]")
        for m in ms:
            _material_ref(m, f"{key}.materials", ctx, out)
        vals = {}
        for name, val in row.items():
            if name != "materials":
                vals[name] = ctx.number(val, f"{key}.{name}", 0.0,
                                        allow_inf=name in ("eta_t", "ft_max"))
        overrides.append(((ms[0], ms[1]), vals))
    out["pair_overrides"] = overrides


def _p_links(v, ctx, out):
    ctx.mapping(v, "links", ("relink",))
    if "relink" in v:
        if not isinstance(v["relink"], bool):
            ctx.fail("links.relink", f"must be true or false, got {v['relink']!r}", "write relink: true")
        out["relink"] = v["relink"]


def _p_neighbor(v, ctx, out):
    ctx.mapping(v, "neighbor", ("skin",))
    if "skin" in v:
        out["skin"] = ctx.number(v["skin"], "neighbor.skin", 0.0, strict=True)


def _p_checks(v, ctx, out):
    ctx.mapping(v, "checks", ("initial_overlap_tolerance",))
    if "initial_overlap_tolerance" in v:
        out["initial_overlap_tolerance"] = ctx.number(
            v["initial_overlap_tolerance"], "checks.initial_overlap_tolerance", 0.0)


# name -> (parser, required).  Order matters: materials before what refers to them.
SECTIONS = {
    "name": (_p_name, True),
    "mass": (_p_mass, True),
    "gravity": (_p_gravity, False),
    "time": (_p_time, True),
    "output": (_p_output, True),
    "materials": (_p_materials, True),
    "particles": (_p_particles, True),
    "walls": (_p_walls, False),
    "pairs": (_p_pairs, False),
    "links": (_p_links, False),
    "neighbor": (_p_neighbor, False),
    "checks": (_p_checks, False),
}


def scene_from_dict(data, source="<dict>"):
    """Validate a scene given as a dict (what the YAML file holds)."""
    ctx = _Ctx(source)
    if not isinstance(data, dict):
        ctx.fail("(top level)", "a scene must be a mapping of sections", "see README: Scene format")
    for key in data:
        if key not in SECTIONS:
            ctx.fail(str(key), "unknown key", f"use one of: {', '.join(SECTIONS)}")
    out = {"thickness": None, "gravity": np.zeros(2)}
    for key, (parser, required) in SECTIONS.items():
        if key in data:
            parser(data[key], ctx, out)
        elif required:
            ctx.fail(key, "missing", f"add the {key} section (see README: Scene format)")
    if "wall_a" not in out:
        _p_walls([], ctx, out)
    if out["output_every"] > out["duration"]:
        ctx.fail("output.every", f"{out['output_every']:g} s is longer than time.duration",
                 "make output.every <= time.duration")
    return Scene(source=str(source), **out)


def load_scene(path):
    """Load and validate a scene file; raises SceneError with a one-line message."""
    return scene_from_dict(read_yaml(path), source=str(path))
