"""The step loop: one jitted call advances many steps (neighbour-list rebuild, forces, kick,
drift), specialised to the physics a scene uses (``ADVANCE``).  Its shape (rebuild when an
element moved half the skin; forces; kick and drift; measure at the first step of a call) is
independent of the dimension: a 3D loop has the same stages over its own rooms.
"""
import math

from ..jit import njit, njit_step
from ..neighbors import (build_pairs, build_wall_pairs, copy_pairs, copy_wall_pairs,
                         transfer_pairs, transfer_wall_pairs)
from .integrate import drift, kick_drift, _kick_done
from .layout import (BROKEN_OVERFLOW, C_NEEDED, C_NREBUILDS, C_PENDING_DRIFT, C_REBUILD, DISS, M_DISS,
                     M_NBROKEN, M_WORK, NBROKEN, NONFINITE, OK, PAIR_OVERFLOW, PENDING_WORK, S_CAP_DASHPOT,
                     S_CONTACT_ARM, S_DAMP, S_DT, S_FORM, S_GX, S_GY, S_REACH, S_RELINK, S_ROLLING, S_SKIN,
                     S_TENSION, WALL_OVERFLOW, WORK)
from .pairs import pair_forces
from .threads import pair_kick_split, plan_split
from .walls import wall_step


@njit
def rebuild_lists(p, walls, pairs, scratch, wp, wscratch, broken, reach, skin, ctrl):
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


@njit_step
def _forces_and_kick(p, walls, pairs, wp, P, PW, dt, gx, gy, use_tension, relink, use_rolling, form, cap_dashpot,
                     contact_arm, measure, acc, meas, vsync, tw, do_drift, lim, lam):
    """One step's forces and kick.  One thread: the pair pass, the walls, the kick.  Threads: the
    walls first, then pairs and kick in one parallel region (pair_kick_split).  measure is a
    literal (the steps that measure nothing run loops without the measuring code).
    Returns (work of the kinematic bodies, all finite, rebuild needed)."""
    has_walls = walls.a.shape[0] > 0
    if has_walls:
        walls.force[:, :] = 0.0
    if tw.F.shape[0] > 1:
        if has_walls:
            wall_step(p, walls, wp, PW, dt, use_rolling, cap_dashpot, contact_arm, measure, acc, meas)
        work, ke, pe, fin, reb, lost = pair_kick_split(p, pairs, P, dt, use_tension, relink, use_rolling, form,
                                                       cap_dashpot, contact_arm, measure, acc, meas, vsync, tw,
                                                       gx, gy, do_drift, lim, lam)
        return _kick_done(walls, dt, measure, meas, acc, do_drift, lim, work, ke, pe, fin, reb, lost)
    pair_forces(p, pairs, P, dt, use_tension, relink, use_rolling, form, cap_dashpot, contact_arm, measure,
                acc, meas, p.force, p.torque, p.fcontact, p.force, p.torque, p.fcontact, p.pos.shape[0],
                0, pairs.n[0])
    if has_walls:
        wall_step(p, walls, wp, PW, dt, use_rolling, cap_dashpot, contact_arm, measure, acc, meas)
    return kick_drift(p, walls, dt, gx, gy, measure, meas, vsync, tw, do_drift, lim, lam, acc)


@njit
def _advance(p, walls, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl,
             acc, meas, vsync, tw, nsteps, measure_first, drift_last, use_tension, use_rolling):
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
            status = rebuild_lists(p, walls, pairs, scratch, wp, wscratch, broken, reach, skin, ctrl)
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
                                                 vsync, tw, do_drift, lim, lam)
        else:
            work, finite, reb = _forces_and_kick(p, walls, pairs, wp, P, PW, dt, gx, gy, use_tension, relink,
                                                 use_rolling, form, cap_dashpot, contact_arm, False, acc, meas,
                                                 vsync, tw, do_drift, lim, lam)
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
                    acc, meas, vsync, tw, nsteps, measure_first, drift_last):
    return _advance(p, walls, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl,
                    acc, meas, vsync, tw, nsteps, measure_first, drift_last, False, False)


@njit
def advance_tension(p, walls, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl,
                    acc, meas, vsync, tw, nsteps, measure_first, drift_last):
    return _advance(p, walls, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl,
                    acc, meas, vsync, tw, nsteps, measure_first, drift_last, True, False)


@njit
def advance_rolling(p, walls, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl,
                    acc, meas, vsync, tw, nsteps, measure_first, drift_last):
    return _advance(p, walls, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl,
                    acc, meas, vsync, tw, nsteps, measure_first, drift_last, False, True)


@njit
def advance_tension_rolling(p, walls, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl,
                            acc, meas, vsync, tw, nsteps, measure_first, drift_last):
    return _advance(p, walls, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl,
                    acc, meas, vsync, tw, nsteps, measure_first, drift_last, True, True)


# (tension, rolling) -> entry point
ADVANCE = {(False, False): advance_contact, (True, False): advance_tension,
           (False, True): advance_rolling, (True, True): advance_tension_rolling}


def advance_for(settings):
    """The step loop for a scene's settings (plain Python: the kernels never parse config)."""
    return ADVANCE[(bool(settings[S_TENSION] != 0.0), bool(settings[S_ROLLING] != 0.0))]
