"""The LIGGGHTS input deck for a resolved scene (quasi-2D: the scene's x-y plane is LIGGGHTS' x-z).

A staged scene (consolidation, form_links, settle, cutting) runs in one LIGGGHTS process, so contact
history carries over: where a stage depends on the state (which elements form the floor, where the
blade starts), the deck dumps the positions, runs ``python -m liggghts_scripts stage`` through
LIGGGHTS' ``shell`` command, and ``include``s the commands it writes.
"""
import math
import shlex

HEADER = """# written by liggghts_scripts from {name}
atom_style granular
atom_modify map array
boundary m f m
newton off
communicate single vel yes
units si
processors * 1 1
region domain block {xlo!r} {xhi!r} {ylo!r} {yhi!r} {zlo!r} {zhi!r} units box
create_box {ntypes} domain
neighbor {skin!r} bin
neigh_modify delay 0
"""

TABLES = ("kn", "kt", "gamman_abs", "gammat_abs", "coefficientFriction")
KEYS = ("kn", "ks", "eta_n", "eta_s", "mu")
WALL_MODEL = "model hooke/stiffness tangential history"
THERMO = "step time ke c_rke c_ncont c_pe"
DUMP_FORMAT = 'modify format "%d %d %.17g %.17g %.17g %.17g %.17g %.17g"'


def stl_rectangle(a, b, half_width):
    """Two triangles spanning the segment a-b (x, z) across y in [-w, w]."""
    (ax, az), (bx, bz) = a, b
    p = [(ax, -half_width, az), (bx, -half_width, bz), (bx, half_width, bz), (ax, half_width, az)]
    tri = [(p[0], p[1], p[2]), (p[0], p[2], p[3])]
    out = []
    for t in tri:
        out.append("facet normal 0 0 0\nouter loop\n" + "".join(
            f"vertex {v[0]!r} {v[1]!r} {v[2]!r}\n" for v in t) + "endloop\nendfacet\n")
    return out


def stl(name, segments, half_width):
    return f"solid {name}\n" + "".join(f for a, b in segments for f in stl_rectangle(a, b, half_width)) + \
        f"endsolid {name}\n"


def wall_gran(mesh_ids):
    """The one wall/gran fix (this build allows one with meshes): a stage that adds or removes a
    mesh replaces it, and the element-wall tangential history starts again."""
    return (f"fix wg all wall/gran {WALL_MODEL} mesh n_meshes {len(mesh_ids)} meshes {' '.join(mesh_ids)} "
            "absolute_damping on limitForce on")


def wall_groups(scene):
    """The static walls grouped by (tag, material), in order of appearance: one mesh each.  The
    blade is not among them: the cutting stage creates it where it starts."""
    groups = {}
    for w in scene["walls"]:
        if w.get("tag") == "blade":
            continue
        groups.setdefault((w.get("tag") or "wall", w["material"]), []).append((w["from"], w["to"]))
    return [(f"mesh_{tag}_{k}", tag, mat, segs) for k, ((tag, mat), segs) in enumerate(groups.items())]


def _domain(scene, rmax):
    parts = scene["particles"]
    walls = [w for w in scene["walls"] if w.get("tag") != "blade"]
    xs = [p["x"] for p in parts] + [c for w in walls for c in (w["from"][0], w["to"][0])]
    zs = [p["y"] for p in parts] + [c for w in walls for c in (w["from"][1], w["to"][1])]
    pad = 10 * rmax
    xlo, xhi, zlo, zhi = min(xs) - pad, max(xs) + pad, min(zs) - pad, max(zs) + pad
    bl, blk = scene.get("blade"), scene.get("block")
    if bl and blk:          # the blade's whole path: it starts left of the block and leaves it
        x0, L = blk["origin"][0], blk["size"][0]
        xlo = min(xlo, x0 - 0.5 * L - bl["start_gap"] - bl["thickness"] - pad)
        xhi = max(xhi, x0 + 2.2 * L + bl["start_gap"] + bl["thickness"] + pad)
        zhi = max(zhi, blk["origin"][1] + blk["size"][1] + bl["height"] + pad)
    return xlo, xhi, zlo, zhi


