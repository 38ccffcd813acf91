"""The saved state: everything the run holds right before the cut, for a later run that differs only
in the blade and the cutting stage (a sweep consolidates once)."""
import hashlib
import json
import os
import shutil
from pathlib import Path

import numpy as np

from ..errors import SceneError
from ..kernel import NBROKEN, S_REACH
from ..params import CD, KT
from ..state import grow
from .blade import blade_walls
from .limits import stages_of

STATE_FORMAT = "native_model state 1"


def _before_cut(scene):
    """The scene as far as it shapes the state before cutting (the blade's walls' list, not its place)."""
    raw = json.loads(json.dumps(scene.raw, default=str))
    raw.pop("name", None)
    # the hash sorts keys: the materials' order, which numbers them in the state, is kept beside them
    raw["material_order"] = list(raw.get("materials", {}))
    if "blade" in raw:       # placed when the cut starts, off until then: its walls' rows are the
        # scene's own when a state is loaded (load_state), so its shape (bevel) does not count
        raw["blade"] = {k: raw["blade"][k] for k in ("contacts", "material") if k in raw["blade"]}
    stages = raw.get("stages", [])
    cut = next((k for k, st in enumerate(stages) if st.get("kind") == "cutting"), len(stages))
    raw["stages"] = stages[:cut]
    return raw


def _hash(raw):
    return hashlib.sha256(json.dumps(raw, sort_keys=True).encode()).hexdigest()


def signature(scene):
    """Hash of everything that shapes the state before cutting."""
    return _hash(_before_cut(scene))


def consolidation_key(scene):
    """The hash a consolidation can be shared on: the signature without the materials' c_d.  Before the
    cut c_d acts only by cutting a link that stretches past c_d (r_i + r_j) (links form on contact,
    form_links has its own tolerance; tests/test_scenes.py), so a state whose consolidation cut no
    link holds the consolidation of every scene that differs from it only in a c_d at least as large
    (``mismatch``).  Grown roots link their elements at t = 0 within (1 + c_d)(r_i + r_j): there c_d
    shapes the links themselves, and the key is the whole signature."""
    raw = _before_cut(scene)
    if not (isinstance(raw.get("roots"), dict) and "architecture" in raw["roots"]):
        for m in raw.get("materials", {}).values():
            m.pop("cd", None)
    return _hash(raw)


def mismatch(sim, header):
    """Why a state's header does not hold this run's consolidation (None: it does): the scene that
    wrote it is this one before the cut, or differs only in c_d, cut no link (breaks 0) and had no
    larger c_d for any linked material pair than this scene has; and the same dt."""
    different = "was consolidated from a different scene (blocks, materials, dt or earlier stages differ)"
    if header.get("dt") != sim.dt:
        return different
    if header.get("signature") == signature(sim.scene):
        return None
    if header.get("key") != consolidation_key(sim.scene):
        return different
    if header.get("breaks", 1) > 0:
        return (f"was consolidated with another c_d and cut {header.get('breaks', 0):.0f} link(s) there: "
                "this scene's c_d would have cut others")
    linked = sim.P[:, :, KT] > 0
    if np.any(sim.P[:, :, CD][linked] < np.asarray(header["cd"], float)[linked]):
        return "was consolidated with a larger c_d than this scene's: a link it kept could have been cut here"
    return None


def write_state(sim, path, stage_index, rows):
    n, nw, nb = sim.pairs.n[0], sim.wpairs.n[0], sim.broken.n[0]
    arrays = {f"p_{k}": v for k, v in sim.particles._asdict().items()}
    arrays.update({f"w_{k}": v for k, v in sim.walls._asdict().items()})
    arrays.update({f"pr_{k}": v[:n] for k, v in sim.pairs._asdict().items() if k != "n"})
    arrays.update({f"wp_{k}": v[:nw] for k, v in sim.wpairs._asdict().items() if k != "n"})
    arrays["broken_keys"] = sim.broken.keys[:nb]
    arrays.update(acc=sim.acc, ctrl=sim.ctrl, settings=sim.settings, meas=sim.meas, vsync=sim.vsync)
    header = {"format": STATE_FORMAT, "signature": signature(sim.scene), "key": consolidation_key(sim.scene),
              "breaks": float(sim.acc[NBROKEN]), "cd": sim.P[:, :, CD].tolist(), "stage_index": stage_index,
              "steps_done": sim.steps_done, "dt": sim.dt, "n_particles": sim.scene.n_particles,
              "rows": rows, "e0": sim.energy_start, "links_at_t0": sim.links_at_t0,
              "blade_walls": blade_walls(sim).tolist()}
    _written(path, lambda tmp: np.savez(tmp, header=np.array(json.dumps(header, default=float)), **arrays))


