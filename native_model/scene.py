"""Scene files: load, validate, and resolve to arrays.

A scene is one YAML file (see README "Scene format").  Validation happens
here, in plain Python, before anything is allocated or compiled: every
problem is a :class:`SceneError` whose one-line message names the file, the
key and the fix.  Top-level sections are rows of ``SECTIONS``; a new section
(a generator, a blade, stages) is one parser plus one row.
"""
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import numpy as np
import yaml

from . import scene_keys as K
from .errors import SceneError
from .laws import ALWAYS, LAWS

MATERIAL_KEYS = K.names(K.MATERIAL)
MASS_MODELS = ("sphere", "disk")
# what one run may ask for: larger is refused with the count (a typo such as rows: 1000000000
# or r: 1e-300 would otherwise hang the machine or exhaust its memory)
MAX_ELEMENTS = 2_000_000
MAX_CD = 100.0                 # past that a link spans the block: O(N^2) pairs (the stability probes use 100)
MIN_WALL_LENGTH = 1.0e-9       # m


# ----------------------------------------------------------------- YAML reading
class _UniqueKeyLoader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate keys (PyYAML keeps the last silently) and reads
    floats as YAML 1.2 does: ``1e-5``, ``1E-5`` and ``2e3`` are numbers (YAML 1.1, PyYAML's
    default, reads an exponent without a dot or without a sign as a string).  Merge keys
    (``<<: *defaults``) work as in YAML 1.1; a key given beside a merge overrides it."""


# YAML 1.2 core-schema floats that the YAML 1.1 resolver misses: an exponent with no dot
# or no sign.  The 1.1 resolvers stay first, so 5 is still an int and 1.0e-5 a float.
_FLOAT_12 = re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$")
_UniqueKeyLoader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_12, list("-+.0123456789"))


def _construct_mapping(loader, node, deep=False):
    seen = set()
    for key_node, _ in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge":
            continue
        key = loader.construct_object(key_node, deep=deep)
        if isinstance(key, (list, dict, set)):
            raise yaml.constructor.ConstructorError(
                None, None, f"a key must be a name or a number, got {type(key).__name__} {key!r}",
                key_node.start_mark)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", key_node.start_mark)
        seen.add(key)
    return loader.construct_mapping(node, deep)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def parse_yaml(text, source="<text>"):
    """The scene reader's YAML (duplicate keys refused, YAML 1.2 floats); errors as SceneError."""
    try:
        return yaml.load(text, Loader=_UniqueKeyLoader)
    except RecursionError:
        raise SceneError(source, "(yaml)", "nested too deeply", "flatten the file") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else "(yaml)"
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise SceneError(source, where, f"not valid YAML: {problem}", "fix the syntax") from None


MAX_SCENE_BYTES = 64 * 2 ** 20


def read_yaml(path):
    path = Path(path)
    if not path.is_file():
        raise SceneError(path, "(file)", "no such scene file" if not path.exists() else "not a file",
                         "check the path")
    try:
        if path.stat().st_size > MAX_SCENE_BYTES:
            raise SceneError(path, "(file)", f"{path.stat().st_size} bytes is not a scene file",
                             "give a YAML scene (generators such as block: keep files small)")
        raw = path.read_bytes()
    except OSError as exc:
        raise SceneError(path, "(file)", f"cannot be read: {exc.strerror or exc}",
                         "check its permissions") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SceneError(path, "(file)", f"is not UTF-8 text (byte {exc.start})",
                         "save it as UTF-8") from None
    return parse_yaml(text, path)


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
    form_on_contact: bool = True       # False: links form only at t = 0 (roots) and at form_links (as YADE's bonds)
    local_damping: float = 0.0         # Cundall's local damping, as YADE's NewtonIntegrator damping
    slider_limits: str = "spring_and_dashpot"   # what the Coulomb slider caps (laws/tangential.py)
    arm: str = "radius"                # moment arm of the tangential force: radius | contact_point
    skin: Optional[float] = None
    initial_overlap_tolerance: float = 1.0e-3
    wall_tag: List[str] = field(default_factory=list)      # "", container_bottom, container_side, blade
    wall_body: List[str] = field(default_factory=list)     # segments of one body touch an element once
    block: Optional[dict] = None
    roots: Optional[dict] = None
    blade: Optional[dict] = None
    stages: List[dict] = field(default_factory=list)
    initial_links: List[Tuple[str, str]] = field(default_factory=list)   # material pairs linked at t = 0
    initial_link_pairs: List[Tuple[int, int]] = field(default_factory=list)  # element pairs linked at t = 0
    snapshot_every: Optional[float] = None
    raw: dict = field(default_factory=dict, repr=False)     # the validated YAML, for signatures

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
            if any(float(self.materials[m].get("fs_max", 0.0)) > 0.0 for m in names) or any(
                    v.get("fs_max", 0.0) > 0.0 for _, v in self.pair_overrides):
                used.append("bond_shear")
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
        with np.errstate(over="ignore", under="ignore"):   # absurd radii: inf / 0, refused by Simulation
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
            shown = repr(value) if len(repr(value)) <= 40 else repr(value)[:37] + "..."
            self.fail(key, f"must be a number, got {shown}", "write a number in SI units")
        try:
            value = float(value)
        except OverflowError:
            self.fail(key, f"an integer of {len(str(value))} digits is out of range", "write a number in SI units")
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
    ctx.mapping(v, "mass", K.names(K.BY_NAME["mass"].keys), ("model",))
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
    ctx.mapping(v, "time", K.names(K.BY_NAME["time"].keys), ("dt",))
    if v["dt"] == "auto":
        out["dt"] = "auto"
    else:
        if isinstance(v["dt"], str):
            ctx.fail("time.dt", f"must be a number or \"auto\", got {v['dt']!r}", "write dt: auto or a step in s")
        out["dt"] = ctx.number(v["dt"], "time.dt", 0.0, strict=True)
    if "duration" in v:
        out["duration"] = ctx.number(v["duration"], "time.duration", 0.0, strict=True)


