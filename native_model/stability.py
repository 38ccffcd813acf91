"""Stable time step of every contact type, dashpots included.

The integrator (``kernel/integrate.py``) is leapfrog with the dashpots fed the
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
stiffer: a block also gets the bound of the packed lattice (below), and ``dt: auto`` takes
AUTO_FRACTION of the smallest one-contact bound or AUTO_LATTICE_FRACTION of the lattice one.
"""
import functools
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
                          # | lattice (2D hex) | lattice_fcc (3D) assembly bounds
    k: float              # N/m
    c: float              # N s/m (inf allowed for the tension dashpot)
    m_eff: float          # kg
    zeta: float           # damping ratio c / (2 sqrt(k m)); for tension: eta_t / (2 sqrt(k_t m))
    dt_bound: float       # s

    def as_dict(self):
        return asdict(self)

    def describe(self):
        if self.kind == "lattice":
            return (f"packed hex lattice of {self.contact} contacts (six an element, k = max(k_n, k_t) = "
                    f"{self.k:g} N/m, eta_n={self.c:g} N s/m, m={self.m_eff:.3g} kg)")
        if self.kind == "lattice_fcc":
            return (f"packed FCC lattice of {self.contact} contacts (twelve a sphere, k = max(k_n, k_t) = "
                    f"{self.k:g} N/m, eta_n={self.c:g} N s/m, m={self.m_eff:.3g} kg)")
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
    return bisect_stable(unstable, lo, hi, tol)


def bisect_stable(unstable, lo, hi, tol):
    """The largest stable h in [lo, hi] (lo stable, hi unstable) to tol relative."""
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


def auto_dt(bounds):
    """What dt: auto takes: AUTO_FRACTION of each one-contact bound, AUTO_LATTICE_FRACTION of each
    lattice bound, the smallest of them."""
    return min((AUTO_LATTICE_FRACTION if b.kind.startswith("lattice") else AUTO_FRACTION) * b.dt_bound
               for b in bounds)


def limiting(bounds):
    return min(bounds, key=lambda b: b.dt_bound)


# --- the assembly ------------------------------------------------------------------------------
# One contact's bound is exact for one contact.  An element held by several is stiffer: a packed
# hex lattice of equal elements with Table 3's critically damped contacts blows up at about a
# fifth of the one-contact bound.  The assembly's bound is that of its normal modes: on the
# infinite hex lattice (six contacts an element, the densest packing of equal disks) the modes are
# plane waves, and for each wave vector q the step maps (x, v) of the element's three degrees of
# freedom (x, y, s = r theta; generalized masses m, m, I / r^2) by
#     A(q) = [[I - h^2 M^-1 K(q), h (I - h M^-1 C(q))], [-h M^-1 K(q), I - h M^-1 C(q)]],
# K(q) = sum over the six contacts of k_n (b_n b_n^T + b_n b_n'^T e^{i q.delta}) + k_s (...)_t,
# b_n = (-n, 0), b_n' = (n, 0), b_t = (t, 1), b_t' = (-t, 1) (C(q) likewise with the dashpots).
# The bound is the largest h with spectral radius <= 1 for every q of a 24 x 24 grid of the
# Brillouin zone (it holds the M and K points; with dashpots the extreme mode lies between them
# and a 12 x 12 grid overshoots by 3 %), by bisection.  A
# link stands in for the normal spring with max(k_n, k_t) (a stretched lattice); rolling springs
# keep their one-contact bound.  Measured on packed hex blocks with a fixed rim (tests/
# test_stability.py): the blow-up comes 1-3 % above this bound, for both element masses, with
# and without dashpots.

AUTO_LATTICE_FRACTION = 0.5   # dt: auto takes this fraction of the lattice bound (a poured packing
                              # can hold an element by more than six; the one-contact rule stays 0.3)
