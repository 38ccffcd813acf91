"""The blade in a run: placed on the consolidated surface when the cut starts, moved at its speed,
and the force it feels between two rows (2D: wall segments in x-y; 3D: a body of triangles, x
along the cut, y across, z up)."""
import math

import numpy as np

from .. import kernel
from ..builders import blade_polygon

BLADE_COLUMNS = ("blade_x", "blade_y", "blade_fx", "blade_fy")
# 3D: the front face and the tip height; the draft, the side force (across) and the vertical force
BLADE_COLUMNS_3D = ("blade_x", "blade_z", "blade_fx", "blade_fy", "blade_fz")


def blade_columns(sim):
    return BLADE_COLUMNS if sim.particles.pos.shape[1] == 2 else BLADE_COLUMNS_3D


def up_axis(sim):
    """The vertical axis: y (1) in 2D, z (2) in 3D."""
    return sim.particles.pos.shape[1] - 1


class BlockGone(Exception):
    """The cut found nothing to cut (the run ends with status "unstable" and its message)."""


def block_surface(sim):
    """Height of the consolidated surface: the median over columns (4 r wide, the
    middle 80 % of the block) of the highest element top."""
    blk = sim.scene.block
    x0, L, r = blk["origin"][0], blk["size"][0], blk["radius"]
    p = sim.particles
    free = p.fixed == 0
    x, top = p.pos[free, 0], p.pos[free, up_axis(sim)] + p.radius[free]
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
    b = sim.scene.blade
    p = sim.particles
    tip_y = block_surface(sim) - b["depth"]
    above = (p.fixed == 0) & (p.pos[:, up_axis(sim)] + p.radius > tip_y)
    if not np.isfinite(tip_y) or not above.any():
        raise BlockGone(f"no soil above the blade's tip when the cut starts (surface {tip_y + b['depth']:.4g} m): "
                        "the block fell apart or left its place before cutting")
    front = float(np.min(p.pos[above, 0] - p.radius[above])) - b["start_gap"]
    idx = blade_walls(sim)
    if up_axis(sim) == 2:                     # 3D: the prism's triangles, moved
        from ..scene.three import blade_triangles
        tri = blade_triangles(b, front, tip_y)
        sim.walls.a[idx], sim.walls.b[idx], sim.walls.c[idx] = tri[:, 0], tri[:, 1], tri[:, 2]
    else:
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
    sim.walls.vel[idx, 1:] = 0.0


def cutting_duration(sim):
    """Until the back face has passed the block's far edge (plus the ramp's lag);
    the start is at most 10 % of the block length before its edge."""
    b, blk = sim.scene.blade, sim.scene.block
    travel = b["start_gap"] + 1.1 * blk["size"][0] + b["thickness"]
    return travel / b["speed"] + 0.5 * b["ramp"]


class BladeTrack:
    """The blade's place and the impulse on it at the last row: the force of a row is the impulse
    since the last row over the time since it (the mean force over the interval)."""

    def __init__(self):
        self.placed = False
        self.x0 = self.y = None
        self.impulse = None
        self.t = 0.0

    def start(self, sim, x0, y):
        self.placed, self.x0, self.y = True, x0, y
        self.impulse = sim.walls.impulse[blade_walls(sim)].sum(axis=0).copy()
        self.t = sim.steps_done * sim.dt

    def fill(self, sim, row):
        """The row's blade columns: the front face and the tip (whichever side carries the bevel)
        and the mean force since the last row; before the blade is placed, no position (a resumed
        run's early rows agree)."""
        up = up_axis(sim)
        if not self.placed:
            row.update({c: float("nan") if c in ("blade_x", "blade_y", "blade_z") else 0.0
                        for c in blade_columns(sim)})
            return
        idx = blade_walls(sim)
        imp = sim.walls.impulse[idx].sum(axis=0)
        dt_row = row["t"] - self.t
        f = (imp - self.impulse) / dt_row if dt_row > 0 else np.zeros(up + 1)
        self.impulse, self.t = imp.copy(), row["t"]
        row.update(blade_x=float(sim.walls.a[idx, 0].max()), blade_fx=float(f[0]), blade_fy=float(f[1]))
        row["blade_y" if up == 1 else "blade_z"] = float(sim.walls.a[idx, up].min())
        if up == 2:
            row["blade_fz"] = float(f[2])
