"""Calibration: the element parameters that give a measured soil's friction angle, cohesion and
soil-tool friction, with the contact springs stiff enough to keep the elements' overlaps small.

What a user brings is a soil (phi, c, and a band for the soil-tool friction angle delta), not a DEM
parameter set.  The search runs the lab's tests in a loop on the scene's material:

1. **the springs' range first** (``stiffness``): every contact spring of every material (kn, ks, kr)
   x s, every dashpot x sqrt(s) (each contact keeps its fraction of critical damping; its period
   falls by sqrt(s), and the scene's time step becomes ``dt: auto``).  Every lab run reads the
   element-element overlaps at each biaxial peak (over the smaller radius).  A run nearest the target
   so far (the candidate) whose mean exceeds ``bound.mean`` or whose max exceeds ``bound.max`` raises
   s by what it missed by (x 1.1) for the runs after it; a probe far from the target (k_t x 2 presses
   the elements harder) that breaks the bound does not: it cannot be the result, and stiffening for
   it ratchets s up with every probe (x 106 -> x 277 in 7 runs toward a band end, measured);
2. **the soil** (knobs k_t, the link stiffness, whose strength k_t c_d (r_i + r_j) follows it with
   c_d held, and mu, the element friction): the start, then k_t x 2, then mu x 2: three lab runs
   give a local power-law model
       log c = a0 + a1 log k_t + a2 log mu + a3 log s,   log tan(phi) = b0 + b1 log k_t + b2 log mu + b3 log s
   (least squares over every run; the s terms once the runs' stiffnesses determine them, the springs'
   stiffness raising both c and phi); a Newton step of that model toward the target at the present
   s, the knobs held within [1/8, 8] of their start and each step within a trust region: a factor
   of 2 per knob, halved (in log) after a step that lands farther from the target than the best run
   so far, down to 1.1 (a reading's own scatter is some +-5 deg and +-25 % on 4 packings a stress,
   measured: a model fitted to a few such runs can ask for k_t / 4 and mu_r x 8 on noise alone); stop
   when a run within the bound has its phi within 20 x ``tolerance`` deg and its c within
   ``tolerance`` of the target (2 deg and 10 % at the default 0.1), or after ``max_runs``: the result
   is the run within the bound nearest the target, with its status ("reached" or "not reached", and
   why).  With ``step="pooled"`` the steps after the probes go where the pooled fit of every peak so
   far (soil_lab.pooled) puts the target, and the search stops on a check: the settled fit's knobs
   read on packings no run has used (``converged``, ``pooled_result``);
3. **the tool** (``target.delta_band``): the interface test of the soil found on the tool's
   material; the tool's mu is stepped (tan delta taken proportional to mu, then the secant through
   the runs) until delta lies in the band.

Every lab run is kept in the record (``history``: its knobs, stiffness, readings with their 95 %
intervals, overlaps, and each test's row).  A material without links has no cohesion to set:
``calibrate_friction`` searches mu alone for the friction angle of the line through the origin.
"""
import copy
import math
import sys
import time
from dataclasses import dataclass, replace
from typing import Optional, Tuple

import numpy as np

from native_model import scene_from_dict

from .lab import resolved, run_biaxial, run_interface, readings
from .cell import wall_material
from .fit import shown

SPRINGS = ("kn", "ks", "kr")             # contact springs, scaled together (k_t is a knob of its own)
DASHPOTS = ("eta_n", "eta_s", "eta_r")   # x sqrt(s): each contact's fraction of critical kept


@dataclass(frozen=True)
class Target:
    phi_deg: float
    c_pa: float
    delta_band: Optional[Tuple[float, float]] = None     # deg: the soil-tool friction angle's band


@dataclass(frozen=True)
class OverlapBound:
    """The linear springs' range: element-element overlap over the smaller radius at the biaxial peaks."""
    mean: float = 0.1
    max: float = 0.3


def stiffened_materials(materials, s):
    """The materials with every contact spring x s and every dashpot x sqrt(s)."""
    out = copy.deepcopy(materials)
    for m in out.values():
        for k in SPRINGS:
            if k in m:
                m[k] = float(m[k]) * s
        for k in DASHPOTS:
            if k in m:
                m[k] = float(m[k]) * math.sqrt(s)
    return out