_ANG = np.radians(np.arange(0.0, 360.0, 60.0))
_N = np.stack([np.cos(_ANG), np.sin(_ANG)], 1)
_T = np.stack([-_N[:, 1], _N[:, 0]], 1)
_BN_I = np.concatenate([-_N, np.zeros((6, 1))], 1)
_BN_J = np.concatenate([_N, np.zeros((6, 1))], 1)
_BT_I = np.concatenate([_T, np.ones((6, 1))], 1)
_BT_J = np.concatenate([-_T, np.ones((6, 1))], 1)


def _lattice_matrices(kn, ks, m, I_over_r2, nq=24):
    """M^-1 K(q) of the hex lattice for every q of an nq x nq grid of the Brillouin zone, as an
    array (nq^2, 3, 3) (complex).  The lattice constant drops out: q.delta runs over the zone."""
    u = np.arange(nq) / nq
    uu, vv = np.meshgrid(u, u, indexing="ij")
    uu, vv = uu.ravel()[1:], vv.ravel()[1:]     # q = 0 left out: rigid translation, a double eigenvalue 1
    # neighbour c sits at a1 i_c + a2 j_c; its phase is 2 pi (u i_c + v j_c)
    ij = np.array([(1, 0), (0, 1), (-1, 1), (-1, 0), (0, -1), (1, -1)])
    phase = np.exp(2j * math.pi * (uu[:, None] * ij[:, 0] + vv[:, None] * ij[:, 1]))   # (Q, 6)
    own = kn * np.einsum("ca,cb->ab", _BN_I, _BN_I) + ks * np.einsum("ca,cb->ab", _BT_I, _BT_I)
    cross = (kn * np.einsum("ca,cb->cab", _BN_I, _BN_J) + ks * np.einsum("ca,cb->cab", _BT_I, _BT_J))
    K = own[None] + np.einsum("qc,cab->qab", phase, cross)
    minv = np.array([1.0 / m, 1.0 / m, 1.0 / I_over_r2])
    return minv[None, :, None] * K


@functools.lru_cache(maxsize=256)
def lattice_bound(kn, ks, cn, cs, m, I_over_r2, tol=1e-4):
    """Largest stable step of the packed hex lattice of equal elements (mass m, I / r^2) with these
    contacts: bisection on the largest spectral radius of A(q) over the zone (see above)."""
    return _bisect_lattice(_lattice_matrices(kn, ks, m, I_over_r2), _lattice_matrices(cn, cs, m, I_over_r2),
                           spring_dashpot_bound(kn, cn, m), tol)


def _bisect_lattice(MK, MC, hi, tol):
    """The largest h <= hi with the leapfrog map A(q) of every wave vector stable (bisection);
    hi: the one-contact bound (the lattice is never less strict than one contact)."""
    eye = np.broadcast_to(np.eye(MK.shape[-1]), MK.shape)

    def unstable(h):
        G = eye - h * MC
        A = np.block([[eye - h * h * MK, h * G], [-h * MK, G]])
        return np.abs(np.linalg.eigvals(A)).max() > 1.0 + 1e-7

    if not math.isfinite(hi):
        return math.inf
    return bisect_stable(unstable, 0.0, hi, tol)


# The 3D counterpart: the face-centred cubic lattice (12 contacts a sphere, the densest packing of
# equal spheres).  Six degrees of freedom a site, (u, s = r theta) with generalized masses m and
# I / r^2; a contact's normal row b_n = (n, 0), its two tangential rows b_t = (t, n x t) for the
# tangent plane's basis t (the contact point moves by u_i - u_j + (s_i + s_j) x n), the neighbour's
# (-n, 0) and (-t, n x t).  Neighbour c sits at integer multiples (i, j, k) of the primitive vectors
# (0, 1, 1)/2, (1, 0, 1)/2, (1, 1, 0)/2 of the cubic cell; its phase is 2 pi (u i + v j + w k) over
# an nq^3 grid of the zone.
_FCC = np.array([(a, b, 0) for a in (1, -1) for b in (1, -1)] + [(a, 0, b) for a in (1, -1) for b in (1, -1)]
                + [(0, a, b) for a in (1, -1) for b in (1, -1)], float)
