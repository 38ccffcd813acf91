"""The fundamental earthmoving equation for a wide blade (Reece 1964; McKyes & Ali 1977; the
two-dimensional wedge of McKyes 1985, ch. 4), with which the DEM's draft is compared.

A straight blade of rake angle alpha (from the horizontal, in the direction of travel; 90 deg: a
vertical blade) cuts at depth d.  The soil fails along a plane from the tip at angle beta to the
horizontal; the wedge between the blade and that plane is in limiting equilibrium:

    P = (gamma d^2 N_gamma + c d N_c + q d N_q + c_a d N_ca) w

    D = cos(alpha + delta) + sin(alpha + delta) cot(beta + phi)
    N_gamma = (cot alpha + cot beta) / (2 D)        N_c  = (1 + cot beta cot(beta + phi)) / D
    N_q     = (cot alpha + cot beta) / D            N_ca = (1 - cot alpha cot(beta + phi)) / D

P acts at delta to the blade's normal; beta is the angle that makes P least (the failure the soil
takes); the draft is the horizontal part, H = P sin(alpha + delta) + c_a d w cot alpha.  phi and c:
the soil's friction angle and cohesion; delta, c_a: soil-blade friction angle and adhesion; gamma:
the unit weight (bulk density x g); q: a surcharge; w: the blade's width, here the model's
out-of-plane depth (the lab's stresses are per that depth, so H is in the DEM draft's N).
Rankine's passive wedge is the check: alpha = 90 deg, delta = c = c_a = 0 gives
N_gamma = K_p / 2, K_p = tan^2(45 deg + phi / 2), at beta = 45 deg - phi / 2.
"""
import math

import numpy as np


def factors(alpha, beta, phi, delta):
    """(N_gamma, N_c, N_q, N_ca) for the angles in radians."""
    cot = lambda x: math.cos(x) / math.sin(x)  # noqa: E731
    D = math.cos(alpha + delta) + math.sin(alpha + delta) * cot(beta + phi)
    if not D > 0:
        return (math.inf,) * 4
    ca, cb, cbp = cot(alpha), cot(beta), cot(beta + phi)
    return ((ca + cb) / (2.0 * D), (1.0 + cb * cbp) / D, (ca + cb) / D, (1.0 - ca * cbp) / D)


BETAS = np.radians(np.linspace(1.0, 89.0, 1761))      # the failure planes tried, 0.05 deg apart


def blade_force(depth, gamma, phi_deg, c, delta_deg, c_a=0.0, q=0.0, alpha_deg=90.0, width=1.0):
    """Least wedge force over beta: {P, draft, vertical, beta_deg, N_gamma, N_c, N_q, N_ca} (N)."""
    alpha, phi, delta = (math.radians(x) for x in (alpha_deg, phi_deg, delta_deg))
    best = None
    for beta in BETAS:
        if beta + phi >= math.pi:
            continue
        n = factors(alpha, beta, phi, delta)
        P = (gamma * depth ** 2 * n[0] + c * depth * n[1] + q * depth * n[2] + c_a * depth * n[3]) * width
        if math.isfinite(P) and P > 0 and (best is None or P < best[0]):
            best = (P, beta, n)
    if best is None:
        return None
    P, beta, n = best
    cot_a = math.cos(alpha) / math.sin(alpha)
    draft = P * math.sin(alpha + delta) + c_a * depth * width * cot_a
    vertical = P * math.cos(alpha + delta) - c_a * depth * width
    return {"P": P, "draft": draft, "vertical": vertical, "beta_deg": math.degrees(beta),
            "N_gamma": n[0], "N_c": n[1], "N_q": n[2], "N_ca": n[3]}