def with_knobs(scene, material, kt, mu, stiffness=1.0, tool_mu=None, friction_knob="mu"):
    """The scene with its springs stiffened by ``stiffness`` (dt: auto when stiffened), the material's
    k_t and friction knob (``mu``, or ``mu_r`` the rolling friction) set, and the tool's mu (validated
    as any scene)."""
    d = copy.deepcopy(scene.raw)
    if stiffness != 1.0:
        d["materials"] = stiffened_materials(d["materials"], stiffness)
        d["time"] = {**d.get("time", {}), "dt": "auto"}
    d["materials"][material][friction_knob] = float(mu)
    if kt > 0:                             # a material without links stays without
        d["materials"][material]["kt"] = float(kt)
    if tool_mu is not None:
        d["materials"][wall_material(scene)]["mu"] = float(tool_mu)
    label = f"kt {kt:.4g}, {friction_knob} {mu:.4g}" + (f", springs x {stiffness:.3g}" if stiffness != 1.0 else "")
    return scene_from_dict(d, f"{scene.source} (calibration: {material} {label})")


def overlaps(tests):
    """The largest mean and max element-element overlap (over the smaller radius) at the tests' peaks."""
    if not tests or "mean_overlap_at_peak" not in tests[0]:
        return {"mean": math.nan, "max": math.nan}
    return {"mean": float(max(t["mean_overlap_at_peak"] for t in tests)),
            "max": float(max(t["max_overlap_at_peak"] for t in tests))}


TEST_KEYS = ("pressure", "seed", "sigma3_peak", "sigma1_peak", "axial_strain_at_peak", "mean_overlap_at_peak",
             "max_overlap_at_peak", "links_at_start", "links_at_end", "seconds")


def evaluate(scene, material, kt, mu, plan, stiffness=1.0, friction_knob="mu"):
    """One lab run (biaxial tests only): phi and c with their intervals, the overlaps at the peaks
    (``mu`` is the value of the friction knob)."""
    sc = with_knobs(scene, material, kt, mu, stiffness, friction_knob=friction_knob)
    p = resolved(sc, plan)
    tests, _ = run_biaxial(sc, p, progress=False)
    r = readings(sc, p, tests, None, [])
    return {"kt": kt, friction_knob: mu, "friction_knob": friction_knob, "stiffness_scale": stiffness, "phi": r["friction_angle_deg"], "c": r["cohesion_pa"],
            "phi_c0": r["friction_angle_c0_deg"], "overlap": overlaps(tests), "samples": len(tests) // len(p.pressures),
            "pressures": list(p.pressures),
            "tests": [{k: t[k] for k in TEST_KEYS if k in t} for t in tests],
            "lab_seconds": sum(t["seconds"] for t in tests)}


def inside(run, target, tolerance):
    """The run's point estimates within ``tolerance``: phi within tolerance x 20 deg (2 deg at 0.1),
    c within tolerance of the target."""
    return (phi_within(run["phi"]["value"], target.phi_deg, tolerance)
            and abs(run["c"]["value"] - target.c_pa) <= tolerance * target.c_pa)


def phi_within(phi, target, tolerance):
    """phi (deg) within tolerance x 20 deg of the target (2 deg at 0.1)."""
    return abs(phi - target) <= 20.0 * tolerance


def target_inside(run, target):
    """The target's phi and c each within the run's 95 % interval."""
    return all(v["ci95"][0] <= want <= v["ci95"][1] for v, want in ((run["phi"], target.phi_deg), (run["c"], target.c_pa)))


def over_bound(run, bound):
    """How far the run's overlaps exceed the bound (> 1: by that factor; nan overlaps: not judged)."""
    o = run.get("overlap", {})
    ratios = [o.get("mean", math.nan) / bound.mean, o.get("max", math.nan) / bound.max]
    ratios = [x for x in ratios if math.isfinite(x)]
    return max(ratios) if ratios else 0.0


def miss(run, target):
    """Distance to the target in units of the target (phi through tan phi); infinite for a run whose
    peaks gave no Mohr-Coulomb line."""
    if not (math.isfinite(run["phi"]["value"]) and math.isfinite(run["c"]["value"])):
        return math.inf
    dp = (math.tan(math.radians(max(run["phi"]["value"], 0.1))) / math.tan(math.radians(target.phi_deg))) - 1.0
    dc = run["c"]["value"] / target.c_pa - 1.0 if target.c_pa > 0 else run["c"]["value"] / 1e3
    return math.hypot(dp, dc)


