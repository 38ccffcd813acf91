"""Public API: build the state of a scene, check its time step, run it, write results.

    from native_model import load_scene, Simulation
    sim = Simulation(load_scene("scenes/verification/two_disks.yaml"))
    result = sim.run(out_dir="results/two_disks")      # or out_dir=None
    result.timeseries["kinetic_energy"]

Validation, units and allocation live here in plain Python; the kernels in
``kernel/`` never see the scene.
"""
import math
import operator
import time

import numba
from numba._dispatcher import compute_fingerprint
import numpy as np

from . import __version__, kernel
from .errors import SceneError
from .materials import pair_tables
from .params import CD, ETA_T, FT_MAX, KT
from .output import FINAL_COLUMNS
from .run.limits import check_budget
from .snapshots import write_snapshot
from .run.stages import run_stages
from .stability import WARN_FRACTION, auto_dt, contact_bounds, lattice_bounds, limiting
from .state import (BONDED, Particles, Walls, empty_broken, empty_pairs, empty_wall_pairs,
                    grow, thread_work)


def _threading_layer():
    try:
        return numba.threading_layer()
    except ValueError:
        return None


def link_extension(P, r_min, formed_at=0.0):
    """How far a link can stretch, as a fraction of r_i + r_j: c_d, or less when a plain-spring
    link (eta_t = inf) is cut at ft_max first: its force is k_t (sep - sep_0), sep_0 the gap it was
    formed at (at most ``formed_at`` (r_i + r_j), form_links' tolerance), so sep <= sep_0 +
    ft_max / k_t.  The pair list reaches (1 + this)(r_i + r_j) + skin: a bonded cross-check scene
    with c_d = 1 and a strength would otherwise carry three times the pairs."""
    kt, cd, eta, fmax = P[:, :, KT], P[:, :, CD], P[:, :, ETA_T], P[:, :, FT_MAX]
    linked = kt > 0.0
    if not linked.any():
        return 0.0
    ext = cd.copy()
    spring = linked & np.isinf(eta) & np.isfinite(fmax)
    ext[spring] = np.minimum(cd[spring], formed_at + fmax[spring] / (kt[spring] * 2.0 * r_min))
    return float(ext[linked].max())


def link_reach(scene, P, use_tension):
    """How far the pair list reaches, as a fraction of r_i + r_j: 1, or 1 + link_extension with the
    scene's form_links tolerance (2D and 3D)."""
    tol = max([st["tolerance"] for st in scene.stages if st["kind"] == "form_links"], default=0.0)
    return 1.0 + (link_extension(P, float(scene.r.min()), tol) if use_tension else 0.0)


def checked_masses(scene):
    """(mass, inertia) of a scene's elements; a free element whose radius gives no positive finite
    mass is one line naming it."""
    mass, inertia = scene.masses()
    bad = ~scene.fixed & ~((mass > 0) & np.isfinite(mass) & (inertia > 0) & np.isfinite(inertia))
    if bad.any():
        k = int(np.argmax(bad))
        raise SceneError(scene.source, f"particles[{k}]", f"radius {scene.r[k]:.3g} m gives the mass "
                         f"{mass[k]:.3g} kg ({scene.mass_model} model), not a positive finite number",
                         "give a radius in metres (elements of 1e-9 to 1e3 m make sense)")
    return mass, inertia


def time_step(scene, bounds, allow_unstable_dt):
    """(dt, dt_bound, dt_auto, warnings): the scene's step (auto: a fraction of the bounds), checked
    against the smallest of the contact and lattice bounds (a dt past it is refused in one line
    unless allow_unstable_dt)."""
    lim = limiting(bounds) if bounds else None
    dt_bound = lim.dt_bound if lim else math.inf
    dt_auto = scene.dt == "auto"
    if dt_auto:
        if not math.isfinite(dt_bound):
            raise SceneError(scene.source, "time.dt", "auto needs at least one contact type with a bound",
                             "give dt in s")
        dt = auto_dt(bounds)
    else:
        dt = float(scene.dt)
        if dt > dt_bound and not allow_unstable_dt:
            raise SceneError(
                scene.source, "time.dt",
                f"{dt:.3g} s exceeds the stable limit {dt_bound:.3g} s of the {lim.describe()}",
                f"set time.dt <= {dt_bound:.3g} (dt: auto picks {auto_dt(bounds):.3g})"
                + (" or use the disk mass model" if scene.mass_model == "sphere" and getattr(scene, "dimensions", 2) == 2
                   else ""))
    warnings = []
    if lim is not None and WARN_FRACTION * dt_bound < dt <= dt_bound:
        warnings.append(
            f"time.dt = {dt:.3g} s is above {WARN_FRACTION:g} of the one-contact bound "
            f"{dt_bound:.3g} s; an element held by several contacts may still go unstable")
    return dt, dt_bound, dt_auto, warnings


