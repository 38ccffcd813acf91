"""The native engine and the adapters place the blade by one rule: native_model/run/blade.py (NumPy,
on the engine's arrays) and engine_rules/placement.py (standard library, what the YADE and LIGGGHTS
adapters run) give the same surface, tip, front face, blade corners, cutting time and fixed floor on
every shipped cut scene, on the packing as generated and on the same packing settled a little (every
element moved down and sideways by up to a fifth of its radius, seeded): within 1e-12 m."""
from pathlib import Path

import numpy as np
import pytest

from engine_rules import placement
from native_model import Simulation, load_scene
from native_model.run.blade import blade_walls, block_surface, cutting_duration, place_blade
from native_model.run.boundaries import fix_base

ROOT = Path(__file__).resolve().parents[1]
CUTS = sorted(p for folder in ("small", "paper", "paper_blade", "paper_mass") for p in (ROOT / "scenes" / folder).glob("*.yaml")
              if "blade" in load_scene(p).raw)
TOL = 1e-12


def _elements(sim):
    p = sim.particles
    return [(float(x), float(y), float(r), bool(f)) for (x, y), r, f in zip(p.pos, p.radius, p.fixed)]


@pytest.mark.parametrize("settled", [False, True], ids=["generated", "settled"])
@pytest.mark.parametrize("path", CUTS, ids=[f"{p.parent.name}/{p.stem}" for p in CUTS])
def test_native_and_the_adapters_place_the_blade_alike(path, settled):
    sim = Simulation(load_scene(path), allow_unstable_dt=True)
    p = sim.particles
    if settled:
        rng = np.random.default_rng(7)
        free = p.fixed == 0
        p.pos[free, 0] += rng.uniform(-0.2, 0.2, free.sum()) * p.radius[free]
        p.pos[free, 1] -= rng.uniform(0.0, 0.2, free.sum()) * p.radius[free]
    block, blade = sim.scene.block, sim.scene.blade
    elements = _elements(sim)
    top, tip_y, front, pts = placement.blade_start(elements, block, blade)
    assert block_surface(sim) == pytest.approx(top, abs=TOL)
    x0, y0 = place_blade(sim)
    assert (x0, y0) == pytest.approx((front, tip_y), abs=TOL)
    idx = blade_walls(sim)
    assert len(idx) == len(pts)
    np.testing.assert_allclose(sim.walls.a[idx], np.array(pts), rtol=0, atol=TOL)
    np.testing.assert_allclose(sim.walls.b[idx], np.roll(np.array(pts), -1, axis=0), rtol=0, atol=TOL)
    assert cutting_duration(sim) == pytest.approx(placement.cutting_duration(block, blade), rel=1e-15)
    # the floor fixed at form_links (run/boundaries.py: fix_base)
    was_fixed = p.fixed.copy()
    fix_base(sim)
    assert np.flatnonzero(p.fixed != was_fixed).tolist() == placement.base_elements(elements, block)
