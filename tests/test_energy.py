"""Energy bookkeeping: conservation without dissipation, a closing budget with it."""
import math

import numpy as np
import pytest

from native_model import Simulation, scene_from_dict

R = 1e-3


def box_scene(seed, eta, mu, gravity, n_side=6, moving=False, steps=20000, dt=2e-6, mass=None, fs_max=None):
    rng = np.random.default_rng(seed)
    parts = []
    for a in range(n_side):
        for b in range(n_side):
            parts.append({"x": (a + 0.5) * 2.6 * R, "y": (b + 0.5) * 2.6 * R,
                          "r": R * rng.uniform(0.85, 1.15), "material": "soil" if (a + b) % 3 else "root",
                          "vx": float(rng.normal(0, 0.2)), "vy": float(rng.normal(0, 0.2)),
                          "omega": float(rng.normal(0, 100))})
    if moving:   # a kinematic element ploughing through: external work
        parts.append({"x": -1.0 * R, "y": 1.3 * R, "r": 0.9 * R, "material": "soil", "vx": 0.3, "fixed": True})
    L = n_side * 2.6 * R
    corners = [[-2 * R, 0.0], [L + 2 * R, 0.0], [L + 2 * R, L + 4 * R], [-2 * R, L + 4 * R]]
    walls = [{"from": corners[k], "to": corners[(k + 1) % 4], "material": "wall"} for k in range(4)]
    mats = {"soil": {"density": 2650, "kn": 1200, "ks": 300, "eta_n": eta, "eta_s": eta / 2, "mu": mu,
                     "kt": 800, "cd": 0.125},
            "root": {"density": 1100, "kn": 1300, "ks": 350, "eta_n": eta, "eta_s": eta / 2, "mu": mu,
                     "kt": 12500, "cd": 0.125, **({"eta_t": 0.02} if eta > 0 else {})},
            "wall": {"kn": 12000, "ks": 3000, "eta_n": 4 * eta, "eta_s": 2 * eta, "mu": mu}}
    if fs_max is not None:    # bonds that carry shear (laws/bond.py)
        mats["soil"]["fs_max"] = fs_max
        mats["root"]["fs_max"] = 4 * fs_max
    d = {"name": "box", "mass": mass or {"model": "sphere"}, "gravity": list(gravity),
         "time": {"dt": dt, "duration": steps * dt}, "output": {"every": steps * dt / 50},
         "materials": mats, "particles": parts, "walls": walls}
    return scene_from_dict(d, "<box>")


def budget(ts):
    return (ts["kinetic_energy"] + ts["elastic_energy"] + ts["potential_energy"]
            + ts["dissipated_energy"] - ts["external_work"])


def _no_tangential(sc):
    for m in sc.materials.values():
        m["ks"] = 0.0
    return sc


@pytest.mark.parametrize("seed", [1, 2])
def test_energy_is_conserved_without_dissipation(seed):
    """No dashpots, no sliding, plain-spring links, normal springs only:
    2e4 steps of 1e-6 s (the stiffest link at omega dt = 0.1), the total energy
    stays within 5e-4 of E0 (leapfrog's bounded O(dt^2) error at contact kinks).

    Links cut past c_d lose their stored energy; it is booked as dissipated, so
    the budget still closes."""
    res = Simulation(_no_tangential(box_scene(seed, eta=0.0, mu=1e6, gravity=(0, 0), dt=1e-6))).run()
    ts = res.timeseries
    e = budget(ts)
    assert ts["n_contacts"].max() > 5 and ts["n_links"].max() > 5      # it collided and linked
    assert np.max(np.abs(e - e[0])) < 5e-4 * e[0]
    if ts["n_links_broken"][-1] == 0:
        assert ts["dissipated_energy"][-1] == 0.0


def test_sticking_tangential_springs_conserve_energy_to_first_order_in_dt():
    """With tangential springs (mu large, no slip) the incremental law of eq. (5)
    conserves energy only to O(dt) per contact: at dt = 2e-6 s (about 100 steps
    per contact) the drift over 0.04 s stays below 2 % of E0, and a step four
    times smaller at least halves it (a bookkeeping error would not shrink)."""
    drift = []
    for dt in (2e-6, 5e-7):
        sc = box_scene(1, eta=0.0, mu=1e6, gravity=(0, 0), dt=dt, steps=int(round(0.04 / dt)))
        ts = Simulation(sc).run().timeseries
        e = budget(ts)
        drift.append(np.max(np.abs(e - e[0])) / e[0])
    assert drift[0] < 2e-2
    assert drift[1] < 0.5 * drift[0]


@pytest.mark.parametrize("mass", [{"model": "sphere"}, {"model": "disk", "thickness": 0.002}],
                         ids=["sphere", "disk"])
