"""The time loop: one jitted call advances many steps.

Integrator (leapfrog / symplectic Euler, as in YADE's NewtonIntegrator):

    forces F_n at positions x_n, with the dashpots fed the displacement
        increments of the last step, du = v_{n-1/2} dt (paper eqs. 1-5)
    v_{n+1/2} = v_{n-1/2} + dt (F_n / m + g)         (eq. 9)
    x_{n+1}   = x_n + dt v_{n+1/2}

Kinetic energy at t_n is measured as 1/2 m v_{n-1/2} . v_{n+1/2}, the
quantity leapfrog conserves exactly for linear springs.  Kinematic bodies
(fixed elements, moving walls) move with their prescribed velocity; the work
they do on the elements is accumulated in ``acc[WORK]``.
"""
import math

import numpy as np

from numba import prange

from .jit import njit, njit_inline, njit_parallel
from .laws.bond import bond_shear
from .laws.normal import normal_spring_dashpot
from .laws.rolling import rolling_resistance
from .laws.tangential import tangential_history_slider
from .laws.tension import maxwell_link, maxwell_slack_loss
from .neighbors import (build_pairs, build_wall_pairs, copy_pairs, copy_wall_pairs,
                        segment_closest, transfer_pairs, transfer_wall_pairs)
from .params import CD, ETA_N, ETA_S, ETA_T, FS_MAX, FT_MAX, KN, KR, KS, KT, MU, MU_R
from .state import BONDED, BROKEN, TOUCHING

# acc: accumulated over the run (PENDING_WORK: the work of a kick whose drift is pending)
DISS, WORK, NBROKEN, PENDING_WORK = 0, 1, 2, 3
# meas: measured at the first step of an advance call (ADVANCE), snapshots of acc included
KE, EL, PE, NCONTACT, NLINK, MAXOVERLAP, M_DISS, M_WORK, M_NBROKEN = 0, 1, 2, 3, 4, 5, 6, 7, 8
NMEAS = 9
# settings
# S_TENSION: links act; S_FORM: a new contact of tension-capable elements forms a link
# S_DAMP: Cundall's local damping factor (YADE's NewtonIntegrator damping), 0 = off
# S_CAP_DASHPOT: 1 = the slider limits spring + dashpot (the paper's series slider), 0 = the
#   spring only, the dashpot adds on top (YADE ViscEl, LIGGGHTS tangential history)
# S_CONTACT_ARM: 1 = moment arms to the contact point, r - overlap/2; 0 = the radii (the paper)
(S_DT, S_GX, S_GY, S_SKIN, S_REACH, S_TENSION, S_RELINK, S_ROLLING, S_FORM, S_DAMP,
 S_CAP_DASHPOT, S_CONTACT_ARM) = range(12)
NSETTINGS = 12
# ctrl
C_REBUILD, C_NREBUILDS, C_NEEDED, C_PENDING_DRIFT = 0, 1, 2, 3
# plan_split: the cost of a pair in contact (or linked), and of an element's kick, in units of a
# pair out of reach (settle_2856's end state: 3.7 ns a pair out of reach, 6 ns a kick)
BLOCK_WEIGHT = 4
KICK_WEIGHT = 2
# status codes returned by the step loop (ADVANCE)
OK, PAIR_OVERFLOW, WALL_OVERFLOW, BROKEN_OVERFLOW, NONFINITE = 0, 1, 2, 3, 4


@njit
def _cut(flags, relink):
    """Flags of a pair whose link was just cut."""
    f = flags & ~BONDED
    if not relink:
        f |= BROKEN
    return f


@njit
def _open(c, k, ks, kr):
    """Contact k of list c (Pairs or WallPairs) opens: its tangential and rolling springs are
    unloaded and it is no longer touching.  Returns the spring energy that is lost."""
    e = 0.0
    if c.es[k] != 0.0:
        e += 0.5 * c.es[k] * c.es[k] / ks
    if c.mr[k] != 0.0:
        e += 0.5 * c.mr[k] * c.mr[k] / kr
    c.es[k] = 0.0
    c.mr[k] = 0.0
    c.flags[k] &= ~TOUCHING
    return e


@njit_inline
def _push_j(F, T, SF, ST, j, split, fx, fy, tq):
    """Element j's share of a pair's force (-fx, -fy) and torque (-tq): into F, T, or, from
    ``split`` on, into SF, ST (another block's elements: the kick adds them)."""
    if j < split:
        F[j, 0] -= fx
        F[j, 1] -= fy
        T[j] -= tq
    else:
        SF[j, 0] -= fx
        SF[j, 1] -= fy
        ST[j] -= tq


@njit_inline
def _push_fc_j(FC, SFC, j, split, fm):
    if j < split:
        FC[j] += fm
    else:
        SFC[j] += fm


