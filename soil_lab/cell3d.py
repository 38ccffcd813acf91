"""A 3D lab cell: a sample of one material of a 3D scene, made the way the scene makes its block (an
FCC lattice, jittered as the block is, or a poured packing), in a box of six one-sided planes (a
true-triaxial cell's platens), with what a lab reads off it: each platen's compressive stress.

The sample takes from the scene what makes the material (materials, contact pairs, link options,
integrator, tangential options, time step) and leaves out the block, the roots, the blade, the stages
and gravity, as the 2D cell does (``cell.py``).  Platens are the scene's wall stiffness, frictionless
and undamped (``cell.lab_materials``).  Stresses are whole: a 3D sample has no out-of-plane depth.

Axes: x along the cut, y across, z up; the platens are named bottom, top (z), left, right (x),
front, back (y), each plane's normal into the sample.
"""
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from native_model import Simulation3D, builders, scene_from_dict

from .cell import KEEP, PLATEN, Cell, lab_materials

PLATENS3 = ("bottom", "top", "left", "right", "front", "back")
_AXIS = {"bottom": 2, "top": 2, "left": 0, "right": 0, "front": 1, "back": 1}
_SIGN = {"bottom": 1.0, "top": -1.0, "left": 1.0, "right": -1.0, "front": 1.0, "back": -1.0}  # the normal's


def sample_elements3(block, size, seed, jitter=None):
    """Sphere centres and radii filling [0, L] x [0, W] x [0, H] as the scene's 3D block packs: the
    FCC lattice (jittered by ``jitter``, default the block's, with ``seed``), or a poured packing with
    the block's polydispersity (it rises above H: the platens consolidate it)."""
    r = float(block["radius"])
    if block["packing"] == "fcc":
        x, y, z, rad = builders.fcc_block((0.0, 0.0, 0.0), size, r)
        j = block.get("jitter", 0.0) if jitter is None else jitter
        if j > 0:
            x, y, z, rad = builders.jitter_block3(x, y, z, rad, j, seed)
        return x, y, z, rad
    return builders.poured_block3((0.0, 0.0, 0.0), size, r, block.get("polydispersity", 0.0), seed)


def box_planes(lo, hi):
    """The six platens of the box [lo, hi] (3-vectors) as (name, point, normal into the sample)."""
    out = []
    for name in PLATENS3:
        ax, sign = _AXIS[name], _SIGN[name]
        point = np.array(lo if sign > 0 else hi, float)
        normal = np.zeros(3)
        normal[ax] = sign
        out.append((name, point, normal))
    return out


def lab_scene3(scene, material, x, y, z, r, walls, name, tool=None, mesh_dir=None, duration=1.0):
    """A 3D scene dict for the native engine: the sample's spheres and the cell's walls (``walls``:
    entries of :func:`plane` and :func:`mesh`; a mesh's triangles are written as an STL file into
    ``mesh_dir``), with the scene's contact physics; the platens are of the frictionless platen
    material, a shear box's plate of the ``tool``'s."""
    import copy
    d = {k: copy.deepcopy(scene.raw[k]) for k in KEEP if k in scene.raw and k != "mass"}
    d.update(name=name, dimensions=3, gravity=[0.0, 0.0, 0.0],
             time={"dt": scene.raw["time"]["dt"], "duration": float(duration)}, output={"every": float(duration)},
             materials=lab_materials(scene, material, tool))
    pairs = [p for p in scene.raw.get("pairs", []) if all(m in d["materials"] for m in p["materials"])]
    if pairs:
        d["pairs"] = copy.deepcopy(pairs)
    d["particles"] = [{"x": float(a), "y": float(b), "z": float(c), "r": float(e), "material": material}
                      for a, b, c, e in zip(x, y, z, r)]
    d["walls"] = []
    for k, w in enumerate(walls):
        if w["kind"] == "plane":
            d["walls"].append({"kind": "plane", "point": [float(v) for v in w["point"]],
                               "normal": [float(v) for v in w["normal"]], "material": w["material"]})
        else:
            import meshio
            tri = np.concatenate([t for _, t in w["groups"]])
            path = Path(mesh_dir) / f"wall{k}.stl"
            meshio.write_points_cells(str(path), tri.reshape(-1, 3), [("triangle", np.arange(3 * len(tri)).reshape(-1, 3))],
                                      binary=False)
            d["walls"].append({"kind": "mesh", "file": str(path), "material": w["material"]})
    return d