def grow_for(sim, status):
    """Grow the contact list an overflow status names (the pair or wall lists, or the broken set)
    to twice what the kernel needed (sim.ctrl[C_NEEDED]); shared by the 2D and 3D engines."""
    need = int(sim.ctrl[kernel.C_NEEDED])
    if status == kernel.PAIR_OVERFLOW:
        sim.pairs, sim.scratch = grow(sim.pairs, 2 * need), grow(sim.scratch, 2 * need)
    elif status == kernel.WALL_OVERFLOW:
        sim.wpairs, sim.wscratch = grow(sim.wpairs, 2 * need), grow(sim.wscratch, 2 * need)
    elif status == kernel.BROKEN_OVERFLOW:
        sim.broken = grow(sim.broken, 2 * len(sim.broken.keys))
    else:
        raise AssertionError(status)


def advance_growing(sim, call, nsteps, measure, drift_last):
    """Advance nsteps through ``call(left, measure, drift_last) -> (done, status)`` (a step loop),
    growing a contact list and calling again after an overflow; the first step alone measures.
    Returns False on a non-finite state (2D and 3D engines alike)."""
    left = nsteps
    while left > 0:
        try:
            done, status = call(left, measure, drift_last)
        except ZeroDivisionError:        # two elements driven onto one point: the state blew up
            return False
        if done > 0:
            measure = False
        left -= done
        if status == kernel.NONFINITE:
            return False
        if status != kernel.OK:
            grow_for(sim, status)
    return True


def rebuild_growing(sim, rebuild):
    """Rebuild the neighbour lists now (``rebuild() -> status``), growing a list as often as needed;
    non-finite positions are one line."""
    while True:
        status = rebuild()
        if status == kernel.OK:
            return
        if status == kernel.NONFINITE:
            raise SceneError(sim.scene.source, "particles", "positions are not finite", "")
        grow_for(sim, status)


def pair_overlap_problem(sim, dist):
    """The one-line error of a start whose element pairs sit on one point or overlap past the
    tolerance (dist: the pairs' centre distances), or None."""
    p, s = sim.particles, sim.scene
    n = sim.pairs.n[0]
    i, j = sim.pairs.i[:n], sim.pairs.j[:n]
    if n and dist.min() <= 1e-12 * float(p.radius.min()):
        k = int(np.argmin(dist))
        return SceneError(s.source, f"particles[{i[k]}] and particles[{j[k]}]",
                          "sit at the same point (no contact normal)", "move one of them")
    ov = (p.radius[i] + p.radius[j] - dist) / np.minimum(p.radius[i], p.radius[j])
    tol = s.initial_overlap_tolerance
    if n and ov.max() > tol:
        k = int(np.argmax(ov))
        return SceneError(s.source, f"particles[{i[k]}] and particles[{j[k]}]",
                          f"overlap by {ov[k]:.3g} of the smaller radius at the start (tolerance {tol:g})",
                          "move them apart, or raise checks.initial_overlap_tolerance")
    return None


_ENTRIES = {}     # (step loop, the arguments' classes, Numba's fingerprint of their types) -> entry point


def entry_point(step_loop, args):
    """The compiled step loop's own entry point for these arguments' types, past Numba's dispatch
    (compiled, or loaded from the disk cache, the first time).  Numba's dispatcher and
    ``numba.typeof`` type the state's tuples of arrays in Python on every call (0.9 ms in 2D, the
    dispatcher some 20 us a call, 45 us in 3D, measured: most of a verification run's stepping
    time); Numba's own C fingerprint of the same types (dtype, dimensions, layout, writability of
    every array, what its dispatcher keys tuples by) takes some 60 us.  The fingerprint does not
    tell a named tuple from a plain one, so the key holds the arguments' classes too."""
    key = (step_loop, tuple(map(type, args)), compute_fingerprint(args))
    ep = _ENTRIES.get(key)
    if ep is None:
        sig = tuple(numba.typeof(a) for a in args)
        if sig not in step_loop.overloads:
            step_loop.compile(sig)
        ep = _ENTRIES[key] = step_loop.overloads[sig].entry_point
    return ep


