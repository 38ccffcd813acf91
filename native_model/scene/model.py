"""The scene model: a validated scene as plain NumPy arrays plus its section infos, and the two
helpers generators append elements and walls with."""
import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

import numpy as np

from ..laws import ALWAYS, LAWS

MASS_MODELS = ("sphere", "disk")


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


def add_walls(out, segments, material, body=None):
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


def add_particles(out, x, y, r, material):
    n = len(x)
    for c, v in (("x", x), ("y", y), ("r", r)):
        out[c] = np.concatenate([out[c], v])
    for c in ("vx", "vy", "omega"):
        out[c] = np.concatenate([out[c], np.zeros(n)])
    out["material"] = np.concatenate([out["material"], np.full(n, material, np.int32)])
    out["fixed"] = np.concatenate([out["fixed"], np.zeros(n, bool)])
