"""Scene building blocks: generators, roots, blade, stages, saved states."""
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from native_model import SceneError, Simulation, kernel, load_scene, scene_from_dict
from native_model.builders import blade_polygon, hex_block

ROOT = Path(__file__).resolve().parents[1]
SMALL = ROOT / "scenes" / "small"


def test_paper_block_is_48_rows_of_60_and_59():
    x, y, r = hex_block((0.0, 0.0), (0.12, 0.08), 1e-3, rows=48)
    assert len(x) == 2856 == 24 * (60 + 59)
    assert x.min() - 1e-3 == pytest.approx(0.0, abs=1e-12) and x.max() + 1e-3 == pytest.approx(0.12, abs=1e-12)
    d = np.hypot(x[60] - x[0], y[60] - y[0])            # first element of row 2 touches row 1
    assert d == pytest.approx(2e-3, rel=1e-12)


def test_large_roots_replace_soil_and_are_linked_from_the_start():
    import yaml
    d = yaml.safe_load((SMALL / "fig09_root12_v04.yaml").read_text())
    d["roots"]["form"] = "large"
    sc = scene_from_dict(d, "<large roots>")
    roots = sc.material == sc.material_names.index("root")
    assert sc.roots["count"] == 3 and roots.sum() == sc.roots["elements"]
    # no element overlaps a root element
    sim = Simulation(sc)
    n = sim.pairs.n[0]
    i, j = sim.pairs.i[:n], sim.pairs.j[:n]
    d = np.hypot(*(sim.particles.pos[j] - sim.particles.pos[i]).T)
    assert np.all(d >= (sim.particles.radius[i] + sim.particles.radius[j]) * (1 - 1e-9))
    from native_model.run import link_material_pairs
    linked = link_material_pairs(sim, sc.initial_links)
    # consecutive elements of each root: (per root elements - 1) links
    per_root = sc.roots["elements"] // sc.roots["count"]
    assert linked == sc.roots["count"] * (per_root - 1)


@pytest.mark.parametrize("spacing", [8e-3, 12e-3, 20e-3])
def test_lattice_roots_keep_the_2856_elements_and_link_along_each_root(spacing):
    """form: lattice (the paper's "radius 1.0 mm ... total number 2856"): the block's elements
    within d/2 of each axis become root material, two across a 4 mm root in every one of the
    48 rows; nothing is added or deleted; the links made at t = 0 join root elements of the same
    root only (lattice neighbours along and across the root: 48 across + 141 between rows a root),
    never two roots."""
    import yaml
    d = yaml.safe_load((ROOT / "scenes" / "paper" / "fig09_root12_v04.yaml").read_text())
    d["roots"].update(form="lattice", spacing=spacing)
    sc = scene_from_dict(d)
    block = scene_from_dict({k: v for k, v in d.items() if k != "roots"})
    assert sc.n_particles == block.n_particles == 2856
    assert np.array_equal(sc.x, block.x) and np.array_equal(sc.y, block.y) and np.array_equal(sc.r, block.r)
    root = sc.material == sc.material_names.index("root")
    n_roots = int(math.floor((0.120 - 0.5 * spacing - 2e-3) / spacing + 1e-9)) + 1
    assert sc.roots["count"] == n_roots and root.sum() == sc.roots["elements"] == n_roots * 48 * 2
    axes = 0.5 * spacing + spacing * np.arange(n_roots)
    dist = np.abs(sc.x[root, None] - axes[None, :]).min(axis=1)
    assert dist.max() <= 2e-3 + 1e-12                  # every root element within d/2 of an axis
    sim = Simulation(sc)
    from native_model.run import link_element_pairs
    assert link_element_pairs(sim, sc.initial_link_pairs) == len(sc.initial_link_pairs) == n_roots * (48 + 141)
    i, j, _ = sim.links()
    which = np.abs(sc.x[:, None] - axes[None, :]).argmin(axis=1)
    assert len(i) > 0 and root[i].all() and root[j].all() and (which[i] == which[j]).all()
    # each root is one connected chain of links from bottom to top
    for k in range(n_roots):
        members = set(np.flatnonzero(root & (which == k)).tolist())
        seen, todo = set(), [min(members, key=lambda e: sc.y[e])]
        adj = {}
        for a, b in zip(i.tolist(), j.tolist()):
            adj.setdefault(a, []).append(b)
            adj.setdefault(b, []).append(a)
        while todo:
            e = todo.pop()
            if e not in seen:
                seen.add(e)
                todo += adj.get(e, [])
        assert seen == members


