"""The 3D step loop: the 2D loop's shape over the 3D rooms (rebuild when an element or a face
moved half the skin, the pair and face forces, the kick and drift, measure at a call's first
step), one entry point per physics (tension, rolling) as ``kernel/loop.py``."""
import math

import numpy as np

from numba import prange

from ..jit import njit, njit_parallel
from ..kernel.threads import _reduce_blocks, _zero_chunk, plan_split
from ..neighbors import copy_pairs, copy_wall_pairs, transfer_pairs, transfer_wall_pairs
from .faces import face_step
from .integrate import drift3, kick_drift3
from .layout import (BROKEN_OVERFLOW, C_NEEDED, C_NREBUILDS, C_PENDING_DRIFT, C_REBUILD, DISS, M_DISS,
                     M_NBROKEN, M_WORK, NBROKEN, NONFINITE, OK, PAIR_OVERFLOW, PENDING_WORK, S_CAP_DASHPOT,
                     S_CONTACT_ARM, S_DAMP, S_DT, S_FORM, S_GX, S_GY, S_GZ, S_REACH, S_RELINK, S_ROLLING,
                     S_SKIN, S_TENSION, WALL_OVERFLOW, WORK)
from .neighbors import build_face_pairs, build_pairs3
from .pairs import pair_forces3


@njit
def rebuild_lists3(p, faces, pairs, scratch, wp, wscratch, broken, reach, skin, ctrl):
    """Rebuild both neighbour lists, carrying contact history; returns a status code."""
    for i in range(p.pos.shape[0]):
        for c in range(3):
            if not math.isfinite(p.pos[i, c]):
                return NONFINITE
    n = build_pairs3(p.pos, p.radius, reach, skin, scratch.i, scratch.j)
    if n > scratch.i.shape[0] or n > pairs.i.shape[0]:
        ctrl[C_NEEDED] = n
        return PAIR_OVERFLOW
    if not transfer_pairs(pairs, scratch, n, p.pos.shape[0], broken):
        return BROKEN_OVERFLOW
    copy_pairs(scratch, pairs)
    if faces.kind.shape[0] > 0:
        nw = build_face_pairs(p.pos, p.radius, faces, skin, wscratch.i, wscratch.w)
        if nw > wscratch.i.shape[0] or nw > wp.i.shape[0]:
            ctrl[C_NEEDED] = nw
            return WALL_OVERFLOW
        transfer_wall_pairs(wp, wscratch, nw, faces.kind.shape[0])
        copy_wall_pairs(wscratch, wp)
    p.pos_ref[:, :] = p.pos
    faces.a_ref[:, :] = faces.a
    ctrl[C_REBUILD] = 0
    ctrl[C_NREBUILDS] += 1
    return OK


@njit_parallel
def pairs_split3(p, pairs, P, dt, use_tension, relink, use_rolling, form, cap_dashpot, contact_arm, measure,
                 acc, meas, tw):
    """The pair forces over the threads: one block of the pair list each (2D's plan_split: blocks
    of equal work cut where i changes), its elements' shares past the next block's first i into
    its buffers; the blocks' sums added in block order (the same bits every run)."""
    nb = tw.F.shape[0]
    for b in prange(nb):
        _zero_chunk(tw.acc[b], tw.meas[b])      # (a slice assigned inside prange was not zeroed: measured)
        pair_forces3(p, pairs, P, dt, use_tension, relink, use_rolling, form, cap_dashpot, contact_arm, measure,
                     tw.acc[b], tw.meas[b], p.force, p.torque, p.fcontact, tw.F[b], tw.T[b], tw.FC[b],
                     tw.side[b, 0], tw.bounds[b], tw.bounds[b + 1])
    _reduce_blocks(tw, nb, measure, acc, meas)


@njit
def _step3(p, faces, pairs, wp, P, PW, dt, g, use_tension, relink, use_rolling, form, cap_dashpot, contact_arm,
           measure, acc, meas, vsync, tw, do_drift, lim, lam):
    if faces.kind.shape[0] > 0:        # first: the faces write straight into the particle arrays
        face_step(p, faces, wp, PW, dt, use_rolling, cap_dashpot, contact_arm, measure, acc, meas)
    if tw.F.shape[0] > 1:
        pairs_split3(p, pairs, P, dt, use_tension, relink, use_rolling, form, cap_dashpot, contact_arm, measure,
                     acc, meas, tw)
    else:
        pair_forces3(p, pairs, P, dt, use_tension, relink, use_rolling, form, cap_dashpot, contact_arm, measure,
                     acc, meas, p.force, p.torque, p.fcontact, p.force, p.torque, p.fcontact, p.pos.shape[0],
                     0, pairs.n[0])
    return kick_drift3(p, faces, dt, g, measure, meas, vsync, tw, do_drift, lim, lam, acc)


