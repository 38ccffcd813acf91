"""Fuzzed input: hypothesis mutates the project's own scene files (values, keys, structure, types,
and the raw text) and runs each mutant through the command line in this process.  Every case must
end with exit 0, 2 or 3; on 2 or 3 with one line on stderr (warnings aside), never a traceback; and
no meta.json may read "ok" after a failure.

The scenes are shortened to a few dozen steps, and the run budget (element-steps, elements) is
lowered for the test, so that a mutant asking for a long run is refused quickly (the refusal is
one of the paths under test) instead of running for minutes."""
import contextlib
import copy
import io
import json
import shutil
import tempfile
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from native_model import cli, scene
from native_model.run import limits

ROOT = Path(__file__).resolve().parents[1]
FILES = sorted(p for d in ("verification", "small") for p in (ROOT / "scenes" / d).glob("*.yaml")
               if p.name != "expected.yaml")


def shortened(d):
    """The scene with every duration cut to ~40 steps (rows and snapshots kept in proportion)."""
    d = copy.deepcopy(d)
    dt = d.get("time", {}).get("dt")
    dt = dt if isinstance(dt, float) else 1.0e-5
    if "duration" in d.get("time", {}):
        d["time"]["duration"] = 40 * dt
        d.setdefault("output", {})["every"] = 10 * dt
    for stg in d.get("stages", []):
        if "output_every" in stg:
            stg["duration"] = 20 * dt
            stg["output_every"] = 10 * dt
            if "snapshot_every" in stg:
                stg["snapshot_every"] = 10 * dt
    return d


BASES = [(p.name, shortened(yaml.safe_load(p.read_text()))) for p in FILES]

ODD = [0, -1, 1, 0.0, -0.0, 1e300, -1e300, 1e-300, 10 ** 400, float("nan"), float("inf"), "auto", "", "x",
       ".inf", "1e-5", True, False, None, [], {}, [1, 2], [0.0, 0.0, 0.0], {"kind": "settle"}, "form_links"]
values = st.one_of(st.sampled_from(ODD), st.integers(-10 ** 6, 10 ** 6), st.floats(allow_nan=True,
                   allow_infinity=True), st.text(max_size=8), st.lists(st.floats(-1.0, 1.0), max_size=3),
                   st.dictionaries(st.sampled_from(["kind", "x", "kn", "material"]), st.integers(0, 3), max_size=2))


def nodes(d, path=()):
    """Every (path, value) of the tree, the root included."""
    yield path, d
    if isinstance(d, dict):
        for k, v in d.items():
            yield from nodes(v, path + (k,))
    elif isinstance(d, list):
        for k, v in enumerate(d):
            yield from nodes(v, path + (k,))


def mutate(d, path, action, value):
    d = copy.deepcopy(d)
    if not path:
        return value if action == "replace" else d
    parent = d
    for k in path[:-1]:
        parent = parent[k]
    last = path[-1]
    old = parent[last]
    if action == "replace":
        parent[last] = value
    elif action == "scale" and isinstance(old, (int, float)) and not isinstance(old, bool):
        try:
            parent[last] = old * (value if isinstance(value, (int, float)) and not isinstance(value, bool) else -1)
        except OverflowError:
            parent[last] = value
    elif action == "delete":
        del parent[last]
    elif action == "wrap":
        parent[last] = [old]
    elif action == "add_key" and isinstance(old, dict):
        old[str(value)[:8] or "extra"] = value
    elif action == "duplicate" and isinstance(parent, list):
        parent.insert(last, copy.deepcopy(old))
    else:
        parent[last] = value
    return d


@st.composite
def mutants(draw):
    """(text of a mutated scene file, what was done)."""
    name, d = draw(st.sampled_from(BASES))
    if draw(st.integers(0, 9)) == 0:              # the raw text: a slice cut out or garbage put in
        text = yaml.safe_dump(d, sort_keys=False)
        a = draw(st.integers(0, len(text)))
        b = draw(st.integers(a, min(len(text), a + 40)))
        junk = draw(st.sampled_from(["", ":", "- ", "{", "]", "\t", "&a", "*a", "!!python/object:os.system",
                                     "\x00", "\u00e9", "<<: 1", "\n  "]))
        return text[:a] + junk + text[b:], f"{name}: text[{a}:{b}] -> {junk!r}"
    for _ in range(draw(st.integers(1, 2))):
        paths = [p for p, _ in nodes(d)]
        path = draw(st.sampled_from(paths))
        action = draw(st.sampled_from(["replace", "replace", "scale", "delete", "wrap", "add_key", "duplicate"]))
        value = draw(values)
        d = mutate(d, path, action, value)
    try:
        return yaml.safe_dump(d, sort_keys=False, allow_unicode=True), f"{name}: {action} {path} {value!r}"
    except (yaml.YAMLError, TypeError, ValueError):
        return yaml.safe_dump({"name": "x"}), name


@pytest.fixture(scope="module")
def small_budget():
    saved = limits.MAX_ELEMENT_STEPS, scene.checks.MAX_ELEMENTS
    limits.MAX_ELEMENT_STEPS, scene.checks.MAX_ELEMENTS = 3.0e6, 100_000
    yield
    limits.MAX_ELEMENT_STEPS, scene.checks.MAX_ELEMENTS = saved


@settings(max_examples=300, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(mutants())
def test_mutated_scene_files_end_cleanly(small_budget, case):
    text, what = case
    work = Path(tempfile.mkdtemp(prefix="fuzz-"))
    try:
        f = work / "scene.yaml"
        f.write_text(text, encoding="utf-8", errors="surrogateescape")
        out = work / "out"
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            code = cli.main(["run", str(f), "--out", str(out), "--quiet"])
        lines = [ln for ln in err.getvalue().splitlines() if ln.strip() and not ln.startswith("warning:")]
        assert code in (0, 2, 3), (what, code, err.getvalue())
        assert "Traceback" not in err.getvalue(), (what, err.getvalue())
        if code != 0:
            assert len(lines) == 1, (what, err.getvalue())
            meta = out / "meta.json"
            if meta.exists():
                assert json.loads(meta.read_text())["status"] != "ok", what
        else:
            assert json.loads((out / "meta.json").read_text())["status"] == "ok", what
    finally:
        shutil.rmtree(work, ignore_errors=True)