def _p_output(v, ctx, out):
    ctx.mapping(v, "output", K.names(K.BY_NAME["output"].keys))
    if "every" in v:
        out["output_every"] = ctx.number(v["every"], "output.every", 0.0, strict=True)
    if "snapshot_every" in v:
        out["snapshot_every"] = ctx.number(v["snapshot_every"], "output.snapshot_every", 0.0, strict=True)


def _p_materials(v, ctx, out):
    if not isinstance(v, dict) or not v:
        ctx.fail("materials", "must be a non-empty mapping of name -> parameters", "define at least one material")
    mats = {}
    for name, m in v.items():
        key = f"materials.{name}"
        ctx.mapping(m, key, MATERIAL_KEYS, K.required(K.MATERIAL))
        vals = {}
        for k, val in m.items():
            if k in ("eta_t", "ft_max", "fs_max"):
                vals[k] = ctx.number(val, f"{key}.{k}", 0.0, strict=True, allow_inf=True)
            elif k in ("kn", "density"):
                vals[k] = ctx.number(val, f"{key}.{k}", 0.0, strict=True)
            else:
                vals[k] = ctx.number(val, f"{key}.{k}", 0.0)
        if ("kr" in vals) != ("mu_r" in vals):
            ctx.fail(f"{key}.{'mu_r' if 'kr' in vals else 'kr'}",
                     "missing: rolling resistance needs both kr (N m/rad) and mu_r", "give both or neither")
        if vals.get("cd", 0.0) > MAX_CD:
            ctx.fail(f"{key}.cd", f"{vals['cd']:g} lets a link reach {vals['cd']:g} (r_i + r_j) past contact",
                     f"give cd <= {MAX_CD:g} (the paper sweeps 0.04-0.16)")
        if vals.get("kt", 0.0) > 0.0 and "cd" not in vals:
            ctx.fail(f"{key}.cd", "missing: a material with kt needs the coefficient of distance",
                     "add cd (the paper uses 0.125)")
        for k in ("eta_t", "cd", "ft_max", "fs_max"):
            if k in vals and vals.get("kt", 0.0) == 0.0:
                ctx.fail(f"{key}.{k}", "given without kt (a material without kt has no tension)",
                         "add kt or remove " + k)
        mats[str(name)] = vals
    out["materials"] = mats
    out["material_names"] = list(mats)


def _material_ref(val, key, ctx, out):
    if not isinstance(val, str) or val not in out["materials"]:
        ctx.fail(key, f"unknown material {val!r}", f"use one of: {', '.join(out['materials'])}")
    return out["material_names"].index(val)


PARTICLE_KEYS = K.names(K.PARTICLE)


def _p_particles(v, ctx, out):
    if not isinstance(v, list):
        ctx.fail("particles", "must be a list", "list elements as {x, y, r, material}")
    n = len(v)
    if n > MAX_ELEMENTS:
        ctx.fail("particles", f"{n} elements is more than one run takes ({MAX_ELEMENTS})", "split the scene")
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
    bodies = []
    for k, w in enumerate(v):
        key = f"walls[{k}]"
        ctx.mapping(w, key, K.names(K.WALL), K.required(K.WALL))
        if "body" in w and (not isinstance(w["body"], str) or not w["body"].strip()):
            ctx.fail(f"{key}.body", f"must be a name, got {w['body']!r}",
                     "name the body its segments make up, e.g. body: floor")
        bodies.append(w["body"] if "body" in w else f"walls[{k}]")
        a[k] = ctx.vector2(w["from"], f"{key}.from")
        b[k] = ctx.vector2(w["to"], f"{key}.to")
        length = math.hypot(*(b[k] - a[k]))
        if not length >= MIN_WALL_LENGTH:
            ctx.fail(key, f"is {length:.3g} m long" if length > 0 else "has zero length",
                     f"give from and to points at least {MIN_WALL_LENGTH:g} m apart")
        mat[k] = _material_ref(w["material"], f"{key}.material", ctx, out)
        if out["materials"][w["material"]].get("kt", 0.0) > 0.0:
            ctx.fail(f"materials.{w['material']}.kt", "a wall material carries no tension",
                     "remove kt (element-wall contacts have no tensile link)")
    out.update(wall_a=a, wall_b=b, wall_vel=np.zeros_like(a), wall_material=mat, wall_tag=[""] * len(v),
               wall_body=bodies)


