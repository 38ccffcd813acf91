"""How close the step is to this machine's limit on a given scene: a bare kernel on the same contacts.

    python -m benchmarks.ceiling scene.yaml [--steps 50] [--reps 15]   (prints one JSON line)

The bound is the kind of kernel the speed issue measured its ceiling with: a linear spring-dashpot
normal force, a tangential spring with history capped by a Coulomb slider, one material, no energy
accounting, no links, no walls, the leapfrog kick and drift, one thread.  After a native run of the
scene, the bare kernel and the native pair pass + kick (the scene's own laws, energies included)
each advance ``steps`` steps from copies of the same end state with the same pair list and no
rebuild (the wall contacts and the rebuilds are left out of both: the bound is for the contact
loop).  The medians of ``reps`` such timings, interleaved, are reported.  The bare kernel gives the
same forces as the native one when the scene's conventions match it (tests/test_ceiling.py).
Its flags add the native law's pieces one at a time (benchmarks/ablation.py times them).
"""
import argparse
import json
import math
import sys
import time

import numpy as np

from native_model import kernel
from native_model.jit import njit, njit_inline
from native_model.params import ETA_N, ETA_S, KN, KS, MU
from native_model.state import TOUCHING


@njit
def bare_kick(pos, vel, om, inv_m, inv_i, fixed, F, T, dt, gx, gy):
    """The bare leapfrog kick and drift; the forces zeroed for the next step."""
    for i in range(pos.shape[0]):
        if not fixed[i]:
            vel[i, 0] += dt * (F[i, 0] * inv_m[i] + gx)
            vel[i, 1] += dt * (F[i, 1] * inv_m[i] + gy)
            om[i] += dt * T[i] * inv_i[i]
        pos[i, 0] += dt * vel[i, 0]
        pos[i, 1] += dt * vel[i, 1]
        F[i, 0] = 0.0
        F[i, 1] = 0.0
        T[i] = 0.0


@njit_inline
def bare_pair_forces(pos, vel, om, rad, mat, pi, pj, es, flags, n, F, T, P, dt, acc,
                     arm=False, materials=False, new_contact=False, dashpot=False, energy=False):
    """Linear spring-dashpot + tangential history with a Coulomb slider, radii as arms, material pair
    (0, 0)'s parameters; each flag adds one piece of the native law (benchmarks/ablation.py), a
    constant where it is called (left out, or inlined with a literal): a piece left out is not in
    the loop.  ``acc[0]`` gains the dissipation when ``energy``."""
    diss = 0.0
    kn = P[0, 0, KN]
    ks = P[0, 0, KS]
    eta_n = P[0, 0, ETA_N]
    eta_s = P[0, 0, ETA_S]
    mu = P[0, 0, MU]
    for k_ in range(n):
        k = np.uint64(k_)
        i = pi[k]
        j = pj[k]
        dx = pos[j, 0] - pos[i, 0]
        dy = pos[j, 1] - pos[i, 1]
        sum_r = rad[i] + rad[j]
        d2 = dx * dx + dy * dy
        fl = flags[k] if new_contact else np.uint8(0)
        if d2 >= sum_r * sum_r:
            if new_contact:
                if fl & TOUCHING:
                    es[k] = 0.0
                    flags[k] = fl & ~TOUCHING
            else:
                es[k] = 0.0
            continue
        dist = math.sqrt(d2)
        inv = 1.0 / dist
        nx = dx * inv
        ny = dy * inv
        if materials:
            mi = mat[i]
            mj = mat[j]
            kn = P[mi, mj, KN]
            ks = P[mi, mj, KS]
            eta_n = P[mi, mj, ETA_N]
            eta_s = P[mi, mj, ETA_S]
            mu = P[mi, mj, MU]
        dvx = vel[i, 0] - vel[j, 0]
        dvy = vel[i, 1] - vel[j, 1]
        v_n = dvx * nx + dvy * ny
        ai = rad[i]
        aj = rad[j]
        if arm:
            h = 0.5 * (sum_r - dist)
            ai = max(ai - h, 0.0)
            aj = max(aj - h, 0.0)
        v_s = -dvx * ny + dvy * nx + ai * om[i] + aj * om[j]
        overlap = sum_r - dist
        if new_contact:
            if (fl & TOUCHING) == 0:
                fl |= TOUCHING
                if v_n * dt > overlap:
                    v_s *= overlap / (v_n * dt)
            flags[k] = fl
        spring = kn * overlap
        fn = spring + eta_n * v_n
        if fn < 0.0:
            fn = 0.0
        if energy:
            diss += (fn - spring) * v_n * dt
        du = v_s * dt
        e = es[k] + ks * du
        cap = mu * fn
        if dashpot:
            if e > cap or e < -cap:
                e_new = cap if e > 0.0 else -cap
                if energy:
                    diss += 0.5 * (es[k] + e_new) * (du - (e_new - es[k]) / ks)
                e = e_new
                fs = e
            else:
                fs = e + eta_s * v_s
                if energy:
                    diss += (fs - e) * du
        else:
            if e > cap:
                e = cap
            elif e < -cap:
                e = -cap
            fs = e
        es[k] = e
        fx = -fn * nx + fs * ny
        fy = -fn * ny - fs * nx
        F[i, 0] += fx
        F[i, 1] += fy
        F[j, 0] -= fx
        F[j, 1] -= fy
        T[i] -= ai * fs
        T[j] -= aj * fs
    acc[0] += diss


