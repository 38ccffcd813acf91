"""Wall contacts: elements against the segments of the walls and the blade, one contact per
element per wall body (the closest of its segments), through the same contact sequence as pairs
(``contact.py``).
"""
import math

import numpy as np

from ..jit import njit_step
from ..laws.rolling import rolling_resistance
from ..neighbors import segment_closest
from ..params import ETA_N, ETA_S, KN, KR, KS, MU, MU_R
from ..state import TOUCHING
from .contact import compressed_contact, contact_force, open_contact, spring_energy
from .layout import DISS, EL, MAXOVERLAP, NCONTACT


@njit_step
def _wall_d2(pos, i, walls, w):
    """Squared distance from element i's centre to its closest point on segment w."""
    qx, qy = segment_closest(pos[i, 0], pos[i, 1], walls.a[w, 0], walls.a[w, 1], walls.b[w, 0], walls.b[w, 1])
    dx = qx - pos[i, 0]
    dy = qy - pos[i, 1]
    return dx * dx + dy * dy


@njit_step
def _inside_body(walls, body, x, y):
    """Is (x, y) inside the closed counter-clockwise polygon of a body's active segments (the blade:
    left of every segment, and at least three of them)?"""
    n = 0
    for q in range(walls.a.shape[0]):
        if walls.body[q] == body and walls.active[q]:
            ax = walls.a[q, 0]
            ay = walls.a[q, 1]
            if (walls.b[q, 0] - ax) * (y - ay) - (walls.b[q, 1] - ay) * (x - ax) <= 0.0:
                return False
            n += 1
    return n >= 3


@njit_step
def _body_contact(wp, walls, pos, k, d2, lo, hi, PW, mat):
    """Is wall pair k its body's contact with the element (the closest of the body's segments in the
    element's run [lo, hi) of pairs; ties: the first)?  If so, it takes over the spring of a sibling
    segment that held the contact until now (the element slid across a joint or round the blade's
    tip): one contact per element per body, its tangential history carried.  Returns the
    dissipated energy of stale siblings as well (-1.0 when k is not the body's contact)."""
    i = wp.i[k]
    body = walls.body[wp.w[k]]
    for q in range(lo, hi):
        w2 = wp.w[q]
        if q != k and walls.body[w2] == body:
            d2q = _wall_d2(pos, i, walls, w2)
            if d2q < d2 or (d2q == d2 and q < k):
                return -1.0
    diss = 0.0
    for q in range(lo, hi):
        w2 = wp.w[q]
        if q != k and walls.body[w2] == body and (wp.flags[q] & TOUCHING):
            if (wp.flags[k] & TOUCHING) == 0:
                wp.es[k] = wp.es[q]
                wp.mr[k] = wp.mr[q]
                wp.flags[k] |= TOUCHING
                wp.es[q] = 0.0
                wp.mr[q] = 0.0
                wp.flags[q] &= ~TOUCHING
            else:                                   # two held at once (an old state): one is lost
                diss += open_contact(wp, q, PW[mat[i], walls.material[w2], KS], PW[mat[i], walls.material[w2], KR])
    return diss