def _paper_root_scene(seed=None, spacing=12e-3):
    import yaml
    d = yaml.safe_load((ROOT / "scenes" / "paper" / "fig09_root12_v04.yaml").read_text())
    d["roots"]["spacing"] = spacing
    if seed is not None:
        d["block"].update(jitter=0.05, seed=seed)
    return scene_from_dict(d)


@pytest.mark.parametrize("seed", [None, 1, 2, 3])
@pytest.mark.parametrize("spacing", [8e-3, 12e-3, 20e-3])
def test_lattice_roots_lie_on_their_axes_two_elements_in_every_row(seed, spacing):
    """The sites nearest each axis, chosen on the lattice before the jitter: every one of the 48
    rows of a 4 mm root holds exactly two of its elements (the odd rows' tie between the sites
    at +-2 mm goes to alternate sides), and each root's mean centre line lies within 0.1 mm of its
    axis, on the lattice and on jittered packings (which hold the lattice's root elements)."""
    sc = _paper_root_scene(seed, spacing)
    lattice = _paper_root_scene(None, spacing)
    root = sc.material == sc.material_names.index("root")
    assert np.array_equal(root, lattice.material == lattice.material_names.index("root"))
    n_roots = sc.roots["count"]
    axes = 0.5 * spacing + spacing * np.arange(n_roots)
    which = np.abs(sc.x[:, None] - axes[None, :]).argmin(axis=1)
    row = np.rint((sc.y - 1e-3) / (math.sqrt(3.0) * 1e-3)).astype(int)
    for k in range(n_roots):
        mine = root & (which == k)
        assert np.array_equal(np.bincount(row[mine], minlength=48), np.full(48, 2)), k
        assert abs(sc.x[mine].mean() - axes[k]) < 1e-4, (k, sc.x[mine].mean() - axes[k])


def test_jittered_packings_start_with_the_lattices_root_links():
    """Every packing starts as the lattice does: the lattice neighbours of one root are linked at
    t = 0 at their present gap (within the root link's reach, (1 + c_d)(r_i + r_j)), so three
    jittered seeds of a paper root scene carry the lattice's 1890 initial root links within 2 %."""
    from native_model.run import link_element_pairs
    ref = _paper_root_scene()
    n_ref = link_element_pairs(Simulation(ref), ref.initial_link_pairs)
    assert n_ref == 10 * (48 + 141)
    for seed in (1, 2, 3):
        sc = _paper_root_scene(seed)
        made = link_element_pairs(Simulation(sc), sc.initial_link_pairs)
        assert abs(made - n_ref) <= 0.02 * n_ref, (seed, made)


def test_blade_polygon_has_the_tip_angle():
    segs = blade_polygon(0.0, 0.0, 5e-3, 11.3, 0.06)
    (tip, _), _, _, (bevel_end, tip2) = segs
    assert tip2 == tip
    angle = math.degrees(math.atan2(tip[0] - bevel_end[0], bevel_end[1] - tip[1]))
    assert angle == pytest.approx(11.3, abs=1e-9)
    assert bevel_end[1] - tip[1] == pytest.approx(5e-3 / math.tan(math.radians(11.3)))    # 25 mm