def plane(name, point, normal, material=PLATEN):
    """A cell wall: a one-sided plane (the normal into the sample)."""
    return {"kind": "plane", "groups": [(name, None)], "point": point, "normal": normal, "material": material}


def mesh(groups, material=PLATEN):
    """A cell wall of triangles, one body (an element touches it once): ``groups`` [(name,
    (T, 3, 3) triangles)], each name read and moved as one."""
    return {"kind": "mesh", "groups": [(n, np.asarray(t, float)) for n, t in groups], "material": material}


def rectangle(corner, u, v):
    """The rectangle corner + [0, 1] u + [0, 1] v as two triangles, their normal along u x v."""
    c, u, v = (np.asarray(a, float) for a in (corner, u, v))
    return np.array([[c, c + u, c + u + v], [c, c + u + v, c + v]])


def box_walls3(lo, hi):
    """The six platens of the box [lo, hi]."""
    return [plane(n, p, nrm) for n, p, nrm in box_planes(lo, hi)]


def shear_box3(tool, radius, travel):
    """The 3D interface shear box (the 2D one, ``lab.shear_box_walls``, extruded across y): a fixed
    plate of the tool's material under the sample (one body of three rectangles along x; the middle
    one, ``bottom``, where the stresses are read, under the sample's interior for the whole slide),
    a frictionless top platen and frictionless sides across the slide (``left``, ``right``: stopping
    0.3 radii above the plate, so no element passes under them) that carry the soil along the plate,
    and frictionless planes along it (``front``, ``back``: parallel to the slide, they stay)."""
    def walls(lo, hi, over):
        (x0, y0, z0), (x1, y1, z1) = lo, hi
        lift, long, margin = 0.3 * radius, 3.0 * (x1 - x0), 4.0 * radius
        a, b = x0 + travel + margin, x1 - margin
        if b - a < 4.0 * radius:
            raise ValueError(f"the interface sample ({1e3 * (x1 - x0):.3g} mm) is too short for a slide of "
                             f"{1e3 * travel:.3g} mm: make it longer than the travel plus 12 radii")
        ya, span, up = y0 - over, (y1 - y0) + 2.0 * over, (z1 + over) - (z0 + lift)
        strip = lambda xa, xb: rectangle((xa, ya, z0), (xb - xa, 0.0, 0.0), (0.0, span, 0.0))     # normal +z
        return [mesh([("plate_left", strip(x0 - long, a)), ("bottom", strip(a, b)), ("plate_right", strip(b, x1 + long))],
                     tool),
                plane("top", (x0, y0, z1), (0.0, 0.0, -1.0)),
                mesh([("left", rectangle((x0, ya, z0 + lift), (0.0, span, 0.0), (0.0, 0.0, up)))]),     # normal +x
                mesh([("right", rectangle((x1, ya, z0 + lift), (0.0, 0.0, up), (0.0, span, 0.0)))]),    # normal -x
                plane("front", (x0, y0, z0), (0.0, 1.0, 0.0)), plane("back", (x0, y1, z0), (0.0, -1.0, 0.0))]
    return walls


