"""The sections that generate nothing: the scene's name, mass model, gravity, time, output,
materials, listed particles and walls, pair overrides, links, integrator, tangential options,
neighbour list, checks and stages."""
import math

import numpy as np

from .. import scene_keys as K
from ..laws import ALWAYS, LAWS
from . import checks as limits
from .checks import MAX_CD, MIN_WALL_LENGTH, material_ref
from .model import MASS_MODELS

MATERIAL_KEYS = K.names(K.MATERIAL)
PARTICLE_KEYS = K.names(K.PARTICLE)


# the keys every material gives: those the laws every contact runs require (laws.LAWS)
ALWAYS_REQUIRED = tuple(dict.fromkeys(k for law in ALWAYS for k in LAWS[law].required))
# an optional law is switched on by its first required key > 0 (kt: tension, kr: rolling, fs_max: a bond)
SWITCHES = {law: LAWS[law].required[0] for law in LAWS if law not in ALWAYS}
UNITS = {k.name: k.unit for k in K.MATERIAL}


def check_law_keys(vals, key, ctx):
    """A material's keys against the laws' registry: a key of an optional law needs the key that
    switches the law on (> 0), and a law switched on needs every key it requires (a required key that
    switches another law must switch it on: a bond needs a link)."""
    for law, switch in SWITCHES.items():
        named = [k for k in LAWS[law].keys if k in vals and k != switch]
        if vals.get(switch, 0.0) <= 0.0:
            if named:
                ctx.fail(f"{key}.{named[0]}", f"given without {switch} (a key of {law}, which {switch} > 0 "
                         "switches on)", f"add {switch} ({UNITS[switch]}) or remove {named[0]}")
            continue
        for k in LAWS[law].required[1:]:
            if k not in vals or (k in SWITCHES.values() and vals[k] <= 0.0):
                ctx.fail(f"{key}.{k}", f"missing: {switch} switches on {law}, which needs {k} too",
                         f"add {k}" + (f" ({UNITS[k]})" if UNITS[k] and UNITS[k] != "-" else "")
                         + (" (the paper uses 0.125)" if k == "cd" else ""))


def parse_name(v, ctx, out):
    if not isinstance(v, str) or not v.strip():
        ctx.fail("name", "must be a non-empty string", "name the scene")
    out["name"] = v


def parse_mass(v, ctx, out):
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


def parse_gravity(v, ctx, out):
    out["gravity"] = np.array(ctx.vector2(v, "gravity"))


def parse_time(v, ctx, out):
    ctx.mapping(v, "time", K.names(K.BY_NAME["time"].keys), ("dt",))
    if v["dt"] == "auto":
        out["dt"] = "auto"
    else:
        if isinstance(v["dt"], str):
            ctx.fail("time.dt", f"must be a number or \"auto\", got {v['dt']!r}", "write dt: auto or a step in s")
        out["dt"] = ctx.number(v["dt"], "time.dt", 0.0, strict=True)
    if "duration" in v:
        out["duration"] = ctx.number(v["duration"], "time.duration", 0.0, strict=True)


def parse_output(v, ctx, out):
    ctx.mapping(v, "output", K.names(K.BY_NAME["output"].keys))
    if "every" in v:
        out["output_every"] = ctx.number(v["every"], "output.every", 0.0, strict=True)
    if "snapshot_every" in v:
        out["snapshot_every"] = ctx.number(v["snapshot_every"], "output.snapshot_every", 0.0, strict=True)


def parse_materials(v, ctx, out):
    if not isinstance(v, dict) or not v:
        ctx.fail("materials", "must be a non-empty mapping of name -> parameters", "define at least one material")
    mats = {}
    for name, m in v.items():
        key = f"materials.{name}"
        ctx.mapping(m, key, MATERIAL_KEYS, ALWAYS_REQUIRED)
        vals = {}
        for k, val in m.items():
            if k in ("eta_t", "ft_max", "fs_max"):
                vals[k] = ctx.number(val, f"{key}.{k}", 0.0, strict=True, allow_inf=True)
            elif k in ("kn", "density"):
                vals[k] = ctx.number(val, f"{key}.{k}", 0.0, strict=True)
            else:
                vals[k] = ctx.number(val, f"{key}.{k}", 0.0)
        if vals.get("cd", 0.0) > MAX_CD:
            ctx.fail(f"{key}.cd", f"{vals['cd']:g} lets a link reach {vals['cd']:g} (r_i + r_j) past contact",
                     f"give cd <= {MAX_CD:g} (the paper sweeps 0.04-0.16)")
        check_law_keys(vals, key, ctx)
        mats[str(name)] = vals
    out["materials"] = mats
    out["material_names"] = list(mats)


