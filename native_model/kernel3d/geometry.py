"""Sphere-face geometry: the distance from an element's centre to a wall face and the contact
normal, for planes (one-sided) and mesh triangles (the closest point, C. Ericson, Real-Time
Collision Detection, 2005, sec. 5.1.5: the Voronoi regions of the vertices, edges and face)."""
import math

import numpy as np

from ..jit import njit
from .state import PLANE


@njit
def triangle_closest(px, py, pz, ax, ay, az, bx, by, bz, cx, cy, cz):
    """The point of triangle abc closest to p."""
    abx, aby, abz = bx - ax, by - ay, bz - az
    acx, acy, acz = cx - ax, cy - ay, cz - az
    apx, apy, apz = px - ax, py - ay, pz - az
    d1 = abx * apx + aby * apy + abz * apz
    d2 = acx * apx + acy * apy + acz * apz
    if d1 <= 0.0 and d2 <= 0.0:
        return ax, ay, az
    bpx, bpy, bpz = px - bx, py - by, pz - bz
    d3 = abx * bpx + aby * bpy + abz * bpz
    d4 = acx * bpx + acy * bpy + acz * bpz
    if d3 >= 0.0 and d4 <= d3:
        return bx, by, bz
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        return ax + v * abx, ay + v * aby, az + v * abz
    cpx, cpy, cpz = px - cx, py - cy, pz - cz
    d5 = abx * cpx + aby * cpy + abz * cpz
    d6 = acx * cpx + acy * cpy + acz * cpz
    if d6 >= 0.0 and d5 <= d6:
        return cx, cy, cz
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        return ax + w * acx, ay + w * acy, az + w * acz
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return bx + w * (cx - bx), by + w * (cy - by), bz + w * (cz - bz)
    denom = 1.0 / (va + vb + vc)
    v = vb * denom
    w = vc * denom
    return ax + abx * v + acx * w, ay + aby * v + acy * w, az + abz * v + acz * w


@njit
def face_gap(faces, w, px, py, pz):
    """(dist, nx, ny, nz): the distance from centre p to face w along the unit normal n that
    points from the centre to the face (the contact normal, element to wall).  A plane's distance
    is signed (negative behind it: the half-space is solid); a triangle's is >= 0, and a centre on
    the triangle takes the face's own normal reversed."""
    if faces.kind[w] == PLANE:
        nx = faces.normal[w, 0]
        ny = faces.normal[w, 1]
        nz = faces.normal[w, 2]
        d = (px - faces.a[w, 0]) * nx + (py - faces.a[w, 1]) * ny + (pz - faces.a[w, 2]) * nz
        return d, -nx, -ny, -nz
    qx, qy, qz = triangle_closest(px, py, pz, faces.a[w, 0], faces.a[w, 1], faces.a[w, 2],
                                  faces.b[w, 0], faces.b[w, 1], faces.b[w, 2],
                                  faces.c[w, 0], faces.c[w, 1], faces.c[w, 2])
    dx = qx - px
    dy = qy - py
    dz = qz - pz
    d = math.sqrt(dx * dx + dy * dy + dz * dz)
    if d == 0.0:
        return 0.0, -faces.normal[w, 0], -faces.normal[w, 1], -faces.normal[w, 2]
    return d, dx / d, dy / d, dz / d


@njit
def face_gaps(faces, pos, elements, walls):
    """The centre-face distances of element-face pairs (elements[k], walls[k]), as face_gap (for
    the checks and the stages outside the step loop)."""
    out = np.empty(elements.shape[0])
    for k in range(elements.shape[0]):
        e = elements[k]
        out[k] = face_gap(faces, walls[k], pos[e, 0], pos[e, 1], pos[e, 2])[0]
    return out
