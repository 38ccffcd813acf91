"""Contact parameters of material pairs: one written-down mixing rule, overridable.

Element-element contacts of materials A and B (A may equal B):

* springs k_n, k_s, k_t and dashpots eta_n, eta_s, eta_t: the harmonic mean
  2 a b / (a + b): each element contributes half of a spring (or dashpot) in
  series, so equal materials keep their own value, and a material without
  tension (k_t = 0) gives a pair without tension;
* friction mu: the smaller of the two (the weaker surface slides, as YADE's
  min of friction angles);
* c_d: the arithmetic mean;
* ft_max and fs_max: the smaller of the two;
* rolling resistance: k_r the harmonic mean, mu_r the smaller.

Element-wall contacts take the wall material's k_n, k_s, eta_n, eta_s, mu,
and carry no tension.  Either kind is overridden per pair with
``pairs: [{materials: [A, B], kn: ..., ...}]`` in the scene.
"""
import math

import numpy as np

from .params import CD, ETA_N, ETA_S, ETA_T, FS_MAX, FT_MAX, KN, KR, KS, KT, MU, MU_R, NAMES, NPARAM

DEFAULTS = {"kt": 0.0, "eta_t": math.inf, "cd": 0.0, "ft_max": math.inf, "kr": 0.0, "mu_r": 0.0}


def _harmonic(a, b):
    if a == 0.0 or b == 0.0:
        return 0.0
    if math.isinf(a) and math.isinf(b):
        return math.inf
    if math.isinf(a):
        return 2.0 * b
    if math.isinf(b):
        return 2.0 * a
    return 2.0 * a * b / (a + b)


def own_values(mat):
    """A material's full parameter vector (defaults filled in)."""
    v = np.empty(NPARAM)
    for c, name in enumerate(NAMES):
        v[c] = float(mat.get(name, DEFAULTS.get(name, 0.0)))
    return v


def mix(a, b):
    """Parameter vector of an element-element contact of materials a and b."""
    va, vb = own_values(a), own_values(b)
    out = np.empty(NPARAM)
    for c in (KN, KS, ETA_N, ETA_S, KT, ETA_T, KR):
        out[c] = _harmonic(va[c], vb[c])
    out[MU] = min(va[MU], vb[MU])
    out[MU_R] = min(va[MU_R], vb[MU_R])
    out[CD] = 0.5 * (va[CD] + vb[CD])
    out[FT_MAX] = min(va[FT_MAX], vb[FT_MAX])
    out[FS_MAX] = min(va[FS_MAX], vb[FS_MAX])
    if out[KT] == 0.0:
        out[CD] = 0.0
        out[ETA_T] = math.inf
        out[FT_MAX] = math.inf
        out[FS_MAX] = 0.0
    return out


def wall_values(wall):
    """Parameter vector of an element-wall contact: the wall's values, no tension."""
    out = own_values(wall)
    out[KT] = 0.0
    out[CD] = 0.0
    out[ETA_T] = math.inf
    out[FT_MAX] = math.inf
    out[FS_MAX] = 0.0
    return out


def pair_tables(materials, names, overrides):
    """(P, PW): parameter tables [mat_i, mat_j, column] for element-element and
    element-wall contacts.  ``overrides`` is a list of ((A, B), {key: value})."""
    n = len(names)
    P = np.zeros((n, n, NPARAM))
    PW = np.zeros((n, n, NPARAM))
    for a in range(n):
        for b in range(n):
            P[a, b] = mix(materials[names[a]], materials[names[b]])
            PW[a, b] = wall_values(materials[names[b]])
    index = {m: k for k, m in enumerate(names)}
    for (ma, mb), values in overrides:
        a, b = index[ma], index[mb]
        for key, val in values.items():
            c = NAMES.index(key)
            P[a, b, c] = P[b, a, c] = val
            PW[a, b, c] = PW[b, a, c] = val
    return P, PW
