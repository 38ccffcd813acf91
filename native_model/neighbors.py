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

    The cells are sized for the median element, so that a few large ones (roots)
    do not make every cell large: a pair of two ordinary elements is found by the
    smaller index in its 3 x 3 stencil, a pair with a large element by the large one
    in a stencil wide enough for it.  The pairs are then put in (i, j) order by a
    counting sort on i and a small sort of each i's partners.
    """
    n = pos.shape[0]
    cap = out_i.shape[0]
    if n < 2:
        return 0
    rmax = radius.max()
    r_typ = np.median(radius)
    cell = 2.0 * r_typ * reach + skin
    xmin = pos[:, 0].min()
    xmax = pos[:, 0].max()
    ymin = pos[:, 1].min()
    ymax = pos[:, 1].max()
    nx = int((xmax - xmin) / cell) + 1
    ny = int((ymax - ymin) / cell) + 1
    while nx * ny > 4 * n + 64:          # scattered elements: coarser grid
        cell *= 2.0
        nx = int((xmax - xmin) / cell) + 1
        ny = int((ymax - ymin) / cell) + 1
    ncell = nx * ny
    cx = np.empty(n, np.int64)
    cy = np.empty(n, np.int64)
    start = np.zeros(ncell + 1, np.int64)
    for p in range(n):
        cx[p] = min(int((pos[p, 0] - xmin) / cell), nx - 1)
        cy[p] = min(int((pos[p, 1] - ymin) / cell), ny - 1)
        start[cy[p] * nx + cx[p] + 1] += 1
    for c in range(ncell):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, np.int64)
    for p in range(n):
        c = cy[p] * nx + cx[p]
        order[fill[c]] = p
        fill[c] += 1
    # two elements no larger than the median are within one cell when they interact, so the
    # 3 x 3 stencil finds their pair; a larger element searches as far as it can interact
    # pass 1: find the pairs (lo, hi) once each, in scan order
    m = 0
    ordered = True
    cap_tmp = 8 * n + 64
    ti = np.empty(cap_tmp, np.int64)
    tj = np.empty(cap_tmp, np.int64)
    for i in range(n):
        large_i = radius[i] > r_typ
        k = 1
        if large_i:
            k = int(math.ceil((reach * (radius[i] + rmax) + skin) / cell))
        for gy in range(max(cy[i] - k, 0), min(cy[i] + k + 1, ny)):
            for gx in range(max(cx[i] - k, 0), min(cx[i] + k + 1, nx)):
                c = gy * nx + gx
                for q in range(start[c], start[c + 1]):
                    j = order[q]
                    if j == i:
                        continue
                    large_j = radius[j] > r_typ
                    # who finds the pair: the large one, else the smaller index
                    if large_i and large_j:
                        if j < i:
                            continue
                    elif large_j:
                        continue
                    elif not large_i and j < i:
                        continue
                    dx = pos[j, 0] - pos[i, 0]
                    dy = pos[j, 1] - pos[i, 1]
                    lim = reach * (radius[i] + radius[j]) + skin
                    if dx * dx + dy * dy < lim * lim:
                        if m == cap_tmp:
                            cap_tmp *= 2
                            bi = np.empty(cap_tmp, np.int64)
                            bj = np.empty(cap_tmp, np.int64)
                            bi[:m] = ti[:m]
                            bj[:m] = tj[:m]
                            ti = bi
                            tj = bj
                        a = min(i, j)
                        if m > 0 and a < ti[m - 1]:
                            ordered = False
                        ti[m] = a
                        tj[m] = max(i, j)
                        m += 1
    if m > cap:
        return m
    if ordered:
        # the usual case (no large element found a partner of smaller index): the pairs came
        # out in i order, only each i's partners need sorting
        out_i[:m] = ti[:m]
        out_j[:m] = tj[:m]
        lo = 0
        while lo < m:
            hi = lo + 1
            while hi < m and out_i[hi] == out_i[lo]:
                hi += 1
            _sort_run(out_j, lo, hi)
            lo = hi
        return m
    # pass 2: counting sort by i, then each i's partners in order
    cnt = np.zeros(n + 1, np.int64)
    for q in range(m):
        cnt[ti[q] + 1] += 1
    for i in range(n):
        cnt[i + 1] += cnt[i]
    pos_w = cnt[:-1].copy()
    for q in range(m):
        a = ti[q]
        out_i[pos_w[a]] = a
        out_j[pos_w[a]] = tj[q]
        pos_w[a] += 1
    for i in range(n):
        _sort_run(out_j, cnt[i], cnt[i + 1])
    return m


@njit
def _sort_run(a, lo, hi):
    """Insertion sort of a[lo:hi] (an element's few partners)."""
    for q in range(lo + 1, hi):
        v = a[q]
        b = q - 1
        while b >= lo and a[b] > v:
            a[b + 1] = a[b]
            b -= 1
        a[b + 1] = v


@njit
def build_wall_pairs(pos, radius, wa, wb, active, skin, out_i, out_w):
    """Candidate element-wall pairs (distance to an active segment < r + skin), (i, w) order."""
    cap = out_i.shape[0]
    count = 0
    for i in range(pos.shape[0]):
        for w in range(wa.shape[0]):
            if not active[w]:
                continue
            qx, qy = segment_closest(pos[i, 0], pos[i, 1], wa[w, 0], wa[w, 1], wb[w, 0], wb[w, 1])
            dx = qx - pos[i, 0]
            dy = qy - pos[i, 1]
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
def transfer_pairs(old, new, n_new, nbody, broken):
    """Carry es/ft/flags from the old sorted list to the new one (a merge).

    Cut pairs (BROKEN) that drop out of the list are remembered in ``broken``
    so that they stay unlinked if they meet again.  Returns False when
    ``broken`` is full (the caller grows it and retries; nothing is changed).
    """
    n_old = old.n[0]
    # first count the cut pairs that will drop out, so a full set changes nothing
    lost = 0
    a = 0
    b = 0
    while a < n_old:
        ka = np.int64(old.i[a]) * nbody + old.j[a]
        while b < n_new and np.int64(new.i[b]) * nbody + new.j[b] < ka:
            b += 1
        if not (b < n_new and np.int64(new.i[b]) * nbody + new.j[b] == ka):
            if old.flags[a] & BROKEN:
                lost += 1
        a += 1
    if broken.n[0] + lost > broken.keys.shape[0]:
        return False
    a = 0
    nb = broken.n[0]
    for b in range(n_new):
        kb = np.int64(new.i[b]) * nbody + new.j[b]
        while a < n_old and np.int64(old.i[a]) * nbody + old.j[a] < kb:
            if old.flags[a] & BROKEN:            # dropped: remember it
                broken.keys[nb] = np.int64(old.i[a]) * nbody + old.j[a]
                nb += 1
            a += 1
        if a < n_old and np.int64(old.i[a]) * nbody + old.j[a] == kb:
            new.es[b] = old.es[a]
            new.ft[b] = old.ft[a]
            new.sep[b] = old.sep[a]
            new.mr[b] = old.mr[a]
            new.flags[b] = old.flags[a]
            a += 1
        else:
            new.es[b] = 0.0
            new.ft[b] = 0.0
            new.sep[b] = 0.0
            new.mr[b] = 0.0
            new.flags[b] = 0
            if broken.n[0] > 0 and _in_sorted(broken.keys, broken.n[0], kb):
                new.flags[b] = BROKEN
    while a < n_old:
        if old.flags[a] & BROKEN:
            broken.keys[nb] = np.int64(old.i[a]) * nbody + old.j[a]
            nb += 1
        a += 1
    if nb > broken.n[0]:
        broken.keys[:nb].sort()
        broken.n[0] = nb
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
