"""A 3D scene's plane as the adapters draw it (standard library only: YADE and LIGGGHTS have no
one-sided infinite plane of any orientation, so each draws one triangle of its mesh or facets).

One triangle, not two: a sphere on the joint of two facets has two contacts in YADE (each facet
its own), so a square's diagonal under the elements would double their stiffness there; the
triangle is equilateral with the elements' projection at its centre and an inscribed circle wider
than their spread and the wall's travel."""
import math


def _unit(v):
    n = math.sqrt(sum(c * c for c in v))
    return [c / n for c in v]


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def plane_triangle(point, normal, centre, inradius):
    """The vertices of an equilateral triangle in the plane (point, normal), its centre at centre's
    projection on the plane, its inscribed circle of radius ``inradius`` (m); counter-clockwise
    about the normal."""
    n = _unit(normal)
    d = sum((c - p) * k for c, p, k in zip(centre, point, n))
    c0 = [c - d * k for c, k in zip(centre, n)]
    t = _unit(_cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0]))
    u = _cross(n, t)
    out = []
    for k in range(3):
        a = 2.0 * math.pi * k / 3.0
        out.append([c0[c] + 2.0 * inradius * (math.cos(a) * t[c] + math.sin(a) * u[c]) for c in range(3)])
    return out


def plane_inradius(particles, velocity, duration, rmax):
    """How wide the triangle must be: the elements' spread, twenty radii and the wall's travel."""
    spread = max(max(p[c] for p in particles) - min(p[c] for p in particles) for c in "xyz")
    travel = duration * math.sqrt(sum(v * v for v in velocity))
    return spread + 20.0 * rmax + travel