def _check_count(ctx, key, count):
    if not count <= MAX_ELEMENTS:
        ctx.fail(key, f"would make {count:.3g} elements, more than one run takes ({MAX_ELEMENTS})",
                 "give a smaller block or a larger radius")


def _add_walls(out, segments, material, body=None):
    """Append generated walls: segments = [(from, to, tag)], one body (``body``) or one each."""
    a = np.array([s_[0] for s_ in segments], float).reshape(-1, 2)
    b = np.array([s_[1] for s_ in segments], float).reshape(-1, 2)
    out["wall_a"] = np.vstack([out["wall_a"], a])
    out["wall_b"] = np.vstack([out["wall_b"], b])
    out["wall_vel"] = np.vstack([out["wall_vel"], np.zeros_like(a)])
    out["wall_material"] = np.concatenate([out["wall_material"], np.full(len(a), material, np.int32)])
    out["wall_tag"] = out["wall_tag"] + [s_[2] for s_ in segments]
    start = len(out["wall_body"])
    out["wall_body"] = out["wall_body"] + [body or f"{s_[2]}[{start + k}]" for k, s_ in enumerate(segments)]


def _add_particles(out, x, y, r, material):
    n = len(x)
    for c, v in (("x", x), ("y", y), ("r", r)):
        out[c] = np.concatenate([out[c], v])
    for c in ("vx", "vy", "omega"):
        out[c] = np.concatenate([out[c], np.zeros(n)])
    out["material"] = np.concatenate([out["material"], np.full(n, material, np.int32)])
    out["fixed"] = np.concatenate([out["fixed"], np.zeros(n, bool)])


BLOCK_KEYS = K.names(K.BLOCK)


def _seed(seed, ctx):
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0 or seed >= 2 ** 63:
        ctx.fail("block.seed", f"must be a non-negative integer, got {seed!r}", "write seed: 1")
    return seed


def _p_block(v, ctx, out):
    from . import builders
    ctx.mapping(v, "block", BLOCK_KEYS, ("packing", "size", "radius", "material"))
    if v["packing"] not in ("hex", "poured"):
        ctx.fail("block.packing", f"unknown packing {v['packing']!r}", "use hex or poured")
    origin = ctx.vector2(v.get("origin", [0.0, 0.0]), "block.origin")
    size = ctx.vector2(v["size"], "block.size")
    for c, val in zip("xy", size):
        if val <= 0:
            ctx.fail("block.size", "must be positive", "give [length, height] in m")
    radius = ctx.number(v["radius"], "block.radius", 0.0, strict=True)
    mat = _material_ref(v["material"], "block.material", ctx, out)
    if "density" not in out["materials"][v["material"]]:
        ctx.fail(f"materials.{v['material']}.density", "missing: free elements need a density",
                 "add density (kg/m^3)")
    fb = v.get("fixed_base", False)
    if not isinstance(fb, bool):
        ctx.fail("block.fixed_base", f"must be true or false, got {fb!r}", "write fixed_base: true")
    info = {"packing": v["packing"], "origin": origin, "size": size, "radius": radius,
            "material": v["material"], "fixed_base": fb}
    if size[0] < 4.0 * radius or size[1] < 2.0 * radius:
        ctx.fail("block.size", f"{size[0]:g} x {size[1]:g} m holds no block of elements of radius {radius:g} m",
                 "give a size of several element diameters, or a smaller radius")
    if v["packing"] == "hex":
        if "polydispersity" in v:
            ctx.fail("block.polydispersity", "only a poured block has it", "remove it or use packing: poured")
        if ("seed" in v) != ("jitter" in v):
            have, lack = ("seed", "jitter") if "seed" in v else ("jitter", "seed")
            ctx.fail(f"block.{have}", f"a hex block with {have} needs {lack} too (a jittered lattice)",
                     "give both, e.g. jitter: 0.05, seed: 1, or neither")
        rows = None
        if "rows" in v:
            rows_f = ctx.number(v["rows"], "block.rows", 1.0)
            if rows_f != int(rows_f):
                ctx.fail("block.rows", f"must be a whole number, got {rows_f:g}", "write rows: 48")
            rows = int(min(rows_f, 1e15))
        per_row = size[0] / (2.0 * radius)
        n_rows = rows if rows is not None else (size[1] - 2.0 * radius) / (math.sqrt(3.0) * radius) + 1.0
        _check_count(ctx, "block", per_row * n_rows)
        x, y, r = builders.hex_block(origin, size, radius, rows)
        out["lattice"] = (x, y, radius)        # the sites before any jitter: roots are chosen on them
        if "jitter" in v:
            jitter = ctx.number(v["jitter"], "block.jitter", 0.0)
            if jitter >= 0.5:
                ctx.fail("block.jitter", f"{jitter:g} is too wide", "keep it below 0.5 (a fraction of the radius)")
            seed = _seed(v["seed"], ctx)
            info.update(jitter=jitter, seed=seed)
            x, y, r = builders.jitter_block(x, y, r, jitter, seed)
    else:
        if "rows" in v:
            ctx.fail("block.rows", "only a hex block has rows", "remove rows or use packing: hex")
        poly = ctx.number(v.get("polydispersity", 0.0), "block.polydispersity", 0.0)
        if poly >= 0.5:
            ctx.fail("block.polydispersity", f"{poly:g} is too wide", "keep it below 0.5")
        if "jitter" in v:
            ctx.fail("block.jitter", "only a hex block is jittered", "remove jitter or use packing: hex")
        seed = _seed(v.get("seed", 0), ctx)
        info.update(polydispersity=poly, seed=seed)
        _check_count(ctx, "block", 0.82 * size[0] * size[1] / (math.pi * radius ** 2))
        x, y, r = builders.poured_block(origin, size, radius, poly, seed)
    out["block_first"] = len(out["r"])
    _add_particles(out, x, y, r, mat)
    if "container" in v:
        c = ctx.mapping(v["container"], "block.container", K.names(K.CONTAINER), K.required(K.CONTAINER))
        cmat = _material_ref(c["material"], "block.container.material", ctx, out)
        top = float(np.max(y + r)) - origin[1]
        height = ctx.number(c.get("height", 1.25 * top), "block.container.height", 0.0, strict=True)
        if height < top:
            ctx.fail("block.container.height", f"{height:g} m is lower than the block ({top:.4g} m of elements)",
                     f"give a height of at least {top:.4g} m, or leave it out (1.25 x the block)")
        _add_walls(out, builders.container_walls(origin, size, height, 0.5 * size[0]), cmat)
        info["container"] = {"material": c["material"], "height": height}
    out["block"] = info


