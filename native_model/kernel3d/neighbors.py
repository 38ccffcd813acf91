"""Neighbour lists of the 3D engine: cell lists for the element pairs, a box test and the face
distance for the element-face pairs.  Both lists come out sorted ((i, j) and (i, w)), so the
contact history is carried over by 2D's merges (``neighbors.transfer_pairs``,
``transfer_wall_pairs``: they copy a vector spring's row as they copy a scalar)."""
import numpy as np

from ..jit import njit
from .geometry import face_gap
from .state import PLANE


@njit
def build_pairs3(pos, radius, reach, skin, out_i, out_j):
    """Candidate pairs (D < reach (r_i + r_j) + skin) into out_i, out_j in (i, j) order; returns
    how many there are (more than the capacity: nothing past it was written, grow and call
    again).  Cells of 2 r_max reach + skin: every partner lies in the 27 cells around."""
    n = pos.shape[0]
    cap = out_i.shape[0]
    if n < 2:
        return 0
    cell = 2.0 * radius.max() * reach + skin
    lo = np.empty(3)
    f = np.empty(3)
    for d in range(3):
        lo[d] = pos[:, d].min()
    for _ in range(64):
        tot = 1.0
        for d in range(3):
            f[d] = (pos[:, d].max() - lo[d]) / cell + 1.0
            tot *= f[d]
        if tot <= 4.0 * n + 64.0:
            break
        cell *= 2.0
    gx = int(f[0])
    gy = int(f[1])
    gz = int(f[2])
    ncell = gx * gy * gz
    cid = np.empty(n, np.int64)
    start = np.zeros(ncell + 1, np.int64)
    for p in range(n):
        cx = min(int((pos[p, 0] - lo[0]) / cell), gx - 1)
        cy = min(int((pos[p, 1] - lo[1]) / cell), gy - 1)
        cz = min(int((pos[p, 2] - lo[2]) / cell), gz - 1)
        c = (cz * gy + cy) * gx + cx
        cid[p] = c
        start[c + 1] += 1
    for c in range(ncell):
        start[c + 1] += start[c]
    order = np.empty(n, np.int64)
    fill = start[:-1].copy()
    for p in range(n):
        order[fill[cid[p]]] = p
        fill[cid[p]] += 1
    m = 0
    found = np.empty(n, np.int64)
    for i in range(n):
        c = cid[i]
        cx = c % gx
        cy = (c // gx) % gy
        cz = c // (gx * gy)
        nf = 0
        for zz in range(max(cz - 1, 0), min(cz + 2, gz)):
            for yy in range(max(cy - 1, 0), min(cy + 2, gy)):
                for xx in range(max(cx - 1, 0), min(cx + 2, gx)):
                    cc = (zz * gy + yy) * gx + xx
                    for q in range(start[cc], start[cc + 1]):
                        j = order[q]
                        if j <= i:
                            continue
                        dx = pos[j, 0] - pos[i, 0]
                        dy = pos[j, 1] - pos[i, 1]
                        dz = pos[j, 2] - pos[i, 2]
                        lim = reach * (radius[i] + radius[j]) + skin
                        if dx * dx + dy * dy + dz * dz < lim * lim:
                            found[nf] = j
                            nf += 1
        if nf > 1:
            found[:nf].sort()
        for q in range(nf):
            if m < cap:
                out_i[m] = i
                out_j[m] = found[q]
            m += 1
    return m


@njit
def build_face_pairs(pos, radius, faces, skin, out_i, out_w):
    """Candidate element-face pairs in (i, w) order: an active face within r + skin (behind a plane
    counts: its half-space is solid).  A triangle's box grown by r_max + skin is tested first."""
    cap = out_i.shape[0]
    nw = faces.kind.shape[0]
    grow = radius.max() + skin
    box = np.empty((nw, 6))
    for w in range(nw):
        for d in range(3):
            box[w, 2 * d] = min(faces.a[w, d], faces.b[w, d], faces.c[w, d]) - grow
            box[w, 2 * d + 1] = max(faces.a[w, d], faces.b[w, d], faces.c[w, d]) + grow
    count = 0
    for i in range(pos.shape[0]):
        px = pos[i, 0]
        py = pos[i, 1]
        pz = pos[i, 2]
        for w in range(nw):
            if not faces.active[w]:
                continue
            if faces.kind[w] != PLANE and (px < box[w, 0] or px > box[w, 1] or py < box[w, 2]
                                           or py > box[w, 3] or pz < box[w, 4] or pz > box[w, 5]):
                continue
            d, _, _, _ = face_gap(faces, w, px, py, pz)
            if d < radius[i] + skin:
                if count < cap:
                    out_i[count] = i
                    out_w[count] = w
                count += 1
    return count
