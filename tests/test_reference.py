"""The Numba kernels against the slow plain-Python reference (tests/reference.py)."""
import math

import numpy as np
import pytest

from native_model import Simulation, scene_from_dict
from native_model.neighbors import build_pairs
from reference import Reference, brute_force_pairs


def random_scene(seed, n_side=6, relink=True, bond_shear=False, slider="spring_and_dashpot", arm="radius"):
    rng = np.random.default_rng(seed)
    r0 = 1e-3
    parts = []
    for a in range(n_side):
        for b in range(n_side):
            r = r0 * rng.uniform(0.8, 1.2)
            x = a * 2.0 * r0 * 0.98 + rng.uniform(-0.05, 0.05) * r0
            y = b * 2.0 * r0 * 0.98 + rng.uniform(-0.05, 0.05) * r0 + 1.3e-3
            p = {"x": float(x), "y": float(y), "r": float(r),
                 "material": "soil" if rng.random() < 0.7 else "root",
                 "vx": float(rng.normal(0, 0.3)), "vy": float(rng.normal(0, 0.3)),
                 "omega": float(rng.normal(0, 300.0))}
            if rng.random() < 0.08:
                p["fixed"] = True
            parts.append(p)
    mats = {
        "soil": {"density": 2650, "kn": 1200, "ks": 300, "eta_n": 0.05, "eta_s": 0.02, "mu": 0.3,
                 "kt": 800, "cd": 0.05},
        "root": {"density": 1000, "kn": 1300, "ks": 350, "eta_n": 0.04, "eta_s": 0.03, "mu": 0.6,
                 "kt": 12500, "eta_t": 0.5, "cd": 0.1, "ft_max": 0.2, "kr": 2e-4, "mu_r": 0.05},
        "wall": {"kn": 12000, "ks": 3000, "eta_n": 0.1, "eta_s": 0.05, "mu": 0.5, "kr": 1e-3, "mu_r": 0.1},
    }
    if bond_shear:      # bonds that also carry shear (YADE CohFrict's), one strength per material
        mats["soil"]["fs_max"] = 0.01
        mats["root"]["fs_max"] = 0.05
    walls = [{"from": [-0.002, 0.0], "to": [0.014, 0.0], "material": "wall"},
             {"from": [-0.0015, -0.001], "to": [-0.0015, 0.02], "material": "wall"}]
    d = {"name": f"random{seed}", "mass": {"model": "sphere"}, "gravity": [0.0, -9.81],
         "time": {"dt": 2e-6, "duration": 1e-3}, "output": {"every": 1e-3},
         "materials": mats, "particles": parts, "walls": walls,
         "links": {"relink": relink}, "tangential": {"slider_limits": slider, "arm": arm}, "checks": {"initial_overlap_tolerance": 0.6},
         "pairs": [{"materials": ["soil", "root"], "mu": 0.4}]}
    return scene_from_dict(d, "<random>")


@pytest.mark.parametrize("seed,relink,threads,shear,slider,arm", [
    (1, True, 1, False, "spring_and_dashpot", "radius"), (2, False, 1, False, "spring_and_dashpot", "radius"),
    (3, True, 1, False, "spring_and_dashpot", "radius"), (1, True, 2, False, "spring_and_dashpot", "radius"),
    (2, False, 2, False, "spring_and_dashpot", "radius"), (4, False, 1, True, "spring_and_dashpot", "radius"),
    (5, True, 1, True, "spring_and_dashpot", "radius"), (4, False, 2, True, "spring_and_dashpot", "radius"),
    (1, True, 1, False, "spring", "contact_point"), (4, False, 2, True, "spring", "contact_point")])
def test_kernel_matches_reference(seed, relink, threads, shear, slider, arm):
    sim = Simulation(random_scene(seed, relink=relink, bond_shear=shear, slider=slider, arm=arm),
                     threads=threads)
    assert ("bond_shear" in sim.scene.laws) == shear
    ref = Reference(sim)
    nsteps = 300
    for _ in range(nsteps):
        ref.step()
    assert sim._advance(nsteps)
    p = sim.particles
    scale_x = 1e-3
    assert np.allclose(p.pos, np.array(ref.pos), rtol=0, atol=1e-12 * scale_x * 1e3)
    assert np.allclose(p.vel, np.array(ref.vel), rtol=1e-9, atol=1e-12)
    assert np.allclose(p.omega, np.array(ref.om), rtol=1e-9, atol=1e-9)
    assert sim.acc[0] == pytest.approx(ref.dissipated, rel=1e-9, abs=1e-18)
    assert int(sim.acc[2]) == ref.n_broken
    # the test must have exercised the interesting branches
    assert ref.n_broken > 0 and ref.dissipated > 0
    if shear:   # bonds sheared off, and carried shear across D > r_i + r_j
        assert ref.n_sheared > 0 and ref.n_apart_shear > 0
    i, j, _ = sim.links()
    assert set(zip(i.tolist(), j.tolist())) == ref.bonded