def compiled_entry(held, step_loop, args, nbuffers=15):
    """(step loop, buffers, entry point) for a call with ``args``: ``held`` (the last call's triple)
    while the loop (the settings choose it) and the first ``nbuffers`` arguments are the same
    objects, else :func:`entry_point` again (a replaced buffer: growth, a saved state), so the
    types the loop was compiled for are always the arguments' own.  Both engines' step calls go
    through it."""
    buffers = args[:nbuffers]
    if held is None or held[0] is not step_loop or not all(map(operator.is_, held[1], buffers)):
        held = (step_loop, buffers, entry_point(step_loop, args))
    return held


class Simulation:
    """One scene's state and its run.

    allow_unstable_dt: run even when dt exceeds a contact's stable bound (for
    stability studies; the run-time guard still stops a blow-up).
    """

    final_columns = FINAL_COLUMNS
    extra_columns = ()                  # timeseries.csv's columns past the stage and the blade's (3D: walls)

    def __init__(self, scene, allow_unstable_dt=False, progress=False, threads=1):
        self.scene = scene
        self.progress = progress
        self.threads = max(1, int(threads))
        mass, inertia = checked_masses(scene)
        self.P, self.PW = pair_tables(scene.materials, scene.material_names, scene.pair_overrides)
        self.bounds = contact_bounds(scene, self.P, self.PW, mass, inertia)
        # a block is a packed assembly: its elements are held by up to six contacts (stability.py)
        if scene.block is not None:
            self.bounds += lattice_bounds(scene, self.P, mass, inertia)
        self.dt, self.dt_bound, self.dt_auto, self.warnings = time_step(scene, self.bounds, allow_unstable_dt)

        n = scene.n_particles
        free = ~scene.fixed
        inv_m = np.where(free, 1.0 / np.where(mass > 0, mass, 1.0), 0.0)
        inv_i = np.where(free, 1.0 / np.where(inertia > 0, inertia, 1.0), 0.0)
        pos = np.ascontiguousarray(np.column_stack([scene.x, scene.y]), dtype=np.float64)
        self.particles = Particles(
            pos=pos, vel=np.ascontiguousarray(np.column_stack([scene.vx, scene.vy])),
            omega=scene.omega.astype(np.float64).copy(), theta=np.zeros(n),
            radius=scene.r.astype(np.float64).copy(), mass=mass, inertia=inertia,
            inv_mass=inv_m, inv_inertia=inv_i, material=scene.material.astype(np.uint32),
            fixed=scene.fixed.astype(np.uint8), force=np.zeros((n, 2)), torque=np.zeros(n),
            pos_ref=pos.copy(), fcontact=np.zeros(n))
        nw = len(scene.wall_a)
        self.walls = Walls(a=scene.wall_a.copy(), b=scene.wall_b.copy(), vel=scene.wall_vel.copy(),
                           material=scene.wall_material.astype(np.uint32),
                           force=np.zeros((nw, 2)), a_ref=scene.wall_a.copy(),
                           active=np.ones(nw, np.uint8), group=np.zeros(nw, np.int32),
                           fmeas=np.zeros((nw, 2)), impulse=np.zeros((nw, 2)),
                           body=np.array([sorted(set(scene.wall_body)).index(b) for b in scene.wall_body],
                                         np.uint32).reshape(nw))
        for w, tag in enumerate(scene.wall_tag):
            if tag == "blade":                 # placed and switched on by the cutting stage
                self.walls.active[w] = 0
                self.walls.group[w] = 1
        self.use_tension = "maxwell_tension" in scene.laws
        self.use_rolling = "rolling_resistance" in scene.laws
        self.reach = link_reach(scene, self.P, self.use_tension)
        # r_min / 2: on the cuts half the rebuilds of r_min / 4 for 4 % more pairs (a dense packing has no
        # neighbours between the first shell and the skin), measured faster on 1 and 2 threads (docs/speed.md)
        self.skin = scene.skin if scene.skin is not None else 0.5 * float(scene.r.min())
        cap = 8 * n + 16
        self.pairs, self.scratch = empty_pairs(cap), empty_pairs(cap)
        wcap = 2 * n + 16 if len(scene.wall_a) else 16
        self.wpairs, self.wscratch = empty_wall_pairs(wcap), empty_wall_pairs(wcap)
        self.broken = empty_broken(64)
        self.settings = np.zeros(kernel.NSETTINGS)
        self.settings[[kernel.S_DT, kernel.S_GX, kernel.S_GY, kernel.S_SKIN, kernel.S_REACH]] = (
            self.dt, scene.gravity[0], scene.gravity[1], self.skin, self.reach)
        self.settings[kernel.S_TENSION] = 1.0 if self.use_tension else 0.0
        self.settings[kernel.S_RELINK] = 1.0 if scene.relink else 0.0
        self.settings[kernel.S_ROLLING] = 1.0 if self.use_rolling else 0.0
        self.settings[kernel.S_FORM] = self.settings[kernel.S_TENSION] if scene.form_on_contact else 0.0
        self.settings[kernel.S_DAMP] = scene.local_damping
        self.settings[kernel.S_CAP_DASHPOT] = 1.0 if scene.slider_limits == "spring_and_dashpot" else 0.0
        self.settings[kernel.S_CONTACT_ARM] = 1.0 if scene.arm == "contact_point" else 0.0
        self.energy_start = None        # the energy budget's reference at the first row (run/record.py)
        self.links_at_t0 = None         # links made at t = 0 (straight and grown roots), set by the run
        self.consolidation = None       # where a --shared-state run's consolidation came from (meta.json)
        self.ctrl = np.zeros(4, np.int64)
        self.ctrl[kernel.C_REBUILD] = 1
        self.acc = np.zeros(4)
        self.meas = np.zeros(kernel.NMEAS)
        self.vsync = np.zeros((n, 3))
        self.thread_buffers = thread_work(self.threads, n, kernel.NMEAS)
        self.steps_done = 0
        self.compile_seconds = None
        self._entry_for = None              # (step loop, buffers, entry point): _entry_point
        check_budget(self)
        self._rebuild_now()
        self._check_initial_overlaps()

    # ------------------------------------------------------------ kernels
    def _loop_args(self, nsteps, measure, drift_last):
        return (self.particles, self.walls, self.pairs, self.scratch, self.wpairs, self.wscratch, self.broken,
                self.P, self.PW, self.settings, self.ctrl, self.acc, self.meas, self.vsync, self.thread_buffers,
                nsteps, measure, drift_last)

    def compile(self):
        """Compile the step loop this scene's physics uses, or load it from the disk cache,
        without stepping (a run calls this before its clock starts).  Returns the seconds."""
        if self.compile_seconds is None:
            t0 = time.perf_counter()
            self._entry_point(self._loop_args(1, True, True))     # held for the first call: its buffers are these
            self.compile_seconds = time.perf_counter() - t0
        return self.compile_seconds

    def _call(self, nsteps, measure, drift_last):
        self.compile()
        if self.threads > 1:
            numba.set_num_threads(min(self.threads, numba.config.NUMBA_NUM_THREADS))
        args = self._loop_args(nsteps, measure, drift_last)
        return self._entry_point(args)(*args)

    def _entry_point(self, args):
        self._entry_for = compiled_entry(self._entry_for, kernel.advance_for(self.settings), args)
        return self._entry_for[2]

    def _advance(self, nsteps, measure=True, drift_last=True):
        """Advance nsteps, growing contact buffers as needed. Returns False on NaN/inf."""
        return advance_growing(self, self._call, nsteps, measure, drift_last)

    def _rebuild_now(self):
        rebuild_growing(self, lambda: kernel.rebuild_lists(self.particles, self.walls, self.pairs, self.scratch,
                                                           self.wpairs, self.wscratch, self.broken, self.reach,
                                                           self.skin, self.ctrl))

    def _check_initial_overlaps(self):
        p, s = self.particles, self.scene
        tol = s.initial_overlap_tolerance
        n = self.pairs.n[0]
        i, j = self.pairs.i[:n], self.pairs.j[:n]
        problem = pair_overlap_problem(self, np.hypot(*(p.pos[j] - p.pos[i]).T))
        if problem is not None:
            raise problem
        for k in range(self.wpairs.n[0]):
            e, w = self.wpairs.i[k], self.wpairs.w[k]
            a, b = self.walls.a[w], self.walls.b[w]
            t = np.clip(np.dot(p.pos[e] - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
            dist = np.hypot(*(a + t * (b - a) - p.pos[e]))
            if (p.radius[e] - dist) / p.radius[e] > tol:
                raise SceneError(s.source, f"particles[{e}] and walls[{w}]",
                                 f"overlap by {(p.radius[e] - dist) / p.radius[e]:.3g} of the radius "
                                 f"at the start (tolerance {tol:g})",
                                 "move the element off the wall, or raise checks.initial_overlap_tolerance")

    # ------------------------------------------------------------ queries
    @property
    def external_work(self):
        """The work the kinematic bodies (walls, fixed elements) did on the elements so far (J)."""
        return float(self.acc[kernel.WORK])

    def row(self):
        """The measured row of the last measuring step (SI units)."""
        m = self.meas
        return {"t": self.steps_done * self.dt, "kinetic_energy": m[kernel.KE],
                "elastic_energy": m[kernel.EL], "potential_energy": m[kernel.PE],
                "dissipated_energy": m[kernel.M_DISS], "external_work": m[kernel.M_WORK],
                "n_contacts": int(m[kernel.NCONTACT]), "n_links": int(m[kernel.NLINK]),
                "n_links_broken": int(m[kernel.M_NBROKEN]), "max_overlap_ratio": m[kernel.MAXOVERLAP]}

    def links(self):
        """Intact links: (i, j, force) arrays, force > 0 in tension."""
        n = self.pairs.n[0]
        sel = (self.pairs.flags[:n] & BONDED) != 0
        return self.pairs.i[:n][sel].copy(), self.pairs.j[:n][sel].copy(), self.pairs.ft[:n][sel].copy()

    def final_rows(self):
        p, s = self.particles, self.scene
        v = self.vsync
        return [{"id": k, "material": s.material_names[p.material[k]], "x": p.pos[k, 0],
                 "y": p.pos[k, 1], "r": p.radius[k], "vx": v[k, 0], "vy": v[k, 1],
                 "omega": v[k, 2], "theta": p.theta[k], "fixed": int(p.fixed[k])}
                for k in range(len(p.radius))]

    def meta(self, status, wall_seconds, message=""):
        lim = limiting(self.bounds) if self.bounds else None
        return {
            "engine": "native", "engine_version": __version__, "scene": self.scene.name,
            "scene_file": self.scene.source, "dt": self.dt, "dt_auto": self.dt_auto,
            "dt_bound": self.dt_bound, "dt_limiting_contact": lim.describe() if lim else None,
            "dt_fraction_of_bound": self.dt / self.dt_bound if math.isfinite(self.dt_bound) else 0.0,
            "contact_bounds": [b.as_dict() for b in self.bounds],
            "steps": self.steps_done, "wall_seconds": wall_seconds,
            "compile_seconds": self.compile_seconds, "n_particles": self.scene.n_particles,
            "status": status, "message": message, "warnings": self.warnings,
            "laws": self.scene.laws, "mass_model": self.scene.mass_model,
            "slider_limits": self.scene.slider_limits, "arm": self.scene.arm, "local_damping": self.scene.local_damping,
            "threads": self.threads, "numba_version": numba.__version__,
            "threading_layer": _threading_layer() if self.threads > 1 else None,
            "neighbor_rebuilds": int(self.ctrl[kernel.C_NREBUILDS]),
            **({"consolidation": self.consolidation} if self.consolidation else {}),
        }

    # ------------------------------------------------------------ run
    def run(self, out_dir=None, save_state=None, resume=None, stop_at_cut=False):
        """Run every stage; write the result layout into out_dir if given.

        save_state: file to save the state in right before the first cutting
        stage (a speed sweep reuses it with ``resume``); with stop_at_cut the run ends
        there (the state is all it produces).  Returns a RunResult;
        raises UnstableRun (after writing what there is, with status
        "unstable") when the integration blows up.
        """
        return run_stages(self, out_dir, save_state=save_state, resume=resume, stop_at_cut=stop_at_cut)

    def step_rows(self, nsteps, on_measure=None):
        """One output interval: measure at its start, call ``on_measure()`` while the
        state is exactly at that time (positions, synchronous velocities, contact
        forces), then run the remaining steps.  Returns False on NaN/inf or when
        on_measure returns False."""
        if not self._advance(1, measure=True, drift_last=False):
            return False
        if on_measure is not None and not on_measure():
            return False
        if nsteps > 1:
            left = nsteps - 1
            while left > 0:
                n = min(left, 200_000)
                if not self._advance(n, measure=False, drift_last=True):
                    return False
                left -= n
        return True

    def advance(self, nsteps):
        """Advance nsteps without a measured row (drivers outside the engine: the soil lab's
        servo platens change wall and element velocities between calls).  Returns False on
        NaN/inf."""
        self.flush_drift()
        ok = self._advance(int(nsteps), measure=False, drift_last=True)
        self.steps_done += int(nsteps)
        return ok

    def flush_drift(self):
        """Apply a pending drift (the last call stopped between kick and drift) now,
        so that a change of prescribed velocities does not alter it."""
        if self.ctrl[kernel.C_PENDING_DRIFT]:
            self._call(0, False, True)

    def finish_row(self):
        """The closing row of a run: force pass and measurement, no drift."""
        return self._advance(1, measure=True, drift_last=False)

    def write_snapshot(self, folder, index, row):
        write_snapshot(self, folder, index, row)