@njit
def pair_forces(p, pairs, P, dt, use_tension, relink, use_rolling, form, cap_dashpot, contact_arm, measure,
                acc, meas,
                F, T, FC, SF, ST, SFC, split, lo, hi):
    """Contact forces of pairs lo..hi-1, accumulated into F, T (and FC when measuring); the
    share of an element j >= ``split`` goes to SF, ST, SFC instead (a thread's block of the
    pair list: the elements from the next block's first i on are that block's to write; the
    serial loop passes split = N).
    use_tension and use_rolling are compile-time constants (see ADVANCE): without links the
    link, bond and formation code is not in the loop at all."""
    pos = p.pos
    vel = p.vel
    om = p.omega
    rad = p.radius
    mat = p.material
    diss = 0.0
    elastic = 0.0
    ncontact = 0
    nlink = 0
    maxov = 0.0
    for k_ in range(lo, hi):
        k = np.uint64(k_)       # unsigned indices: no wraparound code for negative ones
        i = pairs.i[k]
        j = pairs.j[k]
        dx = pos[j, 0] - pos[i, 0]
        dy = pos[j, 1] - pos[i, 1]
        sum_r = rad[i] + rad[j]
        d2 = dx * dx + dy * dy
        in_contact = d2 < sum_r * sum_r
        fl = pairs.flags[k]           # read once, written once below (the stores to F and T might
        bonded = False                # alias it for the compiler: each use would be a reload)
        if use_tension:
            bonded = (fl & BONDED) != 0
        if not in_contact and not bonded:
            if fl & TOUCHING:              # contact opened: its spring energies are lost
                diss += _open(pairs, k, P[mat[i], mat[j], KS], P[mat[i], mat[j], KR])
            continue
        dist = math.sqrt(d2)
        nx = 1.0                      # coincident centres (D = 0): any normal will do, +x
        ny = 0.0
        if dist > 0.0:
            inv_dist = 1.0 / dist
            nx = dx * inv_dist
            ny = dy * inv_dist
        mi = mat[i]
        mj = mat[j]
        dvx = vel[i, 0] - vel[j, 0]
        dvy = vel[i, 1] - vel[j, 1]
        v_n = dvx * nx + dvy * ny                                          # eq. (1): du_n = v_n dt
        # moment arms: the radii (eqs. 2, 8) or the distances to the contact point, r - overlap / 2
        # (LIGGGHTS; YADE without avoidGranularRatcheting); apart, the overlap is negative
        h = 0.5 * (sum_r - dist) if contact_arm else 0.0
        ai = max(rad[i] - h, 0.0)     # a small element deep in a large one: its arm ends at the centre
        aj = max(rad[j] - h, 0.0)
        if in_contact:
            v_s = -dvx * ny + dvy * nx + ai * om[i] + aj * om[j]            # eq. (2): du_s = v_s dt
            overlap = sum_r - dist
            if (fl & TOUCHING) == 0:                   # new contact: only the share of the
                fl |= TOUCHING                           # step spent in contact loads the spring
                if v_n * dt > overlap:
                    v_s *= overlap / (v_n * dt)
            kn = P[mi, mj, KN]
            ks = P[mi, mj, KS]
            fn, dn = normal_spring_dashpot(overlap, v_n, dt, kn, P[mi, mj, ETA_N])
            intact = False
            if use_tension:
                if bonded and P[mi, mj, FS_MAX] > 0.0:                     # a bond: its strength
                    fs, es, ds, intact = bond_shear(pairs.es[k], v_s, dt, ks, P[mi, mj, ETA_S],
                                                    P[mi, mj, FS_MAX], P[mi, mj, MU], fn)
                    if not intact:                                          # sheared off
                        fl = _cut(fl, relink)
                        acc[NBROKEN] += 1.0
            if not intact:
                fs, es, ds = tangential_history_slider(pairs.es[k], v_s, dt, ks,
                                                       P[mi, mj, ETA_S], P[mi, mj, MU], fn, cap_dashpot)
            pairs.es[k] = es
            diss += dn + ds
            if use_tension:
                if form and P[mi, mj, KT] > 0.0 and (fl & BROKEN) == 0:
                    fl |= BONDED
                if fl & BONDED:                 # a link in contact: unstretched (only links read these;
                    pairs.ft[k] = 0.0           # the last kick apart handed its energy over: see README)
                    pairs.sep[k] = 0.0
            pairs.flags[k] = fl
            fx = -fn * nx + fs * ny                                         # eq. (6)
            fy = -fn * ny - fs * nx                                         # eq. (7)
            F[i, 0] += fx
            F[i, 1] += fy
            T[i] -= ai * fs                                                 # eq. (8)
            _push_j(F, T, SF, ST, j, split, fx, fy, aj * fs)
            if use_rolling:
                if P[mi, mj, KR] > 0.0:
                    kr = P[mi, mj, KR]
                    mr, dr = rolling_resistance(pairs.mr[k], (om[i] - om[j]) * dt, kr, P[mi, mj, MU_R],
                                                rad[i] * rad[j] / sum_r, fn)
                    pairs.mr[k] = mr
                    diss += dr
                    T[i] -= mr
                    _push_j(F, T, SF, ST, j, split, 0.0, 0.0, -mr)
                    if measure:
                        elastic += 0.5 * mr * mr / kr
            if measure:
                ncontact += 1
                elastic += 0.5 * kn * overlap * overlap
                if ks > 0.0:
                    elastic += 0.5 * es * es / ks
                if overlap / min(rad[i], rad[j]) > maxov:
                    maxov = overlap / min(rad[i], rad[j])
                fm = math.sqrt(fn * fn + fs * fs)
                FC[i] += fm
                _push_fc_j(FC, SFC, j, split, fm)
        elif use_tension:                                                   # linked, apart
            shear = P[mi, mj, FS_MAX] > 0.0        # a bond keeps its tangential spring apart
            if (pairs.flags[k] & TOUCHING) and not shear:
                diss += _open(pairs, k, P[mi, mj, KS], P[mi, mj, KR])
            sep = dist - sum_r
            kt = P[mi, mj, KT]
            # separation grown since the last step (from 0 if it was in contact then):
            # with eta_t = inf the link force stays exactly k_t * sep
            dsep = sep - pairs.sep[k]
            ft, dt_loss = maxwell_link(pairs.ft[k], dsep, dt, kt, P[mi, mj, ETA_T])
            if ft < 0.0 and not shear:     # a link only pulls: made across a gap, or relaxed, and
                dt_loss = maxwell_slack_loss(pairs.ft[k], dsep, dt, kt, P[mi, mj, ETA_T])  # closing, it
                ft = 0.0                   # goes slack instead of pushing the pair apart
            fs = 0.0
            es = 0.0
            ds = 0.0
            intact = sep <= P[mi, mj, CD] * sum_r and ft <= P[mi, mj, FT_MAX]  # eq. (10), ultimate yield
            if intact and shear:
                v_s = -dvx * ny + dvy * nx + ai * om[i] + aj * om[j]
                fs, es, ds, intact = bond_shear(pairs.es[k], v_s, dt, P[mi, mj, KS], P[mi, mj, ETA_S],
                                                P[mi, mj, FS_MAX], P[mi, mj, MU], -ft)
            if not intact:                                                  # cut
                diss += 0.5 * pairs.ft[k] * pairs.ft[k] / kt
                pairs.ft[k] = 0.0
                pairs.flags[k] = _cut(pairs.flags[k], relink)
                acc[NBROKEN] += 1.0
                # a bond's tangential spring goes with it (also one formed across a gap)
                diss += _open(pairs, k, P[mi, mj, KS], P[mi, mj, KR])
                continue
            pairs.sep[k] = sep
            pairs.ft[k] = ft
            diss += dt_loss + ds
            fx = ft * nx + fs * ny
            fy = ft * ny - fs * nx
            F[i, 0] += fx
            F[i, 1] += fy
            if shear:           # the bond's spring is engaged: no new-contact share when they touch
                pairs.es[k] = es
                pairs.flags[k] |= TOUCHING
                T[i] -= ai * fs
            _push_j(F, T, SF, ST, j, split, fx, fy, aj * fs)      # (fs = 0 without a bond's shear)
            if measure:
                elastic += 0.5 * ft * ft / kt
                if shear:
                    elastic += 0.5 * es * es / P[mi, mj, KS]
                FC[i] += math.sqrt(ft * ft + fs * fs)
                _push_fc_j(FC, SFC, j, split, math.sqrt(ft * ft + fs * fs))
        if use_tension and measure and (pairs.flags[k] & BONDED):
            nlink += 1
    acc[DISS] += diss
    if measure:
        meas[EL] += elastic
        meas[NCONTACT] += ncontact
        meas[NLINK] += nlink
        if maxov > meas[MAXOVERLAP]:
            meas[MAXOVERLAP] = maxov