def model_step(history, target, start, fk="mu", s=None, limit=math.log(2.0)):
    """The next (k_t, friction knob ``fk``) at the springs' scale ``s`` (default the last run's): a
    Newton step of the least-squares power-law model toward the target, each knob's step within
    ``limit`` in log (the trust region).  The model has log s as a
    regressor once the runs' stiffnesses differ and determine its coefficient (full column rank);
    until then it takes c and phi as the stiffness leaves them."""
    ok = [h for h in history if h["c"]["value"] > 0 and 0 < h["phi"]["value"] < 89]
    last = history[-1]
    s = last["stiffness_scale"] if s is None else s
    X = np.array([[1.0, math.log(h["kt"]), math.log(h[fk]), math.log(h["stiffness_scale"])] for h in ok])
    if np.ptp(X[:, 3]) == 0 or np.linalg.matrix_rank(X) < 4:
        X = X[:, :3]
    yc = np.array([math.log(h["c"]["value"]) for h in ok])
    yp = np.array([math.log(math.tan(math.radians(h["phi"]["value"]))) for h in ok])
    a, *_ = np.linalg.lstsq(X, yc, rcond=None)
    b, *_ = np.linalg.lstsq(X, yp, rcond=None)
    x0 = np.array([math.log(last["kt"]), math.log(last[fk])])
    J = np.array([a[1:3], b[1:3]])
    want = np.array([math.log(max(target.c_pa, 1e-9)), math.log(math.tan(math.radians(target.phi_deg)))])
    now = np.array([a[0] + a[1:3] @ x0, b[0] + b[1:3] @ x0])
    if X.shape[1] == 4:
        now += math.log(s) * np.array([a[3], b[3]])
    try:
        dx = np.linalg.solve(J, want - now)
    except np.linalg.LinAlgError:
        dx = np.linalg.lstsq(J, want - now, rcond=None)[0]
    dx = np.clip(dx, -limit, limit)
    x = np.clip(x0 + dx, [math.log(start[0] / 8), math.log(start[1] / 8)], [math.log(start[0] * 8), math.log(start[1] * 8)])
    sens = {"dlogc_dlogkt": a[1], f"dlogc_dlog{fk}": a[2], "dlogtanphi_dlogkt": b[1], f"dlogtanphi_dlog{fk}": b[2]}
    if X.shape[1] == 4:
        sens.update({"dlogc_dlogs": a[3], "dlogtanphi_dlogs": b[3]})
    return float(math.exp(x[0])), float(math.exp(x[1])), sens


def pooled_step(history, target, start, fk, s, limit):
    """The next (k_t, friction knob) from the pooled fit of every peak of the runs at the springs'
    scale ``s`` (soil_lab.pooled): the knobs where the fitted Mohr-Coulomb line is the target's, each
    knob's step from the last run within ``limit`` in log and the knobs within [1/8, 8] of the start.
    None while the runs there cannot determine it (fewer than three knob pairs, runs without peaks, a
    knob that never moved): the power-law model steps then.  Returns (kt, knob, sensitivities, fit)."""
    from .pooled import pooled_fit
    runs = [h for h in history if h.get("tests") and "sigma1_peak" in h["tests"][0]]
    try:
        fit = pooled_fit(runs, fk, target.phi_deg, target.c_pa, stiffness=s)
    except (ValueError, np.linalg.LinAlgError):
        return None
    last = history[-1]
    x0 = np.array([math.log(last["kt"]), math.log(last[fk])])
    x = x0 + np.clip(np.array([math.log(fit["kt"]), math.log(fit[fk])]) - x0, -limit, limit)
    x = np.clip(x, [math.log(start[0] / 8), math.log(start[1] / 8)], [math.log(start[0] * 8), math.log(start[1] * 8)])
    if not np.all(np.isfinite(x)):
        return None
    return float(math.exp(x[0])), float(math.exp(x[1])), fit["sensitivities"], fit


CONVERGED = math.log(1.05)   # a pooled step this small from the last run: the fit has settled, check it


def converged(fit, last, kt, mu, fk, s, bound):
    """The pooled fit's knobs (kt, mu) are its own (not held by the trust region or the start's
    bounds), inside the runs' range, within 5 % of the last run's, at its springs, which kept the bound."""
    return (fit is not None and fit["inside_extent"] and last["stiffness_scale"] == s
            and abs(math.log(kt / fit["kt"])) < 1e-9 and abs(math.log(mu / fit[fk])) < 1e-9
            and abs(math.log(kt / last["kt"])) < CONVERGED and abs(math.log(mu / last[fk])) < CONVERGED
            and over_bound(last, bound) <= 1.0)


def next_seed(history, plan):
    """The first seed no run of the search has used (its checks read packings the fit has not seen)."""
    used = [t["seed"] for h in history for t in h.get("tests", ()) if "seed" in t]
    used += [h["seeds"][1] for h in history if h.get("seeds")]
    return max(used + [plan.first_seed + plan.samples - 1]) + 1


