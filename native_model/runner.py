"""Stages and outputs of a run: consolidation, link formation, settling, cutting.

A scene without ``stages`` is one stage of ``time.duration`` with rows every
``output.every``.  With stages, each has its own duration and output interval;
rows run on across stages (column ``stage``).  The state right before the
first cutting stage can be saved and a later run resumed from it, so a sweep
over cutting speeds consolidates once.
"""
import hashlib
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

from . import kernel
from .errors import SceneError, UnstableRun
from .output import TIMESERIES_COLUMNS, ResultDir, TimeseriesWriter, write_final, write_meta
from .sanity import OVERLAP_LIMIT, contact_types, energy_residual, energy_warning, max_pair_overlap, packing_state
from .snapshots import write_links, write_snapshot
from .params import CD, KT
from .state import BONDED, BROKEN

BLADE_COLUMNS = ("blade_x", "blade_y", "blade_fx", "blade_fy")


class BlockGone(Exception):
    """The cut found nothing to cut (the run ends with status "unstable" and its message)."""
STATE_FORMAT = "native_model state 1"


def _stages(scene):
    if scene.stages:
        return scene.stages
    return [{"kind": "run", "duration": scene.duration, "output_every": scene.output_every,
             **({"snapshot_every": scene.snapshot_every} if scene.snapshot_every else {})}]


# ------------------------------------------------------------------ blade
def block_surface(sim):
    """Height of the consolidated surface: the median over columns (4 r wide, the
    middle 80 % of the block) of the highest element top."""
    blk = sim.scene.block
    x0, L, r = blk["origin"][0], blk["size"][0], blk["radius"]
    p = sim.particles
    free = p.fixed == 0
    x, top = p.pos[free, 0], p.pos[free, 1] + p.radius[free]
    edges = np.arange(x0 + 0.1 * L, x0 + 0.9 * L + 1e-12, 4 * r)
    tops = [top[(x >= a) & (x < b)].max() for a, b in zip(edges[:-1], edges[1:])
            if np.any((x >= a) & (x < b))]
    return float(np.median(tops)) if tops else math.nan


def blade_walls(sim):
    return np.array([k for k, t in enumerate(sim.scene.wall_tag) if t == "blade"], int)


def place_blade(sim):
    """Put the blade at its start: tip at the cutting depth below the consolidated
    surface, front face start_gap before the leftmost element above the tip (the
    block may have spread once its container sides were removed).  Returns (x0, tip_y)."""
    from .builders import blade_polygon
    b = sim.scene.blade
    p = sim.particles
    tip_y = block_surface(sim) - b["depth"]
    above = (p.fixed == 0) & (p.pos[:, 1] + p.radius > tip_y)
    if not np.isfinite(tip_y) or not above.any():
        raise BlockGone(f"no soil above the blade's tip when the cut starts (surface {tip_y + b['depth']:.4g} m): "
                        "the block fell apart or left its place before cutting")
    front = float(np.min(p.pos[above, 0] - p.radius[above])) - b["start_gap"]
    idx = blade_walls(sim)
    for k, (a, c) in zip(idx, blade_polygon(front, tip_y, b["thickness"], b["tip_angle"], b["height"],
                                                     b.get("bevel", "back"))):
        sim.walls.a[k] = a
        sim.walls.b[k] = c
    sim.walls.active[idx] = 1
    sim.ctrl[kernel.C_REBUILD] = 1
    return front, tip_y


def set_blade_speed(sim, v):
    sim.flush_drift()
    idx = blade_walls(sim)
    sim.walls.vel[idx, 0] = v
    sim.walls.vel[idx, 1] = 0.0


def cutting_duration(sim):
    """Until the back face has passed the block's far edge (plus the ramp's lag);
    the start is at most 10 % of the block length before its edge."""
    b, blk = sim.scene.blade, sim.scene.block
    travel = b["start_gap"] + 1.1 * blk["size"][0] + b["thickness"]
    return travel / b["speed"] + 0.5 * b["ramp"]


