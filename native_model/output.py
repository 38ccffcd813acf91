"""The common result layout every engine writes (native, YADE, LIGGGHTS).

DIR/timeseries.csv  one row per output interval (SI units):
    t, kinetic_energy, elastic_energy, potential_energy, dissipated_energy,
    external_work, n_contacts, n_links, n_links_broken, max_overlap_ratio,
    stage; with a blade also blade_x, blade_y (front face, tip height) and
    blade_fx, blade_fy (force of the elements on the blade, the mean over the
    interval that ends at the row; 0 at the first row of the cut)
DIR/final.csv       id, material, x, y, r, vx, vy, omega, theta, fixed (a 3D run: id, material,
                    x, y, z, r, vx, vy, vz, wx, wy, wz, fixed; its timeseries.csv has no stage
                    and each wall's force wall<k>_fx, _fy, _fz: docs/three_d.md)
DIR/meta.json       engine, engine_version, scene, dt, steps, wall_seconds,
                    step_seconds (the engine's own step loop: no start-up,
                    scene building, output or rows), n_particles, status ("running" while it runs, "ok" only
                    for a finished run, else "unstable" / "error"), ...

Floats are written with 17 significant digits, so files of two runs compare
bit for bit and pandas reads them back exactly.

A run never writes into DIR directly (:class:`ResultDir`): it holds a lock
beside DIR (a second run into the same DIR is refused), writes into a fresh
sibling ``.DIR.partial-PID`` (where a long run can be followed), and only when
the run ends puts that in DIR's place.  An earlier result in DIR stays whole
until then; a directory that is not a result (no meta.json) is never touched.
"""
import fcntl
import json
import os
import shutil
import uuid
from pathlib import Path

from .errors import SceneError

TIMESERIES_COLUMNS = ("t", "kinetic_energy", "elastic_energy", "potential_energy",
                      "dissipated_energy", "external_work", "n_contacts", "n_links",
                      "n_links_broken", "max_overlap_ratio")
FINAL_COLUMNS = ("id", "material", "x", "y", "r", "vx", "vy", "omega", "theta", "fixed")
# a 3D run (dimensions: 3): x along the cut, y across, z up; the spin vector, no orientation
FINAL_COLUMNS_3D = ("id", "material", "x", "y", "z", "r", "vx", "vy", "vz", "wx", "wy", "wz", "fixed")


def fmt(v):
    if isinstance(v, str):
        return v
    if isinstance(v, (int,)) and not isinstance(v, bool):
        return str(v)
    return "%.17g" % v


class TimeseriesWriter:
    """Writes rows as they come (a long run can be followed with tail -f)."""

    def __init__(self, path, columns=TIMESERIES_COLUMNS):
        self.columns = tuple(columns)
        self.fh = open(path, "w", newline="")
        self.fh.write(",".join(self.columns) + "\n")

    def write(self, row):
        self.fh.write(",".join(fmt(row[c]) for c in self.columns) + "\n")
        self.fh.flush()

    def close(self):
        self.fh.close()


def write_final(path, rows, columns=FINAL_COLUMNS):
    """final.csv: one row per element (2D's columns, or FINAL_COLUMNS_3D)."""
    with open(path, "w", newline="") as fh:
        fh.write(",".join(columns) + "\n")
        for row in rows:
            fh.write(",".join(row[c] if isinstance(row[c], str) else fmt(row[c])
                              for c in columns) + "\n")


