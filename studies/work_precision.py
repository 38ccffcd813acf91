"""Work-precision study: error against the engine's own stepping time over a dt sweep.

The verification scenes have an analytic answer (scenes/verification/expected.yaml), but one run
per dt measures little: a contact starts and ends at a random phase within a step, and the error
that phase makes is O(dt) with a random sign and size (docs/pipeline.md measured a 10-20x band of
single-run errors at one dt). So a variant carries ``replicas`` copies of the scene, copy k shifted
back along its velocity by u_k |v| tau (u_k = frac(k phi), tau the largest dt of the sweep): the
same physical problem at every dt, its contact at an equidistributed phase of each step. The error
of a measure is the median over the copies.

Scene variants (:func:`variant`), measures of a finished run (:func:`measure`), the regimes and
the observed order of a sweep (:func:`classify`), the cost to reach an error (:func:`cost_to_reach`):
small functions of explicit inputs; workflow/scripts/work_precision.py puts them together.
"""
import copy
import math

import numpy as np

from postprocess.stats import line, t975

GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
MEASURES = ("vx", "vy", "omega", "dx")
REGIMES = ("asymptotic", "plateau", "stalled", "diverging", "unstable", "exact")


def phases(n):
    """n start phases in [0, 1), equidistributed (golden-ratio sequence, first 0)."""
    return [(k * GOLDEN) % 1.0 for k in range(n)]


def _extent(scene):
    ys = [p["y"] for p in scene["particles"]] + [w[e][1] for w in scene.get("walls", []) for e in ("from", "to")]
    r = max(p["r"] for p in scene["particles"])
    return min(ys) - r, max(ys) + r, r


def replicate(scene, n, tau):
    """The scene with n copies of its particles and walls, copy k stacked 1 pitch above copy k - 1
    and its moving particles moved back along their velocity by u_k |v| tau, so that their contacts
    start u_k tau later. The pitch leaves 20 radii plus any travel in the scene's duration between
    copies. Copy k's element j is element k m + j (m particles per copy)."""
    if scene.get("block") or not scene.get("particles"):
        raise ValueError("replicate: a scene of listed particles (no block) is needed")
    tau = float(tau)
    lo, hi, r = _extent(scene)
    T = float(scene["time"]["duration"])
    g = math.hypot(*scene.get("gravity", (0.0, 0.0)))
    vmax = max(math.hypot(p.get("vx", 0.0), p.get("vy", 0.0)) for p in scene["particles"])
    pitch = (hi - lo) + 20.0 * r + 2.0 * (vmax * T + 0.5 * g * T * T)
    out = copy.deepcopy(scene)
    out["particles"], out["walls"] = [], []
    for k, u in enumerate(phases(n)):
        dy = k * pitch
        for p in scene["particles"]:
            q = dict(p, y=float(p["y"] + dy))
            if not p.get("fixed"):
                q["x"] = float(p["x"] - u * tau * p.get("vx", 0.0))
                q["y"] = float(q["y"] - u * tau * p.get("vy", 0.0))
            out["particles"].append(q)
        for w in scene.get("walls", []):
            out["walls"].append(dict(w, **{"from": [w["from"][0], float(w["from"][1] + dy)],
                                           "to": [w["to"][0], float(w["to"][1] + dy)]}))
    return out


def variant(scene, fraction, bound, replicas, tau, name, duration=None):
    """A copy of ``scene`` with dt = fraction x bound and ``replicas`` phase copies (tau: the largest
    dt of the sweep), ending at ``duration`` (s) if given (a state while it still moves: a scene that
    comes to rest has nothing left for dt to change); rows every 1/20 of the run at most, never finer
    than a step."""
    if duration is not None:
        scene = dict(scene, time=dict(scene["time"], duration=float(duration)))
    out = replicate(scene, replicas, tau)
    dt = float(fraction) * float(bound)
    T = float(scene["time"]["duration"])
    out["time"] = dict(out["time"], dt=dt)
    out["output"] = dict(out.get("output", {}), every=float(max(dt, min(float(scene["output"]["every"]), T / 20.0))))
    out["name"] = name
    return out


def scales(scene):
    """The size an error is measured against: the first element's initial speed (m/s) for vx and vy,
    that speed over its radius (rad/s) for omega, that speed times the duration (m) for dx."""
    p = scene["particles"][0]
    v = math.hypot(p.get("vx", 0.0), p.get("vy", 0.0)) or 1.0
    return {"vx": v, "vy": v, "omega": v / p["r"], "dx": v * float(scene["time"]["duration"])}


def values(final, variant_scene, replicas):
    """Per copy, the first element's final vx, vy, omega and its displacement dx along x (m) since
    the start: {measure: array of ``replicas``}."""
    final = final.sort_values("id")
    m = len(variant_scene["particles"]) // replicas
    first = final.iloc[::m].iloc[:replicas]
    x0 = np.array([p["x"] for p in variant_scene["particles"][::m][:replicas]], float)
    out = {q: first[q].to_numpy(float) for q in ("vx", "vy", "omega")}
    out["dx"] = first["x"].to_numpy(float) - x0
    return out