def _say(progress, run, k):
    if progress:
        o = run["overlap"]
        print(f"[calibrate] run {k}: springs x {run['stiffness_scale']:.3g}, kt {run['kt']:.4g} N/m, "
              f"{run['friction_knob']} {run[run['friction_knob']]:.4g}: phi {shown(run['phi'], '.1f', 'deg')}, "
              f"c {shown(run['c'], '.0f', 'Pa')}, overlap mean {o['mean']:.3f} max {o['max']:.3f} "
              f"({run['lab_seconds']:.0f} s)", file=sys.stderr, flush=True)


TRUST_START, TRUST_MIN = math.log(2.0), math.log(1.1)   # the model step's region: a factor per knob


def probes(kt, mu):
    """The three runs a model starts from: the start, k_t x 2, mu x 2."""
    return [(kt, mu), (2 * kt, mu), (kt, 2 * mu)]


def verification(scene, material, best, target, plan, samples, friction_knob="mu", progress=False,
                 bound=OverlapBound(), first_seed=None):
    """The soil found, read again on ``samples`` packings a stress the search never saw (from
    ``first_seed``, default the seeds after its own): verified when the target lies within both of
    this reading's 95 % intervals and its overlaps keep the bound.  A
    search's point estimates on 4 packings a stress scatter by more than its tolerance (+-5 to +-12
    deg, measured), so landing inside the tolerance can be luck: the band's dry end read 35.5 deg on
    the search's 4 packings and 29.5 [25.7, 33.3] deg on 8 others."""
    first = plan.first_seed + plan.samples if first_seed is None else first_seed
    p = replace(plan, samples=samples, first_seed=first)
    run = evaluate(scene, material, best["kt"], best[friction_knob], p, best["stiffness_scale"], friction_knob)
    run["seeds"], run["samples"] = [p.first_seed, p.first_seed + samples - 1], samples
    run["verified"] = bool(target_inside(run, target) and over_bound(run, bound) <= 1.0)
    if progress:
        print(f"[calibrate] verification on seeds {run['seeds'][0]}-{run['seeds'][1]}: phi "
              f"{shown(run['phi'], '.1f', 'deg')}, c {shown(run['c'], '.0f', 'Pa')}: "
              f"{'verified' if run['verified'] else 'the target is outside'}", file=sys.stderr, flush=True)
    return run


def model_result(history, target, tolerance, bound):
    """(best, reached, why) of a search on each run's reading: the run within the bound nearest the
    target, reached when its point estimates are inside the tolerance."""
    admissible = [h for h in history if over_bound(h, bound) <= 1.0] or history
    best = min(admissible, key=lambda h: miss(h, target))
    reached = inside(best, target, tolerance) and over_bound(best, bound) <= 1.0
    why = None
    if not reached:
        why = (f"the nearest run (phi {best['phi']['value']:.1f} deg, c {best['c']['value']:.0f} Pa, overlaps "
               f"{best['overlap']['mean']:.3f} / {best['overlap']['max']:.3f}) misses the target within "
               f"{len(history)} lab runs; the sensitivities below say which knob does not move what")
    return best, reached, why


def pooled_result(history, check, target, tolerance, bound):
    """(best, reached, why) of a search on the pooled fit: reached when its last check (the settled
    fit's knobs on packings no run had used) has its point estimates inside the tolerance, the target
    inside its intervals and its overlaps within the bound; the result is that check's reading.
    Otherwise the nearest run (checks included), and why."""
    if check is not None and check["verified"] and inside(check, target, tolerance):
        return check, True, None
    best, _, _ = model_result(history, target, tolerance, bound)
    if check is None:
        why = (f"the pooled fit did not settle within {len(history)} lab runs (no check run); the nearest run "
               f"read phi {best['phi']['value']:.1f} deg, c {best['c']['value']:.0f} Pa")
    else:
        why = (f"the last check (seeds {check['seeds'][0]}-{check['seeds'][1]}, the pooled fit's knobs) read phi "
               f"{shown(check['phi'], '.1f', 'deg')}, c {shown(check['c'], '.0f', 'Pa')}, overlaps "
               f"{check['overlap']['mean']:.3f} / {check['overlap']['max']:.3f}: "
               + ("the target is outside its intervals" if not check["verified"]
                  else "its point estimates are outside the tolerance") + f", after {len(history)} lab runs")
    return best, False, why


