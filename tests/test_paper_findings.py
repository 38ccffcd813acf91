"""The paper's qualitative findings (sec. 4.2) on small scenes, over three poured packings.

Each check runs the small twin of a paper scene (scenes/make_scenes.py, 40 x 30 mm block,
Table 3's parameters and element mass, the 42 mm disk) for seeds 1-3 and asserts the finding for
every seed, with the margin printed.  The paper-size verdicts over 8 packings are the pipeline's
findings study (docs/findings.md).  A finding the engine does not reproduce here is marked xfail
(strict) with the measured numbers.
"""
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scenes"))
import make_scenes  # noqa: E402

SEEDS = (1, 2, 3)
VARIANTS = {
    "no_tension": dict(tension=False, blade=False),
    "tension": dict(blade=False),
    "cd04": dict(cd=0.04),
    "cd16": dict(cd=0.16),
    "root12_v04": dict(),
    "simple": dict(roots=None),
    "root12_v08": dict(speed=0.8),
    "root08": dict(roots=8.0e-3),
    "root20": dict(roots=20.0e-3),
    "rolling": dict(rolling=True),
}


def _run(args):
    variant, seed, out = args
    from native_model import Simulation, scene_from_dict
    from postprocess.analysis import summary
    from postprocess.io import load_run
    d = make_scenes.base("small", f"{variant}_s{seed}", packing="poured", seed=seed, **VARIANTS[variant])
    Simulation(scene_from_dict(d, f"<{variant} seed {seed}>")).run(out)
    return (variant, seed), summary(load_run(out))


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    base = tmp_path_factory.mktemp("findings")
    jobs = [(v, s, str(base / f"{v}_{s}")) for v in VARIANTS for s in SEEDS]
    with ProcessPoolExecutor(2) as pool:
        return dict(pool.map(_run, jobs))


def per_seed(results, variant, key):
    return [results[(variant, s)][key] for s in SEEDS]


def report(name, a, b):
    print(f"{name}: " + ", ".join(f"seed {s}: {x:.4g} vs {y:.4g}" for s, x, y in zip(SEEDS, a, b)))


def test_fig7_without_tension_the_block_flows(results):
    a, b = per_seed(results, "no_tension", "slump"), per_seed(results, "tension", "slump")
    report("slump without / with tension", a, b)
    assert all(x > y for x, y in zip(a, b))
    a, b = per_seed(results, "no_tension", "detached_elements"), per_seed(results, "tension", "detached_elements")
    report("detached elements without / with tension", a, b)
    assert all(x > 10 * max(y, 1) for x, y in zip(a, b))


def test_fig7_with_tension_the_block_keeps_its_shape(results):
    """With Table 3's element mass the linked poured block holds (with the 1 m disk it slumped by a
    third: this was a strict xfail until the paper scenes took Table 3's mass)."""
    b = per_seed(results, "tension", "slump")
    print("slump with tension: " + ", ".join(f"seed {s}: {x:.3f}" for s, x in zip(SEEDS, b)))
    assert all(x < 0.10 for x in b)


@pytest.mark.xfail(strict=True, reason="with Table 3's element mass the small linked blocks shed no single "
                   "element at c_d 0.04 or 0.16 (0 vs 0 on seeds 1-3): nothing to compare (at paper size "
                   "reproduced over 8 packings: docs/findings.md)")
def test_fig8_larger_cd_fewer_detached_elements(results):
    a, b = per_seed(results, "cd04", "detached_elements"), per_seed(results, "cd16", "detached_elements")
    report("detached elements cd 0.04 / 0.16", a, b)
    assert all(x > y for x, y in zip(a, b))


def test_fig8_larger_cd_larger_groups(results):
    a, b = per_seed(results, "cd16", "largest_group"), per_seed(results, "cd04", "largest_group")
    report("largest linked group cd 0.16 / 0.04", a, b)
    assert all(x > y for x, y in zip(a, b))


def test_fig10_root_elements_carry_larger_forces(results):
    a, b = per_seed(results, "root12_v04", "mean_force_root"), per_seed(results, "root12_v04", "mean_force_soil")
    report("mean contact force root / soil elements", a, b)
    assert all(x > 1.5 * y for x, y in zip(a, b))


def test_fig12_roots_raise_the_cutting_resistance(results):
    a, b = per_seed(results, "root12_v04", "mean_draft"), per_seed(results, "simple", "mean_draft")
    report("mean draft root-matted / simple soil", a, b)
    assert all(x > y for x, y in zip(a, b))


def test_fig14_closer_roots_raise_it_further(results):
    a, b = per_seed(results, "root08", "mean_draft"), per_seed(results, "root20", "mean_draft")
    report("mean draft roots 8 mm / 20 mm apart", a, b)
    assert all(x > y for x, y in zip(a, b))


@pytest.mark.xfail(strict=True, reason="with Table 3's element mass doubling the speed raises the small cut's "
                   "draft on seeds 1 and 3, not on seed 2 (1.86 vs 2.12 N), and its loosening on seed 2 only "
                   "(porosity after 0.352 vs 0.365 on seed 1, 0.362 vs 0.400 on seed 3); at paper size over 8 "
                   "packings the loosening is reproduced, the draft inconclusive (-0.2 +- 1.1 N: docs/findings.md)")
def test_fig13_higher_speed_more_force_and_loosening(results):
    a, b = per_seed(results, "root12_v08", "mean_draft"), per_seed(results, "root12_v04", "mean_draft")
    report("mean draft 0.8 / 0.4 m/s", a, b)
    c, d = per_seed(results, "root12_v08", "porosity_after"), per_seed(results, "root12_v04", "porosity_after")
    report("porosity of the cut zone after, 0.8 / 0.4 m/s", c, d)
    assert all(x > y for x, y in zip(a, b)) and all(x > y for x, y in zip(c, d))


@pytest.mark.xfail(strict=True, reason="on the small poured blocks rolling resistance curbs the rotation at the "
                   "blade on seeds 1 and 2, not on seed 3 (3.46 vs 2.75 rad); at paper size it is reproduced "
                   "over 8 packings, after Holm's correction (docs/findings.md)")
def test_sec42_rolling_resistance_curbs_rotation_at_the_blade(results):
    a = per_seed(results, "rolling", "mean_rotation_touching")
    b = per_seed(results, "root12_v04", "mean_rotation_touching")
    report("mean |rotation| of elements touching the blade, with / without rolling resistance", a, b)
    assert all(x < y for x, y in zip(a, b))