@pytest.mark.parametrize("case", ["small_inside_large", "coincident", "centre_on_wall"])
def test_degenerate_contacts_stay_finite_and_match_the_reference(case):
    """D = 0: coincident centres take the normal +x instead of dividing by zero (a centre on a wall's
    line has no contact with it); a small element deep in a large one (contact-point arm r - overlap/2 < 0) gets the arm 0,
    never a negative one that turns its moment around.  Kernel and reference agree."""
    mats = {"soil": {"density": 2650, "kn": 1200, "ks": 300, "eta_n": 0.05, "eta_s": 0.02, "mu": 0.5},
            "wall": {"kn": 12000, "ks": 3000, "eta_n": 0.1, "eta_s": 0.05, "mu": 0.5}}
    big = {"x": 0.0, "y": 0.0, "r": 1e-3, "material": "soil", "fixed": True}
    small = {"x": 3e-4, "y": 0.0, "r": 2e-4, "material": "soil", "vy": 0.05, "omega": 200.0}
    parts, walls = [big, small], []
    if case == "centre_on_wall":
        parts = [{"x": 0.0, "y": 0.0, "r": 1e-3, "material": "soil", "vy": -0.01, "omega": 50.0}]
        walls = [{"from": [-0.01, 0.0], "to": [0.01, 0.0], "material": "wall"}]
    d = {"name": case, "mass": {"model": "sphere"}, "time": {"dt": 1e-7, "duration": 1e-5},
         "output": {"every": 1e-5}, "materials": mats, "particles": parts, "walls": walls,
         "tangential": {"arm": "contact_point"}, "checks": {"initial_overlap_tolerance": 10.0}}
    if case == "coincident":
        d["particles"][1].update(x=1e-9)       # moved onto the big one's centre below
    sim = Simulation(scene_from_dict(d, "<degenerate>"))
    if case == "coincident":
        sim.particles.pos[1] = sim.particles.pos[0]
    ref = Reference(sim)
    for _ in range(50):
        ref.step()
    assert sim._advance(50)
    p = sim.particles
    assert np.isfinite(p.pos).all() and np.isfinite(p.vel).all() and np.isfinite(p.omega).all()
    assert np.allclose(p.pos, np.array(ref.pos), rtol=0, atol=1e-15)
    assert np.allclose(p.vel, np.array(ref.vel), rtol=1e-9, atol=1e-12)
    assert np.allclose(p.omega, np.array(ref.om), rtol=1e-9, atol=1e-9)
    if case == "small_inside_large":
        # arm 0: the tangential force turns the small element no more (its spin stays as given, to
        # rounding), where the negative arm r - h = -0.25 mm would have driven it the other way
        assert p.omega[1] == pytest.approx(200.0, rel=1e-12)


@pytest.mark.parametrize("seed,sizes", [(4, "uniform"), (5, "uniform"), (6, "roots"), (7, "roots"),
                                        (8, "equal"), (9, "scattered"), (10, "crowded")])
def test_neighbour_search_finds_the_brute_force_pairs(seed, sizes):
    rng = np.random.default_rng(seed)
    n = 400
    pos = rng.uniform(0, 0.05, size=(n, 2))
    pos[:50] = rng.uniform(0, 0.004, size=(50, 2))      # a dense corner
    if sizes == "crowded":      # ~100 pairs an element: more than the scan's first buffers hold
        pos = rng.uniform(0, 0.008, size=(n, 2))
    if sizes == "uniform":
        radius = rng.uniform(0.5e-3, 1.5e-3, size=n)
    elif sizes in ("equal", "scattered", "crowded"):    # one size; scattered: a few far away (coarse grid)
        radius = np.full(n, 1e-3)
        if sizes == "scattered":
            pos[-3:] = [[0.9, 0.0], [0.9, 0.0021], [-0.5, 0.7]]
    else:                                                # equal soil elements and a few large ones
        radius = np.full(n, 1e-3)
        big = rng.choice(n, 20, replace=False)
        radius[big] = rng.uniform(2e-3, 4e-3, size=20)
    reach, skin = 1.125, 2e-4
    cap = n * n
    out_i = np.zeros(cap, np.uint32)
    out_j = np.zeros(cap, np.uint32)
    count = build_pairs(pos, radius, reach, skin, out_i, out_j)
    got = list(zip(out_i[:count].tolist(), out_j[:count].tolist()))
    if sizes == "crowded":
        assert count > 8 * n + 64
    assert got == sorted(got), "pairs must come in (i, j) order"
    assert set(got) == brute_force_pairs(pos.tolist(), radius.tolist(), reach, skin)
    # overflow is reported, not written past the end
    small_i = np.zeros(5, np.uint32)
    small_j = np.zeros(5, np.uint32)
    assert build_pairs(pos, radius, reach, skin, small_i, small_j) == count


