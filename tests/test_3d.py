"""The 3D engine (spheres, planes, mesh triangles) against analytic answers, and 2D inside 3D.

Axes: x along the cut, y across, z up; a 2D scene is the x-z plane of a 3D one (its y is z and
its spin omega is -omega_y).  Tolerances are stated at each assertion; the answers are those of
rigid bodies with the linear laws (as tests/test_impacts.py for 2D).
"""
import math
import struct

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from pathlib import Path

from native_model import SceneError, Simulation, Simulation3D, load_scene, scene_from_dict
from native_model.scene import parse_yaml

ROOT = Path(__file__).resolve().parents[1]

R, RHO = 1e-3, 2650.0
M = 4.0 / 3.0 * math.pi * R ** 3 * RHO
I = 0.4 * M * R * R
FLOOR = {"kind": "plane", "point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0], "material": "wall"}


def mats(kn=1200.0, ks=300.0, eta_n=0.0, eta_s=0.0, mu=0.3, **soil):
    m = {"kn": kn, "ks": ks, "eta_n": eta_n, "eta_s": eta_s, "mu": mu}
    return {"soil": {"density": RHO, **m, **soil}, "wall": dict(m)}


def scene3(particles, materials, walls=(), dt=1e-6, duration=1e-3, every=None, gravity=(0.0, 0.0, 0.0), **extra):
    d = {"name": "t3", "dimensions": 3, "gravity": list(gravity), "time": {"dt": dt, "duration": duration},
         "output": {"every": every or duration}, "materials": materials, "particles": list(particles),
         "walls": list(walls), "checks": {"initial_overlap_tolerance": 0.05},
         "tangential": {"arm": "contact_point", "slider_limits": "spring"}}
    d.update(extra)
    return scene_from_dict(d, source="<test3d>")


def run3(sc):
    sim = Simulation3D(sc)
    return sim, sim.run()


def clipped_restitution(zeta):
    theta = math.pi - 2.0 * math.asin(zeta)
    return math.exp(-zeta * theta / math.sqrt(1.0 - zeta * zeta))


# ---------------------------------------------------------------- impacts on a plane
@pytest.mark.parametrize("zeta", [0.0, 0.3, 0.6])
def test_damped_normal_impact_on_a_plane_restitution(zeta):
    kn, v = 1200.0, 0.05
    tc = math.pi * math.sqrt(M / kn)
    sc = scene3([{"x": 0, "y": 0, "z": R + 1e-7, "r": R, "material": "soil", "vz": -v}],
                mats(kn=kn, eta_n=2 * zeta * math.sqrt(kn * M)), [FLOOR], dt=tc / 2000, duration=1.6 * tc)
    sim, res = run3(sc)
    # the no-tension joint: e = exp(-zeta theta / sqrt(1 - zeta^2)), theta = pi - 2 asin(zeta); 0.5 %
    assert sim.vsync[0, 2] / v == pytest.approx(clipped_restitution(zeta), rel=5e-3)
    assert np.abs(sim.vsync[0, [0, 1, 3, 4, 5]]).max() == 0.0


@pytest.mark.parametrize("direction", [0.0, 30.0, 135.0])
def test_oblique_impact_sliding_regime_chung_ooi_test_4(direction):
    """Gross sliding through the whole contact: the tangential impulse is mu J_n (J_n = 2 m v_n
    without damping), along the tangential velocity wherever it points in the plane."""
    mu, vn, vt = 0.3, 0.05, 0.25
    c, s = math.cos(math.radians(direction)), math.sin(math.radians(direction))
    tc = math.pi * math.sqrt(M / 1200.0)
    sc = scene3([{"x": 0, "y": 0, "z": R + 1e-7, "r": R, "material": "soil", "vx": vt * c, "vy": vt * s,
                  "vz": -vn}], mats(mu=mu), [FLOOR], dt=tc / 400, duration=1.6 * tc)
    sim, _ = run3(sc)
    jt = mu * 2 * M * vn
    v = sim.vsync[0]
    # rigid-body answers; the contact-point arm r - overlap/2 moves the spin by ~overlap/2r: 0.5 %
    assert v[0] == pytest.approx((vt - jt / M) * c, rel=5e-3, abs=1e-9)
    assert v[1] == pytest.approx((vt - jt / M) * s, rel=5e-3, abs=1e-9)
    assert v[2] == pytest.approx(vn, rel=1e-3)
    # the spin: (0, 0, -r) x (-jt t) / I  ->  r jt / I about (-s, c, 0)
    w = R * jt / I
    assert v[3] == pytest.approx(-w * s, rel=5e-3, abs=1e-6)
    assert v[4] == pytest.approx(w * c, rel=5e-3, abs=1e-6)
    assert abs(v[5]) < 1e-9


def test_oblique_impact_sticking_regime_reverses_the_contact_point_velocity():
    """With k_s / m_t = k_n / m_n (m_t = m / 3.5 for a sphere) and no slip, the contact point's
    tangential velocity reverses exactly (Chung and Ooi's sticking limit)."""
    vn, vt = 0.05, 0.025
    tc = math.pi * math.sqrt(M / 1200.0)
    sc = scene3([{"x": 0, "y": 0, "z": R + 1e-7, "r": R, "material": "soil", "vx": vt, "vz": -vn}],
                mats(ks=1200.0 / 3.5, mu=1e6), [FLOOR], dt=tc / 400, duration=1.6 * tc)
    sim, _ = run3(sc)
    v = sim.vsync[0]
    assert v[0] == pytest.approx(vt * (1 - 2 / 3.5), rel=1e-2)
    assert v[4] == pytest.approx(2 * vt / 3.5 * M * R / I, rel=1e-2)


def test_a_sliding_sphere_rolls_at_five_sevenths_and_slides_the_analytic_distance():
    kn, mu, v0, g, T = 1e4, 0.3, 0.2, 9.81, 0.03
    m = mats(kn=kn, ks=kn / 4, eta_n=2 * 0.5 * math.sqrt(kn * M), mu=mu)
    for v in m.values():
        v["eta_s"] = 2 * 0.5 * math.sqrt(kn / 4 * M / 3.5)
    sc = scene3([{"x": 0, "y": 0, "z": R - M * g / kn, "r": R, "material": "soil", "vx": v0}], m, [FLOOR],
                dt=2e-6, duration=T, gravity=(0, 0, -g))
    sim, _ = run3(sc)
    t_r = 2 * v0 / (7 * mu * g)
    dx = v0 * t_r - 0.5 * mu * g * t_r ** 2 + v0 * 5 / 7 * (T - t_r)
    assert sim.vsync[0, 0] == pytest.approx(v0 * 5 / 7, rel=5e-3)
    assert sim.vsync[0, 4] * R == pytest.approx(v0 * 5 / 7, rel=5e-3)       # rolling: v = omega_y r
    assert sim.particles.pos[0, 0] == pytest.approx(dx, rel=5e-3)


# ---------------------------------------------------------------- links, rest, energy
@pytest.mark.parametrize("axis", [(1.0, 0.0, 0.0), (0.3, -0.5, 0.8)])
def test_a_linked_pair_oscillates_at_sqrt_kt_over_m_eff(axis):
    kt, cd = 800.0, 0.125
    m_eff = M / 2
    w = math.sqrt(kt / m_eff)
    v = 0.3 * (cd * 2 * R) * w         # the stretch reaches 30 % of the reach
    n = np.array(axis) / np.linalg.norm(axis)
    dt = 1e-6
    parts = [{"x": float(-R * n[0]), "y": float(-R * n[1]), "z": float(-R * n[2]), "r": R, "material": "soil",
              "vx": float(-v / 2 * n[0]), "vy": float(-v / 2 * n[1]), "vz": float(-v / 2 * n[2])},
             {"x": float(R * n[0]), "y": float(R * n[1]), "z": float(R * n[2]), "r": R, "material": "soil",
              "vx": float(v / 2 * n[0]), "vy": float(v / 2 * n[1]), "vz": float(v / 2 * n[2])}]
    # overlapped by a hair: linked at the first step
    parts[0]["x"] += 1e-9 * n[0]
    parts[0]["y"] += 1e-9 * n[1]
    parts[0]["z"] += 1e-9 * n[2]
    # a rolling spring too weak to matter (no spin here): the run shares the links-and-rolling step
    # loop the energy-budget and thread tests compile, one compile fewer for the suite
    sc = scene3(parts, mats(kt=kt, cd=cd, kr=1e-12, mu_r=1e-6), dt=dt, duration=1.2 * math.pi / w)
    sim = Simulation3D(sc)
    seps = []
    for _ in range(int(1.2 * math.pi / w / dt)):
        sim.advance(1)
        p = sim.particles.pos
        seps.append(np.linalg.norm(p[1] - p[0]) - 2 * R)
    seps = np.array(seps)
    # apart for half the link's period, pi / sqrt(k_t / m_eff) (1 %); its amplitude v / w (1 %)
    assert np.count_nonzero(seps > 0) * dt == pytest.approx(math.pi / w, rel=1e-2)
    assert seps.max() == pytest.approx(v / w, rel=1e-2)
    assert sim.links()[0].size == 1


def _rest(walls, z0, kn=1e4, tmp=None):
    g = 9.81
    m = mats(kn=kn, ks=kn / 4, eta_n=2 * 0.7 * math.sqrt(kn * M), eta_s=2 * 0.7 * math.sqrt(kn / 4 * M / 3.5))
    sc = scene3([{"x": 0.0, "y": 0.0, "z": z0, "r": R, "material": "soil"}], m, walls, dt=2e-6, duration=0.02,
                gravity=(0, 0, -g))
    sim, res = run3(sc)
    return sim, res, M * g / kn


def test_a_sphere_at_rest_on_a_plane_overlaps_m_g_over_kn():
    sim, res, expect = _rest([FLOOR], R)
    assert R - sim.particles.pos[0, 2] == pytest.approx(expect, rel=1e-6)
    assert res.timeseries["n_contacts"][-1] == 1
    # the plane carries the weight (1e-6)
    assert res.timeseries["wall0_fz"][-1] == pytest.approx(-M * 9.81, rel=1e-6)


def test_an_elastic_cloud_keeps_its_energy():
    """Frictionless, undamped spheres in a box of six planes: kinetic + elastic energy constant
    (leapfrog with linear springs: the error is O(dt^2) and does not drift; 1e-3 here)."""
    rng = np.random.default_rng(3)
    L = 0.012
    walls = [{"kind": "plane", "point": p, "normal": nrm, "material": "wall"}
             for p, nrm in (([0, 0, 0], [0, 0, 1]), ([0, 0, L], [0, 0, -1]), ([0, 0, 0], [1, 0, 0]),
                            ([L, 0, 0], [-1, 0, 0]), ([0, 0, 0], [0, 1, 0]), ([0, L, 0], [0, -1, 0]))]
    grid = np.array([[x, y, z] for x in range(3) for y in range(3) for z in range(3)], float)
    parts = [{"x": float(0.002 + 0.004 * a), "y": float(0.002 + 0.004 * b), "z": float(0.002 + 0.004 * c),
              "r": R, "material": "soil", "vx": float(u), "vy": float(v), "vz": float(w)}
             for (a, b, c), (u, v, w) in zip(grid, rng.normal(0, 0.2, (27, 3)))]
    tc = math.pi * math.sqrt(M / 2 / 1200.0)
    sc = scene3(parts, mats(mu=0.0), walls, dt=tc / 100, duration=0.05, every=0.05 / 50)
    sim, res = run3(sc)
    ts = res.timeseries
    e = ts["kinetic_energy"] + ts["elastic_energy"]
    assert ts["n_contacts"].max() > 0 and sim.ctrl[1] > 1          # they met, and the lists were rebuilt
    assert np.abs(e / e[0] - 1).max() < 1e-3


def test_the_energy_budget_closes_with_friction_damping_and_rolling():
    rng = np.random.default_rng(5)
    parts = [{"x": float(x), "y": float(y), "z": float(z), "r": R, "material": "soil",
              "vx": float(u), "vy": float(v), "vz": float(w)}
             for (x, y, z), (u, v, w) in zip(rng.uniform(0.001, 0.009, (30, 3)) * [1, 1, 3],
                                             rng.normal(0, 0.1, (30, 3)))]
    # drop any that start overlapped
    keep = []
    for p in parts:
        if all(math.dist((p["x"], p["y"], p["z"]), (q["x"], q["y"], q["z"])) > 2.05 * R for q in keep):
            keep.append(p)
    walls = [{"kind": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "material": "wall"},
             {"kind": "plane", "point": [0, 0, 0], "normal": [1, 0, 0], "material": "wall"},
             {"kind": "plane", "point": [0.01, 0, 0], "normal": [-1, 0, 0], "material": "wall"},
             {"kind": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "wall"},
             {"kind": "plane", "point": [0, 0.01, 0], "normal": [0, -1, 0], "material": "wall"}]
    m = mats(kn=1e4, ks=2.5e3, eta_n=0.05, eta_s=0.02, mu=0.5, kr=1e-6, mu_r=0.1, kt=500.0, cd=0.1)
    m["wall"].update(kr=1e-6, mu_r=0.1)
    sc = scene3(keep, m, walls, dt=5e-6, duration=0.05, every=0.001, gravity=(0, 0, -9.81))
    sim, res = run3(sc)
    ts = res.timeseries
    total = (ts["kinetic_energy"] + ts["elastic_energy"] + ts["potential_energy"] + ts["dissipated_energy"]
             - ts["external_work"])
    scale = np.abs(ts["potential_energy"] - ts["potential_energy"][0]).max() + ts["kinetic_energy"][0]
    assert ts["n_links"].max() > 0 and ts["dissipated_energy"][-1] > 0.1 * scale
    # the budget closes to 1 % of the energy that moved
    assert np.abs(total - total[0]).max() < 1e-2 * scale


# ---------------------------------------------------------------- 2D inside 3D, the shipped scenes
EXPECTED = yaml.safe_load(open(ROOT / "scenes/verification3d/expected.yaml"))


@pytest.mark.parametrize("name", ["normal_damped", "oblique_sliding", "oblique_sticking", "rolling", "two_disks"])
def test_a_2d_scene_laid_in_the_x_z_plane_gives_the_2d_result(name):
    """scenes/verification3d/NAME.yaml is scenes/verification/NAME.yaml laid in the x-z plane
    (make_verification3d.as_3d): the same final state, the same rows, to round-off."""
    sim2 = Simulation(load_scene(ROOT / f"scenes/verification/{name}.yaml"))
    r2 = sim2.run()
    sim3 = Simulation3D(load_scene(ROOT / f"scenes/verification3d/{name}.yaml"))
    r3 = sim3.run()
    v2, v3 = sim2.vsync, sim3.vsync
    # round-off: the 3D sums carry zeros and a normalisation the 2D ones do not (1e-9 relative)
    tol = dict(rel=1e-9, abs=1e-12 * max(np.abs(v2).max(), 1.0))
    assert v3[:, 0] == pytest.approx(v2[:, 0], **tol)
    assert v3[:, 2] == pytest.approx(v2[:, 1], **tol)
    assert -v3[:, 4] == pytest.approx(v2[:, 2], rel=1e-9, abs=1e-9 * max(np.abs(v2[:, 2]).max(), 1.0))
    assert np.abs(v3[:, [1, 3, 5]]).max() == 0.0
    assert sim3.particles.pos[:, [0, 2]] == pytest.approx(sim2.particles.pos, rel=1e-9, abs=1e-15)
    for c in ("kinetic_energy", "elastic_energy", "dissipated_energy", "n_contacts", "n_links"):
        assert r3.timeseries[c] == pytest.approx(r2.timeseries[c], rel=1e-8, abs=1e-18)
    if name in EXPECTED:           # and the analytic answer (the 2D tests' tolerance: 1 %)
        e = EXPECTED[name]
        for k, col in (("vx", 0), ("vz", 2), ("wy", 4)):
            assert v3[0, col] == pytest.approx(e[k], rel=1e-2, abs=1e-2 * max(abs(e["vx"]), abs(e["vz"])) / R
                                               if k == "wy" else 1e-2 * max(abs(e["vx"]), abs(e["vz"])))


def test_the_cli_runs_a_3d_scene_into_the_result_layout(tmp_path):
    """python -m native_model run on the shipped mesh scene: final.csv with x, y, z and the spins,
    timeseries.csv with the mesh's three force components, meta.json ok; the sphere rests at
    m g / k_n on the joint of the two triangles, touching once."""
    import json
    import subprocess
    import sys
    import pandas as pd
    out = tmp_path / "rest"
    p = subprocess.run([sys.executable, "-m", "native_model", "run", "scenes/verification3d/rest_on_mesh.yaml",
                        "--out", str(out), "--quiet"], cwd=ROOT, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    meta = json.loads((out / "meta.json").read_text())
    assert meta["status"] == "ok" and meta["dimensions"] == 3
    final = pd.read_csv(out / "final.csv")
    assert list(final.columns) == ["id", "material", "x", "y", "z", "r", "vx", "vy", "vz", "wx", "wy", "wz", "fixed"]
    ts = pd.read_csv(out / "timeseries.csv")
    assert {"wall0_fx", "wall0_fy", "wall0_fz"} <= set(ts.columns)
    e = EXPECTED["rest_on_mesh"]
    assert ts["n_contacts"].max() == e["n_contacts"]
    # snapshots: none asked for, none written; links.csv (no links here) has its header
    assert not (out / "snapshots").exists() and (out / "links.csv").read_text() == "i,j,force\n"
    assert R - final["z"][0] == pytest.approx(e["overlap"], rel=1e-6)
    assert ts["wall0_fz"].iloc[-1] == pytest.approx(-M * 9.81, rel=1e-6)


# ---------------------------------------------------------------- bad input: one line, exit 2
BAD = [
    ({"particles": [{"x": 0, "y": 0, "r": R, "material": "soil"}]}, "particles[0].z", "missing"),
    ({"walls": [{"from": [0, 0], "to": [1, 0], "material": "wall"}]}, "walls[0]", "2D segment"),
    ({"walls": [{"kind": "plane", "point": [0, 0, 0], "normal": [0, 0, 0], "material": "wall"}]},
     "walls[0].normal", "zero length"),
    ({"walls": [{"kind": "mesh", "file": "no_such.stl", "material": "wall"}]}, "walls[0].file", "does not exist"),
    ({"gravity": [0, -9.81]}, "gravity", "2D pair"),
    ({"particles": [{"x": 0, "y": 0, "z": 0.002, "r": R, "material": "soil", "omega": 3.0}]},
     "particles[0].omega", "2D spin"),
    ({"roots": {"material": "soil", "diameter": 0.004, "spacing": 0.012}}, "roots", "needs a block"),
    ({"block": {"packing": "hex", "size": [0.01, 0.01, 0.01], "radius": R, "material": "soil"}}, "block.packing",
     "not a 3D packing"),
]


@pytest.mark.parametrize("change,key,words", BAD, ids=[b[1] for b in BAD])
def test_bad_3d_input_names_the_key(change, key, words):
    d = {"name": "t3", "dimensions": 3, "time": {"dt": 1e-6, "duration": 1e-4}, "output": {"every": 1e-4},
         "materials": mats(), "particles": [{"x": 0, "y": 0, "z": 0.002, "r": R, "material": "soil"}]}
    d.update(change)
    with pytest.raises(SceneError) as e:
        scene_from_dict(d, source="s.yaml")
    assert key in str(e.value) and words in str(e.value) and "\n" not in str(e.value)


def test_a_degenerate_mesh_triangle_is_refused(tmp_path):
    import meshio
    pts = np.array([[0, 0, 0], [1e-3, 0, 0], [2e-3, 0, 0], [0, 1e-3, 0]], float)
    meshio.write_points_cells(str(tmp_path / "bad.stl"), pts, [("triangle", np.array([[0, 1, 3], [0, 1, 2]]))],
                              file_format="stl")
    d = {"name": "t3", "dimensions": 3, "time": {"dt": 1e-6, "duration": 1e-4}, "output": {"every": 1e-4},
         "materials": mats(), "particles": [{"x": 0, "y": 0, "z": 0.002, "r": R, "material": "soil"}],
         "walls": [{"kind": "mesh", "file": "bad.stl", "material": "wall"}]}
    with pytest.raises(SceneError, match=r"triangle 1 of bad.stl is degenerate"):
        scene_from_dict(d, source=str(tmp_path / "s.yaml"))


@pytest.mark.parametrize("part,key", [({"z": 0.0}, "particles[0].z"), ({"omega": [0, 1, 0]}, "particles[0].omega")])
def test_a_3d_key_in_a_2d_scene_names_dimensions(part, key):
    d = {"name": "t", "mass": {"model": "sphere"}, "time": {"dt": 1e-6, "duration": 1e-4}, "output": {"every": 1e-4},
         "materials": mats(), "particles": [{"x": 0, "y": 0, "r": R, "material": "soil", **part}]}
    with pytest.raises(SceneError, match="dimensions: 3") as e:
        scene_from_dict(d, source="s.yaml")
    assert key in str(e.value)


# ---------------------------------------------------------------- threads
def _cloud(n_side=5, seed=2):
    rng = np.random.default_rng(seed)
    parts = []
    for a in range(n_side):
        for b in range(n_side):
            for c in range(n_side):
                u, v, w = rng.normal(0, 0.05, 3)
                parts.append({"x": 2.05 * R * a, "y": 2.05 * R * b, "z": 2.05 * R * c + R, "r": R, "material": "soil",
                              "vx": float(u), "vy": float(v), "vz": float(w)})
    m = mats(kn=1e4, ks=2.5e3, eta_n=0.05, eta_s=0.02, mu=0.5, kr=1e-6, mu_r=0.1, kt=500.0, cd=0.1)
    return scene3(parts, m, [FLOOR], dt=5e-6, duration=0.01, every=0.001, gravity=(0, 0, -9.81))


def test_threads_give_the_same_bits_run_after_run_and_the_serial_physics():
    """Two threads: the blocks' sums are added in block order, so a rerun gives the same bits; the
    sums' order differs from one thread's, so the state agrees with it to round-off, which the
    collisions amplify (measured: 0 after 500 steps, 8e-17 m after 1000, 4e-9 m after 2000): held
    to 1e-9 of a radius after 1000 steps."""
    runs = []
    for threads in (2, 2, 1):
        sc = _cloud()
        sc.duration = 0.005
        sim = Simulation3D(sc, threads=threads)
        res = sim.run()
        runs.append((sim.particles.pos.copy(), sim.vsync.copy(), res.timeseries["elastic_energy"]))
    assert np.array_equal(runs[0][0], runs[1][0]) and np.array_equal(runs[0][1], runs[1][1])
    assert np.array_equal(runs[0][2], runs[1][2])
    assert runs[0][0] == pytest.approx(runs[2][0], rel=0, abs=1e-9 * R)
    assert runs[0][2] == pytest.approx(runs[2][2], rel=1e-6)
    assert runs[0][2].max() > 0                  # the cloud's elements did touch


def test_the_example_scene_of_docs_three_d_runs():
    """The YAML block of docs/three_d.md is a valid 3D scene (its mesh is the shipped floor.stl) and
    runs: the sphere settles on the plane and the moving floor (both at z = 0) drags it along x."""
    text = (ROOT / "docs/three_d.md").read_text()
    block = text.split("```yaml\n", 1)[1].split("```", 1)[0]
    d = parse_yaml(block, "docs/three_d.md")
    sim = Simulation3D(scene_from_dict(d, source=str(ROOT / "scenes/verification3d/docs_example.yaml")))
    res = sim.run()
    assert res.status == "ok" and res.timeseries["n_contacts"][-1] == 2
    assert sim.vsync[0, 0] > 0.0                      # the mesh moving at +0.1 m/s pulls the sphere along


# ---------------------------------------------------------------- step 1: a new contact's share, branch-free
@settings(max_examples=2000, deadline=None)
@given(first_touch=st.booleans(), overlap=st.one_of(st.just(0.0), st.floats(0.0, 1e-3)),
       v_n=st.one_of(st.just(0.0), st.floats(-10.0, 10.0)), dt=st.floats(1e-9, 1e-4),
       v=st.floats(-10.0, 10.0))
def test_first_touch_share_gives_the_branch_s_bits(first_touch, overlap, v_n, dt, v):
    """kernel/contact.first_touch_share (a division for every contact, the share chosen by a
    select) against the branch it replaced, written out here: the tangential rate a new contact
    loads its spring with is the same float, bit for bit, on both sides of v_n dt = overlap, at a
    zero overlap (no division by zero) and a receding or resting contact."""
    from native_model.kernel.contact import first_touch_share
    want = v * (overlap / (v_n * dt)) if first_touch and v_n * dt > overlap else v
    got = v * first_touch_share(first_touch, overlap, v_n, dt)
    assert struct.pack("<d", got) == struct.pack("<d", want)


# ---------------------------------------------------------------- the spring turned into the tangent plane
@pytest.mark.parametrize("turn", [1e-9, 1e-6, 3e-3, 0.01, 0.3, 1.5])
def test_tangent_history_keeps_the_magnitude_and_drops_the_normal_part(turn):
    """kernel/contact.tangent_history (the series for small turns, the square root past them)
    against the rotate-and-rescale written out with numpy: the spring of a contact whose normal
    turned by ``turn`` rad comes out tangential with its magnitude, to 4 ulp (times the rescale)."""
    from native_model.kernel.contact import tangent_history
    rng = np.random.default_rng(7)
    for _ in range(50):
        n0 = rng.normal(size=3)
        n0 /= np.linalg.norm(n0)
        e = np.cross(n0, rng.normal(size=3)) * 0.37            # tangential to the old normal
        axis = np.cross(n0, rng.normal(size=3))
        axis /= np.linalg.norm(axis)
        n = n0 * math.cos(turn) + np.cross(axis, n0) * math.sin(turn)
        n /= np.linalg.norm(n)
        t = e - (e @ n) * n
        want = t * np.linalg.norm(e) / np.linalg.norm(t)
        got = np.array(tangent_history(*e, *n))
        tol = 4 * np.finfo(float).eps * np.linalg.norm(e) * np.linalg.norm(e) / np.linalg.norm(t)
        assert np.allclose(got, want, rtol=0, atol=tol)
        assert abs(got @ n) <= tol


# ---------------------------------------------------------------- the one-contact bounds (3D probes)
@pytest.mark.parametrize("kind,q", [("wall normal", 0.0), ("wall normal", 1.0), ("wall tangential + rotation", 0.3),
                                    ("pair, contact + link", 0.0), ("Maxwell link", math.inf),
                                    ("Maxwell link", 1.0)])
def test_a_3d_contact_blows_up_at_its_predicted_bound(kind, q):
    """The one-contact bounds carry over to spheres: each 3D probe (benchmarks/probes3d.py, the 2D
    probes' contacts for a sphere, the pair along a skew axis) blows up within 10 % of its bound;
    a damped Maxwell link later (it goes slack as the oscillation grows, which clips the growth:
    1.14 of the bound at tau = h0 in 2D, tests/test_stability.py), never before."""
    from benchmarks.probes import threshold
    from benchmarks.probes3d import PROBES
    stable, bound = PROBES[kind](q)
    observed = threshold(stable, bound)
    if kind == "Maxwell link" and math.isfinite(q):
        assert 0.9 <= observed <= 1.5
    else:
        assert observed == pytest.approx(1.0, abs=0.1)


def test_the_tangential_probe_sees_a_bounded_step_to_step_oscillation():
    """An undamped sphere stuck on a plane at 1.2x its tangential bound oscillates from step to step
    until the slider caps the spring, then stays bounded at some 1e5 m/s with the energy budget
    level: the engine runs it to the end (status ok: its budget cannot see this mode), the probe
    calls it unstable by its speed."""
    from benchmarks import probes3d as P
    stable, bound = P.wall_tangential(0.0)
    assert stable(0.9 * bound)
    assert not stable(1.2 * bound)
    sim = P.resting_sphere(12000.0, 12000.0, 0.0, 0.0, 1e9, P.TANGENTIAL_NUDGE, 1.2 * bound)
    assert sim.run().status == "ok"
    assert np.abs(sim.particles.vel).max() > 1e3


# ---------------------------------------------------------------- the assembly bound (FCC)
@pytest.mark.parametrize("damping", [0.0, 1.0])
def test_a_packed_fcc_block_blows_up_just_above_the_fcc_lattice_bound(damping):
    """stability.fcc_lattice_bound (the FCC lattice's plane waves, six degrees of freedom a sphere)
    against the blow-up of a squeezed FCC block with a fixed rim: stable at 0.98 of the bound,
    unstable at 1.25 of it; the one-contact bound is ~3x too optimistic here."""
    from native_model.stability import fcc_lattice_bound, spring_dashpot_bound
    from benchmarks.probes3d import fcc_grows, packed_fcc
    b = fcc_lattice_bound(1200.0, 300.0, 0.02 * damping, 0.01 * damping, M, 0.4 * M)
    assert spring_dashpot_bound(1200.0, 0.02 * damping, M) > 2.5 * b
    _, free = packed_fcc(damping, b)
    assert free > 50
    assert not fcc_grows(damping, 0.98 * b)
    assert fcc_grows(damping, 1.25 * b)


def test_a_3d_block_scene_is_bounded_by_its_fcc_lattice():
    """A 3D block (fcc, in a container of planes) gets the FCC bound: dt auto takes half of it, a dt
    between it and the one-contact bound is refused naming the lattice."""
    d = {"name": "blk", "dimensions": 3, "gravity": [0, 0, -9.81], "time": {"dt": "auto", "duration": 1e-3},
         "output": {"every": 1e-3}, "materials": mats(kn=1e4, ks=2.5e3, eta_n=0.05, eta_s=0.02, mu=0.5),
         "block": {"packing": "fcc", "size": [0.01, 0.008, 0.006], "radius": R, "material": "soil",
                   "container": {"material": "wall"}, "jitter": 0.02, "seed": 3}}
    sim = Simulation3D(scene_from_dict(d, "<blk>"))
    lat = [b for b in sim.bounds if b.kind == "lattice_fcc"]
    one = min(b.dt_bound for b in sim.bounds if not b.kind.startswith("lattice"))
    assert lat and sim.dt_bound == min(b.dt_bound for b in lat) < 0.5 * one
    assert sim.dt == pytest.approx(0.5 * sim.dt_bound, rel=1e-12)
    assert len(sim.scene.wall_names) == 5 and sim.scene.n_particles > 20
    res = sim.run()
    assert res.status == "ok" and res.timeseries["n_contacts"][-1] > 0
    d["time"]["dt"] = 0.5 * (sim.dt_bound + one)
    with pytest.raises(SceneError, match="packed FCC lattice"):
        Simulation3D(scene_from_dict(d, "<blk>"))


def test_3d_snapshots_open_in_pandas_and_meshio(tmp_path):
    """output.snapshot_every in a 3D scene: CSV and VTU snapshots at its multiples (the first row at
    or after each), the VTU's points the spheres' centres in 3D with their velocity vectors."""
    import meshio
    import pandas as pd
    d = parse_yaml((ROOT / "scenes/verification3d/rolling.yaml").read_text(), "rolling")
    d["output"] = {"every": d["time"]["duration"] / 40, "snapshot_every": d["time"]["duration"] / 4}
    sim = Simulation3D(scene_from_dict(d, "rolling"))
    sim.run(tmp_path / "r")
    snaps = tmp_path / "r" / "snapshots"
    idx = pd.read_csv(snaps / "index.csv")
    assert len(idx) == 5 and idx["t"].iloc[-1] == pytest.approx(d["time"]["duration"], rel=1e-6)
    last = pd.read_csv(snaps / "snap_0004.csv")
    mesh = meshio.read(snaps / "snap_0004.vtu")
    assert mesh.points[0] == pytest.approx(last[["x", "y", "z"]].iloc[0].to_numpy())
    assert mesh.point_data["velocity"][0] == pytest.approx(last[["vx", "vy", "vz"]].iloc[0].to_numpy())
    assert last["x"].iloc[0] == pytest.approx(sim.particles.pos[0, 0])
