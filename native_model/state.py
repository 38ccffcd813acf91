"""Structure-of-arrays state: particles, walls and fixed-capacity contact lists.

Kernels take these NamedTuples of contiguous arrays and mutate them in place.
Counts live in one-element arrays so kernels can update them.  Contact lists
have a fixed capacity; a kernel that would overflow one stops and reports it,
and :func:`grow` reallocates in Python (as JAX-MD's
``did_buffer_overflow``).
"""
from typing import NamedTuple

import numpy as np

# pair flags
BONDED = np.uint8(1)   # a tensile link exists (the pair has touched; not cut since)
BROKEN = np.uint8(2)   # the link was cut and this pair may not re-link
TOUCHING = np.uint8(4) # in contact at the last step (a new contact counts only its share of the step)


class Particles(NamedTuple):
    pos: np.ndarray          # (N, 2) m
    vel: np.ndarray          # (N, 2) m/s, at the half step before pos
    omega: np.ndarray        # (N,) rad/s, at the half step before theta
    theta: np.ndarray        # (N,) rad
    radius: np.ndarray       # (N,) m
    mass: np.ndarray         # (N,) kg
    inertia: np.ndarray      # (N,) kg m^2
    inv_mass: np.ndarray     # (N,) 1/kg, 0 for fixed elements
    inv_inertia: np.ndarray  # (N,)
    material: np.ndarray     # (N,) uint32 index into the parameter table
    fixed: np.ndarray        # (N,) uint8, 1 = kinematic (velocity prescribed)
    force: np.ndarray        # (N, 2) N, scratch
    torque: np.ndarray       # (N,) N m, scratch
    pos_ref: np.ndarray      # (N, 2) positions at the last neighbour-list build
    fcontact: np.ndarray     # (N,) sum of |contact force| on the element at the last measured step, N


class Walls(NamedTuple):
    a: np.ndarray            # (W, 2) segment start, m
    b: np.ndarray            # (W, 2) segment end, m
    vel: np.ndarray          # (W, 2) prescribed velocity, m/s
    material: np.ndarray     # (W,) uint32
    force: np.ndarray        # (W, 2) force the elements exert on the wall, N (last step)
    a_ref: np.ndarray        # (W, 2) start point at the last neighbour-list build
    active: np.ndarray       # (W,) uint8, 0 = removed (e.g. a container side after consolidation)
    group: np.ndarray        # (W,) int32, 0 = static walls, 1 = the blade
    fmeas: np.ndarray        # (W, 2) force at the last measured step, N
    impulse: np.ndarray      # (W, 2) time integral of the force, N s
    body: np.ndarray         # (W,) uint32: segments of one body (the blade polygon, a floor in pieces)
                             # touch an element once, through the closest of them


class Pairs(NamedTuple):
    i: np.ndarray            # (cap,) uint32, i < j
    j: np.ndarray            # (cap,) uint32
    es: np.ndarray           # (cap,) tangential spring force, N
    ft: np.ndarray           # (cap,) tensile link force, N (> 0 pulls together)
    sep: np.ndarray          # (cap,) separation D - r_i - r_j of a link at the last step (0 in contact), m
    mr: np.ndarray           # (cap,) rolling-resistance moment, N m (on i: -mr, on j: +mr)
    flags: np.ndarray        # (cap,) uint8: BONDED, BROKEN, TOUCHING
    n: np.ndarray            # (1,) int64 number in use


class WallPairs(NamedTuple):
    i: np.ndarray            # (cap,) uint32 particle
    w: np.ndarray            # (cap,) uint32 wall
    es: np.ndarray           # (cap,) tangential spring force, N
    mr: np.ndarray           # (cap,) rolling-resistance moment, N m
    flags: np.ndarray        # (cap,) uint8: TOUCHING
    n: np.ndarray            # (1,) int64


