"""The statistics behind the findings table (postprocess/stats.py): the paired t test's p-value, Holm's
correction and the packings a claim would need, against hand-worked answers and simulation."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from postprocess import stats


def test_holm_adjusts_step_down_as_worked_by_hand():
    """p = 0.01, 0.04, 0.03, 0.005: sorted 0.005 x 4 = 0.02, 0.01 x 3 = 0.03, 0.03 x 2 = 0.06, 0.04 x 1 = 0.04
    raised to the running maximum 0.06; a nan is neither adjusted nor counted in m."""
    np.testing.assert_allclose(stats.holm([0.01, 0.04, 0.03, 0.005]), [0.03, 0.06, 0.06, 0.02], rtol=1e-12)
    got = stats.holm([0.01, math.nan, 0.04])
    assert math.isnan(got[1]) and got[0] == pytest.approx(0.02) and got[2] == pytest.approx(0.04)
    assert stats.holm([0.6, 0.9]).tolist() == [1.0, 1.0]


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-10, 10, allow_nan=False), min_size=3, max_size=12), st.floats(-5, 5))
def test_p_below_005_exactly_when_the_95_interval_excludes_zero(values, shift):
    """The two-sided p-value and mean_ci's Student-t interval are one test: p < 0.05 where the interval
    lies off zero (away from the boundary, where the tabled quantile's 3 digits decide)."""
    v = np.asarray(values) + shift
    if np.std(v, ddof=1) < 1e-9:
        return
    m, h, _ = stats.mean_ci(v)
    if abs(abs(m) - h) < 1e-3 * h:
        return
    assert (stats.p_value(v) < 0.05) == (abs(m) > h)


def test_p_value_of_a_difference_at_the_interval_edge_is_005():
    """Differences whose mean sits exactly on the 95 % interval's half-width: p = 0.05 (3 digits)."""
    base = np.array([-1.0, 0.0, 1.0, 0.5, -0.5])
    sd = base.std(ddof=1)
    v = base + stats.t975(4) * sd / math.sqrt(5)
    assert stats.p_value(v) == pytest.approx(0.05, abs=5e-4)


def test_verdict_at_reads_the_side_and_the_level():
    assert stats.verdict_at(2.0, 0.01, "greater") == "reproduced"
    assert stats.verdict_at(-2.0, 0.01, "greater") == "not reproduced"
    assert stats.verdict_at(-2.0, 0.01, "less") == "reproduced"
    assert stats.verdict_at(2.0, 0.06, "greater") == "inconclusive"
    assert stats.verdict_at(2.0, math.nan, "greater") == "inconclusive"


def test_packings_needed_gives_the_power_it_promises():
    """At the returned n a simulated paired t test (normal differences, the effect and spread given)
    rejects at least 80 % of the time (less 2 points for the simulation's own error), at n - 1 less."""
    rng = np.random.default_rng(5)
    alpha, effect, sd = 0.05 / 11, 1.0, 1.2
    n = stats.packings_needed(effect, sd, alpha=alpha)
    assert 10 < n < 40

    def simulated(k, draws=4000):
        x = rng.normal(effect, sd, (draws, k))
        t = x.mean(1) / (x.std(1, ddof=1) / math.sqrt(k))
        from scipy import stats as sst
        return float(np.mean(2 * sst.t.sf(np.abs(t), k - 1) < alpha))
    assert simulated(n) >= 0.78
    assert simulated(n - 1) < 0.82
    assert math.isnan(stats.packings_needed(0.0, 1.0)) and math.isnan(stats.packings_needed(1.0, 0.0))


def test_pair_overlaps_of_a_snapshot_by_material_pair():
    """Overlaps over the smaller radius, by the pair's materials, against hand-placed disks: two soil
    disks (r 1 and 0.5 mm) 1.4 mm apart overlap by 0.1 mm (0.2 of the smaller); a root pair of r 1 mm
    2.0 mm apart just touches (not counted) and a third root 1.7 mm from the second overlaps by 0.3 r;
    a soil disk 1.95 mm from a root overlaps both materials' pair by 0.05 r; far apart: nothing."""
    import pandas as pd
    from postprocess.analysis import pair_overlaps
    snap = pd.DataFrame({"material": ["soil", "soil", "root", "root", "root", "soil"],
                         "x": [0.0, 1.4e-3, 10e-3, 12e-3, 13.7e-3, 10e-3], "y": [0, 0, 0, 0, 0, 1.95e-3],
                         "r": [1e-3, 0.5e-3, 1e-3, 1e-3, 1e-3, 1e-3]})
    got = pair_overlaps(snap)
    assert got["cut_mean_overlap_soil_soil"] == pytest.approx(0.2) == got["cut_max_overlap_soil_soil"]
    assert got["cut_mean_overlap_root_root"] == pytest.approx(0.3) == got["cut_max_overlap_root_root"]
    assert got["cut_mean_overlap_root_soil"] == pytest.approx(0.05)
    assert set(got) == {f"cut_{s}_overlap_{k}" for s in ("mean", "max") for k in ("soil_soil", "root_root", "root_soil")}
