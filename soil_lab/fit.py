"""What the lab reads off its curves, with the uncertainty of each reading.

Every value is a dict {value, std_error, ci95: [lo, hi], n, from}: the 95 % interval is Student's t
on the fit's residual degrees of freedom (a line through n points: n - 2; a mean of n: n - 1), so
three points give an honest, wide interval rather than a false narrow one.
"""
import math

import numpy as np

from postprocess.analysis import smooth  # noqa: F401  (also fit.smooth for the lab)
from postprocess.stats import line, t975  # noqa: F401  (line: also fit.line for the lab)


def value(v, se, dof, source, n):
    """One reading with its 95 % interval (nan when the degrees of freedom are too few)."""
    half = t975(dof) * se if dof >= 1 and math.isfinite(se) else math.nan
    return {"value": float(v), "std_error": float(se), "ci95": [float(v - half), float(v + half)],
            "n": int(n), "from": source}


def shown(v, fmt, unit=""):
    """A reading as text: its value, the unit, its 95 % interval in brackets (left out when it is
    not finite), e.g. ``27.0 deg [20.5, 33.5]``."""
    lo, hi = v["ci95"]
    u = f" {unit}" if unit else ""
    return f"{v['value']:{fmt}}{u}" + (f" [{lo:{fmt}}, {hi:{fmt}}]" if math.isfinite(lo) and math.isfinite(hi) else "")


def mean_value(xs, source):
    x = np.asarray(xs, float)
    n = len(x)
    se = float(x.std(ddof=1) / math.sqrt(n)) if n > 1 else math.nan
    return value(float(x.mean()), se, n - 1, source, n)


def phi_c(A, B):
    """(phi rad, c) of the Mohr-Coulomb line sigma1 = A sigma3 + B: A = (1 + sin phi) / (1 - sin phi),
    B = 2 c sqrt(A)."""
    s = (A - 1.0) / (A + 1.0)
    return math.asin(max(-1.0, min(1.0, s))), B / (2.0 * math.sqrt(A))


def mohr_coulomb(sigma3, sigma1, source):
    """Friction angle (deg) and cohesion (Pa) from peak (sigma3, sigma1) pairs:
    sigma1 = A sigma3 + B, A = (1 + sin phi) / (1 - sin phi), B = 2 c sqrt(A); errors by the delta
    method from the line's covariance."""
    A, B, cov, dof = line(sigma3, sigma1)
    n = len(sigma3)
    if A <= 0:
        raise ValueError(f"the peak stresses fall with the confining stress (slope {A:.3g}): no Mohr-Coulomb line")
    s = (A - 1.0) / (A + 1.0)
    phi, c = phi_c(A, B)
    dphi = np.array([2.0 / ((A + 1.0) ** 2 * math.sqrt(max(1e-300, 1.0 - s * s))), 0.0])
    dc = np.array([-B / (4.0 * A ** 1.5), 1.0 / (2.0 * math.sqrt(A))])
    se_phi = math.sqrt(float(dphi @ cov @ dphi)) if dof >= 1 else math.nan
    se_c = math.sqrt(float(dc @ cov @ dc)) if dof >= 1 else math.nan
    return (value(math.degrees(phi), math.degrees(se_phi), dof, source, n), value(c, se_c, dof, source, n),
            {"slope": A, "intercept": B})


def no_line(source, n, why):
    """A reading that cannot be made (nan value and interval), with the reason in its ``from``."""
    return {"value": math.nan, "std_error": math.nan, "ci95": [math.nan, math.nan], "n": int(n),
            "from": f"{source}: {why}"}


def mohr_coulomb_or_none(sigma3, sigma1, source):
    """``mohr_coulomb``, or two ``no_line`` readings when the stresses give no line (sigma1 falling
    with sigma3: a lattice whose links, not friction, set the strength, or a residual state not yet
    reached)."""
    try:
        return mohr_coulomb(sigma3, sigma1, source)
    except ValueError as exc:
        bad = no_line(source, len(sigma3), str(exc))
        return bad, dict(bad), None


def through_origin(x, y):
    """Least squares y = a x: (a, its standard error, residual degrees of freedom)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    a = float(x @ y / (x @ x))
    dof = len(x) - 1
    se = math.sqrt(float(np.sum((y - a * x) ** 2)) / dof / float(x @ x)) if dof >= 1 else math.nan
    return a, se, dof


def mohr_coulomb_c0(sigma3, sigma1, source):
    """The friction angle (deg) of the Mohr-Coulomb line held through the origin (c = 0): the
    secant angle over the stresses tested, for a material that carries no tension."""
    A, se, dof = through_origin(sigma3, sigma1)
    s = (A - 1.0) / (A + 1.0)
    dphi = 2.0 / ((A + 1.0) ** 2 * math.sqrt(max(1e-300, 1.0 - s * s)))
    return value(math.degrees(math.asin(max(-1.0, min(1.0, s)))), math.degrees(dphi * se), dof, source, len(sigma3))


def coulomb_c0(sigma_n, tau, source):
    """tan(delta) = tau / sigma_n held through the origin (no adhesion): delta (deg)."""
    a, se, dof = through_origin(sigma_n, tau)
    return value(math.degrees(math.atan(a)), math.degrees(se / (1.0 + a * a)), dof, source, len(sigma_n))


def coulomb(sigma_n, tau, source):
    """tau = c_a + sigma_n tan(delta): angle (deg) and adhesion (Pa) with their errors."""
    a, b, cov, dof = line(sigma_n, tau)
    n = len(sigma_n)
    se_a = math.sqrt(cov[0, 0]) if dof >= 1 else math.nan
    se_b = math.sqrt(cov[1, 1]) if dof >= 1 else math.nan
    delta = math.degrees(math.atan(a))
    se_d = math.degrees(se_a / (1.0 + a * a)) if dof >= 1 else math.nan
    return value(delta, se_d, dof, source, n), value(b, se_b, dof, source, n)


def peak(rows, key="q", window=5):
    """Index of the peak of the smoothed ``key`` column."""
    return int(np.argmax(smooth([r[key] for r in rows], window)))


def secant_modulus(strain, q):
    """E50: the secant modulus (Pa) at half the peak deviator, the strain interpolated."""
    strain, q = np.asarray(strain, float), np.asarray(q, float)
    k = int(np.argmax(q))
    half = 0.5 * q[k]
    j = int(np.argmax(q[:k + 1] >= half))
    if j == 0:
        e = strain[0] * half / q[0] if q[0] > 0 else math.nan
    else:
        w = (half - q[j - 1]) / (q[j] - q[j - 1])
        e = strain[j - 1] + w * (strain[j] - strain[j - 1])
    return half / e if e > 0 else math.nan
