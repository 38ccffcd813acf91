"""Intervals and verdicts for findings measured over a few packings.

Small samples (4-10 packings): Student's t interval of the mean, and of the mean of paired
differences (the same packing under both conditions), without SciPy.
"""
import math

import numpy as np

# two-sided 95 % quantiles t_{0.975, df} (df = 1 ... 30)
_T975 = (12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145,
         2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048,
         2.045, 2.042)


def t975(df):
    """Student's two-sided 95 % quantile for ``df`` degrees of freedom (df >= 1)."""
    if df < 1:
        raise ValueError("an interval needs at least two values")
    if df <= len(_T975):
        return _T975[int(df) - 1]
    return 1.959964 + 2.37 / df          # within 1e-3 of the exact quantile beyond df = 30


def line(x, y):
    """Least squares y = a x + b: (a, b, covariance of (a, b), residual degrees of freedom).  With two
    points the line is exact and the covariance unknown (nan)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    n = len(x)
    X = np.column_stack([x, np.ones(n)])
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    dof = n - 2
    if dof < 1:
        return float(coef[0]), float(coef[1]), np.full((2, 2), math.nan), dof
    s2 = float(np.sum((y - X @ coef) ** 2) / dof)
    return float(coef[0]), float(coef[1]), s2 * np.linalg.inv(X.T @ X), dof


def mean_ci(values):
    """(mean, half-width of the 95 % interval, n) of the finite values; half-width nan below 2."""
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], float)
    n = len(v)
    if n == 0:
        return float("nan"), float("nan"), 0
    if n == 1:
        return float(v[0]), float("nan"), 1
    return float(v.mean()), float(t975(n - 1) * v.std(ddof=1) / math.sqrt(n)), n


VERDICTS = ("reproduced", "not reproduced", "inconclusive")


def verdict(lo, hi, expect):
    """What an interval [lo, hi] of a - b (or of a - threshold) says about the claim a > b
    (``expect`` "greater") or a < b ("less"): reproduced when it lies on the claimed side of
    zero, not reproduced when it lies on the other, inconclusive when it holds zero."""
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return "inconclusive"
    if expect == "less":
        lo, hi = -hi, -lo
    elif expect != "greater":
        raise ValueError(f"expect must be greater or less, not {expect!r}")
    if lo > 0:
        return "reproduced"
    if hi < 0:
        return "not reproduced"
    return "inconclusive"


def paired(a, b, expect):
    """The claim a > b (or a < b) over paired samples (a_k, b_k on packing k): mean and
    interval of a, of b and of a - b, and the verdict of the difference's interval."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    ok = np.isfinite(a) & np.isfinite(b)
    ma, ha, _ = mean_ci(a[ok])
    mb, hb, _ = mean_ci(b[ok])
    md, hd, n = mean_ci(a[ok] - b[ok])
    return {"n": n, "a_mean": ma, "a_ci": ha, "b_mean": mb, "b_ci": hb, "diff_mean": md, "diff_ci": hd,
            "verdict": verdict(md - hd, md + hd, expect)}
