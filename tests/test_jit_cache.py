"""The JIT cache cannot be poisoned: several processes compiling one cold cache at once, with
different physics and thread counts, and one of them killed mid-compile, leave a cache on which
every scene then runs alone, with one and with two threads, and gives the bits a run on a
private cold cache gives.

Before the fix (jit.py: the parallel runtime started before any kernel loads, index writes under
a lock) the killed-compile round reproduced the issue's segmentation fault (exit 139) on the
second run after the kill, and staggered starts aborted with ``Symbol not found: allocate_sched``.
Two rounds, each on a cold cache of its own: ~2 min each on 2 cores (cold compiles); the default run
holds the staggered one.  The second
also truncates a cache entry and its index: the next run recompiles it with one warning line."""
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
SMALL = ROOT / "scenes" / "small"


def _short(name, **materials):
    d = yaml.safe_load((SMALL / name).read_text())
    for st in d.get("stages", []):
        if "output_every" in st:
            st["duration"], st["output_every"] = 2e-4, 1e-4
            st.pop("snapshot_every", None)
    for m, extra in materials.items():
        d["materials"][m].update(extra)
    return d


# physics -> (scene, threads): every step-loop variant, bonds beside plain links, 1 and 2 threads
CASES = {
    "tension": (lambda: _short("fig07_tension.yaml"), 1),
    "rolling": (lambda: _short("cut_no_tension.yaml", soil={"kr": 1e-3, "mu_r": 0.1}), 2),
    "bonds": (lambda: _short("cut_bonded_yade.yaml"), 1),
    "none": (lambda: _short("cut_no_tension.yaml"), 2),
}


@pytest.fixture(scope="module")
def scenes(tmp_path_factory):
    d = tmp_path_factory.mktemp("jit_scenes")
    files = {}
    for name, (make, _) in CASES.items():
        files[name] = d / f"{name}.yaml"
        files[name].write_text(yaml.safe_dump(make(), sort_keys=False))
    return files


def start(scene, out, threads, cache):
    env = {**os.environ, "PYTHONPATH": str(ROOT), "NUMBA_CACHE_DIR": str(cache)}
    return subprocess.Popen([sys.executable, "-m", "native_model", "run", str(scene), "--out", str(out),
                             "--quiet", "--threads", str(threads)], cwd=ROOT, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def run_alone(scenes, tmp, cache, tag):
    """Each scene alone on the cache, one and two threads: all must finish."""
    outs = {}
    for name, scene in scenes.items():
        for threads in (1, 2):
            out = tmp / f"{tag}_{name}_{threads}"
            p = start(scene, out, threads, cache)
            _, err = p.communicate()
            assert p.returncode == 0, (tag, name, threads, p.returncode, err[-2000:])
            outs[name, threads] = out
    return outs


# "together" (every process starting at once) is the milder round: the staggered round with a kill is the
# one that reproduced both failures, so only it is in the default run (the other: pytest -m slow)
@pytest.mark.parametrize("round_", [pytest.param("together", marks=pytest.mark.slow), "staggered_with_a_kill"])
def test_concurrent_cold_compiles_leave_a_correct_cache(tmp_path, scenes, round_):
    cache = tmp_path / "cache"
    procs = {}
    killed = None
    for k, (name, scene) in enumerate(scenes.items()):
        procs[name] = start(scene, tmp_path / f"c_{name}", CASES[name][1], cache)
        if round_ == "staggered_with_a_kill":
            if k == 0:          # the recipe: kill -9 the first as soon as its step loop's index exists
                for _ in range(3000):
                    if list(cache.glob("jit-*/*/loop._advance-*.nbi")):
                        break
                    time.sleep(0.05)
                procs[name].kill()
                killed = name
            else:
                time.sleep(8.0)     # the others start while earlier ones are finishing their compiles
    for name, p in procs.items():
        _, err = p.communicate(timeout=900)
        if name != killed:
            assert p.returncode == 0, (name, p.returncode, err[-2000:])
    outs = run_alone(scenes, tmp_path, cache, "alone")
    # the same bits as the concurrent runs (same scene, same thread count)
    for name, p in procs.items():
        if name != killed:
            threads = CASES[name][1]
            for f in ("timeseries.csv", "final.csv"):
                assert (outs[name, threads] / f).read_bytes() == (tmp_path / f"c_{name}" / f).read_bytes(), name
    if killed is None:
        return
    # a second run alone after the kill (the segfault came on that one)
    run_alone({killed: scenes[killed]}, tmp_path, cache, "again")
    # an unreadable entry (truncated, as by a full disk or a killed copy) is recompiled, with a warning
    entries = sorted(cache.glob("jit-*/*/loop.rebuild_lists-*.nb[ci]"))    # the neighbour rebuild's entry and index
    assert len(entries) == 2
    for f in entries:
        f.write_bytes(f.read_bytes()[: 40])
    p = start(scenes["none"], tmp_path / "recompiled", 1, cache)
    _, err = p.communicate()
    assert p.returncode == 0, err
    assert "unreadable" in err and "recompiling" in err
    assert (outs["none", 1] / "final.csv").read_bytes() == (tmp_path / "recompiled" / "final.csv").read_bytes()
    p = start(scenes["none"], tmp_path / "recompiled_again", 1, cache)    # and written back whole
    _, err = p.communicate()
    assert p.returncode == 0 and "unreadable" not in err, err
