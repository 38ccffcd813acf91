"""Element pairs of the 3D engine: in contact, the contact sequence (``kernel/contact.py:
compressed_contact_3d``); linked and apart, the Maxwell link (the 2D law: it acts along the
normal) and a bond's vector shear.  As ``kernel/pairs.py`` with vectors for the tangential
spring, the moment arms' torques and the rolling moment.

Conventions: n points from i to j; the relative velocity of the contact point is
v_c = v_i - v_j + (a_i w_i + a_j w_j) x n (a: the moment arms), its normal part v_n = v_c . n
the approach rate, its tangential part v_t the spring's rate.  The force on i is
-f_n n - f_t and its torque -a_i n x f_t; j gets the opposite force and the torque -a_j n x f_t.
"""
import math

import numpy as np

from ..jit import njit, njit_inline
from ..kernel.contact import compressed_contact_3d, spring_energy_3d, tangent_history
from ..kernel.layout import DISS, EL, MAXOVERLAP, NBROKEN, NCONTACT, NLINK
from ..laws.bond import bond_shear_3d
from ..laws.rolling import rolling_resistance_3d
from ..laws.tension import maxwell_link, maxwell_slack_loss
from ..params import CD, ETA_N, ETA_S, ETA_T, FS_MAX, FT_MAX, KN, KR, KS, KT, MU, MU_R
from ..state import BONDED, BROKEN, TOUCHING


@njit
def _cut(flags, relink):
    f = flags & ~BONDED
    if not relink:
        f |= BROKEN
    return f


@njit
def open_contact3(c, k, ks, kr):
    """Contact k of a 3D list opens: its springs unloaded; returns the energy lost."""
    e = 0.0
    es2 = c.es[k, 0] * c.es[k, 0] + c.es[k, 1] * c.es[k, 1] + c.es[k, 2] * c.es[k, 2]
    mr2 = c.mr[k, 0] * c.mr[k, 0] + c.mr[k, 1] * c.mr[k, 1] + c.mr[k, 2] * c.mr[k, 2]
    if es2 != 0.0:
        e += 0.5 * es2 / ks
    if mr2 != 0.0:
        e += 0.5 * mr2 / kr
    for d in range(3):
        c.es[k, d] = 0.0
        c.mr[k, d] = 0.0
    c.flags[k] &= ~TOUCHING
    return e


@njit_inline
def _push(F, T, i, sgn, fx, fy, fz, tx, ty, tz):
    F[i, 0] += sgn * fx
    F[i, 1] += sgn * fy
    F[i, 2] += sgn * fz
    T[i, 0] += tx
    T[i, 1] += ty
    T[i, 2] += tz


@njit_inline
def _push_j(F, T, SF, ST, j, split, fx, fy, fz, tx, ty, tz):
    """Element j's share: into F, T below ``split``, else into the block's buffers SF, ST (as
    ``kernel/pairs.py``: the elements from the next block's first i on are another block's)."""
    if j < split:
        _push(F, T, j, -1.0, fx, fy, fz, tx, ty, tz)
    else:
        _push(SF, ST, j, -1.0, fx, fy, fz, tx, ty, tz)


@njit_inline
def _push_fc(FC, SFC, j, split, fm):
    if j < split:
        FC[j] += fm
    else:
        SFC[j] += fm