class ThreadWork(NamedTuple):
    """What the threaded loops need (one block per thread).  The pair list (sorted by i) is cut
    into one block per thread where i changes (kernel.plan_split); block b writes straight into
    the particle arrays for its elements below ``side[b, 0]`` (the next block's first i: no other
    block writes those) and into its own buffers F, T, FC for the elements from there on, up to
    ``side[b, 1]``, which the kick adds in block order (reproducible).  One parallel region a
    step: a block's thread kicks its elements ``kick[b, 1]:kick[b, 2]`` (no other block meets
    them) as soon as its pairs are done; ``kick[b, 0]:kick[b, 1]``, which earlier blocks'
    buffers reach, are kicked after the region."""
    F: np.ndarray            # (chunks, N, 2)
    T: np.ndarray            # (chunks, N)
    FC: np.ndarray           # (chunks, N)
    acc: np.ndarray          # (chunks, 4) per block
    meas: np.ndarray         # (chunks, NMEAS)
    red: np.ndarray          # (chunks, 5) per-chunk sums of the kick and drift loops
    bounds: np.ndarray       # (chunks + 1,) int64 block boundaries in the pair list
    side: np.ndarray         # (chunks, 2) int64 the elements a block's buffers hold [lo, hi]
    kick: np.ndarray         # (chunks, 3) int64 a block's elements: [lo, first kicked in the region, hi)


def thread_work(chunks, n, nmeas, dim=2):
    """The threads' buffers; dim 3: a block's force and torque buffers are (n, 3) (the 3D engine)."""
    c = max(int(chunks), 1)
    tshape = () if dim == 2 else (3,)
    if c == 1:               # the serial loop writes straight into the particle arrays
        return ThreadWork(np.zeros((1, 1, dim)), np.zeros((1, 1) + tshape), np.zeros((1, 1)), np.zeros((1, 4)),
                          np.zeros((1, nmeas)), np.zeros((1, 5)), np.zeros(2, np.int64), np.array([[1, 0]], np.int64),
                          np.zeros((1, 3), np.int64))
    side = np.zeros((c, 2), np.int64)
    side[:, 0] = 1               # empty until plan_split has run
    return ThreadWork(np.zeros((c, n, dim)), np.zeros((c, n) + tshape), np.zeros((c, n)), np.zeros((c, 4)),
                      np.zeros((c, nmeas)), np.zeros((c, 5)), np.zeros(c + 1, np.int64), side,
                      np.zeros((c, 3), np.int64))


class BrokenSet(NamedTuple):
    """Sorted keys i*N + j of cut pairs that left the pair list (no-relink scenes)."""
    keys: np.ndarray         # (cap,) int64
    n: np.ndarray            # (1,) int64


def empty_pairs(cap):
    cap = max(int(cap), 16)
    return Pairs(np.zeros(cap, np.uint32), np.zeros(cap, np.uint32), np.zeros(cap),
                 np.zeros(cap), np.zeros(cap), np.zeros(cap), np.zeros(cap, np.uint8),
                 np.zeros(1, np.int64))


def empty_wall_pairs(cap):
    cap = max(int(cap), 16)
    return WallPairs(np.zeros(cap, np.uint32), np.zeros(cap, np.uint32), np.zeros(cap),
                     np.zeros(cap), np.zeros(cap, np.uint8), np.zeros(1, np.int64))


def empty_broken(cap):
    return BrokenSet(np.zeros(max(int(cap), 16), np.int64), np.zeros(1, np.int64))


def grow(lst, cap):
    """A copy of a contact list (Pairs, WallPairs or BrokenSet) with capacity >= cap."""
    cap = max(int(cap), 2 * len(lst[0]))
    out = []
    for arr in lst[:-1]:
        new = np.zeros((cap,) + arr.shape[1:], arr.dtype)     # (cap,) or (cap, 3): a 3D list's vectors
        new[:len(arr)] = arr
        out.append(new)
    out.append(lst[-1].copy())
    return type(lst)(*out)