# ------------------------------------------------------------------ what a run may ask for
MAX_STEPS = 1.0e10
MAX_ELEMENT_STEPS = 1.0e13      # about a week at this engine's 2e7 element-steps/s a thread
MAX_ROWS = 1.0e7                # rows of timeseries.csv (kept in memory too)


def check_budget(sim):
    """Refuse a run whose step or row count no machine here finishes (dt: 1e-300, duration: 1e300)."""
    dt, n = sim.dt, sim.scene.n_particles
    steps = rows = 0.0
    for st in _stages(sim.scene):
        if st["kind"] == "form_links":
            continue
        d = cutting_duration(sim) if st["duration"] == "auto" else st["duration"]
        k = d / dt
        steps += k
        rows += k / max(1.0, round(st["output_every"] / dt))
    key = "stages" if sim.scene.stages else "time"
    if not (steps <= MAX_STEPS and steps * n <= MAX_ELEMENT_STEPS):
        raise SceneError(sim.scene.source, key, f"the run would take {steps:.3g} steps of {dt:.3g} s "
                         f"({steps * n:.3g} element-steps)",
                         f"the limit is {MAX_STEPS:.0e} steps and {MAX_ELEMENT_STEPS:.0e} element-steps: "
                         "shorten the run or raise dt")
    if not rows <= MAX_ROWS:
        raise SceneError(sim.scene.source, "output.every" if key == "time" else "stages",
                         f"the run would write {rows:.3g} rows", f"write at most {MAX_ROWS:.0e}: raise output_every")


# ------------------------------------------------------------------ links
def form_links(sim, tolerance):
    """Link every pair of tension-capable elements closer than (1 + tol)(r_i + r_j),
    stress-free (the link's rest separation is the current one)."""
    p, pr = sim.particles, sim.pairs
    n = pr.n[0]
    i, j = pr.i[:n], pr.j[:n]
    d = np.hypot(*(p.pos[j] - p.pos[i]).T)
    sr = p.radius[i] + p.radius[j]
    kt = sim.P[p.material[i], p.material[j], 5]
    sel = (d <= (1.0 + tolerance) * sr) & (kt > 0) & ((pr.flags[:n] & BROKEN) == 0)
    pr.flags[:n][sel] |= BONDED
    pr.ft[:n][sel] = 0.0
    pr.sep[:n][sel] = np.maximum(d[sel] - sr[sel], 0.0)
    return int(np.count_nonzero(sel))


def link_keys(sim):
    """The intact links as a set of element-pair keys."""
    i, j, _ = sim.links()
    return set((i.astype(np.int64) << 32 | j.astype(np.int64)).tolist())


def crack_count(before, after, breaks):
    """What the cut did to the links: breaks counts every cut (a pair that breaks, touches, re-links
    and breaks again counts twice); cracks_open are links of the cut's start that are gone at its
    end; links_reformed the breaks that did not leave a crack (re-linked since)."""
    breaks = int(round(breaks))
    open_ = len(before - after)
    return {"links_at_start": len(before), "links_at_end": len(after), "link_breaks": breaks,
            "cracks_open": open_, "links_new": len(after - before), "links_reformed": max(breaks - open_, 0)}


def wall_contact_energy(sim, walls):
    """Spring energy (J) of the element contacts with the given walls: normal, tangential, rolling."""
    from .params import KN, KR, KS
    p, wp, W = sim.particles, sim.wpairs, sim.walls
    n = wp.n[0]
    sel = np.isin(wp.w[:n], np.asarray(walls, np.int64))
    e = 0.0
    for k in np.flatnonzero(sel):
        i, w = int(wp.i[k]), int(wp.w[k])
        a, b, c = W.a[w], W.b[w], p.pos[i]
        ab = b - a
        t = min(max(float((c - a) @ ab / (ab @ ab)), 0.0), 1.0) if ab @ ab > 0 else 0.0
        overlap = p.radius[i] - float(np.hypot(*(c - a - t * ab)))
        vals = sim.PW[p.material[i], W.material[w]]
        if overlap > 0:
            e += 0.5 * vals[KN] * overlap * overlap
        if wp.es[k] != 0.0 and vals[KS] > 0:
            e += 0.5 * wp.es[k] ** 2 / vals[KS]
        if wp.mr[k] != 0.0 and vals[KR] > 0:
            e += 0.5 * wp.mr[k] ** 2 / vals[KR]
    return float(e)


