"""Boundaries changed between stages: container sides taken out (their contacts' energy booked as
dissipated) and the floor's bottom layer fixed."""
import numpy as np

from .. import kernel
from ..params import KN, KR, KS


def _segment_gap(W, w, c):
    a, b = W.a[w], W.b[w]
    ab = b - a
    t = min(max(float((c - a) @ ab / (ab @ ab)), 0.0), 1.0) if ab @ ab > 0 else 0.0
    return float(np.hypot(*(c - a - t * ab)))


def wall_contact_energy(sim, walls):
    """Spring energy (J) of the element contacts with the given walls: normal, tangential, rolling
    (2D segments or 3D faces; the 3D springs are vectors)."""
    p, wp, W = sim.particles, sim.wpairs, sim.walls
    n = wp.n[0]
    sel = np.isin(wp.w[:n], np.asarray(walls, np.int64))
    three = p.pos.shape[1] == 3
    ks = np.flatnonzero(sel)
    if three:                                 # every selected pair's centre-face distance at once
        from ..kernel3d.geometry import face_gaps
        gaps = face_gaps(W, p.pos, wp.i[ks].astype(np.int64), wp.w[ks].astype(np.int64))
    e = 0.0
    for q, k in enumerate(ks):
        i, w = int(wp.i[k]), int(wp.w[k])
        gap = float(gaps[q]) if three else _segment_gap(W, w, p.pos[i])
        overlap = p.radius[i] - gap
        vals = sim.PW[p.material[i], W.material[w]]
        es2, mr2 = (float(wp.es[k] @ wp.es[k]), float(wp.mr[k] @ wp.mr[k])) if three else (wp.es[k] ** 2,
                                                                                          wp.mr[k] ** 2)
        if overlap > 0:
            e += 0.5 * vals[KN] * overlap * overlap
        if es2 != 0.0 and vals[KS] > 0:
            e += 0.5 * es2 / vals[KS]
        if mr2 != 0.0 and vals[KR] > 0:
            e += 0.5 * mr2 / vals[KR]
    return float(e)


def remove_walls(sim, walls):
    """Take walls out (the container's sides once the links hold the block): the energy their
    contacts held is lost with them and booked as dissipated, so the budget stays closed.
    Returns that energy (J)."""
    e = wall_contact_energy(sim, walls)
    sim.acc[kernel.DISS] += e
    sim.walls.active[np.asarray(walls, np.int64)] = 0
    sim.ctrl[kernel.C_REBUILD] = 1
    return e


def fix_base(sim):
    """The soil bin's floor: elements of the block's bottom layer (lower edge within half
    a radius of the floor) become fixed, at rest.  Their energy leaves the budget."""
    blk = sim.scene.block
    p = sim.particles
    up = p.pos.shape[1] - 1                   # y in 2D, z in 3D
    y0, r = blk["origin"][up], blk["radius"]
    sel = (p.fixed == 0) & (p.pos[:, up] - p.radius < y0 + 0.5 * r)
    g = sim.scene.gravity
    spin2 = p.omega[sel] ** 2 if p.omega.ndim == 1 else np.sum(p.omega[sel] ** 2, axis=1)
    removed = float(np.sum(0.5 * p.mass[sel] * np.sum(p.vel[sel] ** 2, axis=1)
                           + 0.5 * p.inertia[sel] * spin2
                           - p.mass[sel] * (p.pos[sel] @ g)))
    p.fixed[sel] = 1
    p.inv_mass[sel] = 0.0
    p.inv_inertia[sel] = 0.0
    p.vel[sel] = 0.0
    p.omega[sel] = 0.0
    if sim.energy_start is not None:
        sim.energy_start["total"] -= removed
        sim.energy_start["pe"] += float(np.sum(p.mass[sel] * (p.pos[sel] @ g)))
    return int(sel.sum())