def calibrate(scene, material, target, plan, max_runs=10, tolerance=0.1, progress=False, stiffness=1.0,
              bound=OverlapBound(), start=None, tool_runs=4, friction_knob="mu", verify=0, step="model",
              resumed=()):
    """Search the springs' stiffness (for the overlap bound), k_t and the friction knob (mu, or mu_r:
    for phi and c) and the tool's mu (for delta in its band); with ``verify`` > 0 the soil found is
    read again on that many other packings a stress (``verification``) and counts as reached only
    if the target is inside that reading's intervals.  ``step`` "model" steps on each run's own
    reading (the power-law model) and stops at a run inside the tolerance; "pooled" steps on the
    pooled fit of every peak so far (``pooled_step``) and stops when that fit has settled
    (``converged``): its knobs are then read on ``verify`` packings a stress no run has used, and the
    soil is reached when that reading's point estimates are inside the tolerance and the target
    inside its intervals; a check that fails joins the fit and the search goes on.  ``resumed``: the
    runs of an earlier search with the same plan (its record's history), continued at the last one's
    springs without probes.  Returns the record (history, result, status)."""
    if step not in ("model", "pooled"):
        raise ValueError(f"step {step!r}: give 'model' or 'pooled'")
    if step == "pooled" and verify <= 0:
        raise ValueError("the pooled search stops on a check: give verify > 0")
    t0 = time.perf_counter()
    m = scene.materials[material]
    history = [dict(h) for h in resumed]
    start = start or (float(m["kt"]), float(m[friction_knob]))
    if history:
        start = (history[0]["kt"], history[0][friction_knob])
    sens, s, pool, check = None, float(history[-1]["stiffness_scale"] if history else stiffness), None, None
    tries, limit, stepped = ([] if history else probes(*start)), TRUST_START, False
    while len(history) < max_runs:
        fitted = None
        if tries:
            kt, mu, stepped = *tries.pop(0), False
        else:
            fitted = pooled_step(history, target, start, friction_knob, s, limit) if step == "pooled" else None
            if fitted:
                kt, mu, sens, pool = fitted
            else:
                kt, mu, sens = model_step(history, target, start, friction_knob, s, limit)
            stepped = True
            last = history[-1]
            if fitted and converged(pool, last, kt, mu, friction_knob, s, bound):
                check = verification(scene, material, {"kt": kt, friction_knob: mu, "stiffness_scale": s}, target,
                                     plan, verify, friction_knob, progress, bound, next_seed(history, plan))
                check["role"], check["pooled_fit"] = "check", pool
                history.append(check)
                if check["verified"] and inside(check, target, tolerance):
                    break
                continue                       # the check joins the fit: the search goes on
            if (not fitted and abs(math.log(kt / last["kt"])) < 1e-3
                    and abs(math.log(mu / last[friction_knob])) < 1e-3 and s == last["stiffness_scale"]):
                break                          # held at a bound: the model asks for more than the knobs give
        run = evaluate(scene, material, kt, mu, plan, s, friction_knob)
        nearest = miss(run, target) <= min((miss(h, target) for h in history), default=math.inf)
        if stepped and not nearest:
            limit = max(0.5 * limit, TRUST_MIN)     # the model overshot: a smaller region
        history.append(run)
        _say(progress, run, len(history))
        over = over_bound(run, bound)
        if over > 1.0 and (nearest or inside(run, target, tolerance)):
            s *= 1.1 * over                    # the candidate's springs too soft: stiffer from here on
            continue
        if step != "pooled" and over <= 1.0 and inside(run, target, tolerance):
            break
    if step == "pooled":
        best, reached, why = pooled_result(history, check, target, tolerance, bound)
    else:
        best, reached, why = model_result(history, target, tolerance, bound)
    materials = stiffened_materials(scene.raw["materials"], best["stiffness_scale"])
    materials[material].update({"kt": best["kt"], friction_knob: best[friction_knob]})
    rec = {"target": {"friction_angle_deg": target.phi_deg, "cohesion_pa": target.c_pa,
                      "wall_friction_angle_band_deg": list(target.delta_band) if target.delta_band else None},
           "material": material, "knobs": ["stiffness_scale", "kt", friction_knob], "kept": {"cd": m.get("cd")},
           "tolerance": {"friction_angle_deg": 20.0 * tolerance, "cohesion_fraction": tolerance},
           "overlap_bound": {"mean": bound.mean, "max": bound.max},
           "plan": {"pressures": list(resolved(scene, plan).pressures), "samples": plan.samples,
                    "size": list(plan.size), "strain_max": plan.strain_max, "rate": plan.rate},
           "lab_runs": len(history), "status": "reached" if reached else "not reached", "why": why,
           "target_within_95_percent_interval": target_inside(best, target),
           "result": {"stiffness_scale": best["stiffness_scale"], "kt": best["kt"], friction_knob: best[friction_knob],
                      "friction_angle_deg": best["phi"], "cohesion_pa": best["c"], "overlap": best["overlap"]},
           "sensitivities": sens, "history": history}
    if step == "pooled":
        rec["step"], rec["pooled"] = "pooled", pool
        if check is not None:
            rec["verification"] = check
    elif reached and verify > 0:
        check = verification(scene, material, best, target, plan, verify, friction_knob, progress, bound)
        rec["verification"] = check
        if not check["verified"]:
            rec["status"] = "not reached"
            rec["why"] = (f"the search's run read phi {best['phi']['value']:.1f} deg, c {best['c']['value']:.0f} Pa "
                          f"on its {plan.samples} packings a stress; on {verify} others the soil reads phi "
                          f"{shown(check['phi'], '.1f', 'deg')}, c {shown(check['c'], '.0f', 'Pa')}: the target "
                          "is outside (more packings a stress in the search: --samples)")
    if target.delta_band:
        tool = calibrate_tool(scene, material, best, target.delta_band, plan, tool_runs, progress, friction_knob)
        rec["tool"] = tool
        materials[wall_material(scene)]["mu"] = tool["result"]["mu"]
        if tool["status"] != "reached":
            rec["status"] = "not reached"
            rec["why"] = (rec["why"] + "; " if rec["why"] else "") + tool["why"]
    rec["materials"] = _rounded(materials)
    rec["time"] = {"dt": "auto"} if best["stiffness_scale"] != 1.0 else dict(scene.raw.get("time", {}))
    rec["wall_seconds"] = time.perf_counter() - t0
    return rec


