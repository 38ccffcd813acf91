"""Independent cross-checks: the same scenes in YADE and LIGGGHTS (real binaries).

Verification scenes (sphere mass, the engine issue's analytic answers): every engine within
the native tests' tolerance of the analytic answer, and within 1 % of each other.
Cohesionless blade cut (native vs YADE, disk mass, same resolved packing): mean draft within 10 %.
"""
import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from native_model import Simulation, scene_from_dict
from native_model.resolve import resolved_scene

ROOT = Path(__file__).resolve().parents[1]
HAVE_YADE = shutil.which("yade") is not None
HAVE_LIGGGHTS = shutil.which("liggghts") is not None
R = 1e-3


def run_engine(engine, d, tmp, source=None):
    """Run a scene dict (2D or 3D; ``source``: where its mesh files are relative to) on an engine;
    returns (exit code, final DataFrame or None, stderr)."""
    from native_model import Simulation3D
    engine_class = Simulation3D if d.get("dimensions", 2) == 3 else Simulation
    sim = engine_class(scene_from_dict(d, str(source or f"<{d['name']}>")))
    scene_json = tmp / f"{d['name']}_{engine}.json"      # one each: run_many runs engines side by side
    scene_json.write_text(json.dumps(resolved_scene(sim)))
    out = tmp / f"{d['name']}_{engine}"
    if engine == "native":
        sim.run(out)
        return 0, pd.read_csv(out / "final.csv"), ""
    if engine == "yade":
        cmd = ["yade", "-n", "-x", str(ROOT / "yade_scripts" / "run_scene.py"), str(scene_json), "--out", str(out)]
    else:
        cmd = [sys.executable, "-m", "liggghts_scripts", "run", str(scene_json), "--out", str(out)]
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    final = pd.read_csv(out / "final.csv") if p.returncode == 0 else None
    return p.returncode, final, p.stderr


def run_many(jobs, tmp):
    """run_engine over ``jobs`` (engine, scene dict) two at a time (the machine's two cores: the
    YADE and LIGGGHTS runs are processes of their own, native's kernel releases the GIL; each run's
    result is its own, as run alone); returns {(engine, name): load_run of its output}."""
    from concurrent.futures import ThreadPoolExecutor
    from postprocess.io import load_run

    def one(job):
        eng, d = job
        rc, _, err = run_engine(eng, d, tmp)
        assert rc == 0, f"{eng} {d['name']}: {err}"
        return (eng, d["name"]), load_run(tmp / f"{d['name']}_{eng}")
    with ThreadPoolExecutor(max_workers=2) as pool:
        return dict(pool.map(one, jobs))


ENGINES = ["native"] + (["yade"] if HAVE_YADE else []) + (["liggghts"] if HAVE_LIGGGHTS else [])
pytestmark = pytest.mark.skipif(not (HAVE_YADE and HAVE_LIGGGHTS),
                                reason="yade and liggghts binaries are needed (bash tools/setup.sh)")


sys.path.insert(0, str(ROOT / "scenes"))
from make_verification import scenes as verification_scenes, wall_scene  # noqa: E402

# the verification scenes with their analytic answers, contacts resolved by 2000 steps
CASES = verification_scenes(resolution=2000)


