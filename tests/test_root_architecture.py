"""Real root architecture (native_model/root_architecture.py): a grown root system becomes the same
root elements every time, its links follow the root topology (along each root, a lateral to its parent,
none between roots that only cross in projection), the shipped RSML example loads, bad input gets one
line and exit 2, and the engine makes the links at t = 0."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("plantbox")

from native_model import load_scene, scene_from_dict  # noqa: E402
from native_model import root_architecture as ra  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def small(roots, size=(0.04, 0.03), stages=True):
    """A 40 x 30 mm linked hex block with the given roots section."""
    d = {"name": "roots_small", "mass": {"model": "disk", "thickness": 0.042}, "gravity": [0.0, -9.81],
         "time": {"dt": 1.0e-5},
         "materials": {"soil": {"density": 2650, "kn": 1200, "ks": 300, "eta_n": 1.3, "eta_s": 0.65, "mu": 0.75,
                                "kt": 800, "cd": 0.125},
                       "root": {"density": 2650, "kn": 1300, "ks": 350, "eta_n": 1.35, "eta_s": 0.7, "mu": 0.75,
                                "kt": 12500, "cd": 0.125},
                       "wall": {"kn": 12000, "ks": 3000, "eta_n": 4.1, "eta_s": 2.05, "mu": 0.75}},
         "block": {"packing": "hex", "size": list(size), "radius": 0.001, "material": "soil",
                   "container": {"material": "wall"}, "fixed_base": True},
         }
    if roots is not None:
        d["roots"] = roots
    if stages:
        d["stages"] = [{"kind": "consolidation", "duration": 0.002, "output_every": 0.001}]
    return d


WHEAT = {"architecture": "cplantbox", "material": "root", "parameters": "wheat.xml", "age": 10, "seed": 3,
         "plants": {"positions": [[0.02, 0.0]]}}


def test_a_seeded_root_system_converts_to_the_same_elements_twice(tmp_path):
    a, b = (scene_from_dict(small(dict(WHEAT)), "a.yaml") for _ in range(2))
    assert a.roots["elements"] > 10 and a.roots["links_at_start"] > 5
    assert np.array_equal(a.material, b.material) and a.initial_link_pairs == b.initial_link_pairs
    c = scene_from_dict(small(dict(WHEAT, seed=4)), "c.yaml")        # another seed, another system
    assert not np.array_equal(a.material, c.material)
    assert a.roots["cplantbox"] == ra.cplantbox_version() and a.roots["root_length_density_cm_per_cm3"] > 0


def test_links_follow_the_root_topology():
    """Two roots that cross in projection (5 mm apart out of plane) and a lateral of the first: every
    link joins two elements of one root along it, or the lateral's first element to its parent's
    element at the branching point; none joins the two crossing roots."""
    z = np.linspace(0.0, -0.025, 30)
    a = ra.Root3D(points=np.c_[0.005 + 0.6 * -z, np.full_like(z, 0.005), z], radius=2e-4)
    b = ra.Root3D(points=np.c_[0.020 - 0.6 * -z, np.full_like(z, -0.005), z], radius=2e-4)
    branch = 10
    p0 = a.points[branch]
    lat = ra.Root3D(points=np.c_[p0[0] + np.linspace(0, 0.012, 15), np.full(15, 0.005), np.full(15, p0[2])],
                    radius=1.5e-4, parent=0, parent_node=branch)
    system = ra.RootSystem3D(roots=[a, b, lat])
    # the block's elements: a 40 x 30 mm hex lattice of 1 mm elements
    sc = scene_from_dict(small(None), "s")
    x, y, r = sc.x, sc.y, sc.r
    surface = float(np.max(y + r))
    placed = ra.placed(system, sc.block["origin"][0], surface)
    chains = ra.section(placed, 0.0, 0.042, 5e-4)
    owner, pairs = ra.root_elements(chains, x, y, r, placed, lambda i, j: 1.125 * (r[i] + r[j]))
    assert {0, 1, 2} <= set(owner[owner >= 0].tolist())
    cross = [(i, j) for i, j in pairs if {owner[i], owner[j]} == {0, 1}]
    assert not cross, "the crossing roots are linked"
    lateral_links = [(i, j) for i, j in pairs if {owner[i], owner[j]} == {0, 2}]
    assert len(lateral_links) == 1
    # that link sits at the branching point (within two element radii)
    bx, bz = placed.roots[0].points[branch][[0, 2]]
    i, j = lateral_links[0]
    pe = i if owner[i] == 0 else j
    assert np.hypot(x[pe] - bx, y[pe] - bz) <= 2.5e-3
    # every other link joins one root's elements, neighbours along it (touching: centre distance ~ 2r)
    for i, j in pairs:
        assert owner[i] == owner[j] or (i, j) in lateral_links
        assert np.hypot(x[i] - x[j], y[i] - y[j]) <= 1.125 * (r[i] + r[j])
    # and along each root the links form chains: no root element of a root with several is left unlinked
    linked = {e for p in pairs for e in p}
    for k in (0, 1, 2):
        mine = set(np.flatnonzero(owner == k).tolist())
        assert len(mine - linked) <= max(1, len(mine) // 10), (k, len(mine), len(mine - linked))


def test_the_shipped_rsml_example_loads_and_makes_a_scene():
    import plantbox
    f = Path(plantbox.__file__).parent / "modelparameter/structural/rootsystem/B-23_Fichtl.rsml"
    system = ra.read_rsml(f)
    assert len(system.roots) == 123 and system.source["unit"] == "cm"
    pts = np.concatenate([r.points for r in system.roots])
    assert pts[:, 2].max() <= 1e-12 and pts[:, 2].min() < -0.1      # z up, below the surface
    assert all(r.radius > 0 for r in system.roots)
    assert all(r.parent < k for k, r in enumerate(system.roots))
    sc = scene_from_dict(small({"architecture": "rsml", "material": "root", "file": str(f)}, size=(0.12, 0.08)),
                         "rsml.yaml")
    assert sc.roots["elements"] > 20 and sc.roots["architecture"] == "rsml"


@pytest.mark.parametrize("case,roots,expect", [
    ("unknown parameter file", dict(WHEAT, parameters="no_such_plant.xml"), "unknown parameter file"),
    ("malformed RSML", {"architecture": "rsml", "material": "root", "file": "BAD"}, "malformed RSML"),
    ("misses the block", dict(WHEAT, section_y=5.0), "misses the block"),
    ("unknown architecture", {"architecture": "fractal", "material": "root"}, "unknown architecture"),
])
def test_bad_root_input_gets_one_line_and_exit_2(tmp_path, case, roots, expect):
    if roots.get("file") == "BAD":
        bad = tmp_path / "bad.rsml"
        bad.write_text("<rsml><metadata><unit>cm</unit></metadata><scene><plant><root><geometry>")
        roots = dict(roots, file=str(bad))
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(small(roots)))
    p = subprocess.run([sys.executable, "-m", "native_model", "resolve", str(path), "--out", str(tmp_path / "s.json")],
                       capture_output=True, text=True, cwd=ROOT)
    assert p.returncode == 2, p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and expect in p.stderr and "Traceback" not in p.stderr
    assert str(path) in p.stderr and "roots" in p.stderr


def test_the_engine_links_the_roots_at_t0(tmp_path):
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(small(dict(WHEAT))))
    sc = load_scene(path)
    p = subprocess.run([sys.executable, "-m", "native_model", "run", str(path), "--out", str(tmp_path / "o"),
                        "--quiet"], capture_output=True, text=True, cwd=ROOT)
    assert p.returncode == 0, p.stderr
    meta = json.loads((tmp_path / "o" / "meta.json").read_text())
    import pandas as pd
    ts = pd.read_csv(tmp_path / "o" / "timeseries.csv")
    assert int(ts["n_links"].iloc[0]) == sc.roots["links_at_start"] == meta["roots"]["links_at_start"]
    assert not [w for w in meta["warnings"] if "root links" in w]
    assert meta["roots"]["cplantbox"] == ra.cplantbox_version()


def test_a_scene_without_grown_roots_does_not_need_cplantbox(tmp_path):
    """plantbox is imported only where roots are grown or read: a straight-root scene parses with it
    made unimportable."""
    code = ("import sys; sys.modules['plantbox'] = None\n"
            "from native_model import load_scene\n"
            f"s = load_scene({str(ROOT / 'scenes/paper/fig09_root12_v04.yaml')!r})\n"
            "print(s.roots['root_length_density_cm_per_cm3'])")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert p.returncode == 0, p.stderr
    # 10 roots of 80 mm in a 120 x 80 x 42 mm slab: 10 x 8 cm / (12 x 8 x 4.2 cm^3)
    assert float(p.stdout) == pytest.approx(10 * 8 / (12 * 8 * 4.2), rel=1e-9)
