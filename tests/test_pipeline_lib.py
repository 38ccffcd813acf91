"""The pipeline's logic (workflow/lib, imported as ``pipeline``) without Snakemake: scene ids, packings,
sweep variants, shared consolidations, which engine runs what, the studies' checks and runs."""
import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from native_model import load_scene, scene_from_dict, signature
from pipeline import ConfigError
from pipeline import engines, scenes, studies

ROOT = Path(__file__).resolve().parents[1]
SMALL = ROOT / "scenes" / "small"
CAPS = {e: json.loads((ROOT / f"{e}_scripts" / "capabilities.json").read_text()) for e in ("yade", "liggghts")}


def test_scene_ids_are_folder_and_file_and_a_clash_is_one_line():
    assert scenes.scene_id("scenes/small/fig09_root12_v04.yaml") == "small_fig09_root12_v04"
    ids = scenes.unique_ids([SMALL / "fig07_tension.yaml", SMALL / "fig07_tension.yaml"], "scenes")
    assert list(ids) == ["small_fig07_tension"]
    with pytest.raises(ConfigError, match="both scene 'small_fig07_tension'"):
        scenes.unique_ids([SMALL / "fig07_tension.yaml", "elsewhere/small/fig07_tension.yaml"], "scenes")


def test_a_packing_changes_the_seed_and_nothing_else():
    hex_ = yaml.safe_load((SMALL / "fig09_root12_v04.yaml").read_text())
    same = scenes.with_packing(json.loads(json.dumps(hex_)), 0, 0.05)
    assert same == hex_
    p3 = scenes.with_packing(json.loads(json.dumps(hex_)), 3, 0.05)
    assert p3["block"]["seed"] == 3 and p3["block"]["jitter"] == 0.05
    p3["block"].pop("seed"), p3["block"].pop("jitter")
    assert p3 == hex_
    poured = {"block": {"packing": "poured", "seed": 0}}
    assert scenes.with_packing(poured, 2, 0.05) == {"block": {"packing": "poured", "seed": 2}}
    grown = {"block": {"packing": "hex"}, "roots": {"architecture": "cplantbox", "seed": 5}}
    assert scenes.with_packing(grown, 2, 0.05)["roots"]["seed"] == 2005


def test_packing_yaml_is_the_scene_on_its_packing_and_valid():
    text = scenes.packing_yaml(SMALL / "fig09_root12_v04.yaml", 2, 0.05, "studies.findings")
    assert text.startswith(f"# {SMALL / 'fig09_root12_v04.yaml'}, packing 2 (studies.findings)\n")
    d = yaml.safe_load(text)
    sc = scene_from_dict(d, "<p2>")
    assert sc.block["seed"] == 2 and d["name"].endswith("__p2")
    with pytest.raises(ConfigError, match="needs a block section"):
        scenes.packing_yaml(ROOT / "scenes" / "verification" / "two_disks.yaml", 1, 0.05, "studies.findings")


def test_sweep_variants_are_every_combination_on_every_packing():
    study = {"base": str(SMALL / "fig12_simple_soil.yaml"), "vary": {"blade.depth": [0.01, 0.012],
                                                                   "blade.speed": [0.2, 0.4, 0.8]}}
    one = scenes.sweep_variants("s", study, scene_from_dict)
    assert len(one) == 6 and all(v["packing"] == 0 for v in one.values())
    three = scenes.sweep_variants("s", dict(study, packings=3), scene_from_dict)
    assert len(three) == 18 and {v["packing"] for v in three.values()} == {1, 2, 3}
    v = three["sweep_s__v05_p2"]
    assert v["values"] == {"blade.depth": 0.012, "blade.speed": 0.8}
    assert v["scene"].blade["depth"] == 0.012 and v["scene"].block["seed"] == 2
    assert yaml.safe_load(v["yaml"])["blade"]["speed"] == 0.8
    with pytest.raises(ConfigError, match="blades.depth: the base scene has no section 'blades'"):
        scenes.sweep_variants("s", {"base": study["base"], "vary": {"blades.depth": [0.01]}}, scene_from_dict)


def test_cuts_that_differ_only_in_the_blade_share_one_consolidation():
    base = yaml.safe_load((SMALL / "fig12_simple_soil.yaml").read_text())
    variants = {}
    for name, change in (("a", {}), ("b", {"speed": 0.8}), ("c", {"depth": 0.01})):
        d = json.loads(json.dumps(base))
        d["blade"].update(change)
        variants[name] = scene_from_dict(d, name)
    d = json.loads(json.dumps(base))
    d["stages"][0]["duration"] *= 2            # another consolidation
    variants["d"] = scene_from_dict(d, "d")
    state_of, owner, tries = scenes.shared_consolidations(variants, signature)
    assert set(state_of) == {"a", "b", "c"} and len({tuple(v) for v in state_of.values()}) == 1
    assert list(owner.values()) == ["a"] and list(tries.values()) == [[]]


