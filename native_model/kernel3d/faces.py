"""Element-face contacts of the 3D engine (planes and mesh triangles), one contact per element
per wall body (the closest of its faces, which takes over the spring of a sibling that held the
contact: an element rolling across a mesh's edge keeps its history), through the same contact
sequence as pairs.  The normal points from the element to the face; the face does not spin."""
import math

import numpy as np

from ..jit import njit
from ..kernel.contact import compressed_contact_3d, spring_energy_3d, tangent_history
from ..kernel.layout import DISS, EL, MAXOVERLAP, NCONTACT
from ..laws.rolling import rolling_resistance_3d
from ..params import ETA_N, ETA_S, KN, KR, KS, MU, MU_R
from ..state import TOUCHING
from .geometry import face_gap
from .pairs import open_contact3


@njit
def _body_contact(wp, faces, pos, k, d, lo, hi, PW, mat):
    """Is face pair k its body's contact with the element (the closest of the body's faces in
    the element's run [lo, hi); ties: the first)?  If so it takes over a sibling's spring.
    Returns the energy of stale siblings lost, or -1.0 when k is not the body's contact."""
    i = wp.i[k]
    body = faces.body[wp.w[k]]
    for q in range(lo, hi):
        w2 = wp.w[q]
        if q != k and faces.body[w2] == body:
            dq, _, _, _ = face_gap(faces, w2, pos[i, 0], pos[i, 1], pos[i, 2])
            if dq < d or (dq == d and q < k):
                return -1.0
    diss = 0.0
    for q in range(lo, hi):
        w2 = wp.w[q]
        if q != k and faces.body[w2] == body and (wp.flags[q] & TOUCHING):
            if (wp.flags[k] & TOUCHING) == 0:
                for c in range(3):
                    wp.es[k, c] = wp.es[q, c]
                    wp.mr[k, c] = wp.mr[q, c]
                    wp.es[q, c] = 0.0
                    wp.mr[q, c] = 0.0
                wp.flags[k] |= TOUCHING
                wp.flags[q] &= ~TOUCHING
            else:
                diss += open_contact3(wp, q, PW[mat[i], faces.material[w2], KS],
                                      PW[mat[i], faces.material[w2], KR])
    return diss


@njit
def face_forces(p, faces, wp, PW, dt, use_rolling, cap_dashpot, contact_arm, measure, acc, meas):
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
        if k_ >= hi:
            lo = k_
            hi = k_ + 1
            while hi < nwp and wp.i[hi] == i:
                hi += 1
        d, nx, ny, nz = face_gap(faces, w, pos[i, 0], pos[i, 1], pos[i, 2])
        r = rad[i]
        mi = mat[i]
        mw = faces.material[w]
        if hi - lo > 1:
            dq = _body_contact(wp, faces, pos, k, d, lo, hi, PW, mat)
            if dq < 0.0:
                continue
            diss += dq
        if d >= r:
            if wp.flags[k] & TOUCHING:
                diss += open_contact3(wp, k, PW[mi, mw, KS], PW[mi, mw, KR])
            continue
        overlap = r - d
        arm = max(r - 0.5 * overlap, 0.0) if contact_arm else r
        wx = arm * om[i, 0]
        wy = arm * om[i, 1]
        wz = arm * om[i, 2]
        cvx = vel[i, 0] - faces.vel[w, 0] + (wy * nz - wz * ny)
        cvy = vel[i, 1] - faces.vel[w, 1] + (wz * nx - wx * nz)
        cvz = vel[i, 2] - faces.vel[w, 2] + (wx * ny - wy * nx)
        v_n = cvx * nx + cvy * ny + cvz * nz
        first_touch = (wp.flags[k] & TOUCHING) == 0
        wp.flags[k] |= TOUCHING
        kn = PW[mi, mw, KN]
        ks = PW[mi, mw, KS]
        ex, ey, ez = tangent_history(wp.es[k, 0], wp.es[k, 1], wp.es[k, 2], nx, ny, nz)
        fn, ftx, fty, ftz, ex, ey, ez, dq, _ = compressed_contact_3d(
            ex, ey, ez, overlap, v_n, cvx - v_n * nx, cvy - v_n * ny, cvz - v_n * nz, first_touch, dt, kn,
            PW[mi, mw, ETA_N], ks, PW[mi, mw, ETA_S], PW[mi, mw, MU], cap_dashpot, False, 0.0)
        wp.es[k, 0] = ex
        wp.es[k, 1] = ey
        wp.es[k, 2] = ez
        diss += dq
        fx = -fn * nx - ftx
        fy = -fn * ny - fty
        fz = -fn * nz - ftz
        F[i, 0] += fx
        F[i, 1] += fy
        F[i, 2] += fz
        T[i, 0] -= arm * (ny * ftz - nz * fty)
        T[i, 1] -= arm * (nz * ftx - nx * ftz)
        T[i, 2] -= arm * (nx * fty - ny * ftx)
        faces.force[w, 0] -= fx
        faces.force[w, 1] -= fy
        faces.force[w, 2] -= fz
        if use_rolling:
            if PW[mi, mw, KR] > 0.0:
                kr = PW[mi, mw, KR]
                rx = om[i, 0] * dt
                ry = om[i, 1] * dt
                rz = om[i, 2] * dt
                tw = rx * nx + ry * ny + rz * nz
                mx, my, mz = tangent_history(wp.mr[k, 0], wp.mr[k, 1], wp.mr[k, 2], nx, ny, nz)
                mx, my, mz, dr = rolling_resistance_3d(mx, my, mz, rx - tw * nx, ry - tw * ny, rz - tw * nz,
                                                       kr, PW[mi, mw, MU_R], r, fn)
                wp.mr[k, 0] = mx
                wp.mr[k, 1] = my
                wp.mr[k, 2] = mz
                diss += dr
                T[i, 0] -= mx
                T[i, 1] -= my
                T[i, 2] -= mz
                if measure:
                    elastic += 0.5 * (mx * mx + my * my + mz * mz) / kr
        if measure:
            ncontact += 1
            elastic = spring_energy_3d(elastic, kn, overlap, ks, ex, ey, ez)
            if overlap / r > maxov:
                maxov = overlap / r
            p.fcontact[i] += math.sqrt(fn * fn + ftx * ftx + fty * fty + ftz * ftz)
    acc[DISS] += diss
    if measure:
        meas[EL] += elastic
        meas[NCONTACT] += ncontact
        if maxov > meas[MAXOVERLAP]:
            meas[MAXOVERLAP] = maxov


@njit
def face_step(p, faces, wp, PW, dt, use_rolling, cap_dashpot, contact_arm, measure, acc, meas):
    """The elements' face contacts: forces on both, the faces' impulse (and measured force)."""
    faces.force[:, :] = 0.0
    face_forces(p, faces, wp, PW, dt, use_rolling, cap_dashpot, contact_arm, measure, acc, meas)
    for w in range(faces.kind.shape[0]):
        for c in range(3):
            faces.impulse[w, c] += faces.force[w, c] * dt
            if measure:
                faces.fmeas[w, c] = faces.force[w, c]
