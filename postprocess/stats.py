"""Intervals and verdicts for findings measured over a few packings.

Small samples (4-10 packings): Student's t interval of the mean, and of the mean of paired
differences (the same packing under both conditions); for a table of claims the two-sided p-value of
each, Holm's step-down correction over the table, and the packings a claim would need (the power of
the paired t test, SciPy's t and noncentral t distributions).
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
    sd = float(np.std(a[ok] - b[ok], ddof=1)) if n >= 2 else float("nan")
    return {"n": n, "a_mean": ma, "a_ci": ha, "b_mean": mb, "b_ci": hb, "diff_mean": md, "diff_ci": hd,
            "diff_sd": sd, "p": p_value(a[ok] - b[ok]), "verdict": verdict(md - hd, md + hd, expect)}


def p_value(diffs):
    """Two-sided p-value of the paired t test of mean(diffs) = 0 (the 95 % interval of ``mean_ci``
    excludes 0 exactly when p < 0.05); nan below 2 finite values, 0 for a spread-free nonzero mean."""
    from scipy import stats as st
    v = np.asarray([x for x in diffs if x is not None and math.isfinite(x)], float)
    n = len(v)
    if n < 2:
        return float("nan")
    sd = float(v.std(ddof=1))
    if sd == 0.0:
        return 0.0 if v.mean() != 0.0 else 1.0
    t = float(v.mean()) / (sd / math.sqrt(n))
    return float(2.0 * st.t.sf(abs(t), n - 1))


def holm(pvalues):
    """Holm's step-down adjusted p-values of a family of tests (nan stays nan and is not counted):
    the k-th smallest of m p-values times (m - k + 1), made monotone, capped at 1.  A claim holds at
    family-wise level alpha when its adjusted p-value is below alpha."""
    p = np.asarray(pvalues, float)
    ok = np.flatnonzero(np.isfinite(p))
    out = np.full(len(p), np.nan)
    m = len(ok)
    running = 0.0
    for rank, k in enumerate(ok[np.argsort(p[ok], kind="stable")]):
        running = max(running, min(1.0, (m - rank) * p[k]))
        out[k] = running
    return out


def verdict_at(diff_mean, p, expect, alpha=0.05):
    """The verdict of a claim a > b (or a < b) from its mean difference and a (possibly adjusted)
    two-sided p-value: reproduced or not reproduced (the mean on the other side) when p < alpha,
    inconclusive otherwise."""
    if not (math.isfinite(p) and math.isfinite(diff_mean)) or p >= alpha:
        return "inconclusive"
    if expect not in ("greater", "less"):
        raise ValueError(f"expect must be greater or less, not {expect!r}")
    on_side = diff_mean > 0 if expect == "greater" else diff_mean < 0
    return "reproduced" if on_side else "not reproduced"


def packings_needed(diff_mean, diff_sd, alpha=0.05, power=0.8, n_max=1000):
    """The smallest number of packings at which a two-sided paired t test at level ``alpha`` finds a
    mean difference ``diff_mean`` with spread ``diff_sd`` (the observed ones) with probability
    ``power`` (noncentral t); nan without a spread or an effect, n_max + 1 beyond n_max."""
    from scipy import stats as st
    if not (math.isfinite(diff_mean) and math.isfinite(diff_sd)) or diff_sd <= 0 or diff_mean == 0:
        return float("nan")
    d = abs(diff_mean) / diff_sd
    for n in range(2, n_max + 1):
        df = n - 1
        tc = st.t.isf(alpha / 2.0, df)
        nc = d * math.sqrt(n)
        if st.nct.sf(tc, df, nc) + st.nct.cdf(-tc, df, nc) >= power:
            return n
    return n_max + 1
