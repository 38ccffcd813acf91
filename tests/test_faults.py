"""A first run that never fails: crafted bad input, scenes that cannot mean what they say, and
faults (a busy, full, read-only or size-limited output; damaged resume files).  Each case runs the
real command line in a subprocess and asserts one line on stderr, the exit code, no traceback, and
that no result reads ``ok`` after a failure."""
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
TWO_DISKS = ROOT / "scenes" / "verification" / "two_disks.yaml"
SMALL_CUT = ROOT / "scenes" / "small" / "cut_no_tension.yaml"


def cli(*args, cwd=None, preexec_fn=None):
    return subprocess.run([sys.executable, "-m", "native_model", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd or ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)},
                          preexec_fn=preexec_fn)


def one_line(p, code, *words):
    """The run ended with ``code`` and said so in one line (plus warnings) naming ``words``."""
    assert "Traceback" not in p.stderr, p.stderr
    assert p.returncode == code, (p.returncode, p.stderr)
    lines = [ln for ln in p.stderr.splitlines() if not ln.startswith(("warning:", "[native]"))]
    assert len(lines) == 1, p.stderr
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


def base(path=TWO_DISKS):
    return yaml.safe_load(path.read_text())


def short_two_disks():
    d = base()
    d["time"] = {"dt": 1.0e-6, "duration": 2.0e-5}
    d["output"] = {"every": 1.0e-5}
    return d


def short_cut(**blade):
    d = base(SMALL_CUT)
    d["stages"] = [{"kind": "consolidation", "duration": 1e-3, "output_every": 5e-4},
                   {"kind": "form_links", "tolerance": 0.02},
                   {"kind": "cutting", "duration": 1e-3, "output_every": 5e-4}]
    d["blade"].update(blade)
    return d


def write(tmp_path, d, name="s.yaml"):
    f = tmp_path / name
    f.write_text(d if isinstance(d, str) else yaml.safe_dump(d, sort_keys=False))
    return f


def ok_meta(out):
    m = Path(out) / "meta.json"
    return m.exists() and json.loads(m.read_text()).get("status") == "ok"


# ------------------------------------------------------------------ scenes as people write them
@pytest.mark.parametrize("text,value", [("1e-5", 1e-5), ("1E-5", 1e-5), ("1.0e-5", 1e-5), ("1.0e5", 1e5),
                                        (".5", 0.5), ("5.", 5.0), ("-2e3", -2e3), ("+1e-3", 1e-3), ("7", 7)])
def test_numbers_as_people_type_them(text, value):
    from native_model.scene import parse_yaml
    v = parse_yaml(f"a: {text}")["a"]
    assert v == value and isinstance(v, float if "." in text or "e" in text.lower() else int)


def test_dt_1e_minus_5_runs(tmp_path):
    text = TWO_DISKS.read_text().replace("dt: 1.0e-6, duration: 2.0e-2", "dt: 1e-6, duration: 2e-5")
    assert "dt: 1e-6" in text
    p = cli("run", write(tmp_path, text), "--out", tmp_path / "o", "--quiet")
    assert p.returncode == 0, p.stderr
    assert json.loads((tmp_path / "o" / "meta.json").read_text())["dt"] == 1e-6


def test_yaml_merge_keys_work(tmp_path):
    text = ("name: merged\nmass: {model: sphere}\ntime: {dt: 1.0e-6, duration: 2.0e-5}\noutput: {every: 1.0e-5}\n"
            "materials:\n  soil: &soil {density: 2650, kn: 1200, ks: 300, eta_n: 1.3, eta_s: 0.65, mu: 0.75}\n"
            "  stiff: {<<: *soil, kn: 2400}\n"
            "particles:\n  - {x: 0.0, y: 0.0, r: 1.0e-3, material: soil, vx: 0.1}\n"
            "  - {x: 0.0025, y: 0.0, r: 1.0e-3, material: stiff}\n")
    from native_model import load_scene
    sc = load_scene(write(tmp_path, text))
    assert sc.materials["stiff"]["kn"] == 2400 and sc.materials["stiff"]["ks"] == 300
    assert cli("run", tmp_path / "s.yaml", "--out", tmp_path / "o", "--quiet").returncode == 0


def test_a_bare_stage_kind_is_a_stage(tmp_path):
    d = short_cut()
    d["stages"][1] = "form_links"
    p = cli("run", write(tmp_path, d), "--out", tmp_path / "o", "--quiet")
    assert p.returncode == 0, p.stderr