@njit
def _zero_chunk(acc, meas):
    """(The chunk's force buffers were zeroed by the last kick, kick_drift_range.)"""
    acc[:] = 0.0
    meas[:] = 0.0


@njit
def _block_weight(pairs, k):
    """The work of pair k in the pair loop, in units of a pair out of reach, with the kicks of
    the elements from the last pair's i up to its own (a block kicks its range of elements)."""
    before = pairs.i[k - 1] if k > 0 else 0
    w = BLOCK_WEIGHT if pairs.flags[k] & (TOUCHING | BONDED) else 1
    return w + KICK_WEIGHT * (np.int64(pairs.i[k]) - np.int64(before))


@njit
def plan_split(pairs, work):
    """Cut the pair list (sorted by i) into one block per thread (ThreadWork.bounds), of equal
    work rather than equal pairs (a pair in contact or linked counts BLOCK_WEIGHT pairs out of
    reach, which stop at the distance test; an element's kick KICK_WEIGHT), each cut where i
    changes.  Block b then writes straight into the particle arrays for its elements below the
    next block's first i (work.side[b, 0], its ``split``), which no other block writes, and into
    its own buffers for the elements from there on, up to work.side[b, 1] (the kick adds them);
    work.kick says which of its elements it kicks inside the parallel region (pair_kick_split)."""
    nb = work.F.shape[0]
    n = pairs.n[0]
    nel = work.F.shape[1]
    total = KICK_WEIGHT * (nel - np.int64(pairs.i[n - 1])) if n > 0 else 0
    for k in range(n):
        total += _block_weight(pairs, k)
    work.bounds[0] = 0
    b = 1
    run = 0
    k = 0
    while k < n and b < nb:
        run += _block_weight(pairs, k)
        k += 1
        if run * nb >= total * b:
            while k < n and pairs.i[k] == pairs.i[k - 1]:     # a block ends where i changes
                run += _block_weight(pairs, k)
                k += 1
            work.bounds[b] = k
            b += 1
    for c in range(b, nb + 1):
        work.bounds[c] = n
    nxt = nel                              # the first i of the next non-empty block
    for c in range(nb - 1, -1, -1):
        lo = work.bounds[c]
        hi = work.bounds[c + 1]
        jmax = -1
        for q in range(lo, hi):
            if pairs.j[q] > jmax:
                jmax = pairs.j[q]
        work.side[c, 0] = nxt
        work.side[c, 1] = jmax             # empty (lo > hi) when no j reaches the next block
        if hi > lo:
            nxt = pairs.i[lo]
    # the elements each block kicks: its own, from the last block's next first i up to its own
    # (work.side[c, 0]); those an earlier block's buffers reach (up to the highest side[., 1]
    # before it) wait for every block, the rest it kicks as soon as its pairs are done
    start = 0
    reached = -1
    for c in range(nb):
        end = work.side[c, 0]
        work.kick[c, 0] = start
        work.kick[c, 1] = min(max(start, reached + 1), end)
        work.kick[c, 2] = end
        reached = max(reached, work.side[c, 1])
        start = end


