"""Stability probes: one persistent contact of each type, to compare the predicted stable
time step with the observed blow-up threshold (tests/test_stability.py, the pipeline's map).

Each probe is ``make(dt) -> Simulation`` for an element of r = 1 mm, sphere mass, held in a
persistent contact (by gravity, or by a link), plus its predicted bound.
"""
import math

from native_model import Simulation, UnstableRun, scene_from_dict
from native_model.stability import maxwell_bound, spring_dashpot_bound
from native_model.state import BONDED

R, RHO, G = 1e-3, 2650.0, 9.81
M = 4.0 / 3.0 * math.pi * R ** 3 * RHO


def _scene(particles, materials, walls, dt, gravity, steps=3000):
    d = {"name": "probe", "mass": {"model": "sphere"}, "gravity": list(gravity),
         "time": {"dt": dt, "duration": steps * dt}, "output": {"every": 50 * dt},
         "materials": materials, "particles": particles, "walls": walls,
         "checks": {"initial_overlap_tolerance": 0.1}}
    return scene_from_dict(d, "<probe>")


FLOOR = [{"from": [-0.01, 0.0], "to": [0.01, 0.0], "material": "wall"}]


def wall_normal(zeta, kn=12000.0):
    """An element resting on a wall: the element-wall normal spring + dashpot."""
    c = 2 * zeta * math.sqrt(kn * M)
    mats = {"soil": {"density": RHO, "kn": 1200.0, "ks": 0.0, "eta_n": 0.0, "eta_s": 0.0, "mu": 0.5},
            "wall": {"kn": kn, "ks": 0.0, "eta_n": c, "eta_s": 0.0, "mu": 0.5}}
    y0 = R - M * G / kn

    def make(dt):
        return Simulation(_scene([{"x": 0.0, "y": y0, "r": R, "material": "soil", "vy": -1e-5}], mats, FLOOR,
                                 dt, (0, -G)), allow_unstable_dt=True)
    return make, spring_dashpot_bound(kn, c, M)


def wall_tangential(zeta, kn=12000.0):
    """The same element with a stiff tangential spring and no slip: m_t = m / (1 + m r^2 / I)."""
    ks, m_t = kn, M / 3.5
    c = 2 * zeta * math.sqrt(ks * m_t)
    mats = {"soil": {"density": RHO, "kn": 1200.0, "ks": 0.0, "eta_n": 0.0, "eta_s": 0.0, "mu": 1e9},
            "wall": {"kn": kn, "ks": ks, "eta_n": 0.0, "eta_s": c, "mu": 1e9}}
    y0 = R - M * G / kn

    def make(dt):
        return Simulation(_scene([{"x": 0.0, "y": y0, "r": R, "material": "soil", "vx": 1e-5}], mats, FLOOR,
                                 dt, (0, -G)), allow_unstable_dt=True)
    return make, spring_dashpot_bound(ks, c, m_t)


def pair_two_sided(zeta, k=1200.0):
    """Two free elements held by a contact and a link of the same stiffness: m_eff = m / 2."""
    c = 2 * zeta * math.sqrt(k * M / 2)
    mats = {"soil": {"density": RHO, "kn": k, "ks": 0.0, "eta_n": c, "eta_s": 0.0, "mu": 0.5, "kt": k, "cd": 10.0}}

    def make(dt):
        return Simulation(_scene([{"x": -R + 2e-7, "y": 0.0, "r": R, "material": "soil", "vx": 1e-3},
                                  {"x": R - 2e-7, "y": 0.0, "r": R, "material": "soil", "vx": -1e-3}],
                                 mats, [], dt, (0, 0)), allow_unstable_dt=True)
    # the bound of the damped compression side (the link side is undamped and less strict)
    return make, spring_dashpot_bound(k, c, M / 2)


def maxwell_parts(tau_over_h0, kt):
    """The hanging link's (eta_t, materials, separation at m g): tau = eta_t / k_t in units of
    h0 = 2 sqrt(m / k_t) (benchmarks/probes3d.py hangs a sphere from the same)."""
    h0 = 2 * math.sqrt(M / kt)
    eta = kt * tau_over_h0 * h0
    mats = {"soil": {"density": RHO, "kn": 1200.0, "ks": 0.0, "eta_n": 0.0, "eta_s": 0.0, "mu": 0.5,
                     "kt": kt, "cd": 100.0, "eta_t": eta}}
    return eta, mats, 2 * M * G / kt


def maxwell_hanging(tau_over_h0, kt=12000.0):
    """An element hanging from a fixed one by a Maxwell link already stretched to m g."""
    eta, mats, sep = maxwell_parts(tau_over_h0, kt)

    def make(dt):
        sim = Simulation(_scene([{"x": 0.0, "y": 0.0, "r": R, "material": "soil", "fixed": True},
                                 {"x": 0.0, "y": -2 * R - sep, "r": R, "material": "soil", "vy": 1e-5}],
                                mats, [], dt, (0, -G)), allow_unstable_dt=True)
        sim.pairs.flags[0] = BONDED
        sim.pairs.ft[0] = M * G
        sim.pairs.sep[0] = sep
        return sim
    return make, maxwell_bound(kt, eta, M)


PROBES = {"wall normal": wall_normal, "wall tangential + rotation": wall_tangential,
          "pair, contact + link": pair_two_sided, "Maxwell link": maxwell_hanging}


def runs_stably(make, dt):
    try:
        make(dt).run()
        return True
    except UnstableRun:
        return False


def observed_threshold(make, bound, lo=0.5, hi=2.0, iters=8):
    """Bisect the dt (in units of the bound) at which the run starts to blow up."""
    return threshold(lambda dt: runs_stably(make, dt), bound, lo, hi, iters)


def threshold(stable, bound, lo=0.5, hi=2.0, iters=8):
    """Bisect the dt (in units of the bound) at which ``stable(dt)`` turns False."""
    if not stable(lo * bound) or stable(hi * bound):
        raise AssertionError(f"no blow-up threshold between {lo} and {hi} of the bound")
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        if stable(mid * bound):
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)
