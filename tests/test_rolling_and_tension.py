"""Rolling on a floor, and the tensile link: break by energy, oscillation, Maxwell relaxation."""
import math

import numpy as np
import pytest

from helpers import MASS_IDS, MASS_MODELS, mass_of, run, scene
from native_model import Simulation

R = 1e-3
RHO = 2650.0


@pytest.mark.parametrize("mass,expected", [(MASS_MODELS[0], 5 / 7), (MASS_MODELS[1], 2 / 3)], ids=MASS_IDS)
def test_sliding_element_ends_rolling(mass, expected):
    """v_final = v0 / (1 + m r^2 / I): 5/7 for sphere inertia, 2/3 for disk inertia."""
    m, _ = mass_of(R, RHO, mass)
    kn = 1e4 * m / 1.11e-5           # same contact frequency for both mass models
    zeta = 0.5
    mats = {"soil": {"density": RHO, "kn": kn, "ks": kn / 4, "eta_n": 2 * zeta * math.sqrt(kn * m),
                     "eta_s": 2 * zeta * math.sqrt(kn / 4 * m / 3.5), "mu": 0.3},
            "wall": {"kn": kn, "ks": kn / 4, "eta_n": 2 * zeta * math.sqrt(kn * m),
                     "eta_s": 2 * zeta * math.sqrt(kn / 4 * m / 3.5), "mu": 0.3}}
    v0 = 0.2
    g = 9.81
    # element resting on the floor at its static overlap m g / kn
    y0 = R - m * g / kn
    t_slide = v0 / (0.3 * g) * (1 - expected)   # sliding phase of the rigid-body solution
    sc = scene([{"x": 0.0, "y": y0, "r": R, "material": "soil", "vx": v0}], mats,
               [{"from": [-0.1, 0.0], "to": [0.5, 0.0], "material": "wall"}], mass=mass,
               dt=2e-6, duration=3 * t_slide, every=t_slide / 10, gravity=(0.0, -g),
               checks={"initial_overlap_tolerance": 0.05})
    sim, res = run(sc)
    vx, _, om = sim.vsync[0]
    assert vx == pytest.approx(expected * v0, rel=1e-2)
    assert -om * R == pytest.approx(vx, rel=1e-2)        # rolling without slip


def link_scene(v, kt=800.0, cd=0.125, eta_t=math.inf, ft_max=None, duration=None, every=None,
               fixed_pull=False, relink=True, overlap=1e-9):
    soil = {"density": RHO, "kn": 1200.0, "ks": 300.0, "eta_n": 0.0, "eta_s": 0.0, "mu": 0.75,
            "kt": kt, "cd": cd, "eta_t": eta_t}
    if ft_max is not None:
        soil["ft_max"] = ft_max
    if fixed_pull:
        parts = [{"x": 0.0, "y": 0.0, "r": R, "material": "soil", "fixed": True},
                 {"x": 2 * R - overlap, "y": 0.0, "r": R, "material": "soil", "vx": v, "fixed": True}]
    else:
        parts = [{"x": -R + overlap / 2, "y": 0.0, "r": R, "material": "soil", "vx": -v / 2},
                 {"x": R - overlap / 2, "y": 0.0, "r": R, "material": "soil", "vx": v / 2}]
    return scene(parts, {"soil": soil}, dt=1e-6, duration=duration, every=every or 1e-6,
                 links={"relink": relink})


@pytest.mark.parametrize("excess", [1.05, 1.5, 3.0])
def test_link_breaks_when_kinetic_energy_exceeds_stored_energy(excess):
    kt, cd = 800.0, 0.125
    m, _ = mass_of(R, RHO, {"model": "sphere"})
    m_eff = m / 2
    stored = 0.5 * kt * (cd * 2 * R) ** 2
    v = math.sqrt(2 * excess * stored / m_eff)            # relative speed
    sim, res = run(link_scene(v, kt, cd, duration=3e-3, every=1e-5))
    assert res.timeseries["n_links_broken"][-1] == 1
    v_final = sim.vsync[1, 0] - sim.vsync[0, 0]
    assert v_final == pytest.approx(math.sqrt(v * v - 2 * stored / m_eff), rel=1e-2)
    # the energy the link held at the cut is booked as dissipated
    assert res.timeseries["dissipated_energy"][-1] == pytest.approx(stored, rel=2e-2)


