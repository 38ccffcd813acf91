"""Is the packing still one where a linear spring means anything?  Small functions of the state.

The linear contact of eqs. (3)-(5) is a model of small overlaps: past about 0.3 of the radius
two elements are pressed a third of the way into each other (the paper's 1 m disk reading
pressed the lower layers of the block two radii deep).  A run records, before the cut and at
its end, the block's height, the mean and largest overlap of touching element pairs (as a
fraction of the smaller radius) and the mean coordination number, and warns once when the
element-element overlap passes ``OVERLAP_LIMIT`` (blade and wall contacts are left out: a
blade may press harder where it cuts).
"""
import math

import numpy as np

OVERLAP_LIMIT = 0.3
ENERGY_LIMIT = 0.01          # the budget's drift a run may show before it says why
CLOSE_FRACTION = 0.008       # dt = this x the shortest dashpot time scale keeps the drift under 1 %
DRIFT_MARGIN = 0.4           # the suggested dt: the first-order estimate, less the rows' phase (2x) and 25 %


def centre_distances(pos, i, j):
    """|x_j - x_i| of the pairs (i, j), in 2D (hypot) or 3D."""
    d = pos[j] - pos[i]
    return np.hypot(*d.T) if d.shape[1] == 2 else np.sqrt(np.einsum("ij,ij->i", d, d))


def pair_overlap_ratios(pos, radius, i, j):
    """overlap / min(r_i, r_j) of the touching pairs among (i, j)."""
    d = centre_distances(pos, i, j)
    ov = radius[i] + radius[j] - d
    touch = ov > 0.0
    return ov[touch] / np.minimum(radius[i], radius[j])[touch]


