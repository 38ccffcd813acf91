"""How close the 3D step is to this machine's limit on a given scene: a bare sphere kernel on the same
contacts (the 3D counterpart of ``benchmarks/ceiling.py``).

    python -m benchmarks.ceiling3d scene.yaml [--steps 20] [--reps 9]   (prints one JSON line)

The bare kernel: a linear spring-dashpot normal force, a tangential spring vector with history, kept
in the tangent plane as the contact turns (``kernel/contact.tangent_history``, as the engine and
LIGGGHTS' tangential history do) and capped by a Coulomb slider along its own direction, the radii
as arms, material pair (0, 0)'s parameters, no energy accounting, no links, no rolling, no walls,
the leapfrog kick and drift, one thread.  After a native run of the scene, the bare kernel and the
native 3D pair pass + kick (the scene's own laws, energies included) each advance ``steps`` steps
from copies of the same end state with the same pair list and no rebuild; the medians of ``reps``
such timings, interleaved, are reported.  It gives the engine's forces when the scene's conventions
match it (tests/test_ceiling.py).
"""
import math
import sys
import time

import numpy as np

from native_model import kernel3d as K
from native_model.kernel3d.integrate import kick_range3
from native_model.kernel3d.pairs import pair_forces3
from native_model.jit import njit, njit_inline
from native_model.kernel.contact import tangent_history
from native_model.params import ETA_N, KN, KS, MU

from .ceiling import _copy, compare, end_state_main


@njit
def bare_kick3(pos, vel, om, inv_m, inv_i, fixed, F, T, dt, gx, gy, gz):
    """The bare leapfrog kick and drift of spheres; the forces zeroed for the next step."""
    for i in range(pos.shape[0]):
        if not fixed[i]:
            vel[i, 0] += dt * (F[i, 0] * inv_m[i] + gx)
            vel[i, 1] += dt * (F[i, 1] * inv_m[i] + gy)
            vel[i, 2] += dt * (F[i, 2] * inv_m[i] + gz)
            for c in range(3):
                om[i, c] += dt * T[i, c] * inv_i[i]
        for c in range(3):
            pos[i, c] += dt * vel[i, c]
            F[i, c] = 0.0
            T[i, c] = 0.0


@njit_inline
def bare_pair_forces3(pos, vel, om, rad, pi, pj, es, n, F, T, P, dt):
    """Linear spring-dashpot + tangential history vector with a Coulomb slider, radii as arms, material
    pair (0, 0)'s parameters; a pair apart forgets its spring."""
    kn = P[0, 0, KN]
    ks = P[0, 0, KS]
    eta_n = P[0, 0, ETA_N]
    mu = P[0, 0, MU]
    for k_ in range(n):
        k = np.uint64(k_)
        i = pi[k]
        j = pj[k]
        dx = pos[j, 0] - pos[i, 0]
        dy = pos[j, 1] - pos[i, 1]
        dz = pos[j, 2] - pos[i, 2]
        sum_r = rad[i] + rad[j]
        d2 = dx * dx + dy * dy + dz * dz
        if d2 >= sum_r * sum_r:
            es[k, 0] = 0.0
            es[k, 1] = 0.0
            es[k, 2] = 0.0
            continue
        dist = math.sqrt(d2)
        inv = 1.0 / dist
        nx = dx * inv
        ny = dy * inv
        nz = dz * inv
        ai = rad[i]
        aj = rad[j]
        wx = ai * om[i, 0] + aj * om[j, 0]
        wy = ai * om[i, 1] + aj * om[j, 1]
        wz = ai * om[i, 2] + aj * om[j, 2]
        cvx = vel[i, 0] - vel[j, 0] + (wy * nz - wz * ny)
        cvy = vel[i, 1] - vel[j, 1] + (wz * nx - wx * nz)
        cvz = vel[i, 2] - vel[j, 2] + (wx * ny - wy * nx)
        v_n = cvx * nx + cvy * ny + cvz * nz
        fn = kn * (sum_r - dist) + eta_n * v_n
        if fn < 0.0:
            fn = 0.0
        ex, ey, ez = tangent_history(es[k, 0], es[k, 1], es[k, 2], nx, ny, nz)
        ex += ks * (cvx - v_n * nx) * dt
        ey += ks * (cvy - v_n * ny) * dt
        ez += ks * (cvz - v_n * nz) * dt
        cap = mu * fn
        e2 = ex * ex + ey * ey + ez * ez
        if e2 > cap * cap:
            s = cap / math.sqrt(e2)
            ex *= s
            ey *= s
            ez *= s
        es[k, 0] = ex
        es[k, 1] = ey
        es[k, 2] = ez
        fx = -fn * nx - ex
        fy = -fn * ny - ey
        fz = -fn * nz - ez
        cx = ny * ez - nz * ey          # n x f_t
        cy = nz * ex - nx * ez
        cz = nx * ey - ny * ex
        F[i, 0] += fx
        F[i, 1] += fy
        F[i, 2] += fz
        F[j, 0] -= fx
        F[j, 1] -= fy
        F[j, 2] -= fz
        T[i, 0] -= ai * cx
        T[i, 1] -= ai * cy
        T[i, 2] -= ai * cz
        T[j, 0] -= aj * cx
        T[j, 1] -= aj * cy
        T[j, 2] -= aj * cz