@njit
def pair_forces3(p, pairs, P, dt, use_tension, relink, use_rolling, form, cap_dashpot, contact_arm, measure,
                 acc, meas, F, T, FC, SF, ST, SFC, split, lo, hi):
    """Contact and link forces of pairs lo..hi-1 into F, T (and FC when measuring), element j's
    share from ``split`` on into SF, ST, SFC (a thread's block; the serial loop passes the
    particle arrays twice and split = N); use_tension and use_rolling are compile-time
    constants (the entry points)."""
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
        k = np.uint64(k_)
        i = pairs.i[k]
        j = pairs.j[k]
        dx = pos[j, 0] - pos[i, 0]
        dy = pos[j, 1] - pos[i, 1]
        dz = pos[j, 2] - pos[i, 2]
        sum_r = rad[i] + rad[j]
        d2 = dx * dx + dy * dy + dz * dz
        in_contact = d2 < sum_r * sum_r
        fl = pairs.flags[k]
        bonded = False
        if use_tension:
            bonded = (fl & BONDED) != 0
        mi = mat[i]
        mj = mat[j]
        if not in_contact and not bonded:
            if fl & TOUCHING:
                diss += open_contact3(pairs, k, P[mi, mj, KS], P[mi, mj, KR])
            continue
        dist = math.sqrt(d2)
        nx = 1.0
        ny = 0.0
        nz = 0.0
        if dist > 0.0:
            inv = 1.0 / dist
            nx = dx * inv
            ny = dy * inv
            nz = dz * inv
        h = 0.5 * (sum_r - dist) if contact_arm else 0.0
        ai = max(rad[i] - h, 0.0)
        aj = max(rad[j] - h, 0.0)
        # relative velocity of the contact point: v_i - v_j + (a_i w_i + a_j w_j) x n
        wx = ai * om[i, 0] + aj * om[j, 0]
        wy = ai * om[i, 1] + aj * om[j, 1]
        wz = ai * om[i, 2] + aj * om[j, 2]
        cvx = vel[i, 0] - vel[j, 0] + (wy * nz - wz * ny)
        cvy = vel[i, 1] - vel[j, 1] + (wz * nx - wx * nz)
        cvz = vel[i, 2] - vel[j, 2] + (wx * ny - wy * nx)
        v_n = cvx * nx + cvy * ny + cvz * nz
        vtx = cvx - v_n * nx
        vty = cvy - v_n * ny
        vtz = cvz - v_n * nz
        if in_contact:
            overlap = sum_r - dist
            first_touch = (fl & TOUCHING) == 0
            fl |= TOUCHING
            kn = P[mi, mj, KN]
            ks = P[mi, mj, KS]
            ex, ey, ez = tangent_history(pairs.es[k, 0], pairs.es[k, 1], pairs.es[k, 2], nx, ny, nz)
            bond = use_tension and bonded and P[mi, mj, FS_MAX] > 0.0
            fn, ftx, fty, ftz, ex, ey, ez, dq, sheared = compressed_contact_3d(
                ex, ey, ez, overlap, v_n, vtx, vty, vtz, first_touch, dt, kn, P[mi, mj, ETA_N], ks,
                P[mi, mj, ETA_S], P[mi, mj, MU], cap_dashpot, bond, P[mi, mj, FS_MAX])
            if use_tension and sheared:
                fl = _cut(fl, relink)
                acc[NBROKEN] += 1.0
            pairs.es[k, 0] = ex
            pairs.es[k, 1] = ey
            pairs.es[k, 2] = ez
            diss += dq
            if use_tension:
                if form and P[mi, mj, KT] > 0.0 and (fl & BROKEN) == 0:
                    fl |= BONDED
                if fl & BONDED:
                    pairs.ft[k] = 0.0
                    pairs.sep[k] = 0.0
            pairs.flags[k] = fl
            fx = -fn * nx - ftx
            fy = -fn * ny - fty
            fz = -fn * nz - ftz
            # n x f_t: the torque's direction
            cx = ny * ftz - nz * fty
            cy = nz * ftx - nx * ftz
            cz = nx * fty - ny * ftx
            _push(F, T, i, 1.0, fx, fy, fz, -ai * cx, -ai * cy, -ai * cz)
            _push_j(F, T, SF, ST, j, split, fx, fy, fz, -aj * cx, -aj * cy, -aj * cz)
            if use_rolling:
                if P[mi, mj, KR] > 0.0:
                    kr = P[mi, mj, KR]
                    rx = (om[i, 0] - om[j, 0]) * dt
                    ry = (om[i, 1] - om[j, 1]) * dt
                    rz = (om[i, 2] - om[j, 2]) * dt
                    tw = rx * nx + ry * ny + rz * nz          # the twist about n is not rolling
                    mx, my, mz = tangent_history(pairs.mr[k, 0], pairs.mr[k, 1], pairs.mr[k, 2], nx, ny, nz)
                    mx, my, mz, dr = rolling_resistance_3d(mx, my, mz, rx - tw * nx, ry - tw * ny, rz - tw * nz,
                                                           kr, P[mi, mj, MU_R], rad[i] * rad[j] / sum_r, fn)
                    pairs.mr[k, 0] = mx
                    pairs.mr[k, 1] = my
                    pairs.mr[k, 2] = mz
                    diss += dr
                    _push(F, T, i, 0.0, 0.0, 0.0, 0.0, -mx, -my, -mz)
                    _push_j(F, T, SF, ST, j, split, 0.0, 0.0, 0.0, mx, my, mz)
                    if measure:
                        elastic += 0.5 * (mx * mx + my * my + mz * mz) / kr
            if measure:
                ncontact += 1
                elastic = spring_energy_3d(elastic, kn, overlap, ks, ex, ey, ez)
                if overlap / min(rad[i], rad[j]) > maxov:
                    maxov = overlap / min(rad[i], rad[j])
                fm = math.sqrt(fn * fn + ftx * ftx + fty * fty + ftz * ftz)
                FC[i] += fm
                _push_fc(FC, SFC, j, split, fm)
        elif use_tension:
            diss, elastic = linked_apart3(pairs, k, P, i, j, mi, mj, dist, sum_r, nx, ny, nz, vtx, vty, vtz,
                                          ai, aj, dt, relink, measure, acc, diss, elastic,
                                          F, T, FC, SF, ST, SFC, split)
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
def linked_apart3(pairs, k, P, i, j, mi, mj, dist, sum_r, nx, ny, nz, vtx, vty, vtz, ai, aj, dt, relink,
                  measure, acc, diss, elastic, F, T, FC, SF, ST, SFC, split):
    """A linked pair apart: the Maxwell link along n (the 2D law), cut past the reach
    (1 + c_d)(r_i + r_j) or its strength; a bond's shear as a vector.  Returns (diss, elastic)."""
    shear = P[mi, mj, FS_MAX] > 0.0
    if (pairs.flags[k] & TOUCHING) and not shear:
        diss += open_contact3(pairs, k, P[mi, mj, KS], P[mi, mj, KR])
    sep = dist - sum_r
    kt = P[mi, mj, KT]
    dsep = sep - pairs.sep[k]
    ft, dt_loss = maxwell_link(pairs.ft[k], dsep, dt, kt, P[mi, mj, ETA_T])
    if ft < 0.0 and not shear:
        dt_loss = maxwell_slack_loss(pairs.ft[k], dsep, dt, kt, P[mi, mj, ETA_T])
        ft = 0.0
    ftx = 0.0
    fty = 0.0
    ftz = 0.0
    ex = 0.0
    ey = 0.0
    ez = 0.0
    ds = 0.0
    intact = sep <= P[mi, mj, CD] * sum_r and ft <= P[mi, mj, FT_MAX]
    if intact and shear:
        ex, ey, ez = tangent_history(pairs.es[k, 0], pairs.es[k, 1], pairs.es[k, 2], nx, ny, nz)
        ftx, fty, ftz, ex, ey, ez, ds, intact = bond_shear_3d(ex, ey, ez, vtx, vty, vtz, dt, P[mi, mj, KS],
                                                              P[mi, mj, ETA_S], P[mi, mj, FS_MAX], P[mi, mj, MU],
                                                              -ft)
    if not intact:
        diss += 0.5 * pairs.ft[k] * pairs.ft[k] / kt
        pairs.ft[k] = 0.0
        pairs.flags[k] = _cut(pairs.flags[k], relink)
        acc[NBROKEN] += 1.0
        diss += open_contact3(pairs, k, P[mi, mj, KS], P[mi, mj, KR])
        return diss, elastic
    pairs.sep[k] = sep
    pairs.ft[k] = ft
    diss += dt_loss + ds
    fx = ft * nx - ftx
    fy = ft * ny - fty
    fz = ft * nz - ftz
    cx = ny * ftz - nz * fty
    cy = nz * ftx - nx * ftz
    cz = nx * fty - ny * ftx
    if shear:
        pairs.es[k, 0] = ex
        pairs.es[k, 1] = ey
        pairs.es[k, 2] = ez
        pairs.flags[k] |= TOUCHING
    _push(F, T, i, 1.0, fx, fy, fz, -ai * cx, -ai * cy, -ai * cz)
    _push_j(F, T, SF, ST, j, split, fx, fy, fz, -aj * cx, -aj * cy, -aj * cz)
    if measure:
        elastic += 0.5 * ft * ft / kt
        fm = math.sqrt(ft * ft + ftx * ftx + fty * fty + ftz * ftz)
        if shear:
            elastic += 0.5 * (ex * ex + ey * ey + ez * ez) / P[mi, mj, KS]
        FC[i] += fm
        _push_fc(FC, SFC, j, split, fm)
    return diss, elastic