ROOT_KEYS = K.names(K.ROOTS)
# large: elements of the root's diameter replace the soil they overlap; chain: two rows of quarter-
# diameter elements, likewise; lattice: the block's elements within d/2 of the axis become roots
ROOT_FORMS = ("large", "chain", "lattice")


ARCH_KEYS = K.names(K.ARCHITECTURE)
PLANT_KEYS = K.names(K.PLANTS)


def _plant_positions(v, ctx, blk):
    """(x, y) of the plants (m, x from the block's left edge, y across the section plane): positions
    given, or a grid of spacing [sx, sy] over the block's width and |y| <= reach (default 0.15 m)."""
    ctx.mapping(v, "roots.plants", PLANT_KEYS)
    if "positions" in v:
        pos = v["positions"]
        if not isinstance(pos, list) or not pos or not all(isinstance(q, list) and len(q) == 2 for q in pos):
            ctx.fail("roots.plants.positions", "must be a list of [x, y] (m)", "write positions: [[0.03, 0.0]]")
        return [(blk["origin"][0] + ctx.number(q[0], "roots.plants.positions", None), ctx.number(q[1],
                 "roots.plants.positions", None)) for q in pos]
    if "spacing" not in v:
        ctx.fail("roots.plants", "needs spacing [sx, sy] (m) or positions", "write plants: {spacing: [0.03, 0.03]}")
    sp = v["spacing"]
    if not isinstance(sp, list) or len(sp) != 2:
        ctx.fail("roots.plants.spacing", "must be [sx, sy] (m)", "write spacing: [0.03, 0.03]")
    sx = ctx.number(sp[0], "roots.plants.spacing", 0.0, strict=True)
    sy = ctx.number(sp[1], "roots.plants.spacing", 0.0, strict=True)
    reach = ctx.number(v.get("reach", 0.15), "roots.plants.reach", 0.0)
    xs = np.arange(0.5 * sx, blk["size"][0], sx) + blk["origin"][0]
    m = np.floor(reach / sy + 1e-9)
    ys = np.arange(-m, m + 1) * sy
    return [(float(a), float(b)) for a in xs for b in ys]