@pytest.mark.parametrize("moving", [False, True], ids=["settling", "ploughed"])
def test_energy_budget_closes_with_dissipation(mass, moving):
    """Dashpots, sliding, Maxwell links, gravity and a kinematic element doing work:
    kinetic + elastic + potential + dissipated - external work stays at its
    initial value within 1 % of the energy that flowed (dissipated + |work|)."""
    res = Simulation(box_scene(3, eta=0.05, mu=0.4, gravity=(0, -9.81), moving=moving,
                               mass=mass)).run()
    ts = res.timeseries
    e = budget(ts)
    flowed = ts["dissipated_energy"][-1] + np.max(np.abs(ts["external_work"]))
    assert ts["dissipated_energy"][-1] > 0.5 * (e[0] - ts["potential_energy"].min())
    if moving:
        assert ts["external_work"][-1] > 0                  # the plough pushed along its motion
    assert np.max(np.abs(e - e[0])) < 1e-2 * flowed


def test_energy_budget_closes_with_bonds_that_carry_shear():
    """The same budget when links are bonds with a shear strength (fs_max): the bonds' tangential
    springs stay loaded while apart and their energy is booked when they shear off."""
    sc = box_scene(3, eta=0.05, mu=0.4, gravity=(0, -9.81), moving=True, fs_max=2e-3)
    assert "bond_shear" in sc.laws
    sim = Simulation(sc)
    ts = sim.run().timeseries
    e = budget(ts)
    flowed = ts["dissipated_energy"][-1] + np.max(np.abs(ts["external_work"]))
    assert ts["n_links_broken"][-1] > 5
    assert np.max(np.abs(e - e[0])) < 1e-2 * flowed


def _linked_pair(gap, v, eta_t=None):
    """Two free elements a gap apart, linked across it (form_links), approaching (v > 0) or
    separating (v < 0) at 2 |v|; no dashpots, no gravity."""
    from native_model import form_links
    soil = {"density": 2650, "kn": 1200, "ks": 300, "eta_n": 0.0, "eta_s": 0.0, "mu": 0.5, "kt": 800, "cd": 0.5}
    if eta_t is not None:
        soil["eta_t"] = eta_t
    half = R + 0.5 * gap
    d = {"name": "pair", "mass": {"model": "disk", "thickness": 0.042}, "gravity": [0.0, 0.0],
         "time": {"dt": 1e-6, "duration": 4e-3}, "output": {"every": 1e-5}, "materials": {"soil": soil},
         "particles": [{"x": -half, "y": 0.0, "r": R, "material": "soil", "vx": v},
                       {"x": half, "y": 0.0, "r": R, "material": "soil", "vx": -v}]}
    sim = Simulation(scene_from_dict(d, "<pair>"))
    assert form_links(sim, 0.05) == 1
    return sim


def test_a_link_made_across_a_gap_pulls_but_never_pushes():
    """Linked 2 % of 2r apart (form_links' tolerance), the pair closing at 0.02 m/s keeps its speed
    to the last bit until it touches (the link goes slack: no push before contact); separating,
    the link pulls it back (the speed falls by 2 % in 0.1 ms)."""
    gap, v = 0.02 * 2 * R, 0.01
    steps = int(0.9 * gap / (2 * v) / 1e-6)
    sim = _linked_pair(gap, v)
    sim.step_rows(steps)
    assert sim.particles.vel[0, 0] == v and sim.particles.vel[1, 0] == -v
    assert sim.links()[0].size == 1                     # still linked, slack
    sim = _linked_pair(gap, -v)
    sim.step_rows(100)
    assert 0 < sim.particles.vel[1, 0] < 0.99 * v and 0 > sim.particles.vel[0, 0] > -0.99 * v


@pytest.mark.parametrize("eta_t,tol", [(None, 2e-6), (2.0, 1e-3), (10.0, 1e-3)])
def test_a_link_that_returns_to_contact_keeps_the_budget(eta_t, tol):
    """A pair pulled apart at 0.1 m/s, brought back by its link, through contact and out again, no
    dashpot in contact: kinetic + elastic + dissipated stays at its start within tol.  The link is
    unstretched when the pair touches and its stored energy is not booked: the last step apart
    kicked the pair with the link's force, which hands that energy over (booking it as well drifted
    the plain spring's budget by 1.7e-6 of E0 against 5.3e-7 without, measured); a Maxwell link has
    relaxed to slack by then."""
    sim = _linked_pair(0.0, -0.05, eta_t)
    ts = sim.run().timeseries
    e = ts["kinetic_energy"] + ts["elastic_energy"] + ts["dissipated_energy"]
    assert ts["n_contacts"].max() >= 1 and ts["n_contacts"][-1] == 0     # it touched and parted again
    assert np.max(np.abs(e - e[0])) < tol * e[0]


