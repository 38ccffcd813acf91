"""Stages of a run: consolidation, link formation, settling, cutting.

A scene without ``stages`` is one stage of ``time.duration`` with rows every ``output.every``.  With
stages, each has its own duration and output interval; rows run on across stages (column ``stage``).
The state right before the first cutting stage can be saved and a later run resumed from it, so a
sweep over cutting speeds consolidates once (``saved_state.py``).
"""
import sys
import time

import numpy as np

from .. import kernel
from ..errors import SceneError, UnstableRun
from ..output import TIMESERIES_COLUMNS, ResultDir, write_final, write_meta
from ..result import RunResult
from ..sanity import energy_residual, energy_warning, packing_state
from ..snapshots import write_links
from engine_rules.units import out_of_plane_depth, units_block
from .blade import BlockGone, blade_columns, block_surface, cutting_duration, place_blade, set_blade_speed, up_axis
from .boundaries import fix_base, remove_walls
from .limits import stages_of
from .links import crack_count, form_links, link_element_pairs, link_keys, link_material_pairs
from .record import Recorder, warn_during_run
from .saved_state import load_state, write_state


def run_stages(sim, out_dir=None, save_state=None, resume=None, stop_at_cut=False):
    """Run every stage; with out_dir, write the result layout there (through ResultDir:
    locked, staged, switched into place when the run ends, ok or unstable)."""
    if out_dir is None:
        return _run(sim, None, save_state, resume, stop_at_cut)
    with ResultDir(out_dir, sim.scene.source) as rd:
        if sim.progress:
            print(f"[native] {sim.scene.name}: writing into {rd.path} until the run ends", file=sys.stderr,
                  flush=True)
        try:
            result = _run(sim, rd.path, save_state, resume, stop_at_cut)
        except UnstableRun:
            rd.commit()
            raise
        rd.commit()
        return result


def block_height(sim):
    scene = sim.scene
    return block_surface(sim) - scene.block["origin"][up_axis(sim)] if scene.block else None


def links_at_t0(sim):
    """The roots' links at t = 0 (straight roots by material pair, lattice and grown roots by element
    pair); the count goes to meta.json."""
    scene = sim.scene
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


def form_links_stage(sim, st, info):
    """Links between the touching pairs, the floor fixed, the container's sides taken out."""
    scene = sim.scene
    info["links_formed"] = form_links(sim, st["tolerance"])
    if scene.block and scene.block.get("fixed_base"):
        info["fixed_base_elements"] = fix_base(sim)
    sim.settings[kernel.S_FORM] = 1.0 if sim.use_tension and scene.form_on_contact else 0.0
    if st["remove_container_sides"]:
        sides = [w for w, tag in enumerate(scene.wall_tag) if tag == "container_side"]
        info["side_contact_energy"] = remove_walls(sim, sides)


def start_cut(sim, rec, info):
    """Place the blade on the consolidated surface; the links and breaks at the cut's start.
    Returns the state the cut's end compares with, or None when there is nothing to cut."""
    scene = sim.scene
    # the packing the blade meets (also for a run resumed at the cut, which has no earlier stage)
    info["packing_before"] = packing_state(sim, block_height(sim))
    try:
        x0, y = place_blade(sim)
    except BlockGone as exc:
        rec.fail(str(exc))
        return None
    info.update(blade_x0=x0, tip_y=y, surface=y + scene.blade["depth"])
    floor = scene.block["origin"][up_axis(sim)] + scene.block["radius"]
    if y < floor:      # the block settled lower than the depth asks for
        warn_during_run(sim, f"the blade's tip starts {1e3 * (floor - y):.3g} mm below the block's bottom "
                        f"layer (surface {1e3 * info['surface']:.4g} mm, depth {1e3 * scene.blade['depth']:.4g} "
                        "mm): it ploughs the floor")
    rec.blade.start(sim, x0, y)
    return {"links": link_keys(sim), "breaks": float(sim.acc[kernel.NBROKEN])}