def _p_root_architecture(v, ctx, out):
    """roots: {architecture: cplantbox | rsml, ...}: a grown or measured root system cut to the model
    (native_model/root_architecture.py): the block's elements along its roots become root material,
    linked along each root from t = 0."""
    from . import root_architecture as ra
    arch = v["architecture"]
    need = ("material", "parameters", "age", "plants") if arch == "cplantbox" else ("material", "file")
    ctx.mapping(v, "roots", ARCH_KEYS, ("architecture",) + need)
    mat = _material_ref(v["material"], "roots.material", ctx, out)
    blk = out["block"]
    k0 = out["block_first"]
    x, y, r = out["x"][k0:], out["y"][k0:], out["r"][k0:]
    surface = float(np.max(y + r))
    thickness = out["thickness"] if out["thickness"] else 2.0 * float(np.mean(r))
    y0 = ctx.number(v.get("section_y", 0.0), "roots.section_y", None)
    try:
        if arch == "cplantbox":
            age = ctx.number(v["age"], "roots.age", 0.0, strict=True)
            seed = _seed(v.get("seed", 1), ctx)
            system = ra.grow_cplantbox(v["parameters"], age, seed, _plant_positions(v["plants"], ctx, blk))
        else:
            f = Path(str(v["file"]))
            if not f.is_absolute() and not f.exists() and (Path(ctx.source).parent / f).exists():
                f = Path(ctx.source).parent / f          # relative to the scene file
            elif not f.exists():
                f = ra.shipped_file(str(v["file"]))       # or one CPlantBox ships
            system = ra.read_rsml(f, v.get("unit"))
            system = ra.placed(system, blk["origin"][0] + 0.5 * blk["size"][0], 0.0)
    except ImportError as exc:
        ctx.fail("roots.architecture", f"{arch} needs CPlantBox ({exc})", "pip install cplantbox==2.1.1 (tools/setup.sh)")
    except ra.RootError as exc:
        ctx.fail("roots.parameters" if arch == "cplantbox" else "roots.file", str(exc), "see README: Real roots")
    system = ra.placed(system, 0.0, surface)
    chains = ra.section(system, y0, thickness, 0.5 * float(np.min(r)))
    cd = float(out["materials"][v["material"]].get("cd", 0.0))
    owner, pairs = ra.root_elements(chains, x, y, r, system, lambda i, j: (1.0 + cd) * (r[i] + r[j]))
    if not (owner >= 0).any():
        ctx.fail("roots", f"the root system misses the block: no root of it lies in the {1e3 * thickness:.3g} mm "
                 f"slab around y = {y0:g} m inside the block", "move the plants (roots.plants) or section_y")
    out["material"][k0:][owner >= 0] = mat
    length = ra.slab_length(chains, blk["origin"][0], blk["origin"][0] + blk["size"][0], blk["origin"][1], surface)
    out["roots"] = {"material": v["material"], "architecture": arch, **system.source,
                    "count": int(len(set(owner[owner >= 0].tolist()))), "elements": int((owner >= 0).sum()),
                    "links_at_start": len(pairs), "slab_thickness": thickness, "section_y": y0,
                    "length_in_slab": length,
                    "root_length_density_cm_per_cm3": ra.root_length_density(
                        length, blk["size"][0], surface - blk["origin"][1], thickness)}
    out["initial_link_pairs"] = [(k0 + i, k0 + j) for i, j in pairs]


def _straight_density(count, orientation, blk, out):
    """Root length density of straight roots (cm / cm^3): each root runs the block's height (vertical)
    or width, one root per slab of the out-of-plane depth the mass model stands for."""
    from .root_architecture import root_length_density
    t = out["thickness"] if out["thickness"] else 2.0 * float(np.mean(out["r"]))
    w, h = blk["size"]
    length = count * (h if orientation == "vertical" else w)
    return {"length_in_slab": length, "slab_thickness": t,
            "root_length_density_cm_per_cm3": root_length_density(length, w, h, t)}


def _p_roots(v, ctx, out):
    from . import builders
    if "block" not in out:
        ctx.fail("roots", "needs a block to grow in", "add a block section")
    if isinstance(v, dict) and "architecture" in v and v["architecture"] != "straight":
        if v["architecture"] not in ("cplantbox", "rsml"):
            ctx.fail("roots.architecture", f"unknown architecture {v['architecture']!r}",
                     "use straight (the paper's columns), cplantbox or rsml")
        return _p_root_architecture(v, ctx, out)
    if isinstance(v, dict):
        v = {k: val for k, val in v.items() if k != "architecture"}
    ctx.mapping(v, "roots", ROOT_KEYS, ("material", "diameter", "spacing"))
    mat = _material_ref(v["material"], "roots.material", ctx, out)
    if "density" not in out["materials"][v["material"]]:
        ctx.fail(f"materials.{v['material']}.density", "missing: root elements need a density",
                 "add density (kg/m^3)")
    d = ctx.number(v["diameter"], "roots.diameter", 0.0, strict=True)
    sp = ctx.number(v["spacing"], "roots.spacing", 0.0, strict=True)
    if sp < d:
        ctx.fail("roots.spacing", f"{sp:g} m is less than the diameter {d:g} m", "space roots at least a diameter apart")
    orient = v.get("orientation", "vertical")
    if orient not in ("vertical", "horizontal"):
        ctx.fail("roots.orientation", f"unknown orientation {orient!r}", "use vertical or horizontal")
    form = v.get("form", "large")
    if form not in ROOT_FORMS:
        ctx.fail("roots.form", f"unknown form {form!r}", f"use one of: {', '.join(ROOT_FORMS)}")
    first = ctx.number(v["first"], "roots.first", 0.0) if "first" in v else None
    blk = out["block"]
    across = blk["size"][0] if orient == "vertical" else blk["size"][1]
    if first is not None and not (0.5 * d <= first <= across - 0.5 * d):
        ctx.fail("roots.first", f"a root at {first:g} m sticks out of the block (0 to {across:g} m across)",
                 f"give first between {0.5 * d:g} and {across - 0.5 * d:g} m")
    if form == "lattice":                # the block's own elements become root material
        _lattice_roots(v, ctx, out, mat, d, sp, orient, first)
        return
    rx, ry, rr, ids = builders.root_elements(blk["origin"], blk["size"], d, sp, orient, form, first)
    if len(rx) == 0:
        ctx.fail("roots", "no root fits in the block", "reduce roots.spacing or roots.first")
    # soil elements of the block that a root element overlaps make way
    k0 = out["block_first"]
    keep = np.ones(len(out["r"]), bool)
    keep[k0:] = builders.clear_overlaps(out["x"][k0:], out["y"][k0:], out["r"][k0:], rx, ry, rr)
    for c in ("x", "y", "r", "vx", "vy", "omega", "material", "fixed"):
        out[c] = out[c][keep]
    _add_particles(out, rx, ry, rr, mat)
    out["roots"] = {"material": v["material"], "diameter": d, "spacing": sp, "orientation": orient,
                    "form": form, "count": int(ids.max()) + 1, "elements": int(len(rx)),
                    **_straight_density(int(ids.max()) + 1, orient, blk, out)}
    out["initial_links"] = [(v["material"], v["material"])]


