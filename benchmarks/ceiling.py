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
"""
import argparse
import json
import math
import sys
import time

import numpy as np

from native_model import kernel
from native_model.jit import njit
from native_model.params import ETA_N, KN, KS, MU


@njit
def bare_pair_forces(pos, vel, om, rad, pi, pj, es, n, F, T, kn, ks, eta_n, mu, dt):
    """Linear spring-dashpot + tangential history with a Coulomb slider, radii as arms."""
    for k_ in range(n):
        k = np.uint64(k_)
        i = pi[k]
        j = pj[k]
        dx = pos[j, 0] - pos[i, 0]
        dy = pos[j, 1] - pos[i, 1]
        sum_r = rad[i] + rad[j]
        d2 = dx * dx + dy * dy
        if d2 >= sum_r * sum_r:
            es[k] = 0.0
            continue
        dist = math.sqrt(d2)
        inv = 1.0 / dist
        nx = dx * inv
        ny = dy * inv
        dvx = vel[i, 0] - vel[j, 0]
        dvy = vel[i, 1] - vel[j, 1]
        fn = kn * (sum_r - dist) + eta_n * (dvx * nx + dvy * ny)
        if fn < 0.0:
            fn = 0.0
        e = es[k] + ks * dt * (-dvx * ny + dvy * nx + rad[i] * om[i] + rad[j] * om[j])
        cap = mu * fn
        if e > cap:
            e = cap
        elif e < -cap:
            e = -cap
        es[k] = e
        fx = -fn * nx + e * ny
        fy = -fn * ny - e * nx
        F[i, 0] += fx
        F[i, 1] += fy
        F[j, 0] -= fx
        F[j, 1] -= fy
        T[i] -= rad[i] * e
        T[j] -= rad[j] * e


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


@njit
def _bare_steps(pos, vel, om, rad, inv_m, inv_i, fixed, pi, pj, es, n, F, T, kn, ks, eta_n, mu, dt, gx, gy,
                nsteps):
    for _ in range(nsteps):
        bare_pair_forces(pos, vel, om, rad, pi, pj, es, n, F, T, kn, ks, eta_n, mu, dt)
        bare_kick(pos, vel, om, inv_m, inv_i, fixed, F, T, dt, gx, gy)


@njit
def _native_steps(p, pairs, P, dt, gx, gy, relink, form, cap_dashpot, contact_arm, lam, acc, meas, vhalf, tw,
                  nsteps, use_tension):
    for _ in range(nsteps):
        kernel.pair_forces(p, pairs, P, dt, use_tension, relink, False, form, cap_dashpot, contact_arm, False,
                           acc, meas, p.force, p.torque, p.fcontact, p.force, p.torque, p.fcontact, p.pos.shape[0],
                           0, pairs.n[0])
        kernel.kick_drift_range(p, dt, gx, gy, False, vhalf, tw.F, tw.T, tw.FC, tw.side, 0, True, math.inf,
                                0, p.pos.shape[0], lam)


# use_tension as a constant, as in kernel.ADVANCE
@njit
def _native_contact(p, pairs, P, dt, gx, gy, relink, form, cap_dashpot, contact_arm, lam, acc, meas, vhalf, tw,
                    nsteps):
    _native_steps(p, pairs, P, dt, gx, gy, relink, form, cap_dashpot, contact_arm, lam, acc, meas, vhalf, tw,
                  nsteps, False)


@njit
def _native_tension(p, pairs, P, dt, gx, gy, relink, form, cap_dashpot, contact_arm, lam, acc, meas, vhalf, tw,
                    nsteps):
    _native_steps(p, pairs, P, dt, gx, gy, relink, form, cap_dashpot, contact_arm, lam, acc, meas, vhalf, tw,
                  nsteps, True)


def _copy(nt):
    return type(nt)(*[a.copy() for a in nt])


def _check(sim):
    if sim.use_rolling:
        raise ValueError(f"{sim.scene.source}: laws: rolling_resistance is not compared (the bare kernel has none); "
                         "time a scene without it")


def scene_end_state(path):
    """The scene of ``path`` checked for the comparison, then run to its end."""
    from native_model.scene import load_scene
    from native_model.simulation import Simulation
    sim = Simulation(load_scene(path), allow_unstable_dt=True)
    _check(sim)             # before the run, not after it
    sim.run()
    return sim


def measure(sim, steps=50, reps=15):
    """Time the native pair pass + kick and the bare kernel on sim's current state (one thread).
    The bare kernel takes the parameters of material pair (0, 0)."""
    _check(sim)
    s, P, p0, pairs0 = sim.settings, sim.P, sim.particles, sim.pairs
    native_steps = _native_tension if sim.use_tension else _native_contact
    n = int(pairs0.n[0])
    args = (s[kernel.S_DT], s[kernel.S_GX], s[kernel.S_GY], s[kernel.S_RELINK] != 0.0, s[kernel.S_FORM] != 0.0,
            s[kernel.S_CAP_DASHPOT] != 0.0, s[kernel.S_CONTACT_ARM] != 0.0, s[kernel.S_DAMP])
    bare_par = (P[0, 0, KN], P[0, 0, KS], P[0, 0, ETA_N], P[0, 0, MU])

    def run_native(k):
        p, pairs = _copy(p0), _copy(pairs0)
        acc, meas = np.zeros_like(sim.acc), np.zeros_like(sim.meas)
        t0 = time.perf_counter()
        native_steps(p, pairs, P, *args, acc, meas, np.zeros_like(sim.vsync), sim.work, k)
        return time.perf_counter() - t0

    def run_bare(k):
        p = _copy(p0)
        es = pairs0.es.copy()
        t0 = time.perf_counter()
        _bare_steps(p.pos, p.vel, p.omega, p.radius, p.inv_mass, p.inv_inertia, p.fixed, pairs0.i, pairs0.j, es,
                    n, p.force, p.torque, *bare_par, args[0], args[1], args[2], k)
        return time.perf_counter() - t0

    run_native(1)          # compile (or load the cache) outside the timing
    run_bare(1)
    tn, tb = [], []
    for _ in range(reps):
        tn.append(run_native(steps))
        tb.append(run_bare(steps))
    n_el = p0.pos.shape[0]
    d = np.hypot(*(p0.pos[pairs0.j[:n]] - p0.pos[pairs0.i[:n]]).T)
    touching = int(np.count_nonzero(d < p0.radius[pairs0.i[:n]] + p0.radius[pairs0.j[:n]]))
    native_us = float(np.median(tn)) / steps * 1e6
    bare_us = float(np.median(tb)) / steps * 1e6
    return {"n": n_el, "pairs": n, "touching": touching, "native_us_per_step": native_us,
            "bare_us_per_step": bare_us, "native_over_bare": native_us / bare_us,
            "bare_element_steps_per_s": n_el / (bare_us * 1e-6)}


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m benchmarks.ceiling", description=__doc__.split("\n\n")[0])
    ap.add_argument("scene", help="scene file (YAML); it is run first, then timed at its end state")
    ap.add_argument("--steps", type=int, default=50, help="steps per timing (default 50)")
    ap.add_argument("--reps", type=int, default=15, help="timings per kernel (default 15; the median is kept)")
    a = ap.parse_args(argv)
    try:
        print(json.dumps(measure(scene_end_state(a.scene), a.steps, a.reps)))
    except ValueError as exc:          # SceneError included: one line naming the file and the key
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
