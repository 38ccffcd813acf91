"""Scene files: load, validate, and resolve to arrays.

A scene is one YAML file (docs/scene_reference.md lists every key).  Validation happens here, in
plain Python, before anything is allocated or compiled: every problem is a :class:`SceneError`
whose one-line message names the file, the key and the fix.  The rooms:

* ``reader``: the YAML file to a dict;
* ``checks``: the checks each parser uses and the limits of one run;
* ``sections``, ``block``, ``roots``, ``architecture``, ``blade``: one parser per top-level section
  (the generators they call are ``builders.py`` and ``root_architecture.py``);
* ``model``: the validated :class:`Scene`.

Top-level sections are rows of ``SECTIONS``; a new section is one parser plus one row (and its keys
in ``scene_keys.py``).
"""
import numpy as np

from ..errors import SceneError
from . import checks
from .blade import BLADE_CONTACTS, parse_blade
from .block import parse_block
from .checks import Checks, check_stages_or_time, parse_sections
from .model import MASS_MODELS, Scene
from .reader import parse_yaml, read_yaml
from .roots import ROOT_FORMS, parse_roots
from .three import scene3_from_dict
from .sections import (STAGE_KINDS, TANGENTIAL_OPTIONS, parse_checks, parse_gravity, parse_integrator,
                       parse_links, parse_mass, parse_materials, parse_name, parse_neighbor, parse_output,
                       parse_pairs, parse_particles, parse_stages, parse_tangential, parse_time, parse_walls)

__all__ = ["Scene", "SceneError", "SECTIONS", "load_scene", "scene_from_dict", "read_yaml", "parse_yaml",
           "MASS_MODELS", "ROOT_FORMS", "BLADE_CONTACTS", "STAGE_KINDS", "TANGENTIAL_OPTIONS", "checks"]

# name -> (parser, required).  Order matters: materials before what refers to them.
SECTIONS = {
    "name": (parse_name, True),
    "dimensions": (lambda v, ctx, out: None, False),      # 2 here (3 goes to three.scene3_from_dict first)
    "mass": (parse_mass, True),
    "gravity": (parse_gravity, False),
    "time": (parse_time, True),
    "output": (parse_output, False),
    "materials": (parse_materials, True),
    "particles": (parse_particles, False),
    "walls": (parse_walls, False),
    "block": (parse_block, False),
    "roots": (parse_roots, False),
    "blade": (parse_blade, False),
    "pairs": (parse_pairs, False),
    "links": (parse_links, False),
    "integrator": (parse_integrator, False),
    "tangential": (parse_tangential, False),
    "neighbor": (parse_neighbor, False),
    "checks": (parse_checks, False),
    "stages": (parse_stages, False),
}


def scene_from_dict(data, source="<dict>"):
    """Validate a scene given as a dict (what the YAML file holds)."""
    ctx = Checks(source)
    if not isinstance(data, dict):
        ctx.fail("(top level)", "a scene must be a mapping of sections", "see README: Scene format")
    dims = data.get("dimensions", 2)
    if isinstance(dims, bool) or dims not in (2, 3):
        ctx.fail("dimensions", f"must be 2 or 3, got {dims!r}", "write dimensions: 3 for spheres, or leave it out (2)")
    if dims == 3:
        return scene3_from_dict(data, source)
    _refuse_3d_keys(data, ctx)
    for key in data:
        if key not in SECTIONS:
            ctx.fail(str(key), "unknown key", f"use one of: {', '.join(SECTIONS)}")
    out = {"thickness": None, "gravity": np.zeros(2)}
    parse_sections(SECTIONS, data, ctx, out, "README: Scene format")
    check_stages_or_time(out, ctx)
    out.pop("block_first", None)
    out.pop("lattice", None)
    return Scene(source=str(source), raw=data, **out)


def _refuse_3d_keys(data, ctx):
    """A 3D key in a 2D scene: one line that names it and the key that makes the scene 3D."""
    for k, p in enumerate(data.get("particles") or []):
        if isinstance(p, dict):
            for key in ("z", "vz"):
                if key in p:
                    ctx.fail(f"particles[{k}].{key}", "a 3D key in a 2D scene", "add dimensions: 3 (or remove it)")
            if isinstance(p.get("omega"), (list, tuple)):
                ctx.fail(f"particles[{k}].omega", "a 3D spin [wx, wy, wz] in a 2D scene",
                         "add dimensions: 3, or give the 2D spin as one number")
    for k, w in enumerate(data.get("walls") or []):
        if isinstance(w, dict) and "kind" in w:
            ctx.fail(f"walls[{k}].kind", f"a 3D wall ({w['kind']!r}) in a 2D scene",
                     "add dimensions: 3, or give a 2D wall as {from: [x, y], to: [x, y], material}")
    if isinstance(data.get("gravity"), (list, tuple)) and len(data["gravity"]) == 3:
        ctx.fail("gravity", "a 3D vector in a 2D scene", "add dimensions: 3, or write gravity: [gx, gy]")


def load_scene(path):
    """Load and validate a scene file; raises SceneError with a one-line message."""
    return scene_from_dict(read_yaml(path), source=str(path))
