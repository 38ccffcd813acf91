"""Stability probes of the 3D engine: the 2D probes' contacts (benchmarks/probes.py) for spheres,
and the assembly the one-contact bounds miss, a packed FCC block.  For the 3D stability map (the
pipeline's ``stability_map_3d``) and tests/test_3d.py.

Each probe ``p(q)`` returns ``(stable, bound)``: ``stable(dt)`` runs the probe at dt and says
whether it stayed bounded, ``bound`` is the engine's predicted stable step for it.  The element is
a sphere of r = 1 mm and 2650 kg/m^3 (solid sphere inertia), z up.
"""
import math

import numpy as np

from native_model import Simulation3D, UnstableRun, scene_from_dict
from native_model.stability import fcc_lattice_bound, maxwell_bound, spring_dashpot_bound
from native_model.state import BONDED

from .probes import maxwell_parts

R, RHO, G = 1e-3, 2650.0, 9.81
M = 4.0 / 3.0 * math.pi * R ** 3 * RHO
FLOOR = {"kind": "plane", "point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0], "material": "wall"}


def _scene3(particles, materials, walls, dt, gravity, steps=3000, tolerance=0.1):
    d = {"name": "probe3d", "dimensions": 3, "gravity": list(gravity),
         "time": {"dt": dt, "duration": steps * dt}, "output": {"every": 50 * dt},
         "materials": materials, "particles": particles, "walls": walls,
         "checks": {"initial_overlap_tolerance": tolerance}}
    return scene_from_dict(d, "<probe3d>")


def _runs(sim):
    """Ran stably: no UnstableRun, and no element faster than 1 m/s (the probes move at 1e-5 to
    1e-3 m/s).  The speed check is needed: past its bound a sphere stuck on a plane oscillates from
    step to step until the slider caps the spring, then stays there, bounded at some 1e5 m/s, with
    the energy budget level (its kinetic energy, m v_{n-1/2} . v_{n+1/2} / 2, negative): the engine
    ran it to the end as "ok"."""
    try:
        sim.run()
    except UnstableRun:
        return False
    v = np.abs(sim.particles.vel)
    return bool(np.isfinite(v).all() and v.max() < 1.0)


def resting_sphere(kn, ks, eta_n, eta_s, mu, v0, dt):
    """A sphere resting on the floor plane (overlap m g / k_n), nudged by v0 (a dict of velocity
    components): the element-wall contact has kn, ks, eta_n, eta_s, mu."""
    mats = {"soil": {"density": RHO, "kn": 1200.0, "ks": 0.0, "eta_n": 0.0, "eta_s": 0.0, "mu": mu},
            "wall": {"kn": kn, "ks": ks, "eta_n": eta_n, "eta_s": eta_s, "mu": mu}}
    return Simulation3D(_scene3([{"x": 0.0, "y": 0.0, "z": R - M * G / kn, "r": R, "material": "soil", **v0}],
                                mats, [FLOOR], dt, (0, 0, -G)), allow_unstable_dt=True)


def _resting(kn, ks, eta_n, eta_s, mu, v0):
    return lambda dt: _runs(resting_sphere(kn, ks, eta_n, eta_s, mu, v0, dt))


def wall_normal(zeta, kn=12000.0):
    """A sphere resting on a plane: the element-wall normal spring + dashpot."""
    c = 2 * zeta * math.sqrt(kn * M)
    return _resting(kn, 0.0, c, 0.0, 0.5, {"vz": -1e-5}), spring_dashpot_bound(kn, c, M)


TANGENTIAL_NUDGE = {"vx": 1e-5, "vy": 0.7e-5}


def wall_tangential(zeta, kn=12000.0):
    """The same sphere with a stiff tangential spring and no slip, nudged along x and y:
    m_t = m / (1 + m r^2 / I) = m / 3.5."""
    ks, m_t = kn, M / 3.5
    c = 2 * zeta * math.sqrt(ks * m_t)
    return _resting(kn, ks, 0.0, c, 1e9, TANGENTIAL_NUDGE), spring_dashpot_bound(ks, c, m_t)


def pair_two_sided(zeta, k=1200.0):
    """Two free spheres held by a contact and a link of the same stiffness along a skew axis:
    m_eff = m / 2."""
    c = 2 * zeta * math.sqrt(k * M / 2)
    mats = {"soil": {"density": RHO, "kn": k, "ks": 0.0, "eta_n": c, "eta_s": 0.0, "mu": 0.5, "kt": k, "cd": 10.0}}
    e = np.array([1.0, 0.6, 0.3]) / math.sqrt(1.45)
    a, b = (-(R - 2e-7) * e).tolist(), ((R - 2e-7) * e).tolist()
    v = (1e-3 * e).tolist()

    def stable(dt):
        return _runs(Simulation3D(_scene3(
            [{"x": a[0], "y": a[1], "z": a[2], "r": R, "material": "soil", "vx": v[0], "vy": v[1], "vz": v[2]},
             {"x": b[0], "y": b[1], "z": b[2], "r": R, "material": "soil", "vx": -v[0], "vy": -v[1], "vz": -v[2]}],
            mats, [], dt, (0, 0, 0)), allow_unstable_dt=True))
    # the bound of the damped compression side (the link side is undamped and less strict)
    return stable, spring_dashpot_bound(k, c, M / 2)


def maxwell_hanging(tau_over_h0, kt=12000.0):
    """A sphere hanging from a fixed one by a Maxwell link already stretched to m g."""
    eta, mats, sep = maxwell_parts(tau_over_h0, kt)

    def stable(dt):
        sim = Simulation3D(_scene3([{"x": 0.0, "y": 0.0, "z": 0.0, "r": R, "material": "soil", "fixed": True},
                                    {"x": 0.0, "y": 0.0, "z": -2 * R - sep, "r": R, "material": "soil",
                                     "vz": 1e-5}], mats, [], dt, (0, 0, -G)), allow_unstable_dt=True)
        sim.pairs.flags[0] = BONDED
        sim.pairs.ft[0] = M * G
        sim.pairs.sep[0] = sep
        return _runs(sim)
    return stable, maxwell_bound(kt, eta, M)


def packed_fcc(damping, dt, squeeze=0.97, steps=3000, size=0.016):
    """An FCC block of r = 1 mm spheres (k_n 1200, k_s 300 N/m, dashpots 0.02 and 0.01 N s/m x
    ``damping``) squeezed by 3 % inside a rim of fixed spheres (every free sphere held by twelve
    contacts, at rest), no gravity, stirred by 1e-5 m/s of noise.  Returns (sim, free spheres)."""
    from native_model.builders import fcc_block
    x, y, z, _ = fcc_block((0.0, 0.0, 0.0), (size, size, size), R)
    lo, hi = np.array([x.min(), y.min(), z.min()]), np.array([x.max(), y.max(), z.max()])
    p = np.c_[x, y, z]
    rim = ((p < lo + 1.5 * R) | (p > hi - 1.5 * R)).any(axis=1)
    rng = np.random.default_rng(1)
    parts = [{"x": float(a * squeeze), "y": float(b * squeeze), "z": float(c * squeeze), "r": R, "material": "soil",
              **({"fixed": True} if e else dict(zip(("vx", "vy", "vz"), map(float, rng.normal(0, 1e-5, 3)))))}
             for a, b, c, e in zip(x, y, z, rim)]
    m = {"kn": 1200.0, "ks": 300.0, "eta_n": 0.02 * damping, "eta_s": 0.01 * damping, "mu": 0.75}
    d = {"name": "fcc", "dimensions": 3, "time": {"dt": dt, "duration": steps * dt}, "output": {"every": steps * dt},
         "materials": {"soil": {"density": RHO, **m}, "wall": dict(m)}, "particles": parts,
         "checks": {"initial_overlap_tolerance": 0.2}}
    return Simulation3D(scene_from_dict(d, "<packed fcc>"), allow_unstable_dt=True), int((~rim).sum())


def fcc_grows(damping, dt, steps=3000):
    """True when the packed block's noise grew a hundredfold (or went non-finite) in ``steps``."""
    sim, _ = packed_fcc(damping, dt, steps=steps)
    ok = sim.advance(steps)
    v = float(np.abs(sim.particles.vel).max())
    return not (ok and math.isfinite(v) and v < 1e-3)


def _fcc_damping(zeta):
    """packed_fcc's dashpot factor whose soil contact's normal dashpot has damping ratio zeta."""
    return zeta * 2 * math.sqrt(1200.0 * M) / 0.02


def fcc_block(zeta):
    """The packed FCC block against the FCC lattice's bound (stability.fcc_lattice_bound), its
    dashpots set by the damping ratio zeta of one soil contact's normal dashpot."""
    damping = _fcc_damping(zeta)
    return (lambda dt: not fcc_grows(damping, dt),
            fcc_lattice_bound(1200.0, 300.0, 0.02 * damping, 0.01 * damping, M, 0.4 * M))


def fcc_one_contact_bound(zeta):
    """The one-contact bound of the block's soil contact (what the block beats)."""
    return spring_dashpot_bound(1200.0, 0.02 * _fcc_damping(zeta), M)


PROBES = {"wall normal": wall_normal, "wall tangential + rotation": wall_tangential,
          "pair, contact + link": pair_two_sided, "Maxwell link": maxwell_hanging, "FCC block": fcc_block}
