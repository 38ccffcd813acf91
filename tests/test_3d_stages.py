"""The 3D engine's stages (consolidation, form_links, settle, cutting) and its blade, checked against
what each stage must do, computed independently of the engine: the links form_links makes against
a brute-force search over every pair, the fixed base against the geometry, the blade's prism against
its outline (a closed surface enclosing outline area x width), the blade force column against the
work the energy budget books, and the energy budget itself across the stages.

Axes: x along the cut, y across, z up.
"""
import copy
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from native_model import SceneError, Simulation3D, scene_from_dict
from native_model import builders, kernel
from native_model.run.boundaries import fix_base
from native_model.scene import read_yaml
from native_model.run.links import form_links
from native_model.state import BONDED

ROOT = Path(__file__).resolve().parents[1]

SCENE_FILE = ROOT / "scenes" / "small3d" / "slab_cut.yaml"
SCENE = read_yaml(SCENE_FILE)


def scene(**change):
    d = copy.deepcopy(SCENE)
    for key, val in change.items():
        if isinstance(val, dict) and isinstance(d.get(key), dict):
            d[key].update(val)
        else:
            d[key] = val
    return scene_from_dict(d, source="<test3d-stages>")


# ---------------------------------------------------------------- the blade's prism
@pytest.mark.parametrize("bevel", ["back", "front", "both"])
def test_the_blade_prism_is_a_closed_surface_enclosing_outline_area_times_width(bevel):
    y0, y1 = 0.002, 0.027
    tri = builders.blade_prism(0.01, 0.005, 0.005, 11.3, 0.06, bevel, y0, y1, ends=True)
    edges = {}
    for t in tri:
        for a, b in ((0, 1), (1, 2), (2, 0)):
            key = tuple(sorted((tuple(np.round(t[a], 12)), tuple(np.round(t[b], 12)))))
            edges[key] = edges.get(key, 0) + 1
    assert set(edges.values()) == {2}, "every edge of a closed surface is shared by two triangles"
    # divergence theorem: |sum over triangles of a . (b x c)| / 6 is the enclosed volume (to round-off)
    vol = abs(np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum()) / 6.0
    pts = np.array(builders.blade_points(0.01, 0.005, 0.005, 11.3, 0.06, bevel))
    area = 0.5 * abs(np.dot(pts[:, 0], np.roll(pts[:, 1], -1)) - np.dot(pts[:, 1], np.roll(pts[:, 0], -1)))
    assert vol == pytest.approx(area * (y1 - y0), rel=1e-9)
    open_tri = builders.blade_prism(0.01, 0.005, 0.005, 11.3, 0.06, bevel, y0, y1, ends=False)
    assert len(open_tri) == 2 * len(pts), "without ends: two triangles a face along the outline"


def test_a_plane_strain_blade_spans_the_block_and_a_narrow_one_is_centred_with_ends():
    s = scene()
    faces = [k for k, t in enumerate(s.wall_tag) if t == "blade"]
    ys = np.concatenate([s.face_a[faces, 1], s.face_b[faces, 1], s.face_c[faces, 1]])
    assert (ys.min(), ys.max()) == pytest.approx((0.0, 0.008), abs=1e-15)
    assert len(faces) == 8 and not s.blade["ends"]          # four faces along the outline, open ends
    n = scene(blade={"width": 0.004})
    faces = [k for k, t in enumerate(n.wall_tag) if t == "blade"]
    ys = np.concatenate([n.face_a[faces, 1], n.face_b[faces, 1], n.face_c[faces, 1]])
    assert (ys.min(), ys.max()) == pytest.approx((0.002, 0.006), abs=1e-15)
    assert len(faces) == 12 and n.blade["ends"]
    assert len(set(n.face_body[faces].tolist())) == 1, "the blade is one body: an element touches it once"


# ---------------------------------------------------------------- form_links and the fixed base
def test_form_links_in_3d_links_exactly_the_pairs_a_brute_force_search_finds():
    sim = Simulation3D(scene())
    sim.settings[kernel.S_FORM] = 0.0           # as the consolidation stage: no link forms on contact
    sim.advance(300)                            # let the jittered lattice move a little
    sim.flush_drift()
    sim._rebuild_now()
    tol = 0.02
    made = form_links(sim, tol)
    p = sim.particles
    n = len(p.radius)
    i, j = np.triu_indices(n, 1)
    d = np.linalg.norm(p.pos[j] - p.pos[i], axis=1)
    want = {(a, b) for a, b in zip(i[d <= (1 + tol) * (p.radius[i] + p.radius[j])].tolist(),
                                   j[d <= (1 + tol) * (p.radius[i] + p.radius[j])].tolist())}
    pr = sim.pairs
    m = int(pr.n[0])
    sel = (pr.flags[:m] & BONDED) != 0
    got = set(zip(pr.i[:m][sel].tolist(), pr.j[:m][sel].tolist()))
    assert got == want and made == len(want) > 0
    # each link is stress-free: its rest gap is the gap now (never negative)
    gap = np.linalg.norm(p.pos[pr.j[:m][sel]] - p.pos[pr.i[:m][sel]], axis=1) - p.radius[pr.i[:m][sel]] \
        - p.radius[pr.j[:m][sel]]
    assert np.allclose(pr.sep[:m][sel], np.maximum(gap, 0.0), rtol=0, atol=1e-18)


