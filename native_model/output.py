"""The common result layout every engine writes (native, YADE, LIGGGHTS).

DIR/timeseries.csv  one row per output interval (SI units):
    t, kinetic_energy, elastic_energy, potential_energy, dissipated_energy,
    external_work, n_contacts, n_links, n_links_broken, max_overlap_ratio,
    stage; with a blade also blade_x, blade_y (front face, tip height) and
    blade_fx, blade_fy (force of the elements on the blade, the mean over the
    interval that ends at the row; 0 at the first row of the cut)
DIR/final.csv       id, material, x, y, r, vx, vy, omega, theta, fixed
DIR/meta.json       engine, engine_version, scene, dt, steps, wall_seconds,
                    n_particles, status ("running" while it runs, "ok" only
                    for a finished run, else "unstable" / "error"), ...

Floats are written with 17 significant digits, so files of two runs compare
bit for bit and pandas reads them back exactly.
"""
import json
import os
from pathlib import Path

TIMESERIES_COLUMNS = ("t", "kinetic_energy", "elastic_energy", "potential_energy",
                      "dissipated_energy", "external_work", "n_contacts", "n_links",
                      "n_links_broken", "max_overlap_ratio")
FINAL_COLUMNS = ("id", "material", "x", "y", "r", "vx", "vy", "omega", "theta", "fixed")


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


def write_final(path, rows):
    with open(path, "w", newline="") as fh:
        fh.write(",".join(FINAL_COLUMNS) + "\n")
        for row in rows:
            fh.write(",".join(row[c] if isinstance(row[c], str) else fmt(row[c])
                              for c in FINAL_COLUMNS) + "\n")


def write_meta(path, meta):
    """Atomic write: a reader never sees a half-written meta.json."""
    path = Path(path)
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(meta, indent=2, sort_keys=True, default=_json_default) + "\n")
    os.replace(tmp, path)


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