def test_a_larger_c_d_tries_the_states_of_the_smaller_ones_first():
    """The paper's c_d family (fig08 at c_d 0.04 and 0.16, fig09 and fig13 at 0.125, one key without
    c_d): the smallest (0.04) makes a state; fig09 and fig13 (two scenes, one signature) make one that
    is first sought in 0.04's; 0.16 alone makes none and tries 0.04's, then 0.125's; a scene of
    another consolidation shares nothing."""
    from native_model import consolidation_key
    sc = {}
    for name in ("fig08_cd04", "fig08_cd16", "fig09_root12_v04", "fig13_root12_v08", "fig12_simple_soil"):
        sc[name] = load_scene(SMALL / f"{name}.yaml")
    state_of, owner, tries = scenes.shared_consolidations(sc, signature, consolidation_key)
    s04, s125 = state_of["fig08_cd04"], state_of["fig09_root12_v04"]
    assert len(s04) == len(s125) == 1 and state_of["fig13_root12_v08"] == s125
    assert owner[s04[0]] == "fig08_cd04" and owner[s125[0]] == "fig09_root12_v04"
    assert tries[s04[0]] == [] and tries[s125[0]] == s04
    assert state_of["fig08_cd16"] == s04 + s125
    assert "fig12_simple_soil" not in state_of and len(owner) == 2
    # without the key, only the one signature shares
    state_of, owner, _ = scenes.shared_consolidations(sc, signature)
    assert set(state_of) == {"fig09_root12_v04", "fig13_root12_v08"} and len(owner) == 1


@pytest.mark.parametrize("name,yade,liggghts", [
    ("small/cut_no_tension.yaml", True, False),             # LIGGGHTS: spheres only (no disk mass model)
    ("small/cut_bonded_yade.yaml", True, False),            # links as YADE's bonds
    ("small/fig09_root12_v04.yaml", False, False),          # links re-form on contact; LIGGGHTS has none
    ("small/rolling_root12_v04.yaml", False, False),
    ("verification/rolling.yaml", True, True),
])
def test_which_engine_can_run_a_scene(name, yade, liggghts):
    from native_model import Simulation, resolved_scene
    sc = load_scene(ROOT / "scenes" / name)
    resolved = lambda: resolved_scene(Simulation(sc, allow_unstable_dt=True))  # noqa: E731
    assert engines.can_run("native", sc, resolved, None) == (True, "")
    ok, why = engines.can_run("yade", sc, resolved, CAPS["yade"])
    assert ok == yade and (ok or why)
    if liggghts is not None:
        ok, why = engines.can_run("liggghts", sc, resolved, CAPS["liggghts"])
        assert ok == liggghts and (ok or why)


@pytest.mark.parametrize("name", ["small3d/slab_cut.yaml", "small3d/slab_cut_roots12.yaml"])
def test_a_staged_3d_scene_runs_on_native_alone_without_resolving_it(name):
    sc = load_scene(ROOT / "scenes" / name)

    def resolved():
        raise AssertionError("a staged 3D scene is refused before it is resolved")
    assert engines.can_run("native", sc, resolved, None) == (True, "")
    for engine in ("yade", "liggghts"):
        ok, why = engines.can_run(engine, sc, resolved, CAPS[engine])
        assert not ok and "staged 3D" in why


def test_the_theory_study_is_checked_against_the_sweeps():
    sweeps = {"depth": {"vary": {"blade.depth": [0.01]}}, "speed": {"vary": {"blade.speed": [0.4]}}}
    studies.check_theory({"t": {"sweeps": ["depth"]}}, sweeps)
    for theory, msg in (({"t": {"sweeps": ["nope"]}}, "'nope' is not a sweep"),
                        ({"t": {"sweeps": ["speed"]}}, "vary blade.depth alone"),
                        ({"depth": {"sweeps": ["depth"]}}, "the name is a sweep's too"),
                        ({"t": {"sweeps": ["depth"], "lab": {"colour": 1}}}, "unknown option 'colour'"),
                        ({"t": {"sweeps": ["depth"], "lab": {"tests": ["tension"]}}}, "list both")):
        with pytest.raises(ConfigError, match=msg):
            studies.check_theory(theory, sweeps)
    assert studies.lab_options({"pressures": [500, 1000.0], "samples": 2}) == "--pressures 500,1000 --samples 2"
    assert studies.lab_options({"seat_window": 10}) == "--seat-window 10"


