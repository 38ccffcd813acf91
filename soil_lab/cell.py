"""A lab cell: a sample of one material of a scene, made the way the scene makes its block, in a box
of four straight platens, with what a lab reads off it (platen stresses, the work of a grip).

The sample takes from the scene what makes the material: the materials, contact pairs, link options,
integrator, tangential options, mass model and time step; it leaves out the block, the roots, the
blade and the stages, and gravity (a lab sample's stresses are set by its platens; the earthmoving
equation adds the soil's weight on its own).  Stresses are in Pa of the out-of-plane depth the mass
model stands for: the disk thickness, or the mean element diameter for sphere mass.
"""
import copy
import functools
import math
from dataclasses import dataclass, field

import numpy as np

from native_model import SceneError, Simulation, UnstableRun, builders, params, scene_from_dict

PLATEN = "lab_platen"                 # the scene's wall stiffness, frictionless and undamped
INWARD = {"bottom": (0.0, 1.0), "top": (0.0, -1.0), "left": (1.0, 0.0), "right": (-1.0, 0.0)}
KEEP = ("mass", "links", "integrator", "tangential", "neighbor")


def depth(scene):
    """The out-of-plane depth (m) a 2D force is spread over: what the mass model stands for (the rule
    engine_rules/units.py: out_of_plane_depth writes into meta.json, on the scene's NumPy arrays)."""
    if scene.mass_model == "disk":
        return float(scene.thickness)
    return 2.0 * float(np.mean(scene.r))


def wall_material(scene):
    """The material the scene's soil meets a tool with: the blade's, else the first wall's."""
    if scene.blade is not None:
        return scene.blade["material"]
    walls = scene.wall_materials()
    if not walls:
        raise SceneError(scene.source, "blade", "the scene has no blade or wall material to test the soil against",
                         "add a blade (or a wall) to the scene")
    return walls[0]


def check_material(scene, material):
    if material not in scene.materials:
        raise SceneError(scene.source, "--material", f"{material!r} is not a material of the scene",
                         f"use one of: {', '.join(scene.materials)}")
    if "density" not in scene.materials[material]:
        raise SceneError(scene.source, f"materials.{material}", "is a wall material (no density): the lab tests "
                         "element materials", "give --material an element material, e.g. soil")
    if scene.block is None:
        raise SceneError(scene.source, "block", "the lab builds its samples as the scene builds its block, and the "
                         "scene has none", "add a block (packing, radius) to the scene")


def sample_elements(block, size, seed, jitter=None):
    """Element positions and radii filling [0, W] x [0, H] as the scene's block packs: a hex lattice
    (jittered by ``jitter``, default the block's), or a poured packing with the block's
    polydispersity (seeded).  A poured sample rises above H: the platens consolidate it."""
    W, H = size
    r = float(block["radius"])
    if block["packing"] == "hex":
        x, y, rad = builders.hex_block((0.0, 0.0), (W, H), r)
        j = block.get("jitter", 0.0) if jitter is None else jitter
        if j > 0:
            x, y, rad = builders.jitter_block(x, y, rad, j, seed)
        return x, y, rad
    return builders.poured_block((0.0, 0.0), (W, H), r, block.get("polydispersity", 0.0), seed)


def lab_materials(scene, material, tool=None):
    """The sample's materials: the tested one, the frictionless platen, and the tool's (if given)."""
    raw = scene.raw["materials"]
    wall = dict(raw[tool or wall_material(scene)])
    platen = {k: v for k, v in wall.items() if k not in ("mu", "mu_r", "kr", "eta_r")}
    platen.update(mu=0.0, eta_n=0.0, eta_s=0.0)     # lab apparatus: smooth, and no dashpot the servo reads
    mats = {material: copy.deepcopy(raw[material]), PLATEN: platen}
    if tool is not None:
        mats[tool] = copy.deepcopy(raw[tool])
    return mats


def lab_scene(scene, material, x, y, r, walls, name, tool=None, duration=1.0):
    """A scene dict for the native engine: the sample's elements and the cell's walls
    ([(from, to, material)] or [(from, to, material, body)]: segments of one body touch an element
    once), with the scene's contact physics."""
    d = {k: copy.deepcopy(scene.raw[k]) for k in KEEP if k in scene.raw}
    d["name"] = name
    d["gravity"] = [0.0, 0.0]
    d["time"] = {"dt": scene.raw["time"]["dt"], "duration": float(duration)}
    d["output"] = {"every": float(duration)}
    d["materials"] = lab_materials(scene, material, tool)
    pairs = [p for p in scene.raw.get("pairs", []) if all(m in d["materials"] for m in p["materials"])]
    if pairs:
        d["pairs"] = copy.deepcopy(pairs)
    d["particles"] = [{"x": float(a), "y": float(b), "r": float(c), "material": material}
                      for a, b, c in zip(x, y, r)]
    d["walls"] = [{"from": [float(w[0][0]), float(w[0][1])], "to": [float(w[1][0]), float(w[1][1])], "material": w[2],
                   **({"body": w[3]} if len(w) > 3 else {})} for w in walls]
    return d


