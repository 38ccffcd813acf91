"""The 3D scene file (``dimensions: 3``): the 2D file's sections with a third axis.

Particles ``{x, y, z, r, material, vx, vy, vz, omega: [wx, wy, wz], fixed}``; gravity ``[gx, gy,
gz]``; walls ``{kind: plane, point, normal, material, velocity}`` (one-sided, the normal into the
soil) and ``{kind: mesh, file: PATH.stl, material, velocity}`` (a triangle mesh read with meshio,
its path relative to the scene file; one contact per element per mesh).  Axes: x along the cut, y
across, z up.  The mass model is the solid sphere.  The 2D sections that carry over (time, output,
materials, pairs, links, integrator, tangential, neighbor, checks) are parsed by 2D's own parsers;
a ``block`` is an FCC lattice (jittered or not) in a container of planes; a ``blade`` is the 2D
tine's side view extruded across y (``builders.blade_prism``); ``roots`` are vertical straight roots
of the block's own sites (``builders.fcc_roots``); ``stages`` are 2D's.
"""
import math
import warnings
from pathlib import Path

import numpy as np

from .. import builders, scene_keys as K
from ..kernel3d.state import PLANE, TRIANGLE
from .checks import Checks, MIN_WALL_LENGTH, check_stages_or_time, material_ref, parse_sections
from . import checks as limits
from .model3d import Scene3
from .blade import blade_info, check_blade_shape
from .block import check_jitter_pair, parse_jitter, parse_poured
from .roots import parse_roots3
from .sections import (particle_common, parse_checks, parse_integrator, parse_links, parse_materials, parse_name,
                       parse_neighbor, parse_output, parse_pairs, parse_stages, parse_tangential, parse_time)

PARTICLE_KEYS_3D = K.names(K.PARTICLE_3D)
NOT_YET_3D = tuple(s.name for s in K.SECTIONS if s.name not in K.SECTIONS_3D)
MIN_TRIANGLE_AREA = MIN_WALL_LENGTH ** 2


def vector3(ctx, value, key):
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        ctx.fail(key, f"must be a triple [x, y, z], got {value!r}"
                 + (" (a 2D pair: this scene has dimensions: 3)" if isinstance(value, (list, tuple))
                    and len(value) == 2 else ""), "write [x, y, z] in SI units (z up)")
    return [ctx.number(v, f"{key}[{c}]") for c, v in enumerate(value)]


def parse_mass3(v, ctx, out):
    ctx.mapping(v, "mass", ("model",), ("model",))
    if v["model"] != "sphere":
        ctx.fail("mass.model", f"{v['model']!r}: a 3D element is a solid sphere", "write model: sphere or leave mass out")


def parse_gravity3(v, ctx, out):
    out["gravity"] = np.array(vector3(ctx, v, "gravity"))


def parse_particles3(v, ctx, out):
    if not isinstance(v, list):
        ctx.fail("particles", "must be a list", "list elements as {x, y, z, r, material}")
    n = len(v)
    if n > limits.MAX_ELEMENTS:
        ctx.fail("particles", f"{n} elements is more than one run takes ({limits.MAX_ELEMENTS})", "split the scene")
    xyz = np.zeros((n, 3))
    r = np.zeros(n)
    vel = np.zeros((n, 3))
    om = np.zeros((n, 3))
    mat = np.zeros(n, np.int32)
    fixed = np.zeros(n, bool)
    for k, p in enumerate(v):
        key = f"particles[{k}]"
        if isinstance(p, dict) and "theta" in p:
            ctx.fail(f"{key}.theta", "a 2D key in a 3D scene (spheres carry no orientation)", "remove theta")
        ctx.mapping(p, key, PARTICLE_KEYS_3D, K.required(K.PARTICLE_3D))
        for c, name in enumerate("xyz"):
            xyz[k, c] = ctx.number(p[name], f"{key}.{name}")
            if f"v{name}" in p:
                vel[k, c] = ctx.number(p[f"v{name}"], f"{key}.v{name}")
        if "omega" in p:
            if not isinstance(p["omega"], (list, tuple)):
                ctx.fail(f"{key}.omega", f"a 2D spin {p['omega']!r} in a 3D scene",
                         "write omega: [wx, wy, wz] (rad/s; a 2D spin w in the x-z plane is [0, -w, 0])")
            om[k] = vector3(ctx, p["omega"], f"{key}.omega")
        r[k], mat[k], fixed[k] = particle_common(p, key, ctx, out)
    out.update(x=xyz[:, 0].copy(), y=xyz[:, 1].copy(), z=xyz[:, 2].copy(), r=r, vel=vel, omega=om,
               material=mat, fixed=fixed)


