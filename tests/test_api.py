"""The engine's house rules, read from the sources: the public API (``native_model.__all__``) is what
the soil lab, the studies, the post-processing, the pipeline and the benchmarks import (the
benchmarks may also time the kernel's own rooms, ``INTERNAL_FOR_BENCHMARKS``); the engine's modules
import one another without a circle; and the JIT cache is keyed on every module jitted code lives in."""
import ast
import re
import shutil
from pathlib import Path

import pytest

import native_model
from native_model import jit

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "native_model"
PUBLIC_MODULES = {name for name in native_model.__all__ if not name[0].isupper() and
                  isinstance(getattr(native_model, name), type(native_model))}
USERS = ("soil_lab", "studies", "postprocess", "workflow", "benchmarks")


def _imports_of(path):
    """(module, names) of every import of native_model in a Python file or a Snakemake rule file."""
    text = path.read_text()
    if path.suffix == ".smk" or path.name == "Snakefile":
        lines = [ln.strip() for ln in text.splitlines() if re.match(r"\s*(from|import) native_model", ln)]
        text = "\n".join(lines)
    out = []
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module.split(".")[0] == "native_model":
            out.append((node.module, [a.name for a in node.names]))
        elif isinstance(node, ast.Import):
            out += [(a.name, []) for a in node.names if a.name.split(".")[0] == "native_model"]
    return out


def _user_files():
    for folder in USERS:
        for f in sorted((ROOT / folder).rglob("*")):
            if f.suffix in (".py", ".smk") and "__pycache__" not in f.parts:
                yield f
    yield ROOT / "Snakefile"


def test_outside_the_engine_only_the_public_api_is_imported():
    allowed_modules = {f"native_model.{m}" for m in PUBLIC_MODULES}
    bad = []
    for f in _user_files():
        rel = f.relative_to(ROOT)
        extra = ({f"native_model.{m}" for m in native_model.INTERNAL_FOR_BENCHMARKS}
                 if rel.parts[0] == "benchmarks" else set())
        for module, names in _imports_of(f):
            if module == "native_model":
                bad += [f"{rel}: from native_model import {n}" for n in names
                        if n not in native_model.__all__ and not (rel.parts[0] == "benchmarks"
                                                                 and n in native_model.INTERNAL_FOR_BENCHMARKS)]
            elif module.split(".")[0:2] and ".".join(module.split(".")[:2]) not in allowed_modules | extra:
                bad.append(f"{rel}: {module}")
    assert not bad, "imports past the public API (native_model.__all__):\n" + "\n".join(bad)


def test_the_public_api_is_importable():
    for name in native_model.__all__:
        assert getattr(native_model, name) is not None, name


def _module_graph():
    """module -> the engine's modules it imports at module level (function-level imports are lazy)."""
    graph = {}
    for f in PKG.rglob("*.py"):
        if "__pycache__" in f.parts:
            continue
        rel = f.relative_to(ROOT).with_suffix("")
        parts = list(rel.parts[:-1]) if rel.name == "__init__" else list(rel.parts)
        package = parts if rel.name == "__init__" else parts[:-1]
        name = ".".join(parts)
        deps = set()
        for node in ast.parse(f.read_text()).body:
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package[:len(package) - (node.level - 1)]
                    target = base + (node.module.split(".") if node.module else [])
                elif node.module.split(".")[0] == "native_model":
                    target = node.module.split(".")
                else:
                    continue
                deps.add(".".join(target))
                for a in node.names:          # from . import x: the submodule x
                    if (ROOT.joinpath(*target, a.name + ".py").is_file()
                            or ROOT.joinpath(*target, a.name, "__init__.py").is_file()):
                        deps.add(".".join(target + [a.name]))
        graph[name] = deps
    return graph


def test_the_engine_has_no_import_circle():
    """No module imports one that imports it back (package __init__ files re-export their rooms and
    are left out of the walk: a room importing its own package's sibling is not a circle)."""
    graph = _module_graph()
    packages = {m for m in graph if (ROOT.joinpath(*m.split(".")) / "__init__.py").is_file()}

    def deps(m):
        return {d for d in graph.get(m, ()) if d in graph and d not in packages and d != m}
    state = {}
    circles = []

    def walk(m, path):
        state[m] = 1
        for d in deps(m):
            if state.get(d) == 1:
                circles.append(path[path.index(d):] + [d] if d in path else [m, d])
            elif d not in state:
                walk(d, path + [d])
        state[m] = 2
    for m in sorted(graph):
        if m not in state and m not in packages:
            walk(m, [m])
    assert not circles, circles


def test_the_jit_cache_key_covers_every_jitted_module(tmp_path):
    """A new jitted module, an edit of a jitted module and an edit of a module jitted code imports
    (its constants are frozen in) change the key; an edit of a module no kernel reads does not."""
    pkg = tmp_path / "native_model"
    shutil.copytree(PKG, pkg, ignore=shutil.ignore_patterns("__pycache__"))
    key = jit._source_hash(pkg)
    assert (pkg / "kernel" / "layout.py") in jit.jitted_sources(pkg)
    assert (pkg / "cli.py") not in jit.jitted_sources(pkg)
    (pkg / "cli.py").write_text((pkg / "cli.py").read_text() + "\n# a comment\n")
    assert jit._source_hash(pkg) == key
    (pkg / "kernel" / "layout.py").write_text((pkg / "kernel" / "layout.py").read_text() + "\nEXTRA = 1\n")
    key2 = jit._source_hash(pkg)
    assert key2 != key
    (pkg / "kernel" / "new_room.py").write_text("from ..jit import njit\n\n\n@njit\ndef f(x):\n    return x\n")
    key3 = jit._source_hash(pkg)
    assert key3 != key2 and (pkg / "kernel" / "new_room.py") in jit.jitted_sources(pkg)
    (pkg / "laws" / "normal.py").write_text((pkg / "laws" / "normal.py").read_text() + "\n")
    assert jit._source_hash(pkg) != key3


@pytest.mark.parametrize("module", ["kernel", "scene", "run"])
def test_every_room_of_the_engine_declares_what_it_exports(module):
    mod = __import__(f"native_model.{module}", fromlist=["__all__"])
    assert mod.__all__ and all(hasattr(mod, n) for n in mod.__all__)
