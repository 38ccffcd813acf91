"""Scene building blocks: soil blocks, roots, container walls, the blade polygon.

Pure functions of explicit parameters returning arrays (SI units); the scene
loader (scene.py) validates the YAML and calls them.
"""
import functools
import itertools
import math

import numpy as np


def hex_block(origin, size, radius, rows=None):
    """Hexagonal lattice of equal elements filling [x0, x0+L] x [y0, ...].

    Rows alternate n = floor(L / 2r) and n - 1 elements (the second row offset by
    r); row pitch sqrt(3) r.  ``rows`` defaults to as many as fit the height.
    The paper's 2856 elements of r = 1 mm are 48 rows of 60/59 across 120 mm.
    """
    x0, y0 = origin
    L, H = size
    n = int(math.floor(L / (2.0 * radius) + 1e-9))
    dy = math.sqrt(3.0) * radius
    if rows is None:
        rows = int(math.floor((H - 2.0 * radius) / dy + 1e-9)) + 1
    xs, ys = [], []
    for k in range(rows):
        m = n if k % 2 == 0 else n - 1
        off = radius if k % 2 == 0 else 2.0 * radius
        xs.append(x0 + off + 2.0 * radius * np.arange(m))
        ys.append(np.full(m, y0 + radius + k * dy))
    x = np.concatenate(xs)
    return x, np.concatenate(ys), np.full(len(x), radius)


def jitter_block(x, y, r, jitter, seed):
    """A seeded variant of a packing that adds no overlap: each element shrinks to
    r (1 - jitter u) and moves by up to what it lost (its new disk stays inside the old
    one), u and the move uniform.  Keeps the count and the lattice's order; the
    consolidation stage settles the looser contacts.  Reproducible for a given seed."""
    rng = np.random.default_rng(seed)
    n = len(x)
    r_new = r * (1.0 - float(jitter) * rng.uniform(0.0, 1.0, n))
    reach = (r - r_new) * np.sqrt(rng.uniform(0.0, 1.0, n))
    phi = rng.uniform(0.0, 2.0 * math.pi, n)
    return x + reach * np.cos(phi), y + reach * np.sin(phi), r_new