@pytest.mark.parametrize("bevel", ["back", "front", "both"])
def test_every_bevel_side_has_the_tip_angle_at_the_tip(bevel):
    """The included angle at the tip is the tip angle whichever side carries the bevel; the
    polygon is counter-clockwise, foremost at front_x, and its area is the rectangle less the
    bevel's cut (t rise / 2)."""
    from native_model.builders import blade_points, bevel_length
    t, h, ang = 5e-3, 0.06, 20.0
    pts = np.array(blade_points(0.0, 0.0, t, ang, h, bevel))
    tip, after, before = pts[0], pts[1], pts[-1]
    u, w = after - tip, before - tip
    included = math.degrees(math.acos(u @ w / np.hypot(*u) / np.hypot(*w)))
    assert included == pytest.approx(ang, abs=1e-9)
    assert pts[:, 0].max() == pytest.approx(0.0, abs=1e-15) and pts[:, 1].min() == 0.0
    x, y = pts[:, 0], pts[:, 1]
    area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    assert area == pytest.approx(t * h - 0.5 * t * bevel_length(t, ang, bevel), rel=1e-12)


def test_cut_records_blade_force_and_passes_through(tmp_path):
    sc = load_scene(SMALL / "fig09_root12_v04.yaml")
    Simulation(sc).run(tmp_path)
    ts = pd.read_csv(tmp_path / "timeseries.csv")
    cut = ts[ts["stage"] == "cutting"]
    meta = json.loads((tmp_path / "meta.json").read_text())
    st = [s for s in meta["stages"] if s["kind"] == "cutting"][0]
    # the blade moved at its speed and ended past the block's far edge
    v = np.diff(cut["blade_x"]) / np.diff(cut["t"])
    assert np.allclose(v, 0.4, rtol=1e-9)
    assert cut["blade_x"].iloc[-1] - 5e-3 > sc.block["origin"][0] + sc.block["size"][0]
    assert st["surface"] - st["tip_y"] == pytest.approx(0.012)
    # the soil resists: the mean x force on the blade is against its motion
    assert cut["blade_fx"].mean() < 0
    # the blade's work is the external work: integral of -F.v dt
    w = -(cut["blade_fx"].iloc[1:] * 0.4 * np.diff(cut["t"])).sum()
    dw = cut["external_work"].iloc[-1] - cut["external_work"].iloc[0]
    assert w == pytest.approx(dw, rel=2e-3)
    assert (tmp_path / "snapshots" / "snap_0000.vtu").exists()
    links = pd.read_csv(tmp_path / "links.csv")
    assert len(links) == ts["n_links"].iloc[-1]


def test_resume_from_the_consolidated_state_is_bit_identical(tmp_path):
    a, b, c = tmp_path / "a", tmp_path / "b", tmp_path / "c"
    state = tmp_path / "state.npz"
    Simulation(load_scene(SMALL / "fig09_root12_v04.yaml")).run(a, save_state=state)
    fast = load_scene(SMALL / "fig13_root12_v08.yaml")
    Simulation(fast).run(b, resume=state)
    Simulation(load_scene(SMALL / "fig13_root12_v08.yaml")).run(c)
    for name in ("timeseries.csv", "final.csv", "links.csv"):
        assert (b / name).read_bytes() == (c / name).read_bytes()
    # the packing the blade met, and what the cut did to the links, are the same for the resumed run
    mb, mc = (json.loads((x / "meta.json").read_text()) for x in (b, c))
    assert mb["packing"] == mc["packing"] and mb["packing"]["at"] == "before the cut"
    cuts = [next(st for st in m["stages"] if st["kind"] == "cutting") for m in (mb, mc)]
    for key in ("links_broken", "cracks_open", "links_reformed", "links_new", "links_at_start"):
        assert cuts[0][key] == cuts[1][key]
    assert cuts[0]["links_broken"] == cuts[0]["cracks_open"] + cuts[0]["links_reformed"] > 0
    with pytest.raises(SceneError, match="consolidated from a different scene"):
        Simulation(load_scene(SMALL / "fig14_root08.yaml")).run(tmp_path / "d", resume=state)
    # a blade of another tip angle and depth (a sweep's variants) resumes from the same state, bit-identical
    import yaml
    d = yaml.safe_load((SMALL / "fig09_root12_v04.yaml").read_text())
    d["blade"].update(tip_angle=30.0, depth=0.010)
    e, f = tmp_path / "e", tmp_path / "f"
    Simulation(scene_from_dict(d, "<tip 30>")).run(e, resume=state)
    Simulation(scene_from_dict(d, "<tip 30>")).run(f)
    for name in ("timeseries.csv", "final.csv", "links.csv"):
        assert (e / name).read_bytes() == (f / name).read_bytes()
    # (a bevel on both sides, five walls instead of four, resumes too: the blade's rows stay the
    # scene's own, test_a_state_of_one_bevel_serves_the_others...); contacts per segment are another scene
    d["blade"]["contacts"] = "segments"
    with pytest.raises(SceneError, match="consolidated from a different scene"):
        Simulation(scene_from_dict(d, "<segments>")).run(tmp_path / "g", resume=state)