def _rounded(materials):
    return {n: {k: (float(f"{v:.6g}") if isinstance(v, float) else v) for k, v in m.items()} for n, m in materials.items()}


def evaluate_tool(scene, material, soil, tool_mu, plan, friction_knob="mu"):
    """One interface run: the soil found (its knobs and stiffness) sliding on the tool's material."""
    sc = with_knobs(scene, material, soil["kt"], soil[friction_knob], soil["stiffness_scale"], tool_mu, friction_knob)
    p = resolved(sc, replace(plan, tests=("interface",)))
    tests, _ = run_interface(sc, p, progress=False)
    r = readings(sc, p, [], None, tests)
    return {"mu": tool_mu, "delta": r["wall_friction_angle_deg"], "adhesion": r["wall_adhesion_pa"],
            "tests": [{k: t[k] for k in ("pressure", "seed", "tau", "sigma_n", "ratio", "seconds")} for t in tests],
            "lab_seconds": sum(t["seconds"] for t in tests)}


def calibrate_tool(scene, material, soil, band, plan, max_runs=4, progress=False, friction_knob="mu"):
    """The tool's mu for a soil-tool friction angle delta in ``band`` (deg): the scene's tool mu, then
    steps toward the band's middle (tan delta proportional to mu first, the secant after) until delta
    lies in the band's middle half (an interface reading's interval is some +-3 deg: a point estimate
    at the band's edge would leave half of it outside); a run in the band but off its middle is kept
    when the runs are spent."""
    lo, hi = band
    core = (lo + 0.25 * (hi - lo), hi - 0.25 * (hi - lo))
    mid = math.tan(math.radians(0.5 * (lo + hi)))
    mu = float(scene.materials[wall_material(scene)]["mu"])
    history = []
    while len(history) < max_runs:
        run = evaluate_tool(scene, material, soil, mu, plan, friction_knob)
        history.append(run)
        d = run["delta"]["value"]
        if progress:
            print(f"[calibrate] tool run {len(history)}: mu {mu:.4g}: delta {shown(run['delta'], '.1f', 'deg')}, "
                  f"adhesion {run['adhesion']['value']:.0f} Pa", file=sys.stderr, flush=True)
        if core[0] <= d <= core[1]:
            break
        t = [(h["mu"], math.tan(math.radians(h["delta"]["value"]))) for h in history]
        if len(t) >= 2 and t[-1][1] != t[-2][1] and t[-1][0] != t[-2][0]:
            slope = (t[-1][1] - t[-2][1]) / (t[-1][0] - t[-2][0])
            nxt = t[-1][0] + (mid - t[-1][1]) / slope if slope > 0 else t[-1][0] * mid / max(t[-1][1], 1e-6)
        else:
            nxt = mu * mid / max(math.tan(math.radians(d)), 1e-6)
        mu = float(min(max(nxt, mu / 4.0, 1e-3), mu * 4.0))
    best = min(history, key=lambda h: abs(math.tan(math.radians(h["delta"]["value"])) - mid))
    ok = lo <= best["delta"]["value"] <= hi
    return {"band_deg": [lo, hi], "status": "reached" if ok else "not reached",
            "why": None if ok else f"the tool's delta {best['delta']['value']:.1f} deg stays outside {lo:g}-{hi:g} deg",
            "result": {"mu": best["mu"], "wall_friction_angle_deg": best["delta"], "wall_adhesion_pa": best["adhesion"]},
            "history": history}