def read_mesh(path, ctx, key):
    """The triangles (T, 3, 3) of a mesh file, through meshio (STL, OBJ, PLY, VTK, ...)."""
    import meshio
    if not path.is_file():
        ctx.fail(f"{key}.file", f"{path} does not exist", "give the mesh's path relative to the scene file")
    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):    # meshio probes an ASCII STL as binary
            warnings.simplefilter("ignore", RuntimeWarning)
            mesh = meshio.read(str(path))
    except Exception as exc:          # meshio raises its own ReadError, and ValueError/KeyError on bad bytes
        ctx.fail(f"{key}.file", f"{path} cannot be read as a mesh ({type(exc).__name__}: "
                 f"{str(exc).splitlines()[0] if str(exc) else ''})", "give an STL (ASCII or binary) or another "
                 "format meshio reads")
    tris = [blk.data for blk in mesh.cells if blk.type == "triangle"]
    if not tris:
        ctx.fail(f"{key}.file", f"{path} holds no triangles", "export the tool's surface as a triangle mesh")
    pts = np.asarray(mesh.points, float)
    if pts.shape[1] == 2:
        pts = np.column_stack([pts, np.zeros(len(pts))])
    tri = pts[np.concatenate(tris)]
    if not np.isfinite(tri).all():
        ctx.fail(f"{key}.file", f"{path} has non-finite vertices", "export the mesh again")
    return tri


def parse_walls3(v, ctx, out):
    if not isinstance(v, list):
        ctx.fail("walls", "must be a list", "list walls as {kind: plane, point, normal, material} or "
                 "{kind: mesh, file, material}")
    kind, a, b, c, nrm, vel, mat, body, names, tags = [], [], [], [], [], [], [], [], [], []
    base = Path(out.get("_source_dir", "."))
    for k, w in enumerate(v):
        key = f"walls[{k}]"
        if isinstance(w, dict) and ("from" in w or "to" in w):
            ctx.fail(key, "a 2D segment {from, to} in a 3D scene",
                     "use {kind: plane, point: [x, y, z], normal: [nx, ny, nz], material} or {kind: mesh, file}")
        if not isinstance(w, dict) or w.get("kind") not in ("plane", "mesh"):
            ctx.fail(f"{key}.kind", f"must be plane or mesh, got {w.get('kind') if isinstance(w, dict) else w!r}",
                     "write kind: plane or kind: mesh")
        table = K.PLANE if w["kind"] == "plane" else K.MESH
        ctx.mapping(w, key, K.names(table), K.required(table))
        m = material_ref(w["material"], f"{key}.material", ctx, out)
        if out["materials"][w["material"]].get("kt", 0.0) > 0.0:
            ctx.fail(f"materials.{w['material']}.kt", "a wall material carries no tension",
                     "remove kt (element-wall contacts have no tensile link)")
        v3 = np.array(vector3(ctx, w["velocity"], f"{key}.velocity")) if "velocity" in w else np.zeros(3)
        if w["kind"] == "plane":
            p = np.array(vector3(ctx, w["point"], f"{key}.point"))
            n = np.array(vector3(ctx, w["normal"], f"{key}.normal"))
            length = float(np.linalg.norm(n))
            if not length > 0.0 or not math.isfinite(length):
                ctx.fail(f"{key}.normal", "has zero length", "give the plane's normal, pointing into the soil")
            kind.append(PLANE)
            a.append(p)
            b.append(p)
            c.append(p)
            nrm.append(n / length)
            vel.append(v3)
            mat.append(m)
            body.append(k)
            tags.append("")
            names.append(f"{key} (plane)")
            continue
        if not isinstance(w["file"], str) or not w["file"].strip():
            ctx.fail(f"{key}.file", f"must be a path, got {w['file']!r}", "give the mesh file's path (STL)")
        tri = read_mesh(base / w["file"], ctx, key)
        cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        area2 = np.linalg.norm(cross, axis=1)
        scale = np.ptp(tri.reshape(-1, 3), axis=0).max()
        bad = ~(area2 > max(2 * MIN_TRIANGLE_AREA, 1e-12 * scale * scale))
        if bad.any():
            t = int(np.argmax(bad))
            ctx.fail(f"{key}.file", f"triangle {t} of {w['file']} is degenerate (area {0.5 * area2[t]:.3g} m^2: "
                     "its vertices are on a line)", "repair the mesh (remove zero-area triangles)")
        for t in range(len(tri)):
            kind.append(TRIANGLE)
            a.append(tri[t, 0])
            b.append(tri[t, 1])
            c.append(tri[t, 2])
            nrm.append(cross[t] / area2[t])
            vel.append(v3)
            mat.append(m)
            body.append(k)
            tags.append("")
        names.append(f"{key} (mesh {w['file']}, {len(tri)} triangles)")
    W = len(kind)
    arr = lambda x: np.array(x, float).reshape(W, 3)
    out.update(face_kind=np.array(kind, np.uint8), face_a=arr(a), face_b=arr(b), face_c=arr(c),
               face_normal=arr(nrm), face_vel=arr(vel), wall_material=np.array(mat, np.int32),
               face_body=np.array(body, np.int64), wall_names=names, wall_tag=tags)


