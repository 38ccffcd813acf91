"""The validated 3D scene (``dimensions: 3``): spheres, wall faces (planes and mesh triangles)
and the 2D scene's materials, options and checks.  Axes: x along the cut, y across, z up."""
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

import math

import numpy as np

from .model import Scene


@dataclass
class Scene3:
    source: str
    name: str
    gravity: np.ndarray                 # (3,) m/s^2
    dt: object                          # float or "auto"
    duration: float
    output_every: float
    materials: Dict[str, dict]
    material_names: List[str]
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    r: np.ndarray
    material: np.ndarray                # int32 index into material_names
    vel: np.ndarray                     # (N, 3)
    omega: np.ndarray                   # (N, 3)
    fixed: np.ndarray                   # bool
    face_kind: np.ndarray               # (W,) uint8: kernel3d.PLANE, TRIANGLE
    face_a: np.ndarray                  # (W, 3)
    face_b: np.ndarray
    face_c: np.ndarray
    face_normal: np.ndarray             # (W, 3) unit
    face_vel: np.ndarray                # (W, 3)
    wall_material: np.ndarray           # (W,) int32 (named as 2D's: the stability bounds read it)
    face_body: np.ndarray               # (W,) int: the wall entry a face belongs to
    wall_names: List[str] = field(default_factory=list)   # one per wall entry: "plane[0]", "mesh[1]: blade.stl"
    pair_overrides: List[Tuple[Tuple[str, str], dict]] = field(default_factory=list)
    relink: bool = True
    form_on_contact: bool = True
    local_damping: float = 0.0
    slider_limits: str = "spring_and_dashpot"
    arm: str = "radius"
    skin: Optional[float] = None
    initial_overlap_tolerance: float = 1.0e-3
    snapshot_every: Optional[float] = None
    wall_tag: List[str] = field(default_factory=list)    # one per face: "", container_bottom, container_side,
    #                                                        container_across, blade
    block: Optional[dict] = None        # the generated block's info (fcc: its lattice bound applies)
    blade: Optional[dict] = None        # the blade's info (its faces are the "blade" tagged ones)
    stages: List[dict] = field(default_factory=list)      # none: one stage of time.duration (run/stages.py)
    roots: Optional[dict] = None        # none yet in 3D
    initial_links: List[Tuple[str, str]] = field(default_factory=list)
    initial_link_pairs: List[Tuple[int, int]] = field(default_factory=list)
    thickness: Optional[float] = None   # a sphere has its own mass: no out-of-plane depth
    raw: dict = field(default_factory=dict, repr=False)
    mass_model: str = "sphere"
    dimensions: int = 3

    n_particles = Scene.n_particles
    laws = Scene.laws
    particle_materials = Scene.particle_materials
    wall_materials = Scene.wall_materials

    def masses(self):
        """(mass, inertia) of every element: solid spheres."""
        rho = np.array([float(self.materials[m].get("density", 0.0)) for m in self.material_names])
        with np.errstate(over="ignore", under="ignore"):
            m = 4.0 / 3.0 * math.pi * self.r ** 3 * rho[self.material]
            return m, 0.4 * m * self.r ** 2