def poured_block(origin, size, radius, polydispersity, seed, solid_fraction=0.82):
    """Elements for a poured block: as many as fill L x H at ``solid_fraction``
    (random 2D packings settle near 0.82), placed on a loose jittered grid that
    rises above H; the consolidation stage lets them settle.  Radii are uniform
    in r (1 +- polydispersity).  Reproducible for a given seed."""
    x0, y0 = origin
    L, H = size
    rng = np.random.default_rng(seed)
    p = float(polydispersity)
    mean_area = math.pi * radius ** 2 * (1.0 + p * p / 3.0)
    count = int(round(solid_fraction * L * H / mean_area))
    r = radius * (1.0 + p * rng.uniform(-1.0, 1.0, count))
    pitch = 2.0 * radius * (1.0 + p) * 1.05
    ncol = max(1, int(math.floor(L / pitch)))
    col_pitch = L / ncol
    k = np.arange(count)
    cx = x0 + (k % ncol + 0.5) * col_pitch
    cy = y0 + (k // ncol + 0.5) * pitch
    room_x = np.maximum(0.5 * col_pitch - r, 0.0)
    room_y = np.maximum(0.5 * pitch - r, 0.0)
    x = cx + 0.9 * room_x * rng.uniform(-1.0, 1.0, count)
    y = cy + 0.9 * room_y * rng.uniform(-1.0, 1.0, count)
    return x, y, r


def root_elements(origin, size, diameter, spacing, orientation, form, first=None):
    """Centres and radii of root elements: straight roots across the block.

    vertical: roots at x = x0 + first + k spacing from the bottom to the top;
    horizontal: at y = y0 + first + k spacing from the left edge to the right.
    form "large": one element of the root's diameter per step of one diameter;
    form "chain": two touching elements of a quarter of the diameter side by
    side, a pair per half diameter.  Returns (x, y, r, root_index).
    """
    x0, y0 = origin
    L, H = size
    first = 0.5 * spacing if first is None else first
    along = H if orientation == "vertical" else L
    across = L if orientation == "vertical" else H
    xs, ys, rs, ids = [], [], [], []
    k = 0
    pos = first
    while pos <= across - 0.5 * diameter + 1e-12:
        if form == "large":
            rr = 0.5 * diameter
            t = np.arange(rr, along - rr + 1e-12, 2.0 * rr)
            offs = [0.0]
        else:
            rr = 0.25 * diameter
            t = np.arange(rr, along - rr + 1e-12, 2.0 * rr)
            offs = [-rr, rr]
        for o in offs:
            if orientation == "vertical":
                xs.append(np.full(len(t), x0 + pos + o))
                ys.append(y0 + t)
            else:
                xs.append(x0 + t)
                ys.append(np.full(len(t), y0 + pos + o))
            rs.append(np.full(len(t), rr))
            ids.append(np.full(len(t), k))
        k += 1
        pos += spacing
    if not xs:
        return np.zeros(0), np.zeros(0), np.zeros(0), np.zeros(0, int)
    return np.concatenate(xs), np.concatenate(ys), np.concatenate(rs), np.concatenate(ids)


def _root_axes(across, diameter, spacing, first):
    """The axes of straight roots across a block ``across`` wide: first + k spacing (first defaults
    to half the spacing), as many as keep the root inside."""
    first = 0.5 * spacing if first is None else first
    axes, pos = [], first
    while pos <= across - 0.5 * diameter + 1e-12:
        axes.append(pos)
        pos += spacing
    return axes


def lattice_roots(x, y, origin, size, diameter, spacing, orientation, first=None):
    """Roots made of the block's own elements, chosen on the lattice (x, y: the lattice sites,
    before any jitter): in each row of sites (vertical roots; columns of sites for horizontal
    ones) the n = d / pitch sites nearest a root's axis become root material, pitch the spacing of
    the sites along the row (2r: a 4 mm root is two elements of r = 1 mm in every row).  Where the
    n-th and the next site are equally far (an odd row has a site on the axis and two at 2r), the
    tie goes to alternate sides row by row, so that the root's centre line lies on its axis.
    Nothing is added or deleted.  Returns the root index of every element, -1 for soil."""
    x0, y0 = origin
    vertical = orientation == "vertical"
    across = size[0] if vertical else size[1]
    c = (np.asarray(x, float) - x0) if vertical else (np.asarray(y, float) - y0)
    row_key = np.asarray(y if vertical else x, float)
    root = np.full(len(c), -1, int)
    rows = []                                # (the row's elements, its pitch, the sites a root takes)
    for v in np.unique(row_key):
        idx = np.flatnonzero(row_key == v)
        pitch = float(np.median(np.diff(np.sort(c[idx])))) if len(idx) > 1 else diameter
        rows.append((idx, pitch, min(max(1, int(round(diameter / pitch))), len(idx))))
    for k, axis in enumerate(_root_axes(across, diameter, spacing, first)):
        ties = 0
        for idx, pitch, n in rows:
            dist = np.abs(c[idx] - axis)
            tol = 1e-9 * pitch
            by = np.argsort(dist, kind="stable")
            if n < len(idx) and abs(dist[by[n]] - dist[by[n - 1]]) <= tol:
                edge = dist[by[n - 1]]
                sure = by[dist[by] < edge - tol]
                tied = by[np.abs(dist[by] - edge) <= tol]
                side = 1.0 if ties % 2 == 0 else -1.0       # alternate the side a tie goes to
                tied = tied[np.argsort(-side * (c[idx][tied] - axis), kind="stable")]
                pick = np.concatenate([sure, tied[:n - len(sure)]])
                ties += 1
            else:
                pick = by[:n]
            root[idx[pick]] = k
    return root


def band_roots(x, y, origin, size, diameter, spacing, orientation, first=None):
    """Roots of a packing without a lattice (poured): the elements whose centre lies in the
    band [axis - d/2, axis + d/2) of a root's axis become root material.  Returns the root index of
    every element, -1 for soil."""
    x0, y0 = origin
    across = size[0] if orientation == "vertical" else size[1]
    c = (np.asarray(x) - x0) if orientation == "vertical" else (np.asarray(y) - y0)
    root = np.full(len(c), -1, int)
    for k, pos in enumerate(_root_axes(across, diameter, spacing, first)):
        band = (c >= pos - 0.5 * diameter - 1e-12) & (c < pos + 0.5 * diameter - 1e-12)
        root[band] = k
    return root


def root_neighbour_pairs(root, x, y, reach, z=None):
    """The element pairs (i, j), i < j, of one root each whose centres (x, y[, z]) are within
    ``reach(i, j)`` of each other: with the lattice's sites and reach 2r, the lattice
    neighbours along a root and across it (the links a root of a perfect lattice starts with)."""
    out = []
    x, y = np.asarray(x, float), np.asarray(y, float)
    for k in np.unique(root[root >= 0]):
        m = np.flatnonzero(root == k)
        d = np.hypot(x[m, None] - x[None, m], y[m, None] - y[None, m])
        if z is not None:
            d = np.hypot(d, np.asarray(z, float)[m, None] - np.asarray(z, float)[None, m])
        a, b = np.nonzero(np.triu(d <= reach(m[:, None], m[None, :]), 1))
        out += list(zip(m[a].tolist(), m[b].tolist()))
    return out


def clear_overlaps(x, y, r, keep_x, keep_y, keep_r, gap=0.0):
    """Mask of the elements (x, y, r) that do not overlap any of (keep_*)."""
    ok = np.ones(len(x), bool)
    for cx, cy, cr in zip(keep_x, keep_y, keep_r):
        d2 = (x - cx) ** 2 + (y - cy) ** 2
        ok &= d2 >= (r + cr + gap) ** 2 * (1.0 - 1e-12)
    return ok


def container_walls(origin, size, height, margin):
    """Bottom + left and right sides: list of (from, to, tag)."""
    x0, y0 = origin
    L, _ = size
    return [((x0 - margin, y0), (x0 + L + margin, y0), "container_bottom"),
            ((x0, y0), (x0, y0 + height), "container_side"),
            ((x0 + L, y0 + height), (x0 + L, y0), "container_side")]


BEVELS = ("back", "front", "both")


def blade_points(front_x, tip_y, thickness, tip_angle_deg, height, bevel="back"):
    """The corners of a vertical tine moving in +x, side view, counter-clockwise from the tip.

    back: the front face is vertical from the tip up; the bevel rises from the tip to the back
    face over thickness / tan(tip angle) (5 mm at 11.3 deg: 25 mm): the tip angle never meets
    the soil ahead.  front: the mirror image, the bevel faces the soil (a rake face at the tip
    angle from the vertical) and the back face is vertical.  both: a symmetric wedge with the tip
    in the middle and each face at half the tip angle (the included angle is the tip angle).
    ``front_x`` is the blade's foremost x in every case."""
    t, h = thickness, height
    if bevel == "back":
        rise = min(t / math.tan(math.radians(tip_angle_deg)), h)
        return [(front_x, tip_y), (front_x, tip_y + h), (front_x - t, tip_y + h), (front_x - t, tip_y + rise)]
    if bevel == "front":
        rise = min(t / math.tan(math.radians(tip_angle_deg)), h)
        return [(front_x - t, tip_y), (front_x, tip_y + rise), (front_x, tip_y + h), (front_x - t, tip_y + h)]
    if bevel == "both":
        rise = min(0.5 * t / math.tan(math.radians(0.5 * tip_angle_deg)), h)
        return [(front_x - 0.5 * t, tip_y), (front_x, tip_y + rise), (front_x, tip_y + h), (front_x - t, tip_y + h),
                (front_x - t, tip_y + rise)]
    raise ValueError(f"bevel must be one of {BEVELS}, not {bevel!r}")


def bevel_length(thickness, tip_angle_deg, bevel="back"):
    """How far the bevel rises above the tip (m)."""
    if bevel == "both":
        return 0.5 * thickness / math.tan(math.radians(0.5 * tip_angle_deg))
    return thickness / math.tan(math.radians(tip_angle_deg))


def blade_polygon(front_x, tip_y, thickness, tip_angle_deg, height, bevel="back"):
    """The blade's segments (from, to), counter-clockwise (``blade_points``)."""
    pts = blade_points(front_x, tip_y, thickness, tip_angle_deg, height, bevel)
    return [(pts[k], pts[(k + 1) % len(pts)]) for k in range(len(pts))]


# --------------------------------------------------------------- 3D (x along the cut, y across, z up)
def fcc_block(origin, size, radius):
    """Sphere centres of a face-centred cubic packing (the densest packing of equal spheres, each
    touching 12) filling the box origin + [0, L] x [0, W] x [0, H]: the cubic cell of side
    2 sqrt(2) r with its four sites, the spheres inside the box.  Returns (x, y, z, r) arrays in
    site order (x fastest, then y, then z)."""
    a = 2.0 * math.sqrt(2.0) * radius
    x0, y0, z0 = origin
    L, W, H = size
    basis = np.array([[0.0, 0.0, 0.0], [0.5, 0.5, 0.0], [0.5, 0.0, 0.5], [0.0, 0.5, 0.5]]) * a
    n = [int(math.floor((s_ - 2.0 * radius) / a)) + 2 for s_ in (L, W, H)]
    ii, jj, kk = np.meshgrid(np.arange(n[0]), np.arange(n[1]), np.arange(n[2]), indexing="ij")
    cells = np.stack([ii, jj, kk], -1).reshape(-1, 3) * a
    pts = (cells[:, None, :] + basis[None, :, :]).reshape(-1, 3) + radius
    inside = np.all(pts <= np.array([L, W, H]) - radius + 1e-12 * radius, axis=1)
    pts = pts[inside]
    order = np.lexsort((pts[:, 0], pts[:, 1], pts[:, 2]))
    pts = pts[order]
    return pts[:, 0] + x0, pts[:, 1] + y0, pts[:, 2] + z0, np.full(len(pts), float(radius))


def poured_block3(origin, size, radius, polydispersity, seed, solid_fraction=0.60):
    """Spheres for a poured 3D block (as ``poured_block``): as many as fill L x W x H at
    ``solid_fraction`` (a random packing of spheres settles near 0.6), radii uniform in r (1 +-
    polydispersity), each placed at random within its cell of a loose grid (a cell 1.05 of the
    largest diameter across) that rises above H; the consolidation stage rains them into the
    container.  Reproducible for a given seed.  Returns (x, y, z, r)."""
    x0, y0, z0 = origin
    L, W, H = size
    rng = np.random.default_rng(seed)
    p = float(polydispersity)
    mean_volume = 4.0 / 3.0 * math.pi * radius ** 3 * (1.0 + p * p)
    count = int(round(solid_fraction * L * W * H / mean_volume))
    r = radius * (1.0 + p * rng.uniform(-1.0, 1.0, count))
    pitch = 2.0 * radius * (1.0 + p) * 1.05
    nx, ny = max(1, int(math.floor(L / pitch))), max(1, int(math.floor(W / pitch)))
    px, py = L / nx, W / ny
    k = np.arange(count)
    cx = x0 + (k % nx + 0.5) * px
    cy = y0 + ((k // nx) % ny + 0.5) * py
    cz = z0 + (k // (nx * ny) + 0.5) * pitch
    room = lambda cell: 0.9 * np.maximum(0.5 * cell - r, 0.0)        # noqa: E731
    return (cx + room(px) * rng.uniform(-1.0, 1.0, count), cy + room(py) * rng.uniform(-1.0, 1.0, count),
            cz + room(pitch) * rng.uniform(-1.0, 1.0, count), r)


def jitter_block3(x, y, z, r, jitter, seed):
    """The 3D jittered packing (as jitter_block): each sphere shrinks to r (1 - jitter u) and moves
    by up to what it lost, uniformly in a ball (its new sphere stays inside the old)."""
    rng = np.random.default_rng(seed)
    n = len(x)
    r_new = r * (1.0 - float(jitter) * rng.uniform(0.0, 1.0, n))
    reach = (r - r_new) * np.cbrt(rng.uniform(0.0, 1.0, n))
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    return x + reach * d[:, 0], y + reach * d[:, 1], z + reach * d[:, 2], r_new


def blade_prism(front_x, tip_z, thickness, tip_angle_deg, height, bevel, y0, y1, ends=True):
    """The 3D blade: the 2D tine's side view (``blade_points``, in the x-z plane) extruded from
    y0 to y1, as triangles (T, 3, 3): two for each face along the outline, and with ``ends`` the
    two end faces (the outline is convex: a fan from its first corner).  Without ends (a blade
    across the whole width of a walled slab) the prism is open at y0 and y1."""
    pts = blade_points(front_x, tip_z, thickness, tip_angle_deg, height, bevel)
    at = lambda k, y: (pts[k % len(pts)][0], y, pts[k % len(pts)][1])
    tris = []
    for k in range(len(pts)):
        tris.append((at(k, y0), at(k + 1, y0), at(k + 1, y1)))
        tris.append((at(k, y0), at(k + 1, y1), at(k, y1)))
    if ends:
        for k in range(1, len(pts) - 1):
            tris.append((at(0, y0), at(k + 1, y0), at(k, y0)))
            tris.append((at(0, y1), at(k, y1), at(k + 1, y1)))
    return np.array(tris, float)


def container_planes(origin, size):
    """The 3D container: the floor and four sides as one-sided planes [(point, normal, tag)], the
    normals into the block: the two ends (x) are container_side (form_links takes them away, as
    2D's sides), the two walls across the cut (y) container_across (kept: the slab's glass walls)."""
    x0, y0, z0 = origin
    L, W, _ = size
    return [((x0, y0, z0), (0.0, 0.0, 1.0), "container_bottom"),
            ((x0, y0, z0), (1.0, 0.0, 0.0), "container_side"), ((x0 + L, y0, z0), (-1.0, 0.0, 0.0), "container_side"),
            ((x0, y0, z0), (0.0, 1.0, 0.0), "container_across"),
            ((x0, y0 + W, z0), (0.0, -1.0, 0.0), "container_across")]


@functools.lru_cache(maxsize=None)
def _combinations(k, m):
    return np.array(list(itertools.combinations(range(k), m)), int).reshape(-1, m)


def _nearest_balanced(off, n, carry, choice=4, pool=8):
    """n of the sites at offsets ``off`` (k, dim) from a root's axis: the nearest n - choice for
    sure, and of the next ``pool`` the subset that makes the smallest sum of squared offsets plus
    the squared drift of the root's centre line, |carry + the chosen offsets|^2 (carry: the sum of
    the offsets taken in the root's earlier rows), so that the root stays compact and its centre
    line on its axis.  Returns the chosen indices; adds their offsets to carry."""
    if n <= 0:
        return np.zeros(0, int)
    d2 = np.sum(off * off, axis=1)
    order = np.argsort(d2, kind="stable")
    sure = order[:max(0, n - choice)]
    rest = order[len(sure):len(sure) + pool]
    need = min(n - len(sure), len(rest))
    base = carry + off[sure].sum(axis=0)
    combos = _combinations(len(rest), need)                      # (C, need), in lexicographic order
    cost = d2[rest][combos].sum(axis=1) + np.sum((base + off[rest][combos].sum(axis=1)) ** 2, axis=1)
    chosen = np.concatenate([sure, rest[combos[int(np.argmin(cost))]]]).astype(int)   # ties: the first
    carry += off[chosen].sum(axis=0)
    return chosen


def fcc_roots(x, y, z, origin, size, diameter, spacing, layout, first=None):
    """Vertical straight roots of an FCC block's own sites (x, y, z: the sites before any jitter).

    sheet: the 3D counterpart of a 2D root band, a sheet across the block's whole width at x =
    first + k spacing: in each row of sites along x (one y, z) the sites nearest the axis plane.
    grid: cylinders on a square grid of that spacing along and across the cut (axes at first + k
    spacing in x, spacing / 2 + l spacing in y): in each layer of sites (one z) the sites nearest
    the axis.  The number a row or layer takes follows the root's cross-section (the row's pitch
    times d for a sheet, pi d^2 / 4 over the area a site holds in a layer for a cylinder), carried
    from row to row so the root's volume is the root's own (an FCC row along x has a pitch of
    2 sqrt(2) r: a 4 mm sheet of r = 1 mm sites takes 1 or 2 sites a row, 1.41 on average); which
    of the nearest sites keeps the root compact and its centre line on the axis
    (``_nearest_balanced``).  Returns the root index of every site, -1 for soil."""
    x0, y0, _ = origin
    L, W, _ = size
    pts = np.column_stack([np.asarray(x, float) - x0, np.asarray(y, float) - y0, np.asarray(z, float)])
    root = np.full(len(pts), -1, int)
    if layout == "sheet":
        axes = [(a, None) for a in _root_axes(L, diameter, spacing, first)]
        keys = np.round(pts[:, 1:] / (1e-6 * diameter)).astype(np.int64)
        _, row = np.unique(keys[:, 1] * (1 << 31) + keys[:, 0], return_inverse=True)
    else:
        axes = [(a, b) for a in _root_axes(L, diameter, spacing, first) for b in _root_axes(W, diameter, spacing, None)]
        _, row = np.unique(np.round(pts[:, 2] / (1e-6 * diameter)).astype(np.int64), return_inverse=True)
    rows = []                     # each row's sites in x order, their x, the share a root takes, its reach
    for m in range(row.max() + 1):
        idx = np.flatnonzero(row == m)
        idx = idx[np.argsort(pts[idx, 0], kind="stable")]
        if layout == "sheet":
            pitch = float(np.median(np.diff(pts[idx, 0]))) if len(idx) > 1 else diameter
            share, reach = diameter / pitch, diameter + 2.0 * pitch
        else:
            xy = pts[idx, :2]
            nn = float(np.sqrt(np.min(np.sum((xy[1:] - xy[0]) ** 2, axis=1)))) if len(idx) > 1 else diameter
            share, reach = 0.25 * np.pi * diameter ** 2 / (nn * nn), diameter + 2.0 * nn   # a square layer
        rows.append((idx, pts[idx, 0], share, reach))
    for k, (ax, ay) in enumerate(axes):
        carry = np.zeros(1 if ay is None else 2)
        owed = 0.0
        for idx, xs, share, reach in rows:
            near = idx[np.searchsorted(xs, ax - reach):np.searchsorted(xs, ax + reach, side="right")]
            if ay is None:
                off = pts[near, :1] - ax
            else:
                near = near[np.abs(pts[near, 1] - ay) <= reach]
                off = pts[near, :2] - np.array([ax, ay])
            owed += share
            n = int(math.floor(owed + 1e-9))
            owed -= n
            root[near[_nearest_balanced(off, n, carry)]] = k
    return root


def band_roots3(x, y, origin, size, diameter, spacing, layout, first=None):
    """Vertical roots of a poured 3D block (no lattice): the elements whose centre lies within the
    root's cross-section, a disk of diameter d about each axis of the grid (``fcc_roots``' axes) or
    the band [axis - d/2, axis + d/2) of a sheet.  Returns the root index of every element, -1 for
    soil."""
    x0, y0, _ = origin
    L, W, _ = size
    cx, cy = np.asarray(x, float) - x0, np.asarray(y, float) - y0
    root = np.full(len(cx), -1, int)
    k = 0
    for ax in _root_axes(L, diameter, spacing, first):
        if layout == "sheet":
            root[(cx >= ax - 0.5 * diameter - 1e-12) & (cx < ax + 0.5 * diameter - 1e-12)] = k
            k += 1
            continue
        for ay in _root_axes(W, diameter, spacing, None):
            root[(cx - ax) ** 2 + (cy - ay) ** 2 < (0.5 * diameter) ** 2] = k
            k += 1
    return root
