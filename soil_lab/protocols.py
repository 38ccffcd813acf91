"""The lab's tests, each a function of a cell and explicit settings, returning its curve as rows.

    consolidate  servo the named platens to their stresses (isotropic seating, a normal load)
    biaxial      strain-controlled axial compression at a servo-held confining stress
    tension      direct tension between kinematic grips (links only), the sides free
    interface    a shear box: the soil carried along a fixed plate of the tool's material by its frame,
                 under a servo-held normal stress

Compression is positive.  Strains are nominal (of the dimensions at the test's start).
"""
import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from native_model import packing_state

from .servo import servo_gain, servo_speed


@dataclass(frozen=True)
class Settings:
    """How the lab runs its tests (SI units)."""
    servo_steps: int = 50          # steps per servo interval (the platens' speeds are set once per interval)
    record_every: int = 4          # servo intervals per recorded row
    servo_fraction: float = 0.5    # of a stress error closed per response time, per platen
    integral_time: float = 0.05    # s, the servo's integral time
    strain_rate_max: float = 2.0   # 1/s: a servo platen moves at most this x half the length it strains
                                   # (0.04 m/s on a 40 mm side; its impedance stress rho c v is then some
                                   # 360 Pa on the paper soil), so a loose sample closes evenly, not sideways
    tolerance: float = 0.02        # a seated sample reads its stresses within this fraction ...
    hold: int = 10                 # ... over this many consecutive intervals
    seat_window: int = 1           # each reading judged is the mean of this many intervals' (1: each
                                   # interval's own; a stiff sample's wall reading jumps by some 8 % for
                                   # an interval when one element chatters on it, measured)
    max_seat_time: float = 5.0     # s
    relax_time: float = 0.02       # s, after the platens are taken away (tension)


class NotSeated(RuntimeError):
    """The servo did not bring a sample to its stresses within max_seat_time."""


def _servo(cell, targets, gains, stresses, st, integral):
    """Set each servo platen's speed from its reading; ``integral`` (name -> Pa s) carries the
    integral term from interval to interval."""
    T = st.servo_steps * cell.dt
    for name, target in targets.items():
        gain, v_max = gains[name]
        v, integral[name] = servo_speed(stresses[name], target, gain, v_max, integral.get(name, 0.0), T,
                                        st.integral_time)
        cell.set_speed(name, v)


def _interval(cell, targets, modulus, st, integral):
    """One servo interval: run it, read the platens, set the servo platens' speeds.  Returns the
    mean wall forces and the platen stresses of the interval."""
    gains = gains_for(cell, targets, modulus, st)
    f, _ = cell.advance(st.servo_steps)
    s = cell.stresses(f)
    _servo(cell, targets, gains, s, st, integral)
    return f, s


def gains_for(cell, names, modulus, st):
    """Servo gains of the named platens.  The length a platen strains is the box's width for the
    sides and its height for the top and bottom; the time over which the sample answers is the
    servo interval or twice an elastic wave's transit of that length, whichever is longer (a
    platen reads only the elements next to it before the wave has crossed).  A platen also reads
    its own speed at once, through the contact dashpots and the sample's impedance rho c: the gain
    stays below 0.3 / Z of that (above 1 / Z it rings at the servo interval, measured).  Returns
    name -> (gain, fastest speed)."""
    rho = cell.solid_mass() / (cell.extent() * cell.depth)
    c = math.sqrt(modulus / rho)
    T = st.servo_steps * cell.dt
    out = {}
    for n in names:
        L = cell.strain_length(n)
        z = cell.impedance(n) + rho * c
        out[n] = (min(servo_gain(L, modulus, max(T, 2.0 * L / c), st.servo_fraction), 0.3 / z),
                  st.strain_rate_max * 0.5 * L)
    return out


def consolidate(cell, targets, modulus, st):
    """Servo the platens in ``targets`` (name -> Pa; the others stay put) until each reads its
    stress within ``st.tolerance`` for ``st.hold`` intervals (each reading the mean over the last
    ``st.seat_window`` intervals).  Returns the seconds it took."""
    t0, good, integral, recent = cell.t, 0, {}, deque(maxlen=st.seat_window)
    tol_pa = {n: st.tolerance * max(p, 1e-12) for n, p in targets.items()}
    while good < st.hold:
        if cell.t - t0 > st.max_seat_time:
            raise NotSeated(f"{cell.source}: the lab sample did not reach its platen stresses "
                            f"{ {n: round(p, 1) for n, p in targets.items()} } Pa within {st.max_seat_time:g} s"
                            + ("" if st.seat_window > 1 else " (a stiff sample's chattering wall: try --seat-window 10)"))
        _, s = _interval(cell, targets, modulus, st, integral)
        recent.append(s)
        read = {n: sum(r[n] for r in recent) / len(recent) for n in targets}     # one interval: its own reading
        good = good + 1 if all(abs(read[n] - p) <= tol_pa[n] for n, p in targets.items()) else 0
    for n in targets:
        cell.stop(n)
    return cell.t - t0