@njit_inline
def bare_steps(p, pairs, es, flags, P, dt, gx, gy, acc, nsteps, arm, materials, new_contact, dashpot, energy):
    """``nsteps`` steps of the bare kernel (with the pieces flagged) and the bare kick."""
    for _ in range(nsteps):
        bare_pair_forces(p.pos, p.vel, p.omega, p.radius, p.material, pairs.i, pairs.j, es, flags, pairs.n[0],
                         p.force, p.torque, P, dt, acc, arm, materials, new_contact, dashpot, energy)
        bare_kick(p.pos, p.vel, p.omega, p.inv_mass, p.inv_inertia, p.fixed, p.force, p.torque, dt, gx, gy)


@njit
def _bare(p, pairs, es, flags, P, dt, gx, gy, acc, nsteps):
    bare_steps(p, pairs, es, flags, P, dt, gx, gy, acc, nsteps, False, False, False, False, False)


@njit
def _native_steps(p, pairs, P, dt, gx, gy, relink, form, cap_dashpot, contact_arm, lam, acc, meas, vsync, tw,
                  nsteps, use_tension):
    for _ in range(nsteps):
        kernel.pair_forces(p, pairs, P, dt, use_tension, relink, False, form, cap_dashpot, contact_arm, False,
                           acc, meas, p.force, p.torque, p.fcontact, p.force, p.torque, p.fcontact, p.pos.shape[0],
                           0, pairs.n[0])
        kernel.kick_drift_range(p, dt, gx, gy, False, vsync, tw.F, tw.T, tw.FC, tw.side, 0, True, math.inf,
                                0, p.pos.shape[0], lam)


# use_tension as a constant, as in kernel.ADVANCE
@njit
def _native_contact(p, pairs, P, dt, gx, gy, relink, form, cap_dashpot, contact_arm, lam, acc, meas, vsync, tw,
                    nsteps):
    _native_steps(p, pairs, P, dt, gx, gy, relink, form, cap_dashpot, contact_arm, lam, acc, meas, vsync, tw,
                  nsteps, False)


@njit
def _native_tension(p, pairs, P, dt, gx, gy, relink, form, cap_dashpot, contact_arm, lam, acc, meas, vsync, tw,
                    nsteps):
    _native_steps(p, pairs, P, dt, gx, gy, relink, form, cap_dashpot, contact_arm, lam, acc, meas, vsync, tw,
                  nsteps, True)


def _copy(nt):
    return type(nt)(*[a.copy() for a in nt])


def _check(sim):
    if sim.use_rolling:
        raise ValueError(f"{sim.scene.source}: laws: rolling_resistance is not compared (the bare kernel has none); "
                         "time a scene without it")


def scene_end_state(path):
    """The scene of ``path`` checked for the comparison, then run to its end."""
    from native_model import Simulation, load_scene
    sim = Simulation(load_scene(path), allow_unstable_dt=True)
    _check(sim)             # before the run, not after it
    sim.run()
    return sim