def test_removing_the_container_sides_books_their_contacts_energy(tmp_path):
    """The small linked block, consolidated against its container: the spring energy of the contacts
    with the two side walls (meta: side_contact_energy, from the geometry at removal) is booked
    as dissipated when form_links removes them, so the budget does not jump across that stage."""
    import pandas as pd
    import yaml
    from pathlib import Path
    d = yaml.safe_load((Path(__file__).resolve().parents[1] / "scenes" / "small" / "fig07_tension.yaml").read_text())
    d["stages"] = [{"kind": "consolidation", "duration": 0.05, "output_every": 0.01},
                   {"kind": "form_links", "tolerance": 0.02},
                   {"kind": "settle", "duration": 0.01, "output_every": 0.001}]
    d["block"]["fixed_base"] = False          # fixing the base takes its elements out of the budget
    sc = scene_from_dict(d, "<sides>")
    sim = Simulation(sc)
    res = sim.run(tmp_path)
    meta_stage = next(st for st in res.meta["stages"] if st["kind"] == "form_links")
    assert meta_stage["side_contact_energy"] > 0
    ts = pd.read_csv(tmp_path / "timeseries.csv")
    e = budget(ts).to_numpy()
    t = ts["t"].to_numpy()
    k = int(np.searchsorted(t, meta_stage["t_start"] - 1e-12))
    jump = abs(e[k + 1] - e[k - 1])
    flowed = ts["dissipated_energy"].iloc[-1]
    assert jump < 1e-3 * meta_stage["side_contact_energy"] + 1e-4 * flowed, (jump, meta_stage, flowed)


def test_slack_loss_is_the_dashpot_loss_until_the_force_reaches_zero():
    """laws.tension.maxwell_slack_loss against a fine explicit integration of the Maxwell element
    (df/dt = k_t v - f / tau, dashpot loss f^2 / eta_t dt) until f = 0: within 1e-4."""
    from native_model.laws.tension import maxwell_link, maxwell_slack_loss
    kt, eta, dt = 800.0, 0.05, 1e-5
    for f_old, v in ((0.005, -1.0), (0.001, -0.5), (0.0002, -0.05)):
        assert maxwell_link(f_old, v * dt, dt, kt, eta)[0] < 0          # it goes slack within the step
        f, loss, h = f_old, 0.0, dt / 200000
        for _ in range(200000):
            if f <= 0:
                break
            loss += f * f / eta * h
            f += (kt * v - f * kt / eta) * h
        assert maxwell_slack_loss(f_old, v * dt, dt, kt, eta) == pytest.approx(loss, rel=1e-4, abs=1e-15)
    assert maxwell_slack_loss(0.01, -1e-7, dt, kt, math.inf) == 0.0


def test_two_disks_budget_closes_or_says_why_and_the_dt_it_names_closes_it(tmp_path):
    """two_disks (Table 3's soil dashpot on a sphere-mass element against a fixed one: tau = m / eta_n =
    8.5 us, 8.5 steps of its dt): the budget drifts by more than 1 % of the energy that flowed, so the
    run warns, names that contact (the only one it touched) with its time scale in steps, and a dt;
    rerun at that dt (a row every 10 steps, as the scene has) the budget closes
    within 1 % and the run does not warn.
    The residual is the summary's own (native_model.sanity.energy_residual, also in meta.json)."""
    import copy
    import json
    from pathlib import Path
    import yaml
    d = yaml.safe_load((Path(__file__).parent.parent / "scenes/verification/two_disks.yaml").read_text())
    Simulation(scene_from_dict(d, "<two_disks>")).run(tmp_path / "a")
    meta = json.loads((tmp_path / "a" / "meta.json").read_text())
    assert meta["energy_residual"] > 0.01
    budget = meta["energy_budget"]
    fixed = [c for c in budget["contacts"] if c["contact"] == "soil-soil(fixed)" and c["kind"] == "normal"]
    assert fixed and fixed[0]["steps"] == pytest.approx(8.54, rel=0.01)
    # only the contacts the run touched: the disk never reaches the wall
    assert {c["contact"] for c in budget["contacts"]} == {"soil-soil(fixed)"}
    assert any("energy budget" in w and "soil-soil(fixed) normal" in w and "8.54 steps" in w
               for w in meta["warnings"])
    v = copy.deepcopy(d)
    v["time"]["dt"] = budget["closes_at_dt"]
    v["output"]["every"] = 10 * budget["closes_at_dt"]
    Simulation(scene_from_dict(v, "<two_disks at the named dt>")).run(tmp_path / "b")
    again = json.loads((tmp_path / "b" / "meta.json").read_text())
    assert again["energy_residual"] < 0.01 and "energy_budget" not in again
    assert not any("energy budget" in w for w in again["warnings"])