@pytest.mark.parametrize("fraction", [0.3, 0.9])
def test_link_below_breaking_energy_oscillates_at_sqrt_kt_over_m(fraction):
    kt, cd = 800.0, 0.125
    m, _ = mass_of(R, RHO, {"model": "sphere"})
    m_eff = m / 2
    stored = 0.5 * kt * (cd * 2 * R) ** 2
    v = math.sqrt(2 * fraction * stored / m_eff)
    w = math.sqrt(kt / m_eff)
    sim, res = run(link_scene(v, kt, cd, duration=1.2 * math.pi / w, every=1e-6))
    ts = res.timeseries
    assert ts["n_links_broken"][-1] == 0
    sep = ts["elastic_energy"]
    # the tension excursion lasts half a period of the link: pi / sqrt(k_t / m_eff)
    stretched = np.count_nonzero((sep > 0) & (ts["n_contacts"] == 0)) * 1e-6
    assert stretched == pytest.approx(math.pi / w, rel=1e-2)
    # amplitude from the energy balance: max stored energy = initial kinetic energy
    assert sep.max() == pytest.approx(0.5 * m_eff * v * v, rel=1e-2)


@pytest.mark.parametrize("tau", [2e-5, 2e-4, 2e-3])
def test_maxwell_relaxation_under_constant_pull(tau):
    kt, v = 800.0, 0.01
    eta = kt * tau
    dt = 1e-6
    # overlapped by one step's travel: linked at step 0, separation starts at step 1
    sc = link_scene(v, kt, cd=10.0, eta_t=eta, duration=3 * tau, every=3 * tau / 30,
                    fixed_pull=True, overlap=v * dt)
    sim = Simulation(sc)
    n_done = 0
    for k in range(1, 31):
        n = max(1, int(round(tau / 10 / dt)))
        sim._advance(n)
        n_done += n
        # the stored force is that of the last force pass, at step n_done - 1
        t = (n_done - 2) * dt
        _, _, f = sim.links()
        assert f.size == 1
        assert f[0] == pytest.approx(eta * v * (1 - math.exp(-t / tau)), rel=1e-6, abs=1e-15)


def test_ultimate_tensile_force_cuts_the_link():
    kt, v, ft_max = 800.0, 0.01, 0.05
    sc = link_scene(v, kt, cd=10.0, ft_max=ft_max, duration=1e-2, every=1e-5, fixed_pull=True)
    sim, res = run(sc)
    ts = res.timeseries
    k = int(np.argmax(ts["n_links_broken"] > 0))
    assert ts["n_links_broken"][-1] == 1
    # a plain spring reaches ft_max at separation ft_max / kt
    assert ts["t"][k] == pytest.approx(ft_max / kt / v, abs=2e-5)


@pytest.mark.parametrize("relink", [True, False])
def test_relink_setting(relink):
    """Two elements linked, pulled apart past the cut, brought back into contact."""
    soil = {"density": RHO, "kn": 1200.0, "ks": 300.0, "eta_n": 0.5, "eta_s": 0.0, "mu": 0.75,
            "kt": 800.0, "cd": 0.05}
    parts = [{"x": 0.0, "y": 0.0, "r": R, "material": "soil", "fixed": True},
             {"x": 2 * R - 1e-9, "y": 0.0, "r": R, "material": "soil", "vx": 1.5}]
    sim = Simulation(scene(parts, {"soil": soil}, dt=1e-6, duration=1e-2, links={"relink": relink}))
    sim._advance(200)                                 # linked, then cut at 0.1 mm
    assert sim.acc[2] == 1 and sim.links()[0].size == 0
    assert sim.particles.pos[1, 0] > 2.1 * R
    sim.particles.vel[1, 0] = -0.1                    # come back
    touched, linked = False, False
    for _ in range(400):
        sim._advance(10)
        touched |= bool(sim.particles.pos[1, 0] < 2 * R)
        linked |= sim.links()[0].size > 0
    assert touched                                    # they met again
    assert linked == relink