def test_c_d_acts_in_the_consolidation_only_through_a_link_it_cuts():
    """Links form on contact from t = 0 (form_on_contact), so k_t and c_d are in play while the block
    consolidates; c_d acts there only where a linked pair separates past c_d (r_i + r_j).  Two small
    scenes that differ only in c_d (0.04 and 0.16) consolidate to the same bits while no link is cut
    (the paper's lattice: none in 1.0 s at paper size either, measured), so one consolidation could
    serve both; a jittered packing cuts a link at c_d = 0.04 (measured at paper size: 1 of 1890),
    and the two differ from there (issue 31 note)."""
    import yaml
    runs = []
    for name in ("fig08_cd04", "fig08_cd16"):
        d = yaml.safe_load((SMALL / f"{name}.yaml").read_text())
        d["stages"] = [dict(d["stages"][0], duration=0.1)]
        del d["blade"]
        sim = Simulation(scene_from_dict(d, name))
        res = sim.run()
        runs.append((sim, res))
    (a, ra), (b, rb) = runs
    assert ra.timeseries["n_links"][-1] > 100 and ra.timeseries["n_links_broken"][-1] == 0
    assert np.array_equal(a.particles.pos, b.particles.pos) and np.array_equal(a.particles.vel, b.particles.vel)
    assert np.array_equal(ra.timeseries["n_links"], rb.timeseries["n_links"])


def test_a_scene_with_a_larger_c_d_resumes_from_a_consolidation_that_cut_no_link(tmp_path):
    """The consolidation shared across c_d: fig08_cd16 resumed from fig08_cd04's state (its
    consolidation cut no link) gives its own run's bits (timeseries, final, links), its pair reach its
    own (a link may stretch to 1.16 (r_i + r_j) in the cut); the reverse (cd04 from cd16's state) is
    refused in one line, and so is a state whose consolidation cut a link (here: c_d 0.0005, which
    the settling block's links outstretch)."""
    import yaml
    from native_model.run.saved_state import consolidation_key
    scenes = {}
    for name in ("fig08_cd04", "fig08_cd16"):
        d = yaml.safe_load((SMALL / f"{name}.yaml").read_text())
        d["stages"][0]["duration"] = 0.05
        d["blade"]["depth"] = 0.006
        scenes[name] = d
    tight = json.loads(json.dumps(scenes["fig08_cd04"]))
    for m in ("soil", "root"):
        tight["materials"][m]["cd"] = 0.0005
    sc = {k: scene_from_dict(v, k) for k, v in {**scenes, "tight": tight}.items()}
    assert consolidation_key(sc["fig08_cd04"]) == consolidation_key(sc["fig08_cd16"]) == consolidation_key(sc["tight"])
    state, own, shared = tmp_path / "cd04.npz", tmp_path / "own", tmp_path / "shared"
    Simulation(sc["fig08_cd04"]).run(None, save_state=state, stop_at_cut=True)
    assert json.loads(str(np.load(state)["header"]))["breaks"] == 0
    Simulation(sc["fig08_cd16"]).run(own)
    sim = Simulation(sc["fig08_cd16"])
    sim.run(shared, resume=state)
    assert sim.settings[kernel.S_REACH] == Simulation(sc["fig08_cd16"]).reach > Simulation(sc["fig08_cd04"]).reach
    for name in ("timeseries.csv", "final.csv", "links.csv"):
        assert (own / name).read_bytes() == (shared / name).read_bytes(), name
    wide = tmp_path / "cd16.npz"
    Simulation(sc["fig08_cd16"]).run(None, save_state=wide, stop_at_cut=True)
    with pytest.raises(SceneError, match="larger c_d"):
        Simulation(sc["fig08_cd04"]).run(tmp_path / "x", resume=wide)
    cut = tmp_path / "tight.npz"
    Simulation(sc["tight"]).run(None, save_state=cut, stop_at_cut=True)
    assert json.loads(str(np.load(cut)["header"]))["breaks"] > 0
    with pytest.raises(SceneError, match="cut .* link"):
        Simulation(sc["fig08_cd16"]).run(tmp_path / "y", resume=cut)