def step_stage(sim, rec, st, clock):
    """Step a stage of a duration: a row at the start of every output interval (snapshots at theirs),
    the blade's speed set per interval in a cut.  Returns False when the run has failed."""
    kind = st["kind"]
    duration = cutting_duration(sim) if st["duration"] == "auto" else st["duration"]
    n_steps = max(1, int(round(duration / sim.dt)))
    spr = max(1, int(round(st["output_every"] / sim.dt)))
    snap_every = st.get("snapshot_every")
    sps = max(1, int(round(snap_every / sim.dt))) if snap_every else None
    marks = list(range(0, n_steps, spr))
    stage_step0 = sim.steps_done
    next_snap = 0
    for m, step in enumerate(marks):
        n = (marks[m + 1] if m + 1 < len(marks) else n_steps) - step
        if kind == "cutting":
            ramp = sim.scene.blade["ramp"]
            t_mid = (step + 0.5 * n) * sim.dt
            set_blade_speed(sim, sim.scene.blade["speed"] * (min(1.0, t_mid / ramp) if ramp > 0 else 1.0))
        snap = sps is not None and step >= next_snap
        if snap:
            next_snap = (step // sps + 1) * sps
        t_row = sim.steps_done * sim.dt
        recorded = []

        def on_measure(snap=snap, t_row=t_row):     # the row is taken at the interval's start
            t_rec = time.perf_counter()
            recorded.append(rec.record(st, snap, t_row))
            clock["seconds"] -= time.perf_counter() - t_rec
            return recorded[-1]
        t_loop = time.perf_counter()
        finite = sim.step_rows(n, on_measure)
        clock["seconds"] += time.perf_counter() - t_loop
        if recorded and not recorded[-1]:
            return False
        if not finite:
            return rec.fail(f"non-finite state in {kind} after t = {t_row:.6g} s "
                            f"(dt = {sim.dt:.3g} s, bound {sim.dt_bound:.3g} s): the integration blew up")
        sim.steps_done += n
    assert sim.steps_done == stage_step0 + n_steps
    return True


def last_row(sim, rec, st, snap):
    """The closing row of the run's last stage."""
    if not sim.finish_row():
        rec.fail(f"non-finite state at the end, t = {sim.steps_done * sim.dt:.6g} s")
    else:
        rec.record(st, snap, sim.steps_done * sim.dt)


def _run(sim, out, save_state, resume, stop_at_cut):
    scene = sim.scene
    columns = (TIMESERIES_COLUMNS + ("stage",) + (blade_columns(sim) if scene.blade is not None else ())
               + sim.extra_columns)
    stages = stages_of(scene)
    if stop_at_cut and not any(st["kind"] == "cutting" for st in stages):
        raise SceneError(scene.source, "stages", "no cutting stage to stop before", "drop --consolidate-only")
    first_stage, rows = 0, []
    if resume is not None:
        header = load_state(sim, resume)
        first_stage, rows = header["stage_index"], header["rows"]
        sim.links_at_t0 = header.get("links_at_t0")
    if out is not None:                   # a fresh staging directory (ResultDir)
        write_meta(out / "meta.json", sim.meta("running", 0.0))
    durations = [cutting_duration(sim) if st.get("duration") == "auto" else st.get("duration", 0.0)
                 for st in stages]
    total_steps = sum(int(round(d / sim.dt)) for d in durations if d)
    if sim.progress:
        print(f"[native] {scene.name}: loading the step loop for {'+'.join(scene.laws)} "
              "(compiled once per physics and cached)", file=sys.stderr, flush=True)
    sim.compile()                          # before the clock: progress and ETA count stepping only
    if sim.progress and sim.compile_seconds > 2.0:
        print(f"[native] {scene.name}: compiled in {sim.compile_seconds:.1f} s", file=sys.stderr, flush=True)
    rec = Recorder(sim, out, columns, rows, total_steps)
    clock = {"seconds": 0.0}               # inside the step loop, without the rows and the output
    stage_info = []
    try:
        if resume is None:
            links_at_t0(sim)
        for k in range(first_stage, len(stages)):
            st = stages[k]
            last = k == len(stages) - 1
            kind = st["kind"]
            if kind == "cutting" and save_state is not None:
                write_state(sim, save_state, k, rec.rows)
                if stop_at_cut:
                    break
            info = {"kind": kind, "t_start": sim.steps_done * sim.dt}
            if kind == "form_links":
                form_links_stage(sim, st, info)
                stage_info.append(info)
                if last:
                    sim.finish_row()
                    rec.record(st, True, sim.steps_done * sim.dt)
                continue
            if kind == "consolidation":
                sim.settings[kernel.S_FORM] = 0.0      # the block settles before links form
            cut_start = start_cut(sim, rec, info) if kind == "cutting" else None
            if kind == "cutting" and cut_start is None:
                break
            if not step_stage(sim, rec, st, clock):
                break
            if kind == "cutting":
                set_blade_speed(sim, 0.0)
                info.update(crack_count(cut_start["links"], link_keys(sim),
                                        sim.acc[kernel.NBROKEN] - cut_start["breaks"]))
            info["t_end"] = sim.steps_done * sim.dt
            info["packing"] = packing_state(sim, block_height(sim))
            stage_info.append(info)
            if last:
                last_row(sim, rec, st, bool(st.get("snapshot_every")))
    finally:
        rec.close()
    return _finish(sim, out, rec, stage_info, columns, time.perf_counter() - rec.t_start, clock["seconds"])


def _finish(sim, out, rec, stage_info, columns, wall, step_seconds):
    """meta.json, final.csv and links.csv; the run's result (UnstableRun when it failed)."""
    scene = sim.scene
    residual = energy_residual(*(rec.column(c) for c in ("kinetic_energy", "elastic_energy", "potential_energy",
                                                         "dissipated_energy", "external_work")))
    text, budget = (energy_warning(residual, sim.bounds, sim.dt, rec.touched) if rec.status == "ok"
                    else (None, None))
    if text:
        warn_during_run(sim, text)
    meta = sim.meta(rec.status, wall, rec.message)
    meta["energy_residual"] = residual
    if budget:
        meta["energy_budget"] = budget
    meta["step_seconds"] = step_seconds
    meta["stages"] = stage_info
    meta["columns"] = list(columns)
    depth = out_of_plane_depth(scene.mass_model, scene.thickness, scene.r[~scene.fixed]) if up_axis(sim) == 1 else None
    meta["units"] = units_block(columns + sim.final_columns, depth)
    cut = [st for st in stage_info if st["kind"] == "cutting" and "packing_before" in st]
    meta["packing"] = dict(cut[0].pop("packing_before") if cut else packing_state(sim, block_height(sim)),
                           at="before the cut" if cut else "end")
    meta["max_pair_overlap_ratio"] = rec.overlap_peak
    meta["links_at_t0"] = sim.links_at_t0     # the roots' links made at t = 0
    meta.update(block=scene.block, roots=scene.roots, blade=scene.blade, mass_thickness=scene.thickness,
                soil_density=float(scene.materials[scene.block["material"]].get("density", 0.0))
                if scene.block else None)
    if out is not None:
        write_final(out / "final.csv", sim.final_rows(), sim.final_columns)
        write_links(sim, out / "links.csv")
        write_meta(out / "meta.json", meta)
    ts = {c: np.array(rec.column(c)) for c in columns}
    result = RunResult(rec.status, ts, meta, rec.message)
    if rec.status != "ok":
        raise UnstableRun(f"{scene.source}: {rec.message}")
    return result
