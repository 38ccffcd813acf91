"""Structure-of-arrays state of the 3D engine: spheres, wall faces (planes and mesh triangles) and
the contact lists, as ``state.py``'s 2D tuples with vectors where 2D has scalars (positions,
velocities, spins, torques, the tangential spring and the rolling moment).  The flags, the
broken-pair set and the growth of a full list are 2D's own (``state.BONDED``, ``empty_broken``,
``grow``).

Axes: x along the cut, y across, z up; a 2D scene is the x-z plane of a 3D one (its y is z, its
spin omega is -omega_y).
"""
from typing import NamedTuple

import numpy as np

# face kinds
PLANE = 0       # one-sided: the half-space behind (point, normal) is solid, the normal points into the soil
TRIANGLE = 1    # a mesh triangle (a, b, c): a thin shell, touched from either side


class Spheres(NamedTuple):
    pos: np.ndarray          # (N, 3) m
    vel: np.ndarray          # (N, 3) m/s, at the half step before pos
    omega: np.ndarray        # (N, 3) rad/s, at the half step
    radius: np.ndarray       # (N,) m
    mass: np.ndarray         # (N,) kg
    inertia: np.ndarray      # (N,) kg m^2 (a solid sphere's 2/5 m r^2: isotropic, no orientation needed)
    inv_mass: np.ndarray     # (N,) 1/kg, 0 for fixed elements
    inv_inertia: np.ndarray  # (N,)
    material: np.ndarray     # (N,) uint32
    fixed: np.ndarray        # (N,) uint8, 1 = kinematic
    force: np.ndarray        # (N, 3) N, scratch
    torque: np.ndarray       # (N, 3) N m, scratch
    pos_ref: np.ndarray      # (N, 3) positions at the last neighbour-list build
    fcontact: np.ndarray     # (N,) sum of |contact force| at the last measured step, N


class Faces(NamedTuple):
    kind: np.ndarray         # (W,) uint8: PLANE or TRIANGLE
    a: np.ndarray            # (W, 3) a plane's point, a triangle's first vertex, m
    b: np.ndarray            # (W, 3) a triangle's second vertex (a plane: unused)
    c: np.ndarray            # (W, 3) a triangle's third vertex (a plane: unused)
    normal: np.ndarray       # (W, 3) a plane's unit normal into the soil (a triangle: its unit normal)
    vel: np.ndarray          # (W, 3) prescribed velocity, m/s
    material: np.ndarray     # (W,) uint32
    body: np.ndarray         # (W,) uint32: the faces of one body (a mesh) touch an element once
    active: np.ndarray       # (W,) uint8
    force: np.ndarray        # (W, 3) force the elements exert on the face (last step), N
    fmeas: np.ndarray        # (W, 3) at the last measured step, N
    impulse: np.ndarray      # (W, 3) time integral of the force, N s
    a_ref: np.ndarray        # (W, 3) a at the last neighbour-list build


class Pairs3(NamedTuple):
    i: np.ndarray            # (cap,) uint32, i < j
    j: np.ndarray            # (cap,) uint32
    es: np.ndarray           # (cap, 3) tangential spring force, N (on i: minus it)
    ft: np.ndarray           # (cap,) tensile link force, N (> 0 pulls together)
    sep: np.ndarray          # (cap,) separation D - r_i - r_j of a link at the last step, m
    mr: np.ndarray           # (cap, 3) rolling moment, N m (on i: -mr, on j: +mr)
    flags: np.ndarray        # (cap,) uint8: BONDED, BROKEN, TOUCHING
    n: np.ndarray            # (1,) int64


class FacePairs(NamedTuple):
    i: np.ndarray            # (cap,) uint32 element
    w: np.ndarray            # (cap,) uint32 face
    es: np.ndarray           # (cap, 3)
    mr: np.ndarray           # (cap, 3)
    flags: np.ndarray        # (cap,) uint8: TOUCHING
    n: np.ndarray            # (1,) int64


def empty_pairs3(cap):
    cap = max(int(cap), 16)
    return Pairs3(np.zeros(cap, np.uint32), np.zeros(cap, np.uint32), np.zeros((cap, 3)), np.zeros(cap),
                  np.zeros(cap), np.zeros((cap, 3)), np.zeros(cap, np.uint8), np.zeros(1, np.int64))


def empty_face_pairs(cap):
    cap = max(int(cap), 16)
    return FacePairs(np.zeros(cap, np.uint32), np.zeros(cap, np.uint32), np.zeros((cap, 3)),
                     np.zeros((cap, 3)), np.zeros(cap, np.uint8), np.zeros(1, np.int64))


def faces(kind, a, b, c, normal, vel, material, body):
    """A Faces tuple from its geometry (every face active, the force arrays zero)."""
    w = len(kind)
    f3 = lambda v: np.ascontiguousarray(np.asarray(v, np.float64).reshape(w, 3))
    a = f3(a)
    return Faces(np.asarray(kind, np.uint8).reshape(w), a, f3(b), f3(c), f3(normal), f3(vel),
                 np.asarray(material, np.uint32).reshape(w), np.asarray(body, np.uint32).reshape(w),
                 np.ones(w, np.uint8), np.zeros((w, 3)), np.zeros((w, 3)), np.zeros((w, 3)), a.copy())
