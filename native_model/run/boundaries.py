"""Boundaries changed between stages: container sides taken out (their contacts' energy booked as
dissipated) and the floor's bottom layer fixed."""
import numpy as np

from .. import kernel
from ..params import KN, KR, KS


def wall_contact_energy(sim, walls):
    """Spring energy (J) of the element contacts with the given walls: normal, tangential, rolling."""
    p, wp, W = sim.particles, sim.wpairs, sim.walls
    n = wp.n[0]
    sel = np.isin(wp.w[:n], np.asarray(walls, np.int64))
    e = 0.0
    for k in np.flatnonzero(sel):
        i, w = int(wp.i[k]), int(wp.w[k])
        a, b, c = W.a[w], W.b[w], p.pos[i]
        ab = b - a
        t = min(max(float((c - a) @ ab / (ab @ ab)), 0.0), 1.0) if ab @ ab > 0 else 0.0
        overlap = p.radius[i] - float(np.hypot(*(c - a - t * ab)))
        vals = sim.PW[p.material[i], W.material[w]]
        if overlap > 0:
            e += 0.5 * vals[KN] * overlap * overlap
        if wp.es[k] != 0.0 and vals[KS] > 0:
            e += 0.5 * wp.es[k] ** 2 / vals[KS]
        if wp.mr[k] != 0.0 and vals[KR] > 0:
            e += 0.5 * wp.mr[k] ** 2 / vals[KR]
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
    y0, r = blk["origin"][1], blk["radius"]
    sel = (p.fixed == 0) & (p.pos[:, 1] - p.radius < y0 + 0.5 * r)
    g = sim.scene.gravity
    removed = float(np.sum(0.5 * p.mass[sel] * np.sum(p.vel[sel] ** 2, axis=1)
                           + 0.5 * p.inertia[sel] * p.omega[sel] ** 2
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
