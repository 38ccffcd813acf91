"""Stable time step: the predicted bound against the observed blow-up threshold."""
import math

import numpy as np
import pytest

from helpers import mass_of, scene
from native_model import Simulation, SceneError, UnstableRun
from native_model.state import BONDED
from native_model.stability import (amplification_maxwell, amplification_spring_dashpot,
                                    maxwell_bound, spectral_radius, spring_dashpot_bound)

R = 1e-3
RHO = 2650.0
M, I = mass_of(R, RHO, {"model": "sphere"})


def runs_stably(make, dt, prepare=None):
    sim = Simulation(make(dt), allow_unstable_dt=True)
    if prepare is not None:
        prepare(sim)
    try:
        sim.run()
        return True
    except UnstableRun:
        return False


def observed_threshold(make, bound, lo=0.5, hi=2.0, iters=8, prepare=None):
    """Bisect the dt at which the run starts to blow up, in units of the bound."""
    assert runs_stably(make, lo * bound, prepare) and not runs_stably(make, hi * bound, prepare)
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        if runs_stably(make, mid * bound, prepare):
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _run_len(dt, n=3000):
    return {"dt": dt, "duration": n * dt, "every": 50 * dt}


@pytest.mark.parametrize("zeta", [0.0, 0.3, 1.0, 5.0, 30.0])
def test_closed_form_bound_is_the_spectral_radius_limit(zeta):
    k, m = 1200.0, M
    c = 2 * zeta * math.sqrt(k * m)
    b = spring_dashpot_bound(k, c, m)
    assert spectral_radius(amplification_spring_dashpot(k, c, m, 0.999 * b)) <= 1 + 1e-9
    assert spectral_radius(amplification_spring_dashpot(k, c, m, 1.001 * b)) > 1
    if zeta > 5:
        assert b == pytest.approx(2 * m / c, rel=0.01)        # the dashpot bound


@pytest.mark.parametrize("zeta", [0.0, 0.3, 3.0, 30.0])
def test_element_wall_normal_blow_up_threshold(zeta):
    kn = 12000.0
    c = 2 * zeta * math.sqrt(kn * M)
    mats = {"soil": {"density": RHO, "kn": 1200.0, "ks": 0.0, "eta_n": 0.0, "eta_s": 0.0, "mu": 0.5},
            "wall": {"kn": kn, "ks": 0.0, "eta_n": c, "eta_s": 0.0, "mu": 0.5}}
    y0 = R - M * 9.81 / kn

    def make(dt):
        n = 3000
        return scene([{"x": 0.0, "y": y0, "r": R, "material": "soil", "vy": -1e-5}], mats,
                     [{"from": [-0.01, 0.0], "to": [0.01, 0.0], "material": "wall"}],
                     dt=dt, duration=n * dt, every=50 * dt, gravity=(0, -9.81),
                     checks={"initial_overlap_tolerance": 0.1})
    sim = Simulation(make(1e-9))
    b = sim.dt_bound
    assert b == pytest.approx(spring_dashpot_bound(kn, c, M), rel=1e-12)
    assert "wall normal" in sim.meta("ok", 0)["dt_limiting_contact"].replace("-wall", " wall").replace("wall wall", "wall")
    assert observed_threshold(make, b) == pytest.approx(1.0, abs=0.1)


@pytest.mark.parametrize("zeta_t", [0.0, 2.0])
def test_tangential_with_rotation_blow_up_threshold(zeta_t):
    """Tangential spring + rotation on a wall, no slip: m_t = m / (1 + m r^2 / I)."""
    kn = 12000.0
    ks = kn
    m_t = M / 3.5
    c = 2 * zeta_t * math.sqrt(ks * m_t)
    mats = {"soil": {"density": RHO, "kn": 1200.0, "ks": 0.0, "eta_n": 0.0, "eta_s": 0.0, "mu": 1e9},
            "wall": {"kn": kn, "ks": ks, "eta_n": 0.0, "eta_s": c, "mu": 1e9}}
    y0 = R - M * 9.81 / kn

    def make(dt):
        return scene([{"x": 0.0, "y": y0, "r": R, "material": "soil", "vx": 1e-5}], mats,
                     [{"from": [-0.01, 0.0], "to": [0.01, 0.0], "material": "wall"}],
                     dt=dt, duration=3000 * dt, every=50 * dt, gravity=(0, -9.81),
                     checks={"initial_overlap_tolerance": 0.1})
    sim = Simulation(make(1e-9))
    lim = min(sim.bounds, key=lambda b: b.dt_bound)
    assert lim.kind == "tangential" and lim.m_eff == pytest.approx(m_t, rel=1e-12)
    assert observed_threshold(make, lim.dt_bound) == pytest.approx(1.0, abs=0.1)


def test_free_pair_two_sided_spring_blow_up_threshold():
    """Two free elements held by a contact (k_n) and a link (k_t = k_n): m_eff = m / 2."""
    k = 1200.0
    mats = {"soil": {"density": RHO, "kn": k, "ks": 0.0, "eta_n": 0.0, "eta_s": 0.0, "mu": 0.5,
                     "kt": k, "cd": 10.0}}

    def make(dt):
        return scene([{"x": -R + 2e-7, "y": 0.0, "r": R, "material": "soil", "vx": 1e-3},
                      {"x": R - 2e-7, "y": 0.0, "r": R, "material": "soil", "vx": -1e-3}], mats,
                     dt=dt, duration=3000 * dt, every=50 * dt)
    b = spring_dashpot_bound(k, 0.0, M / 2)
    assert Simulation(make(1e-9)).dt_bound == pytest.approx(b, rel=1e-12)
    assert observed_threshold(make, b) == pytest.approx(1.0, abs=0.1)


