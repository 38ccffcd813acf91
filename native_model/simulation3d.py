"""Public API of the 3D engine: the state of a ``dimensions: 3`` scene, its time step, its run.

    from native_model import load_scene, Simulation3D
    sim = Simulation3D(load_scene("scenes/verification3d/rest_on_plane.yaml"))
    result = sim.run(out_dir="results/rest")

As ``simulation.py`` for 2D: validation, units and allocation here, the kernels (``kernel3d/``)
never see the scene.  The result layout is 2D's with a third axis: timeseries.csv (the energies,
contacts and links, and each wall body's force f{x,y,z} as ``wall<k>_fx`` ...), final.csv (x, y,
z, vx, vy, vz, wx, wy, wz), meta.json.
"""
import math
import time

import numba
import numpy as np

from . import __version__, kernel3d as K
from .errors import SceneError
from .materials import pair_tables
from .output import FINAL_COLUMNS_3D
from .run.limits import check_budget
from .simulation import (Simulation, advance_growing, checked_masses, compiled_entry, link_reach,
                         pair_overlap_problem, rebuild_growing, time_step)
from .stability import contact_bounds, lattice_bounds, limiting
from .simulation import _threading_layer
from .snapshots import write_snapshot3
from .state import BONDED, empty_broken, thread_work
from .kernel3d.state import Spheres, empty_face_pairs, empty_pairs3, faces as make_faces