def box_walls(x0, y0, x1, y1, overhang, materials=(PLATEN, PLATEN, PLATEN, PLATEN)):
    """Four platens around [x0, x1] x [y0, y1], each reaching ``overhang`` past the corners so the
    box stays closed as they move: (bottom, top, left, right)."""
    o = overhang
    mb, mt, ml, mr = materials
    return [((x0 - o, y0), (x1 + o, y0), mb), ((x0 - o, y1), (x1 + o, y1), mt),
            ((x0, y0 - o), (x0, y1 + o), ml), ((x1, y0 - o), (x1, y1 + o), mr)]


@dataclass(eq=False)
class Cell:
    """A running lab sample: the simulation, the platens by name and the sample's depth.

    What the protocols ask of a cell, 2D or 3D (``cell3d.Cell3``): ``advance``, ``stresses``,
    ``set_speed`` (a servo's: inward, keeping the speed across), ``drive`` and ``stop`` (the whole
    velocity), ``strain_length``, ``extent`` (area in 2D, volume in 3D), ``lateral`` (the platens that
    hold the confining stress in axial compression), ``solid_mass``, ``impedance``; for tension
    ``up`` (the vertical axis), ``grip``, ``cross_section`` and ``section_area``; for the shear box
    ``frame`` (the platens that carry the soil), ``carry`` and ``plate_stresses``."""
    lateral = ("left", "right")
    up = 1
    frame = ("top", "left", "right")
    sim: Simulation
    walls: dict                       # name -> wall index
    depth: float
    source: str
    _impulse: np.ndarray = field(default=None, repr=False)
    _work: float = 0.0

    def __post_init__(self):
        self._impulse = self.sim.walls.impulse.copy()
        self._work = self.sim.external_work

    @property
    def dt(self):
        return self.sim.dt

    @property
    def t(self):
        return self.sim.steps_done * self.sim.dt

    def advance(self, steps):
        """Run ``steps`` steps; returns (mean force on each wall over them (N, (nw, 2)), mean power
        of the kinematic elements on the sample (W))."""
        if not self.sim.advance(steps):
            raise UnstableRun(f"{self.source}: the lab sample blew up at t = {self.t:.4g} s "
                              f"(dt {self.dt:.3g} s)")
        imp = self.sim.walls.impulse.copy()
        work = self.sim.external_work
        span = steps * self.dt
        f = (imp - self._impulse) / span
        p = (work - self._work) / span
        self._impulse, self._work = imp, work
        return f, p

    def x(self, name):
        return float(self.sim.walls.a[self.walls[name], 0])

    def y(self, name):
        return float(self.sim.walls.a[self.walls[name], 1])

    def set_velocity(self, name, vx, vy):
        w = self.walls[name]
        self.sim.walls.vel[w, 0] = vx
        self.sim.walls.vel[w, 1] = vy

    def set_normal_velocity(self, name, v, normal):
        """Set the platen's speed along ``normal`` to v, keeping its speed across it (a shear box's top
        platen is servo-held in y while the frame carries it along x)."""
        w = self.walls[name]
        nx, ny = normal
        vel = self.sim.walls.vel[w]
        along = vel[0] * nx + vel[1] * ny
        tx, ty = vel[0] - along * nx, vel[1] - along * ny      # (0, 0) exactly for a platen at rest across
        vel[0] = tx + v * nx
        vel[1] = ty + v * ny

    def set_speed(self, name, v):
        """The servo's move: the platen inward at v (m/s), its speed across kept."""
        self.set_normal_velocity(name, v, INWARD[name])

    def drive(self, name, v):
        """Move the platen inward at v (m/s), nothing across."""
        nx, ny = INWARD[name]
        self.set_velocity(name, v * nx, v * ny)

    def stop(self, name):
        self.set_velocity(name, 0.0, 0.0)

    def carry(self, name, v):
        """The shear box's frame: the platen along x at v (m/s), nothing across."""
        self.set_velocity(name, v, 0.0)

    def plate_stresses(self, force):
        """(tau, sigma_n) in Pa the soil puts on the shear box plate's middle (``bottom``) from the
        mean wall forces: along x, and pressing it, over its length and the depth."""
        w = self.walls["bottom"]
        length = float(np.hypot(*(self.sim.walls.b[w] - self.sim.walls.a[w])))
        return force[w, 0] / (length * self.depth), -force[w, 1] / (length * self.depth)

    def box(self):
        """(width, height) of the box the four platens make (m)."""
        return self.x("right") - self.x("left"), self.y("top") - self.y("bottom")

    def strain_length(self, name):
        """The box's length along the platen's normal (m)."""
        W, H = self.box()
        return W if name in ("left", "right") else H

    def extent(self):
        """The box's area (m^2; a 3D cell's: its volume)."""
        W, H = self.box()
        return W * H

    def stresses(self, force):
        """Compressive stress (Pa) on each platen of the box from the mean forces on them."""
        W, H = self.box()
        d = self.depth
        return {"left": -force[self.walls["left"], 0] / (H * d), "right": force[self.walls["right"], 0] / (H * d),
                "bottom": -force[self.walls["bottom"], 1] / (W * d), "top": force[self.walls["top"], 1] / (W * d)}

    def _area_per_element(self, mean_radius):
        """The platen area one element of a row along it stands for: a mean diameter by the depth."""
        return 2.0 * mean_radius * self.depth

    @functools.cached_property
    def _impedance(self):
        p = self.sim.particles
        mats, span = np.unique(p.material), self._area_per_element(float(np.mean(p.radius)))
        return {n: float(np.max(self.sim.PW[mats, self.sim.walls.material[w], params.ETA_N])) / span
                for n, w in self.walls.items()}

    def impedance(self, name):
        """Stress per platen speed (Pa s/m) the contact dashpots give at once: a row of elements
        along the platen, one every mean diameter, each with the element-platen eta_n (constant
        over a test: computed once per cell)."""
        return self._impedance[name]

    def n_links(self):
        return len(self.sim.links()[0])

    @functools.cached_property
    def _mass(self):
        return float(self.sim.particles.mass.sum())

    def solid_mass(self):
        """The elements' mass (kg; constant over a test)."""
        return self._mass

    def remove_walls(self, names):
        from native_model import remove_walls
        remove_walls(self.sim, [self.walls[n] for n in names])

    def grip(self, select, v):
        """Make the selected elements a kinematic grip moving up at v (m/s)."""
        self.kinematic(select, 0.0, v)

    def cross_section(self, pos, r):
        """The sample's horizontal extent (m): {"width": along x}."""
        width = float(np.max(pos[:, 0] + r) - np.min(pos[:, 0] - r))
        return {"width": width}

    def section_area(self, geo):
        return geo["width"] * self.depth

    def kinematic(self, select, vx=0.0, vy=0.0):
        """Make the selected elements kinematic grips moving at (vx, vy)."""
        p = self.sim.particles
        self.sim.flush_drift()
        p.fixed[select] = 1
        p.inv_mass[select] = 0.0
        p.inv_inertia[select] = 0.0
        p.vel[select, 0] = vx
        p.vel[select, 1] = vy
        p.omega[select] = 0.0