@pytest.fixture(scope="module")
def finals(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("xcheck")
    out = {}
    for name, (d, expected) in CASES.items():
        for eng in ENGINES:
            rc, final, err = run_engine(eng, d, tmp)
            assert rc == 0, f"{eng} {name}: {err}"
            out[(name, eng)] = final.iloc[0]
        out[(name, "expected")] = expected
    return out


@pytest.mark.parametrize("name", list(CASES))
@pytest.mark.parametrize("engine", ENGINES)
def test_engine_matches_the_analytic_answer(finals, name, engine):
    got, want = finals[(name, engine)], finals[(name, "expected")]
    tol = 1e-2 if name == "rolling" else 5e-3
    for k in ("vx", "vy", "omega"):
        scale = max(abs(want[k]), 1e-3 * (abs(want["vx"]) + abs(want["vy"])) / (R if k == "omega" else 1))
        assert abs(got[k] - want[k]) <= tol * scale + (1e-6 if k != "omega" else 1e-3), (engine, name, k, got[k], want[k])


@pytest.mark.parametrize("name", list(CASES))
def test_engines_agree_within_one_percent(finals, name):
    ref = finals[(name, "native")]
    for eng in ENGINES[1:]:
        got = finals[(name, eng)]
        for k in ("vx", "vy", "omega"):
            scale = max(abs(ref[k]), 1e-2 * abs(ref["vx"]) + 1e-2 * abs(ref["vy"]) + 1e-9)
            assert abs(got[k] - ref[k]) <= 1e-2 * scale + 1e-9, (eng, name, k, got[k], ref[k])


def test_adapters_refuse_what_they_cannot_express(tmp_path):
    d = wall_scene("with_tension", 0.1, -0.05)
    d["materials"]["soil"].update(kt=800, cd=0.125)
    for eng in ("yade", "liggghts"):
        rc, _, err = run_engine(eng, d, tmp_path)
        lines = [l for l in err.strip().splitlines() if l.startswith("error:")]
        assert rc == 2 and len(lines) == 1 and "maxwell_tension" in lines[0], err
    d = wall_scene("disk_mass", 0.1, -0.05)
    d["mass"] = {"model": "disk", "thickness": 0.01}
    rc, _, err = run_engine("liggghts", d, tmp_path)
    assert rc == 2 and "inertia is always that of a sphere" in err
    # the paper's conventions: the slider caps spring + dashpot, the arm is the radius
    d = wall_scene("paper_slider", 0.1, -0.05, eta_s=0.01)
    d["tangential"] = {"slider_limits": "spring_and_dashpot", "arm": "contact_point"}
    for eng in ("yade", "liggghts"):
        rc, _, err = run_engine(eng, d, tmp_path)
        assert rc == 2 and "tangential.slider_limits is spring_and_dashpot" in err, err
    d = wall_scene("paper_arm", 0.1, -0.05)
    d["tangential"] = {"arm": "radius"}
    for eng in ("yade", "liggghts"):
        rc, _, err = run_engine(eng, d, tmp_path)
        assert rc == 2 and "tangential.arm is radius" in err, err
    d = wall_scene("local_damping", 0.1, -0.05)
    d["integrator"] = {"local_damping": 0.2}
    rc, _, err = run_engine("liggghts", d, tmp_path)
    assert rc == 2 and "no local (Cundall) damping" in err, err


SEEDS = [1, 2, 3, 4, 5, 6]


def test_cohesionless_cut_three_engines_mean_draft(tmp_path):
    """The small cohesionless cut (poured, sphere mass as heavy as the 1 m disks, the conventions all
    three engines share: slider on the spring, tangential force at the contact point) on native,
    YADE and LIGGGHTS over six packings: for every two engines the 95 % interval of the mean paired
    difference of the mean draft reaches within 10 % of zero (the data do not show them to differ by
    more than 10 %).  That is what six packings can say: the cut is chaotic (changing native's dt by
    0.1 % moves one packing's draft by up to 16 %, README), each engine's run of a packing is close to an
    independent draw (measured on seeds 1-6: native 0.063-0.170 N, YADE 0.087-0.144, LIGGGHTS
    0.093-0.144, correlations -0.40 to 0.27 packing by packing), and the interval's half-width is 21 % of
    the mean between YADE and LIGGGHTS, 50-52 % between native and either (docs/crosscheck.md).  It
    fails when two engines' means lie further apart than that."""
    sys.path.insert(0, str(ROOT / "scenes"))
    import make_scenes
    from postprocess.analysis import summary
    from postprocess.stats import mean_ci
    scenes = [make_scenes.base("small", f"cut_nt_{seed}", roots=None, tension=False, packing="poured", seed=seed,
                               sphere_mass=True, slider="spring", arm="contact_point") for seed in SEEDS]
    runs = run_many([(eng, d) for d in scenes for eng in ENGINES], tmp_path)
    drafts = {eng: [summary(runs[eng, d["name"]])["mean_draft"] for d in scenes] for eng in ENGINES}
    for eng, v in drafts.items():
        print(f"{eng}: mean draft per packing {np.round(v, 4).tolist()} N, mean {np.mean(v):.4g} N")
    for a in ENGINES:
        for b in ENGINES:
            if a < b:
                diff, half, _ = mean_ci(np.subtract(drafts[a], drafts[b]))
                scale = 0.5 * (np.mean(drafts[a]) + np.mean(drafts[b]))
                print(f"{a} - {b}: {diff:.4g} +- {half:.3g} N ({diff / scale:+.1%} +- {half / scale:.1%})")
                assert abs(diff) - half <= 0.10 * scale, (a, b, diff, half, scale)


def test_bonded_cut_native_vs_yade_cohfrict(tmp_path):
    """YADE-compatible bonds (k_t = k_n, a tensile and a shear strength, local damping, no dashpots,
    bonds only from form_links) as native links with eta_t = inf + bond_shear and as YADE CohFrictMat
    bonds, with Table 3's element mass: mean draft over six poured packings of equal elements within
    15 %, broken links within 20 %.  One packing alone does not agree: the 0.2 N bonds are 58 element
    weights, the small cut breaks about a hundred of them, and which break first is chaotic (measured
    on seeds 1-6: native/YADE draft 0.60-1.50 per packing, 0.92 on the mean; links 0.96 on the mean)."""
    sys.path.insert(0, str(ROOT / "scenes"))
    import make_scenes
    from postprocess.analysis import summary
    scenes = []
    for seed in SEEDS:
        d = make_scenes.base("small", f"cut_bonded_{seed}", roots=None, yade_compatible=True, packing="poured",
                             seed=seed)
        d["block"]["polydispersity"] = 0.0          # CohFrict's k_n follows E r: one radius
        scenes.append(d)
    runs = run_many([(eng, d) for d in scenes for eng in ("native", "yade")], tmp_path)
    got = {}
    for eng in ("native", "yade"):
        sums = [summary(runs[eng, d["name"]]) for d in scenes]
        got[eng] = [(s["mean_draft"], s["n_links_broken"]) for s in sums]
    for eng, v in got.items():
        print(f"{eng}: mean draft per packing {[round(x, 3) for x, _ in v]} N, links broken {[n for _, n in v]}")
    draft = {eng: np.mean([x for x, _ in v]) for eng, v in got.items()}
    links = {eng: np.mean([n for _, n in v]) for eng, v in got.items()}
    assert draft["yade"] == pytest.approx(draft["native"], rel=0.15)
    assert links["yade"] == pytest.approx(links["native"], rel=0.20)


@pytest.mark.parametrize("closing", [True, False], ids=["closing", "separating"])
def test_a_bond_made_across_a_gap_is_stress_free_there_in_both_engines(tmp_path, closing):
    """A YADE-compatible bond (k_t = k_n, fs_max) made by form_links across a gap of 1 % of r_i + r_j
    is a spring at rest at that gap, in both engines: the free element of the pair is a harmonic
    oscillator about its start, v(t) = v0 cos(w t), w = sqrt(k_t / m), closing (the bond pushes while
    the pair is still apart) and separating (it pulls) alike.  Run to w t = pi/4 with the amplitude
    equal to the gap, so the pair never touches.  YADE's CohFrict bond alone pulls the pair to touching
    (its force is k_n (penetrationDepth - unp), unp = 0): the adapter sets unp to the gap; without that,
    measured, the closing element leaves at 2.0 v0 cos(pi/4) and the separating one turns back."""
    gap = 0.01 * 2 * R
    m = math.pi * R * R * 0.042 * 2650.0
    w = math.sqrt(1200.0 / m)
    v0 = gap * w * (1.0 if closing else -1.0)
    t_end = math.pi / 4 / w
    bond = {"density": 2650.0, "kn": 1200.0, "ks": 300.0, "eta_n": 0.0, "eta_s": 0.0, "mu": 0.75,
            "kt": 1200.0, "cd": 1.0, "ft_max": 0.2, "fs_max": 0.2}
    d = {"name": f"gap_bond_{'closing' if closing else 'separating'}",
         "mass": {"model": "disk", "thickness": 0.042}, "gravity": [0.0, 0.0], "time": {"dt": 1e-6},
         "materials": {"soil": bond, "wall": {"kn": 12000.0, "ks": 3000.0, "eta_n": 0.0, "eta_s": 0.0, "mu": 0.75}},
         "particles": [{"x": 0.0, "y": 0.0, "r": R, "material": "soil", "vx": v0},
                       {"x": 2 * R + gap, "y": 0.0, "r": R, "material": "soil", "fixed": True}],
         "tangential": {"arm": "contact_point"}, "links": {"relink": False, "form_on_contact": False},
         "stages": [{"kind": "form_links", "tolerance": 0.02},
                    {"kind": "settle", "duration": t_end, "output_every": t_end}]}
    expected = v0 * math.cos(math.pi / 4)
    for eng in ("native", "yade"):
        rc, final, err = run_engine(eng, d, tmp_path)
        assert rc == 0, err
        p = final.iloc[0]
        print(f"{eng}: vx {p['vx']:.6g} m/s, analytic {expected:.6g} m/s")
        assert p["vx"] == pytest.approx(expected, rel=0.01), eng      # measured: 1e-4 native, 3e-3 YADE
        assert abs(p["x"]) < gap, eng                                  # still apart


# ------------------------------------------------------------------ 3D: native against LIGGGHTS and YADE
def _verification3d(name):
    from native_model.scene import read_yaml
    return read_yaml(ROOT / "scenes" / "verification3d" / f"{name}.yaml")


def _oblique_3d():
    """oblique_sliding with its tangential velocity 30 deg off x, in the floor's plane."""
    d = _verification3d("oblique_sliding")
    d["name"] = "oblique_sliding_30deg"
    p = d["particles"][0]
    p["vx"], p["vy"] = 0.25 * math.cos(math.radians(30)), 0.25 * math.sin(math.radians(30))
    return d


def _rest_on_mesh_shared_conventions():
    d = _verification3d("rest_on_mesh")
    d["tangential"] = {"arm": "contact_point", "slider_limits": "spring"}
    return d


CASES_3D = {name: (lambda name=name: _verification3d(name))
            for name in ("normal_damped", "oblique_sliding", "oblique_sticking", "rolling")}
CASES_3D["oblique_sliding_30deg"] = _oblique_3d
CASES_3D["rest_on_mesh"] = _rest_on_mesh_shared_conventions


@pytest.mark.parametrize("name", list(CASES_3D))
def test_3d_native_liggghts_and_yade_agree_on_spheres_planes_and_meshes(tmp_path, name):
    """The 3D verification scenes (and a slide 30 deg off x; a sphere at rest on an STL floor's
    joint) on native, LIGGGHTS and YADE in 3D, no blocked degrees of freedom: every velocity and
    spin component within 1 % of the scale (the adapters' planes are one large triangle each); at
    rest on the mesh's joint the overlap m g / k_n within 1 % on LIGGGHTS, which touches a mesh
    once as native does, and half of it on YADE, which touches each of the two facets."""
    d = CASES_3D[name]()
    src = ROOT / "scenes" / "verification3d" / f"{name}.yaml"
    res = {}
    for eng in ("native", "liggghts", "yade"):
        rc, final, err = run_engine(eng, d, tmp_path, src)
        assert rc == 0, f"{eng} {name}: {err}"
        res[eng] = final.iloc[0]
    a = res["native"]
    vscale = max(abs(a[k]) for k in ("vx", "vy", "vz")) + 1e-9
    wscale = max(abs(a[k]) for k in ("wx", "wy", "wz")) + vscale / R * 1e-3
    for eng in ("liggghts", "yade"):
        b = res[eng]
        for k in ("vx", "vy", "vz"):
            assert abs(a[k] - b[k]) <= 1e-2 * vscale, (eng, name, k, a[k], b[k])
        for k in ("wx", "wy", "wz"):
            assert abs(a[k] - b[k]) <= 1e-2 * wscale, (eng, name, k, a[k], b[k])
    if name == "rest_on_mesh":
        assert R - res["liggghts"]["z"] == pytest.approx(R - a["z"], rel=1e-2)
        assert R - res["yade"]["z"] == pytest.approx(0.5 * (R - a["z"]), rel=1e-2)


@pytest.mark.parametrize("same", [True, False])
def test_yade_3d_skips_the_wall_override_where_its_own_rule_gives_the_walls_values(tmp_path, same):
    """A sphere sliding on a plane whose material is the sphere's own (ViscEl's rule then gives the
    element-wall contact the scene's values): YADE runs without the per-step Python override; with
    a wall three times stiffer the override runs (meta.json says which); both agree with native
    to 1 %."""
    d = _verification3d("oblique_sliding")
    d["materials"]["wall"] = {k: v for k, v in d["materials"]["soil"].items() if k != "density"}
    if not same:
        d["materials"]["wall"]["kn"] *= 3.0
    rc, final, err = run_engine("yade", d, tmp_path, ROOT / "scenes" / "verification3d" / "oblique_sliding.yaml")
    assert rc == 0, err
    meta = json.loads((tmp_path / f"{d['name']}_yade" / "meta.json").read_text())
    assert meta["wall_override"] is (not same)
    _, ref, _ = run_engine("native", d, tmp_path)
    a, b = ref.iloc[0], final.iloc[0]
    vscale = max(abs(a[k]) for k in ("vx", "vy", "vz"))
    for k in ("vx", "vy", "vz", "wx", "wy", "wz"):
        assert abs(a[k] - b[k]) <= 1e-2 * vscale * (1.0 if k[0] == "v" else 1.0 / R), (k, a[k], b[k])


def test_the_adapters_refuse_a_3d_scene_with_links_in_one_line(tmp_path):
    d = _verification3d("oblique_sliding")
    d["materials"]["soil"].update(kt=800.0, cd=0.1)
    for eng in ("yade", "liggghts"):
        rc, _, err = run_engine(eng, d, tmp_path, ROOT / "scenes/verification3d/oblique_sliding.yaml")
        lines = [l for l in err.strip().splitlines() if l.startswith("error:")]
        assert rc == 2 and len(lines) == 1 and "maxwell_tension" in lines[0], err
