"""Stable time step of every contact type, dashpots included.

The integrator (``kernel.py``) is leapfrog with the dashpots fed the
displacement of the last step.  For one contact with effective mass m,
stiffness k and dashpot c the step maps (x_n, v_{n-1/2}) to
(x_{n+1}, v_{n+1/2}) by

    A = [[1 - h^2 k/m, h (1 - h c/m)],
         [   -h k/m  ,    1 - h c/m ]],

with trace 2 - a^2 - 2 zeta a and determinant 1 - 2 zeta a (a = omega h,
omega = sqrt(k/m), zeta = c / (2 sqrt(k m))).  Jury's conditions give the
bound

    h < (2 / omega) (sqrt(1 + zeta^2) - zeta),

2/omega without damping, about 2 m / c for a strongly overdamped dashpot
(which is why a stiff dashpot on a light element bounds dt).

The Maxwell tensile link (exact exponential update, a = exp(-h/tau)) maps
(v_{n-1/2}, f_{n-1}) to (v_{n+1/2}, f_n) by

    B = [[1 - (h/m) eta_t (1 - a), -(h/m) a],
         [      eta_t (1 - a)    ,     a   ]];

its bound is found by bisection on the spectral radius of B (2 sqrt(m/k_t)
for eta_t = inf, 2 m / eta_t when tau << h).

Effective masses: normal 1/m = 1/m_i + 1/m_j; tangential with rotation
1/m = 1/m_i + r_i^2/I_i + 1/m_j + r_j^2/I_j (a fixed element or a wall adds
nothing).  The lightest element of each material sets its contact types.
These are bounds for one contact; an element held by several contacts is
stiffer, so ``dt: auto`` takes ``AUTO_FRACTION`` of the smallest bound.
"""
import math
from dataclasses import asdict, dataclass

import numpy as np

from .params import ETA_N, ETA_S, ETA_T, KN, KR, KS, KT

AUTO_FRACTION = 0.3
WARN_FRACTION = 0.6


@dataclass
class ContactBound:
    contact: str          # e.g. "soil-soil", "soil-root(fixed)", "soil-wall"
    kind: str             # normal | tangential | tension | rolling (k in N m/rad, m_eff = I_eff in kg m^2)
    k: float              # N/m
    c: float              # N s/m (inf allowed for the tension dashpot)
    m_eff: float          # kg
    zeta: float           # damping ratio c / (2 sqrt(k m)); for tension: eta_t / (2 sqrt(k_t m))
    dt_bound: float       # s

    def as_dict(self):
        return asdict(self)

    def describe(self):
        if self.kind == "tension":
            term = "plain spring" if math.isinf(self.c) else f"eta_t={self.c:g} N s/m"
            return (f"{self.contact} tension link (k_t={self.k:g} N/m, {term}, "
                    f"m_eff={self.m_eff:.3g} kg)")
        why = ""
        if self.zeta > 1.0:
            why = ", overdamped: the dashpot bounds dt to about 2 m_eff/eta"
        return (f"{self.contact} {self.kind} contact (k={self.k:g} N/m, eta={self.c:g} N s/m, "
                f"m_eff={self.m_eff:.3g} kg, damping ratio {self.zeta:.3g}{why})")


def spring_dashpot_bound(k, c, m):
    """Largest stable h of one spring-dashpot contact under the kernel's integrator."""
    if k <= 0.0:
        return math.inf if c <= 0.0 else 2.0 * m / c
    omega = math.sqrt(k / m)
    zeta = c / (2.0 * math.sqrt(k * m))
    return 2.0 / omega * (math.sqrt(1.0 + zeta * zeta) - zeta)


def amplification_spring_dashpot(k, c, m, h):
    g = 1.0 - h * c / m
    return np.array([[1.0 - h * h * k / m, h * g], [-h * k / m, g]])


def amplification_maxwell(kt, eta_t, m, h):
    if math.isinf(eta_t):
        a, eta_1ma = 1.0, kt * h
    else:
        tau = eta_t / kt
        one_minus_a = -math.expm1(-h / tau)
        a, eta_1ma = 1.0 - one_minus_a, eta_t * one_minus_a
    return np.array([[1.0 - h / m * eta_1ma, -h / m * a], [eta_1ma, a]])