def biaxial(cell, sigma3, rate, strain_max, modulus, st):
    """Axial compression at the nominal strain rate ``rate`` (1/s) to ``strain_max``, the top platen
    driven down, the bottom fixed, the sides (``cell.lateral``: two in 2D, the biaxial test; four in
    3D, the triaxial test) servo-held at ``sigma3``.  Rows: t, axial strain, volumetric strain (area
    in 2D, volume in 3D; compression positive), sigma1 (mean of top and bottom), sigma3 (mean of the
    sides), deviator q, links."""
    H0 = cell.strain_length("top")
    A0 = cell.extent()
    cell.drive("top", rate * H0)
    cell.stop("bottom")
    sides = {n: sigma3 for n in cell.lateral}
    rows, acc, k, integral = [], np.zeros(2), 0, {}
    t0 = cell.t
    while True:
        _, s = _interval(cell, sides, modulus, st, integral)
        acc += (0.5 * (s["top"] + s["bottom"]), sum(s[n] for n in cell.lateral) / len(cell.lateral))
        k += 1
        if k == st.record_every:
            H = cell.strain_length("top")
            s1, s3 = acc / k
            ea = (H0 - H) / H0
            pack = packing_state(cell.sim)
            rows.append({"t": cell.t - t0, "axial_strain": ea, "volumetric_strain": (A0 - cell.extent()) / A0,
                         "sigma1": s1, "sigma3": s3, "q": s1 - s3, "n_links": cell.n_links(),
                         "mean_overlap_ratio": pack["mean_overlap_ratio"],
                         "max_overlap_ratio": pack["max_overlap_ratio"]})
            acc[:], k = 0.0, 0
            if ea >= strain_max:
                break
    cell.stop("top")
    return rows


def tension(cell, rate, strain_max, st, grip=3.0):
    """Direct tension: the platens are taken away, the sample relaxes, the elements within ``grip``
    radii of its bottom and top become kinematic grips and the top one is pulled up at ``rate`` (1/s)
    of the sample's height.  The pull is the grip's power over its speed.  Ends at ``strain_max``
    or when the pull has fallen below 5 % of its peak (broken through).  Rows: t, strain, force (N),
    stress (Pa on the sample's section: its width and depth in 2D), links."""
    cell.remove_walls(list(cell.walls))
    cell.advance(max(1, int(round(st.relax_time / cell.dt))))
    p = cell.sim.particles
    y, r = p.pos[:, cell.up], p.radius
    lo, hi = float(np.min(y - r)), float(np.max(y + r))
    geo = cell.cross_section(p.pos, r)
    area = cell.section_area(geo)
    L0 = hi - lo
    v = rate * L0
    rmean = float(np.mean(r))
    cell.grip(y - r < lo + grip * rmean, 0.0)
    cell.grip(y + r > hi - grip * rmean, v)
    cell.advance(1)                      # the power of the step that set the grips going is not a pull
    rows, acc, k, peak = [], 0.0, 0, 0.0
    t0 = cell.t
    while True:
        _, power = cell.advance(st.servo_steps)
        acc += power / v
        k += 1
        if k == st.record_every:
            force = acc / k
            strain = v * (cell.t - t0) / L0
            rows.append({"t": cell.t - t0, "strain": strain, "force": force,
                         "stress": force / area, "n_links": cell.n_links()})
            acc, k = 0.0, 0
            peak = max(peak, force)
            if strain >= strain_max or (peak > 0 and force < 0.05 * peak and strain > 0.02):
                break
    return rows, {**geo, "height": L0} if cell.up == 2 else {**geo, "length": L0}


def interface(cell, sigma_n, speed, travel, modulus, st):
    """A shear box: the frame (``cell.frame``: the top platen, which holds ``sigma_n``, and the sides
    across the slide) carries the soil at ``speed`` along the fixed plate (along x) for ``travel`` (m).
    Rows: t, slip (m), tau and sigma_n that the soil puts on the plate's middle (``bottom``; Pa of
    its length and the sample's depth in 2D, of its length and the box's width in 3D), tau / sigma_n."""
    top = {"top": sigma_n}
    for name in cell.frame:
        cell.carry(name, speed)
    rows, acc, k, integral = [], np.zeros(2), 0, {}
    t0 = cell.t
    while True:
        f, _ = _interval(cell, top, modulus, st, integral)
        acc += cell.plate_stresses(f)
        k += 1
        if k == st.record_every:
            tau, sn = acc / k
            slip = speed * (cell.t - t0)
            rows.append({"t": cell.t - t0, "slip": slip, "tau": tau, "sigma_n": sn,
                         "ratio": tau / sn if sn > 0 else math.nan})
            acc[:], k = 0.0, 0
            if slip >= travel:
                break
    for name in cell.frame:
        cell.stop(name)
    return rows