def build_cell(scene, material, size, seed, jitter=None, threads=1, walls=None, tool=None, name="lab"):
    """A cell around a fresh sample: ``walls`` (a function of the sample's extent returning
    ([(from, to, material)], names)) defaults to the four-platen box."""
    x, y, r = sample_elements(scene.block, size, seed, jitter)
    x0, y0 = float(np.min(x - r)), float(np.min(y - r))
    x1, y1 = float(np.max(x + r)), float(np.max(y + r))
    over = 0.5 * max(x1 - x0, y1 - y0)
    if walls is None:
        segs, names = box_walls(x0, y0, x1, y1, over), ("bottom", "top", "left", "right")
    else:
        segs, names = walls(x0, y0, x1, y1, over)
    d = lab_scene(scene, material, x, y, r, segs, name, tool)
    sim = Simulation(scene_from_dict(d, f"{scene.source} (lab sample)"), threads=threads)
    return Cell(sim=sim, walls={n: k for k, n in enumerate(names)}, depth=depth(scene), source=scene.source)


def stiffness_scale(scene, material):
    """A modulus scale of the sample (Pa): the element-element normal stiffness per depth (for a hex
    lattice of springs k the plane modulus is 2k / (sqrt(3) depth)); sets the servo gains."""
    kn = float(scene.materials[material]["kn"])
    return 2.0 * kn / (math.sqrt(3.0) * depth(scene))
