"""Stable time step: the predicted bound against the observed blow-up threshold."""
import math

import numpy as np
import pytest

from helpers import mass_of, scene
from benchmarks import probes
from native_model import Simulation, SceneError, UnstableRun
from native_model.stability import (amplification_maxwell, amplification_spring_dashpot,
                                    maxwell_bound, spectral_radius, spring_dashpot_bound)

R = 1e-3
RHO = 2650.0
M, I = mass_of(R, RHO, {"model": "sphere"})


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
    make, b = probes.wall_normal(zeta)
    sim = make(1e-9)
    assert sim.dt_bound == pytest.approx(b, rel=1e-12)
    assert "soil-wall normal contact" in sim.meta("ok", 0)["dt_limiting_contact"]
    assert probes.observed_threshold(make, b) == pytest.approx(1.0, abs=0.1)


@pytest.mark.parametrize("zeta_t", [0.0, 2.0])
def test_tangential_with_rotation_blow_up_threshold(zeta_t):
    """Tangential spring + rotation on a wall, no slip: m_t = m / (1 + m r^2 / I)."""
    make, b = probes.wall_tangential(zeta_t)
    lim = min(make(1e-9).bounds, key=lambda x: x.dt_bound)
    assert lim.kind == "tangential" and lim.m_eff == pytest.approx(M / 3.5, rel=1e-12)
    assert lim.dt_bound == pytest.approx(b, rel=1e-12)
    assert probes.observed_threshold(make, b) == pytest.approx(1.0, abs=0.1)


def test_free_pair_two_sided_spring_blow_up_threshold():
    """Two free elements held by a contact (k_n) and a link (k_t = k_n): m_eff = m / 2."""
    make, b = probes.pair_two_sided(0.0)
    assert make(1e-9).dt_bound == pytest.approx(b, rel=1e-12)
    assert probes.observed_threshold(make, b) == pytest.approx(1.0, abs=0.1)


def test_switching_contact_is_less_stable_than_either_side():
    """A known limit of one-contact bounds: with the dashpot (zeta = 1) on the compression
    side only, the pair switches between a damped and an undamped spring every half cycle and
    blows up at 0.8 of the damped side's bound (measured), not at 1.0.  dt: auto (0.3 of the
    bound) stays clear of it."""
    make, b = probes.pair_two_sided(1.0)
    observed = probes.observed_threshold(make, b)
    assert 0.7 < observed < 0.9
    from native_model.stability import AUTO_FRACTION
    assert observed > 2 * AUTO_FRACTION             # dt: auto keeps a factor of two of margin


@pytest.mark.parametrize("tau_over_h0", [math.inf, 1.0, 0.01])
def test_maxwell_link_blow_up_threshold(tau_over_h0):
    """An element hanging from a fixed one by a Maxwell link, under gravity: the predicted bound is
    the spectral-radius limit, and the blow-up does not come before it."""
    kt = 12000.0
    h0 = 2 * math.sqrt(M / kt)
    eta = kt * tau_over_h0 * h0
    make, b = probes.maxwell_hanging(tau_over_h0, kt)
    assert b == pytest.approx(maxwell_bound(kt, eta, M), rel=1e-12)
    if math.isinf(eta):
        assert b == pytest.approx(h0, rel=1e-12)
    elif tau_over_h0 < 0.1:
        assert b == pytest.approx(2 * M / eta, rel=0.05)          # dashpot-dominated
    # the bisection found the spectral-radius limit
    assert spectral_radius(amplification_maxwell(kt, eta, M, 0.999 * b)) <= 1 + 1e-9
    assert spectral_radius(amplification_maxwell(kt, eta, M, 1.001 * b)) > 1
    lim = [x for x in make(1e-9).bounds if x.contact == "soil-soil(fixed)" and x.kind == "tension"][0]
    assert lim.dt_bound == pytest.approx(b, rel=1e-9)
    # a link only pulls: once the growing oscillation swings a damped link's force to zero it goes
    # slack, which clips the growth, so the blow-up comes later than the linear bound (measured 1.14
    # of it at tau = h0, 1.39 at tau = 0.01 h0; 1.0 for the plain spring); the bound stays on the safe side
    observed = probes.observed_threshold(make, b)
    assert 0.9 <= observed <= (1.1 if math.isinf(eta) else 1.5)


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


