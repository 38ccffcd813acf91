"""The LIGGGHTS input deck for a resolved 3D scene (``dimensions: 3``): LIGGGHTS' own axes (x along
the cut, y across, z up), no plane constraint; planes become two-triangle meshes large enough to
hold every element (one triangle each, engine_rules/planes.py), meshes are written out as STL, moving walls move with ``move/mesh linear``."""
import math

from engine_rules.planes import plane_inradius, plane_triangle

from .template import THERMO, contact_law, wall_gran

HEADER3 = """# written by liggghts_scripts from {name} (3D)
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
processors 1 1 1
region domain block {lo[0]!r} {hi[0]!r} {lo[1]!r} {hi[1]!r} {lo[2]!r} {hi[2]!r} units box
create_box {ntypes} domain
neighbor {skin!r} bin
neigh_modify delay 0
"""
FINAL_DUMP_3D = "id type x y z vx vy vz omegax omegay omegaz radius"
DUMP_FORMAT_3D = 'modify format "%d %d' + " %.17g" * 10 + '"'


def stl3(name, triangles):
    facets = "".join("facet normal 0 0 0\nouter loop\n" + "".join(f"vertex {v[0]!r} {v[1]!r} {v[2]!r}\n" for v in t)
                     + "endloop\nendfacet\n" for t in triangles)
    return f"solid {name}\n{facets}endsolid {name}\n"


def wall_meshes(scene, duration):
    """[(fix id, material, velocity, triangles)]: each wall entry as a mesh; a plane as one triangle
    that covers every element's reach and the run's travel (engine_rules/planes.py)."""
    parts = scene["particles"]
    rmax = max(p["r"] for p in parts)
    lo = [min(p[c] for p in parts) for c in "xyz"]
    hi = [max(p[c] for p in parts) for c in "xyz"]
    centre = [0.5 * (a + b) for a, b in zip(lo, hi)]
    out = []
    for k, w in enumerate(scene["walls"]):
        if w["kind"] == "plane":
            tris = [plane_triangle(w["point"], w["normal"], centre, plane_inradius(parts, w["velocity"], duration, rmax))]
        else:
            tris = w["triangles"]
        out.append((f"wall{k}", w["material"], w["velocity"], tris))
    return out


def _domain(scene, meshes, duration):
    parts = scene["particles"]
    rmax = max(p["r"] for p in parts)
    pts = [[p["x"], p["y"], p["z"]] for p in parts] + [v for _, _, vel, tris in meshes for t in tris for v in t]
    for _, _, vel, tris in meshes:          # where a moving wall goes
        pts += [[v[c] + vel[c] * duration for c in range(3)] for t in tris for v in t]
    pad = 10 * rmax
    return [min(q[c] for q in pts) - pad for c in range(3)], [max(q[c] for q in pts) + pad for c in range(3)]


def deck3(scene, types, table, dt, steps, every):
    """A 3D scene without stages, one run.  Returns {file name: text}."""
    parts = scene["particles"]
    rmax = max(p["r"] for p in parts)
    duration = steps * dt
    meshes = wall_meshes(scene, duration)
    lo, hi = _domain(scene, meshes, duration)
    lines = [HEADER3.format(name=scene["name"], lo=lo, hi=hi, ntypes=len(types), skin=0.5 * rmax)]
    lines += contact_law(types, table, dt)
    g = math.sqrt(sum(c * c for c in scene["gravity"]))
    if g > 0:
        gx, gy, gz = (c / g for c in scene["gravity"])
        lines.append(f"fix gravi all gravity {g!r} vector {gx!r} {gy!r} {gz!r}")
    for fix_id, mat, _, _ in meshes:
        lines.append(f"fix {fix_id} all mesh/surface file {fix_id}.stl type {types.index(mat) + 1}")
    if meshes:
        lines.append(wall_gran([fid for fid, _, _, _ in meshes]))
    for fix_id, _, vel, _ in meshes:
        if any(vel):
            lines.append(f"fix mv_{fix_id} all move/mesh mesh {fix_id} linear {vel[0]!r} {vel[1]!r} {vel[2]!r}")
    for p in parts:
        lines.append(f"create_atoms {types.index(p['material']) + 1} single {p['x']!r} {p['y']!r} {p['z']!r} units box")
    for k, p in enumerate(parts):
        rho = p["mass"] / (4.0 / 3.0 * math.pi * p["r"] ** 3)
        wx, wy, wz = p["omega"]
        lines.append(f"set atom {k + 1} diameter {2 * p['r']!r} density {rho!r} vx {p['vx']!r} vy {p['vy']!r} "
                     f"vz {p['vz']!r} omegax {wx!r} omegay {wy!r} omegaz {wz!r}")
    fixed = [k + 1 for k, p in enumerate(parts) if p["fixed"]]
    integrate = "all"
    if fixed:
        lines.append("group fixedatoms id " + " ".join(map(str, fixed)))
        lines.append("group freeatoms subtract all fixedatoms")
        lines.append("fix frz fixedatoms freeze")
        integrate = "freeatoms"
    lines.append(f"fix integr {integrate} nve/sphere")
    lines.append("compute rke all erotate/sphere")
    lines.append("compute cn all contact/atom")
    lines.append("compute ncont all reduce sum c_cn")
    gvec = scene["gravity"]
    lines.append(f"variable gpe atom -mass*({gvec[0]!r}*x+{gvec[1]!r}*y+{gvec[2]!r}*z)")
    lines.append("compute pe all reduce sum v_gpe")
    lines.append(f"thermo_style custom {THERMO}")
    lines.append("thermo_modify norm no lost error format float %.17g")
    lines.append(f"thermo {every}")
    lines.append(f"run {steps}")
    lines.append(f"write_dump all custom final.dump {FINAL_DUMP_3D} {DUMP_FORMAT_3D}")
    files = {f"{fid}.stl": stl3(fid, tris) for fid, _, _, tris in meshes}
    files["in.scene"] = "\n".join(lines) + "\n"
    return files
