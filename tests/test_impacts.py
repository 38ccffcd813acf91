"""Chung & Ooi (2011) impact benchmarks, adapted to the 2D linear spring-dashpot model.

Tests 1-3, 8: normal impacts (contact duration, restitution against damping);
tests 4-7: oblique impacts on a wall and between elements (tangential
rebound, rebound angle, final spin) in the sliding and sticking regimes.
Each runs with sphere and disk mass.  Analytic answers of the linear model:

* with the no-tension joint the force ends when k d + c d' = 0, i.e. at
  omega_d t_c = pi - 2 asin(zeta); then e = exp(-zeta omega t_c); the elements
  still overlap then, and part after a further 2 zeta / omega (the time
  ``n_contacts`` counts: touching, not pushing);
* gross sliding: tangential impulse mu J_n;
* sticking with k_s / m_t = k_n / m_n (equal tangential and normal
  frequencies, no dashpots): the contact-point velocity reverses exactly.
"""
import math

import numpy as np
import pytest

from helpers import MASS_IDS, MASS_MODELS, contact_duration, mass_of, run, scene

R = 1e-3
RHO = 2650.0


def clipped_restitution(zeta):
    theta = math.pi - 2.0 * math.asin(zeta)
    return theta / math.sqrt(1.0 - zeta * zeta), math.exp(-zeta * theta / math.sqrt(1.0 - zeta * zeta))


def materials(kn, ks, eta_n=0.0, eta_s=0.0, mu=0.75):
    return {"soil": {"density": RHO, "kn": kn, "ks": ks, "eta_n": eta_n, "eta_s": eta_s, "mu": mu},
            "wall": {"kn": kn, "ks": ks, "eta_n": eta_n, "eta_s": eta_s, "mu": mu}}


def kappa(mass):
    return 2.5 if mass["model"] == "sphere" else 2.0


# ------------------------------------------------------------ tests 1, 2, 3
@pytest.mark.parametrize("mass", MASS_MODELS, ids=MASS_IDS)
@pytest.mark.parametrize("target", ["pair", "wall"])
@pytest.mark.parametrize("zeta", [0.0, 0.1, 0.3, 0.6, 0.9])
def test_normal_impact_duration_and_restitution(mass, target, zeta):
    kn, v = 1200.0, 0.05
    m, _ = mass_of(R, RHO, mass)
    m_eff = m / 2 if target == "pair" else m
    omega = math.sqrt(kn / m_eff)
    eta = 2 * zeta * math.sqrt(kn * m_eff)
    tc_over, e_exact = clipped_restitution(zeta)
    tc = tc_over / omega
    dt = tc / 2000
    gap = 0.5 * v * tc / 20
    if target == "pair":
        parts = [{"x": -R - gap, "y": 0.0, "r": R, "material": "soil", "vx": v},
                 {"x": R + gap, "y": 0.0, "r": R, "material": "soil", "vx": -v}]
        walls = []
    else:
        parts = [{"x": 0.0, "y": R + gap, "r": R, "material": "soil", "vy": -v}]
        walls = [{"from": [-0.01, 0.0], "to": [0.01, 0.0], "material": "wall"}]
    t_touch = tc + 2 * zeta / omega
    sc = scene(parts, materials(kn, kn / 4, eta_n=eta), walls, mass=mass, dt=dt,
               duration=1.2 * t_touch + 4 * gap / v, every=dt)
    sim, res = run(sc)
    assert contact_duration(res, dt) == pytest.approx(t_touch, rel=5e-3)   # test 1/2: duration
    if target == "pair":
        e = (sim.vsync[1, 0] - sim.vsync[0, 0]) / (2 * v)
        assert sim.vsync[0, 0] + sim.vsync[1, 0] == pytest.approx(0.0, abs=1e-12)   # momentum
    else:
        e = sim.vsync[0, 1] / v
    assert e == pytest.approx(e_exact, rel=5e-3, abs=1e-3)  # test 3: restitution vs damping


# ------------------------------------------------------------ test 8
@pytest.mark.parametrize("mass", MASS_MODELS, ids=MASS_IDS)
def test_normal_impact_of_different_sizes(mass):
    kn, v, r2 = 1200.0, 0.05, 2 * R
    m1, _ = mass_of(R, RHO, mass)
    m2, _ = mass_of(r2, RHO, mass)
    m_eff = m1 * m2 / (m1 + m2)
    tc = math.pi * math.sqrt(m_eff / kn)
    dt = tc / 2000
    parts = [{"x": -R - 1e-6, "y": 0.0, "r": R, "material": "soil", "vx": v},
             {"x": r2 + 1e-6, "y": 0.0, "r": r2, "material": "soil", "vx": 0.0}]
    sim, res = run(scene(parts, materials(kn, kn / 4), mass=mass, dt=dt, duration=1.3 * tc, every=dt))
    assert contact_duration(res, dt) == pytest.approx(tc, rel=5e-3)
    v1 = (m1 - m2) / (m1 + m2) * v
    v2 = 2 * m1 / (m1 + m2) * v
    assert sim.vsync[0, 0] == pytest.approx(v1, rel=2e-3)
    assert sim.vsync[1, 0] == pytest.approx(v2, rel=2e-3)


