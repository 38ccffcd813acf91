"""Real root architecture: root systems grown by CPlantBox or read from RSML, cut to the 2D model.

The data path has two halves, so that a 3D engine could take the first half as it is:

1. a :class:`RootSystem3D` in SI units (m), z up, the soil surface at z = 0: every root a polyline
   with its radius, its parent root and the parent's node it branches from (:func:`grow_cplantbox`,
   :func:`read_rsml`);
2. the 2D model's cut of it (:func:`section`): the parts of each root inside the slab
   |y - y0| <= thickness / 2 (the out-of-plane depth one element stands for: the disk thickness,
   the diameter for sphere mass), projected on the x-z plane, which is the model's plane (x the
   cutting direction, z up); then :func:`root_elements`: the block's elements within a root's radius
   of its path (at least one element's radius: a chain at least one element wide) become root
   material, consecutive ones along a root are linked, a lateral's first element to its parent's
   element at the branching point.

CPlantBox (``import plantbox``) is imported only here and only when a scene grows or reads roots.
"""
import contextlib
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import List

import numpy as np

UNITS = {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6}


class RootError(ValueError):
    """Bad root input: the message names what and how to fix it (the scene parser adds the key)."""


@dataclass
class Root3D:
    points: np.ndarray          # (n, 3) m, z up, soil surface z = 0
    radius: float               # m
    parent: int = -1            # index of the parent root in RootSystem3D.roots, -1 for a base root
    parent_node: int = -1       # index in the parent's points of the branching point


@dataclass
class RootSystem3D:
    roots: List[Root3D] = field(default_factory=list)
    source: dict = field(default_factory=dict)


def cplantbox_version():
    from importlib.metadata import version
    return version("cplantbox")


def _shipped():
    """CPlantBox's root-system parameter folder (its RSML examples are there too)."""
    import plantbox
    return Path(plantbox.__file__).parent / "modelparameter" / "structural" / "rootsystem"


def shipped_file(name):
    """A file CPlantBox ships in its root-system parameter folder, else the name."""
    f = _shipped() / name
    return f if f.is_file() else Path(name)


def parameter_file(name):
    """A CPlantBox parameter file: a path, or the name of one CPlantBox ships
    (plantbox/modelparameter/structural/rootsystem/)."""
    p = Path(name)
    if p.is_file():
        return p
    shipped = _shipped()
    if (shipped / name).is_file():
        return shipped / name
    near = sorted(f.name for f in shipped.glob("*.xml") if name.split(".")[0].lower()[:4] in f.name.lower())
    raise RootError(f"unknown parameter file {name!r}: neither a file nor one CPlantBox ships; "
                    f"give a path or a shipped name ({', '.join(near[:4]) or 'wheat.xml, spring_barley_CF12.xml'}, ...)")


def _branch_nodes(roots):
    """Each lateral's parent_node: the parent's point nearest the lateral's first point."""
    for r in roots:
        if r.parent >= 0:
            r.parent_node = int(np.argmin(np.linalg.norm(roots[r.parent].points - r.points[0], axis=1)))


@contextlib.contextmanager
def _quiet():
    """CPlantBox's C++ prints to the process's stdout; keep it out of ours."""
    fd = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            yield
    finally:
        os.dup2(fd, 1)
        os.close(fd)


def grow_cplantbox(parameters, age, seed, positions):
    """Grow one plant per (x, y) position (m, on the surface) for ``age`` days, plant k with seed
    seed + k: a :class:`RootSystem3D`."""
    import plantbox as pb
    path = parameter_file(parameters)
    out = RootSystem3D(source={"architecture": "cplantbox", "parameters": path.name, "age": float(age),
                               "seed": int(seed), "plants": len(positions), "cplantbox": cplantbox_version()})
    for k, (px, py) in enumerate(positions):
        with _quiet():
            rs = pb.RootSystem()
            rs.readParameters(str(path))
            rs.setSeed(int(seed) + k)
            rs.initialize(False)
            rs.simulate(float(age), False)
        nodes = np.array([[n.x, n.y, n.z] for n in rs.getNodes()]) * 1e-2
        nodes[:, 0] += px
        nodes[:, 1] += py
        index = {}
        organs = [o for o in rs.getOrgans() if o.organType() == 2 and o.getNumberOfNodes() >= 2]
        first = len(out.roots)
        for o in organs:
            index[o.getId()] = first + len(index)
        for o in organs:
            ids = list(o.getNodeIds())
            parent = o.getParent()
            pi = index.get(parent.getId(), -1) if parent is not None else -1
            out.roots.append(Root3D(points=nodes[ids], radius=float(o.param().a) * 1e-2, parent=pi))
    _branch_nodes(out.roots)
    return out