def write_meta(path, meta):
    """Atomic write: a reader never sees a half-written meta.json (the temporary name is
    unique, so two writers never share it)."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")
    try:
        tmp.write_text(json.dumps(meta, indent=2, sort_keys=True, default=_json_default) + "\n")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


# what a native run writes into its directory
RESULT_NAMES = frozenset({"timeseries.csv", "final.csv", "meta.json", "links.csv", "snapshots"})


def is_result_dir(path):
    """A directory this project's engines wrote: it holds a meta.json naming an engine, or nothing but
    the names of the result layout (what is left when snakemake removes the declared outputs of a job
    it stopped: the snapshots stay)."""
    try:
        if "engine" in json.loads((Path(path) / "meta.json").read_text()):
            return True
    except (OSError, ValueError, TypeError):
        pass
    try:
        return {p.name for p in Path(path).iterdir()} <= RESULT_NAMES
    except OSError:
        return False


class ResultDir:
    """Where a run writes: a lock beside ``final``, a fresh staging directory, and the
    switch into ``final`` at the end (see the module docstring).

        with ResultDir(out, source) as rd:   # refuses a busy or foreign --out (SceneError)
            write into rd.path ...
            rd.commit()                      # rd.path becomes out; an old result goes
    """

    def __init__(self, final, source="--out"):
        final = Path(final)
        if str(final) in ("", "."):
            raise SceneError(source, "--out", f"{str(final)!r} is not a result directory name",
                             "give --out a directory of its own, e.g. results/mine")
        self.final = final
        self.source = source
        self.path = None
        self._lock_fd = None
        self._lock_path = final.parent / f".{final.name}.lock"

    # -- checks and lock
    def _check_target(self):
        f = self.final
        if f.exists() and not f.is_dir():
            raise SceneError(self.source, "--out", f"{f} is a file", "give a directory (new or a result)")
        if f.is_dir() and any(f.iterdir()) and not is_result_dir(f):
            raise SceneError(self.source, "--out", f"{f} holds files that are not a result (no meta.json, "
                             "names outside the result layout)",
                             "give a new or empty directory, or an earlier result to replace")

    def _lock(self):
        self.final.parent.mkdir(parents=True, exist_ok=True)
        while True:
            fd = os.open(self._lock_path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.read(fd, 64).decode(errors="replace").strip() or "?"
                os.close(fd)
                raise SceneError(self.source, "--out", f"another run (pid {holder}) is writing into {self.final}",
                                 "wait for it to finish, or give another --out") from None
            # the file may have been unlinked by the run that held it before us: lock the live one
            try:
                same = os.fstat(fd).st_ino == os.stat(self._lock_path).st_ino
            except FileNotFoundError:
                same = False
            if same:
                os.ftruncate(fd, 0)
                os.write(fd, str(os.getpid()).encode())
                self._lock_fd = fd
                return
            os.close(fd)

    def _unlock(self):
        if self._lock_fd is not None:
            try:
                self._lock_path.unlink()
            except OSError:
                pass
            os.close(self._lock_fd)
            self._lock_fd = None

    def __enter__(self):
        self._check_target()
        self._lock()
        try:
            for old in self.final.parent.glob(f".{self.final.name}.partial-*"):
                shutil.rmtree(old, ignore_errors=True)     # left by killed runs (we hold the lock)
            self.path = self.final.parent / f".{self.final.name}.partial-{os.getpid()}"
            self.path.mkdir()
        except BaseException:
            self._unlock()
            raise
        return self

    def commit(self):
        """Put the staging directory in the result's place (an earlier result is removed)."""
        aside = None
        if self.final.exists():
            aside = self.final.parent / f".{self.final.name}.old-{os.getpid()}"
            os.rename(self.final, aside)
        os.rename(self.path, self.final)
        self.path = self.final
        if aside is not None:
            shutil.rmtree(aside, ignore_errors=True)

    def __exit__(self, exc_type, exc, tb):
        try:
            if exc_type is not None and self.path is not None and self.path != self.final:
                if not (self.path / "meta.json").exists():
                    shutil.rmtree(self.path, ignore_errors=True)   # refused before it began
                elif exc is not None:
                    exc.partial_output = str(self.path)             # a run cut short: kept, status "running"
        finally:
            self._unlock()
        return False


def _json_default(o):
    try:
        import numpy as np
        if isinstance(o, np.generic):
            return o.item()
        if isinstance(o, np.ndarray):
            return o.tolist()
    except ImportError:  # pragma: no cover
        pass
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")