# ------------------------------------------------------------ tests 4, 5, 6: element on a wall
def wall_oblique(mass, vt, vn, omega0, ks, mu):
    kn = 1200.0
    m, _ = mass_of(R, RHO, mass)
    tc = math.pi * math.sqrt(m / kn)
    dt = tc / 2000
    gap = vn * tc / 40
    parts = [{"x": 0.0, "y": R + gap, "r": R, "material": "soil", "vx": vt, "vy": -vn, "omega": omega0}]
    walls = [{"from": [-0.05, 0.0], "to": [0.05, 0.0], "material": "wall"}]
    sim, _ = run(scene(parts, materials(kn, ks, mu=mu), walls, mass=mass, dt=dt,
                       duration=1.5 * tc + 2 * gap / vn, every=tc))
    return sim.vsync[0]


@pytest.mark.parametrize("mass", MASS_MODELS, ids=MASS_IDS)
@pytest.mark.parametrize("ratio,omega0", [(3.0, 0.0), (5.0, 0.0), (10.0, 0.0),   # test 4/5: incidence
                                          (3.0, 40.0), (4.0, -30.0)])          # test 6: initial spin
def test_oblique_wall_impact_sliding(mass, ratio, omega0):
    vn, mu = 0.05, 0.3
    vt = ratio * vn
    m, I = mass_of(R, RHO, mass)
    u0 = vt + R * omega0
    assert u0 > mu * 2 * vn * (1 + kappa(mass)) and 0.25 * u0 > mu * vn   # slides throughout
    vx, vy, om = wall_oblique(mass, vt, vn, omega0, 1200.0 / 4, mu)
    Jn = 2 * m * vn
    assert vy == pytest.approx(vn, rel=2e-3)
    assert vx == pytest.approx(vt - mu * Jn / m, rel=2e-3)
    assert om == pytest.approx(omega0 - R * mu * Jn / I, rel=2e-3, abs=1e-3 * abs(vt) / R)
    angle = math.degrees(math.atan2(vx, vy))
    assert angle == pytest.approx(math.degrees(math.atan2(vt - mu * Jn / m, vn)), abs=0.1)


@pytest.mark.parametrize("mass", MASS_MODELS, ids=MASS_IDS)
@pytest.mark.parametrize("ratio", [0.2, 0.5, 1.0])
def test_oblique_wall_impact_sticking(mass, ratio):
    vn = 0.05
    vt = ratio * vn
    m, I = mass_of(R, RHO, mass)
    k = kappa(mass)
    m_t = m / (1 + k)
    vx, vy, om = wall_oblique(mass, vt, vn, 0.0, 1200.0 / (1 + k), mu=1e6)
    assert vy == pytest.approx(vn, rel=2e-3)
    assert vx == pytest.approx(vt - 2 * vt * m_t / m, rel=5e-3)          # 3/7 vt sphere, 1/3 disk
    assert om == pytest.approx(-2 * vt * m_t * R / I, rel=5e-3)
    assert vx + R * om == pytest.approx(-vt, rel=5e-3)                    # contact point reversed


# ------------------------------------------------------------ test 7: two identical elements
def pair_oblique(mass, vn, vt, ks_over_kn, mu):
    m, _ = mass_of(R, RHO, mass)
    tc = 1e-6            # stiff: the normal turns by < 3e-4 rad while in contact
    kn = (math.pi / tc) ** 2 * m / 2
    ks = ks_over_kn * kn
    dt = tc / 2000
    gap = vn * tc / 40
    parts = [{"x": -R - gap, "y": 0.0, "r": R, "material": "soil", "vx": vn, "vy": vt},
             {"x": R + gap, "y": 0.0, "r": R, "material": "soil", "vx": -vn, "vy": -vt}]
    sim, _ = run(scene(parts, materials(kn, ks, mu=mu), mass=mass, dt=dt,
                       duration=1.5 * tc + 2 * gap / vn, every=tc))
    return sim.vsync


@pytest.mark.parametrize("mass", MASS_MODELS, ids=MASS_IDS)
@pytest.mark.parametrize("regime", ["sliding", "sticking"])
def test_oblique_impact_of_two_elements(mass, regime):
    vn = 0.05
    m, I = mass_of(R, RHO, mass)
    k = kappa(mass)
    if regime == "sliding":
        vt, mu, ks = 5 * vn, 0.2, 1 / 4
    else:
        vt, mu, ks = 0.5 * vn, 1e6, 1 / (1 + k)
    v = pair_oblique(mass, vn, vt, ks, mu)
    u0 = 2 * vt
    Jn = (m / 2) * 2 * (2 * vn)
    Jt = mu * Jn if regime == "sliding" else 2 * u0 * m / (2 * (1 + k))
    assert v[0, 0] == pytest.approx(-vn, rel=3e-3)
    assert v[0, 1] == pytest.approx(vt - Jt / m, rel=3e-3)
    assert v[1, 1] == pytest.approx(-vt + Jt / m, rel=3e-3)
    assert v[0, 2] == pytest.approx(-R * Jt / I, rel=3e-3)
    assert v[1, 2] == pytest.approx(-R * Jt / I, rel=3e-3)
    assert np.sum(v[:, 1]) == pytest.approx(0.0, abs=1e-12)                # momentum