@dataclass(eq=False)
class Cell3(Cell):
    """A running 3D lab sample in its box of six platens (``Cell``'s stepping and force readings:
    the mean force on each platen over an advance, (6, 3) N; the protocols' interface as ``Cell``
    gives it, for six platens)."""

    lateral = ("left", "right", "front", "back")
    up = 2
    frame = ("top", "left", "right")
    groups: dict = field(default=None)    # name -> the faces it is read and moved as (one, or a mesh's part)

    def position(self, name):
        """The platen's place along its axis (m)."""
        return float(self.sim.walls.a[self.walls[name], _AXIS[name]])

    def set_speed(self, name, v):
        """Move the platen along its axis at v (m/s, positive inward: into the sample), keeping its
        speed across."""
        self.sim.flush_drift()
        self.sim.walls.vel[self.groups[name], _AXIS[name]] = _SIGN[name] * v

    def drive(self, name, v):
        """Move the platen inward at v (m/s), nothing across."""
        self.stop(name)
        self.set_speed(name, v)

    def stop(self, name):
        self.sim.flush_drift()
        self.sim.walls.vel[self.groups[name]] = 0.0

    def carry(self, name, v):
        """The shear box's frame: the wall along x at v (m/s), keeping its other speeds (the top's servo)."""
        self.sim.flush_drift()
        self.sim.walls.vel[self.groups[name], 0] = v

    def plate_stresses(self, force):
        """(tau, sigma_n) in Pa the soil puts on the shear box plate's middle (``bottom``): along x,
        and pressing it, over its length and the box's width (the soil's, between front and back)."""
        faces = self.groups["bottom"]
        fx, _, fz = np.sum(force[faces], axis=0)
        w = self.sim.walls
        xs = np.concatenate([w.a[faces, 0], w.b[faces, 0], w.c[faces, 0]])
        length = float(np.max(xs) - np.min(xs))
        area = length * (self.position("back") - self.position("front"))
        return float(fx) / area, -float(fz) / area

    def strain_length(self, name):
        """The box's length along the platen's normal (m)."""
        return self.box()[_AXIS[name]]

    def extent(self):
        """The box's volume (m^3)."""
        L, W, H = self.box()
        return L * W * H

    def box(self):
        """(length, width, height) of the box the platens make (m)."""
        return (self.position("right") - self.position("left"), self.position("back") - self.position("front"),
                self.position("top") - self.position("bottom"))

    def stresses(self, force):
        """Compressive stress (Pa) on each platen from the mean forces on them (the elements push a
        platen against its normal: the stress is minus the force along the normal over the face)."""
        L, W, H = self.box()
        area = {0: W * H, 1: L * H, 2: L * W}
        return {n: -_SIGN[n] * float(np.sum(force[self.groups[n], _AXIS[n]])) / area[_AXIS[n]] for n in PLATENS3}

    def grip(self, select, v):
        """Make the selected elements a kinematic grip moving up (z) at v (m/s)."""
        p = self.sim.particles
        self.sim.flush_drift()
        p.fixed[select] = 1
        p.inv_mass[select] = 0.0
        p.inv_inertia[select] = 0.0
        p.vel[select] = 0.0
        p.vel[select, 2] = v
        p.omega[select] = 0.0

    def cross_section(self, pos, r):
        """The sample's horizontal extent (m): {"length": along x, "width": across, y}."""
        return {"length": float(np.max(pos[:, 0] + r) - np.min(pos[:, 0] - r)),
                "width": float(np.max(pos[:, 1] + r) - np.min(pos[:, 1] - r))}

    def section_area(self, geo):
        return geo["length"] * geo["width"]

    def _area_per_element(self, mean_radius):
        """The platen area one element on it stands for: a mean diameter squared (the impedance's)."""
        return (2.0 * mean_radius) ** 2


def stiffness_scale3(scene, material):
    """A modulus scale of the sample (Pa) for the servo gains: an FCC lattice of normal springs k
    along a cube edge has C11 = 2 k / a, a = 2 sqrt(2) r the cube's side (C12 = C44 = k / a), with
    its 12 contacts a sphere; a loose sample keeps about 4 (frictional spheres' isostatic number), so
    the scale is a third of C11.  Still above what a jittered or poured sample shows at the lab's few
    hundred Pa (E50 1.6e4-3.4e4 Pa measured on the slab cut's soil against C11 8.5e5), and the gains
    fall with the scale: at a tenth of C11 the sides overshoot, at a twenty-fifth the seating rings
    (measured; docs/soil_lab.md)."""
    k = float(scene.materials[material]["kn"])
    return (4.0 / 12.0) * 2.0 * k / (2.0 * np.sqrt(2.0) * float(scene.block["radius"]))


def build_cell3(scene, material, size, seed, jitter=None, threads=1, walls=None, tool=None, name="lab3d"):
    """A 3D cell around a fresh sample: ``walls`` (a function of the sample's extent lo, hi and an
    overhang returning the walls, as :func:`shear_box3`) defaults to the six platens at the
    sample's extent (each touching its outer spheres)."""
    x, y, z, r = sample_elements3(scene.block, size, seed, jitter)
    lo = np.array([np.min(x - r), np.min(y - r), np.min(z - r)])
    hi = np.array([np.max(x + r), np.max(y + r), np.max(z + r)])
    spec = box_walls3(lo, hi) if walls is None else walls(lo, hi, 0.5 * float(np.max(hi - lo)))
    with tempfile.TemporaryDirectory(prefix="lab3d_") as tmp:      # the meshes are read at once
        d = lab_scene3(scene, material, x, y, z, r, spec, name, tool, tmp)
        sim = Simulation3D(scene_from_dict(d, f"{scene.source} (3D lab sample)"), threads=threads)
    groups, k = {}, 0
    for w in spec:
        for n, tri in w["groups"]:
            count = 1 if tri is None else len(tri)
            groups[n] = np.arange(k, k + count)
            k += count
    return Cell3(sim=sim, walls={n: int(g[0]) for n, g in groups.items()}, depth=1.0, source=scene.source,
                 groups=groups)
