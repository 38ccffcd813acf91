"""The bare kernel the bench compares against (benchmarks/ceiling.py) computes the engine's forces
when the engine's conventions match it: otherwise its timing would bound a different problem."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from benchmarks import ceiling
from native_model import Simulation, kernel
from native_model.state import TOUCHING

from helpers import SOIL, scene


def _cluster(n=40, seed=3, materials=None):
    """Disks of mixed radii in a loose grid, pushed together so that about half the pairs in the list
    touch, with random velocities and spins; the materials (all but "wall") taken in turn."""
    rng = np.random.default_rng(seed)
    soil = dict(SOIL, eta_n=0.02)           # a normal dashpot; no tangential one (the bare kernel has none)
    materials = materials or {"soil": soil, "wall": dict(SOIL)}
    names = [m for m in materials if m != "wall"]
    parts = []
    for k in range(n):
        r = 1e-3 * (1.0 + 0.3 * rng.random())
        parts.append({"x": 2.1e-3 * (k % 8) + 2e-4 * rng.random(), "y": 2.1e-3 * (k // 8) + 2e-4 * rng.random(),
                      "r": r, "material": names[k % len(names)], "vx": 0.05 * rng.standard_normal(),
                      "vy": 0.05 * rng.standard_normal(), "omega": 20.0 * rng.standard_normal()})
    return scene(parts, materials=materials, checks={"initial_overlap_tolerance": 1.0})


def test_bare_kernel_gives_the_engines_forces():
    sim = Simulation(_cluster())
    p, pairs, P = sim.particles, sim.pairs, sim.P
    n = int(pairs.n[0])
    rng = np.random.default_rng(5)
    d = np.hypot(*(p.pos[pairs.j[:n]] - p.pos[pairs.i[:n]]).T)
    touching = d < p.radius[pairs.i[:n]] + p.radius[pairs.j[:n]]
    assert 10 < touching.sum() < n          # both branches of both kernels are taken
    # springs already loaded (some beyond the slider) and marked touching: no new-contact share
    pairs.es[:n] = np.where(touching, 0.05 * rng.standard_normal(n), 0.0)
    pairs.flags[:n] = np.where(touching, TOUCHING, 0)
    es_bare = pairs.es.copy()
    dt = 1e-6
    Fn, Tn = np.zeros_like(p.force), np.zeros_like(p.torque)
    FCn = np.zeros_like(p.fcontact)
    kernel.pair_forces(p, pairs, P, dt, False, False, False, False, False, False, False, np.zeros(4),
                       np.zeros(kernel.NMEAS), Fn, Tn, FCn, Fn, Tn, FCn, p.pos.shape[0], 0, n)
    Fb, Tb = np.zeros_like(p.force), np.zeros_like(p.torque)
    ceiling.bare_pair_forces(p.pos, p.vel, p.omega, p.radius, p.material, pairs.i, pairs.j, es_bare,
                             pairs.flags.copy(), n, Fb, Tb, P, dt, np.zeros(1))
    scale = np.abs(Fn).max()
    assert scale > 0.0
    np.testing.assert_allclose(Fb, Fn, rtol=1e-12, atol=1e-12 * scale)
    np.testing.assert_allclose(Tb, Tn, rtol=1e-12, atol=1e-12 * scale * 1e-3)
    np.testing.assert_allclose(es_bare[:n], pairs.es[:n], rtol=1e-12, atol=1e-15)


def test_ablation_with_every_piece_gives_the_engines_forces():
    """The bare kernel with every piece (benchmarks/ablation.py's "all") computes what the engine does
    with the same conventions (contact arms, two materials, a tangential dashpot, new contacts and
    opening ones, the dissipation): its pieces time the engine's physics, not another one."""
    rng = np.random.default_rng(7)
    sim = Simulation(_cluster(materials={"soil": dict(SOIL, eta_n=0.02, eta_s=0.01), "wall": dict(SOIL),
                                         "clay": dict(SOIL, kn=2000.0, ks=700.0, eta_n=0.03, eta_s=0.02, mu=0.4)}))
    p, pairs, P = sim.particles, sim.pairs, sim.P
    n = int(pairs.n[0])
    dist = np.hypot(*(p.pos[pairs.j[:n]] - p.pos[pairs.i[:n]]).T)
    touching = dist < p.radius[pairs.i[:n]] + p.radius[pairs.j[:n]]
    old = rng.random(n) < 0.5                   # touching at the last step or not: new and opening contacts
    assert (touching & old).sum() > 5 and (touching & ~old).sum() > 5 and (~touching & old).sum() > 2
    pairs.es[:n] = np.where(touching & old, 0.05 * rng.standard_normal(n), 0.0)
    pairs.flags[:n] = np.where(old, TOUCHING, 0)
    es_a, flags_a = pairs.es.copy(), pairs.flags.copy()
    dt = 1e-6
    Fn, Tn, FCn, acc_n = np.zeros_like(p.force), np.zeros_like(p.torque), np.zeros_like(p.fcontact), np.zeros(4)
    kernel.pair_forces(p, pairs, P, dt, False, False, False, False, False, True, False, acc_n,
                       np.zeros(kernel.NMEAS), Fn, Tn, FCn, Fn, Tn, FCn, p.pos.shape[0], 0, n)
    Fa, Ta, acc_a = np.zeros_like(p.force), np.zeros_like(p.torque), np.zeros(1)
    ceiling.bare_pair_forces(p.pos, p.vel, p.omega, p.radius, p.material, pairs.i, pairs.j, es_a, flags_a, n, Fa, Ta,
                             P, dt, acc_a, True, True, True, True, True)
    scale = np.abs(Fn).max()
    np.testing.assert_allclose(Fa, Fn, rtol=1e-12, atol=1e-12 * scale)
    np.testing.assert_allclose(Ta, Tn, rtol=1e-12, atol=1e-12 * scale * 1e-3)
    np.testing.assert_allclose(es_a[:n], pairs.es[:n], rtol=1e-12, atol=1e-15)
    assert np.array_equal(flags_a[:n], pairs.flags[:n])
    assert acc_n[kernel.DISS] > 0.0
    np.testing.assert_allclose(acc_a[0], acc_n[kernel.DISS], rtol=1e-10)


def test_ceiling_times_the_scenes_own_contacts():
    """measure() times the pair list of the state it is given and counts its touching pairs right."""
    sim = Simulation(_cluster())
    pos0, vel0, es0 = sim.particles.pos.copy(), sim.particles.vel.copy(), sim.pairs.es.copy()
    out = ceiling.measure(sim, steps=5, reps=3)
    p, n = sim.particles, int(sim.pairs.n[0])
    d = np.hypot(*(p.pos[sim.pairs.j[:n]] - p.pos[sim.pairs.i[:n]]).T)
    assert out["pairs"] == n and out["n"] == len(p.pos)
    assert out["touching"] == int(np.count_nonzero(d < p.radius[sim.pairs.i[:n]] + p.radius[sim.pairs.j[:n]]))
    assert out["native_us_per_step"] > 0.0 and out["bare_us_per_step"] > 0.0
    # the state itself is left as it was (the timings ran on copies)
    assert np.array_equal(p.pos, pos0) and np.array_equal(p.vel, vel0) and np.array_equal(sim.pairs.es, es0)


@pytest.mark.parametrize("tool", ["benchmarks.ceiling", "benchmarks.ablation"])
def test_ceiling_command_refuses_what_it_cannot_compare(tmp_path, tool):
    """One line naming the file, exit 2, before any run: a missing file, a scene with rolling resistance."""
    root = Path(__file__).resolve().parents[1]
    for scene, expected in ((tmp_path / "missing.yaml", "no such scene file"),
                            (root / "scenes" / "small" / "rolling_root12_v04.yaml", "laws: rolling_resistance")):
        p = subprocess.run([sys.executable, "-m", tool, str(scene)], capture_output=True,
                           text=True, cwd=root)
        assert p.returncode == 2, p.stderr
        lines = p.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith(f"error: {scene}") and expected in lines[0], p.stderr
        assert p.stdout == ""


def _cluster3(n=64, seed=4):
    """Spheres of mixed radii in a loose 4 x 4 x 4 grid, pushed together so that part of the pairs in
    the list touch, with random velocities and spins (one material, a normal dashpot only)."""
    from native_model import scene_from_dict
    rng = np.random.default_rng(seed)
    soil = dict(SOIL, eta_n=0.02)
    parts = []
    for k in range(n):
        r = 1e-3 * (1.0 + 0.3 * rng.random())
        x, y, z = (2.1e-3 * c + 2e-4 * rng.random() for c in (k % 4, (k // 4) % 4, k // 16))
        parts.append({"x": x, "y": y, "z": z, "r": r, "material": "soil",
                      "vx": 0.05 * rng.standard_normal(), "vy": 0.05 * rng.standard_normal(),
                      "vz": 0.05 * rng.standard_normal(), "omega": list(20.0 * rng.standard_normal(3))})
    d = {"name": "cluster3", "dimensions": 3, "gravity": [0.0, 0.0, -9.81], "time": {"dt": 1e-6, "duration": 1e-5},
         "output": {"every": 1e-5}, "materials": {"soil": soil, "wall": dict(SOIL)}, "particles": parts,
         "checks": {"initial_overlap_tolerance": 1.0}}
    return scene_from_dict(d, source="<cluster3>")


def test_bare_3d_kernel_gives_the_engines_forces():
    """benchmarks/ceiling3d's bare sphere kernel computes what the engine's 3D pair pass does with the
    same conventions (radii as arms, no tangential dashpot, loaded springs, one material): its timing
    bounds the engine's own problem."""
    from benchmarks import ceiling3d
    from native_model import Simulation3D, kernel3d
    from native_model.kernel3d.pairs import pair_forces3
    sim = Simulation3D(_cluster3())
    p, pairs, P = sim.particles, sim.pairs, sim.P
    n = int(pairs.n[0])
    rng = np.random.default_rng(6)
    d = np.linalg.norm(p.pos[pairs.j[:n]] - p.pos[pairs.i[:n]], axis=1)
    touching = d < p.radius[pairs.i[:n]] + p.radius[pairs.j[:n]]
    assert 10 < touching.sum() < n
    # springs already loaded (some beyond the slider, not in the tangent plane) and marked touching
    pairs.es[:n] = np.where(touching[:, None], 0.05 * rng.standard_normal((n, 3)), 0.0)
    pairs.flags[:n] = np.where(touching, TOUCHING, 0)
    es_bare = pairs.es.copy()
    dt = 1e-6
    Fn, Tn, FCn = np.zeros_like(p.force), np.zeros_like(p.torque), np.zeros_like(p.fcontact)
    pair_forces3(p, pairs, P, dt, False, False, False, False, False, False, False, np.zeros(4),
                 np.zeros(kernel3d.NMEAS), Fn, Tn, FCn, Fn, Tn, FCn, p.pos.shape[0], 0, n)
    Fb, Tb = np.zeros_like(p.force), np.zeros_like(p.torque)
    ceiling3d.bare_pair_forces3(p.pos, p.vel, p.omega, p.radius, pairs.i, pairs.j, es_bare, n, Fb, Tb, P, dt)
    scale = np.abs(Fn).max()
    assert scale > 0.0
    np.testing.assert_allclose(Fb, Fn, rtol=1e-12, atol=1e-12 * scale)
    np.testing.assert_allclose(Tb, Tn, rtol=1e-12, atol=1e-12 * scale * 1e-3)
    np.testing.assert_allclose(es_bare[:n], pairs.es[:n], rtol=1e-12, atol=1e-15)


def test_3d_ceiling_times_the_scenes_own_contacts():
    """measure3() times the pair list of the state it is given, counts its touching pairs right and
    leaves the state as it was; a 2D scene is one error line, exit 2."""
    from benchmarks import ceiling3d
    from native_model import Simulation3D
    sim = Simulation3D(_cluster3())
    pos0, es0 = sim.particles.pos.copy(), sim.pairs.es.copy()
    out = ceiling3d.measure3(sim, steps=3, reps=2)
    p, n = sim.particles, int(sim.pairs.n[0])
    d = np.linalg.norm(p.pos[sim.pairs.j[:n]] - p.pos[sim.pairs.i[:n]], axis=1)
    assert out["pairs"] == n and out["n"] == len(p.pos)
    assert out["touching"] == int(np.count_nonzero(d < p.radius[sim.pairs.i[:n]] + p.radius[sim.pairs.j[:n]]))
    assert out["native_us_per_step"] > 0.0 and out["bare_us_per_step"] > 0.0
    assert np.array_equal(p.pos, pos0) and np.array_equal(sim.pairs.es, es0)
    root = Path(__file__).resolve().parents[1]
    scene = root / "scenes" / "small" / "cut_no_tension.yaml"
    r = subprocess.run([sys.executable, "-m", "benchmarks.ceiling3d", str(scene)], capture_output=True, text=True,
                       cwd=root)
    assert r.returncode == 2 and r.stderr.strip().startswith(f"error: {scene}: dimensions") and r.stdout == ""
