"""The work-precision study's pieces (studies/work_precision.py): phase copies that are the same
physical problem, regimes and the observed order on sweeps of known order, the cost to reach an error;
and, on the native engine, that the median over phase copies converges where one run does not."""
import math

import numpy as np
import pandas as pd
import pytest
import yaml

from native_model import Simulation, load_scene, scene_from_dict
from studies import work_precision as wp

ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]

NORMAL = ROOT / "scenes/verification/normal_damped.yaml"
EXPECTED = yaml.safe_load((ROOT / "scenes/verification/expected.yaml").read_text())


def test_phases_are_equidistributed_within_a_step():
    u = np.array(wp.phases(64))
    assert u.min() >= 0 and u.max() < 1 and u[0] == 0
    # every eighth of [0, 1) holds 8 +- 2 of 64 (a golden-ratio sequence fills it evenly)
    counts = np.histogram(u, bins=8, range=(0, 1))[0]
    assert counts.min() >= 6 and counts.max() <= 10


def test_copies_are_the_same_problem_shifted_in_time_and_apart():
    d = yaml.safe_load(NORMAL.read_text())
    tau = 5e-5
    out = wp.replicate(d, 5, tau)
    assert len(out["particles"]) == 5 and len(out["walls"]) == 5
    p0 = d["particles"][0]
    for k, (p, w, u) in enumerate(zip(out["particles"], out["walls"], wp.phases(5))):
        # the gap to its own wall is the original gap plus u_k tau |vy|: its contact starts u_k tau later
        gap = p["y"] - w["from"][1] - p["r"]
        assert gap == pytest.approx(p0["y"] - p0["r"] + u * tau * abs(p0["vy"]), abs=1e-15)
        if k:      # and it never reaches the copy below's wall or particle
            assert p["y"] - out["particles"][k - 1]["y"] > 20 * p["r"]
    with pytest.raises(ValueError):
        wp.replicate({"block": {"size": [0.1, 0.1]}, "particles": []}, 2, tau)


def test_classify_finds_the_order_a_plateau_and_a_blow_up():
    dt = 1e-5 * 0.5 ** np.arange(10)
    # second order down to a model difference of 1e-6 (the named cause's size), the largest dt blew up
    err = 1e8 * dt ** 2 + 1e-6
    ok = np.ones(10, bool)
    ok[0] = False
    regime, order, ci, level = wp.classify(dt, err, ok, cause_size=1e-6)
    assert regime[0] == "unstable"
    assert regime[-1] == "plateau" and regime[-2] == "plateau"
    assert level == pytest.approx(1e-6, rel=0.1)
    assert 1.8 < order < 2.2 and ci < 0.5
    # the same without a cause of that size: the stall is named as such, never a plateau
    for size in (None, 1e-4):
        regime, _, _, _ = wp.classify(dt, err, ok, cause_size=size)
        assert "plateau" not in regime and regime[-1] == regime[-2] == "stalled"
    # round-off: exact, no order
    regime, order, _, _ = wp.classify(dt, np.zeros(10), np.ones(10, bool))
    assert set(regime) == {"exact"} and math.isnan(order)
    # a reference's own error of 1e-4 turns the points below 3e-4 into a plateau
    regime, _, _, _ = wp.classify(dt, 10 * dt, np.ones(10, bool), floor=1e-4)
    assert [r for r, e in zip(regime, 10 * dt) if e < 3e-4] and all(
        r == "plateau" for r, e in zip(regime, 10 * dt) if e < 3e-4)


@pytest.mark.parametrize("order", [1, 2])
def test_classify_a_clean_sweep_of_known_order(order):
    """Errors c dt^p over 6 halvings: every point asymptotic, the observed order p, no plateau."""
    dt = 1e-5 * 0.5 ** np.arange(6)
    regime, got, ci, level = wp.classify(dt, 3.0 * (dt / 1e-5) ** order * 1e-2, np.ones(6, bool), cause_size=1e-6)
    assert set(regime) == {"asymptotic"} and abs(got - order) < 1e-9 and level == 0


