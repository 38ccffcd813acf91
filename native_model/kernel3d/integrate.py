"""The kick and drift of the 3D engine (leapfrog, as ``kernel/integrate.py``): a sphere's inertia
is isotropic (2/5 m r^2), so the spin needs no orientation and the torque acts on it directly
(d omega / dt = T / I, no Euler term).  Local damping acts on each component, as YADE's
NewtonIntegrator.  Kinematic elements keep their prescribed velocity and their work on the others
is accumulated.  With threads the blocks' force buffers are added here, in block order."""
import math

import numpy as np

from numba import prange

from ..jit import njit, njit_parallel
from ..kernel.integrate import _damping
from ..kernel.layout import DISS, KE, PE


@njit
def kick_range3(p, dt, g, measure, vsync, WF, WT, WFC, side, nc, do_drift, lim, lam, lo, hi):
    """Kick (and drift) elements lo..hi-1: the force is the particle arrays' plus the nc blocks'
    buffers that reach the element (side[c]), in block order.  Returns (work of the kinematic
    elements, kinetic and potential energy at t_n when measuring, all finite, rebuild needed,
    damping loss)."""
    work = 0.0
    lost = 0.0
    ke = 0.0
    pe = 0.0
    finite = True
    rebuild = False
    for i_ in range(lo, hi):
        i = np.uint64(i_)
        free = 1.0 - p.fixed[i]
        pw = 0.0
        d2 = 0.0
        for c in range(nc):
            if side[c, 0] <= i_ <= side[c, 1]:
                for d in range(3):
                    p.force[i, d] += WF[c, i, d]
                    p.torque[i, d] += WT[c, i, d]
                    WF[c, i, d] = 0.0
                    WT[c, i, d] = 0.0
                if measure:
                    p.fcontact[i] += WFC[c, i]
                    WFC[c, i] = 0.0
        for c in range(3):
            f = p.force[i, c]
            tq = p.torque[i, c]
            p.force[i, c] = 0.0
            p.torque[i, c] = 0.0
            pw += f * p.vel[i, c] + tq * p.omega[i, c]
            if lam > 0.0:
                fg = f + g[c] * p.mass[i]
                df = _damping(fg, p.vel[i, c] + 0.5 * dt * fg * p.inv_mass[i], lam)
                dq = _damping(tq, p.omega[i, c] + 0.5 * dt * tq * p.inv_inertia[i], lam)
                f += df
                tq += dq
            v = p.vel[i, c] + free * (dt * (f * p.inv_mass[i] + g[c]))
            w = p.omega[i, c] + free * (dt * tq * p.inv_inertia[i])
            if lam > 0.0:
                lost -= free * (dt * (df * 0.5 * (v + p.vel[i, c]) + dq * 0.5 * (w + p.omega[i, c])))
            if measure:
                ke += free * (0.5 * p.mass[i] * v * p.vel[i, c] + 0.5 * p.inertia[i] * w * p.omega[i, c])
                pe -= free * (p.mass[i] * g[c] * p.pos[i, c])
                vsync[i, c] = 0.5 * (v + p.vel[i, c])
                vsync[i, 3 + c] = 0.5 * (w + p.omega[i, c])
            if not (math.isfinite(v) and math.isfinite(w)):
                finite = False
            p.vel[i, c] = v
            p.omega[i, c] = w
            if do_drift:
                p.pos[i, c] += dt * v
                e = p.pos[i, c] - p.pos_ref[i, c]
                d2 += e * e
        work -= pw * dt * p.fixed[i]
        if d2 > lim:
            rebuild = True
    return work, ke, pe, finite, rebuild, lost


@njit
def _store_kick(row, sums):
    """A chunk's kick sums into its row of tw.red (the flags as 1 = finite + 2 = rebuild)."""
    work, ke, pe, fin, reb, lost = sums
    row[0] = work
    row[1] = ke
    row[2] = pe
    row[3] = (1.0 if fin else 0.0) + (2.0 if reb else 0.0)
    row[4] = lost


@njit_parallel
def kick_chunked3(p, dt, g, measure, vsync, tw, do_drift, lim, lam):
    """The kick over the threads: element chunks in parallel, their sums added in chunk order."""
    nc = tw.red.shape[0]
    n = p.pos.shape[0]
    for c in prange(nc):
        _store_kick(tw.red[c], kick_range3(p, dt, g, measure, vsync, tw.F, tw.T, tw.FC, tw.side, nc,
                                           do_drift, lim, lam, (n * c) // nc, (n * (c + 1)) // nc))
    work = 0.0
    ke = 0.0
    pe = 0.0
    lost = 0.0
    finite = True
    rebuild = False
    for c in range(nc):
        work += tw.red[c, 0]
        ke += tw.red[c, 1]
        pe += tw.red[c, 2]
        flag = int(tw.red[c, 3])
        finite = finite and (flag & 1) == 1
        rebuild = rebuild or (flag & 2) == 2
        lost += tw.red[c, 4]
    return work, ke, pe, finite, rebuild, lost


@njit
def kick_drift3(p, faces, dt, g, measure, meas, vsync, tw, do_drift, lim, lam, acc):
    """Kick (and drift unless do_drift is False) every element and face; measures the kinetic and
    potential energy at t_n and writes the synchronous velocities (v, omega) into vsync.
    Returns (work of the kinematic bodies, all finite, rebuild needed)."""
    if tw.F.shape[0] > 1:
        work, ke, pe, finite, rebuild, lost = kick_chunked3(p, dt, g, measure, vsync, tw, do_drift, lim, lam)
    else:
        work, ke, pe, finite, rebuild, lost = kick_range3(p, dt, g, measure, vsync, tw.F, tw.T, tw.FC, tw.side, 0,
                                                          do_drift, lim, lam, 0, p.pos.shape[0])
    acc[DISS] += lost
    for w_ in range(faces.kind.shape[0]):
        for c in range(3):
            work -= faces.force[w_, c] * faces.vel[w_, c] * dt
    if do_drift and drift_faces(faces, dt, lim):
        rebuild = True
    if measure:
        meas[KE] = ke
        meas[PE] = pe
    return work, finite, rebuild


@njit
def drift_faces(faces, dt, lim):
    rebuild = False
    for w in range(faces.kind.shape[0]):
        d2 = 0.0
        for c in range(3):
            faces.a[w, c] += dt * faces.vel[w, c]
            faces.b[w, c] += dt * faces.vel[w, c]
            faces.c[w, c] += dt * faces.vel[w, c]
            e = faces.a[w, c] - faces.a_ref[w, c]
            d2 += e * e
        if d2 > lim:
            rebuild = True
    return rebuild


@njit
def drift3(p, faces, dt, lim):
    """x_{n+1} = x_n + dt v_{n+1/2} for elements and faces; True when a rebuild is needed."""
    rebuild = False
    for i in range(p.pos.shape[0]):
        d2 = 0.0
        for c in range(3):
            p.pos[i, c] += dt * p.vel[i, c]
            e = p.pos[i, c] - p.pos_ref[i, c]
            d2 += e * e
        if d2 > lim:
            rebuild = True
    return drift_faces(faces, dt, lim) or rebuild