def remove_walls(sim, walls):
    """Take walls out (the container's sides once the links hold the block): the energy their
    contacts held is lost with them and booked as dissipated, so the budget stays closed.
    Returns that energy (J)."""
    e = wall_contact_energy(sim, walls)
    sim.acc[kernel.DISS] += e
    sim.walls.active[np.asarray(walls, np.int64)] = 0
    sim.ctrl[kernel.C_REBUILD] = 1
    return e


def fix_base(sim):
    """The soil bin's floor: elements of the block's bottom layer (lower edge within half
    a radius of the floor) become fixed, at rest.  Their energy leaves the budget."""
    blk = sim.scene.block
    p = sim.particles
    y0, r = blk["origin"][1], blk["radius"]
    sel = (p.fixed == 0) & (p.pos[:, 1] - p.radius < y0 + 0.5 * r)
    g = sim.scene.gravity
    removed = float(np.sum(0.5 * p.mass[sel] * np.sum(p.vel[sel] ** 2, axis=1)
                           + 0.5 * p.inertia[sel] * p.omega[sel] ** 2
                           - p.mass[sel] * (p.pos[sel] @ g)))
    p.fixed[sel] = 1
    p.inv_mass[sel] = 0.0
    p.inv_inertia[sel] = 0.0
    p.vel[sel] = 0.0
    p.omega[sel] = 0.0
    if sim._e0 is not None:
        sim._e0["total"] -= removed
        sim._e0["pe"] += float(np.sum(p.mass[sel] * (p.pos[sel] @ g)))
    return int(sel.sum())


def _link_at_start(sim, chosen, reach):
    """Link the neighbour-list pairs that ``chosen(i, j, mi, mj)`` picks, are within reach(i, j, sum of
    radii) (centre distance) and whose materials have a link (k_t > 0), each at its present gap.
    Returns the number linked."""
    p, pr = sim.particles, sim.pairs
    n = pr.n[0]
    i, j = pr.i[:n].astype(np.int64), pr.j[:n].astype(np.int64)
    mi, mj = p.material[i], p.material[j]
    d = np.hypot(*(p.pos[j] - p.pos[i]).T)
    sr = p.radius[i] + p.radius[j]
    sel = chosen(i, j, mi, mj) & (d <= reach(mi, mj, sr)) & (sim.P[mi, mj, KT] > 0)
    pr.flags[:n][sel] |= BONDED
    pr.sep[:n][sel] = np.maximum(d[sel] - sr[sel], 0.0)
    return int(np.count_nonzero(sel))


def link_material_pairs(sim, pairs, tolerance=1e-6):
    """Initial links (straight roots): touching pairs of the given material pairs."""
    names = sim.scene.material_names
    wanted = {tuple(sorted((names.index(a), names.index(b)))) for a, b in pairs}

    def chosen(i, j, mi, mj):
        return np.array([tuple(sorted((a, b))) in wanted for a, b in zip(mi.tolist(), mj.tolist())], bool)
    return _link_at_start(sim, chosen, lambda mi, mj, sr: (1.0 + tolerance) * sr)


def link_element_pairs(sim, wanted):
    """Initial links along grown roots: the given element pairs (i, j), each linked at its present gap
    when it is a pair of the neighbour list within the link's reach (1 + c_d)(r_i + r_j)."""
    size = sim.particles.radius.size
    w = np.asarray(wanted, np.int64).reshape(-1, 2)
    want = np.minimum(w[:, 0], w[:, 1]) * size + np.maximum(w[:, 0], w[:, 1])

    def chosen(i, j, mi, mj):
        return np.isin(np.minimum(i, j) * size + np.maximum(i, j), want)
    return _link_at_start(sim, chosen, lambda mi, mj, sr: (1.0 + sim.P[mi, mj, CD]) * sr * (1.0 + 1e-9))