def test_classify_never_calls_divergence_a_plateau():
    """An error that doubles at every halving of dt is diverging at every point (nothing converged);
    one that converges at first order and then grows is asymptotic down to its smallest error and
    diverging after; neither has a plateau or a stall, even with a named cause of the same size."""
    dt = 1e-5 * 0.5 ** np.arange(6)
    grows = 1e-4 * 2.0 ** np.arange(6)
    regime, order, _, _ = wp.classify(dt, grows, np.ones(6, bool), cause_size=1e-3)
    assert regime == ["diverging"] * 6 and math.isnan(order)
    turn = np.array([8e-4, 4e-4, 2e-4, 1e-4, 2e-4, 4e-4])
    regime, order, _, _ = wp.classify(dt, turn, np.ones(6, bool), cause_size=2e-4)
    assert regime == ["asymptotic"] * 4 + ["diverging"] * 2
    assert abs(order - 1) < 1e-9
    # growth within the reference's own error is no divergence: a plateau at that error
    regime, _, _, _ = wp.classify(dt, np.array([8e-4, 4e-4, 2e-4, 1e-4, 1.6e-4, 1.2e-4]), np.ones(6, bool),
                                  floor=1e-4)
    assert "diverging" not in regime and regime[-3:] == ["plateau"] * 3


def test_line_fit_interval_covers_the_slope():
    rng = np.random.default_rng(3)
    x = np.linspace(0, 1, 12)
    hits = 0
    for _ in range(200):
        slope, ci = wp.line_fit(x, 2.0 * x + rng.normal(0, 0.1, x.size))
        hits += abs(slope - 2.0) <= ci
    assert 0.9 <= hits / 200 <= 0.99          # a 95 % interval


def test_cost_to_reach_interpolates_log_log():
    s = np.array([1.0, 2.0, 4.0, 8.0])
    e = 1e-2 / s                                  # first order in cost
    assert wp.cost_to_reach(s, e, 2.5e-3) == pytest.approx(4.0)
    assert wp.cost_to_reach(s, e, 1e-2 / 3) == pytest.approx(3.0, rel=1e-9)
    assert wp.cost_to_reach(s, e, 2e-2) == 1.0   # the cheapest run already gets there
    assert math.isnan(wp.cost_to_reach(s, e, 1e-4))


def _run(d, tmp_path, name):
    sim = Simulation(scene_from_dict(d, source=str(tmp_path / f"{name}.yaml")))
    sim.run(tmp_path / name)
    return pd.read_csv(tmp_path / name / "final.csv")


def test_the_median_over_phase_copies_converges_where_one_run_does_not(tmp_path):
    """normal_damped on native: the restitution error of one run per dt does not fall monotonically
    with dt (the random phase); the median over 16 copies halves with each halving of dt (first order:
    ratio 2 within 30 %)."""
    d = yaml.safe_load(NORMAL.read_text())
    bound = Simulation(load_scene(NORMAL)).dt_bound
    fr = [0.2, 0.1, 0.05, 0.025]
    exact, scale = EXPECTED["normal_damped"]["vy"], wp.scales(d)["vy"]
    one, median = [], []
    for f in fr:
        v = wp.variant(d, f, bound, 16, fr[0] * bound, f"nd{f:g}")
        vals = wp.values(_run(v, tmp_path, f"nd{f:g}"), v, 16)["vy"]
        one.append(abs(vals[5] - exact) / scale)       # one copy: one run at one phase
        median.append(wp.errors(vals, exact, scale))
    ratios = np.array(median[:-1]) / np.array(median[1:])
    assert np.all(np.abs(ratios - 2) < 0.6), ratios
    one_ratios = np.array(one[:-1]) / np.array(one[1:])
    assert np.any(np.abs(one_ratios - 2) > 0.6), one_ratios