@pytest.mark.parametrize("mass,inertia_ratio", [(MASS_MODELS[0], 0.4), (MASS_MODELS[1], 0.5)], ids=MASS_IDS)
def test_rolling_resistance_decelerates_a_rolling_element(mass, inertia_ratio):
    """Plastic rolling resistance, moment mu_r r m g: a = mu_r g / (1 + I / (m r^2))."""
    m, I = mass_of(R, RHO, mass)
    g, mu_r, v0 = 9.81, 0.05, 0.05
    kn = 1e4 * m / 1.11e-5
    cap = mu_r * R * m * g
    kr = cap / 1e-4                       # yields after 1e-4 rad of rolling
    eta = 2 * 0.5 * math.sqrt(kn * m)
    mats = {"soil": {"density": RHO, "kn": kn, "ks": kn / 4, "eta_n": eta, "eta_s": eta / 4, "mu": 0.75,
                     "kr": kr, "mu_r": mu_r},
            "wall": {"kn": kn, "ks": kn / 4, "eta_n": eta, "eta_s": eta / 4, "mu": 0.75,
                     "kr": kr, "mu_r": mu_r}}
    a = mu_r * g / (1 + inertia_ratio)
    t_half = 0.5 * v0 / a
    sc = scene([{"x": 0.0, "y": R - m * g / kn, "r": R, "material": "soil", "vx": v0, "omega": -v0 / R}],
               mats, [{"from": [-0.1, 0.0], "to": [0.5, 0.0], "material": "wall"}], mass=mass,
               dt=2e-6, duration=t_half, every=t_half / 10, gravity=(0.0, -g),
               checks={"initial_overlap_tolerance": 0.05})
    sim, res = run(sc)
    assert "rolling_resistance" in res.meta["laws"]
    assert any(b.kind == "rolling" for b in sim.bounds)
    vx, _, om = sim.vsync[0]
    assert vx == pytest.approx(0.5 * v0, rel=1e-2)
    assert -om * R == pytest.approx(vx, rel=1e-2)            # still rolling, not sliding
    # without the law the element keeps rolling at v0
    del mats["soil"]["kr"], mats["soil"]["mu_r"], mats["wall"]["kr"], mats["wall"]["mu_r"]
    sc2 = scene([{"x": 0.0, "y": R - m * g / kn, "r": R, "material": "soil", "vx": v0, "omega": -v0 / R}],
                mats, [{"from": [-0.1, 0.0], "to": [0.5, 0.0], "material": "wall"}], mass=mass,
                dt=2e-6, duration=t_half, every=t_half / 10, gravity=(0.0, -g),
                checks={"initial_overlap_tolerance": 0.05})
    sim2, res2 = run(sc2)
    assert "rolling_resistance" not in res2.meta["laws"]
    assert sim2.vsync[0, 0] == pytest.approx(v0, rel=1e-3)


@pytest.mark.parametrize("lam", [0.1, 0.3])
def test_local_damping_decays_an_oscillation_by_its_analytic_factor(lam):
    """Cundall's local damping (YADE's NewtonIntegrator damping) on a linear oscillator:
    each half cycle loses the same fraction, the amplitude falls by (1 - lam)/(1 + lam) per cycle."""
    k = 1200.0
    mats = {"soil": {"density": RHO, "kn": k, "ks": 0.0, "eta_n": 0.0, "eta_s": 0.0, "mu": 0.5,
                     "kt": k, "cd": 10.0}}
    m, _ = mass_of(R, RHO, {"model": "sphere"})
    w = math.sqrt(k / m)
    dt = 2 * math.pi / w / 2000
    sc = scene([{"x": 0.0, "y": 0.0, "r": R, "material": "soil", "fixed": True},
                {"x": 2 * R - 1e-9, "y": 0.0, "r": R, "material": "soil", "vx": 0.01}], mats,
               dt=dt, duration=1.0, integrator={"local_damping": lam})
    sim = Simulation(sc)
    xs = []
    for _ in range(3 * 2000):
        sim._advance(1, measure=False)
        xs.append(sim.particles.pos[1, 0] - 2 * R)
    xs = np.array(xs)
    peaks = [xs[k] for k in range(1, len(xs) - 1) if xs[k] > xs[k - 1] and xs[k] >= xs[k + 1] and xs[k] > 0]
    assert len(peaks) >= 2
    assert peaks[1] / peaks[0] == pytest.approx((1 - lam) / (1 + lam), rel=0.02)