def test_slider_limits_the_dashpot_only_in_the_papers_mode():
    """Spring below the slider, spring + dashpot above it: the paper's series slider caps the sum
    (f = mu f_n), YADE's ViscEl / LIGGGHTS' tangential history add the dashpot on top."""
    from native_model.laws.tangential import tangential_history_slider
    ks, eta, mu, fn, dt, du = 300.0, 0.65, 0.5, 1.0, 1e-5, 1e-4   # spring 0.03 N, dashpot 6.5 N, cap 0.5 N
    f_cap, e_cap, _ = tangential_history_slider(0.0, du / dt, dt, ks, eta, mu, fn, True)
    f_add, e_add, _ = tangential_history_slider(0.0, du / dt, dt, ks, eta, mu, fn, False)
    assert f_cap == pytest.approx(mu * fn) and e_cap == pytest.approx(ks * du)
    assert f_add == pytest.approx(ks * du + eta * du / dt) and e_add == pytest.approx(ks * du)


@pytest.mark.parametrize("shear", [False, True])
def test_kernel_matches_reference_with_links_formed_across_gaps(shear):
    """Links made by form_links between elements up to 10 % of r_i + r_j apart (stress-free at that
    gap), no relinking: a bond then loads its tangential spring before the pair ever touches."""
    from native_model import form_links
    d = random_scene(6, relink=False, bond_shear=shear, arm="contact_point").raw
    d = dict(d, links={"relink": False, "form_on_contact": False})
    sim = Simulation(scene_from_dict(d, "<gaps>"))
    from native_model import kernel
    sim.settings[kernel.S_FORM] = 0.0              # links only from form_links, as in the stages
    sim._advance(1)
    made = form_links(sim, 0.1)
    ref = Reference(sim)
    d0 = sim.acc[0]
    assert made > 10 and any(D > 0 for D in ref.sep.values())
    for _ in range(300):
        ref.step()
    assert sim._advance(300)
    p = sim.particles
    assert np.allclose(p.pos, np.array(ref.pos), rtol=0, atol=1e-12)
    assert np.allclose(p.vel, np.array(ref.vel), rtol=1e-9, atol=1e-12)
    assert np.allclose(p.omega, np.array(ref.om), rtol=1e-9, atol=1e-9)
    assert int(sim.acc[2]) == ref.n_broken > 0
    assert sim.acc[0] - d0 == pytest.approx(ref.dissipated, rel=1e-9, abs=1e-18)
    i, j, _ = sim.links()
    assert set(zip(i.tolist(), j.tolist())) == ref.bonded