def _packed_hex(thickness, damping, dt, squeeze=0.97, steps=4000):
    """A hex block of 14 x 12 elements of r = 1 mm with Table 3's soil contacts (dashpots scaled by
    ``damping``), squeezed by 3 % inside a rim of fixed elements (every element held by six contacts,
    at rest in equilibrium), no gravity, stirred by 1e-5 m/s of noise."""
    from native_model.builders import hex_block
    from native_model.scene import scene_from_dict
    x, y, _ = hex_block((0.0, 0.0), (0.028, 1.0), R, 12)
    rim = (x < x.min() + 1.5 * R) | (x > x.max() - 1.5 * R) | (y < y.min() + 0.5 * R) | (y > y.max() - 0.5 * R)
    rng = np.random.default_rng(1)
    parts = [{"x": float(a * squeeze), "y": float(b * squeeze), "r": R, "material": "soil",
              **({"fixed": True} if e else {"vx": float(rng.normal(0, 1e-5)), "vy": float(rng.normal(0, 1e-5))})}
             for a, b, e in zip(x, y, rim)]
    soil = {"density": RHO, "kn": 1200.0, "ks": 300.0, "eta_n": 1.3 * damping, "eta_s": 0.65 * damping, "mu": 0.75}
    d = {"name": "hex", "mass": {"model": "disk", "thickness": thickness}, "gravity": [0.0, 0.0],
         "time": {"dt": dt, "duration": steps * dt}, "output": {"every": steps * dt},
         "materials": {"soil": soil}, "particles": parts, "checks": {"initial_overlap_tolerance": 0.2}}
    return Simulation(scene_from_dict(d, "<packed hex>"), allow_unstable_dt=True)


def _grows(thickness, damping, dt):
    sim = _packed_hex(thickness, damping, dt)
    ok = sim.step_rows(4000)
    v = float(np.abs(sim.particles.vel).max())
    return not (ok and math.isfinite(v) and v < 1e-3)       # the noise grew a hundredfold: unstable


@pytest.mark.parametrize("thickness", [0.042, 1.0])
@pytest.mark.parametrize("damping", [1.0, 0.0])
def test_packed_hex_lattice_blows_up_just_above_the_lattice_bound(thickness, damping):
    """The assembly bound (stability.lattice_bound: the hex lattice's plane waves) against the
    observed blow-up of a packed block, for Table 3's element mass and the 1 m disk, with Table 3's
    dashpots (critical at 42 mm) and without: never below the bound, within 25 % of it (measured
    1.01-1.03).  The one-contact bound is 3-5 x too optimistic here."""
    from native_model.stability import lattice_bound
    m = math.pi * R * R * thickness * RHO
    b = lattice_bound(1200.0, 300.0, 1.3 * damping, 0.65 * damping, m, m / 2)
    assert not _grows(thickness, damping, 0.98 * b)
    assert _grows(thickness, damping, 1.25 * b)
    lo, hi = 0.98, 1.25
    for _ in range(5):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if not _grows(thickness, damping, mid * b) else (lo, mid)
    print(f"disk {thickness} m, dashpots x {damping}: lattice bound {b:.3g} s, blow-up at {lo:.3f}-{hi:.3f} of it, "
          f"one-contact bound {spring_dashpot_bound(1200.0, 1.3 * damping, m / 2) / b:.2f} of it")


def test_a_block_scene_is_bounded_by_its_lattice():
    """A paper scene (a block) gets lattice bounds: its limiting bound is the packed lattice's, dt: auto
    takes half of it, and a dt between the lattice and the one-contact bound is refused."""
    import yaml
    from pathlib import Path
    from native_model.scene import scene_from_dict
    d = yaml.safe_load((Path(__file__).resolve().parents[1] / "scenes" / "paper" / "fig12_simple_soil.yaml").read_text())
    sim = Simulation(scene_from_dict(d, "<paper>"))
    lat = [b for b in sim.bounds if b.kind == "lattice"]
    one = min(b.dt_bound for b in sim.bounds if b.kind != "lattice")
    assert lat and sim.dt_bound == min(b.dt_bound for b in lat) < 0.5 * one
    d["time"]["dt"] = "auto"
    assert Simulation(scene_from_dict(d, "<auto>")).dt == pytest.approx(0.5 * sim.dt_bound, rel=1e-12)
    d["time"]["dt"] = 0.5 * (sim.dt_bound + one)
    with pytest.raises(SceneError, match="packed hex lattice"):
        Simulation(scene_from_dict(d, "<too large>"))