def errors(value, exact, scale):
    """Median over the copies of |value - exact| / scale; exact is a number (the analytic answer)
    or an array per copy (a reference run of the same copies)."""
    return float(np.median(np.abs(np.asarray(value, float) - np.asarray(exact, float)))) / scale


def line_fit(x, y):
    """Least-squares slope of y on x with the half-width of its 95 % interval (nan below 3 points)."""
    if len(x) < 2:
        return float("nan"), float("nan")
    slope, _, cov, dof = line(x, y)
    return slope, (float(t975(dof) * math.sqrt(cov[0, 0])) if dof >= 1 else float("nan"))


def classify(dt, error, ok, floor=0.0, cause_size=None, exact_level=1e-12, flat=0.75, plateau_margin=3.0,
             grow=1.5, cause_factor=3.0):
    """Regime of each point of one sweep (one scene, engine and measure), and the observed order.

    unstable: the run failed or blew up (ok False, or a non-finite error).
    exact: error at round-off (below exact_level): nothing to converge.
    diverging: the error grows as dt shrinks: above ``grow`` x the smallest error of the coarser
      points and above plateau_margin x ``floor`` (the reference's own error); when no point before
      the growth converged (the coarsest is the smallest), the coarsest is diverging too.
    plateau: the error stops falling for a reason of known size: within plateau_margin x ``floor``
      (the reference's own error), or where the finest two points agree with each other (their ratio
      within 1/flat either way) and their mean with ``cause_size`` (the named cause's size, within a
      factor ``cause_factor``): then every point below plateau_margin x that mean.
    stalled: the finest two points agree but no named cause of their size explains them (no
      cause_size, or one of another size): the points below plateau_margin x their mean.
    asymptotic: the rest; the observed order is the least-squares slope of log error on log dt over
      them, with its 95 % interval (at least 3 points, else nan).
    Returns (regimes, order, order_ci95, plateau_level); plateau_level is the level the plateau or the
    stall was judged at (0 where there is none)."""
    dt, error = np.asarray(dt, float), np.asarray(error, float)
    idx = np.argsort(dt)[::-1]                       # coarsest first
    good = np.asarray(ok, bool) & np.isfinite(error)
    regime = np.array(["asymptotic"] * len(dt), dtype=object)
    regime[~good] = "unstable"
    regime[good & (error <= exact_level)] = "exact"
    live = [i for i in idx if regime[i] == "asymptotic"]
    floor = float(floor)
    best = math.inf
    for n, i in enumerate(live):                     # coarse to fine: growth beyond the coarser best
        if n and error[i] > grow * best and error[i] > plateau_margin * floor:
            regime[i] = "diverging"
        best = min(best, error[i])
    if len(live) > 1 and regime[live[1]] == "diverging":
        regime[live[0]] = "diverging"                # nothing converged before the growth
    live = [i for i in live if regime[i] == "asymptotic"]
    fine = live[::-1]                                # finest first
    level = 0.0
    if floor > 0:
        for i in live:
            if error[i] < plateau_margin * floor:
                regime[i] = "plateau"
                level = floor
    if len(fine) >= 2:
        e0, e1 = error[fine[0]], error[fine[1]]
        if flat * e1 < e0 < e1 / flat:               # the finest two agree: the error stopped falling
            mean = 0.5 * (e0 + e1)
            named = (cause_size is not None and cause_size > 0
                     and 1.0 / cause_factor <= mean / float(cause_size) <= cause_factor)
            for i in fine:
                if regime[i] == "asymptotic" and error[i] < plateau_margin * mean:
                    regime[i] = "plateau" if named else "stalled"
            level = max(level, mean)
    fit = [i for i in idx if regime[i] == "asymptotic"]
    order, ci = (line_fit(np.log(dt[fit]), np.log(error[fit])) if len(fit) >= 3
                 else (float("nan"), float("nan")))
    return list(regime), order, ci, level


def cost_to_reach(seconds, error, target):
    """The stepping time at which a sweep first reaches ``target`` error, interpolated log-log between
    the two runs that bracket it (runs sorted by cost); nan when no run reaches it, the cheapest
    run's time when it already does."""
    s, e = np.asarray(seconds, float), np.asarray(error, float)
    keep = np.isfinite(s) & np.isfinite(e) & (s > 0)
    s, e = s[keep], e[keep]
    if not len(s):
        return float("nan")
    order = np.argsort(s)
    s, e = s[order], e[order]
    if e[0] <= target:
        return float(s[0])
    for k in range(1, len(s)):
        if e[k] <= target:
            if e[k] <= 0:
                return float(s[k])
            f = (math.log(target) - math.log(e[k - 1])) / (math.log(e[k]) - math.log(e[k - 1]))
            return float(math.exp(math.log(s[k - 1]) + f * (math.log(s[k]) - math.log(s[k - 1]))))
    return float("nan")