# ------------------------------------------------------------------ crafted bad input: one line, exit 2
def _set(d, path, value):
    *head, last = path
    for k in head:
        d = d[k]
    d[last] = value


CRAFTED = {
    # (base, path, value, words the line names)
    "list as a material name": ("two", None, "materials:\n  [a, b]: {kn: 1}\n", ["key must be"]),
    "list as a material reference": ("two", ("particles", 0, "material"), ["soil"], ["material"]),
    "list as a stage kind": ("cut", ("stages", 0, "kind"), ["consolidation"], ["stages[0].kind"]),
    "400-digit integer": ("two", ("time", "duration"), 10 ** 400, ["time.duration", "digits"]),
    "duration 1e300": ("two", ("time", "duration"), 1.0e300, ["steps"]),
    "dt 1e-300": ("two", ("time", "dt"), 1.0e-300, ["steps"]),
    "r 1e-300": ("two", ("particles", 0, "r"), 1.0e-300, []),
    "r 1e300": ("two", ("particles", 0, "r"), 1.0e300, []),
    "rows 1e9": ("cut", ("block", "rows"), 1000000000, ["block", "elements"]),
    "block radius 1e-300": ("cut", ("block", "radius"), 1.0e-300, ["block"]),
    "blade below the floor": ("cut", ("blade", "depth"), 0.05, ["blade.depth", "floor"]),
    "blade lower than the soil": ("cut", ("blade", "height"), 0.005, ["blade.height"]),
    "tip angle 1e-9": ("cut", ("blade", "tip_angle"), 1.0e-9, ["blade.tip_angle", "bevel"]),
    "pairs kn 0": ("two", ("pairs",), [{"materials": ["soil", "wall"], "kn": 0}], ["pairs[0].kn"]),
    "wall 5e-324 long": ("two", ("walls", 0, "to"), [-0.01 + 5e-324, -0.0011], ["walls[0]"]),
    "cd 1e6": ("two", ("materials", "soil", "cd"), 1.0e6, ["materials.soil.cd"]),
    "container lower than the block": ("cut", ("block", "container", "height"), 0.01, ["container.height"]),
    "roots outside the block": ("cut", ("roots",), {"material": "root", "diameter": 4e-3, "spacing": 12e-3,
                                                    "first": 0.5}, ["roots.first"]),
    "not a mapping": ("two", None, "- just\n- a list\n", ["top level"]),
}


@pytest.mark.parametrize("case", list(CRAFTED))
def test_crafted_bad_input_gets_one_line(tmp_path, case):
    which, path, value, words = CRAFTED[case]
    if path is None:
        f = write(tmp_path, value)
    else:
        d = short_two_disks() if which == "two" else short_cut()
        _set(d, path, value)
        f = write(tmp_path, d)
    p = cli("run", f, "--out", tmp_path / "o", "--quiet")
    one_line(p, 2, str(f), *words)
    assert not (tmp_path / "o").exists()


def test_coincident_elements_are_refused_even_with_a_raised_tolerance(tmp_path):
    d = short_two_disks()
    d["particles"][1].update(x=0.0, y=0.0)
    d["checks"] = {"initial_overlap_tolerance": 10.0}
    one_line(cli("run", write(tmp_path, d), "--out", tmp_path / "o", "--quiet"), 2, "same point")


def test_not_utf8_and_not_a_file(tmp_path):
    f = tmp_path / "latin1.yaml"
    f.write_bytes(TWO_DISKS.read_bytes().replace(b"contract's", b"contract\xe9s"))
    one_line(cli("run", f, "--out", tmp_path / "o", "--quiet"), 2, "UTF-8")
    one_line(cli("run", tmp_path, "--out", tmp_path / "o", "--quiet"), 2, "not a file")


def test_a_far_element_is_a_valid_scene(tmp_path):
    d = short_two_disks()
    d["particles"].append({"x": 1.0e20, "y": 0.0, "r": 1.0e-3, "material": "soil"})
    p = cli("run", write(tmp_path, d), "--out", tmp_path / "o", "--quiet")
    assert p.returncode == 0, p.stderr
    assert ok_meta(tmp_path / "o")


def test_too_many_threads_is_refused(tmp_path):
    one_line(cli("run", TWO_DISKS, "--out", tmp_path / "o", "--threads", 1000, "--quiet"), 2, "--threads")


