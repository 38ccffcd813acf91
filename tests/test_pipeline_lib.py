"""The pipeline's logic (workflow/lib, imported as ``pipeline``) without Snakemake: scene ids, packings,
sweep variants, shared consolidations, which engine runs what, the studies' checks and runs."""
import json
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
    state_of, owner = scenes.shared_consolidations(variants, signature)
    assert set(state_of) == {"a", "b", "c"} and len(set(state_of.values())) == 1
    assert list(owner.values()) == ["a"]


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