@pytest.mark.parametrize("tau_over_h0", [math.inf, 1.0, 0.01])
def test_maxwell_link_blow_up_threshold(tau_over_h0):
    """An element hanging from a fixed one by a Maxwell link, under gravity.

    The link is set up already stretched to its static force m g (a link forms
    only on contact; started from contact, the element would bounce on the
    contact once per cycle, a non-linear kink that is not the link's bound)."""
    kt = 12000.0
    h0 = 2 * math.sqrt(M / kt)
    eta = kt * tau_over_h0 * h0
    b = maxwell_bound(kt, eta, M)
    if math.isinf(eta):
        assert b == pytest.approx(h0, rel=1e-12)
    elif tau_over_h0 < 0.1:
        assert b == pytest.approx(2 * M / eta, rel=0.05)          # dashpot-dominated
    # the bisection found the spectral-radius limit
    assert spectral_radius(amplification_maxwell(kt, eta, M, 0.999 * b)) <= 1 + 1e-9
    assert spectral_radius(amplification_maxwell(kt, eta, M, 1.001 * b)) > 1
    mats = {"soil": {"density": RHO, "kn": 1200.0, "ks": 0.0, "eta_n": 0.0, "eta_s": 0.0, "mu": 0.5,
                     "kt": kt, "cd": 100.0, "eta_t": eta}}

    sep = 2 * M * 9.81 / kt

    def make(dt):
        return scene([{"x": 0.0, "y": 0.0, "r": R, "material": "soil", "fixed": True},
                      {"x": 0.0, "y": -2 * R - sep, "r": R, "material": "soil", "vy": 1e-5}], mats,
                     dt=dt, duration=3000 * dt, every=50 * dt, gravity=(0, -9.81))

    def prepare(sim):
        assert sim.pairs.n[0] == 1
        sim.pairs.flags[0] = BONDED
        sim.pairs.ft[0] = M * 9.81
        sim.pairs.sep[0] = sep

    sim = Simulation(make(1e-9))
    lim = [x for x in sim.bounds if x.contact == "soil-soil(fixed)" and x.kind == "tension"][0]
    assert lim.dt_bound == pytest.approx(b, rel=1e-9)
    assert observed_threshold(make, b, prepare=prepare) == pytest.approx(1.0, abs=0.1)


# ------------------------------------------------------------ the paper's Table 3
TABLE3 = {"soil": {"density": 2650, "kn": 1200, "ks": 300, "eta_n": 1.30, "eta_s": 0.65, "mu": 0.75,
                   "kt": 800, "cd": 0.125},
          "root": {"density": 2650, "kn": 1300, "ks": 350, "eta_n": 1.35, "eta_s": 0.70, "mu": 0.75,
                   "kt": 12500, "cd": 0.125},
          "wall": {"kn": 12000, "ks": 3000, "eta_n": 4.10, "eta_s": 2.05, "mu": 0.75}}


def table3_scene(mass, dt):
    parts = [{"x": 0.0, "y": 1.0e-3, "r": 1.0e-3, "material": "soil"},
             {"x": 2.0e-3, "y": 1.0e-3, "r": 1.0e-3, "material": "root"}]
    walls = [{"from": [-0.01, 0.0], "to": [0.01, 0.0], "material": "wall"}]
    return scene(parts, TABLE3, walls, mass=mass, dt=dt, duration=1e-2, gravity=(0, -9.81))


def test_table3_with_sphere_mass_at_1e5_is_refused():
    with pytest.raises(SceneError) as err:
        Simulation(table3_scene({"model": "sphere"}, 1e-5))
    msg = str(err.value)
    assert "\n" not in msg
    assert "time.dt" in msg and "exceeds the stable limit" in msg
    assert "soil-wall tangential" in msg and "overdamped" in msg
    assert "dt: auto" in msg and "disk mass model" in msg
    # and the run that was refused would have blown up
    with pytest.raises(UnstableRun):
        Simulation(table3_scene({"model": "sphere"}, 1e-5), allow_unstable_dt=True).run()


def test_table3_with_disk_mass_per_metre_runs_at_1e5():
    sim = Simulation(table3_scene({"model": "disk", "thickness": 1.0}, 1e-5))
    assert sim.dt / sim.dt_bound < 0.05
    res = sim.run()
    assert res.status == "ok"
    # element-element dashpots are near 0.29 of critical with this mass (NOTES.md),
    # the wall's 0.21 (its m_eff is the whole element's mass)
    zetas = {b.contact: b.zeta for b in sim.bounds if b.kind == "normal"}
    assert zetas["soil-soil"] == pytest.approx(0.29, abs=0.01)
    assert zetas["soil-root"] == pytest.approx(0.29, abs=0.01)
    assert zetas["soil-wall"] == pytest.approx(0.205, abs=0.01)


def test_dt_auto_takes_a_fraction_of_the_bound():
    sim = Simulation(table3_scene({"model": "sphere"}, "auto"))
    assert sim.dt == pytest.approx(0.3 * sim.dt_bound)
    res = sim.run()
    assert res.meta["dt_auto"] is True and res.meta["dt"] == sim.dt