def contact_law(types, table, dt):
    """The contact law's lines: the per-type-pair tables (hooke/stiffness, absolute damping), the
    pair style and the time step (2D and 3D decks alike)."""
    n = len(types)
    lines = []
    for fix_id, name, key in zip(("m1", "m2", "m3", "m4", "m5"), TABLES, KEYS):
        vals = " ".join(repr(table[(a, b)][key]) for a in types for b in types)
        lines.append(f"fix {fix_id} all property/global {name} peratomtypepair {n} {vals}")
    lines.append("pair_style gran model hooke/stiffness tangential history absolute_damping on limitForce on")
    lines.append("pair_coeff * *")
    lines.append(f"timestep {dt!r}")
    return lines


def _common(scene, types, table, dt, rmax, meshes):
    """Box, laws, gravity, static walls, elements, integration and thermo (a list of lines)."""
    parts = scene["particles"]
    xlo, xhi, zlo, zhi = _domain(scene, rmax)
    lines = [HEADER.format(name=scene["name"], xlo=xlo, xhi=xhi, ylo=-4 * rmax, yhi=4 * rmax, zlo=zlo,
                           zhi=zhi, ntypes=len(types), skin=0.5 * rmax)]
    lines += contact_law(types, table, dt)
    gx, gy = scene["gravity"]
    g = math.hypot(gx, gy)
    if g > 0:
        lines.append(f"fix gravi all gravity {g!r} vector {gx / g!r} 0.0 {gy / g!r}")
    for fix_id, tag, mat, _ in meshes:
        lines.append(f"fix {fix_id} all mesh/surface file {fix_id}.stl type {types.index(mat) + 1}")
    if meshes:
        lines.append(wall_gran([fid for fid, _, _, _ in meshes]))
    for p in parts:
        lines.append(f"create_atoms {types.index(p['material']) + 1} single {p['x']!r} 0.0 {p['y']!r} units box")
    for k, p in enumerate(parts):
        rho = p["mass"] / (4.0 / 3.0 * math.pi * p["r"] ** 3)
        lines.append(f"set atom {k + 1} diameter {2 * p['r']!r} density {rho!r} vx {p['vx']!r} vz {p['vy']!r} "
                     f"omegay {-p['omega']!r}")
    fixed = [k + 1 for k, p in enumerate(parts) if p["fixed"]]
    if fixed:
        lines.append("group fixedatoms id " + " ".join(map(str, fixed)))
        lines.append("group freeatoms subtract all fixedatoms")
        lines.append("fix frz fixedatoms freeze")
        integrate = "freeatoms"
    else:
        integrate = "all"
    lines.append("fix 2d all planeforce 0 1 0")
    lines.append(f"fix integr {integrate} nve/sphere")
    lines.append("compute rke all erotate/sphere")
    lines.append("compute cn all contact/atom")
    lines.append("compute ncont all reduce sum c_cn")
    lines.append(f"variable gpe atom -mass*({gx!r}*x+{gy!r}*z)")
    lines.append("compute pe all reduce sum v_gpe")
    lines.append(f"thermo_style custom {THERMO}")
    lines.append("thermo_modify norm no lost error format float %.17g")
    return lines


def _final_dump(lines, name):
    lines.append(f"write_dump all custom {name} id type x z vx vz omegay radius {DUMP_FORMAT}")


def deck(scene, types, table, dt, steps, every):
    """A scene without stages: one run.  Returns {file name: text}."""
    rmax = max(p["r"] for p in scene["particles"])
    meshes = wall_groups(scene)
    lines = _common(scene, types, table, dt, rmax, meshes)
    lines.append(f"thermo {every}")
    lines.append(f"run {steps}")
    _final_dump(lines, "final.dump")
    files = {f"{fid}.stl": stl(fid, segs, 3 * rmax) for fid, _, _, segs in meshes}
    files["in.scene"] = "\n".join(lines) + "\n"
    return files