@njit_parallel
def pair_kick_split(p, pairs, P, dt, use_tension, relink, use_rolling, form, cap_dashpot, contact_arm, measure,
                    acc, meas, vhalf, tw, gx, gy, do_drift, lim, lam):
    """The threaded step in one parallel region: each thread computes its block's pair forces
    (plan_split), then kicks and drifts its elements that no other block touches (no other
    thread reads or writes them: an element of block b is met only by block b's pairs and by
    the earlier blocks whose buffers reach it, work.kick); the elements the buffers reach are
    kicked after the region.  Per-block sums are added in block order (reproducible).  The wall
    forces must be in p.force before (_advance).  Returns kick_drift_range's sums."""
    nb = tw.F.shape[0]
    for b in prange(nb):
        _zero_chunk(tw.acc[b], tw.meas[b])
        pair_forces(p, pairs, P, dt, use_tension, relink, use_rolling, form, cap_dashpot, contact_arm,
                    measure, tw.acc[b], tw.meas[b], p.force, p.torque, p.fcontact,
                    tw.F[b], tw.T[b], tw.FC[b], tw.side[b, 0], tw.bounds[b], tw.bounds[b + 1])
        w, ke, pe, fin, reb, lost = kick_drift_range(p, dt, gx, gy, measure, vhalf, tw.F, tw.T, tw.FC, tw.side, nb,
                                                     do_drift, lim, tw.kick[b, 1], tw.kick[b, 2], lam)
        _store(tw.red[b], w, ke, pe, fin + 2 * reb, lost)
    _reduce_blocks(tw, nb, measure, acc, meas)
    work = 0.0
    ke = 0.0
    pe = 0.0
    lost = 0.0
    finite = 1
    rebuild = 0
    for b in range(nb):
        work += tw.red[b, 0]
        ke += tw.red[b, 1]
        pe += tw.red[b, 2]
        flag = int(tw.red[b, 3])
        finite &= flag & 1
        rebuild |= (flag & 2) >> 1
        lost += tw.red[b, 4]
    for b in range(nb):         # the elements the blocks' buffers reach, every block done
        w, k, e, fin, reb, l_ = kick_drift_range(p, dt, gx, gy, measure, vhalf, tw.F, tw.T, tw.FC, tw.side, nb,
                                                 do_drift, lim, tw.kick[b, 0], tw.kick[b, 1], lam)
        work += w
        ke += k
        pe += e
        finite &= fin
        rebuild |= reb
        lost += l_
    return work, ke, pe, finite, rebuild, lost


@njit
def _reduce_blocks(work, nb, measure, acc, meas):
    for c in range(nb):
        acc[DISS] += work.acc[c, DISS]
        acc[NBROKEN] += work.acc[c, NBROKEN]
        if measure:
            meas[EL] += work.meas[c, EL]
            meas[NCONTACT] += work.meas[c, NCONTACT]
            meas[NLINK] += work.meas[c, NLINK]
            if work.meas[c, MAXOVERLAP] > meas[MAXOVERLAP]:
                meas[MAXOVERLAP] = work.meas[c, MAXOVERLAP]


