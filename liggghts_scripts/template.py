"""The LIGGGHTS input deck for a resolved scene (quasi-2D: the scene's x-y plane is LIGGGHTS' x-z)."""
import math

HEADER = """# written by liggghts_scripts from {name}
atom_style granular
atom_modify map array
boundary f f f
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


def deck(scene, types, table, wall_files, dt, steps, every, out_prefix):
    parts = scene["particles"]
    rmax = max(p["r"] for p in parts)
    xs = [p["x"] for p in parts] + [c for w in scene["walls"] for c in (w["from"][0], w["to"][0])]
    zs = [p["y"] for p in parts] + [c for w in scene["walls"] for c in (w["from"][1], w["to"][1])]
    pad = 10 * rmax
    lines = [HEADER.format(name=scene["name"], xlo=min(xs) - pad, xhi=max(xs) + pad, ylo=-4 * rmax,
                           yhi=4 * rmax, zlo=min(zs) - pad, zhi=max(zs) + pad, ntypes=len(types),
                           skin=0.5 * rmax)]
    n = len(types)
    for fix_id, name, key in zip(("m1", "m2", "m3", "m4", "m5"), TABLES, KEYS):
        vals = " ".join(repr(table[(a, b)][key]) for a in types for b in types)
        lines.append(f"fix {fix_id} all property/global {name} peratomtypepair {n} {vals}")
    lines.append("pair_style gran model hooke/stiffness tangential history absolute_damping on limitForce on")
    lines.append("pair_coeff * *")
    lines.append(f"timestep {dt!r}")
    gx, gy = scene["gravity"]
    g = math.hypot(gx, gy)
    if g > 0:
        lines.append(f"fix gravi all gravity {g!r} vector {gx / g!r} 0.0 {gy / g!r}")
    meshes = []
    for k, (fname, mat) in enumerate(wall_files):
        lines.append(f"fix wall{k} all mesh/surface file {fname} type {types.index(mat) + 1}")
        meshes.append(f"wall{k}")
    if meshes:
        lines.append(f"fix walls all wall/gran model hooke/stiffness tangential history mesh n_meshes "
                     f"{len(meshes)} meshes {' '.join(meshes)} absolute_damping on limitForce on")
    for k, p in enumerate(parts):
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
    lines.append("thermo_style custom step time ke c_rke c_ncont c_pe")
    lines.append("thermo_modify norm no lost error format float %.17g")
    lines.append(f"thermo {every}")
    lines.append(f"run {steps}")
    lines.append(f"write_dump all custom {out_prefix}final.dump id type x z vx vz omegay radius "
                 'modify format "%d %d %.17g %.17g %.17g %.17g %.17g %.17g"')
    return "\n".join(lines) + "\n"