def _lattice_roots(v, ctx, out, mat, d, sp, orient, first):
    """Straight roots of the block's own elements.  On a hex block (jittered or not) the sites are
    chosen on the lattice and every pair of one root's elements that are lattice neighbours (sites
    2r apart, along the root and across it) is linked at t = 0 at its present gap; on a poured block
    the elements in each root's band, linked where they are within the link's reach at t = 0."""
    from . import builders
    blk = out["block"]
    k0 = out["block_first"]
    x, y, r = out["x"][k0:], out["y"][k0:], out["r"][k0:]
    lattice = out.get("lattice")
    if lattice is not None:
        lx, ly, lr = lattice
        root = builders.lattice_roots(lx, ly, blk["origin"], blk["size"], d, sp, orient, first)
        pairs = builders.root_neighbour_pairs(root, lx, ly, lambda i, j: 2.0 * lr * (1.0 + 1e-6))
    else:
        root = builders.band_roots(x, y, blk["origin"], blk["size"], d, sp, orient, first)
        cd = float(out["materials"][v["material"]].get("cd", 0.0))
        pairs = builders.root_neighbour_pairs(root, x, y, lambda i, j: (1.0 + cd) * (r[i] + r[j]))
    if not (root >= 0).any():
        ctx.fail("roots", "no root fits in the block", "reduce roots.spacing or roots.first")
    out["material"][k0:][root >= 0] = mat
    count = int(root.max()) + 1
    out["roots"] = {"material": v["material"], "diameter": d, "spacing": sp, "orientation": orient,
                    "form": "lattice", "count": count, "elements": int((root >= 0).sum()),
                    "sites": "lattice" if lattice is not None else "band",
                    **_straight_density(count, orient, blk, out)}
    out["initial_link_pairs"] = [(k0 + i, k0 + j) for i, j in pairs]


BLADE_KEYS = K.names(K.BLADE)
# body: the blade polygon is one wall body (an element touches it once); segments: each of its four
# segments is a contact of its own, as YADE's facets are (twice the contact at the tip)
BLADE_CONTACTS = ("body", "segments")


def _p_blade(v, ctx, out):
    from . import builders
    if "block" not in out:
        ctx.fail("blade", "needs a block to cut", "add a block section")
    ctx.mapping(v, "blade", BLADE_KEYS, ("material", "depth", "speed"))
    mat = _material_ref(v["material"], "blade.material", ctx, out)
    if out["materials"][v["material"]].get("kt", 0.0) > 0:
        ctx.fail(f"materials.{v['material']}.kt", "a wall material carries no tension", "remove kt")
    info = {"material": v["material"],
            "thickness": ctx.number(v.get("thickness", 5.0e-3), "blade.thickness", 0.0, strict=True),
            "tip_angle": ctx.number(v.get("tip_angle", 11.3), "blade.tip_angle", 0.0, strict=True),
            "depth": ctx.number(v["depth"], "blade.depth", 0.0, strict=True),
            "speed": ctx.number(v["speed"], "blade.speed", 0.0, strict=True),
            "start_gap": ctx.number(v.get("start_gap", 5.0e-3), "blade.start_gap", 0.0),
            "ramp": ctx.number(v.get("ramp", 0.0), "blade.ramp", 0.0),
            "height": ctx.number(v.get("height", 0.06), "blade.height", 0.0, strict=True)}
    if info["tip_angle"] >= 90:
        ctx.fail("blade.tip_angle", f"{info['tip_angle']:g} deg is not a tip angle", "give degrees below 90")
    info["bevel"] = v.get("bevel", "back")
    if info["bevel"] not in builders.BEVELS:
        ctx.fail("blade.bevel", f"{info['bevel']!r} is not a side of the blade",
                 "use back (vertical front face, default), front (the bevel faces the soil) or both")
    bevel = builders.bevel_length(info["thickness"], info["tip_angle"], info["bevel"])
    if bevel >= info["height"]:
        ctx.fail("blade.tip_angle", f"{info['tip_angle']:g} deg makes a bevel {bevel:.3g} m long, longer than the "
                 f"blade ({info['height']:g} m)",
                 f"give tip_angle > {math.degrees(math.atan(info['thickness'] / info['height'])):.3g} deg "
                 "or a taller blade (blade.height)")
    blk = out["block"]
    if info["depth"] >= blk["size"][1]:
        ctx.fail("blade.depth", f"{info['depth']:g} m is not less than the block's height {blk['size'][1]:g} m: "
                 "the tip would run below the floor", f"give a depth below {blk['size'][1]:g} m")
    if info["height"] <= info["depth"]:
        ctx.fail("blade.height", f"{info['height']:g} m does not reach above the soil (depth {info['depth']:g} m)",
                 "give a blade taller than the cutting depth")
    top = blk["origin"][1] + blk["size"][1]
    front = blk["origin"][0] - info["start_gap"]
    segs = builders.blade_polygon(front, top - info["depth"], info["thickness"], info["tip_angle"],
                                  info["height"], info["bevel"])
    contacts = v.get("contacts", "body")
    if contacts not in BLADE_CONTACTS:
        ctx.fail("blade.contacts", f"{contacts!r} is not known",
                 "use body (one contact per element, default) or segments (one per segment, as YADE's facets)")
    info["contacts"] = contacts
    _add_walls(out, [(a, b, "blade") for a, b in segs], mat, body="blade" if contacts == "body" else None)
    out["blade"] = info


