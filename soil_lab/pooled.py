"""The pooled fit of a calibration's lab runs: every biaxial peak of every run against its knobs.

A search reads each run on its own (phi and c from that run's 24 peaks on 8 packings a stress), and
at 8 packings a run's 95 % intervals are +-4 to +-8 deg: wider than a 2-deg tolerance, so a point
estimate within it can be luck (docs/sandy_loam.md).  The runs of one search share their packings
and differ in their knobs, so one model fitted to all their peaks at once,

    sigma1 = N(knobs) sigma3 + K(knobs),  log N, log K linear in (log k_t, log knob),

uses the 120-144 peaks a search makes instead of the last 24.  The Mohr-Coulomb line is
N = tan^2(45 + phi/2), K = 2 c tan(45 + phi/2), so the knobs that give a target (phi, c) solve two
linear equations; the interval of phi and c there comes from the fit's covariance (draws of its
parameters).  The runs at one springs' scale are pooled (the last's: a scale with fewer than three
different knob pairs cannot determine the fit)."""
import math

import numpy as np


def runs_of(record):
    """A record's lab runs with peaks: its history, and a verification that is not in it already (a
    search that steps on the pooled fit keeps its checks in the history)."""
    runs = list(record["history"])
    v = record.get("verification")
    if v and not any(h.get("role") == "check" for h in runs):
        runs.append(v)
    return runs


def _rows(runs, knob):
    out = []
    for h in runs:
        for t in h.get("tests", ()):
            out.append((math.log(h["kt"]), math.log(h[knob]), h["stiffness_scale"], t["sigma3_peak"], t["sigma1_peak"]))
    return np.array(out, float).reshape(-1, 5)


def fit_peaks(lkt, lknob, s3, s1):
    """Least squares of s1 = N s3 + K with log N, log K linear in the centred (log k_t, log knob).
    Returns (params (6,), covariance (6, 6), centres (2,))."""
    from scipy.optimize import least_squares
    centre = np.array([lkt.mean(), lknob.mean()])
    X = np.column_stack([np.ones(len(lkt)), lkt - centre[0], lknob - centre[1]])
    scale = max(float(np.abs(s1).mean()), 1.0)

    def residual(p):
        return (s1 - (np.exp(X @ p[:3]) * s3 + np.exp(X @ p[3:]))) / scale
    n0 = max(float(np.polyfit(s3, s1, 1)[0]), 1.01) if np.ptp(s3) > 0 else 3.0
    k0 = max(float(np.mean(s1 - n0 * s3)), 1e-3 * scale)
    r = least_squares(residual, np.array([math.log(n0), 0.0, 0.0, math.log(k0), 0.0, 0.0]))
    dof = max(len(s1) - 6, 1)
    cov = np.linalg.pinv(r.jac.T @ r.jac) * float((r.fun ** 2).sum()) / dof
    return r.x, cov, centre


def mohr_coulomb(p, lkt, lknob, centre):
    """(phi deg, c Pa) of the fitted line at the knobs (log k_t, log knob)."""
    x = np.array([1.0, lkt - centre[0], lknob - centre[1]])
    n = math.exp(x @ p[:3])
    k = math.exp(x @ p[3:])
    return math.degrees(2.0 * math.atan(math.sqrt(n)) - 0.5 * math.pi), k / (2.0 * math.sqrt(n))


def knobs_for(p, centre, phi_deg, c_pa):
    """(log k_t, log knob) where the fitted line is the target's."""
    t = math.tan(math.radians(45.0 + 0.5 * phi_deg))
    want = np.array([math.log(t * t) - p[0], math.log(2.0 * c_pa * t) - p[3]])
    A = np.array([[p[1], p[2]], [p[4], p[5]]])
    return np.linalg.solve(A, want) + centre


def pooled_fit(runs, knob, phi_deg, c_pa, stiffness=None, draws=4000, seed=1):
    """The pooled fit of lab runs (each with its knobs, springs' scale and tests' peaks) at the
    springs' scale ``stiffness`` (default the last run's): the knobs for the target (phi_deg, c_pa)
    and phi, c there with their 95 % intervals.  ValueError when the runs at that scale have fewer
    than three knob pairs."""
    R = _rows(runs, knob)
    s = (R[-1, 2] if len(R) else math.nan) if stiffness is None else float(stiffness)
    R = R[R[:, 2] == s]
    pairs = {(round(a, 9), round(b, 9)) for a, b in R[:, :2]}
    if len(pairs) < 3:
        raise ValueError(f"the runs at springs x {s:.4g} have {len(pairs)} knob pairs: three at least are needed")
    p, cov, centre = fit_peaks(R[:, 0], R[:, 1], R[:, 3], R[:, 4])
    x = knobs_for(p, centre, phi_deg, c_pa)
    rng = np.random.default_rng(seed)
    sample = np.array([mohr_coulomb(q, x[0], x[1], centre) for q in rng.multivariate_normal(p, cov, draws)])
    lo, hi = np.percentile(sample, [2.5, 97.5], axis=0)
    return {"knob": knob, "stiffness_scale": float(s), "tests": int(len(R)), "runs": len(pairs),
            "kt": float(math.exp(x[0])), knob: float(math.exp(x[1])),
            "friction_angle_deg": {"value": float(phi_deg), "ci95": [float(lo[0]), float(hi[0])]},
            "cohesion_pa": {"value": float(c_pa), "ci95": [float(lo[1]), float(hi[1])]},
            "sensitivities": {"dlogN_dlogkt": float(p[1]), f"dlogN_dlog{knob}": float(p[2]),
                              "dlogK_dlogkt": float(p[4]), f"dlogK_dlog{knob}": float(p[5])},
            "inside_extent": bool(R[:, 0].min() <= x[0] <= R[:, 0].max() and R[:, 1].min() <= x[1] <= R[:, 1].max())}


def pooled(record, phi_deg=None, c_pa=None, draws=4000, seed=1):
    """The pooled fit of a calibration record at its last springs' scale: the knobs for the target
    (the record's unless given) and phi, c there with their 95 % intervals."""
    phi_deg = record["target"]["friction_angle_deg"] if phi_deg is None else phi_deg
    c_pa = record["target"]["cohesion_pa"] if c_pa is None else c_pa
    return pooled_fit(runs_of(record), record["knobs"][-1], phi_deg, c_pa, draws=draws, seed=seed)


def pooled_line(out):
    """One line of what the pooled fit says."""
    k = out["knob"]
    phi, c = out["friction_angle_deg"], out["cohesion_pa"]
    where = "inside the runs' range" if out["inside_extent"] else "outside the runs' range: an extrapolation"
    return (f"pooled fit of {out['tests']} peaks ({out['runs']} knob pairs, springs x {out['stiffness_scale']:.4g}): "
            f"the target at kt {out['kt']:.5g} N/m, {k} {out[k]:.4g} ({where}); there phi "
            f"[{phi['ci95'][0]:.1f}, {phi['ci95'][1]:.1f}] deg, c [{c['ci95'][0]:.0f}, {c['ci95'][1]:.0f}] Pa (95 %)")