def fcc_block3(v, ctx, info, origin, size, radius, out):
    """The FCC lattice's spheres, jittered when the block asks (seed and jitter together)."""
    if "polydispersity" in v:
        ctx.fail("block.polydispersity", "only a poured block has it", "remove it or use packing: poured")
    x, y, z, r = builders.fcc_block(origin, size, radius)
    out["lattice3"] = (x, y, z, radius)        # the sites before any jitter: roots are chosen on them
    check_jitter_pair(v, ctx, "an FCC block")
    jitter = parse_jitter(v, ctx, info)
    if jitter:
        x, y, z, r = builders.jitter_block3(x, y, z, r, *jitter)
    return x, y, z, r


def poured_block3(v, ctx, info, origin, size, radius):
    """A poured block's spheres on a loose grid rising above the block (the consolidation rains them
    into the container), radii uniform in r (1 +- polydispersity), seeded."""
    poly, seed = parse_poured(v, ctx, info, "fcc")
    return builders.poured_block3(origin, size, radius, poly, seed)


def parse_block3(v, ctx, out):
    """A 3D block: an FCC lattice filling a box (jittered or not) or a poured block, and its
    container of planes."""
    ctx.mapping(v, "block", K.names(K.BLOCK_3D), K.required(K.BLOCK_3D))
    if v["packing"] not in ("fcc", "poured"):
        ctx.fail("block.packing", f"{v['packing']!r} is not a 3D packing", "use fcc or poured")
    origin = vector3(ctx, v.get("origin", [0.0, 0.0, 0.0]), "block.origin")
    size = vector3(ctx, v["size"], "block.size")
    radius = ctx.number(v["radius"], "block.radius", 0.0, strict=True)
    if min(size) < 2.0 * radius:
        ctx.fail("block.size", f"{size} m holds no sphere of radius {radius:g} m",
                 "give a size of several element diameters, or a smaller radius")
    mat = material_ref(v["material"], "block.material", ctx, out)
    if "density" not in out["materials"][v["material"]]:
        ctx.fail(f"materials.{v['material']}.density", "missing: free elements need a density", "add density (kg/m^3)")
    a = 2.0 * math.sqrt(2.0) * radius
    count = 4.0 * np.prod([s_ / a + 2.0 for s_ in size])
    if not count <= limits.MAX_ELEMENTS:
        ctx.fail("block", f"would make {count:.3g} spheres, more than one run takes ({limits.MAX_ELEMENTS})",
                 "give a smaller block or a larger radius")
    info = {"packing": v["packing"], "origin": origin, "size": size, "radius": radius, "material": v["material"]}
    if v["packing"] == "poured":
        x, y, z, r = poured_block3(v, ctx, info, origin, size, radius)
    else:
        x, y, z, r = fcc_block3(v, ctx, info, origin, size, radius, out)
    n0 = len(out["r"])
    out["x"] = np.concatenate([out["x"], x])
    out["y"] = np.concatenate([out["y"], y])
    out["z"] = np.concatenate([out["z"], z])
    out["r"] = np.concatenate([out["r"], r])
    out["vel"] = np.vstack([out["vel"], np.zeros((len(x), 3))])
    out["omega"] = np.vstack([out["omega"], np.zeros((len(x), 3))])
    out["material"] = np.concatenate([out["material"], np.full(len(x), mat, np.int32)])
    out["fixed"] = np.concatenate([out["fixed"], np.zeros(len(x), bool)])
    info["elements"] = [n0, len(out["r"])]
    fb = v.get("fixed_base", False)
    if not isinstance(fb, bool):
        ctx.fail("block.fixed_base", f"must be true or false, got {fb!r}", "write fixed_base: true")
    info["fixed_base"] = fb
    if "container" in v:
        c = ctx.mapping(v["container"], "block.container", K.names(K.CONTAINER_3D), K.required(K.CONTAINER_3D))
        mats = {}
        for role in ("material", "across"):
            name = c.get(role, c["material"])
            mats[role] = material_ref(name, f"block.container.{role}", ctx, out)
            if out["materials"][name].get("kt", 0.0) > 0.0:
                ctx.fail(f"materials.{name}.kt", "a wall material carries no tension", "remove kt")
        for point, normal, tag in builders.container_planes(origin, size):
            add_face3(out, PLANE, (point, point, point), normal, mats["across" if tag == "container_across" else
                                                                      "material"], tag,
                      f"block.container ({tag} plane {len(out['wall_names'])})")
        info["container"] = {"material": c["material"], "across": c.get("across", c["material"])}
    out["block"] = info