@njit
def _wall_d2(pos, i, walls, w):
    """Squared distance from element i's centre to its closest point on segment w."""
    qx, qy = segment_closest(pos[i, 0], pos[i, 1], walls.a[w, 0], walls.a[w, 1], walls.b[w, 0], walls.b[w, 1])
    dx = qx - pos[i, 0]
    dy = qy - pos[i, 1]
    return dx * dx + dy * dy


@njit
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


@njit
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
                diss += _open(wp, q, PW[mat[i], walls.material[w2], KS], PW[mat[i], walls.material[w2], KR])
    return diss


@njit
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
                diss += _open(wp, k, PW[mat[i], walls.material[w], KS], PW[mat[i], walls.material[w], KR])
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
        if (wp.flags[k] & TOUCHING) == 0:
            wp.flags[k] |= TOUCHING
            if v_n * dt > overlap:
                v_s *= overlap / (v_n * dt)
        kn = PW[mi, mw, KN]
        ks = PW[mi, mw, KS]
        fn, dn = normal_spring_dashpot(overlap, v_n, dt, kn, PW[mi, mw, ETA_N])
        fs, es, ds = tangential_history_slider(wp.es[k], v_s, dt, ks, PW[mi, mw, ETA_S],
                                               PW[mi, mw, MU], fn, cap_dashpot)
        wp.es[k] = es
        diss += dn + ds
        fx = -fn * nx + fs * ny
        fy = -fn * ny - fs * nx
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
            elastic += 0.5 * kn * overlap * overlap
            if ks > 0.0:
                elastic += 0.5 * es * es / ks
            if overlap / r > maxov:
                maxov = overlap / r
            p.fcontact[i] += math.sqrt(fn * fn + fs * fs)
    acc[DISS] += diss
    if measure:
        meas[EL] += elastic
        meas[NCONTACT] += ncontact
        if maxov > meas[MAXOVERLAP]:
            meas[MAXOVERLAP] = maxov


@njit
def _damping(f, v_est, lam):
    """Cundall's local damping force on one component: f (1 - lam sign(f v)) - f = -lam |f| sign(v),
    written without branches (sign(0) = 0 as before; the branchy form kept the kick's loop from
    vectorising: 42 of the bonded cut's 175 us a step, measured; copysign and a select instead of
    np.sign: the bonded cut's kick 19.7 -> 16.7 us)."""
    return -lam * math.copysign(abs(f), v_est) if v_est != 0.0 else 0.0


@njit
def kick_drift_range(p, dt, gx, gy, measure, vhalf, WF, WT, WFC, side, nc, do_drift, lim, lo, hi, lam):
    """For elements lo..hi-1: v_{n+1/2} from F_n (the particle arrays plus the nc blocks'
    buffers, each within its range side[c], summed in block order), then, if do_drift,
    x_{n+1} = x_n + dt v_{n+1/2}.
    With lam > 0 the total force (gravity included) and torque are locally damped as in
    YADE's NewtonIntegrator (against the velocity half a step ahead); the energy it takes is
    returned as the last value.
    Returns (work of the kinematic elements, kinetic and potential energy at t_n when
    measuring, 1 if all finite, 1 if one moved more than the half skin, damping loss)."""
    work = 0.0
    lost = 0.0
    ke = 0.0
    pe = 0.0
    finite = 1
    rebuild = 0
    for i_ in range(lo, hi):
        i = np.uint64(i_)
        # the force buffers are read once and zeroed for the next step here, in this (parallel)
        # pass, rather than in a pass of their own
        fx = p.force[i, 0]
        fy = p.force[i, 1]
        tq = p.torque[i]
        p.force[i, 0] = 0.0
        p.force[i, 1] = 0.0
        p.torque[i] = 0.0
        for c in range(nc):
            if side[c, 0] <= i_ <= side[c, 1]:
                fx += WF[c, i, 0]
                fy += WF[c, i, 1]
                tq += WT[c, i]
                WF[c, i, 0] = 0.0
                WF[c, i, 1] = 0.0
                WT[c, i] = 0.0
                if measure:
                    p.fcontact[i] += WFC[c, i]
                    WFC[c, i] = 0.0
        # Kinematic elements (fixed) keep their prescribed velocity: their kick is multiplied by
        # free = 0 rather than branched around (x + 0 and 1 x are exact: the same bits).  Without the
        # branch the loop compiles to the same fast code wherever it is called from (with it, a
        # kick called from a plain loop of kicks took 52 us at 2856 elements, now 7 us)
        free = 1.0 - p.fixed[i]
        # power of a kinematic body on the elements: minus the force they exert on it
        work -= (fx * p.vel[i, 0] + fy * p.vel[i, 1] + tq * p.omega[i]) * dt * p.fixed[i]
        if lam > 0.0:
            fgx = fx + gx * p.mass[i]
            fgy = fy + gy * p.mass[i]
            dx_ = _damping(fgx, p.vel[i, 0] + 0.5 * dt * fgx * p.inv_mass[i], lam)
            dy_ = _damping(fgy, p.vel[i, 1] + 0.5 * dt * fgy * p.inv_mass[i], lam)
            dt_ = _damping(tq, p.omega[i] + 0.5 * dt * tq * p.inv_inertia[i], lam)
            fx += dx_
            fy += dy_
            tq += dt_
        vx = p.vel[i, 0] + free * (dt * (fx * p.inv_mass[i] + gx))
        vy = p.vel[i, 1] + free * (dt * (fy * p.inv_mass[i] + gy))
        w = p.omega[i] + free * (dt * tq * p.inv_inertia[i])
        if lam > 0.0:     # the damping force times the mean velocity over the step
            lost -= free * (dt * (dx_ * 0.5 * (vx + p.vel[i, 0]) + dy_ * 0.5 * (vy + p.vel[i, 1])
                                  + dt_ * 0.5 * (w + p.omega[i])))
        if measure:
            ke += free * (0.5 * p.mass[i] * (vx * p.vel[i, 0] + vy * p.vel[i, 1]))
            ke += free * (0.5 * p.inertia[i] * w * p.omega[i])
            pe -= free * (p.mass[i] * (gx * p.pos[i, 0] + gy * p.pos[i, 1]))
            vhalf[i, 0] = 0.5 * (vx + p.vel[i, 0])      # = vel exactly for a kinematic element
            vhalf[i, 1] = 0.5 * (vy + p.vel[i, 1])
            vhalf[i, 2] = 0.5 * (w + p.omega[i])
        if not (math.isfinite(vx) and math.isfinite(vy) and math.isfinite(w)):
            finite = 0
        p.vel[i, 0] = vx
        p.vel[i, 1] = vy
        p.omega[i] = w
        if do_drift:
            p.pos[i, 0] += dt * vx
            p.pos[i, 1] += dt * vy
            p.theta[i] += dt * w
            ex = p.pos[i, 0] - p.pos_ref[i, 0]
            ey = p.pos[i, 1] - p.pos_ref[i, 1]
            if ex * ex + ey * ey > lim:
                rebuild = 1
    return work, ke, pe, finite, rebuild, lost