def friction_step(history, phi_target, start):
    """The next mu for a soil without links: a Newton step of log tan(phi) = b0 + b1 log mu
    (least squares over the runs so far), within a factor 4 of the last mu and [1/8, 8] of the
    start; None when phi does not grow with mu over the runs (nothing to step along)."""
    ok = [h for h in history if 0 < h["phi_c0"]["value"] < 89]
    x = np.array([math.log(h["mu"]) for h in ok])
    y = np.array([math.log(math.tan(math.radians(h["phi_c0"]["value"]))) for h in ok])
    if len(ok) < 2 or np.ptp(x) == 0:
        return None, None
    b1, b0 = np.polyfit(x, y, 1)
    if not b1 > 0:
        return None, float(b1)
    want = math.log(math.tan(math.radians(phi_target)))
    last = math.log(history[-1]["mu"])
    step = float(np.clip((want - (b0 + b1 * last)) / b1, -math.log(4.0), math.log(4.0)))
    x_new = float(np.clip(last + step, math.log(start / 8), math.log(start * 8)))
    return math.exp(x_new), float(b1)


def calibrate_friction(scene, material, phi_target, plan, max_runs=8, tolerance=0.05, progress=False):
    """A soil without links (no cohesion to set): search mu for the target friction angle, read as
    the Mohr-Coulomb line held through the origin (friction_angle_c0_deg: for a material that
    carries no tension, the secant angle over the stresses tested).  The scene's mu, then mu x 2
    (or / 2 when the target lies below), then Newton steps of a power law of tan(phi) in mu; stop
    when phi is within 20 x tolerance deg of the target (1 deg at 0.05)."""
    t0 = time.perf_counter()
    m = scene.materials[material]
    start = float(m["mu"])
    kt = float(m.get("kt", 0.0))
    history, slope = [], None
    mu = start
    while len(history) < max_runs:
        run = evaluate(scene, material, kt, mu, plan)
        history.append(run)
        phi = run["phi_c0"]["value"]
        if progress:
            print(f"[calibrate] run {len(history)}: mu {mu:.4g}: phi {shown(run['phi_c0'], '.1f', 'deg')}",
                  file=sys.stderr, flush=True)
        if phi_within(phi, phi_target, tolerance):
            break
        if len(history) == 1:
            nxt = start * (2.0 if phi < phi_target else 0.5)
        else:
            nxt, slope = friction_step(history, phi_target, start)
            if nxt is None or abs(math.log(nxt / mu)) < 1e-3:
                break                          # phi does not follow mu, or held at a bound
        mu = nxt
    best = min(history, key=lambda h: abs(h["phi_c0"]["value"] - phi_target)
               if math.isfinite(h["phi_c0"]["value"]) else math.inf)
    reached = phi_within(best["phi_c0"]["value"], phi_target, tolerance)
    why = None
    if not reached:
        why = (f"the nearest run is {best['phi_c0']['value']:.1f} deg against {phi_target:g}: mu moves a disk "
               "assembly's friction angle only within a band (2D disks without rolling resistance: about 15 to "
               "22 deg from mu 0.1 to 0.75, measured); rolling resistance (laws: rolling_resistance) raises it")
    lo, hi = best["phi_c0"]["ci95"]
    return {"target": {"friction_angle_deg": phi_target, "cohesion_pa": 0.0},
            "material": material, "knobs": ["mu"], "kept": {"kt": kt, "cd": m.get("cd")},
            "reading": "friction_angle_c0_deg (the line through the origin: the material has no links)",
            "lab_runs": len(history), "status": "reached" if reached else "not reached", "why": why,
            "target_within_95_percent_interval": bool(lo <= phi_target <= hi),
            "result": {"kt": kt, "mu": best["mu"], "friction_angle_deg": best["phi_c0"], "cohesion_pa": best["c"]},
            "material_yaml": {material: {**dict(scene.raw["materials"][material]), "mu": round(best["mu"], 6)}},
            "sensitivities": {"dlogtanphi_dlogmu": slope}, "history": history,
            "wall_seconds": time.perf_counter() - t0}


