"""The command line: results layout, reproducibility, and refusals of bad input."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
TWO_DISKS = ROOT / "scenes" / "verification" / "two_disks.yaml"


def cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "native_model", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd or ROOT,
                          env={**os.environ, "PYTHONPATH": str(ROOT)})


def test_run_writes_the_common_layout(tmp_path):
    out = tmp_path / "r"
    p = cli("run", TWO_DISKS, "--out", out, "--quiet")
    assert p.returncode == 0, p.stderr
    ts = pd.read_csv(out / "timeseries.csv")
    for c in ("t", "kinetic_energy", "elastic_energy", "potential_energy", "dissipated_energy",
              "external_work", "n_contacts", "n_links", "n_links_broken"):
        assert c in ts.columns
    meta = json.loads((out / "meta.json").read_text())
    for k in ("engine", "engine_version", "scene", "dt", "steps", "wall_seconds", "n_particles", "status"):
        assert k in meta
    assert meta["engine"] == "native" and meta["status"] == "ok" and meta["n_particles"] == 2
    assert meta["steps"] == round(2e-2 / 1e-6)
    assert ts["t"].iloc[-1] == pytest.approx(2e-2) and len(ts) == 2001
    # the element hits the fixed one, the overdamped contact stops it and a link forms
    assert ts["n_links"].iloc[-1] == 1 and ts["dissipated_energy"].iloc[-1] > 0
    final = pd.read_csv(out / "final.csv")
    assert list(final.columns[:8]) == ["id", "material", "x", "y", "r", "vx", "vy", "omega"]
    assert final["x"].iloc[1] == 0.0025                       # the fixed element stayed


@pytest.mark.parametrize("threads", [1, 2])
def test_same_scene_and_thread_count_give_bit_identical_output(tmp_path, threads):
    scene = ROOT / "scenes" / "small" / "fig09_root12_v04.yaml"
    for k in (1, 2):
        p = cli("run", scene, "--out", tmp_path / str(k), "--quiet", "--threads", threads)
        assert p.returncode == 0, p.stderr
    for name in ("timeseries.csv", "final.csv", "links.csv"):
        assert (tmp_path / "1" / name).read_bytes() == (tmp_path / "2" / name).read_bytes()


def test_resolve_writes_every_element(tmp_path):
    out = tmp_path / "scene.json"
    assert cli("resolve", TWO_DISKS, "--out", out).returncode == 0
    d = json.loads(out.read_text())
    assert len(d["particles"]) == 2 and d["particles"][1]["fixed"] is True
    assert d["laws"] == ["normal_spring_dashpot", "tangential_history_slider", "maxwell_tension"]
    soil = [p for p in d["contact_pairs"] if p["materials"] == ["soil", "soil"]][0]
    assert soil["kn"] == 1200 and soil["cd"] == 0.125 and soil["eta_t"] == "inf"


def _scene(**changes):
    d = yaml.safe_load(TWO_DISKS.read_text())
    for path, value in changes.items():
        node = d
        keys = path.split("__")
        for k in keys[:-1]:
            node = node[int(k)] if k.isdigit() else node[k]
        last = keys[-1]
        if value is DELETE:
            del node[last]
        elif last.isdigit():
            node[int(last)] = value
        else:
            node[last] = value
    return d


DELETE = object()
BAD = {
    "unknown_top_key": (_scene(plough={"speed": 1}), "plough: unknown key"),
    "unknown_material_key": (_scene(materials__soil__kN=5), "materials.soil.kN: unknown key"),
    "unknown_particle_key": (_scene(particles__0__radius=1e-3), "particles[0].radius: unknown key"),
    "missing_parameter": (_scene(materials__soil__ks=DELETE), "materials.soil.ks: missing"),
    "negative_parameter": (_scene(materials__soil__eta_n=-1.0), "materials.soil.eta_n: must be >= 0"),
    "unknown_material": (_scene(particles__0__material="clay"), "particles[0].material: unknown material 'clay'"),
    "zero_radius": (_scene(particles__0__r=0.0), "particles[0].r: must be > 0"),
    "negative_radius": (_scene(particles__1__r=-1e-3), "particles[1].r: must be > 0"),
    "nan": (_scene(particles__0__x=float("nan")), "particles[0].x: is NaN"),
    "overlap": (_scene(particles__1__x=0.0015), "particles[0] and particles[1]: overlap by 0.5"),
    "unstable_dt": (_scene(time__dt=1.0e-5), "time.dt: 1e-05 s exceeds the stable limit"),
    "missing_section": (_scene(time=DELETE), "time: missing"),
    "bad_mass_model": (_scene(mass={"model": "cube"}), "mass.model: unknown mass model 'cube'"),
    "bad_moment_arm": (_scene(tangential={"arm": "centre"}), "tangential.arm: 'centre' is not known"),
    "negative_shear_strength": (_scene(materials__soil__fs_max=-0.1), "materials.soil.fs_max: must be > 0"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_input_is_refused_with_one_clear_line(tmp_path, case):
    data, expected = BAD[case]
    path = tmp_path / f"{case}.yaml"
    path.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    p = cli("run", path, "--out", out)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    assert "Traceback" not in p.stderr
    assert lines[0].startswith(f"error: {path}: ")
    assert expected in lines[0]
    assert ";" in lines[0]                                 # ... ; the fix
    assert not (out / "meta.json").exists()


def test_duplicate_key_and_bad_yaml(tmp_path):
    dup = tmp_path / "dup.yaml"
    dup.write_text(TWO_DISKS.read_text() + "\nname: again\n")
    p = cli("run", dup, "--out", tmp_path / "o")
    assert p.returncode == 2 and "duplicate key 'name'" in p.stderr and len(p.stderr.splitlines()) == 1
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed\n")
    p = cli("run", bad, "--out", tmp_path / "o")
    assert p.returncode == 2 and "not valid YAML" in p.stderr and len(p.stderr.splitlines()) == 1


def test_blow_up_at_run_time_exits_3_with_status_unstable(tmp_path):
    path = tmp_path / "unstable.yaml"
    path.write_text(yaml.safe_dump(_scene(time__dt=1.0e-4)))
    out = tmp_path / "out"
    p = cli("run", path, "--out", out, "--allow-unstable-dt", "--quiet")
    assert p.returncode == 3
    assert p.stderr.strip().splitlines()[-1].startswith("unstable: ")
    meta = json.loads((out / "meta.json").read_text())
    assert meta["status"] == "unstable" and meta["message"]