def _load_walls(sim, arrays, header):
    """The state's walls into the run's, but for the blade's: the blade is off until the cut places
    it, so its rows stay the scene's own (a state of one bevel serves another).  Other walls than the
    scene's (their rows index the wall contacts), or a blade the state has on, do not fit."""
    theirs = np.asarray(header.get("blade_walls", []), int)
    kept_state = np.setdiff1d(np.arange(len(arrays["w_active"])), theirs)
    kept = np.setdiff1d(np.arange(len(sim.walls.active)), blade_walls(sim))
    if not np.array_equal(kept_state, kept):
        raise ValueError(f"walls {kept_state.tolist()} besides the blade's, the scene {kept.tolist()}")
    if np.any(arrays["w_active"][theirs] != 0):
        raise ValueError("the state's blade is on (a state is saved before the cut)")
    for k, arr in sim.walls._asdict().items():
        arr[kept] = arrays[f"w_{k}"][kept_state]


def copy_state(src, dst):
    """A state file as another scene's (a copy: its header says which scene consolidated it)."""
    _written(dst, lambda tmp: shutil.copyfile(src, tmp))


def _written(path, write):
    """``write(tmp)`` beside ``path``, then switched into place (a reader never sees half a state)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp.npz")
    try:
        write(tmp)
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)


def _load_list(z, prefix, lst, scratch):
    """A contact list (and its scratch twin, grown alike) filled from a state file's arrays."""
    n = len(z[f"{prefix}_i"])
    if n > len(lst.i):
        lst, scratch = grow(lst, 2 * n), grow(scratch, 2 * n)
    for k, arr in lst._asdict().items():
        if k != "n":
            arr[:n] = z[f"{prefix}_{k}"]
    lst.n[0] = n
    return lst, scratch


BAD = ("not a readable native_model state file", "give a file written by --save-state or --consolidate-only")


def read_header(path):
    """A state file's header (SceneError in one line when it is missing or not a state file)."""
    path = Path(path)
    if not path.is_file():
        raise SceneError(path, "(state)", "no such state file", "run the consolidation first (--save-state)")
    try:
        with np.load(path, allow_pickle=False) as z:
            header = json.loads(str(z["header"]))
    except Exception as exc:           # truncated, empty, foreign: zipfile, pickle, key and JSON errors
        raise SceneError(path, "(state)", f"{BAD[0]} ({type(exc).__name__})", BAD[1]) from None
    if not isinstance(header, dict) or header.get("format") != STATE_FORMAT:
        raise SceneError(path, "(state)", *BAD)
    return header


def _count_mismatch(sim, header):
    """Why the state's element count is not the scene's (None: it is)."""
    n = header["n_particles"]
    return None if n == sim.scene.n_particles else f"holds {n} elements, the scene {sim.scene.n_particles}"


def usable_state(sim, paths):
    """The first of ``paths`` that holds this run's consolidation (``mismatch``; the same element
    count), and why each one before it does not: (path or None, {path: why})."""
    refused = {}
    for path in paths:
        h = read_header(path)
        why = mismatch(sim, h) or _count_mismatch(sim, h)
        if why is None:
            return str(path), refused
        refused[str(path)] = why
    return None, refused


def load_state(sim, path):
    path = Path(path)
    header = read_header(path)
    why = mismatch(sim, header)
    if why:
        raise SceneError(sim.scene.source, "(resume)", f"the state {path} {why}",
                         "consolidate this scene first, or resume the scene that wrote it")
    try:
        why = _count_mismatch(sim, header)
        if why:
            raise SceneError(path, "(state)", why, BAD[1])
        with np.load(path, allow_pickle=False) as z:
            arrays = {name: z[name] for name in z.files}
        steps_done, e0, stage_index = int(header["steps_done"]), header["e0"], int(header["stage_index"])
        if not 0 <= stage_index < len(stages_of(sim.scene)):
            raise SceneError(path, "(state)", f"stage {stage_index} is not a stage of the scene", BAD[1])
    except SceneError:
        raise
    except Exception as exc:           # truncated past the header, a header without its keys
        raise SceneError(path, "(state)", f"{BAD[0]} ({type(exc).__name__})", BAD[1]) from None
    try:
        for k, arr in sim.particles._asdict().items():
            arr[...] = arrays[f"p_{k}"]
        _load_walls(sim, arrays, header)
        sim.pairs, sim.scratch = _load_list(arrays, "pr", sim.pairs, sim.scratch)
        sim.wpairs, sim.wscratch = _load_list(arrays, "wp", sim.wpairs, sim.wscratch)
        nb = len(arrays["broken_keys"])
        if nb > len(sim.broken.keys):
            sim.broken = grow(sim.broken, 2 * nb)
        sim.broken.keys[:nb] = arrays["broken_keys"]
        sim.broken.n[0] = nb
        for k in ("acc", "ctrl", "settings", "meas", "vsync"):
            getattr(sim, k)[...] = arrays[k]
        sim.settings[S_REACH] = sim.reach      # this scene's pair reach: (1 + its c_d)(r_i + r_j) + skin
    except (KeyError, ValueError, TypeError) as exc:   # the right kind of file, the wrong shape
        raise SceneError(path, "(state)", f"does not fit this scene's arrays ({type(exc).__name__}: {exc})",
                         BAD[1]) from None
    sim.steps_done = steps_done
    sim.energy_start = e0
    return header