def markdown(rec):
    """The record as Markdown: the target, the result with its 95 % intervals, the overlaps, the tool,
    and every lab run (what docs/ copy: python tools/readme_tables.py)."""
    t, r = rec["target"], rec["result"]
    fk = rec["knobs"][-1]
    band = t.get("wall_friction_angle_band_deg")
    lines = [f"Target phi {t['friction_angle_deg']:g} deg, c {t['cohesion_pa']:g} Pa"
             + (f", delta {band[0]:g}-{band[1]:g} deg" if band else "")
             + f"; tolerance {rec['tolerance']['friction_angle_deg']:g} deg and "
             f"{100 * rec['tolerance']['cohesion_fraction']:g} % on the point estimates; overlaps at the peaks "
             f"below {rec['overlap_bound']['mean']:g} (mean) and {rec['overlap_bound']['max']:g} (max) of the smaller "
             f"radius. **{rec['status']}** after {rec['lab_runs']} lab runs"
             + (f" and {len(rec['tool']['history'])} interface runs" if rec.get("tool") else "")
             + f" in {rec['wall_seconds'] / 60:.0f} min"
             + (f" ({(rec['wall_seconds'] + rec['wall_seconds_resumed']) / 60:.0f} min with the searches it resumed)"
                if rec.get("wall_seconds_resumed") else "") + ".", "",
             "| | springs x | k_t (N/m) | " + fk + " | phi (deg) [95 %] | c (Pa) [95 %] | overlap mean / max | lab s |",
             "|---|---|---|---|---|---|---|---|"]
    for k, h in enumerate(rec["history"], 1):
        mark = " **result**" if (h["kt"] == r["kt"] and h[fk] == r[fk]
                                 and h["stiffness_scale"] == r["stiffness_scale"]) else ""
        name = f"check {k} (seeds {h['seeds'][0]}-{h['seeds'][1]})" if h.get("role") == "check" else f"run {k}"
        lines.append(f"| {name}{mark} | {h['stiffness_scale']:.3g} | {h['kt']:.4g} | {h[fk]:.3g} | {shown(h['phi'], '.1f')} "
                     f"| {shown(h['c'], '.0f')} | {h['overlap']['mean']:.3f} / {h['overlap']['max']:.3f} "
                     f"| {h['lab_seconds']:.0f} |")
    v = rec.get("verification")
    if rec.get("step") == "pooled":
        from .pooled import pooled_line
        lines += ["", "Stepped on the pooled fit of every peak at the last springs' scale (soil_lab/pooled.py); "
                  "a check reads the settled fit's knobs on packings no run had used and joins the fit when it fails."
                  + (f" The last fit: {pooled_line(rec['pooled'])}." if rec.get("pooled") else "")]
        if v:
            tg = rec["target"]
            ok = v["verified"] and inside(v, Target(tg["friction_angle_deg"], tg["cohesion_pa"]),
                                          rec["tolerance"]["cohesion_fraction"])
            lines += ["", f"The last check, on {v['samples']} packings a stress (seeds {v['seeds'][0]}-{v['seeds'][1]}): "
                      f"phi {shown(v['phi'], '.1f')} deg, c {shown(v['c'], '.0f')} Pa, overlaps "
                      f"{v['overlap']['mean']:.3f} / {v['overlap']['max']:.3f}: "
                      + ("**verified** (its point estimates inside the tolerance, the target inside both intervals)."
                         if ok else "**not verified**.")]
        v = None
    if v:
        lines += ["", f"Verification on {v['samples']} other packings a stress (seeds {v['seeds'][0]}-{v['seeds'][1]}), "
                  f"the result's knobs: phi {shown(v['phi'], '.1f')} deg, c {shown(v['c'], '.0f')} Pa, overlaps "
                  f"{v['overlap']['mean']:.3f} / {v['overlap']['max']:.3f}: "
                  + ("**verified** (the target inside both intervals)." if v["verified"]
                     else "**the target is outside** (or the overlaps past the bound).")]
    if rec.get("tool"):
        lines += ["", "| interface run | tool mu | delta (deg) [95 %] | adhesion c_a (Pa) [95 %] |", "|---|---|---|---|"]
        for k, h in enumerate(rec["tool"]["history"], 1):
            lines.append(f"| {k} | {h['mu']:.3g} | {shown(h['delta'], '.1f')} | {shown(h['adhesion'], '.0f')} |")
    p = rec["plan"]
    lines += ["", f"Each lab run: biaxial tests at {', '.join(f'{x / 1e3:g}' for x in p['pressures'])} kPa, "
              f"{p['samples']} packings (seeds 1-{p['samples']}) a stress, samples {1e3 * p['size'][0]:g} x "
              f"{1e3 * p['size'][1]:g} mm, axial strain rate {p['rate']:g}/s to {100 * p['strain_max']:g} % (the "
              "peak, or the deviator at the end where the sample still hardens). Command: `"
              + rec.get("command", "") + "`."]
    return "\n".join(lines) + "\n"