# ------------------------------------------------------------------ state
def signature(scene):
    """Hash of everything that shapes the state before cutting."""
    raw = json.loads(json.dumps(scene.raw, default=str))
    raw.pop("name", None)
    if "blade" in raw:       # placed when the cut starts: only what shapes its walls' list counts
        raw["blade"] = {k: raw["blade"][k] for k in ("bevel", "contacts", "material") if k in raw["blade"]}
    stages = raw.get("stages", [])
    cut = next((k for k, st in enumerate(stages) if st.get("kind") == "cutting"), len(stages))
    raw["stages"] = stages[:cut]
    return hashlib.sha256(json.dumps(raw, sort_keys=True).encode()).hexdigest()


def write_state(sim, path, stage_index, rows):
    n, nw, nb = sim.pairs.n[0], sim.wpairs.n[0], sim.broken.n[0]
    arrays = {f"p_{k}": v for k, v in sim.particles._asdict().items()}
    arrays.update({f"w_{k}": v for k, v in sim.walls._asdict().items()})
    arrays.update({f"pr_{k}": v[:n] for k, v in sim.pairs._asdict().items() if k != "n"})
    arrays.update({f"wp_{k}": v[:nw] for k, v in sim.wpairs._asdict().items() if k != "n"})
    arrays["broken_keys"] = sim.broken.keys[:nb]
    arrays.update(acc=sim.acc, ctrl=sim.ctrl, settings=sim.settings, meas=sim.meas, vsync=sim.vsync)
    header = {"format": STATE_FORMAT, "signature": signature(sim.scene), "stage_index": stage_index,
              "steps_done": sim.steps_done, "dt": sim.dt, "n_particles": sim.scene.n_particles,
              "rows": rows, "e0": sim._e0, "links_at_t0": sim.links_at_t0}
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp.npz")
    try:
        np.savez(tmp, header=np.array(json.dumps(header, default=float)), **arrays)
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)


def _load_list(z, prefix, lst, scratch):
    """A contact list (and its scratch twin, grown alike) filled from a state file's arrays."""
    from .state import grow
    n = len(z[f"{prefix}_i"])
    if n > len(lst.i):
        lst, scratch = grow(lst, 2 * n), grow(scratch, 2 * n)
    for k, arr in lst._asdict().items():
        if k != "n":
            arr[:n] = z[f"{prefix}_{k}"]
    lst.n[0] = n
    return lst, scratch