_FCC_IJK = np.rint(np.linalg.solve(np.array([[0, 1, 1], [1, 0, 1], [1, 1, 0]], float).T, _FCC.T).T).astype(int)


def _fcc_rows():
    n = _FCC / np.linalg.norm(_FCC, axis=1)[:, None]
    ref = np.where(np.abs(n[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    t1 = np.cross(n, ref)
    t1 /= np.linalg.norm(t1, axis=1)[:, None]
    t2 = np.cross(n, t1)
    z = np.zeros_like(n)
    bn_i, bn_j = np.concatenate([n, z], 1), np.concatenate([-n, z], 1)
    bt_i = [np.concatenate([t, np.cross(n, t)], 1) for t in (t1, t2)]
    bt_j = [np.concatenate([-t, np.cross(n, t)], 1) for t in (t1, t2)]
    return bn_i, bn_j, bt_i, bt_j


def _fcc_matrices(kn, ks, m, I_over_r2, nq=12):
    """M^-1 K(q) of the FCC lattice for an nq^3 grid of the zone (q = 0 left out): (nq^3 - 1, 6, 6)."""
    bn_i, bn_j, bt_i, bt_j = _fcc_rows()
    u = np.arange(nq) / nq
    g = np.stack(np.meshgrid(u, u, u, indexing="ij"), -1).reshape(-1, 3)[1:]
    phase = np.exp(2j * math.pi * (g @ _FCC_IJK.T))                          # (Q, 12)
    own = kn * np.einsum("ca,cb->ab", bn_i, bn_i) + ks * sum(np.einsum("ca,cb->ab", b, b) for b in bt_i)
    cross = kn * np.einsum("ca,cb->cab", bn_i, bn_j) + ks * sum(
        np.einsum("ca,cb->cab", bi, bj) for bi, bj in zip(bt_i, bt_j))
    K = own[None] + np.einsum("qc,cab->qab", phase, cross)
    minv = np.array([1.0 / m] * 3 + [1.0 / I_over_r2] * 3)
    return minv[None, :, None] * K


@functools.lru_cache(maxsize=256)
def fcc_lattice_bound(kn, ks, cn, cs, m, I_over_r2, tol=1e-4):
    """Largest stable step of the FCC lattice of equal spheres with these contacts (as lattice_bound)."""
    return _bisect_lattice(_fcc_matrices(kn, ks, m, I_over_r2), _fcc_matrices(cn, cs, m, I_over_r2),
                           spring_dashpot_bound(kn, cn, m), tol)


def lattice_bounds(scene, P, mass, inertia):
    """The lattice bound of every element-element contact type of a block (ContactBound, kind
    "lattice"), each with the lightest free element of the two materials: the hex lattice's for a
    2D block, the FCC lattice's for a 3D one."""
    three_d = getattr(scene, "dimensions", 2) == 3
    bound, kind = (fcc_lattice_bound, "lattice_fcc") if three_d else (lattice_bound, "lattice")
    free = ~scene.fixed
    out = []
    names = list(scene.material_names)
    present = [k for k in range(len(names)) if (free & (scene.material == k)).any()]
    for a_pos, a in enumerate(present):
        for b in present[a_pos:]:
            sel = free & ((scene.material == a) | (scene.material == b))
            k = int(np.argmin(np.where(sel, mass, np.inf)))
            m, ir2 = float(mass[k]), float(inertia[k] / scene.r[k] ** 2)
            vals = P[a, b]
            if vals[KN] <= 0.0:
                continue
            kn = float(max(vals[KN], vals[KT]))
            h = bound(kn, float(vals[KS]), float(vals[ETA_N]), float(vals[ETA_S]), m, ir2)
            zeta = vals[ETA_N] / (2.0 * math.sqrt(kn * m))
            out.append(ContactBound(f"{names[a]}-{names[b]}", kind, kn, vals[ETA_N], m, zeta, h))
    return out