def native_timer(sim):
    """run(k): seconds for k steps of the native pair pass + kick (the scene's own laws) from copies of
    sim's current state, one thread."""
    s, P, p0, pairs0 = sim.settings, sim.P, sim.particles, sim.pairs
    native_steps = _native_tension if sim.use_tension else _native_contact
    args = (s[kernel.S_DT], s[kernel.S_GX], s[kernel.S_GY], s[kernel.S_RELINK] != 0.0, s[kernel.S_FORM] != 0.0,
            s[kernel.S_CAP_DASHPOT] != 0.0, s[kernel.S_CONTACT_ARM] != 0.0, s[kernel.S_DAMP])

    def run(k):
        p, pairs = _copy(p0), _copy(pairs0)
        acc, meas = np.zeros_like(sim.acc), np.zeros_like(sim.meas)
        t0 = time.perf_counter()
        native_steps(p, pairs, P, *args, acc, meas, np.zeros_like(sim.vsync), sim.thread_buffers, k)
        return time.perf_counter() - t0
    return run


def bare_timer(sim, variant=None):
    """run(k): seconds for k steps of the bare kernel (or of one of its variants with pieces added,
    benchmarks/ablation.py) from copies of sim's current state, on its pair list."""
    s, P, p0, pairs0 = sim.settings, sim.P, sim.particles, sim.pairs
    fn = variant or _bare
    dt, gx, gy = s[kernel.S_DT], s[kernel.S_GX], s[kernel.S_GY]

    def run(k):
        p = _copy(p0)
        es, flags = pairs0.es.copy(), pairs0.flags.copy()
        t0 = time.perf_counter()
        fn(p, pairs0, es, flags, P, dt, gx, gy, np.zeros(1), k)
        return time.perf_counter() - t0
    return run


def measure(sim, steps=50, reps=15):
    """Time the native pair pass + kick and the bare kernel on sim's current state (one thread).
    The bare kernel takes the parameters of material pair (0, 0)."""
    _check(sim)
    p0, pairs0 = sim.particles, sim.pairs
    n = int(pairs0.n[0])
    d = np.hypot(*(p0.pos[pairs0.j[:n]] - p0.pos[pairs0.i[:n]]).T)
    return compare(sim, native_timer(sim), bare_timer(sim), d, steps, reps)


def compare(sim, run_native, run_bare, dist, steps, reps):
    """The two timers interleaved, ``reps`` timings of ``steps`` steps each after one untimed step
    (compile, or load the cache), their medians per step; ``dist``: the centre distances of sim's
    pairs (for the touching count).  2D and 3D (benchmarks/ceiling3d.py) alike."""
    p0, pairs0 = sim.particles, sim.pairs
    n = int(pairs0.n[0])
    run_native(1)
    run_bare(1)
    tn, tb = [], []
    for _ in range(reps):
        tn.append(run_native(steps))
        tb.append(run_bare(steps))
    n_el = p0.pos.shape[0]
    touching = int(np.count_nonzero(dist < p0.radius[pairs0.i[:n]] + p0.radius[pairs0.j[:n]]))
    native_us = float(np.median(tn)) / steps * 1e6
    bare_us = float(np.median(tb)) / steps * 1e6
    return {"n": n_el, "pairs": n, "touching": touching, "native_us_per_step": native_us,
            "bare_us_per_step": bare_us, "native_over_bare": native_us / bare_us,
            "bare_element_steps_per_s": n_el / (bare_us * 1e-6)}


def end_state_main(prog, doc, measure, default_reps, argv=None, end_state=scene_end_state, default_steps=50):
    """The command line of a tool that runs a scene to its end and times kernels there (this one,
    benchmarks/ablation.py, benchmarks/ceiling3d.py): one JSON line out, or one error line naming the
    file and exit 2."""
    ap = argparse.ArgumentParser(prog=prog, description=doc.split("\n\n")[0])
    ap.add_argument("scene", help="scene file (YAML); it is run first, then timed at its end state")
    ap.add_argument("--steps", type=int, default=default_steps, help=f"steps per timing (default {default_steps})")
    ap.add_argument("--reps", type=int, default=default_reps,
                    help=f"timings per kernel (default {default_reps}; the median is kept)")
    a = ap.parse_args(argv)
    try:
        print(json.dumps(measure(end_state(a.scene), a.steps, a.reps)))
    except ValueError as exc:          # SceneError included: one line naming the file and the key
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


def main(argv=None):
    return end_state_main("python -m benchmarks.ceiling", __doc__, measure, 15, argv)


if __name__ == "__main__":
    sys.exit(main())
