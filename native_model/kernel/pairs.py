"""Pair contacts: the forces of element pairs in contact or linked (paper eqs. 1-10).

A pair in contact runs the contact sequence (``contact.py``); a linked pair apart runs the
Maxwell link (sec. 2.3) and, for a bond, its shear.  The pair list is sorted by i; a thread's
block writes the elements below its ``split`` straight into the particle arrays and the rest into
its own buffers (``threads.py``).
"""
import math

import numpy as np

from ..jit import njit, njit_inline, njit_step
from ..laws.bond import bond_shear
from ..laws.rolling import rolling_resistance
from ..laws.tension import maxwell_link, maxwell_slack_loss
from ..params import CD, ETA_N, ETA_S, ETA_T, FS_MAX, FT_MAX, KN, KR, KS, KT, MU, MU_R
from ..state import BONDED, BROKEN, TOUCHING
from .contact import compressed_contact, contact_force, open_contact, spring_energy
from .layout import DISS, EL, MAXOVERLAP, NBROKEN, NCONTACT, NLINK


@njit
def _cut(flags, relink):
    """Flags of a pair whose link was just cut."""
    f = flags & ~BONDED
    if not relink:
        f |= BROKEN
    return f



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


@njit_step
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
                diss += open_contact(pairs, k, P[mat[i], mat[j], KS], P[mat[i], mat[j], KR])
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
            first_touch = (fl & TOUCHING) == 0
            fl |= TOUCHING
            kn = P[mi, mj, KN]
            ks = P[mi, mj, KS]
            bond = use_tension and bonded and P[mi, mj, FS_MAX] > 0.0              # a bond: its strength
            fn, fs, es, dq, sheared = compressed_contact(pairs.es[k], overlap, v_n, v_s, first_touch, dt,
                                                         kn, P[mi, mj, ETA_N], ks, P[mi, mj, ETA_S],
                                                         P[mi, mj, MU], cap_dashpot, bond, P[mi, mj, FS_MAX])
            if use_tension and sheared:                                             # sheared off
                fl = _cut(fl, relink)
                acc[NBROKEN] += 1.0
            pairs.es[k] = es
            diss += dq
            if use_tension:
                if form and P[mi, mj, KT] > 0.0 and (fl & BROKEN) == 0:
                    fl |= BONDED
                if fl & BONDED:                 # a link in contact: unstretched (only links read these;
                    pairs.ft[k] = 0.0           # the last kick apart handed its energy over: see README)
                    pairs.sep[k] = 0.0
            pairs.flags[k] = fl
            fx, fy = contact_force(fn, fs, nx, ny)                          # eqs. (6), (7)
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
                elastic = spring_energy(elastic, kn, overlap, ks, es)
                if overlap / min(rad[i], rad[j]) > maxov:
                    maxov = overlap / min(rad[i], rad[j])
                fm = math.sqrt(fn * fn + fs * fs)
                FC[i] += fm
                _push_fc_j(FC, SFC, j, split, fm)
        elif use_tension:                                                   # linked, apart
            diss, elastic = linked_apart(pairs, k, P, i, j, mi, mj, dist, sum_r, dvx, dvy, nx, ny, ai, aj, om, dt,
                                         relink, measure, acc, F, T, FC, SF, ST, SFC, split, diss, elastic)
        if use_tension and measure and (pairs.flags[k] & BONDED):
            nlink += 1
    acc[DISS] += diss
    if measure:
        meas[EL] += elastic
        meas[NCONTACT] += ncontact
        meas[NLINK] += nlink
        if maxov > meas[MAXOVERLAP]:
            meas[MAXOVERLAP] = maxov


@njit_inline
def linked_apart(pairs, k, P, i, j, mi, mj, dist, sum_r, dvx, dvy, nx, ny, ai, aj, om, dt, relink, measure, acc,
                 F, T, FC, SF, ST, SFC, split, diss, elastic):
    """A linked pair k apart (r_i + r_j < D): the tensile Maxwell link (sec. 2.3), cut past the
    reach (1 + c_d)(r_i + r_j) or its strength (eq. 10), and a bond's shear.  Forces into F, T
    (element j's share past ``split`` into SF, ST, as pair_forces); returns the running sums
    (diss, elastic) with this pair's added."""
    shear = P[mi, mj, FS_MAX] > 0.0        # a bond keeps its tangential spring apart
    if (pairs.flags[k] & TOUCHING) and not shear:
        diss += open_contact(pairs, k, P[mi, mj, KS], P[mi, mj, KR])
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
        diss += open_contact(pairs, k, P[mi, mj, KS], P[mi, mj, KR])
        return diss, elastic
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
    return diss, elastic