def load_state(sim, path):
    from .state import grow
    path = Path(path)
    if not path.is_file():
        raise SceneError(path, "(state)", "no such state file", "run the consolidation first (--save-state)")
    bad = ("not a readable native_model state file", "give a file written by --save-state or --consolidate-only")
    try:
        z = np.load(path, allow_pickle=False)
        header = json.loads(str(z["header"]))
        if not isinstance(header, dict) or header.get("format") != STATE_FORMAT:
            raise SceneError(path, "(state)", *bad)
        if header["signature"] != signature(sim.scene) or header["dt"] != sim.dt:
            raise SceneError(sim.scene.source, "(resume)", f"the state {path} was consolidated from a different "
                             "scene (blocks, materials, dt or earlier stages differ)",
                             "consolidate this scene first, or resume the scene that wrote it")
        if header["n_particles"] != sim.scene.n_particles:
            raise SceneError(path, "(state)", f"holds {header['n_particles']} elements, the scene "
                             f"{sim.scene.n_particles}", bad[1])
        arrays = {name: z[name] for name in z.files}
        steps_done, e0, stage_index = int(header["steps_done"]), header["e0"], int(header["stage_index"])
        if not 0 <= stage_index < len(_stages(sim.scene)):
            raise SceneError(path, "(state)", f"stage {stage_index} is not a stage of the scene", bad[1])
    except SceneError:
        raise
    except Exception as exc:           # truncated, empty, foreign: zipfile, pickle, key and JSON errors
        raise SceneError(path, "(state)", f"{bad[0]} ({type(exc).__name__})", bad[1]) from None
    try:
        for k, arr in sim.particles._asdict().items():
            arr[...] = arrays[f"p_{k}"]
        for k, arr in sim.walls._asdict().items():
            arr[...] = arrays[f"w_{k}"]
        sim.pairs, sim.scratch = _load_list(arrays, "pr", sim.pairs, sim.scratch)
        sim.wpairs, sim.wscratch = _load_list(arrays, "wp", sim.wpairs, sim.wscratch)
        nb = len(arrays["broken_keys"])
        if nb > len(sim.broken.keys):
            sim.broken = grow(sim.broken, 2 * nb)
        sim.broken.keys[:nb] = arrays["broken_keys"]
        sim.broken.n[0] = nb
        for k in ("acc", "ctrl", "settings", "meas", "vsync"):
            getattr(sim, k)[...] = arrays[k]
    except (KeyError, ValueError, TypeError) as exc:   # the right kind of file, the wrong shape
        raise SceneError(path, "(state)", f"does not fit this scene's arrays ({type(exc).__name__}: {exc})",
                         bad[1]) from None
    sim.steps_done = steps_done
    sim._e0 = e0
    return header


# ------------------------------------------------------------------ the run
def warn_during_run(sim, text):
    """A warning found while running: into meta.json's warnings and on stderr at once (even --quiet)."""
    sim.warnings.append(text)
    print(f"warning: {sim.scene.source}: {text}", file=sys.stderr, flush=True)


def run_stages(sim, out_dir=None, save_state=None, resume=None, stop_at_cut=False):
    """Run every stage; with out_dir, write the result layout there (through ResultDir:
    locked, staged, switched into place when the run ends, ok or unstable)."""
    if out_dir is None:
        return _run_stages(sim, None, save_state, resume, stop_at_cut)
    with ResultDir(out_dir, sim.scene.source) as rd:
        if sim.progress:
            print(f"[native] {sim.scene.name}: writing into {rd.path} until the run ends", file=sys.stderr,
                  flush=True)
        try:
            result = _run_stages(sim, rd.path, save_state, resume, stop_at_cut)
        except UnstableRun:
            rd.commit()
            raise
        rd.commit()
        return result