def test_a_state_of_one_bevel_serves_the_others_and_the_materials_order_is_kept(tmp_path):
    """The blade is off until the cut places it, so a state keeps the scene's own blade rows: the
    small fig12 with its bevel at the front and on both sides (one wall more), resumed from the
    back bevel's state, gives its own run's bits.  The same scene with its materials listed in
    another order numbers them otherwise: its signature differs and the state is refused."""
    import yaml
    from native_model.run.saved_state import signature
    base = yaml.safe_load((SMALL / "fig12_simple_soil.yaml").read_text())
    base["stages"][0]["duration"] = 0.05
    base["blade"]["depth"] = 0.006
    docs = {bevel: dict(base, blade=dict(base["blade"], bevel=bevel)) for bevel in ("back", "front", "both")}
    sc = {k: scene_from_dict(v, k) for k, v in docs.items()}
    assert signature(sc["back"]) == signature(sc["front"]) == signature(sc["both"])
    assert len(sc["both"].wall_tag) == len(sc["back"].wall_tag) + 1
    state = tmp_path / "back.npz"
    Simulation(sc["back"]).run(None, save_state=state, stop_at_cut=True)
    for bevel in ("front", "both"):
        own, shared = tmp_path / f"own_{bevel}", tmp_path / f"shared_{bevel}"
        Simulation(sc[bevel]).run(own)
        Simulation(sc[bevel]).run(shared, resume=state)
        for name in ("timeseries.csv", "final.csv"):
            assert (own / name).read_bytes() == (shared / name).read_bytes(), (bevel, name)
    turned = dict(base, materials=dict(reversed(list(base["materials"].items()))))
    other = scene_from_dict(turned, "turned")
    assert signature(other) != signature(sc["back"])
    with pytest.raises(SceneError, match="different scene"):
        Simulation(other).run(tmp_path / "x", resume=state)


