"""Neighbour search: cell list -> half Verlet list with a skin, kept sorted.

The pair list holds every pair i < j with D < reach (r_i + r_j) + skin, in
lexicographic (i, j) order, so contact history moves to a rebuilt list by a
linear merge.  ``reach`` is 1 + the largest c_d (a tensile link must stay in
the list until it is cut).
"""
import math

import numpy as np

from .jit import njit
from .state import BROKEN


@njit
def segment_closest(px, py, ax, ay, bx, by):
    """Closest point of segment a-b to point p."""
    ex = bx - ax
    ey = by - ay
    ll = ex * ex + ey * ey
    s = 0.0
    if ll > 0.0:
        s = ((px - ax) * ex + (py - ay) * ey) / ll
        if s < 0.0:
            s = 0.0
        elif s > 1.0:
            s = 1.0
    return ax + s * ex, ay + s * ey


@njit
def build_pairs(pos, radius, reach, skin, out_i, out_j):
    """Fill out_i/out_j with the candidate pairs; returns how many there are.

    A return value larger than the capacity means overflow: nothing past the
    capacity was written and the caller must grow the buffers and call again.

    The cells are sized for the ordinary elements (all but the largest tenth: a few large
    ones, roots, do not make every cell large).  Two ordinary elements that can interact
    lie in the same or adjacent cells, so each cell is paired with itself and with its
    four forward neighbours (east, and the three cells of the next row), over the
    elements gathered in cell order: every such pair is met once, with no index test.  A
    large element searches as far as it can interact, the ordinary elements around it and
    the large ones of higher index.  The pairs are then put in (i, j) order by two counting
    sorts.
    """
    n = pos.shape[0]
    cap = out_i.shape[0]
    if n < 2:
        return 0
    rmax = radius.max()
    r_typ = rmax
    if radius.min() < rmax:
        r_typ = np.partition(radius, (9 * (n - 1)) // 10)[(9 * (n - 1)) // 10]
    cell = 2.0 * r_typ * reach + skin
    xmin = pos[:, 0].min()
    xmax = pos[:, 0].max()
    ymin = pos[:, 1].min()
    ymax = pos[:, 1].max()
    # the cell counts in floating point first: one far element (x = 1e20) would overflow an int
    fx = (xmax - xmin) / cell + 1.0
    fy = (ymax - ymin) / cell + 1.0
    while fx * fy > 4.0 * n + 64.0:      # scattered elements: coarser grid
        cell *= 2.0
        fx = (xmax - xmin) / cell + 1.0
        fy = (ymax - ymin) / cell + 1.0
    nx = int(fx)
    ny = int(fy)
    ncell = nx * ny
    cid = np.empty(n, np.int64)
    start = np.zeros(ncell + 2, np.int64)       # ordinary elements per cell (one spare cell)
    lstart = np.zeros(ncell + 1, np.int64)      # large elements per cell
    nlarge = 0
    for p in range(n):
        c = (min(int((pos[p, 1] - ymin) / cell), ny - 1) * nx
             + min(int((pos[p, 0] - xmin) / cell), nx - 1))
        cid[p] = c
        if radius[p] > r_typ:
            lstart[c + 1] += 1
            nlarge += 1
        else:
            start[c + 1] += 1
    for c in range(ncell):
        start[c + 1] += start[c]
        lstart[c + 1] += lstart[c]
    start[ncell + 1] = start[ncell]
    nord = n - nlarge
    # the ordinary elements gathered in cell order: index, x, y, r side by side
    order = np.empty(nord, np.uint32)
    xs = np.empty(nord)
    ys = np.empty(nord)
    rs = np.empty(nord)
    lorder = np.empty(nlarge, np.uint32)
    fill = start[:-2].copy()
    lfill = lstart[:-1].copy()
    for p in range(n):
        c = cid[p]
        if radius[p] > r_typ:
            lorder[lfill[c]] = p
            lfill[c] += 1
        else:
            q = fill[c]
            order[q] = p
            xs[q] = pos[p, 0]
            ys[q] = pos[p, 1]
            rs[q] = radius[p]
            fill[c] += 1
    # pass 1: every pair once, (min, max) in scan order (a second try with longer buffers when
    # the first fills them: the scan must not reallocate, a reassigned array slows it ~5x)
    ti = np.empty(8 * n + 64, np.uint32)
    tj = np.empty(8 * n + 64, np.uint32)
    m = _scan_pairs(pos, radius, reach, skin, rmax, cell, nx, ny, cid, start, order, xs, ys, rs,
                    lstart, lorder, ti, tj)
    if m >= ti.shape[0]:
        ti = np.empty(m + 1, np.uint32)
        tj = np.empty(m + 1, np.uint32)
        _scan_pairs(pos, radius, reach, skin, rmax, cell, nx, ny, cid, start, order, xs, ys, rs,
                    lstart, lorder, ti, tj)
    if m > cap:
        return m
    # pass 2: (i, j) order by two stable counting sorts, by j and then by i (no comparisons)
    cj = np.zeros(n + 1, np.int64)
    ci = np.zeros(n + 1, np.int64)
    for q in range(m):
        cj[tj[q] + 1] += 1
        ci[ti[q] + 1] += 1
    for i in range(n):
        cj[i + 1] += cj[i]
        ci[i + 1] += ci[i]
    ui = np.empty(m, np.uint32)
    uj = np.empty(m, np.uint32)
    for q in range(m):
        b = tj[q]
        w = cj[b]
        ui[w] = ti[q]
        uj[w] = b
        cj[b] = w + 1
    for q in range(m):
        a = ui[q]
        w = ci[a]
        out_i[w] = a
        out_j[w] = uj[q]
        ci[a] = w + 1
    return m


@njit
def _scan_pairs(pos, radius, reach, skin, rmax, cell, nx, ny, cid, start, order, xs, ys, rs, lstart, lorder,
                ti, tj):
    """Pass 1 of build_pairs: the pairs into ti, tj while they fit (the last slot is spare);
    returns how many there are.  The ordinary elements' candidates are written without a branch:
    each goes to slot min(m, last) and counts when it is within reach (the outcome of the
    distance test is close to a coin toss, a branch on it mispredicts)."""
    m = 0
    last = ti.shape[0] - 1
    ncell = nx * ny
    nlarge = lorder.shape[0]
    for c in range(ncell):
        gx = c % nx
        gy = c // nx
        # the rest of this cell and the east one: one run of the cell order
        end1 = start[c + 2] if gx + 1 < nx else start[c + 1]
        # the next row's three cells: another run
        lo2 = 0
        hi2 = 0
        if gy + 1 < ny:
            lo2 = start[c + nx - 1] if gx > 0 else start[c + nx]
            hi2 = start[c + nx + 2] if gx + 1 < nx else start[c + nx + 1]
        for qa in range(start[c], start[c + 1]):
            xa = xs[qa]
            ya = ys[qa]
            ra = rs[qa]
            a = order[qa]
            for run in range(2):
                lo = qa + 1 if run == 0 else lo2
                hi = end1 if run == 0 else hi2
                for qb_ in range(lo, hi):
                    qb = np.uint64(qb_)     # unsigned: no wraparound code in the innermost loop
                    dx = xs[qb] - xa
                    dy = ys[qb] - ya
                    lim = reach * (ra + rs[qb]) + skin
                    b = order[qb]
                    w = m if m < last else last
                    ti[w] = min(a, b)
                    tj[w] = max(a, b)
                    m += dx * dx + dy * dy < lim * lim
    # the large elements: the ordinary ones around them, and the large ones of higher index
    for s in range(nlarge):
        i = lorder[s]
        k = int(math.ceil((reach * (radius[i] + rmax) + skin) / cell))
        ci = cid[i]
        cxi = ci % nx
        cyi = ci // nx
        for gy in range(max(cyi - k, 0), min(cyi + k + 1, ny)):
            for gx in range(max(cxi - k, 0), min(cxi + k + 1, nx)):
                c = gy * nx + gx
                for q in range(start[c], start[c + 1]):
                    dx = xs[q] - pos[i, 0]
                    dy = ys[q] - pos[i, 1]
                    lim = reach * (radius[i] + rs[q]) + skin
                    if dx * dx + dy * dy < lim * lim:
                        if m < last:
                            ti[m] = min(i, order[q])
                            tj[m] = max(i, order[q])
                        m += 1
                for q in range(lstart[c], lstart[c + 1]):
                    j = lorder[q]
                    if j <= i:
                        continue
                    dx = pos[j, 0] - pos[i, 0]
                    dy = pos[j, 1] - pos[i, 1]
                    lim = reach * (radius[i] + radius[j]) + skin
                    if dx * dx + dy * dy < lim * lim:
                        if m < last:
                            ti[m] = i
                            tj[m] = j
                        m += 1
    return m


@njit
def build_wall_pairs(pos, radius, wa, wb, active, skin, out_i, out_w):
    """Candidate element-wall pairs (distance to an active segment < r + skin), (i, w) order.
    An element outside a wall's box grown by r_max + skin is not tested against it."""
    cap = out_i.shape[0]
    count = 0
    nw = wa.shape[0]
    grow = radius.max() + skin
    box = np.empty((nw, 4))
    for w in range(nw):
        box[w, 0] = min(wa[w, 0], wb[w, 0]) - grow
        box[w, 1] = max(wa[w, 0], wb[w, 0]) + grow
        box[w, 2] = min(wa[w, 1], wb[w, 1]) - grow
        box[w, 3] = max(wa[w, 1], wb[w, 1]) + grow
    for i in range(pos.shape[0]):
        px = pos[i, 0]
        py = pos[i, 1]
        for w in range(nw):
            if not active[w] or px < box[w, 0] or px > box[w, 1] or py < box[w, 2] or py > box[w, 3]:
                continue
            qx, qy = segment_closest(px, py, wa[w, 0], wa[w, 1], wb[w, 0], wb[w, 1])
            dx = qx - px
            dy = qy - py
            lim = radius[i] + skin
            if dx * dx + dy * dy < lim * lim:
                if count < cap:
                    out_i[count] = i
                    out_w[count] = w
                count += 1
    return count


@njit
def _in_sorted(keys, n, key):
    lo = 0
    hi = n
    while lo < hi:
        mid = (lo + hi) // 2
        if keys[mid] < key:
            lo = mid + 1
        else:
            hi = mid
    return lo < n and keys[lo] == key


@njit
def _merge_into(keys, n0, add, na):
    """keys[:n0] and add[:na], both sorted, merged into keys[:n0 + na] in place, from the back:
    the cost is what moves, not the size of the set."""
    a = n0 - 1
    w = n0 + na - 1
    for b in range(na - 1, -1, -1):
        while a >= 0 and keys[a] > add[b]:
            keys[w] = keys[a]
            a -= 1
            w -= 1
        keys[w] = add[b]
        w -= 1


@njit
def transfer_pairs(old, new, n_new, nbody, broken):
    """Carry es/ft/flags from the old sorted list to the new one (a merge).

    Cut pairs (BROKEN) that drop out of the list are remembered in ``broken``
    so that they stay unlinked if they meet again.  Returns False when
    ``broken`` is full (the caller grows it, rebuilds ``new`` and retries; ``old`` and
    ``broken`` are unchanged).
    """
    n_old = old.n[0]
    nb0 = broken.n[0]
    # the cut pairs that drop out, in key order (the merge walks the old list in order)
    dropped = np.empty(n_old, np.int64)
    nd = 0
    a = 0
    ka = np.int64(old.i[0]) * nbody + old.j[0] if n_old > 0 else np.int64(-1)
    for b in range(n_new):
        kb = np.int64(new.i[b]) * nbody + new.j[b]
        while a < n_old and ka < kb:
            if old.flags[a] & BROKEN and not _in_sorted(broken.keys, nb0, ka):
                dropped[nd] = ka
                nd += 1
            a += 1
            if a < n_old:
                ka = np.int64(old.i[a]) * nbody + old.j[a]
        if a < n_old and ka == kb:
            new.es[b] = old.es[a]
            new.ft[b] = old.ft[a]
            new.sep[b] = old.sep[a]
            new.mr[b] = old.mr[a]
            new.flags[b] = old.flags[a]
            a += 1
            if a < n_old:
                ka = np.int64(old.i[a]) * nbody + old.j[a]
        else:
            new.es[b] = 0.0
            new.ft[b] = 0.0
            new.sep[b] = 0.0
            new.mr[b] = 0.0
            new.flags[b] = 0
            if _in_sorted(broken.keys, nb0, kb):
                new.flags[b] = BROKEN
    while a < n_old:
        ka = np.int64(old.i[a]) * nbody + old.j[a]
        if old.flags[a] & BROKEN and not _in_sorted(broken.keys, nb0, ka):
            dropped[nd] = ka
            nd += 1
        a += 1
    if nb0 + nd > broken.keys.shape[0]:
        return False
    if nd > 0:
        _merge_into(broken.keys, nb0, dropped, nd)
        broken.n[0] = nb0 + nd
    new.n[0] = n_new
    return True


@njit
def transfer_wall_pairs(old, new, n_new, nwall):
    n_old = old.n[0]
    a = 0
    for b in range(n_new):
        kb = np.int64(new.i[b]) * nwall + new.w[b]
        while a < n_old and np.int64(old.i[a]) * nwall + old.w[a] < kb:
            a += 1
        if a < n_old and np.int64(old.i[a]) * nwall + old.w[a] == kb:
            new.es[b] = old.es[a]
            new.mr[b] = old.mr[a]
            new.flags[b] = old.flags[a]
            a += 1
        else:
            new.es[b] = 0.0
            new.mr[b] = 0.0
            new.flags[b] = 0
    new.n[0] = n_new


@njit
def copy_pairs(src, dst):
    n = src.n[0]
    dst.i[:n] = src.i[:n]
    dst.j[:n] = src.j[:n]
    dst.es[:n] = src.es[:n]
    dst.ft[:n] = src.ft[:n]
    dst.sep[:n] = src.sep[:n]
    dst.mr[:n] = src.mr[:n]
    dst.flags[:n] = src.flags[:n]
    dst.n[0] = n


@njit
def copy_wall_pairs(src, dst):
    n = src.n[0]
    dst.i[:n] = src.i[:n]
    dst.w[:n] = src.w[:n]
    dst.es[:n] = src.es[:n]
    dst.mr[:n] = src.mr[:n]
    dst.flags[:n] = src.flags[:n]
    dst.n[0] = n