@pytest.mark.parametrize("pull", [0.0, 0.25, 1.0])
def test_bond_shears_off_at_its_strength_less_friction_times_the_pull(pull):
    """A bond (fs_max > 0) sheared at vy while pulled apart at vx = pull * vy: its tangential
    spring k_s vy t carries on across D = r_i + r_j, the link pulls k_t vx t, and it breaks when
    k_s vy t > fs_max - mu k_t vx t, i.e. at t* = fs_max / (k_s vy + mu k_t vx).  (The sliding
    also opens the pair by u^2 / 4R, u = vy t: mu k_t u^2 / 4R is 0.3 % of fs_max here.)"""
    ks, kt, mu, fs_max, vy = 300.0, 800.0, 0.75, 0.002, 0.01
    vx = pull * vy
    soil = {"density": RHO, "kn": 1200.0, "ks": ks, "eta_n": 0.0, "eta_s": 0.0, "mu": mu,
            "kt": kt, "cd": 10.0, "fs_max": fs_max}
    parts = [{"x": 0.0, "y": 0.0, "r": R, "material": "soil", "fixed": True},
             {"x": 2 * R - 1e-12, "y": 0.0, "r": R, "material": "soil", "vx": vx, "vy": vy, "fixed": True}]
    t_star = fs_max / (ks * vy + mu * kt * vx)
    sc = scene(parts, {"soil": soil}, dt=1e-6, duration=1.5 * t_star, every=1e-6,
               links={"relink": False})
    assert "bond_shear" in sc.laws
    sim, res = run(sc)
    ts = res.timeseries
    k = int(np.argmax(ts["n_links_broken"] > 0))
    assert ts["n_links_broken"][-1] == 1
    assert ts["t"][k] == pytest.approx(t_star, rel=1e-2)
    assert sim.links()[0].size == 0


def test_a_link_without_fs_max_carries_no_shear():
    """The paper's link (no fs_max) pulls only: sheared apart it never breaks in shear."""
    soil = {"density": RHO, "kn": 1200.0, "ks": 300.0, "eta_n": 0.0, "eta_s": 0.0, "mu": 0.75,
            "kt": 800.0, "cd": 10.0}
    parts = [{"x": 0.0, "y": 0.0, "r": R, "material": "soil", "fixed": True},
             {"x": 2 * R - 1e-12, "y": 0.0, "r": R, "material": "soil", "vy": 0.01, "fixed": True}]
    sc = scene(parts, {"soil": soil}, dt=1e-6, duration=1e-2, every=1e-4, links={"relink": False})
    assert "bond_shear" not in sc.laws
    sim, res = run(sc)
    assert res.timeseries["n_links_broken"][-1] == 0
    assert sim.links()[0].size == 1


@pytest.mark.parametrize("arm", ["radius", "contact_point"])
def test_moment_arm_sets_the_rolling_speed(arm):
    """A sphere pressed into the floor by a tenth of its radius, sliding: it ends rolling at
    v0 q / (1 + q), q = m a^2 / I, with a the moment arm: r (the paper's eqs. 2, 8: 5/7) or the
    distance to the contact point r - overlap/2 (tangential.arm: contact_point: 0.693)."""
    m, inertia = mass_of(R, RHO, MASS_MODELS[0])
    g, v0, mu, zeta = 9.81, 0.2, 0.3, 0.5
    overlap = 0.1 * R
    kn = m * g / overlap
    wall = {"kn": kn, "ks": kn / 4, "eta_n": 2 * zeta * math.sqrt(kn * m),
            "eta_s": 2 * zeta * math.sqrt(kn / 4 * m / 3.5), "mu": mu}
    mats = {"soil": dict(wall, density=RHO), "wall": wall}
    a = R - 0.5 * overlap if arm == "contact_point" else R
    q = m * a * a / inertia
    expected = q / (1 + q)
    t_slide = v0 / (mu * g) * (1 - expected)
    sc = scene([{"x": 0.0, "y": R - overlap, "r": R, "material": "soil", "vx": v0}], mats,
               [{"from": [-0.1, 0.0], "to": [0.5, 0.0], "material": "wall"}], dt=2e-6,
               duration=3 * t_slide, every=t_slide / 10, gravity=(0.0, -g),
               checks={"initial_overlap_tolerance": 0.2}, tangential={"arm": arm})
    sim, res = run(sc)
    vx, _, om = sim.vsync[0]
    assert vx == pytest.approx(expected * v0, rel=3e-3)
    assert -om * a == pytest.approx(vx, rel=3e-3)        # rolling without slip at the contact point