def _run_stages(sim, out, save_state, resume, stop_at_cut):
    scene = sim.scene
    has_blade = scene.blade is not None
    columns = TIMESERIES_COLUMNS + ("stage",) + (BLADE_COLUMNS if has_blade else ())
    stages = _stages(scene)
    if stop_at_cut and not any(st["kind"] == "cutting" for st in stages):
        raise SceneError(scene.source, "stages", "no cutting stage to stop before", "drop --consolidate-only")
    first_stage = 0
    rows = []
    if resume is not None:
        header = load_state(sim, resume)
        first_stage = header["stage_index"]
        rows = header["rows"]
        sim.links_at_t0 = header.get("links_at_t0")
    writer = None
    if out is not None:                   # a fresh staging directory (ResultDir)
        write_meta(out / "meta.json", sim.meta("running", 0.0))
        writer = TimeseriesWriter(out / "timeseries.csv", columns)
        for row in rows:
            writer.write(row)
    # totals over the whole run (N element-steps) for progress lines
    durations = [cutting_duration(sim) if st.get("duration") == "auto" else st.get("duration", 0.0)
                 for st in stages]
    total_steps = sum(int(round(d / sim.dt)) for d in durations if d)
    if sim.progress:
        print(f"[native] {scene.name}: loading the step loop for {'+'.join(scene.laws)} "
              "(compiled once per physics and cached)", file=sys.stderr, flush=True)
    sim.compile()                          # before the clock: progress and ETA count stepping only
    if sim.progress and sim.compile_seconds > 2.0:
        print(f"[native] {scene.name}: compiled in {sim.compile_seconds:.1f} s", file=sys.stderr, flush=True)
    t_start = time.perf_counter()
    step_clock = {"seconds": 0.0}          # inside the step loop, without the rows and the output
    steps_at_start = sim.steps_done
    last_print = [t_start]
    status, message = "ok", ""
    blade = {"impulse": np.zeros(2), "t": 0.0}       # x0, y once the blade is placed
    snap_index = [0]
    stage_info = []
    overlap = {"peak": 0.0, "warned": False}
    touched = set()                        # the contact types the rows found touching

    def block_height():
        return block_surface(sim) - scene.block["origin"][1] if scene.block else None

    def check_overlap(row):
        ov = max_pair_overlap(sim)
        overlap["peak"] = max(overlap["peak"], ov)
        if ov > OVERLAP_LIMIT and not overlap["warned"]:
            overlap["warned"] = True
            w = (f"elements overlap by {ov:.2f} of their radius at t = {row['t']:.4g} s ({row['stage']}), past "
                 f"{OVERLAP_LIMIT:g}: a linear spring means little there (the mass, gravity or speed press the "
                 "packing too hard)")
            warn_during_run(sim, w)

    def blade_row(row):
        if not has_blade:
            return
        idx = blade_walls(sim)
        if "x0" not in blade:        # not placed yet: no position (a resumed run's early rows agree)
            row.update(blade_x=float("nan"), blade_y=float("nan"), blade_fx=0.0, blade_fy=0.0)
            return
        imp = sim.walls.impulse[idx].sum(axis=0)
        dt_row = row["t"] - blade["t"]
        f = (imp - blade["impulse"]) / dt_row if dt_row > 0 else np.zeros(2)
        blade["impulse"], blade["t"] = imp.copy(), row["t"]
        # the front face and the tip, whichever side carries the bevel
        row.update(blade_x=float(sim.walls.a[idx, 0].max()), blade_y=float(sim.walls.a[idx, 1].min()),
                   blade_fx=float(f[0]), blade_fy=float(f[1]))

    def emit(stage, snap, t):
        nonlocal status, message
        row = sim.row()
        row["t"] = t
        row["stage"] = stage["kind"]
        blade_row(row)
        if not all(np.isfinite(row[c]) for c in TIMESERIES_COLUMNS if c != "t"):
            status = "unstable"
            message = (f"non-finite state near t = {row['t']:.6g} s (dt = {sim.dt:.3g} s, "
                       f"bound {sim.dt_bound:.3g} s): the integration blew up")
            return False
        check_overlap(row)
        touched.update(contact_types(sim))
        total = (row["kinetic_energy"] + row["elastic_energy"] + row["potential_energy"]
                 + row["dissipated_energy"] - row["external_work"])
        if sim._e0 is None:
            sim._e0 = {"total": total, "pe": row["potential_energy"],
                       "scale": abs(row["kinetic_energy"]) + abs(row["elastic_energy"])}
        rows.append(row)
        if writer:
            writer.write(row)
        if snap and out is not None:
            write_snapshot(sim, out / "snapshots", snap_index[0], row)
            snap_index[0] += 1
        e0 = sim._e0
        scale = (e0["scale"] + abs(row["external_work"]) + abs(row["dissipated_energy"])
                 + abs(row["potential_energy"] - e0["pe"]) + 1e-300)
        if total - e0["total"] > 0.5 * scale:
            status = "unstable"
            message = (f"runaway energy at t = {row['t']:.6g} s: the budget gained "
                       f"{total - e0['total']:.3g} J against {scale:.3g} J of physical energy "
                       f"(dt = {sim.dt:.3g} s, one-contact bound {sim.dt_bound:.3g} s)")
            return False
        now = time.perf_counter()
        done = sim.steps_done - steps_at_start
        if sim.progress and now - last_print[0] > 5.0 and done > 0:
            last_print[0] = now
            rate = done * scene.n_particles / max(now - t_start, 1e-9)
            left = max(total_steps - sim.steps_done, 0)
            eta = left * scene.n_particles / max(rate, 1e-9)
            print(f"[native] {scene.name}: {stage['kind']} t = {row['t']:.4g} s "
                  f"({100 * sim.steps_done / max(total_steps, 1):.0f} %), {rate:.3g} element-steps/s, "
                  f"ETA {eta:.0f} s", file=sys.stderr, flush=True)
        return True

    try:
        if resume is None:
            sim.settings[kernel.S_FORM] = 1.0 if sim.use_tension and scene.form_on_contact else 0.0
            sim.links_at_t0 = 0
            if scene.initial_links:
                sim.links_at_t0 += link_material_pairs(sim, scene.initial_links)
            if scene.initial_link_pairs:
                made = link_element_pairs(sim, scene.initial_link_pairs)
                sim.links_at_t0 += made
                if made < len(scene.initial_link_pairs):
                    warn_during_run(sim, f"{len(scene.initial_link_pairs) - made} of {len(scene.initial_link_pairs)} "
                                    "root links could not be made (the pair is not within the link's reach)")
        for k in range(first_stage, len(stages)):
            st = stages[k]
            last = k == len(stages) - 1
            kind = st["kind"]
            if kind == "cutting" and save_state is not None:
                write_state(sim, save_state, k, rows)
                if stop_at_cut:
                    break
            info = {"kind": kind, "t_start": sim.steps_done * sim.dt}
            if kind == "form_links":
                info["links_formed"] = form_links(sim, st["tolerance"])
                if scene.block and scene.block.get("fixed_base"):
                    info["fixed_base_elements"] = fix_base(sim)
                sim.settings[kernel.S_FORM] = 1.0 if sim.use_tension and scene.form_on_contact else 0.0
                if st["remove_container_sides"]:
                    sides = [w for w, tag in enumerate(scene.wall_tag) if tag == "container_side"]
                    info["side_contact_energy"] = remove_walls(sim, sides)
                stage_info.append(info)
                if last:
                    sim.finish_row()
                    emit(st, True, sim.steps_done * sim.dt)
                continue
            if kind == "consolidation":
                sim.settings[kernel.S_FORM] = 0.0      # the block settles before links form
            if kind == "cutting":
                # the packing the blade meets (also for a run resumed at the cut, which has no
                # earlier stage of its own)
                info["packing_before"] = packing_state(sim, block_height())
                try:
                    blade["x0"], blade["y"] = place_blade(sim)
                except BlockGone as exc:
                    status, message = "unstable", str(exc)
                    break
                info.update(blade_x0=blade["x0"], tip_y=blade["y"], surface=blade["y"] + scene.blade["depth"])
                floor = scene.block["origin"][1] + scene.block["radius"]
                if blade["y"] < floor:      # the block settled lower than the depth asks for
                    w = (f"the blade's tip starts {1e3 * (floor - blade['y']):.3g} mm below the block's bottom "
                         f"layer (surface {1e3 * info['surface']:.4g} mm, depth {1e3 * scene.blade['depth']:.4g} "
                         "mm): it ploughs the floor")
                    warn_during_run(sim, w)
                blade["impulse"] = sim.walls.impulse[blade_walls(sim)].sum(axis=0).copy()
                blade["t"] = sim.steps_done * sim.dt
                blade["links"] = link_keys(sim)
                blade["breaks"] = float(sim.acc[kernel.NBROKEN])
            duration = cutting_duration(sim) if st["duration"] == "auto" else st["duration"]
            n_steps = max(1, int(round(duration / sim.dt)))
            spr = max(1, int(round(st["output_every"] / sim.dt)))
            snap_every = st.get("snapshot_every")
            sps = max(1, int(round(snap_every / sim.dt))) if snap_every else None
            marks = list(range(0, n_steps, spr))
            stage_step0 = sim.steps_done
            next_snap = 0
            ok = True
            for m, step in enumerate(marks):
                n = (marks[m + 1] if m + 1 < len(marks) else n_steps) - step
                if kind == "cutting":
                    ramp = scene.blade["ramp"]
                    t_mid = (step + 0.5 * n) * sim.dt
                    set_blade_speed(sim, scene.blade["speed"] * (min(1.0, t_mid / ramp) if ramp > 0 else 1.0))
                snap = sps is not None and step >= next_snap
                if snap:
                    next_snap = (step // sps + 1) * sps
                t_row = sim.steps_done * sim.dt
                emitted = []

                def on_measure(st=st, snap=snap, t_row=t_row):
                    t_emit = time.perf_counter()
                    emitted.append(emit(st, snap, t_row))
                    step_clock["seconds"] -= time.perf_counter() - t_emit
                    return emitted[-1]
                t_loop = time.perf_counter()
                finite = sim.step_rows(n, on_measure)     # the row is taken at the interval's start
                step_clock["seconds"] += time.perf_counter() - t_loop
                if emitted and not emitted[-1]:
                    ok = False
                    break
                if not finite:
                    status = "unstable"
                    message = (f"non-finite state in {kind} after t = {t_row:.6g} s "
                               f"(dt = {sim.dt:.3g} s, bound {sim.dt_bound:.3g} s): the integration blew up")
                    ok = False
                    break
                sim.steps_done += n
            if not ok:
                break
            assert sim.steps_done == stage_step0 + n_steps
            if kind == "cutting":
                set_blade_speed(sim, 0.0)
                info.update(crack_count(blade["links"], link_keys(sim), sim.acc[kernel.NBROKEN] - blade["breaks"]))
            info["t_end"] = sim.steps_done * sim.dt
            info["packing"] = packing_state(sim, block_height())
            stage_info.append(info)
            if last:
                if not sim.finish_row():
                    status, message = "unstable", f"non-finite state at the end, t = {sim.steps_done * sim.dt:.6g} s"
                else:
                    emit(st, sps is not None, sim.steps_done * sim.dt)
    finally:
        if writer:
            writer.close()
    wall = time.perf_counter() - t_start
    residual = energy_residual(*([r[c] for r in rows] for c in ("kinetic_energy", "elastic_energy",
                                                                 "potential_energy", "dissipated_energy",
                                                                 "external_work")))
    text, budget = energy_warning(residual, sim.bounds, sim.dt, touched) if status == "ok" else (None, None)
    if text:
        warn_during_run(sim, text)
    meta = sim.meta(status, wall, message)
    meta["energy_residual"] = residual
    if budget:
        meta["energy_budget"] = budget
    meta["step_seconds"] = step_clock["seconds"]
    meta["stages"] = stage_info
    meta["columns"] = list(columns)
    cut = [st for st in stage_info if st["kind"] == "cutting" and "packing_before" in st]
    meta["packing"] = dict(cut[0].pop("packing_before") if cut else packing_state(sim, block_height()),
                           at="before the cut" if cut else "end")
    meta["max_pair_overlap_ratio"] = overlap["peak"]
    meta["links_at_t0"] = sim.links_at_t0     # the roots' links made at t = 0
    meta.update(block=scene.block, roots=scene.roots, blade=scene.blade, mass_thickness=scene.thickness,
                soil_density=float(scene.materials[scene.block["material"]].get("density", 0.0))
                if scene.block else None)
    if out is not None:
        write_final(out / "final.csv", sim.final_rows())
        write_links(sim, out / "links.csv")
        write_meta(out / "meta.json", meta)
    ts = {c: np.array([r[c] for r in rows]) for c in columns}
    from .simulation import RunResult
    result = RunResult(status, ts, meta, message)
    if status != "ok":
        raise UnstableRun(f"{scene.source}: {message}")
    return result