def test_the_fixed_base_in_3d_is_the_bottom_layer_and_leaves_the_budget():
    sim = Simulation3D(scene())
    p = sim.particles
    z = p.pos[:, 2].copy()
    low = (z - p.radius) < 0.5e-3
    assert fix_base(sim) == int(low.sum()) > 0
    assert np.array_equal(p.fixed.astype(bool), low) and np.all(p.inv_mass[low] == 0)
    # FCC of r = 1 mm in a box 30 x 8 mm: the bottom layer of the cubic cell holds two sites a cell
    a = 2.0 * np.sqrt(2.0) * 1e-3
    nx, ny = int(np.floor((0.03 - 2e-3) / a)) + 2, int(np.floor((0.008 - 2e-3) / a)) + 2
    xs = np.concatenate([np.arange(nx) * a, np.arange(nx) * a + a / 2]) + 1e-3
    ys = np.concatenate([np.arange(ny) * a, np.arange(ny) * a + a / 2]) + 1e-3
    count = sum(int((xs[k * nx:(k + 1) * nx] <= 0.03 - 1e-3 + 1e-15).sum()) *
                int((ys[k * ny:(k + 1) * ny] <= 0.008 - 1e-3 + 1e-15).sum()) for k in (0, 1))
    assert int(low.sum()) == count