@njit
def _store(row, a, b, c, d, e):
    row[0] = a
    row[1] = b
    row[2] = c
    row[3] = d
    row[4] = e


@njit
def kick_drift(p, walls, dt, gx, gy, measure, meas, vhalf, tw, do_drift, lim, lam, acc):
    """Kick (and drift, unless do_drift is False) every element, one thread; measures kinetic and
    potential energy at t_n.  ``vhalf`` receives the synchronous velocity
    (v_{n-1/2} + v_{n+1/2}) / 2 when measuring (what final.csv reports).
    Returns (work of the kinematic bodies, all finite, rebuild needed)."""
    work, ke, pe, fin, reb, lost = kick_drift_range(p, dt, gx, gy, measure, vhalf, tw.F, tw.T, tw.FC, tw.side, 0,
                                                    do_drift, lim, 0, p.pos.shape[0], lam)
    return _kick_done(walls, dt, measure, meas, acc, do_drift, lim, work, ke, pe, fin, reb, lost)


@njit
def _kick_done(walls, dt, measure, meas, acc, do_drift, lim, work, ke, pe, fin, reb, lost):
    """After the elements' kick: the damping loss, the walls' work and drift, the energies."""
    acc[DISS] += lost
    rebuild = reb == 1
    for w_ in range(walls.a.shape[0]):
        work += (walls.force[w_, 0] * walls.vel[w_, 0] + walls.force[w_, 1] * walls.vel[w_, 1]) * dt * -1.0
    if do_drift and drift_walls(walls, dt, lim):
        rebuild = True
    if measure:
        meas[KE] = ke
        meas[PE] = pe
    return work, fin == 1, rebuild


@njit
def drift_walls(walls, dt, lim):
    rebuild = False
    for w in range(walls.a.shape[0]):
        walls.a[w, 0] += dt * walls.vel[w, 0]
        walls.a[w, 1] += dt * walls.vel[w, 1]
        walls.b[w, 0] += dt * walls.vel[w, 0]
        walls.b[w, 1] += dt * walls.vel[w, 1]
        ex = walls.a[w, 0] - walls.a_ref[w, 0]
        ey = walls.a[w, 1] - walls.a_ref[w, 1]
        if ex * ex + ey * ey > lim:
            rebuild = True
    return rebuild


@njit
def drift_range(p, dt, lim, lo, hi):
    rebuild = 0
    for i_ in range(lo, hi):
        i = np.uint64(i_)
        p.pos[i, 0] += dt * p.vel[i, 0]
        p.pos[i, 1] += dt * p.vel[i, 1]
        p.theta[i] += dt * p.omega[i]
        ex = p.pos[i, 0] - p.pos_ref[i, 0]
        ey = p.pos[i, 1] - p.pos_ref[i, 1]
        if ex * ex + ey * ey > lim:
            rebuild = 1
    return rebuild