def test_transfer_carries_history_and_remembers_cut_pairs():
    """The merge of a rebuilt list: history follows the pair, a cut pair that drops out goes into
    the broken set (and comes back BROKEN), a full set refuses without changing anything."""
    from native_model.neighbors import transfer_pairs
    from native_model.state import BROKEN, empty_broken, empty_pairs
    nbody = 10
    old = empty_pairs(16)
    old_pairs = [(0, 1), (0, 2), (1, 5), (3, 4), (6, 9)]
    for k, (i, j) in enumerate(old_pairs):
        old.i[k], old.j[k], old.es[k], old.ft[k] = i, j, 1.0 + k, 10.0 + k
    old.flags[:5] = [1, BROKEN, BROKEN, 0, BROKEN]
    old.n[0] = 5
    new_pairs = [(0, 1), (0, 3), (3, 4), (7, 8)]          # (0, 2), (1, 5), (6, 9) drop out
    new = empty_pairs(16)
    for k, (i, j) in enumerate(new_pairs):
        new.i[k], new.j[k] = i, j
    full = empty_broken(16)
    full.n[0] = 14                                           # room for 2, 3 would drop
    full.keys[:14] = np.arange(100, 114)
    assert not transfer_pairs(old, new, 4, nbody, full)
    assert full.n[0] == 14 and (full.keys[:14] == np.arange(100, 114)).all()
    broken = empty_broken(16)
    assert transfer_pairs(old, new, 4, nbody, broken)
    assert new.n[0] == 4
    assert list(new.es[:4]) == [1.0, 0.0, 4.0, 0.0] and list(new.ft[:4]) == [10.0, 0.0, 13.0, 0.0]
    assert list(new.flags[:4]) == [1, 0, 0, 0]
    assert list(broken.keys[:broken.n[0]]) == [0 * nbody + 2, 1 * nbody + 5, 6 * nbody + 9]
    back = empty_pairs(16)                                   # (1, 5) meets again: stays cut
    back.i[:2], back.j[:2] = [1, 2], [5, 3]
    assert transfer_pairs(new, back, 2, nbody, broken)
    assert list(back.flags[:2]) == [BROKEN, 0]
    gone = empty_pairs(16)                                   # and drops out again: kept once
    gone.i[0], gone.j[0] = 2, 3
    assert transfer_pairs(back, gone, 1, nbody, broken)
    assert list(broken.keys[:broken.n[0]]) == [0 * nbody + 2, 1 * nbody + 5, 6 * nbody + 9]
    # new keys merge into a set that holds keys on both sides of them
    mixed = empty_broken(16)
    mixed.keys[:3] = [1, 30, 200]
    mixed.n[0] = 3
    assert transfer_pairs(old, new, 4, nbody, mixed)
    assert list(mixed.keys[:mixed.n[0]]) == [1, 2, 15, 30, 69, 200]


@pytest.mark.parametrize("scene", ["cut_bonded_yade", "cut_no_tension_sphere"])
def test_results_do_not_depend_on_the_skin(scene):
    """Pairs beyond reach in the list add nothing to any sum: a small cut (blade, links, broken
    bonds) gives the same bits with a skin of r/4 and of r, though the lists differ."""
    import yaml
    from pathlib import Path
    path = Path(__file__).resolve().parents[1] / "scenes" / "small" / f"{scene}.yaml"
    d = yaml.safe_load(path.read_text())
    runs = []
    for skin in (2.5e-4, 1e-3):
        sim = Simulation(scene_from_dict(dict(d, neighbor={"skin": skin}), str(path)))
        res = sim.run()
        runs.append((sim, res))
    (a, ra), (b, rb) = runs
    assert ra.meta["neighbor_rebuilds"] > 2 * rb.meta["neighbor_rebuilds"]
    assert np.array_equal(a.particles.pos, b.particles.pos)
    assert np.array_equal(a.particles.vel, b.particles.vel)
    assert np.array_equal(a.walls.impulse, b.walls.impulse)
    for key in ra.timeseries:
        a, b = np.asarray(ra.timeseries[key]), np.asarray(rb.timeseries[key])
        assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), key       # blade_x: nan before the cut


def test_bench_reports_the_median_run():
    """The bench reports the run with the median rate of the repeated native runs, and says how many."""
    from benchmarks.bench import _median_run
    runs = [{"n": 10, "steps": 100, "loop_seconds": t} for t in (1.0, 4.0, 2.0)]
    r = _median_run(runs)
    assert r["loop_seconds"] == 2.0 and r["runs"] == 3 and r["element_steps_per_s"] == 10 * 100 / 2.0
    assert _median_run(runs[:2])["loop_seconds"] == 4.0     # an even count: the slower middle run


