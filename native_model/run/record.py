"""The rows of a run: each measured row is checked (finite, overlap, energy budget), kept, written,
snapshotted, and reported in a progress line."""
import sys
import time

import numpy as np

from ..output import TIMESERIES_COLUMNS, TimeseriesWriter
from ..sanity import OVERLAP_LIMIT, contact_types, max_pair_overlap
from .blade import BladeTrack

PROGRESS_EVERY = 5.0       # s between progress lines


def warn_during_run(sim, text):
    """A warning found while running: into meta.json's warnings and on stderr at once (even --quiet)."""
    sim.warnings.append(text)
    print(f"warning: {sim.scene.source}: {text}", file=sys.stderr, flush=True)


def runaway_energy(sim, row):
    """The energy budget of a row against the run's first (``sim.energy_start``, set at the first
    row): the message of a run that gained more than half the physical energy in play from nowhere,
    or None (the 2D and 3D engines' rows alike)."""
    total = (row["kinetic_energy"] + row["elastic_energy"] + row["potential_energy"]
             + row["dissipated_energy"] - row["external_work"])
    if sim.energy_start is None:
        sim.energy_start = {"total": total, "pe": row["potential_energy"],
                            "scale": abs(row["kinetic_energy"]) + abs(row["elastic_energy"])}
    e0 = sim.energy_start
    scale = (e0["scale"] + abs(row["external_work"]) + abs(row["dissipated_energy"])
             + abs(row["potential_energy"] - e0["pe"]) + 1e-300)
    if total - e0["total"] > 0.5 * scale:
        return (f"runaway energy at t = {row['t']:.6g} s: the budget gained {total - e0['total']:.3g} J "
                f"against {scale:.3g} J of physical energy (dt = {sim.dt:.3g} s, one-contact bound "
                f"{sim.dt_bound:.3g} s)")
    return None


class Recorder:
    """What a run records.  ``record(stage, snap, t)`` takes the row the kernel just measured;
    it returns False (and sets ``status`` and ``message``) when the row shows the run has failed:
    a non-finite state or energy gained from nowhere."""

    def __init__(self, sim, out, columns, rows, total_steps):
        self.sim = sim
        self.out = out
        self.rows = rows                  # a resumed run's rows come first
        self.writer = None
        if out is not None:
            self.writer = TimeseriesWriter(out / "timeseries.csv", columns)
            for row in rows:
                self.writer.write(row)
        self.blade = BladeTrack() if sim.scene.blade is not None else None
        self.snapshots = 0
        self.overlap_peak = 0.0
        self.overlap_warned = False
        self.touched = set()              # the contact types the rows found touching
        self.status, self.message = "ok", ""
        self.total_steps = total_steps
        self.t_start = time.perf_counter()
        self.last_print = self.t_start
        self.steps_at_start = sim.steps_done

    def close(self):
        if self.writer:
            self.writer.close()

    def fail(self, message):
        self.status, self.message = "unstable", message
        return False

    def record(self, stage, snap, t):
        sim = self.sim
        row = sim.row()
        row["t"] = t
        row["stage"] = stage["kind"]
        if self.blade is not None:
            self.blade.fill(sim, row)
        if not all(np.isfinite(row[c]) for c in TIMESERIES_COLUMNS if c != "t"):
            return self.fail(f"non-finite state near t = {row['t']:.6g} s (dt = {sim.dt:.3g} s, "
                             f"bound {sim.dt_bound:.3g} s): the integration blew up")
        self._check_overlap(row)
        self.touched.update(contact_types(sim))
        gained = runaway_energy(sim, row)
        self.rows.append(row)
        if self.writer:
            self.writer.write(row)
        if snap and self.out is not None:
            sim.write_snapshot(self.out / "snapshots", self.snapshots, row)
            self.snapshots += 1
        if gained:
            return self.fail(gained)
        self._progress(stage, row)
        return True

    def _check_overlap(self, row):
        ov = max_pair_overlap(self.sim)
        self.overlap_peak = max(self.overlap_peak, ov)
        if ov > OVERLAP_LIMIT and not self.overlap_warned:
            self.overlap_warned = True
            warn_during_run(self.sim, f"elements overlap by {ov:.2f} of their radius at t = {row['t']:.4g} s "
                            f"({row['stage']}), past {OVERLAP_LIMIT:g}: the packing is denser and its contacts "
                            "stiffer than grains of that size would be, so forces and densities are the model's "
                            "own; stiffer springs (kn, ks, kt scaled together, dt shorter by their square root) "
                            "or a lighter element lower it (Table 3's soft springs press the paper's scenes "
                            "0.3-1.8 r: docs/findings.md)")

    def _progress(self, stage, row):
        sim = self.sim
        now = time.perf_counter()
        done = sim.steps_done - self.steps_at_start
        if sim.progress and now - self.last_print > PROGRESS_EVERY and done > 0:
            self.last_print = now
            n = sim.scene.n_particles
            rate = done * n / max(now - self.t_start, 1e-9)
            eta = max(self.total_steps - sim.steps_done, 0) * n / max(rate, 1e-9)
            print(f"[native] {sim.scene.name}: {stage['kind']} t = {row['t']:.4g} s "
                  f"({100 * sim.steps_done / max(self.total_steps, 1):.0f} %), {rate:.3g} element-steps/s, "
                  f"ETA {eta:.0f} s", file=sys.stderr, flush=True)

    def column(self, name):
        return [r[name] for r in self.rows]