def test_shared_state_resumes_where_it_holds_the_consolidation_and_consolidates_otherwise(tmp_path):
    """``run --shared-state``: a state that cut links is passed over (why, in meta.json's
    consolidation), the next one that holds the scene's consolidation is resumed from, and with none
    the run consolidates itself; with --consolidate-only the state chosen is copied (nothing stepped).
    Each result is the scene's own run's bits."""
    import yaml
    base = yaml.safe_load((SMALL / "fig08_cd04.yaml").read_text())
    base["stages"][0]["duration"] = 0.03
    base["blade"]["depth"] = 0.004
    files = {}
    for name, cd in (("tight", 0.0005), ("cd04", 0.04), ("cd16", 0.16)):
        d = json.loads(json.dumps(base))
        for m in ("soil", "root"):
            d["materials"][m]["cd"] = cd
        files[name] = tmp_path / f"{name}.yaml"
        files[name].write_text(yaml.safe_dump(d))
    run = lambda *a: subprocess.run([sys.executable, "-m", "native_model", "run", *map(str, a), "--quiet"],  # noqa: E731
                                    capture_output=True, text=True, cwd=tmp_path)
    for name in ("tight", "cd04"):
        assert run(files[name], "--consolidate-only", tmp_path / f"{name}.npz").returncode == 0
    p = run(files["cd16"], "--consolidate-only", tmp_path / "copy.npz", "--shared-state", tmp_path / "tight.npz",
            tmp_path / "cd04.npz")
    assert p.returncode == 0 and (tmp_path / "copy.npz").read_bytes() == (tmp_path / "cd04.npz").read_bytes()
    assert run(files["cd16"], "--out", tmp_path / "own").returncode == 0
    assert run(files["cd16"], "--out", tmp_path / "a", "--shared-state", tmp_path / "tight.npz",
               tmp_path / "copy.npz").returncode == 0
    assert run(files["cd16"], "--out", tmp_path / "b", "--shared-state", tmp_path / "tight.npz").returncode == 0
    for out, chosen in (("a", str(tmp_path / "copy.npz")), ("b", None)):
        meta = json.loads((tmp_path / out / "meta.json").read_text())["consolidation"]
        assert meta["shared_state"] == chosen and "cut" in meta["refused"][str(tmp_path / "tight.npz")]
        for name in ("timeseries.csv", "final.csv"):
            assert (tmp_path / out / name).read_bytes() == (tmp_path / "own" / name).read_bytes(), (out, name)
    p = run(files["cd16"], "--out", tmp_path / "c", "--shared-state", tmp_path / "missing.npz")
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1 and "missing.npz" in p.stderr


def test_poured_block_is_reproducible_and_polydisperse():
    from native_model.builders import poured_block
    x1, y1, r1 = poured_block((0, 0), (0.04, 0.03), 1e-3, 0.15, 7)
    x2, y2, r2 = poured_block((0, 0), (0.04, 0.03), 1e-3, 0.15, 7)
    assert np.array_equal(x1, x2) and np.array_equal(r1, r2)
    assert r1.min() >= 0.85e-3 and r1.max() <= 1.15e-3 and r1.std() > 0.05e-3
    d = np.hypot(x1[:, None] - x1[None], y1[:, None] - y1[None]) + np.eye(len(x1))
    assert np.all(d >= (r1[:, None] + r1[None]) * (1 - 1e-12))       # no overlaps


def test_jittered_hex_keeps_the_count_adds_no_overlap_and_is_reproducible():
    """A jittered lattice (the paper scenes' seeded packings): every element stays inside its
    lattice disk, so the 2856 elements of the paper block keep their count and touch nothing
    new; the same seed gives the same bits, another seed another packing."""
    import yaml
    d = yaml.safe_load((ROOT / "scenes" / "paper" / "fig09_root12_v04.yaml").read_text())
    scenes = {}
    for seed in (1, 1, 2):
        d["block"].update(jitter=0.05, seed=seed)
        scenes.setdefault(seed, []).append(scene_from_dict(d, "<jitter>"))
    a, b, c = scenes[1][0], scenes[1][1], scenes[2][0]
    assert a.n_particles == c.n_particles == 2856
    assert np.array_equal(a.x, b.x) and np.array_equal(a.r, b.r) and not np.array_equal(a.x, c.x)
    assert a.r.min() >= 0.95e-3 * (1 - 1e-12) and a.r.max() <= 1e-3 and a.r.std() > 0.01e-3
    x, y, r = a.x, a.y, a.r
    dd = np.hypot(x[:, None] - x[None], y[:, None] - y[None]) + np.eye(len(x))
    assert np.all(dd >= (r[:, None] + r[None]) * (1 - 1e-12))       # no overlaps
    lattice = scene_from_dict({**d, "block": {k: v for k, v in d["block"].items() if k not in ("jitter", "seed")}})
    assert np.hypot(a.x - lattice.x, a.y - lattice.y).max() <= 0.05e-3 + 1e-15