@njit_parallel
def drift_chunked(p, dt, lim, red):
    nc = red.shape[0]
    n = p.pos.shape[0]
    for c in prange(nc):
        red[c, 0] = drift_range(p, dt, lim, (n * c) // nc, (n * (c + 1)) // nc)


@njit
def drift(p, walls, dt, half_skin, tw):
    """x_{n+1} = x_n + dt v_{n+1/2}; returns True when the neighbour lists need a rebuild."""
    lim = half_skin * half_skin
    if tw.F.shape[0] > 1:
        drift_chunked(p, dt, lim, tw.red)
        rebuild = False
        for c in range(tw.red.shape[0]):
            rebuild = rebuild or tw.red[c, 0] > 0.5
    else:
        rebuild = drift_range(p, dt, lim, 0, p.pos.shape[0]) == 1
    if drift_walls(walls, dt, lim):
        rebuild = True
    return rebuild


@njit
def rebuild(p, walls, pairs, scratch, wp, wscratch, broken, reach, skin, ctrl):
    """Rebuild both neighbour lists, carrying contact history; returns a status code."""
    for i in range(p.pos.shape[0]):
        if not (math.isfinite(p.pos[i, 0]) and math.isfinite(p.pos[i, 1])):
            return NONFINITE
    n = build_pairs(p.pos, p.radius, reach, skin, scratch.i, scratch.j)
    if n > scratch.i.shape[0] or n > pairs.i.shape[0]:
        ctrl[C_NEEDED] = n
        return PAIR_OVERFLOW
    if not transfer_pairs(pairs, scratch, n, p.pos.shape[0], broken):
        return BROKEN_OVERFLOW
    copy_pairs(scratch, pairs)
    if walls.a.shape[0] > 0:
        nw = build_wall_pairs(p.pos, p.radius, walls.a, walls.b, walls.active, skin,
                              wscratch.i, wscratch.w)
        if nw > wscratch.i.shape[0] or nw > wp.i.shape[0]:
            ctrl[C_NEEDED] = nw
            return WALL_OVERFLOW
        transfer_wall_pairs(wp, wscratch, nw, walls.a.shape[0])
        copy_wall_pairs(wscratch, wp)
    p.pos_ref[:, :] = p.pos
    walls.a_ref[:, :] = walls.a
    ctrl[C_REBUILD] = 0
    ctrl[C_NREBUILDS] += 1
    return OK


@njit
def _wall_step(p, walls, wp, PW, dt, use_rolling, cap_dashpot, contact_arm, measure, acc, meas):
    """The elements' wall contacts: forces on both, the walls' impulse (and measured force)."""
    wall_forces(p, walls, wp, PW, dt, use_rolling, cap_dashpot, contact_arm, measure, acc, meas)
    for w in range(walls.a.shape[0]):
        walls.impulse[w, 0] += walls.force[w, 0] * dt
        walls.impulse[w, 1] += walls.force[w, 1] * dt
        if measure:
            walls.fmeas[w, 0] = walls.force[w, 0]
            walls.fmeas[w, 1] = walls.force[w, 1]


@njit
def _forces_and_kick(p, walls, pairs, wp, P, PW, dt, gx, gy, use_tension, relink, use_rolling, form, cap_dashpot,
                     contact_arm, measure, acc, meas, vhalf, tw, do_drift, lim, lam):
    """One step's forces and kick.  One thread: the pair pass, the walls, the kick.  Threads: the
    walls first, then pairs and kick in one parallel region (pair_kick_split).  measure is a
    literal (the steps that measure nothing run loops without the measuring code).
    Returns (work of the kinematic bodies, all finite, rebuild needed)."""
    has_walls = walls.a.shape[0] > 0
    if has_walls:
        walls.force[:, :] = 0.0
    if tw.F.shape[0] > 1:
        if has_walls:
            _wall_step(p, walls, wp, PW, dt, use_rolling, cap_dashpot, contact_arm, measure, acc, meas)
        work, ke, pe, fin, reb, lost = pair_kick_split(p, pairs, P, dt, use_tension, relink, use_rolling, form,
                                                       cap_dashpot, contact_arm, measure, acc, meas, vhalf, tw,
                                                       gx, gy, do_drift, lim, lam)
        return _kick_done(walls, dt, measure, meas, acc, do_drift, lim, work, ke, pe, fin, reb, lost)
    pair_forces(p, pairs, P, dt, use_tension, relink, use_rolling, form, cap_dashpot, contact_arm, measure,
                acc, meas, p.force, p.torque, p.fcontact, p.force, p.torque, p.fcontact, p.pos.shape[0],
                0, pairs.n[0])
    if has_walls:
        _wall_step(p, walls, wp, PW, dt, use_rolling, cap_dashpot, contact_arm, measure, acc, meas)
    return kick_drift(p, walls, dt, gx, gy, measure, meas, vhalf, tw, do_drift, lim, lam, acc)


@njit
def _advance(p, walls, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl,
             acc, meas, vhalf, tw, nsteps, measure_first, drift_last, use_tension, use_rolling):
    """Advance ``nsteps`` steps.  Returns (steps_done, status).

    The first step measures the energies (``meas``) at its time; the last
    step skips the drift when ``drift_last`` is False (the state is then at
    the time of that step, velocities half a step ahead).
    A status other than OK stops early: the caller grows a buffer
    (overflow) or stops the run (NONFINITE); the state stays consistent.
    use_tension and use_rolling are literal constants (the ADVANCE entry points).
    """
    dt = settings[S_DT]
    gx = settings[S_GX]
    gy = settings[S_GY]
    skin = settings[S_SKIN]
    reach = settings[S_REACH]
    relink = settings[S_RELINK] != 0.0
    form = settings[S_FORM] != 0.0
    lam = settings[S_DAMP]
    cap_dashpot = settings[S_CAP_DASHPOT] != 0.0
    contact_arm = settings[S_CONTACT_ARM] != 0.0
    lim = 0.25 * skin * skin          # (half the skin)^2: an element moved further needs a rebuild
    if ctrl[C_PENDING_DRIFT]:          # the last call stopped between kick and drift
        acc[WORK] += acc[PENDING_WORK]
        acc[PENDING_WORK] = 0.0
        ctrl[C_PENDING_DRIFT] = 0
        if drift(p, walls, dt, 0.5 * skin, tw):
            ctrl[C_REBUILD] = 1
    if tw.F.shape[0] > 1:             # the pair list may have been replaced between calls
        plan_split(pairs, tw)
    for step in range(nsteps):
        if ctrl[C_REBUILD]:
            status = rebuild(p, walls, pairs, scratch, wp, wscratch, broken, reach, skin, ctrl)
            if status != OK:
                return step, status
            if tw.F.shape[0] > 1:
                plan_split(pairs, tw)
        measure = measure_first and step == 0
        if measure:
            meas[:] = 0.0
            p.fcontact[:] = 0.0
        # (p.force, p.torque and the blocks' buffers are zero here: the last kick zeroed them)
        do_drift = not (step == nsteps - 1 and not drift_last)
        if measure:
            work, finite, reb = _forces_and_kick(p, walls, pairs, wp, P, PW, dt, gx, gy, use_tension, relink,
                                                 use_rolling, form, cap_dashpot, contact_arm, True, acc, meas,
                                                 vhalf, tw, do_drift, lim, lam)
        else:
            work, finite, reb = _forces_and_kick(p, walls, pairs, wp, P, PW, dt, gx, gy, use_tension, relink,
                                                 use_rolling, form, cap_dashpot, contact_arm, False, acc, meas,
                                                 vhalf, tw, do_drift, lim, lam)
        if measure:
            meas[M_DISS] = acc[DISS]
            # the kinematic bodies' work up to t_n: the steps before, plus half of this one's
            # (trapezoid; exact for a spring loaded at constant speed, where the left sum
            # lags the spring energy by F_n v dt / 2)
            meas[M_WORK] = acc[WORK] + 0.5 * work
            meas[M_NBROKEN] = acc[NBROKEN]
        if not finite:
            return step, NONFINITE
        if not do_drift:
            acc[PENDING_WORK] = work
            ctrl[C_PENDING_DRIFT] = 1
            return nsteps, OK
        acc[WORK] += work
        if reb:
            ctrl[C_REBUILD] = 1
    return nsteps, OK


# The step loop specialised to the physics a scene uses (settings[S_TENSION], settings[S_ROLLING]):
# one entry point per combination, compiled (and cached) only when a scene asks for it.  Same
# arguments as _advance without the two flags.  They are written out, not made by a factory:
# Numba's disk cache keeps module-level functions only, and literal dispatch (numba.literally)
# costs ~2.5 ms a call from Python.
@njit
def advance_contact(p, walls, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl,
                    acc, meas, vhalf, tw, nsteps, measure_first, drift_last):
    return _advance(p, walls, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl,
                    acc, meas, vhalf, tw, nsteps, measure_first, drift_last, False, False)


@njit
def advance_tension(p, walls, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl,
                    acc, meas, vhalf, tw, nsteps, measure_first, drift_last):
    return _advance(p, walls, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl,
                    acc, meas, vhalf, tw, nsteps, measure_first, drift_last, True, False)


@njit
def advance_rolling(p, walls, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl,
                    acc, meas, vhalf, tw, nsteps, measure_first, drift_last):
    return _advance(p, walls, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl,
                    acc, meas, vhalf, tw, nsteps, measure_first, drift_last, False, True)


@njit
def advance_tension_rolling(p, walls, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl,
                            acc, meas, vhalf, tw, nsteps, measure_first, drift_last):
    return _advance(p, walls, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl,
                    acc, meas, vhalf, tw, nsteps, measure_first, drift_last, True, True)


# (tension, rolling) -> entry point
ADVANCE = {(False, False): advance_contact, (True, False): advance_tension,
           (False, True): advance_rolling, (True, True): advance_tension_rolling}


def advance_for(settings):
    """The step loop for a scene's settings (plain Python: the kernels never parse config)."""
    return ADVANCE[(bool(settings[S_TENSION] != 0.0), bool(settings[S_ROLLING] != 0.0))]