STAGE_KINDS = {kind: K.names(keys) for kind, keys in K.STAGES.items()}


def _p_stages(v, ctx, out):
    if not isinstance(v, list) or not v:
        ctx.fail("stages", "must be a non-empty list", "list stages as {kind: consolidation, duration: 1.0}")
    stages = []
    for k, st in enumerate(v):
        key = f"stages[{k}]"
        if isinstance(st, str) and st in STAGE_KINDS:     # a bare "- form_links": the kind alone
            st = {"kind": st}
        kind = st.get("kind") if isinstance(st, dict) else st
        if not isinstance(kind, str) or kind not in STAGE_KINDS:
            ctx.fail(f"{key}.kind", f"unknown stage kind {kind!r}",
                     f"use one of: {', '.join(STAGE_KINDS)} (a stage is {{kind: ..., duration: ...}})")
        kind = st["kind"]
        ctx.mapping(st, key, STAGE_KINDS[kind], ("kind",))
        spec = {"kind": kind}
        if kind == "form_links":
            spec["tolerance"] = ctx.number(st.get("tolerance", 0.02), f"{key}.tolerance", 0.0)
            rc = st.get("remove_container_sides", True)
            if not isinstance(rc, bool):
                ctx.fail(f"{key}.remove_container_sides", "must be true or false", "write true")
            spec["remove_container_sides"] = rc
        else:
            dur = st.get("duration", "auto" if kind == "cutting" else None)
            if dur is None:
                ctx.fail(f"{key}.duration", "missing", "give the stage's duration in s")
            if dur == "auto" and kind == "cutting":
                spec["duration"] = "auto"
            else:
                spec["duration"] = ctx.number(dur, f"{key}.duration", 0.0, strict=True)
            if "output_every" not in st and "output_every" not in out:
                ctx.fail(f"{key}.output_every", "missing", "give the stage's output interval in s")
            spec["output_every"] = ctx.number(st.get("output_every", out.get("output_every")),
                                              f"{key}.output_every", 0.0, strict=True)
            if "snapshot_every" in st:
                spec["snapshot_every"] = ctx.number(st["snapshot_every"], f"{key}.snapshot_every", 0.0,
                                                    strict=True)
        if kind == "cutting" and "blade" not in out:
            ctx.fail(f"{key}", "a cutting stage needs a blade", "add a blade section")
        stages.append(spec)
    if "blade" in out and not any(st["kind"] == "cutting" for st in stages):
        ctx.fail("blade", "given but no stage moves it", "add a stage {kind: cutting}")
    out["stages"] = stages


def _p_pairs(v, ctx, out):
    if not isinstance(v, list):
        ctx.fail("pairs", "must be a list", "write pairs: [{materials: [A, B], kn: ...}]")
    overrides = []
    for k, row in enumerate(v):
        key = f"pairs[{k}]"
        ctx.mapping(row, key, K.names(K.BY_NAME["pairs"].keys), ("materials",))
        ms = row["materials"]
        if not isinstance(ms, list) or len(ms) != 2:
            ctx.fail(f"{key}.materials", "must name two materials", "write materials: [A, B]")
        for m in ms:
            _material_ref(m, f"{key}.materials", ctx, out)
        vals = {}
        for name, val in row.items():
            if name == "materials":
                continue
            vals[name] = ctx.number(val, f"{key}.{name}", 0.0, strict=name in ("kn", "eta_t", "ft_max", "fs_max"),
                                    allow_inf=name in ("eta_t", "ft_max", "fs_max"))
            if name == "cd" and vals[name] > MAX_CD:
                ctx.fail(f"{key}.cd", f"{vals[name]:g} is more than {MAX_CD:g}", f"give cd <= {MAX_CD:g}")
        overrides.append(((ms[0], ms[1]), vals))
    out["pair_overrides"] = overrides