def drafts(depth, gamma, phi_deg, c, delta_deg, c_a, alpha_deg=90.0, width=1.0):
    """blade_force's draft (N) for arrays of readings at once (one per draw), the same planes tried:
    NumPy over draws x planes; nan where no plane gives a positive force."""
    alpha = math.radians(alpha_deg)
    phi, delta = np.radians(np.asarray(phi_deg, float))[:, None], np.radians(np.asarray(delta_deg, float))[:, None]
    gamma, c, c_a = (np.asarray(v, float)[:, None] for v in (gamma, c, c_a))
    beta = BETAS[None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        cbp = 1.0 / np.tan(beta + phi)
        D = np.cos(alpha + delta) + np.sin(alpha + delta) * cbp
        ca, cb = math.cos(alpha) / math.sin(alpha), 1.0 / np.tan(beta)
        P = (gamma * depth ** 2 * (ca + cb) / (2.0 * D) + c * depth * (1.0 + cb * cbp) / D
             + c_a * depth * (1.0 - ca * cbp) / D) * width
        P = np.where((beta + phi < math.pi) & (D > 0) & np.isfinite(P) & (P > 0), P, np.inf)
    best = P.min(axis=1)
    draft = best * np.sin(alpha + delta[:, 0]) + c_a[:, 0] * depth * width * ca
    return np.where(np.isfinite(best), draft, np.nan)


def _stratified(rng, tests, key):
    """A bootstrap resample of tests: within each value of ``key`` (the stress a test was run at),
    as many drawn with replacement as there were, so every resample keeps the stresses tested."""
    out = []
    groups = {}
    for t in tests:
        groups.setdefault(t[key], []).append(t)
    for g in groups.values():
        out += [g[k] for k in rng.integers(0, len(g), len(g))]
    return out


def _fit(x, y, through_origin):
    """Least-squares slope and intercept of y on x (intercept 0 when held through the origin)."""
    from .fit import line, through_origin as origin_line
    return (origin_line(x, y)[0], 0.0) if through_origin else line(x, y)[:2]


def _mc_line(tests, through_origin):
    """(phi deg, c Pa) of the Mohr-Coulomb line through the tests' peaks (c = 0 held through 0)."""
    from .fit import phi_c
    A, B = _fit(np.array([t["sigma3_peak"] for t in tests]), np.array([t["sigma1_peak"] for t in tests]),
                through_origin)
    if not A > 0:
        return math.nan, math.nan
    phi, c = phi_c(A, B)
    return math.degrees(phi), c


def _coulomb_line(tests, through_origin):
    """(delta deg, c_a Pa) of tau = c_a + sigma_n tan(delta) through the interface tests."""
    a, b = _fit(np.array([t["sigma_n"] for t in tests]), np.array([t["tau"] for t in tests]), through_origin)
    return math.degrees(math.atan(a)), b


def reading_draws(lab, draws=1000, seed=0):
    """Joint draws of the readings the equation takes, by a stratified bootstrap over the lab's tests:
    the biaxial tests resampled within each confining stress and the Mohr-Coulomb line refitted (phi
    and c together: they are fitted together and anticorrelated), the interface tests likewise within
    each normal stress (delta and c_a), the bulk density with the biaxial resample.  A soil without
    links takes the lines through the origin (c = c_a = 0).  Negative c, c_a are held at 0 and the
    angles within [0, 89] deg, as the point estimate is.  Returns {phi_deg, c, delta_deg, c_a,
    bulk_density}: arrays of ``draws``."""
    rng = np.random.default_rng(seed)
    rate = lab["plan"]["rate"]
    biax = [t for t in lab["tests"]["biaxial"] if t["rate"] == rate]
    inter = lab["tests"]["interface"]
    c0 = not lab["links"]
    out = {k: np.empty(draws) for k in ("phi_deg", "c", "delta_deg", "c_a", "bulk_density")}
    for k in range(draws):
        b = _stratified(rng, biax, "pressure")
        phi, c = _mc_line(b, c0)
        delta, c_a = _coulomb_line(_stratified(rng, inter, "pressure"), c0)
        out["phi_deg"][k], out["c"][k] = min(max(phi, 0.0), 89.0), max(c, 0.0)
        out["delta_deg"][k], out["c_a"][k] = min(max(delta, 0.0), 89.0), max(c_a, 0.0)
        out["bulk_density"][k] = float(np.mean([t["bulk_density"] for t in b]))
    return out


def theory_drafts(lab, g, depth, draws):
    """The equation's draft (N) at ``depth`` for each joint draw of the readings (``reading_draws``),
    the nan draws (no wedge fits) left out."""
    d = drafts(depth, draws["bulk_density"] * g, draws["phi_deg"], draws["c"], draws["delta_deg"], draws["c_a"],
               width=lab["depth_m"])
    return d[np.isfinite(d)]


def draft_band(lab, g, depth, draws, level=0.95):
    """The equation's draft (N) at ``depth`` over joint draws of the readings (``reading_draws``): the
    (lo, hi) of the central ``level`` of the drafts they give (nan draws, where no wedge fits, left out)."""
    return central(theory_drafts(lab, g, depth, draws), level)


def central(values, level=0.95):
    """(lo, hi) of the central ``level`` of ``values`` (nan, nan for none)."""
    if not len(values):
        return math.nan, math.nan
    lo, hi = np.quantile(values, [(1.0 - level) / 2.0, (1.0 + level) / 2.0])
    return float(lo), float(hi)


def ratio_interval(dem, theory, level=0.95, seed=0):
    """The interval of (the DEM's mean draft) / (the equation's draft): the DEM's mean drawn from its
    Student t over the packings ``dem`` (mean, s / sqrt(n), n - 1 degrees of freedom), each draw
    paired with one of the equation's ``theory`` drafts (its joint draws of the lab's readings; the
    two are independent: other samples, other runs); the central ``level`` of the ratios."""
    dem = np.asarray([x for x in dem if math.isfinite(x)], float)
    theory = np.asarray(theory, float)
    if len(dem) < 2 or not len(theory):
        return math.nan, math.nan
    rng = np.random.default_rng(seed)
    means = dem.mean() + dem.std(ddof=1) / math.sqrt(len(dem)) * rng.standard_t(len(dem) - 1, len(theory))
    return central(means / theory, level)


def depth_exponent(depths, drafts):
    """Least-squares exponent b of draft = a depth^b (log-log line): (b, its standard error)."""
    from .fit import line
    b, _, cov, dof = line(np.log(np.asarray(depths, float)), np.log(np.asarray(drafts, float)))
    return b, (math.sqrt(cov[0, 0]) if dof >= 1 else math.nan)