@njit
def _advance3(p, faces, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl, acc, meas, vsync, tw,
              nsteps, measure_first, drift_last, use_tension, use_rolling):
    """Advance ``nsteps`` steps; returns (steps_done, status), as ``kernel/loop.py: _advance``."""
    dt = settings[S_DT]
    g = np.array([settings[S_GX], settings[S_GY], settings[S_GZ]])
    skin = settings[S_SKIN]
    reach = settings[S_REACH]
    relink = settings[S_RELINK] != 0.0
    form = settings[S_FORM] != 0.0
    lam = settings[S_DAMP]
    cap_dashpot = settings[S_CAP_DASHPOT] != 0.0
    contact_arm = settings[S_CONTACT_ARM] != 0.0
    lim = 0.25 * skin * skin
    if ctrl[C_PENDING_DRIFT]:
        acc[WORK] += acc[PENDING_WORK]
        acc[PENDING_WORK] = 0.0
        ctrl[C_PENDING_DRIFT] = 0
        if drift3(p, faces, dt, lim):
            ctrl[C_REBUILD] = 1
    if tw.F.shape[0] > 1:             # the pair list may have been replaced between calls
        plan_split(pairs, tw)
    for step in range(nsteps):
        if ctrl[C_REBUILD]:
            status = rebuild_lists3(p, faces, pairs, scratch, wp, wscratch, broken, reach, skin, ctrl)
            if status != OK:
                return step, status
            if tw.F.shape[0] > 1:
                plan_split(pairs, tw)
        measure = measure_first and step == 0
        if measure:
            meas[:] = 0.0
            p.fcontact[:] = 0.0
        do_drift = not (step == nsteps - 1 and not drift_last)
        if measure:
            work, finite, reb = _step3(p, faces, pairs, wp, P, PW, dt, g, use_tension, relink, use_rolling, form,
                                       cap_dashpot, contact_arm, True, acc, meas, vsync, tw, do_drift, lim, lam)
            meas[M_DISS] = acc[DISS]
            meas[M_WORK] = acc[WORK] + 0.5 * work
            meas[M_NBROKEN] = acc[NBROKEN]
        else:
            work, finite, reb = _step3(p, faces, pairs, wp, P, PW, dt, g, use_tension, relink, use_rolling, form,
                                       cap_dashpot, contact_arm, False, acc, meas, vsync, tw, do_drift, lim, lam)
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


# one entry point per (tension, rolling), written out as in kernel/loop.py (Numba's disk cache
# keeps module-level functions only)
@njit
def advance3_contact(p, faces, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl, acc, meas, vsync,
                     tw, nsteps, measure_first, drift_last):
    return _advance3(p, faces, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl, acc, meas, vsync, tw,
                     nsteps, measure_first, drift_last, False, False)


@njit
def advance3_tension(p, faces, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl, acc, meas, vsync,
                     tw, nsteps, measure_first, drift_last):
    return _advance3(p, faces, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl, acc, meas, vsync, tw,
                     nsteps, measure_first, drift_last, True, False)


@njit
def advance3_rolling(p, faces, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl, acc, meas, vsync,
                     tw, nsteps, measure_first, drift_last):
    return _advance3(p, faces, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl, acc, meas, vsync, tw,
                     nsteps, measure_first, drift_last, False, True)


@njit
def advance3_tension_rolling(p, faces, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl, acc, meas,
                             vsync, tw, nsteps, measure_first, drift_last):
    return _advance3(p, faces, pairs, scratch, wp, wscratch, broken, P, PW, settings, ctrl, acc, meas, vsync, tw,
                     nsteps, measure_first, drift_last, True, True)


ADVANCE3 = {(False, False): advance3_contact, (True, False): advance3_tension,
            (False, True): advance3_rolling, (True, True): advance3_tension_rolling}


def advance3_for(settings):
    return ADVANCE3[(bool(settings[S_TENSION] != 0.0), bool(settings[S_ROLLING] != 0.0))]