@njit
def _bare3(p, pairs, es, P, dt, gx, gy, gz, nsteps):
    for _ in range(nsteps):
        bare_pair_forces3(p.pos, p.vel, p.omega, p.radius, pairs.i, pairs.j, es, pairs.n[0], p.force, p.torque,
                          P, dt)
        bare_kick3(p.pos, p.vel, p.omega, p.inv_mass, p.inv_inertia, p.fixed, p.force, p.torque, dt, gx, gy, gz)


@njit
def _native_steps3(p, pairs, P, dt, g, relink, form, cap_dashpot, contact_arm, lam, acc, meas, vsync, tw,
                   nsteps, use_tension):
    for _ in range(nsteps):
        pair_forces3(p, pairs, P, dt, use_tension, relink, False, form, cap_dashpot, contact_arm, False,
                     acc, meas, p.force, p.torque, p.fcontact, p.force, p.torque, p.fcontact, p.pos.shape[0],
                     0, pairs.n[0])
        kick_range3(p, dt, g, False, vsync, tw.F, tw.T, tw.FC, tw.side, 0, True, math.inf, lam, 0,
                    p.pos.shape[0])


# use_tension as a constant, as in kernel3d.ADVANCE3
@njit
def _native3_contact(p, pairs, P, dt, g, relink, form, cap_dashpot, contact_arm, lam, acc, meas, vsync, tw, nsteps):
    _native_steps3(p, pairs, P, dt, g, relink, form, cap_dashpot, contact_arm, lam, acc, meas, vsync, tw, nsteps,
                   False)


@njit
def _native3_tension(p, pairs, P, dt, g, relink, form, cap_dashpot, contact_arm, lam, acc, meas, vsync, tw, nsteps):
    _native_steps3(p, pairs, P, dt, g, relink, form, cap_dashpot, contact_arm, lam, acc, meas, vsync, tw, nsteps,
                   True)


def scene_end_state3(path):
    """The 3D scene of ``path`` checked for the comparison, then run to its end."""
    from native_model import Simulation3D, load_scene
    scene = load_scene(path)
    if getattr(scene, "dimensions", 2) != 3:
        raise ValueError(f"{path}: dimensions: a 2D scene; time it with python -m benchmarks.ceiling")
    sim = Simulation3D(scene, allow_unstable_dt=True)
    if sim.use_rolling:
        raise ValueError(f"{path}: laws: rolling_resistance is not compared (the bare kernel has none); "
                         "time a scene without it")
    sim.run()
    return sim


def native_timer3(sim):
    """run(k): seconds for k steps of the native 3D pair pass + kick from copies of sim's state."""
    s, P, p0, pairs0 = sim.settings, sim.P, sim.particles, sim.pairs
    steps = _native3_tension if sim.use_tension else _native3_contact
    g = np.array([s[K.S_GX], s[K.S_GY], s[K.S_GZ]])
    args = (s[K.S_DT], g, s[K.S_RELINK] != 0.0, s[K.S_FORM] != 0.0, s[K.S_CAP_DASHPOT] != 0.0,
            s[K.S_CONTACT_ARM] != 0.0, s[K.S_DAMP])

    def run(k):
        p, pairs = _copy(p0), _copy(pairs0)
        acc, meas = np.zeros_like(sim.acc), np.zeros_like(sim.meas)
        t0 = time.perf_counter()
        steps(p, pairs, P, *args, acc, meas, np.zeros_like(sim.vsync), sim.thread_buffers, k)
        return time.perf_counter() - t0
    return run


def bare_timer3(sim):
    """run(k): seconds for k steps of the bare 3D kernel from copies of sim's state, on its pair list."""
    s, P, p0, pairs0 = sim.settings, sim.P, sim.particles, sim.pairs

    def run(k):
        p, es = _copy(p0), pairs0.es.copy()
        t0 = time.perf_counter()
        _bare3(p, pairs0, es, P, s[K.S_DT], s[K.S_GX], s[K.S_GY], s[K.S_GZ], k)
        return time.perf_counter() - t0
    return run


def measure3(sim, steps=20, reps=9):
    """Time the native 3D pair pass + kick and the bare kernel on sim's current state (one thread)."""
    p0, pairs0 = sim.particles, sim.pairs
    n = int(pairs0.n[0])
    d = np.linalg.norm(p0.pos[pairs0.j[:n]] - p0.pos[pairs0.i[:n]], axis=1)
    return compare(sim, native_timer3(sim), bare_timer3(sim), d, steps, reps)


def main(argv=None):
    return end_state_main("python -m benchmarks.ceiling3d", __doc__, measure3, 9, argv, end_state=scene_end_state3,
                          default_steps=20)


if __name__ == "__main__":
    sys.exit(main())