def particle_common(p, key, ctx, out):
    """(radius, material index, fixed) of a listed element, 2D or 3D: r > 0, a known material, fixed
    a bool, and a free element's material has a density."""
    r = ctx.number(p["r"], f"{key}.r", 0.0, strict=True)
    mat = material_ref(p["material"], f"{key}.material", ctx, out)
    fixed = False
    if "fixed" in p:
        if not isinstance(p["fixed"], bool):
            ctx.fail(f"{key}.fixed", f"must be true or false, got {p['fixed']!r}", "write fixed: true")
        fixed = p["fixed"]
    if not fixed and "density" not in out["materials"][p["material"]]:
        ctx.fail(f"materials.{p['material']}.density", "missing: free elements need a density",
                 "add density (kg/m^3)")
    return r, mat, fixed


def parse_particles(v, ctx, out):
    if not isinstance(v, list):
        ctx.fail("particles", "must be a list", "list elements as {x, y, r, material}")
    n = len(v)
    if n > limits.MAX_ELEMENTS:
        ctx.fail("particles", f"{n} elements is more than one run takes ({limits.MAX_ELEMENTS})", "split the scene")
    cols = {k: np.zeros(n) for k in ("x", "y", "r", "vx", "vy", "omega")}
    mat = np.zeros(n, np.int32)
    fixed = np.zeros(n, bool)
    for k, p in enumerate(v):
        key = f"particles[{k}]"
        ctx.mapping(p, key, PARTICLE_KEYS, ("x", "y", "r", "material"))
        for c in ("x", "y", "vx", "vy", "omega"):
            if c in p:
                cols[c][k] = ctx.number(p[c], f"{key}.{c}")
        cols["r"][k], mat[k], fixed[k] = particle_common(p, key, ctx, out)
    out.update(x=cols["x"], y=cols["y"], r=cols["r"], vx=cols["vx"], vy=cols["vy"],
               omega=cols["omega"], material=mat, fixed=fixed)


def parse_walls(v, ctx, out):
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
        mat[k] = material_ref(w["material"], f"{key}.material", ctx, out)
        if out["materials"][w["material"]].get("kt", 0.0) > 0.0:
            ctx.fail(f"materials.{w['material']}.kt", "a wall material carries no tension",
                     "remove kt (element-wall contacts have no tensile link)")
    out.update(wall_a=a, wall_b=b, wall_vel=np.zeros_like(a), wall_material=mat, wall_tag=[""] * len(v),
               wall_body=bodies)


STAGE_KINDS = {kind: K.names(keys) for kind, keys in K.STAGES.items()}


def parse_stages(v, ctx, out):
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


def parse_pairs(v, ctx, out):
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
            material_ref(m, f"{key}.materials", ctx, out)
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


def parse_links(v, ctx, out):
    ctx.mapping(v, "links", K.names(K.BY_NAME["links"].keys))
    for key in ("relink", "form_on_contact"):
        if key in v:
            if not isinstance(v[key], bool):
                ctx.fail(f"links.{key}", f"must be true or false, got {v[key]!r}", f"write {key}: true")
            out[key] = v[key]


def parse_integrator(v, ctx, out):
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


def parse_tangential(v, ctx, out):
    ctx.mapping(v, "tangential", tuple(TANGENTIAL_OPTIONS))
    for key, (allowed, fix) in TANGENTIAL_OPTIONS.items():
        if key in v:
            if v[key] not in allowed:
                ctx.fail(f"tangential.{key}", f"{v[key]!r} is not known", fix)
            out[key] = v[key]


def parse_neighbor(v, ctx, out):
    ctx.mapping(v, "neighbor", K.names(K.BY_NAME["neighbor"].keys))
    if "skin" in v:
        out["skin"] = ctx.number(v["skin"], "neighbor.skin", 0.0, strict=True)


def parse_checks(v, ctx, out):
    ctx.mapping(v, "checks", K.names(K.BY_NAME["checks"].keys))
    if "initial_overlap_tolerance" in v:
        out["initial_overlap_tolerance"] = ctx.number(
            v["initial_overlap_tolerance"], "checks.initial_overlap_tolerance", 0.0)