def add_face3(out, kind, corners, normal, material, tag, name=None, body=None):
    """Append one face (a plane: its point three times) to the scene's face arrays; a new wall
    entry named ``name``, or a face of the entry ``body``."""
    if body is None:
        body = len(out["wall_names"])
        out["wall_names"].append(name)
    out["face_kind"] = np.append(out["face_kind"], np.uint8(kind))
    for key, val in zip(("face_a", "face_b", "face_c"), corners):
        out[key] = np.vstack([out[key], np.array(val, float)[None]])
    out["face_normal"] = np.vstack([out["face_normal"], np.array(normal, float)[None]])
    out["face_vel"] = np.vstack([out["face_vel"], np.zeros((1, 3))])
    out["wall_material"] = np.append(out["wall_material"], np.int32(material))
    out["face_body"] = np.append(out["face_body"], body)
    out["wall_tag"].append(tag)
    return body


def parse_blade3(v, ctx, out):
    """The 3D blade: the 2D tine's outline extruded across the block (one body of triangles),
    laid at the block's top for now (the cutting stage places it on the consolidated surface)."""
    if "block" not in out:
        ctx.fail("blade", "needs a block to cut", "add a block section")
    ctx.mapping(v, "blade", K.names(K.BLADE_3D), K.required(K.BLADE_3D))
    mat = material_ref(v["material"], "blade.material", ctx, out)
    if out["materials"][v["material"]].get("kt", 0.0) > 0:
        ctx.fail(f"materials.{v['material']}.kt", "a wall material carries no tension", "remove kt")
    blk = out["block"]
    across = blk["size"][1]
    info = blade_info(v, ctx)
    info.update(width=ctx.number(v.get("width", across), "blade.width", 0.0, strict=True), contacts="body")
    if info["width"] > across * (1.0 + 1e-9):
        ctx.fail("blade.width", f"{info['width']:g} m is wider than the block ({across:g} m)",
                 f"give a width up to {across:g} m (the block's width: a plane-strain blade)")
    check_blade_shape(info, ctx, blk["size"][2])
    mid = blk["origin"][1] + 0.5 * across
    info["y"] = [mid - 0.5 * info["width"], mid + 0.5 * info["width"]]
    info["ends"] = info["width"] < across * (1.0 - 1e-9)
    tris = blade_triangles(info, blk["origin"][0] - info["start_gap"], blk["origin"][2] + blk["size"][2] - info["depth"])
    body = None
    for t in tris:
        nrm = np.cross(t[1] - t[0], t[2] - t[0])
        body = add_face3(out, TRIANGLE, t, nrm / np.linalg.norm(nrm), mat, "blade",
                         f"blade ({len(tris)} triangles)" if body is None else None, body)
    out["blade"] = info


def blade_triangles(info, front_x, tip_z):
    """The blade's triangles with its front face at front_x and its tip at tip_z."""
    return builders.blade_prism(front_x, tip_z, info["thickness"], info["tip_angle"], info["height"], info["bevel"],
                                info["y"][0], info["y"][1], info["ends"])


SECTIONS_3D = {         # the order of scene_keys.SECTIONS_3D (a test holds them equal)
    "name": (parse_name, True),
    "dimensions": (lambda v, ctx, out: None, True),
    "mass": (parse_mass3, False),
    "gravity": (parse_gravity3, False),
    "time": (parse_time, True),
    "output": (parse_output, False),
    "materials": (parse_materials, True),
    "particles": (parse_particles3, False),
    "walls": (parse_walls3, False),
    "block": (parse_block3, False),
    "roots": (parse_roots3, False),
    "blade": (parse_blade3, False),
    "pairs": (parse_pairs, False),
    "links": (parse_links, False),
    "integrator": (parse_integrator, False),
    "tangential": (parse_tangential, False),
    "neighbor": (parse_neighbor, False),
    "checks": (parse_checks, False),
    "stages": (parse_stages, False),
}


def scene3_from_dict(data, source="<dict>"):
    """Validate a 3D scene given as a dict."""
    ctx = Checks(source)
    for key in data:
        if key in NOT_YET_3D:
            ctx.fail(key, "is a 2D section the 3D engine does not have yet",
                     "list the particles and walls of a 3D scene (generators come with the 3D scenes)")
        if key not in SECTIONS_3D:
            ctx.fail(str(key), "unknown key", f"use one of: {', '.join(SECTIONS_3D)}")
    out = {"gravity": np.zeros(3), "_source_dir": str(Path(source).parent), "wall_tag": []}
    parse_sections(SECTIONS_3D, data, ctx, out, "docs/scene_reference.md")
    check_stages_or_time(out, ctx)
    out.pop("_source_dir")
    out.pop("lattice3", None)
    for k in ("thickness", "mass_model", "initial_links"):
        out.pop(k, None)
    return Scene3(source=str(source), raw=data, **out)