# ------------------------------------------------------------------ the output directory
@pytest.mark.parametrize("out", ["", "."])
def test_an_empty_out_is_refused_and_nothing_is_deleted(tmp_path, out):
    (tmp_path / "snapshots").mkdir()
    (tmp_path / "snapshots" / "mine.txt").write_text("keep")
    one_line(cli("run", TWO_DISKS, "--out", out, "--quiet", cwd=tmp_path), 2, "--out")
    assert (tmp_path / "snapshots" / "mine.txt").read_text() == "keep"


def test_out_naming_a_file_or_a_foreign_directory_is_refused(tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    one_line(cli("run", TWO_DISKS, "--out", f, "--quiet"), 2, "is a file")
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep")
    one_line(cli("run", TWO_DISKS, "--out", tmp_path / "mine", "--quiet"), 2, "not a result")
    assert f.read_text() == "x" and (tmp_path / "mine" / "notes.txt").read_text() == "keep"


def test_a_result_left_without_its_meta_is_replaced(tmp_path):
    """What snakemake leaves of a job it stopped: the declared outputs removed, the snapshots kept."""
    out = tmp_path / "o"
    (out / "snapshots").mkdir(parents=True)
    (out / "snapshots" / "snap_0000.csv").write_text("x\n")
    (out / "links.csv").write_text("i,j\n")
    p = cli("run", TWO_DISKS, "--out", out, "--quiet")
    assert p.returncode == 0, p.stderr
    assert ok_meta(out) and not (out / "snapshots").exists()


def test_an_old_result_stays_whole_until_the_new_one_is_done(tmp_path):
    out = tmp_path / "o"
    d = short_two_disks()
    assert cli("run", write(tmp_path, d), "--out", out, "--quiet").returncode == 0
    old = (out / "timeseries.csv").read_bytes()
    d["time"]["duration"] = 2.0e-1                      # a longer run, killed half way
    f = write(tmp_path, d, "long.yaml")
    proc = subprocess.Popen([sys.executable, "-m", "native_model", "run", str(f), "--out", str(out)],
                            cwd=ROOT, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "PYTHONPATH": str(ROOT)})
    partial = None
    for _ in range(600):
        partial = next(tmp_path.glob(".o.partial-*/timeseries.csv"), None)
        if partial is not None and partial.stat().st_size > 0:
            break
        time.sleep(0.05)
    assert partial is not None
    # meanwhile a second run into the same --out is refused, and the old result is intact
    one_line(cli("run", TWO_DISKS, "--out", out, "--quiet"), 2, "another run", "pid")
    assert (out / "timeseries.csv").read_bytes() == old and ok_meta(out)
    proc.kill()
    proc.wait()
    assert (out / "timeseries.csv").read_bytes() == old and ok_meta(out)
    # the next run cleans the killed run's staging directory and replaces the result
    assert cli("run", TWO_DISKS, "--out", out, "--quiet").returncode == 0
    assert not list(tmp_path.glob(".o.*"))
    assert json.loads((out / "meta.json").read_text())["steps"] == 20000


def test_two_runs_into_one_out_never_mix(tmp_path):
    out = tmp_path / "o"
    a, b = short_two_disks(), short_two_disks()
    a["time"]["duration"], b["name"] = 2.0e-2, "other"
    fa, fb = write(tmp_path, a, "a.yaml"), write(tmp_path, b, "b.yaml")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    procs = [subprocess.Popen([sys.executable, "-m", "native_model", "run", str(f), "--out", str(out), "--quiet"],
                              cwd=ROOT, stderr=subprocess.PIPE, text=True, env=env) for f in (fa, fb, fa, fb)]
    codes = [p.wait() for p in procs]
    assert set(codes) <= {0, 2} and 0 in codes
    meta = json.loads((out / "meta.json").read_text())
    ts = (out / "timeseries.csv").read_text().splitlines()
    assert meta["status"] == "ok"
    assert len(ts) - 1 == meta["steps"] // 10 + 1       # every row of that run's own series, one per 1e-5 s


def _mount_tmpfs(path, opts):
    path.mkdir()
    p = subprocess.run(["mount", "-t", "tmpfs", "-o", opts, "tmpfs", str(path)], capture_output=True, text=True)
    if p.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here ({p.stderr.strip()})")


