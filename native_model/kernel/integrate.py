"""Integration: the kick and the drift of the elements and the walls.

Integrator (leapfrog / symplectic Euler, as in YADE's NewtonIntegrator):

    forces F_n at positions x_n, with the dashpots fed the displacement
        increments of the last step, du = v_{n-1/2} dt (paper eqs. 1-5)
    v_{n+1/2} = v_{n-1/2} + dt (F_n / m + g)         (eq. 9)
    x_{n+1}   = x_n + dt v_{n+1/2}

Kinetic energy at t_n is measured as 1/2 m v_{n-1/2} . v_{n+1/2}, the
quantity leapfrog conserves exactly for linear springs.  Kinematic bodies
(fixed elements, moving walls) move with their prescribed velocity; the work
they do on the elements is accumulated in ``acc[WORK]`` (by the step loop, ``loop.py``).
"""
import math

import numpy as np

from numba import prange

from ..jit import njit, njit_parallel, njit_step
from .layout import DISS, KE, PE


@njit_step
def _damping(f, v_est, lam):
    """Cundall's local damping force on one component: f (1 - lam sign(f v)) - f = -lam |f| sign(v),
    written without branches (sign(0) = 0 as before; the branchy form kept the kick's loop from
    vectorising: 42 of the bonded cut's 175 us a step, measured; copysign and a select instead of
    np.sign: the bonded cut's kick 19.7 -> 16.7 us)."""
    return -lam * math.copysign(abs(f), v_est) if v_est != 0.0 else 0.0


@njit_step
def kick_drift_range(p, dt, gx, gy, measure, vsync, WF, WT, WFC, side, nc, do_drift, lim, lo, hi, lam):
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
            vsync[i, 0] = 0.5 * (vx + p.vel[i, 0])      # = vel exactly for a kinematic element
            vsync[i, 1] = 0.5 * (vy + p.vel[i, 1])
            vsync[i, 2] = 0.5 * (w + p.omega[i])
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


@njit_step
def kick_drift(p, walls, dt, gx, gy, measure, meas, vsync, tw, do_drift, lim, lam, acc):
    """Kick (and drift, unless do_drift is False) every element, one thread; measures kinetic and
    potential energy at t_n.  ``vsync`` receives the synchronous velocity
    (v_{n-1/2} + v_{n+1/2}) / 2 when measuring (what final.csv reports).
    Returns (work of the kinematic bodies, all finite, rebuild needed)."""
    work, ke, pe, fin, reb, lost = kick_drift_range(p, dt, gx, gy, measure, vsync, tw.F, tw.T, tw.FC, tw.side, 0,
                                                    do_drift, lim, 0, p.pos.shape[0], lam)
    return _kick_done(walls, dt, measure, meas, acc, do_drift, lim, work, ke, pe, fin, reb, lost)


@njit_step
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


@njit_step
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
