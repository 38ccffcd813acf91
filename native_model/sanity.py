"""Is the packing still one where a linear spring means anything?  Small functions of the state.

The linear contact of eqs. (3)-(5) is a model of small overlaps: past about 0.3 of the radius
two elements are pressed a third of the way into each other (the paper's 1 m disk reading
pressed the lower layers of the block two radii deep).  A run records, before the cut and at
its end, the block's height, the mean and largest overlap of touching element pairs (as a
fraction of the smaller radius) and the mean coordination number, and warns once when the
element-element overlap passes ``OVERLAP_LIMIT`` (blade and wall contacts are left out: a
blade may press harder where it cuts).
"""
import numpy as np

OVERLAP_LIMIT = 0.3


def pair_overlap_ratios(pos, radius, i, j):
    """overlap / min(r_i, r_j) of the touching pairs among (i, j)."""
    d = np.hypot(*(pos[j] - pos[i]).T)
    ov = radius[i] + radius[j] - d
    touch = ov > 0.0
    return ov[touch] / np.minimum(radius[i], radius[j])[touch]


def wall_contacts(pos, radius, elements, a, b):
    """How many of the element-wall candidate pairs touch (segments a-b)."""
    if len(elements) == 0:
        return 0
    e = pos[elements]
    ab = b - a
    s = np.clip(np.einsum("ij,ij->i", e - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0.0, 1.0)
    dist = np.hypot(*(a + s[:, None] * ab - e).T)
    return int(np.count_nonzero(dist < radius[elements]))


def packing_state(sim, surface=None):
    """Height of the block, overlaps and coordination of the current state (SI units)."""
    p, pr, wp, w = sim.particles, sim.pairs, sim.wpairs, sim.walls
    n, nw = int(pr.n[0]), int(wp.n[0])
    ratio = pair_overlap_ratios(p.pos, p.radius, pr.i[:n], pr.j[:n])
    active = w.active[wp.w[:nw]] != 0 if nw else np.zeros(0, bool)
    walls = wp.w[:nw][active]
    n_wall = wall_contacts(p.pos, p.radius, wp.i[:nw][active], w.a[walls], w.b[walls]) if nw else 0
    free = int(np.count_nonzero(p.fixed == 0))
    out = {"mean_overlap_ratio": float(ratio.mean()) if len(ratio) else 0.0,
           "max_overlap_ratio": float(ratio.max()) if len(ratio) else 0.0,
           "coordination_number": (2.0 * len(ratio) + n_wall) / max(free, 1),
           "touching_pairs": int(len(ratio)), "wall_contacts": n_wall}
    if surface is not None:
        out["consolidated_height"] = surface
    return out


def max_pair_overlap(sim):
    """The largest element-element overlap ratio now (0 without touching pairs)."""
    pr = sim.pairs
    n = int(pr.n[0])
    ratio = pair_overlap_ratios(sim.particles.pos, sim.particles.radius, pr.i[:n], pr.j[:n])
    return float(ratio.max()) if len(ratio) else 0.0