def _p_links(v, ctx, out):
    ctx.mapping(v, "links", K.names(K.BY_NAME["links"].keys))
    for key in ("relink", "form_on_contact"):
        if key in v:
            if not isinstance(v[key], bool):
                ctx.fail(f"links.{key}", f"must be true or false, got {v[key]!r}", f"write {key}: true")
            out[key] = v[key]


def _p_integrator(v, ctx, out):
    ctx.mapping(v, "integrator", K.names(K.BY_NAME["integrator"].keys))
    if "local_damping" in v:
        lam = ctx.number(v["local_damping"], "integrator.local_damping", 0.0)
        if lam >= 1.0:
            ctx.fail("integrator.local_damping", f"{lam:g} must be below 1", "use e.g. 0.2 (YADE's default)")
        out["local_damping"] = lam


TANGENTIAL_OPTIONS = {
    # key: (allowed values (the first is the default, the paper's), the fix of a bad value)
    "slider_limits": (("spring_and_dashpot", "spring"),
                      "use spring_and_dashpot (the paper, default) or spring (YADE ViscEl, LIGGGHTS)"),
    "arm": (("radius", "contact_point"),
            "use radius (the paper's eqs. 2 and 8, default) or contact_point (r - overlap/2: LIGGGHTS, YADE)"),
}


def _p_tangential(v, ctx, out):
    ctx.mapping(v, "tangential", tuple(TANGENTIAL_OPTIONS))
    for key, (allowed, fix) in TANGENTIAL_OPTIONS.items():
        if key in v:
            if v[key] not in allowed:
                ctx.fail(f"tangential.{key}", f"{v[key]!r} is not known", fix)
            out[key] = v[key]


def _p_neighbor(v, ctx, out):
    ctx.mapping(v, "neighbor", K.names(K.BY_NAME["neighbor"].keys))
    if "skin" in v:
        out["skin"] = ctx.number(v["skin"], "neighbor.skin", 0.0, strict=True)


def _p_checks(v, ctx, out):
    ctx.mapping(v, "checks", K.names(K.BY_NAME["checks"].keys))
    if "initial_overlap_tolerance" in v:
        out["initial_overlap_tolerance"] = ctx.number(
            v["initial_overlap_tolerance"], "checks.initial_overlap_tolerance", 0.0)


# name -> (parser, required).  Order matters: materials before what refers to them.
SECTIONS = {
    "name": (_p_name, True),
    "mass": (_p_mass, True),
    "gravity": (_p_gravity, False),
    "time": (_p_time, True),
    "output": (_p_output, False),
    "materials": (_p_materials, True),
    "particles": (_p_particles, False),
    "walls": (_p_walls, False),
    "block": (_p_block, False),
    "roots": (_p_roots, False),
    "blade": (_p_blade, False),
    "pairs": (_p_pairs, False),
    "links": (_p_links, False),
    "integrator": (_p_integrator, False),
    "tangential": (_p_tangential, False),
    "neighbor": (_p_neighbor, False),
    "checks": (_p_checks, False),
    "stages": (_p_stages, False),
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
        if key == "particles" and key not in data:
            _p_particles([], ctx, out)
        if key == "walls" and key not in data:
            _p_walls([], ctx, out)
        if key in data:
            try:
                parser(data[key], ctx, out)
            except SceneError:
                raise
            except (TypeError, ValueError, OverflowError, ZeroDivisionError, KeyError, AttributeError,
                    IndexError) as exc:   # a shape no validator foresaw: still one line, naming the section
                ctx.fail(key, f"cannot be read ({type(exc).__name__}: {exc})", "see README: Scene format")
        elif required:
            ctx.fail(key, "missing", f"add the {key} section (see README: Scene format)")
    if len(out["r"]) == 0:
        ctx.fail("particles", "the scene has no elements", "list particles or add a block")
    if not out.get("stages"):
        if "duration" not in out:
            ctx.fail("time.duration", "missing", "add duration (s), or stages")
        if "output_every" not in out:
            ctx.fail("output.every", "missing", "add every (s) to output, or stages")
        if out["output_every"] > out["duration"]:
            ctx.fail("output.every", f"{out['output_every']:g} s is longer than time.duration",
                     "make output.every <= time.duration")
    elif "duration" in out:
        ctx.fail("time.duration", "given beside stages (each stage has its duration)", "remove time.duration")
    out.setdefault("duration", None)
    out.setdefault("output_every", None)
    out.pop("block_first", None)
    out.pop("lattice", None)
    return Scene(source=str(source), raw=data, **out)


def load_scene(path):
    """Load and validate a scene file; raises SceneError with a one-line message."""
    return scene_from_dict(read_yaml(path), source=str(path))
