"""Snapshots of the elements (CSV for pandas, VTU for ParaView) and the final links.

DIR/snapshots/snap_NNNN.csv   id, material, x, y, r, vx, vy, omega, theta, fcontact
DIR/snapshots/snap_NNNN.vtu   the same as point data on vertices (ParaView: Glyph -> Sphere, scale by r)
DIR/snapshots/index.csv       index, t, stage, blade_x
DIR/links.csv                 i, j, force (intact tensile links at the end; force > 0 in tension)

A 3D run's snapshots (``write_snapshot3``): id, material, x, y, z, r, vx, vy, vz, wx, wy, wz, fcontact, and
the VTU's points in 3D with the velocity and spin vectors; index.csv as 2D's (a stage-less run's stage
is "run").
"""
from pathlib import Path

import numpy as np

from .output import fmt

SNAPSHOT_COLUMNS = ("id", "material", "x", "y", "r", "vx", "vy", "omega", "theta", "fcontact")
SNAPSHOT_COLUMNS_3D = ("id", "material", "x", "y", "z", "r", "vx", "vy", "vz", "wx", "wy", "wz", "fcontact")


def write_snapshot(sim, folder, index, row):
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    p = sim.particles
    names = sim.scene.material_names
    v = sim.vsync
    stem = folder / f"snap_{index:04d}"
    with open(stem.with_suffix(".csv"), "w") as fh:
        fh.write(",".join(SNAPSHOT_COLUMNS) + "\n")
        for k in range(len(p.radius)):
            fh.write(",".join([str(k), names[p.material[k]], fmt(p.pos[k, 0]), fmt(p.pos[k, 1]),
                               fmt(p.radius[k]), fmt(v[k, 0]), fmt(v[k, 1]), fmt(v[k, 2]),
                               fmt(p.theta[k]), fmt(p.fcontact[k])]) + "\n")
    _write_vtu(stem.with_suffix(".vtu"), sim)
    idx = folder / "index.csv"
    new = not idx.exists()
    with open(idx, "a") as fh:
        if new:
            fh.write("index,t,stage,blade_x\n")
        fh.write(f"{index},{fmt(row['t'])},{row['stage']},{fmt(row.get('blade_x', float('nan')))}\n")


def _write_vtu(path, sim):
    import meshio
    p = sim.particles
    n = len(p.radius)
    points = np.column_stack([p.pos, np.zeros(n)])
    mesh = meshio.Mesh(points, [("vertex", np.arange(n).reshape(-1, 1))],
                       point_data={"radius": p.radius.copy(), "material": p.material.astype(np.int32),
                                   "velocity": np.column_stack([sim.vsync[:, :2], np.zeros(n)]),
                                   "omega": sim.vsync[:, 2].copy(), "theta": p.theta.copy(),
                                   "fcontact": p.fcontact.copy()})
    mesh.write(str(path))


def write_snapshot3(sim, folder, index, row):
    """A 3D run's snapshot ``index`` of the row ``row`` (its t, and its stage and blade_x where a
    staged run has them): CSV, VTU and its line of index.csv (2D's columns)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    p, v = sim.particles, sim.vsync
    names = sim.scene.material_names
    stem = folder / f"snap_{index:04d}"
    with open(stem.with_suffix(".csv"), "w") as fh:
        fh.write(",".join(SNAPSHOT_COLUMNS_3D) + "\n")
        for k in range(len(p.radius)):
            fh.write(",".join([str(k), names[p.material[k]]] + [fmt(c) for c in p.pos[k]] + [fmt(p.radius[k])]
                              + [fmt(c) for c in v[k]] + [fmt(p.fcontact[k])]) + "\n")
    import meshio
    n = len(p.radius)
    meshio.Mesh(p.pos.copy(), [("vertex", np.arange(n).reshape(-1, 1))],
                point_data={"radius": p.radius.copy(), "material": p.material.astype(np.int32),
                            "velocity": v[:, :3].copy(), "omega": v[:, 3:].copy(),
                            "fcontact": p.fcontact.copy()}).write(str(stem.with_suffix(".vtu")))
    idx = folder / "index.csv"
    new = not idx.exists()
    with open(idx, "a") as fh:
        if new:
            fh.write("index,t,stage,blade_x\n")
        fh.write(f"{index},{fmt(row['t'])},{row.get('stage', 'run')},{fmt(row.get('blade_x', float('nan')))}\n")


def write_links(sim, path):
    i, j, f = sim.links()
    with open(path, "w") as fh:
        fh.write("i,j,force\n")
        for a, b, c in zip(i.tolist(), j.tolist(), f.tolist()):
            fh.write(f"{a},{b},{fmt(c)}\n")