def wall_touching(pos, radius, elements, a, b):
    """Which of the element-wall candidate pairs touch (element centres' distance to segments a-b
    below their radius): a boolean mask."""
    e = pos[elements]
    ab = b - a
    s = np.clip(np.einsum("ij,ij->i", e - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0.0, 1.0)
    return np.hypot(*(a + s[:, None] * ab - e).T) < radius[elements]


def walls_touching(sim, elements, walls):
    """Which element-wall pairs touch: 2D segments (``wall_touching``) or 3D faces (planes and
    triangles; an element on a mesh's joint touches two of its triangles here, one in the step
    loop)."""
    p, W = sim.particles, sim.walls
    if p.pos.shape[1] == 2:
        return wall_touching(p.pos, p.radius, elements, W.a[walls], W.b[walls])
    from .kernel3d.geometry import face_gaps
    return face_gaps(W, p.pos, np.asarray(elements, np.int64), np.asarray(walls, np.int64)) < p.radius[elements]


def packing_state(sim, surface=None):
    """Height of the block, overlaps and coordination of the current state (SI units)."""
    p, pr, wp, w = sim.particles, sim.pairs, sim.wpairs, sim.walls
    n, nw = int(pr.n[0]), int(wp.n[0])
    ratio = pair_overlap_ratios(p.pos, p.radius, pr.i[:n], pr.j[:n])
    active = w.active[wp.w[:nw]] != 0 if nw else np.zeros(0, bool)
    walls, elements = wp.w[:nw][active], wp.i[:nw][active]
    n_wall = int(np.count_nonzero(walls_touching(sim, elements, walls))) if len(elements) else 0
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


def contact_types(sim):
    """The contact types touching now, named as the stable-dt bounds name them (stability.py):
    "a-b" for two free elements (materials in the scene's order), "a-b(fixed)" for a free a on a fixed b,
    "a-w" for a free element on a wall of material w."""
    p, pr, wp, W = sim.particles, sim.pairs, sim.wpairs, sim.walls
    names = sim.scene.material_names
    m = len(names)
    out = set()
    n = int(pr.n[0])
    if n:
        i, j = pr.i[:n], pr.j[:n]
        touch = centre_distances(p.pos, i, j) < p.radius[i] + p.radius[j]
        fi, fj = p.fixed[i][touch].astype(np.int64), p.fixed[j][touch].astype(np.int64)
        mi, mj = p.material[i][touch].astype(np.int64), p.material[j][touch].astype(np.int64)
        free, one = (fi == 0) | (fj == 0), fi != fj                      # one fixed: the free one first
        lo = np.where(one, np.where(fi == 0, mi, mj), np.minimum(mi, mj))
        hi = np.where(one, np.where(fi == 0, mj, mi), np.maximum(mi, mj))
        for code in np.unique(((lo * m + hi) * 2 + one)[free]).tolist():
            pair, fixed = divmod(code, 2)
            a, b = divmod(pair, m)
            out.add(f"{names[a]}-{names[b]}" + ("(fixed)" if fixed else ""))
    nw = int(wp.n[0])
    if nw:
        e, w = wp.i[:nw].astype(np.int64), wp.w[:nw].astype(np.int64)
        keep = (W.active[w] != 0) & (p.fixed[e] == 0)
        e, w = e[keep], w[keep]
        if len(e):
            touch = walls_touching(sim, e, w)
            for code in np.unique(p.material[e][touch].astype(np.int64) * m
                                  + W.material[w][touch].astype(np.int64)).tolist():
                out.add(f"{names[code // m]}-{names[code % m]}")
    return out


def energy_residual(kinetic, elastic, potential, dissipated, work):
    """The largest drift of the energy budget (kinetic + elastic + potential + dissipated - external
    work) from its start, over the energy that flowed (dissipated at the end, the largest external
    work, the budget at the start); nan when any term is not finite.  The summary's "energy residual"."""
    ke, el, pe, diss, w = (np.asarray(a, float) for a in (kinetic, elastic, potential, dissipated, work))
    budget = ke + el + pe + diss - w
    if not len(budget) or not np.isfinite(budget).all():
        return float("nan")
    flowed = abs(diss[-1]) + float(np.abs(w).max()) + abs(budget[0])
    return float(np.abs(budget - budget[0]).max() / flowed) if flowed > 0 else 0.0


def dashpot_time_scales(bounds, dt, seen=None):
    """The dashpot contacts (of the types in ``seen``, if given) whose relaxation time tau = m_eff / eta spans fewer than 1 / CLOSE_FRACTION
    steps of dt, shortest first: [{contact, kind, tau (s), steps}].  The kernel books a dashpot's loss
    with the velocity of the step before while the kick takes its force through the step's mean
    velocity; the budget's rows then miss up to about dt / tau of what the dashpot takes (two_disks:
    11.7 % with a row every step at dt / tau = 0.118, first order in dt)."""
    out = []
    for b in bounds:
        if seen is not None and b.contact not in seen:
            continue
        if b.kind in ("normal", "tangential") and 0.0 < b.c < math.inf and b.m_eff > 0:
            tau = b.m_eff / b.c
            if tau * CLOSE_FRACTION < dt:
                out.append({"contact": b.contact, "kind": b.kind, "tau": tau, "steps": tau / dt})
    return sorted(out, key=lambda c: c["tau"])


def energy_warning(residual, bounds, dt, seen=None):
    """(warning text, meta record) when the measured residual exceeds ENERGY_LIMIT, else (None, None);
    seen: the contact types the run's rows found touching (contact_types), the dashpots named among them."""
    if not (math.isfinite(residual) and residual > ENERGY_LIMIT):
        return None, None
    fast = dashpot_time_scales(bounds, dt, seen)
    record = {"residual": residual, "limit": ENERGY_LIMIT, "contacts": fast}
    if not fast:
        return (f"the energy budget drifts by {100 * residual:.2g} % of the energy that flowed (over "
                f"{100 * ENERGY_LIMIT:g} %), and no dashpot's time scale explains it: check the run's stages "
                "(walls taken out, fixed elements) and dt"), record
    # the drift is first order in dt; where the rows fall against a contact's start moves the largest
    # drift by up to 2x (two_disks: 5.7 % with rows every 10 steps, 11.7 % with a row every step), hence
    # the margin; never finer than the bound every listed dashpot closes under
    close = max(DRIFT_MARGIN * dt * ENERGY_LIMIT / residual, CLOSE_FRACTION * fast[0]["tau"])
    record["closes_at_dt"] = close
    names = ", ".join(f"{c['contact']} {c['kind']} (tau = m_eff / eta = {c['tau']:.3g} s, {c['steps']:.3g} steps)"
                      for c in fast[:3]) + (f" and {len(fast) - 3} more" if len(fast) > 3 else "")
    return (f"the energy budget drifts by {100 * residual:.2g} % of the energy that flowed (over "
            f"{100 * ENERGY_LIMIT:g} %): the leapfrog update books a dashpot whose time scale tau spans few steps "
            f"up to dt / tau off, here {names}; dt <= {close:.2g} s closes it within 1 % (the drift is first "
            "order in dt; the forces are not in question, only the bookkeeping)"), record