def test_every_lab_option_of_the_config_is_an_option_of_the_lab_and_of_the_schema():
    """A theory study's lab options become soil_lab's flags: each flag is one the lab's parser knows,
    and each key one the config schema lets through (a key missing from either is refused late, in
    the lab's job, or early, as unknown)."""
    help_text = subprocess.run([sys.executable, "-m", "soil_lab", "x.yaml", "--help"], capture_output=True,
                               text=True, cwd=ROOT).stdout
    schema = yaml.safe_load((ROOT / "workflow" / "schemas" / "config.schema.yaml").read_text())
    lab = schema["properties"]["studies"]["properties"]["theory"]["additionalProperties"]["properties"]["lab"]
    assert set(lab["properties"]) == set(studies.LAB_OPTIONS)
    for key, flag in studies.LAB_OPTIONS.items():
        assert flag in help_text, (key, flag)


def test_the_work_precision_runs_and_the_targets_of_the_default_config():
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    wp = cfg["studies"]["work_precision"]
    wp_scenes = {scenes.scene_id(s["file"]): s for s in wp["scenes"]}
    runs = studies.wp_runs(wp, wp_scenes, lambda base: ["native", "yade"])
    n_frac, repeats = len(wp["fractions"]), int(wp.get("repeats", 1))
    n_ref = sum(2 for s in wp["scenes"] if s.get("reference") == "native")
    assert len(runs) == len(wp_scenes) * n_frac * repeats * 2 + n_ref
    cut = wp.get("cut")
    if cut:
        cr = studies.wp_cut_runs(cut, ["native", "yade"])
        assert len(cr) == int(cut["packings"]) * (2 * len(cut["factors"]) + 1)
        assert {k for _, k in cr.values()} == set(range(1, int(cut["packings"]) + 1))
    targets = studies.study_targets(cfg["studies"])
    assert "results/studies/work_precision/table.csv" in targets
    assert studies.packing_runs("scenes/paper/fig12_simple_soil.yaml", 2) == [
        "paper_fig12_simple_soil", "paper_fig12_simple_soil__p1", "paper_fig12_simple_soil__p2"]
    assert studies.bench_options({"full": True, "repeat_external": 3}) == " --full --repeat-external 3"
    assert studies.bench_options(True) == ""


# ------------------------------------------------------------------ the config's names (issue: new users)
from native_model.scene_keys import dotted_key  # noqa: E402
from pipeline import checks, report_hint  # noqa: E402
from postprocess import measures as pm  # noqa: E402


def _sweep(**change):
    st = {"base": str(SMALL / "fig09_root12_v04.yaml"), "vary": {"blade.depth": [0.01, 0.012]},
          "measures": ["mean_draft"]}
    st.update(change)
    return {"s": st}


@pytest.mark.parametrize("change,expect", [
    ({"measures": ["mean_drafts"]}, "'mean_drafts' is not a measure; use some of: mean_draft"),
    ({"vary": {"depth": [0.01]}}, "did you mean blade.depth?"),
    ({"vary": {"radius": [0.01]}}, "did you mean block.radius?"),
    ({"vary": {"materials.roots.kt": [1.0]}}, "materials has no 'roots'; it has: soil, root, wall (closest: root)"),
    ({"vary": {"blade.dept": [0.01]}}, "blade has no key 'dept' the scene format knows (docs/scene_reference.md) (closest: depth)"),
    ({"vary": {"blades.depth": [0.01]}}, "the base scene has no 'blades'"),
    ({"reference": {"blade.depth": 0.02}}, "reference.blade.depth: 0.02 is not a value the sweep runs; use one of: 0.01, 0.012"),
    ({"reference": {"blade.speed": 0.4}}, "give one value of each varied key (blade.depth)"),
    ({"base": "scenes/small/fig09_root12_v4.yaml"}, "no such scene file (closest: scenes/small/fig09_root12_v04.yaml)"),
])
def test_every_name_a_sweep_uses_is_checked_with_the_closest(change, expect, monkeypatch):
    monkeypatch.chdir(ROOT)
    with pytest.raises(ConfigError) as err:
        checks.check_sweeps(_sweep(**change), pm.numeric(), dotted_key)
    assert expect in str(err.value)
    checks.check_sweeps(_sweep(), pm.numeric(), dotted_key)                 # the sweep as written is fine
    checks.check_sweeps(_sweep(vary={"blade.ramp": [0.0]}), pm.numeric(), dotted_key)   # a key the base omits


def test_engines_and_scene_files_are_checked_with_the_closest(monkeypatch):
    monkeypatch.chdir(ROOT)
    with pytest.raises(ConfigError, match=r"'ligghts' is not an engine.*\(closest: liggghts\)"):
        checks.check_config({"engines": ["native", "ligghts"], "scenes": []}, pm.numeric(), dotted_key)
    with pytest.raises(ConfigError, match="scenes: scenes/small/fig07.yaml: no such scene file"):
        checks.check_config({"engines": ["native"], "scenes": ["scenes/small/fig07.yaml"]}, pm.numeric(), dotted_key)
    checks.check_config(yaml.safe_load((ROOT / "config/study_example.yaml").read_text()), pm.numeric(), dotted_key)