# ---------------------------------------------------------------- a staged 3D cut
@pytest.fixture(scope="module")
def staged_cut(tmp_path_factory):
    """The documented example: python -m native_model run scenes/small3d/slab_cut.yaml --out DIR."""
    out = tmp_path_factory.mktemp("cut3d") / "run"
    p = subprocess.run([sys.executable, "-m", "native_model", "run", str(SCENE_FILE), "--out", str(out), "--quiet"],
                       cwd=ROOT, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return out


def test_a_staged_3d_cut_writes_the_layout_and_closes_its_energy_budget(staged_cut):
    meta = json.loads((staged_cut / "meta.json").read_text())
    ts = pd.read_csv(staged_cut / "timeseries.csv")
    final = pd.read_csv(staged_cut / "final.csv")
    assert meta["status"] == "ok" and meta["dimensions"] == 3
    assert [st["kind"] for st in meta["stages"]] == ["consolidation", "form_links", "settle", "cutting"]
    assert list(ts["stage"].unique()) == ["consolidation", "settle", "cutting"]
    assert {"blade_x", "blade_z", "blade_fx", "blade_fy", "blade_fz"} <= set(ts.columns)
    assert list(final.columns)[:5] == ["id", "material", "x", "y", "z"]
    assert meta["units"]["out_of_plane_depth"] is None and meta["units"]["per_depth"] == []
    st = {s["kind"]: s for s in meta["stages"]}
    assert st["form_links"]["links_formed"] > 0 and st["form_links"]["fixed_base_elements"] > 0
    # the blade's tip is placed at the depth below the consolidated surface
    cut = st["cutting"]
    assert cut["surface"] - cut["tip_y"] == pytest.approx(0.008, rel=1e-12)
    assert ts.loc[ts["stage"] == "cutting", "blade_z"].iloc[1] == pytest.approx(cut["tip_y"], abs=1e-12)
    # the budget: what the walls did on the elements is what they hold and lost, to 2 %
    assert abs(meta["energy_residual"]) < 0.02
    # the soil resists the blade: a mean draft (minus the force on it along x) above zero
    assert -ts.loc[ts["stage"] == "cutting", "blade_fx"].mean() > 0


def test_the_blade_force_column_is_the_work_the_budget_books(staged_cut):
    """At constant speed the work the blade does over the cut is -v times the sum of blade_fx dt
    (a row's force is the impulse over its interval); the budget's external work is the kernel's
    own sum of F.v dt (the container is still, the glass walls do no work).  The two sums differ
    by half a step's work at each end (the kernel books a measured step's work half before and
    half after its row): 1e-3 of the cut's work."""
    ts = pd.read_csv(staged_cut / "timeseries.csv")
    c = ts[ts["stage"] == "cutting"].reset_index(drop=True)
    work = c["external_work"].iloc[-1] - c["external_work"].iloc[0]
    pred = -0.8 * np.sum(c["blade_fx"].to_numpy()[1:] * np.diff(c["t"].to_numpy()))
    assert work > 0 and work == pytest.approx(pred, rel=1e-3)


# ---------------------------------------------------------------- bad input: one line, exit 2
@pytest.mark.parametrize("change,key,words", [
    ({"blade": {"width": 0.02}}, "blade.width", "wider than the block"),
    ({"blade": {"depth": 0.02}}, "blade.depth", "not less than the block's height"),
    ({"blade": {"contacts": "segments"}}, "blade", "unknown key"),
    ({"block": {"container": {"material": "wall", "across": "nope"}}}, "block.container.across", "nope"),
    ({"block": {"fixed_base": "yes"}}, "block.fixed_base", "true or false"),
    ({"time": {"dt": "auto", "duration": 0.1}}, "time.duration", "beside stages"),
])
def test_bad_3d_stage_input_names_the_key(change, key, words):
    with pytest.raises(SceneError) as e:
        scene(**change)
    assert key in str(e.value) and words in str(e.value) and "\n" not in str(e.value)


def test_a_3d_cut_resumed_from_its_consolidated_state_is_bit_identical(staged_cut, tmp_path):
    """--consolidate-only saves the state before the cut; --resume from it writes the same bytes as
    the run straight through (timeseries, final, links); another scene's state is refused."""
    state, out = tmp_path / "state.npz", tmp_path / "resumed"
    run = lambda *a: subprocess.run([sys.executable, "-m", "native_model", "run", *map(str, a), "--quiet"],
                                    cwd=ROOT, capture_output=True, text=True)
    p = run(SCENE_FILE, "--consolidate-only", state)
    assert p.returncode == 0 and state.is_file(), p.stderr
    p = run(SCENE_FILE, "--resume", state, "--out", out)
    assert p.returncode == 0, p.stderr
    for name in ("timeseries.csv", "final.csv", "links.csv"):
        assert (out / name).read_bytes() == (staged_cut / name).read_bytes(), name
    p = run(ROOT / "scenes" / "small3d" / "slab_cut_roots12.yaml", "--resume", state, "--out", tmp_path / "other")
    assert p.returncode == 2 and "consolidated from a different scene" in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1


def test_a_staged_3d_scene_is_not_resolved_for_the_adapters(tmp_path):
    """YADE and LIGGGHTS run a 3D scene as one stage: a staged one is refused in one line."""
    p = subprocess.run([sys.executable, "-m", "native_model", "resolve", str(SCENE_FILE), "--out",
                        str(tmp_path / "r.json")], cwd=ROOT, capture_output=True, text=True)
    assert p.returncode == 2 and "stages" in p.stderr and len(p.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "r.json").exists()


# ---------------------------------------------------------------- straight roots of the FCC sites
def _components(n, pairs):
    parent = list(range(n))

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a
    for a, b in pairs:
        parent[find(a)] = find(b)
    return len({find(a) for a in range(n)})


@pytest.mark.parametrize("layout", ["grid", "sheet"])
def test_3d_roots_have_the_root_s_volume_their_centre_line_on_the_axis_and_hang_together(layout):
    """On a 60 x 42 x 20 mm FCC block of r = 1 mm sites, 4 mm roots 12 mm apart: each root's sites
    hold the root's volume (pi d^2/4 or d x the width, times the height the sites span: within 3 %),
    their mean lies on the axis (within 0.05 mm), and its links at t = 0 (lattice neighbours, 2r
    apart) join all of its sites into one piece."""
    size, r, d, sp = (0.06, 0.042, 0.02), 1e-3, 0.004, 0.012
    x, y, z, _ = builders.fcc_block((0.0, 0.0, 0.0), size, r)
    root = builders.fcc_roots(x, y, z, (0.0, 0.0, 0.0), size, d, sp, layout)
    site = (2.0 * np.sqrt(2.0) * r) ** 3 / 4.0                       # the volume an FCC site holds
    span = np.ptp(z) + 2.0 * np.sqrt(2.0) * r / 2.0                  # the layers' extent, a layer's pitch each
    axes_x = 0.5 * sp + sp * np.arange(5)
    count = int(root.max()) + 1
    assert count == (5 * 3 if layout == "grid" else 5)
    pairs = builders.root_neighbour_pairs(root, x, y, lambda i, j: 2.0 * r * (1.0 + 1e-6), z=z)
    for k in range(count):
        m = np.flatnonzero(root == k)
        if layout == "grid":
            ax, ay = axes_x[k // 3], 0.5 * sp + sp * (k % 3)
            want = 0.25 * np.pi * d * d * span
            assert abs(x[m].mean() - ax) < 5e-5 and abs(y[m].mean() - ay) < 5e-5
        else:
            ax = axes_x[k]
            want = d * (np.ptp(y) + 2.0 * r) * span
            assert abs(x[m].mean() - ax) < 5e-5
        assert len(m) * site == pytest.approx(want, rel=0.03)
        own = [(a, b) for a, b in pairs if root[a] == k]
        index = {e: q for q, e in enumerate(m.tolist())}
        assert _components(len(m), [(index[a], index[b]) for a, b in own]) == 1
        assert np.allclose(np.sqrt((x[[a for a, _ in own]] - x[[b for _, b in own]]) ** 2
                                   + (y[[a for a, _ in own]] - y[[b for _, b in own]]) ** 2
                                   + (z[[a for a, _ in own]] - z[[b for _, b in own]]) ** 2), 2.0 * r)


def test_a_3d_root_scene_links_its_roots_at_t0(tmp_path):
    d = copy.deepcopy(SCENE)
    d.pop("blade")
    d["materials"]["root"] = dict(SCENE["materials"]["soil"], kt=6000.0, cd=0.125)   # the paper's c_d
    d["roots"] = {"material": "root", "diameter": 0.004, "spacing": 0.012, "layout": "grid"}
    d["stages"] = [{"kind": "consolidation", "duration": 0.005}]
    s = scene_from_dict(d, source="<roots3d>")
    assert s.roots["count"] == 2 * 1 and s.roots["elements"] > 0      # 30 x 8 mm: axes at x 6, 18 and y 6
    names = np.array(s.material_names)[s.material]
    assert (names == "root").sum() == s.roots["elements"]
    res = Simulation3D(s).run(tmp_path / "o")
    assert res.meta["links_at_t0"] == len(s.initial_link_pairs) > 0
    assert res.status == "ok" and res.timeseries["n_links"][0] == res.meta["links_at_t0"]


# ---------------------------------------------------------------- a poured 3D block
def test_a_poured_3d_block_is_seeded_loose_and_inside_its_footprint():
    origin, size, r, p = (0.01, -0.004, 0.0), (0.03, 0.008, 0.016), 1e-3, 0.2
    x, y, z, rr = builders.poured_block3(origin, size, r, p, seed=4)
    again = builders.poured_block3(origin, size, r, p, seed=4)
    other = builders.poured_block3(origin, size, r, p, seed=5)
    assert all(np.array_equal(a, b) for a, b in zip((x, y, z, rr), again))
    assert not np.array_equal(x, other[0])
    # as many as fill the box at a solid fraction of 0.6 (E[r^3] = r^3 (1 + p^2) for r uniform in r (1 +- p))
    assert len(x) == round(0.6 * np.prod(size) / (4.0 / 3.0 * np.pi * r ** 3 * (1 + p * p)))
    assert rr.min() >= r * (1 - p) and rr.max() <= r * (1 + p)
    assert (x - rr >= origin[0]).all() and (x + rr <= origin[0] + size[0]).all()
    assert (y - rr >= origin[1]).all() and (y + rr <= origin[1] + size[1]).all() and (z - rr >= 0).all()
    d = np.sqrt((x[:, None] - x) ** 2 + (y[:, None] - y) ** 2 + (z[:, None] - z) ** 2) + np.eye(len(x))
    assert (d >= rr[:, None] + rr[None, :]).all(), "no two spheres overlap before they fall"


def test_a_poured_3d_block_rains_into_a_random_packing(tmp_path):
    """The poured slab after its consolidation: the solid fraction under the consolidated surface
    (the spheres' volume over the footprint times the height: 0.52 in one run) is a random packing's,
    no denser than random close packing (about 0.64) and no looser than a random loose packing of
    frictional spheres (about 0.55) less what the glass walls and the rough top take from a slab
    four diameters across (0.50)."""
    out = tmp_path / "p"
    p = subprocess.run([sys.executable, "-m", "native_model", "run", str(ROOT / "scenes" / "small3d" /
                        "slab_cut_poured.yaml"), "--out", str(out), "--quiet"], cwd=ROOT, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    meta = json.loads((out / "meta.json").read_text())
    h = meta["packing"]["consolidated_height"]
    r = pd.read_csv(out / "final.csv")["r"].to_numpy()
    phi = np.sum(4.0 / 3.0 * np.pi * r ** 3) / (0.03 * 0.008 * h)
    assert 0.50 <= phi <= 0.64, phi


def test_the_top_view_colours_each_element_by_its_displacement_since_the_cut_began(tmp_path):
    """postprocess.plots.top_view on a run directory of two cutting snapshots: each element drawn at
    its first place, its colour the distance to its second (mm); the blade's footprint at the
    second snapshot's front; nothing drawn without two cutting snapshots."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from postprocess import plots
    from postprocess.io import load_run
    run_dir = tmp_path / "run"
    (run_dir / "snapshots").mkdir(parents=True)
    a = pd.DataFrame({"id": [0, 1, 2], "x": [0.0, 0.01, 0.02], "y": [0.0, 0.005, 0.01], "z": [0.001, 0.003, 0.002]})
    b = a.assign(x=a["x"] + [0.0, 0.003, 0.0], z=a["z"] + [0.0, 0.0, 0.004])
    a.to_csv(run_dir / "snapshots" / "snap_0000.csv", index=False)
    b.to_csv(run_dir / "snapshots" / "snap_0001.csv", index=False)
    pd.DataFrame({"index": [0, 1], "t": [0.1, 0.2], "stage": ["cutting"] * 2, "blade_x": [0.0, 0.024]}).to_csv(
        run_dir / "snapshots" / "index.csv", index=False)
    meta = {"dimensions": 3, "block": {"origin": [0, 0, 0], "size": [0.04, 0.01, 0.01]},
            "blade": {"thickness": 0.005, "y": [0.002, 0.008]}}
    (run_dir / "meta.json").write_text(json.dumps(meta))
    pd.DataFrame({"t": [0.0], "blade_fx": [0.0], "stage": ["cutting"]}).to_csv(run_dir / "timeseries.csv", index=False)
    a.assign(r=1e-3).to_csv(run_dir / "final.csv", index=False)
    fig, ax = plt.subplots()
    sc = plots.top_view(ax, load_run(run_dir))
    order = np.argsort(a["z"].to_numpy())
    assert np.allclose(sc.get_array(), np.array([0.0, 3.0, 4.0])[order])
    assert np.allclose(sc.get_offsets(), a[["x", "y"]].to_numpy()[order])
    (blade,) = ax.patches
    assert blade.get_xy() == pytest.approx((0.019, 0.002)) and blade.get_width() == pytest.approx(0.005)
    (run_dir / "snapshots" / "index.csv").write_text("index,t,stage,blade_x\n0,0.1,cutting,0.0\n")
    assert plots.top_view(ax, load_run(run_dir)) is None
    plt.close(fig)


def test_roots_in_a_poured_3d_block_take_the_elements_in_their_cross_section():
    d = read_yaml(ROOT / "scenes" / "small3d" / "slab_cut_poured.yaml")
    d["materials"]["root"] = dict(d["materials"]["soil"], kt=6000.0, cd=0.125)
    d["roots"] = {"material": "root", "diameter": 0.004, "spacing": 0.012}
    s = scene_from_dict(d, source="<poured roots>")
    is_root = np.array(s.material_names)[s.material] == "root"
    axes = [(0.006, 0.006), (0.018, 0.006)]                  # 30 x 8 mm: x 6, 18 mm; y 6 mm
    near = np.zeros(len(s.x), bool)
    for ax, ay in axes:
        near |= (s.x - ax) ** 2 + (s.y - ay) ** 2 < 0.002 ** 2
    assert np.array_equal(is_root, near) and s.roots["sites"] == "band" and s.roots["count"] == 2
    # linked at t = 0: every pair of one root within (1 + c_d)(r_i + r_j), and no other (the loose
    # grid's few: the rest link at form_links, as 2D's poured roots)
    idx = np.flatnonzero(is_root)
    want = set()
    for a in idx:
        for b in idx[idx > a]:
            same = min(range(2), key=lambda k: (s.x[a] - axes[k][0]) ** 2) == \
                min(range(2), key=lambda k: (s.x[b] - axes[k][0]) ** 2)
            gap = np.sqrt((s.x[a] - s.x[b]) ** 2 + (s.y[a] - s.y[b]) ** 2 + (s.z[a] - s.z[b]) ** 2)
            if same and gap <= 1.125 * (s.r[a] + s.r[b]):
                want.add((int(a), int(b)))
    assert set(map(tuple, s.initial_link_pairs)) == want