@pytest.mark.parametrize("kind", ["read-only", "full"])
def test_a_read_only_or_full_disk_is_one_line(tmp_path, kind):
    mnt = tmp_path / "mnt"
    _mount_tmpfs(mnt, "ro,size=1m" if kind == "read-only" else "size=40k")
    try:
        d = short_two_disks()
        d["time"]["duration"], d["output"]["every"] = 2.0e-2, 1.0e-6     # ~1.5 MB of timeseries
        p = cli("run", write(tmp_path, d), "--out", mnt / "o", "--quiet")
        line = one_line(p, 4, "cannot write")
        assert ("Read-only" in line) if kind == "read-only" else ("No space" in line)
        assert not ok_meta(mnt / "o")
    finally:
        subprocess.run(["umount", str(mnt)])


def test_a_file_size_limit_is_one_line(tmp_path):
    import resource
    d = short_two_disks()
    d["time"]["duration"], d["output"]["every"] = 2.0e-2, 1.0e-6

    def limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (200_000, 200_000))
    p = cli("run", write(tmp_path, d), "--out", tmp_path / "o", "--quiet", preexec_fn=limit)
    one_line(p, 4, "cannot write", "too large")
    assert not ok_meta(tmp_path / "o")


# ------------------------------------------------------------------ damaged resume files
@pytest.fixture(scope="module")
def saved_state(tmp_path_factory):
    d = tmp_path_factory.mktemp("state")
    f = write(d, short_cut())
    state = d / "state.npz"
    p = cli("run", f, "--consolidate-only", state, "--quiet")
    assert p.returncode == 0, p.stderr
    return f, state


@pytest.mark.parametrize("damage", ["truncated", "empty", "foreign", "wrong-shape", "not-a-zip"])
def test_a_damaged_resume_state_is_refused(tmp_path, saved_state, damage):
    scene, state = saved_state
    bad = tmp_path / "bad.npz"
    raw = state.read_bytes()
    if damage == "truncated":
        bad.write_bytes(raw[: len(raw) // 2])
    elif damage == "empty":
        bad.write_bytes(b"")
    elif damage == "foreign":
        np.savez(bad, x=np.arange(3))
    elif damage == "not-a-zip":
        bad.write_text("hello")
    else:
        z = dict(np.load(state))
        z["p_pos"] = z["p_pos"][:-3]
        np.savez(bad, **z)
    p = cli("run", scene, "--resume", bad, "--out", tmp_path / "o", "--quiet")
    one_line(p, 2, str(bad), "(state)")
    assert not (tmp_path / "o").exists()


# ------------------------------------------------------------------ the scripts that write scenes
@pytest.mark.parametrize("script", ["scenes/make_scenes.py", "scenes/make_verification.py",
                                    "scenes/make_verification3d.py", "scenes/bench/make_bench.py"])
def test_scene_writers_take_help_and_check(script, tmp_path):
    before = {p: p.stat().st_mtime_ns for p in (ROOT / "scenes").rglob("*.yaml")}
    h = subprocess.run([sys.executable, script, "--help"], cwd=ROOT, capture_output=True, text=True)
    assert h.returncode == 0 and "--check" in h.stdout
    c = subprocess.run([sys.executable, script, "--check"], cwd=ROOT, capture_output=True, text=True)
    assert c.returncode == 0, c.stderr                 # the committed scenes are what their generator writes
    assert {p: p.stat().st_mtime_ns for p in (ROOT / "scenes").rglob("*.yaml")} == before


def test_scene_check_names_a_file_that_differs(tmp_path):
    sys.path.insert(0, str(ROOT / "scenes"))
    import writer
    f = tmp_path / "a.yaml"
    f.write_text("old\n")
    assert writer.main("t", {f: "new\n"}, ["--check"]) == 1 and f.read_text() == "old\n"
    assert writer.main("t", {f: "new\n"}, []) == 0 and f.read_text() == "new\n"


def test_a_tip_below_the_settled_block_is_a_warning_in_meta_and_on_stderr(tmp_path):
    out = tmp_path / "o"
    p = cli("run", write(tmp_path, short_cut(depth=0.0295)), "--out", out, "--quiet")
    assert p.returncode == 0, p.stderr
    meta = json.loads((out / "meta.json").read_text())
    assert any("below the block's bottom layer" in w for w in meta["warnings"])
    assert "warning:" in p.stderr and "ploughs the floor" in p.stderr