def read_rsml(path, unit=None):
    """A measured root system from an RSML file (its first plant, as CPlantBox reads it), in m, z up
    with its base at z = 0 (RSML files from imaging tools often point z down: the direction in which
    the roots lie from their base is taken as down)."""
    from plantbox.rsml import rsml_reader
    import xml.etree.ElementTree as ET
    path = Path(path)
    if not path.is_file():
        raise RootError(f"{path}: no such RSML file")
    try:
        polylines, props, funcs, meta = rsml_reader.read_rsml(str(path))
    except (ET.ParseError, IndexError, KeyError, ValueError, AttributeError) as exc:
        raise RootError(f"{path}: malformed RSML ({type(exc).__name__}: {exc})") from None
    u = unit or getattr(meta, "unit", "cm") or "cm"
    if u not in UNITS:
        raise RootError(f"{path}: RSML unit {u!r} is not a length this reader knows ({', '.join(UNITS)}); "
                        "give roots.unit")
    scale = UNITS[u]
    polylines = [np.asarray(p, float) * scale for p in polylines if len(p) >= 2]
    if not polylines:
        raise RootError(f"{path}: the RSML file holds no root with two points or more")
    base = polylines[0][0].copy()
    allz = np.concatenate([p[:, 2] for p in polylines])
    down = -1.0 if np.mean(allz - base[2]) > 0 else 1.0      # z down in the file: flip it
    diam = funcs.get("diameter")
    parents = props.get("parent-poly", [-1] * len(polylines))
    out = RootSystem3D(source={"architecture": "rsml", "file": path.name, "unit": u, "plants": 1,
                               "cplantbox": cplantbox_version()})
    for k, p in enumerate(polylines):
        q = p - base
        q[:, 2] *= down
        r = 0.5 * float(np.mean(diam[k])) * scale if diam and k < len(diam) and len(diam[k]) else 0.0
        out.roots.append(Root3D(points=q, radius=r, parent=int(parents[k]) if k < len(parents) else -1))
    _branch_nodes(out.roots)
    return out


def resample(points, step):
    """The polyline at points no more than ``step`` apart (its own nodes kept)."""
    pts = [points[0]]
    for k in range(1, len(points)):
        a, b = points[k - 1], points[k]
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        pts.extend(a + (b - a) * j / n for j in range(1, n + 1))
    return np.array(pts)


def placed(system, dx, dz):
    """The system moved by dx along x and dz along z (into the model's frame: x along the block, z its
    height, the surface at the block's top)."""
    out = RootSystem3D(source=dict(system.source))
    for r in system.roots:
        out.roots.append(Root3D(points=r.points + np.array([dx, 0.0, dz]), radius=r.radius, parent=r.parent,
                                parent_node=r.parent_node))
    return out


def section(system, y0, thickness, step):
    """The 2D cut: per root, the runs of its resampled path that lie in the slab |y - y0| <= t / 2,
    as chains {root, xz (m: the model's plane), xyz, radius, starts_at_base (the run begins at the
    root's first point)}."""
    chains = []
    for k, r in enumerate(system.roots):
        pts = resample(r.points, step)
        inside = np.abs(pts[:, 1] - y0) <= 0.5 * thickness
        if not inside.any():
            continue
        edges = np.flatnonzero(np.diff(np.r_[0, inside.astype(int), 0]))
        for a, b in zip(edges[::2], edges[1::2]):
            seg = pts[a:b]
            chains.append({"root": k, "xz": seg[:, [0, 2]], "xyz": seg, "radius": r.radius,
                           "starts_at_base": a == 0})
    return chains