def spectral_radius(A):
    return float(np.max(np.abs(np.linalg.eigvals(A))))


def maxwell_bound(kt, eta_t, m, tol=1e-9):
    """Largest stable h of the Maxwell link (bisection on the spectral radius)."""
    if kt <= 0.0:
        return math.inf
    if math.isinf(eta_t):
        return 2.0 * math.sqrt(m / kt)
    h0 = 2.0 * math.sqrt(m / kt)
    unstable = lambda h: spectral_radius(amplification_maxwell(kt, eta_t, m, h)) > 1.0 + 1e-10
    lo, hi = 0.0, None
    for e in np.arange(-6.0, 6.01, 0.05):
        h = h0 * 10.0 ** e
        if unstable(h):
            hi = h
            break
        lo = h
    if hi is None:
        return math.inf
    while hi - lo > tol * hi:
        mid = 0.5 * (lo + hi)
        if unstable(mid):
            hi = mid
        else:
            lo = mid
    return lo


def _inverse_masses(scene, mass, inertia):
    """Per material: (max 1/m, max 1/m + r^2/I, max 1/I) over its free elements, and whether it has fixed ones."""
    out = {}
    free = ~scene.fixed
    for k, name in enumerate(scene.material_names):
        sel = scene.material == k
        if not sel.any():
            continue
        fsel = sel & free
        g_n = float(np.max(1.0 / mass[fsel])) if fsel.any() else None
        g_t = float(np.max(1.0 / mass[fsel] + scene.r[fsel] ** 2 / inertia[fsel])) if fsel.any() else None
        g_r = float(np.max(1.0 / inertia[fsel])) if fsel.any() else None
        out[name] = (g_n, g_t, g_r, bool((sel & scene.fixed).any()))
    return out


def _bounds_for(contact, vals, g_n, g_t, g_r, with_tension):
    m_n, m_t = 1.0 / g_n, 1.0 / g_t
    out = []
    if vals[KR] > 0.0:   # rolling spring on the relative rotation: k_r against 1/I = 1/I_i + 1/I_j
        out.append(ContactBound(contact, "rolling", vals[KR], 0.0, 1.0 / g_r, 0.0,
                                spring_dashpot_bound(vals[KR], 0.0, 1.0 / g_r)))
    for kind, k, c, m in (("normal", vals[KN], vals[ETA_N], m_n),
                          ("tangential", vals[KS], vals[ETA_S], m_t)):
        zeta = c / (2.0 * math.sqrt(k * m)) if k > 0 else math.inf
        out.append(ContactBound(contact, kind, k, c, m, zeta, spring_dashpot_bound(k, c, m)))
    if with_tension and vals[KT] > 0.0:
        k, c = vals[KT], vals[ETA_T]
        out.append(ContactBound(contact, "tension", k, c, m_n, c / (2.0 * math.sqrt(k * m_n)),
                                maxwell_bound(k, c, m_n)))
    return out


def contact_bounds(scene, P, PW, mass, inertia):
    """The stable-dt bound of every contact type the scene can form."""
    inv = _inverse_masses(scene, mass, inertia)
    idx = {m: k for k, m in enumerate(scene.material_names)}
    names = [m for m in scene.material_names if m in inv]
    out = []
    for a_pos, a in enumerate(names):
        ga_n, ga_t, ga_r, _ = inv[a]
        if ga_n is None:
            continue
        for b in names:
            gb_n, gb_t, gb_r, b_fixed = inv[b]
            vals = P[idx[a], idx[b]]
            if gb_n is not None and names.index(b) >= a_pos:
                out += _bounds_for(f"{a}-{b}", vals, ga_n + gb_n, ga_t + gb_t, ga_r + gb_r, True)
            if b_fixed:
                out += _bounds_for(f"{a}-{b}(fixed)", vals, ga_n, ga_t, ga_r, True)
        for w in scene.wall_materials():
            out += _bounds_for(f"{a}-{w}", PW[idx[a], idx[w]], ga_n, ga_t, ga_r, False)
    return out


def limiting(bounds):
    return min(bounds, key=lambda b: b.dt_bound)