@pytest.mark.parametrize("section,value,msg", [
    ("roots", {"material": "root", "diameter": 4e-3, "spacing": 2e-3}, "roots.spacing"),
    ("blade", {"material": "wall", "depth": 0.01, "speed": 0.4, "tip_angle": 95}, "blade.tip_angle"),
    ("block", {"packing": "hex", "size": [0.04, 0.03], "radius": 1e-3, "material": "soil", "seed": 3},
     "block.seed: a hex block with seed needs jitter too"),
    ("block", {"packing": "hex", "size": [0.04, 0.03], "radius": 1e-3, "material": "soil", "seed": 3,
               "jitter": 0.6}, "block.jitter: 0.6 is too wide"),
    ("block", {"packing": "poured", "size": [0.04, 0.03], "radius": 1e-3, "material": "soil", "seed": 3,
               "jitter": 0.1}, "block.jitter: only a hex block is jittered"),
    ("block", {"packing": "hex", "size": [0.04, 0.03], "radius": 1e-3, "material": "soil",
               "polydispersity": 0.1}, "block.polydispersity: only a poured block has it"),
])
def test_bad_building_blocks(section, value, msg):
    import yaml
    d = yaml.safe_load((SMALL / "fig09_root12_v04.yaml").read_text())
    d[section] = value
    with pytest.raises(SceneError, match=msg.replace(".", r"\.")):
        scene_from_dict(d, "<test>")


def test_meta_reports_the_packing_and_warns_when_overlaps_leave_the_linear_range(tmp_path):
    """The small 1 m disk block is crushed (overlaps past 0.3 r: a warning); the same block with
    the 42 mm disk of Table 3's element mass stays within it.  The packing numbers are checked
    against a count from final.csv."""
    import yaml
    d = yaml.safe_load((SMALL / "fig12_simple_soil.yaml").read_text())
    d["stages"] = [{"kind": "consolidation", "duration": 0.1, "output_every": 0.01}]
    d.pop("blade")
    metas = {}
    for thickness in (1.0, 0.042):
        d["mass"]["thickness"] = thickness
        f = tmp_path / f"t{thickness}.yaml"
        f.write_text(yaml.safe_dump(d))
        out = tmp_path / f"o{thickness}"
        p = subprocess.run([sys.executable, "-m", "native_model", "run", str(f), "--out", str(out), "--quiet"],
                           capture_output=True, text=True, cwd=ROOT)
        assert p.returncode == 0, p.stderr
        metas[thickness] = json.loads((out / "meta.json").read_text())
        pack = metas[thickness]["packing"]
        final = pd.read_csv(out / "final.csv")
        x, y, r = final["x"].to_numpy(), final["y"].to_numpy(), final["r"].to_numpy()
        dd = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :])
        ov = (r[:, None] + r[None, :] - dd)[np.triu_indices(len(x), 1)]
        ratio = ov[ov > 0] / 1e-3
        assert pack["max_overlap_ratio"] == pytest.approx(ratio.max(), rel=1e-9)
        assert pack["mean_overlap_ratio"] == pytest.approx(ratio.mean(), rel=1e-9)
        assert pack["touching_pairs"] == len(ratio)
        assert 0.0 < pack["consolidated_height"] <= 0.03 + 1e-3
    assert metas[1.0]["max_pair_overlap_ratio"] > 0.3 and any("overlap" in w for w in metas[1.0]["warnings"])
    assert metas[0.042]["max_pair_overlap_ratio"] < 0.3 and not metas[0.042]["warnings"]
    assert metas[0.042]["packing"]["consolidated_height"] > metas[1.0]["packing"]["consolidated_height"]
    assert 3.0 < metas[0.042]["packing"]["coordination_number"] < 6.5