@njit_step
def wall_forces(p, walls, wp, PW, dt, use_rolling, cap_dashpot, contact_arm, measure, acc, meas):
    pos = p.pos
    vel = p.vel
    om = p.omega
    rad = p.radius
    mat = p.material
    F = p.force
    T = p.torque
    diss = 0.0
    elastic = 0.0
    ncontact = 0
    maxov = 0.0
    nwp = wp.n[0]
    lo = 0
    hi = 0
    for k_ in range(nwp):
        k = np.uint64(k_)
        i = wp.i[k]
        w = wp.w[k]
        if k_ >= hi:                  # the element's run of wall pairs (the list is sorted by element)
            lo = k_
            hi = k_ + 1
            while hi < nwp and wp.i[hi] == i:
                hi += 1
        qx, qy = segment_closest(pos[i, 0], pos[i, 1], walls.a[w, 0], walls.a[w, 1],
                                 walls.b[w, 0], walls.b[w, 1])
        dx = qx - pos[i, 0]
        dy = qy - pos[i, 1]
        d2 = dx * dx + dy * dy
        r = rad[i]
        if hi - lo > 1:               # near several segments: one contact per body
            dq = _body_contact(wp, walls, pos, k, d2, lo, hi, PW, mat)
            if dq < 0.0:
                continue
            diss += dq
        # a centre pushed inside the blade goes back out through the nearest face, not on through it
        inside = walls.group[w] == 1 and _inside_body(walls, walls.body[w], pos[i, 0], pos[i, 1])
        if (d2 >= r * r and not inside) or d2 == 0.0:
            if wp.flags[k] & TOUCHING:
                diss += open_contact(wp, k, PW[mat[i], walls.material[w], KS], PW[mat[i], walls.material[w], KR])
            continue
        dist = math.sqrt(d2)         # > 0: a centre on the wall's line was skipped above
        inv_dist = 1.0 / dist
        nx = dx * inv_dist
        ny = dy * inv_dist
        if inside:                   # the normal points from the wall into the element's side
            nx = -nx
            ny = -ny
            dist = -dist             # overlap r + distance
        mi = mat[i]
        mw = walls.material[w]
        dvx = vel[i, 0] - walls.vel[w, 0]
        dvy = vel[i, 1] - walls.vel[w, 1]
        v_n = dvx * nx + dvy * ny
        overlap = r - dist
        arm = max(r - 0.5 * overlap, 0.0) if contact_arm else r
        v_s = -dvx * ny + dvy * nx + arm * om[i]
        first_touch = (wp.flags[k] & TOUCHING) == 0
        wp.flags[k] |= TOUCHING
        kn = PW[mi, mw, KN]
        ks = PW[mi, mw, KS]
        fn, fs, es, dq, _ = compressed_contact(wp.es[k], overlap, v_n, v_s, first_touch, dt, kn, PW[mi, mw, ETA_N],
                                               ks, PW[mi, mw, ETA_S], PW[mi, mw, MU], cap_dashpot, False, 0.0)
        wp.es[k] = es
        diss += dq
        fx, fy = contact_force(fn, fs, nx, ny)
        F[i, 0] += fx
        F[i, 1] += fy
        T[i] -= arm * fs
        walls.force[w, 0] -= fx
        walls.force[w, 1] -= fy
        if use_rolling:
            if PW[mi, mw, KR] > 0.0:
                kr = PW[mi, mw, KR]
                mr, dr = rolling_resistance(wp.mr[k], om[i] * dt, kr, PW[mi, mw, MU_R], r, fn)
                wp.mr[k] = mr
                diss += dr
                T[i] -= mr
                if measure:
                    elastic += 0.5 * mr * mr / kr
        if measure:
            ncontact += 1
            elastic = spring_energy(elastic, kn, overlap, ks, es)
            if overlap / r > maxov:
                maxov = overlap / r
            p.fcontact[i] += math.sqrt(fn * fn + fs * fs)
    acc[DISS] += diss
    if measure:
        meas[EL] += elastic
        meas[NCONTACT] += ncontact
        if maxov > meas[MAXOVERLAP]:
            meas[MAXOVERLAP] = maxov


@njit_step
def wall_step(p, walls, wp, PW, dt, use_rolling, cap_dashpot, contact_arm, measure, acc, meas):
    """The elements' wall contacts: forces on both, the walls' impulse (and measured force)."""
    wall_forces(p, walls, wp, PW, dt, use_rolling, cap_dashpot, contact_arm, measure, acc, meas)
    for w in range(walls.a.shape[0]):
        walls.impulse[w, 0] += walls.force[w, 0] * dt
        walls.impulse[w, 1] += walls.force[w, 1] * dt
        if measure:
            walls.fmeas[w, 0] = walls.force[w, 0]
            walls.fmeas[w, 1] = walls.force[w, 1]