def test_the_machine_bound_is_a_two_thread_ratio():
    """benchmarks.machine: the two halves of each loop do the same work as one loop over the whole
    (checked against NumPy and a plain sum), the reported ratio is the 1-thread median over the
    2-thread one, and the bench prints it beside the engine's ratio.  The measured ratio itself is
    not asserted: a neighbour on a shared core makes any ratio (5.3x seen where 2 is the bound)."""
    import math
    from benchmarks import machine
    from benchmarks.bench import report
    out = np.zeros(2)
    machine.compute(out, 1000)
    for c in range(2):
        x, s = 1.0 + c, 0.0
        for _ in range(1000):
            x = x * 1.0000001 + 1e-9
            s += math.sqrt(x)
        assert out[c] == pytest.approx(s, rel=1e-12)
    a = np.random.default_rng(3).random(1001)          # an odd length: the halves meet in the middle
    b = np.zeros(1001)
    machine.stream(a, b, 7)
    ref = np.zeros(1001)
    for _ in range(7):
        ref = a * 1.0001 + ref
    np.testing.assert_allclose(b, ref, rtol=1e-14)
    m = machine.measure(reps=3, n_compute=20_000, n_stream=3_000, sweeps=20)
    for k in ("compute", "stream"):
        assert m[f"{k}_2_over_1"] == m[f"{k}_seconds_1"] / m[f"{k}_seconds_2"]
        assert math.isfinite(m[f"{k}_2_over_1"])
    row = {"n": 10, "steps": 10, "runs": 1, "peak_rss_mb": 1.0, "compile_seconds": 0.0}
    rows = [dict(row, scene="settle_2856", engine="native", threads=1, element_steps_per_s=1.0),
            dict(row, scene="settle_2856", engine="native", threads=2, element_steps_per_s=1.5,
                 machine_compute_2_over_1=1.9, machine_stream_2_over_1=1.6)]
    assert ("settle_2856: 2 threads / 1 thread = 1.50x (the machine meanwhile: a parallel loop in cache 1.60x, "
            "in registers 1.90x)") in report(rows)


def test_the_step_loops_entry_point_gives_the_dispatchers_bits(monkeypatch):
    """Simulation calls the compiled step loop's entry point past Numba's dispatch, looked up again
    whenever a buffer is replaced.  A small bonded cut whose broken-link set starts at 4 slots (so it
    grows inside the loop several times) gives the same bits through the entry point as through the
    dispatcher, and the entry point was looked up again after a growth (at the compile, the first
    call and again)."""
    import yaml
    from pathlib import Path
    import native_model.simulation as simulation
    from native_model import kernel
    from native_model.state import empty_broken
    path = Path(__file__).resolve().parents[1] / "scenes" / "small" / "cut_bonded_yade.yaml"
    d = yaml.safe_load(path.read_text())
    monkeypatch.setattr(simulation, "empty_broken", lambda cap: empty_broken(4))
    lookups = {"n": 0}
    entry_point = simulation.entry_point

    def counting(step_loop, args):
        lookups["n"] += 1
        return entry_point(step_loop, args)
    runs = []
    for past_dispatch in (True, False):
        sim = Simulation(scene_from_dict(d, str(path)))
        if not past_dispatch:
            monkeypatch.setattr(simulation.Simulation, "_entry_point", lambda self, args: kernel.advance_for(self.settings))
        else:
            monkeypatch.setattr(simulation, "entry_point", counting)
        runs.append((sim, sim.run()))
        monkeypatch.setattr(simulation, "entry_point", entry_point)
    (a, ra), (b, rb) = runs
    grown = int(math.log2(len(a.broken.keys) / 4))
    assert grown >= 2 and lookups["n"] >= 3, (len(a.broken.keys), lookups)     # compile, first call, a growth
    assert np.array_equal(a.particles.pos, b.particles.pos) and np.array_equal(a.particles.vel, b.particles.vel)
    assert np.array_equal(a.broken.keys, b.broken.keys)
    for key in ra.timeseries:
        x, y = np.asarray(ra.timeseries[key]), np.asarray(rb.timeseries[key])
        assert np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), key


def test_the_entry_point_cache_tells_every_argument_type_apart():
    """The entry points are cached by the arguments' classes and Numba's fingerprint of their types:
    arrays of another dtype, dimension, layout or writability, and a plain tuple in a named tuple's
    place, each get their own compiled entry, which gives the dispatcher's answer; the same types
    again get the same entry."""
    from collections import namedtuple
    import numba
    from native_model.simulation import entry_point

    Box = namedtuple("Box", "a b")

    @numba.njit
    def total(box, k):
        return box[0].sum() * k + box[1][0]

    a = np.arange(6.0)
    ro = a.copy()
    ro.flags.writeable = False
    cases = [Box(a, np.ones(2)), Box(a.astype(np.int64), np.ones(2)), Box(a.reshape(2, 3), np.ones(2)),
             Box(np.arange(12.0)[::2], np.ones(2)), Box(ro, np.ones(2)), (a, np.ones(2))]
    entries = []
    for box in cases:
        args = (box, 3)
        ep = entry_point(total, args)
        assert ep(*args) == total.py_func(box, 3), box
        entries.append(ep)
    assert len({id(e) for e in entries}) == len(cases)
    assert entry_point(total, (Box(np.zeros(9), np.zeros(4)), 5)) is entries[0]