def root_elements(chains, x, y, r, system, link_range):
    """The block's elements that the chains make root material, and the links along them.

    x, y, r: the block's elements in the model's plane (the chains already placed in it). An element
    within max(root radius, its own radius) of a chain's path belongs to the first root that claims it
    (base roots before laterals); along a chain its elements are ordered by the path and consecutive
    ones linked when they are within link_range(i, j) (centre distance); an element another root
    already holds breaks the chain there (two roots cannot both pass through one 2D element: they
    only cross in projection, and get no link). A lateral whose start lies in the slab is linked to
    its parent's element nearest the branching point. Returns (root index per element, -1 soil;
    the link pairs (i, j), i < j, into x)."""
    x, y, r = (np.asarray(a, float) for a in (x, y, r))
    owner = np.full(len(x), -1, int)
    pairs, first_of, near_of = [], {}, {}          # near_of: root -> the elements it holds
    order = sorted(range(len(chains)), key=lambda c: (system.roots[chains[c]["root"]].parent >= 0, c))
    for c in order:
        ch = chains[c]
        P = ch["xz"]
        lo, hi = P.min(0) - 2 * r.max(), P.max(0) + 2 * r.max()
        cand = np.flatnonzero((x >= lo[0]) & (x <= hi[0]) & (y >= lo[1]) & (y <= hi[1]))
        if not len(cand):
            continue
        d = np.hypot(x[cand, None] - P[None, :, 0], y[cand, None] - P[None, :, 1])
        s = d.argmin(1)
        hit = d[np.arange(len(cand)), s] <= np.maximum(ch["radius"], r[cand])
        seq = cand[hit][np.argsort(s[hit], kind="stable")]      # ordered along the path
        prev = -1
        for e in seq:
            if owner[e] >= 0 and owner[e] != ch["root"]:
                prev = -1                   # another root's element: the chain breaks here
                continue
            owner[e] = ch["root"]
            near_of.setdefault(ch["root"], []).append(int(e))
            if prev >= 0 and prev != e and np.hypot(x[e] - x[prev], y[e] - y[prev]) <= link_range(prev, e):
                pairs.append((int(prev), int(e)))
            if ch["starts_at_base"] and ch["root"] not in first_of:
                first_of[ch["root"]] = int(e)
            prev = e
    for k, e in first_of.items():               # laterals to their parent at the branching point
        root = system.roots[k]
        if root.parent < 0 or root.parent not in near_of:
            continue
        bx, _, bz = system.roots[root.parent].points[root.parent_node]
        cands = np.array(near_of[root.parent])
        pe = int(cands[np.argmin(np.hypot(x[cands] - bx, y[cands] - bz))])
        if pe != e and np.hypot(x[e] - x[pe], y[e] - y[pe]) <= link_range(pe, e):
            pairs.append((pe, int(e)))
    pairs = sorted({tuple(sorted(p)) for p in pairs})
    return owner, pairs


def slab_length(chains, x0, x1, y0, y1):
    """3D length (m) of the chains' paths inside the block's rectangle [x0, x1] x [y0, y1]."""
    total = 0.0
    for ch in chains:
        P, Q = ch["xz"], ch["xyz"]
        inside = (P[:, 0] >= x0) & (P[:, 0] <= x1) & (P[:, 1] >= y0) & (P[:, 1] <= y1)
        both = inside[1:] & inside[:-1]
        total += float(np.linalg.norm(np.diff(Q, axis=0), axis=1)[both].sum())
    return total


def root_length_density(length, width, height, thickness):
    """Root length density, cm of root per cm^3 of soil (the length in m over the slab's volume in
    m^3, times 1e-4)."""
    return length / (width * height * thickness) * 1e-4