class Simulation3D:
    """One 3D scene's state and its run (the same options as :class:`Simulation`).  A scene with
    stages runs through 2D's stage runner (``run/stages.py``: consolidation, form_links, settle,
    cutting), which reads the state through the names both engines share (particles, pairs,
    wpairs, walls: the faces, settings, ctrl, acc, step_rows, finish_row, flush_drift)."""

    final_columns = FINAL_COLUMNS_3D

    def __init__(self, scene, allow_unstable_dt=False, progress=False, threads=1):
        self.scene = scene
        self.progress = progress
        self.threads = max(1, int(threads))
        mass, inertia = checked_masses(scene)
        self.P, self.PW = pair_tables(scene.materials, scene.material_names, scene.pair_overrides)
        self.bounds = contact_bounds(scene, self.P, self.PW, mass, inertia)
        if scene.block is not None:         # a packed FCC block: its spheres are held by up to 12 contacts
            self.bounds += lattice_bounds(scene, self.P, mass, inertia)
        self.dt, self.dt_bound, self.dt_auto, self.warnings = time_step(scene, self.bounds, allow_unstable_dt)
        n = scene.n_particles
        free = ~scene.fixed
        pos = np.ascontiguousarray(np.column_stack([scene.x, scene.y, scene.z]), dtype=np.float64)
        self.particles = Spheres(
            pos=pos, vel=np.ascontiguousarray(scene.vel, dtype=np.float64).copy(),
            omega=np.ascontiguousarray(scene.omega, dtype=np.float64).copy(),
            radius=scene.r.astype(np.float64).copy(), mass=mass, inertia=inertia,
            inv_mass=np.where(free, 1.0 / np.where(mass > 0, mass, 1.0), 0.0),
            inv_inertia=np.where(free, 1.0 / np.where(inertia > 0, inertia, 1.0), 0.0),
            material=scene.material.astype(np.uint32), fixed=scene.fixed.astype(np.uint8),
            force=np.zeros((n, 3)), torque=np.zeros((n, 3)), pos_ref=pos.copy(), fcontact=np.zeros(n))
        self.faces = make_faces(scene.face_kind, scene.face_a, scene.face_b, scene.face_c, scene.face_normal,
                                scene.face_vel, scene.wall_material, scene.face_body)
        self.use_tension = "maxwell_tension" in scene.laws
        self.use_rolling = "rolling_resistance" in scene.laws
        for w, tag in enumerate(scene.wall_tag):
            if tag == "blade":                 # placed and switched on by the cutting stage
                self.faces.active[w] = 0
        self.reach = link_reach(scene, self.P, self.use_tension)
        self.skin = scene.skin if scene.skin is not None else 0.5 * float(scene.r.min())
        cap = 16 * n + 16
        self.pairs, self.scratch = empty_pairs3(cap), empty_pairs3(cap)
        wcap = 2 * n + 16 if len(scene.face_kind) else 16
        self.wpairs, self.wscratch = empty_face_pairs(wcap), empty_face_pairs(wcap)
        self.broken = empty_broken(64)
        s = np.zeros(K.NSETTINGS3)
        s[[K.S_DT, K.S_GX, K.S_GY, K.S_GZ, K.S_SKIN, K.S_REACH]] = (
            self.dt, scene.gravity[0], scene.gravity[1], scene.gravity[2], self.skin, self.reach)
        s[K.S_TENSION] = 1.0 if self.use_tension else 0.0
        s[K.S_RELINK] = 1.0 if scene.relink else 0.0
        s[K.S_ROLLING] = 1.0 if self.use_rolling else 0.0
        s[K.S_FORM] = s[K.S_TENSION] if scene.form_on_contact else 0.0
        s[K.S_DAMP] = scene.local_damping
        s[K.S_CAP_DASHPOT] = 1.0 if scene.slider_limits == "spring_and_dashpot" else 0.0
        s[K.S_CONTACT_ARM] = 1.0 if scene.arm == "contact_point" else 0.0
        self.settings = s
        self.ctrl = np.zeros(4, np.int64)
        self.ctrl[K.C_REBUILD] = 1
        self.acc = np.zeros(4)
        self.meas = np.zeros(K.NMEAS)
        self.vsync = np.zeros((n, 6))
        self.thread_buffers = thread_work(self.threads, n, K.NMEAS, dim=3)
        self.steps_done = 0
        self.compile_seconds = None
        self._entry_for = None              # (step loop, buffers, entry point): simulation.compiled_entry
        self.energy_start = None
        self.links_at_t0 = None             # links made at t = 0 (none in 3D yet), set by a staged run
        self.consolidation = None
        check_budget(self)
        self._rebuild_now()
        self._check_initial_overlaps()

    # ------------------------------------------------------------ kernels
    def _loop_args(self, nsteps, measure, drift_last):
        return (self.particles, self.faces, self.pairs, self.scratch, self.wpairs, self.wscratch, self.broken,
                self.P, self.PW, self.settings, self.ctrl, self.acc, self.meas, self.vsync, self.thread_buffers,
                nsteps, measure, drift_last)

    def compile(self):
        if self.compile_seconds is None:
            t0 = time.perf_counter()
            self._entry_for = compiled_entry(self._entry_for, K.advance3_for(self.settings),
                                             self._loop_args(1, True, True))
            self.compile_seconds = time.perf_counter() - t0
        return self.compile_seconds

    def _advance(self, nsteps, measure=True, drift_last=True):
        """Advance nsteps, growing the contact lists as needed; False on a non-finite state."""
        self.compile()
        if self.threads > 1:
            numba.set_num_threads(min(self.threads, numba.config.NUMBA_NUM_THREADS))
        loop = K.advance3_for(self.settings)

        def call(left, measure, drift_last):
            args = self._loop_args(left, measure, drift_last)
            self._entry_for = compiled_entry(self._entry_for, loop, args)
            return self._entry_for[2](*args)
        return advance_growing(self, call, nsteps, measure, drift_last)

    def _rebuild_now(self):
        rebuild_growing(self, lambda: K.rebuild_lists3(self.particles, self.faces, self.pairs, self.scratch,
                                                       self.wpairs, self.wscratch, self.broken, self.reach,
                                                       self.skin, self.ctrl))

    def _check_initial_overlaps(self):
        p, s = self.particles, self.scene
        tol = s.initial_overlap_tolerance
        n = self.pairs.n[0]
        i, j = self.pairs.i[:n], self.pairs.j[:n]
        problem = pair_overlap_problem(self, np.linalg.norm(p.pos[j] - p.pos[i], axis=1))
        if problem is not None:
            raise problem
        from .kernel3d.geometry import face_gap
        for k in range(self.wpairs.n[0]):
            e, w = int(self.wpairs.i[k]), int(self.wpairs.w[k])
            gap = face_gap(self.faces, w, *p.pos[e])[0]
            if (p.radius[e] - gap) / p.radius[e] > tol:
                raise SceneError(s.source, f"particles[{e}] and {s.wall_names[s.face_body[w]]}",
                                 f"overlap by {(p.radius[e] - gap) / p.radius[e]:.3g} of the radius at the "
                                 f"start (tolerance {tol:g})",
                                 "move the element off the wall, or raise checks.initial_overlap_tolerance")

    # ------------------------------------------------------------ queries
    @property
    def walls(self):
        """The wall faces (the stage runner's name for 2D's segments)."""
        return self.faces

    @property
    def external_work(self):
        return float(self.acc[K.WORK])

    step_rows = Simulation.step_rows          # one output interval (measure at its start), as 2D
    finish_row = Simulation.finish_row

    def flush_drift(self):
        """Apply a pending drift now (before the stage runner changes a face's velocity)."""
        if self.ctrl[K.C_PENDING_DRIFT]:
            K.advance3_for(self.settings)(*self._loop_args(0, False, True))

    def write_snapshot(self, folder, index, row):
        write_snapshot3(self, folder, index, row)

    def advance(self, nsteps):
        """Advance nsteps without a measured row; False on a non-finite state."""
        self.flush_drift()
        ok = self._advance(int(nsteps), measure=False, drift_last=True)
        self.steps_done += int(nsteps)
        return ok

    def measure(self):
        """Measure a row at the present time (a force pass and a kick, the drift left pending)."""
        self.flush_drift()
        return self._advance(1, measure=True, drift_last=False)

    def wall_forces(self):
        """The force of the elements on each wall entry (its faces summed) at the last measured
        step, (B, 3) N."""
        nb = len(self.scene.wall_names)
        out = np.zeros((nb, 3))
        np.add.at(out, self.scene.face_body, self.faces.fmeas)
        return out

    def row(self):
        m = self.meas
        out = {"t": self.steps_done * self.dt, "kinetic_energy": m[K.KE], "elastic_energy": m[K.EL],
               "potential_energy": m[K.PE], "dissipated_energy": m[K.M_DISS], "external_work": m[K.M_WORK],
               "n_contacts": int(m[K.NCONTACT]), "n_links": int(m[K.NLINK]),
               "n_links_broken": int(m[K.M_NBROKEN]), "max_overlap_ratio": m[K.MAXOVERLAP]}
        for b, f in enumerate(self.wall_forces()):
            out[f"wall{b}_fx"], out[f"wall{b}_fy"], out[f"wall{b}_fz"] = f
        return out

    @property
    def extra_columns(self):
        """Each wall entry's force f{x,y,z} (the elements' on it at the row's step) after 2D's columns."""
        return tuple(f"wall{b}_f{c}" for b in range(len(self.scene.wall_names)) for c in "xyz")

    def links(self):
        n = self.pairs.n[0]
        sel = (self.pairs.flags[:n] & BONDED) != 0
        return self.pairs.i[:n][sel].copy(), self.pairs.j[:n][sel].copy(), self.pairs.ft[:n][sel].copy()

    def final_rows(self):
        p, s, v = self.particles, self.scene, self.vsync
        return [{"id": k, "material": s.material_names[p.material[k]], "x": p.pos[k, 0], "y": p.pos[k, 1],
                 "z": p.pos[k, 2], "r": p.radius[k], "vx": v[k, 0], "vy": v[k, 1], "vz": v[k, 2],
                 "wx": v[k, 3], "wy": v[k, 4], "wz": v[k, 5], "fixed": int(p.fixed[k])}
                for k in range(len(p.radius))]

    def meta(self, status, wall_seconds, message=""):
        lim = limiting(self.bounds) if self.bounds else None
        return {
            "engine": "native", "engine_version": __version__, "dimensions": 3, "scene": self.scene.name,
            "scene_file": self.scene.source, "dt": self.dt, "dt_auto": self.dt_auto, "dt_bound": self.dt_bound,
            "dt_limiting_contact": lim.describe() if lim else None,
            "dt_fraction_of_bound": self.dt / self.dt_bound if math.isfinite(self.dt_bound) else 0.0,
            "contact_bounds": [b.as_dict() for b in self.bounds], "steps": self.steps_done,
            "wall_seconds": wall_seconds,
            "compile_seconds": self.compile_seconds, "n_particles": self.scene.n_particles, "status": status,
            "message": message, "warnings": self.warnings, "laws": self.scene.laws, "mass_model": "sphere",
            "slider_limits": self.scene.slider_limits, "arm": self.scene.arm,
            "local_damping": self.scene.local_damping, "threads": self.threads, "numba_version": numba.__version__,
            "threading_layer": _threading_layer() if self.threads > 1 else None,
            "neighbor_rebuilds": int(self.ctrl[K.C_NREBUILDS]), "walls": self.scene.wall_names,
        }

    # ------------------------------------------------------------ run
    def run(self, out_dir=None, save_state=None, resume=None, stop_at_cut=False):
        """Run the scene's stages (a scene without stages: one stage of time.duration with a row every
        output.every) through the stage runner both engines share (``run/stages.py``); write the
        result layout into out_dir if given.  Returns a RunResult; raises UnstableRun (after writing
        what there is, with status "unstable") when the integration blows up.  save_state, resume and
        stop_at_cut as :meth:`Simulation.run` (a staged scene's state before its cut)."""
        from .run.stages import run_stages
        return run_stages(self, out_dir, save_state=save_state, resume=resume, stop_at_cut=stop_at_cut)