def test_the_report_hint_names_the_last_runs_config(tmp_path):
    last = tmp_path / "last.json"
    assert report_hint.hint(last, [], ["snakemake", "--report", "r.zip"]) == ""          # no run recorded
    last.write_text(json.dumps(["config/my_depth.yaml"]))
    h = report_hint.hint(last, [], ["snakemake", "--report", "r.zip"])
    assert h.endswith("its report is: snakemake --report r.zip --configfile config/my_depth.yaml")
    assert report_hint.hint(last, ["config/my_depth.yaml"], ["--report", "r.zip"]) == ""


def test_a_sweep_compares_each_variant_with_its_reference_over_the_packings():
    """Paired differences on synthetic packings with known effects: +2 everywhere (each packing's own
    noise cancels), 0 on average; Holm's adjusted p over all comparisons."""
    import numpy as np
    import pandas as pd
    from postprocess.stats import holm
    from postprocess.sweeps import compare_to_reference
    rng = np.random.default_rng(3)
    noise = rng.normal(0, 1.0, 6)            # one value per packing, shared by the variants
    rows = []
    for depth, shift in ((0.01, 0.0), (0.02, 2.0), (0.03, 0.0)):
        for k in range(1, 7):
            rows.append({"blade.depth": depth, "packing": k, "status": "ok",
                         "mean_draft": 5.0 + noise[k - 1] + shift + (rng.normal(0, 0.05) if depth == 0.03 else 0.0)})
    table = pd.DataFrame(rows)
    comp = compare_to_reference(table, ["blade.depth"], ["mean_draft"], {"blade.depth": 0.01})
    assert list(comp["blade.depth"]) == [0.02, 0.03]
    two = comp.iloc[0]
    assert two["diff_mean"] == pytest.approx(2.0, abs=1e-12) and two["verdict"] == "higher" and two["n"] == 6
    assert comp.iloc[1]["verdict"] == "inconclusive" and abs(comp.iloc[1]["diff_mean"]) < 0.1
    np.testing.assert_allclose(comp["p_holm"], holm(comp["p"].to_numpy()))
    assert compare_to_reference(table, ["blade.depth"], ["mean_draft"], None).empty


def test_every_summary_measure_has_one_name_a_unit_and_a_definition(tmp_path):
    """The measures table covers every key a cut's and a slump's summary give (run on the small cut
    and the small slump here), and docs/measures.md is what it writes."""
    import subprocess
    import sys
    from native_model import Simulation
    from postprocess.analysis import summary
    from postprocess.io import load_run
    assert (ROOT / "docs/measures.md").read_text() == pm.markdown(), \
        "docs/measures.md is stale: python -m postprocess measures --out docs/measures.md"
    p = subprocess.run([sys.executable, "-m", "postprocess", "measures"], capture_output=True, text=True, cwd=ROOT)
    assert p.returncode == 0 and p.stdout == pm.markdown()
    for name in ("fig12_simple_soil", "fig07_tension"):
        out = tmp_path / name
        Simulation(load_scene(SMALL / f"{name}.yaml")).run(out)
        s = summary(load_run(out))
        missing = [k for k in s if pm.lookup(k) is None]
        assert not missing, missing
        meta = json.loads((out / "meta.json").read_text())
        assert set(meta["units"]["columns"]) == set(meta["columns"]) | {"id", "material", "x", "y", "r", "vx", "vy",
                                                                         "omega", "theta", "fixed"}
    for old in ("link_breaks", "links_broken_in_cut"):           # one name per quantity
        assert old not in pm.MEASURES


def test_the_crack_map_draws_every_intact_link_and_marks_the_detached(tmp_path):
    """postprocess figures' crack map, on the small linked cut: one line per intact link of links.csv,
    and the elements it marks as holding no link are the summary's detached_elements (counted
    independently, from the linked groups)."""
    from native_model import Simulation
    from postprocess import plots
    from postprocess.analysis import summary
    from postprocess.io import load_run
    out = tmp_path / "cut"
    Simulation(load_scene(SMALL / "fig12_simple_soil.yaml")).run(out)
    run = load_run(out)
    got = plots.crack_map(run, tmp_path / "cracks.png")
    assert (tmp_path / "cracks.png").stat().st_size > 10_000
    assert got["links_drawn"] == len(run.links) > 0
    assert got["elements_without_link"] == summary(run)["detached_elements"]