def staged_deck(scene, types, table, dt, stages, python, scene_json):
    """A staged scene in one process.  ``stages``: [(kind, steps, every)] (steps 0 for form_links);
    ``python`` and ``scene_json`` are what the shell command runs.  Returns {file name: text}."""
    rmax = max(p["r"] for p in scene["particles"])
    meshes = wall_groups(scene)
    lines = _common(scene, types, table, dt, rmax, meshes)
    for k, (kind, steps, every) in enumerate(stages):
        lines.append(f"# stage {k}: {kind}")
        if kind in ("form_links", "cutting"):
            lines.append(f"write_dump all custom stage{k}.dump id type x z vx vz omegay radius {DUMP_FORMAT}")
            # through stage.sh: LIGGGHTS' shell hands its words to system() unquoted
            lines.append(f"shell sh stage.sh {kind} stage{k}.dump {k} > stage{k}.in")
            lines.append(f"include stage{k}.in")
        if steps:
            lines.append(f"thermo {every}")
            lines.append(f"run {steps}")
        if kind == "cutting" and k < len(stages) - 1:
            lines.append("unfix mvblade")           # the blade stops where the cut ends
    _final_dump(lines, "final.dump")
    files = {f"{fid}.stl": stl(fid, segs, 3 * rmax) for fid, _, _, segs in meshes}
    files["in.scene"] = "\n".join(lines) + "\n"
    files["stage.sh"] = (f"# stage.sh KIND DUMP INDEX: the commands of a state-dependent stage\n"
                         f"exec {shlex.quote(python)} -m liggghts_scripts stage \"$1\" \"$2\" "
                         f"{shlex.quote(scene_json)} \"$3\"\n")
    return files


def live_meshes(scene, index):
    """The static meshes in use when stage ``index`` starts (container sides go at a form_links
    stage that removes them)."""
    gone = any(st["kind"] == "form_links" and st.get("remove_container_sides", True)
               for st in scene["stages"][:index])
    return [fid for fid, tag, _, _ in wall_groups(scene) if not (gone and tag == "container_side")]


def base_commands(scene, index, base_ids):
    """form_links for a cohesionless scene: the floor's elements fixed at rest, the container sides
    removed (no links: LIGGGHTS runs only scenes without tension)."""
    out = []
    if base_ids:        # at rest and out of the integration (a freeze fix would not zero the
        # forces of wall/gran fixes defined after it: the floor would push the base up)
        moving = "freeatoms" if any(p["fixed"] for p in scene["particles"]) else "all"
        out.append("group base id " + " ".join(str(k + 1) for k in base_ids))
        out.append("velocity base set 0.0 0.0 0.0")
        out.append("set group base omegax 0.0 omegay 0.0 omegaz 0.0")
        out.append(f"group mobile subtract {moving} base")
        out.append("unfix integr")
        out.append("fix integr mobile nve/sphere")
    before, after = live_meshes(scene, index), live_meshes(scene, index + 1)
    if after != before:
        out.append("unfix wg")
        out.extend(f"unfix {fid}" for fid in before if fid not in after)
        if after:
            out.append(wall_gran(after))
    return out


def blade_commands(scene, index, blade_type, speed):
    """The cutting stage: the blade mesh (blade.stl, written by the stage helper), its contacts,
    its motion, and the running mean of its force (the adapter turns it into interval means)."""
    meshes = live_meshes(scene, index)
    return [f"fix blade all mesh/surface/stress file blade.stl type {blade_type}"] + \
        (["unfix wg"] if meshes else []) + \
        [wall_gran(meshes + ["blade"]),
         f"fix mvblade all move/mesh mesh blade linear {speed!r} 0.0 0.0",
         "fix bladeF all ave/time 1 1 1 f_blade[1] f_blade[3] ave running",
         f"thermo_style custom {THERMO} f_bladeF[1] f_bladeF[2]",
         "thermo_modify norm no lost error format float %.17g"]
