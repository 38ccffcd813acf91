"""Links made outside the step loop: at t = 0 along the roots, at the form_links stage between every
touching pair of tension-capable elements, and what the cut did to them."""
import numpy as np

from ..params import CD, KT
from ..sanity import centre_distances
from ..state import BONDED, BROKEN


def form_links(sim, tolerance):
    """Link every pair of tension-capable elements closer than (1 + tol)(r_i + r_j),
    stress-free (the link's rest separation is the current one)."""
    p, pr = sim.particles, sim.pairs
    n = pr.n[0]
    i, j = pr.i[:n], pr.j[:n]
    d = centre_distances(p.pos, i, j)
    sr = p.radius[i] + p.radius[j]
    kt = sim.P[p.material[i], p.material[j], 5]
    sel = (d <= (1.0 + tolerance) * sr) & (kt > 0) & ((pr.flags[:n] & BROKEN) == 0)
    pr.flags[:n][sel] |= BONDED
    pr.ft[:n][sel] = 0.0
    pr.sep[:n][sel] = np.maximum(d[sel] - sr[sel], 0.0)
    return int(np.count_nonzero(sel))


def link_keys(sim):
    """The intact links as a set of element-pair keys."""
    i, j, _ = sim.links()
    return set((i.astype(np.int64) << 32 | j.astype(np.int64)).tolist())


def crack_count(before, after, breaks):
    """What the cut did to the links: links_broken counts every cut (a pair that breaks, touches, re-links
    and breaks again counts twice); cracks_open are links of the cut's start that are gone at its
    end; links_reformed the breaks that did not leave a crack (re-linked since)."""
    breaks = int(round(breaks))
    open_ = len(before - after)
    return {"links_at_start": len(before), "links_at_end": len(after), "links_broken": breaks,
            "cracks_open": open_, "links_new": len(after - before), "links_reformed": max(breaks - open_, 0)}


def link_at_start(sim, chosen, reach):
    """Link the neighbour-list pairs that ``chosen(i, j, mi, mj)`` picks, are within reach(i, j, sum of
    radii) (centre distance) and whose materials have a link (k_t > 0), each at its present gap.
    Returns the number linked."""
    p, pr = sim.particles, sim.pairs
    n = pr.n[0]
    i, j = pr.i[:n].astype(np.int64), pr.j[:n].astype(np.int64)
    mi, mj = p.material[i], p.material[j]
    d = centre_distances(p.pos, i, j)
    sr = p.radius[i] + p.radius[j]
    sel = chosen(i, j, mi, mj) & (d <= reach(mi, mj, sr)) & (sim.P[mi, mj, KT] > 0)
    pr.flags[:n][sel] |= BONDED
    pr.sep[:n][sel] = np.maximum(d[sel] - sr[sel], 0.0)
    return int(np.count_nonzero(sel))


def link_material_pairs(sim, pairs, tolerance=1e-6):
    """Initial links (straight roots): touching pairs of the given material pairs."""
    names = sim.scene.material_names
    wanted = {tuple(sorted((names.index(a), names.index(b)))) for a, b in pairs}

    def chosen(i, j, mi, mj):
        return np.array([tuple(sorted((a, b))) in wanted for a, b in zip(mi.tolist(), mj.tolist())], bool)
    return link_at_start(sim, chosen, lambda mi, mj, sr: (1.0 + tolerance) * sr)


def link_element_pairs(sim, wanted):
    """Initial links along grown roots: the given element pairs (i, j), each linked at its present gap
    when it is a pair of the neighbour list within the link's reach (1 + c_d)(r_i + r_j)."""
    size = sim.particles.radius.size
    w = np.asarray(wanted, np.int64).reshape(-1, 2)
    want = np.minimum(w[:, 0], w[:, 1]) * size + np.maximum(w[:, 0], w[:, 1])

    def chosen(i, j, mi, mj):
        return np.isin(np.minimum(i, j) * size + np.maximum(i, j), want)
    return link_at_start(sim, chosen, lambda mi, mj, sr: (1.0 + sim.P[mi, mj, CD]) * sr * (1.0 + 1e-9))
