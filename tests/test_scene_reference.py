"""The scene format as a table (native_model/scene_keys.py): the reference page is written from it, the
JSON Schema too, and the validator takes its keys from it; every shipped scene is valid under the schema,
and the schema refuses what the validator refuses by key (an unknown key, a missing one, a bad choice)."""
import json
import subprocess
import sys
from pathlib import Path

import jsonschema
import pytest

from native_model import scene, scene_keys as K
from native_model import builders
from native_model.laws import ALWAYS, LAWS
from native_model.scene import read_yaml, three

ROOT = Path(__file__).resolve().parents[1]
SCENES = sorted(p for p in (ROOT / "scenes").rglob("*.yaml") if p.name != "expected.yaml")


def test_the_reference_page_is_what_the_table_writes():
    """docs/scene_reference.md equals `python -m native_model reference` (rewrite it with --out)."""
    page = (ROOT / "docs" / "scene_reference.md").read_text()
    assert page == K.reference_markdown(), "docs/scene_reference.md is stale: python -m native_model reference --out docs/scene_reference.md"
    p = subprocess.run([sys.executable, "-m", "native_model", "reference"], capture_output=True, text=True, cwd=ROOT)
    assert p.returncode == 0 and p.stdout == page


def test_every_section_and_choice_is_the_validators():
    """The table names the validator's sections in its order with the same required ones, and the
    choices of every enum key are the constants the validator checks against; the material keys every
    material must give are those of the laws every contact runs (the law registry's `required`)."""
    assert [s.name for s in K.SECTIONS] == list(scene.SECTIONS)
    assert {s.name for s in K.SECTIONS if s.required} == {k for k, (_, req) in scene.SECTIONS.items() if req}
    enum = {k.name: [v.strip() for v in k.allowed.split("|")] for keys in (K.BLOCK, K.ROOTS, K.BLADE)
            for k in keys if k.kind == "enum"}
    assert enum["packing"] == ["hex", "poured"] and enum["orientation"] == ["vertical", "horizontal"]
    assert enum["form"] == list(scene.ROOT_FORMS) and enum["contacts"] == list(scene.BLADE_CONTACTS)
    assert enum["bevel"] == list(builders.BEVELS)
    tang = {k.name: [v.strip() for v in k.allowed.split("|")] for k in K.BY_NAME["tangential"].keys}
    assert {k: list(v[0]) for k, v in scene.TANGENTIAL_OPTIONS.items()} == tang
    model = [v.strip() for v in K.BY_NAME["mass"].keys[0].allowed.split("|")]
    assert model == list(scene.MASS_MODELS)
    assert set(K.required(K.MATERIAL)) == {k for law in ALWAYS for k in LAWS[law].required}
    assert set(K.names(K.MATERIAL)) == {"density"} | {k for law in LAWS.values() for k in law.keys} | {"kr", "mu_r"}
    assert list(scene.STAGE_KINDS) == list(K.STAGES)
    assert list(three.SECTIONS_3D) == list(K.SECTIONS_3D)          # a 3D scene's sections, in order


def test_schema_command_prints_a_valid_schema():
    p = subprocess.run([sys.executable, "-m", "native_model", "schema"], capture_output=True, text=True, cwd=ROOT)
    assert p.returncode == 0
    schema = json.loads(p.stdout)
    jsonschema.Draft202012Validator.check_schema(schema)
    assert schema == json.loads(json.dumps(K.json_schema()))


@pytest.mark.parametrize("path", SCENES, ids=[str(p.relative_to(ROOT / "scenes")) for p in SCENES])
def test_every_shipped_scene_is_valid_under_the_schema(path):
    jsonschema.validate(read_yaml(path), K.json_schema(), cls=jsonschema.Draft202012Validator)


@pytest.mark.parametrize("change,where", [
    (lambda d: d["block"].update(radios=0.001), "radios"),
    (lambda d: d["blade"].pop("speed"), "speed"),
    (lambda d: d["blade"].update(bevel="side"), "side"),
    (lambda d: d["stages"].append({"kind": "shake", "duration": 1.0}), "stages"),
    (lambda d: d["materials"]["soil"].update(kn="stiff"), "stiff"),
])
def test_the_schema_refuses_what_the_validator_refuses_by_key(change, where):
    """A misspelt key, a missing one, a bad choice, an unknown stage, a string for a number: the schema
    and the validator both refuse (the validator with its one line)."""
    d = read_yaml(ROOT / "scenes/small/fig09_root12_v04.yaml")
    change(d)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(d, K.json_schema(), cls=jsonschema.Draft202012Validator)
    with pytest.raises(scene.SceneError):
        scene.scene_from_dict(d, "<changed>")


@pytest.mark.parametrize("soil,key", [
    ({"kt": 5.0}, "cd"),                              # a link needs its reach
    ({"cd": 0.1}, "cd"),                              # the reach without a link
    ({"kt": 0.0, "eta_t": 1.0}, "eta_t"),             # kt 0 is no tension: eta_t has nothing to act on
    ({"fs_max": 1.0}, "kt"),                          # a bond needs a link
    ({"kr": 1e-6}, "mu_r"),                           # rolling resistance needs its cap
    ({"mu_r": 0.1}, "mu_r"),                          # and its spring
])
def test_the_law_registry_says_which_material_keys_go_together(soil, key):
    """The validator reads each optional law's keys and required keys from laws.LAWS (the first
    required key, > 0, switches the law on): one line naming the material's key."""
    d = read_yaml(ROOT / "scenes/small/fig12_simple_soil.yaml")
    mat = d["materials"]["soil"]
    for k in ("kt", "eta_t", "cd", "ft_max", "fs_max", "kr", "mu_r"):
        mat.pop(k, None)
    mat.update(soil)
    with pytest.raises(scene.SceneError) as err:
        scene.scene_from_dict(d, "<changed>")
    assert f"materials.soil.{key}" in str(err.value)
    assert scene.sections.ALWAYS_REQUIRED == tuple(dict.fromkeys(
        k for law in ALWAYS for k in LAWS[law].required))
    for law, switch in scene.sections.SWITCHES.items():    # what each law switched on needs, and only that
        ok = {k: 1.0 for k in LAWS[law].required}
        if law == "bond_shear":
            ok["cd"] = 0.1
        d2 = read_yaml(ROOT / "scenes/small/fig12_simple_soil.yaml")
        for k in ("kt", "eta_t", "cd", "ft_max", "fs_max", "kr", "mu_r"):
            d2["materials"]["soil"].pop(k, None)
        d2["materials"]["soil"].update(ok, **({"cd": 0.1} if "kt" in ok else {}))
        assert law in scene.scene_from_dict(d2, "<ok>").laws
