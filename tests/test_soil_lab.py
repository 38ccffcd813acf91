"""The virtual soil lab (soil_lab/): readings with known answers on small samples.

- equilibrium: the pull the lab reads off a grip equals what the links crossing a section of the
  sample carry, and the perfect lattice's peak stays below the strength of every link crossing a
  section at its breaking force (derived below);
- a material without links has no cohesion within the fit's interval; its friction angle grows
  with the element friction (mu 0.1 against 0.75: peak and residual angle, 40 x 40 mm samples);
- doubling k_t doubles the tensile strength and the cohesion (the paper soil's link breaks at
  k_t c_d (r_i + r_j));
- the readings do not depend on the sample's size (two sizes, intervals overlap) or, within 5 %,
  on the strain rate (two rates);
- the command: lab.json with every reading, one line and exit 2 for a bad option.
Samples are 20 x 40 mm (about 230 elements) unless a test needs two sizes or, for friction, 20
elements across.
"""
import copy
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from native_model import scene_from_dict
from native_model import form_links
from native_model.scene import read_yaml
from soil_lab import fit
from soil_lab.cell import build_cell
from soil_lab.lab import Plan, readings, resolved, run_biaxial, run_interface, run_tension
from soil_lab.protocols import Settings, tension

ROOT = Path(__file__).resolve().parents[1]
SMALL = (0.02, 0.04)


def scene(name="fig12_simple_soil", **soil):
    d = read_yaml(ROOT / "scenes" / "small" / f"{name}.yaml")
    d["materials"]["soil"].update(soil)
    return scene_from_dict(copy.deepcopy(d), f"<{name} {soil}>")


def links_across(sim, y):
    """Vertical pull (N) of the intact links whose pair straddles the height y."""
    i, j, f = sim.links()
    p = sim.particles.pos
    d = p[j] - p[i]
    cross = (np.minimum(p[i, 1], p[j, 1]) < y) & (np.maximum(p[i, 1], p[j, 1]) > y)
    return float(np.sum(f[cross] * np.abs(d[cross, 1]) / np.hypot(d[cross, 0], d[cross, 1])))


def test_the_pull_is_what_the_links_across_a_section_carry():
    """Perfect hex lattice (elements touching, every neighbour linked, no seating), pulled to 9 %
    nominal strain, before any link breaks: the pull read from the grip's power equals the sum of
    the link forces' vertical parts across each of three sections within 2 %.  The peak stays below
    the strength of the section: 2 (n - 1) links of a row gap (n elements in a long row) each at
    f_b = k_t c_d 2r, at the angle they reach when the lattice, free to contract sideways, breaks
    (sin theta = h / L, L = 2r (1 + c_d), h^2 = L^2 - a^2 / 4, a = 2r / (1 + f_b / (2 L k_n)):
    the horizontal neighbours pressed by the links' pull).  Measured: 0.76 of it on 10 columns
    (the free sides stretch the links unevenly: 7.3-9.5 % across one row gap at 10.5 % strain), so
    the peak is asserted to lie within [0.6, 1.0] of the bound."""
    sc = scene()
    cell = build_cell(sc, "soil", SMALL, 1, jitter=0.0)
    assert form_links(cell.sim, 0.02) > 0
    rows, geo = tension(cell, 0.25, 0.09, Settings())
    pull = rows[-1]["force"]
    p = cell.sim.particles
    lo, hi = float(p.pos[:, 1].min()), float(p.pos[:, 1].max())
    for y in np.linspace(lo, hi, 5)[1:-1]:
        assert links_across(cell.sim, y + 1e-4) == pytest.approx(pull, rel=0.02)
    r, kt, kn, cd = 1e-3, 800.0, 1200.0, 0.125
    fb = kt * cd * 2 * r
    L = 2 * r * (1 + cd)
    a = 2 * r / (1 + fb / (2 * L * kn))
    sin = math.sqrt(L * L - a * a / 4) / L
    n = int(math.floor(SMALL[0] / (2 * r) + 1e-9))
    bound = 2 * (n - 1) * fb * sin
    cell = build_cell(sc, "soil", SMALL, 1, jitter=0.0)
    form_links(cell.sim, 0.02)
    rows, _ = tension(cell, 0.25, 0.5, Settings())
    peak = max(r_["force"] for r_ in rows)
    print(f"peak {peak:.4g} N, section bound {bound:.4g} N ({peak / bound:.3f})")
    assert 0.6 * bound < peak <= bound


def poured(mu, wall_mu=None):
    d = read_yaml(ROOT / "scenes" / "small" / "cut_no_tension.yaml")
    d["block"].update(packing="poured", polydispersity=0.2, seed=1)
    d["block"].pop("rows", None)
    d["materials"]["soil"]["mu"] = mu
    if wall_mu is not None:
        d["materials"]["wall"]["mu"] = wall_mu
    return scene_from_dict(d, f"<poured, mu {mu}, wall mu {wall_mu}>")


@pytest.mark.parametrize("wall_mu", [0.1, 0.2])
def test_shear_box_slides_along_a_plate_weaker_than_the_soil(wall_mu):
    """The interface shear box (a frame carries the soil along a fixed plate; the stresses read on the
    plate's middle, away from the frame's sides) on a poured soil without links (mu 0.75: tan phi 0.39
    at the peak, 0.30 residual): on a plate weaker than the soil the soil slides on it, so
    tan(delta) is the plate's mu (delta within 0.5 deg of atan(mu); measured on 3 x 3 tests 5.71 and
    11.25 deg against 5.71 and 11.31) and there is no adhesion (c_a's 95 % interval holds 0); 3 stresses
    x 2 packings here.  (At mu 0.25-0.3 the grains
    next to the plate roll and the reading falls below atan(mu): an interface is no stronger than the
    soil beside it; docs/soil_lab.md.)"""
    sc = poured(0.75, wall_mu)
    plan = resolved(sc, Plan(samples=2, tests=("interface",)))
    tests, _ = run_interface(sc, plan, progress=False)
    lab = readings(sc, plan, [], None, tests)
    d, ca = lab["wall_friction_angle_deg"], lab["wall_adhesion_pa"]
    print(f"wall mu {wall_mu}: delta {d['value']:.2f} {d['ci95']} deg, c_a {ca['value']:.2f} {ca['ci95']} Pa")
    assert abs(d["value"] - math.degrees(math.atan(wall_mu))) < 0.5
    assert ca["ci95"][0] <= 0.0 <= ca["ci95"][1]


SQUARE = (0.04, 0.04)   # 20 elements wide: at 10 (SMALL) a sample's few force chains hide mu (below)


@pytest.fixture(scope="module")
def cohesionless():
    """A poured polydisperse packing (random, r +- 20 %) without links at mu 0.75 and 0.1: biaxial
    peaks and residual stresses (the last 20 % of 25 % axial strain) at 3 stresses x 3 samples of
    40 x 40 mm (about 410 elements)."""
    out = {}
    for mu in (0.75, 0.1):
        sc = poured(mu)
        plan = resolved(sc, Plan(size=SQUARE, samples=3, strain_max=0.25, rate_check=0.0, tests=("biaxial",)))
        tests, _ = run_biaxial(sc, plan, progress=False)
        out[mu] = readings(sc, plan, tests, None, [])
    return out


@pytest.mark.parametrize("state", ["", "_residual"], ids=["peak", "residual"])
def test_no_links_no_cohesion(cohesionless, state):
    """The Mohr-Coulomb line through the peaks (and through the residual stresses) passes through the
    origin within its 95 % interval, at both frictions.  (The jittered hex lattice of the paper scenes
    does not: its envelope is curved, sigma1 / sigma3 8.7 at 175 Pa and 4.7 at 700 Pa, measured, so a
    straight line through it has an intercept of about 300 Pa: the lattice's interlocking, not a
    cohesion.  docs/soil_lab.md.)"""
    for mu, lab in cohesionless.items():
        c = lab[f"cohesion{state}_pa"]
        lo, hi = c["ci95"]
        print(f"mu {mu}: c{state} = {c['value']:.1f} Pa [{lo:.1f}, {hi:.1f}]")
        assert lo <= 0.0 <= hi


@pytest.mark.parametrize("state", ["", "_residual"], ids=["peak", "residual"])
def test_friction_angle_grows_with_element_friction(cohesionless, state):
    """The friction angle at mu = 0.75 lies above that at mu = 0.1, the two 95 % intervals apart,
    at the peak and at the residual (critical) state: on 40 x 40 mm samples (20 elements wide),
    measured 21.5 [19.7, 23.3] against 15.8 [13.3, 18.3] deg (peak) and 16.8 [13.6, 20.0] against
    11.1 [9.6, 12.5] (residual).  On 20 x 40 mm samples (10 elements wide, 4 packings) the residual
    angles were 13.2 [9.3, 17.1] and 13.1 [11.4, 14.8]: too few grains across for friction to show
    (docs/soil_lab.md)."""
    key = f"friction_angle{state}_deg"
    hi_mu, lo_mu = cohesionless[0.75][key], cohesionless[0.1][key]
    print(f"phi{state}: {hi_mu['value']:.1f} {hi_mu['ci95']} (mu 0.75), {lo_mu['value']:.1f} {lo_mu['ci95']} (mu 0.1)")
    assert hi_mu["ci95"][0] > lo_mu["ci95"][1]


def _tensile(sc, size, samples=2):
    plan = resolved(sc, Plan(size=size, samples=samples, jitter=0.05, tests=("tension",)))
    tests, _ = run_tension(sc, plan, progress=False)
    return readings(sc, plan, [], tests, [])["tensile_strength_pa"], tests


def test_double_kt_doubles_the_tensile_strength():
    one, _ = _tensile(scene(), SMALL)
    two, _ = _tensile(scene(kt=1600.0), SMALL)
    ratio = two["value"] / one["value"]
    # the ratio's interval from the two means' standard errors
    se = ratio * math.hypot(one["std_error"] / one["value"], two["std_error"] / two["value"])
    print(f"sigma_t {one['value']:.0f} -> {two['value']:.0f} Pa: x {ratio:.3f} +- {2 * se:.3f}")
    assert abs(ratio - 2.0) <= max(2 * se, 0.05 * 2.0)


def test_double_kt_doubles_the_cohesion():
    """The paper soil's peak cohesion (Mohr-Coulomb line through 2 stresses x 2 jittered samples) with
    k_t doubled: x 2 within the ratio's 95 % interval (measured x 1.99 on 3 stresses)."""
    got = {}
    for kt in (800.0, 1600.0):
        sc = scene(kt=kt)
        plan = resolved(sc, Plan(size=SMALL, samples=2, jitter=0.05, strain_max=0.3, rate_check=0.0,
                                 pressures=(200.0, 600.0), tests=("biaxial",)))
        tests, _ = run_biaxial(sc, plan, progress=False)
        got[kt] = readings(sc, plan, tests, None, [])["cohesion_pa"]
    one, two = got[800.0], got[1600.0]
    ratio = two["value"] / one["value"]
    half = ratio * math.hypot(*(0.5 * (v["ci95"][1] - v["ci95"][0]) / v["value"] for v in (one, two)))
    print(f"c {one['value']:.0f} -> {two['value']:.0f} Pa: x {ratio:.3f} +- {half:.3f}")
    assert abs(ratio - 2.0) <= max(half, 0.1)


def test_tensile_strength_does_not_depend_on_the_sample_size():
    small, _ = _tensile(scene(), SMALL)
    large, _ = _tensile(scene(), (0.04, 0.08))
    print(f"20 mm: {small['value']:.0f} {small['ci95']}, 40 mm: {large['value']:.0f} {large['ci95']}")
    assert small["ci95"][0] <= large["ci95"][1] and large["ci95"][0] <= small["ci95"][1]


def test_friction_does_not_depend_on_size_or_rate():
    """Cohesionless peak stress ratio sigma1 / sigma3 at one confining stress: two sizes (2 samples
    each, intervals overlap) and half the rate on one sample (within 5 %)."""
    sc = scene("cut_no_tension")
    got = {}
    for size in (SMALL, (0.04, 0.08)):
        plan = resolved(sc, Plan(size=size, samples=2, jitter=0.05, strain_max=0.15, rate_check=0.5,
                                 pressures=(300.0,), tests=("biaxial",)))
        tests, _ = run_biaxial(sc, plan, progress=False)
        main = [t["sigma1_peak"] / t["sigma3_peak"] for t in tests if t["rate"] == plan.rate]
        slow = [t for t in tests if t["rate"] != plan.rate][0]
        first = [t for t in tests if t["rate"] == plan.rate and t["seed"] == slow["seed"]][0]
        got[size] = fit.mean_value(main, "")
        assert slow["q_peak"] == pytest.approx(first["q_peak"], rel=0.05), size
    a, b = got.values()
    print({k: (round(v["value"], 3), [round(x, 3) for x in v["ci95"]]) for k, v in got.items()})
    assert a["ci95"][0] <= b["ci95"][1] and b["ci95"][0] <= a["ci95"][1]


def test_lab_command_writes_every_reading(tmp_path):
    out = tmp_path / "lab"
    cmd = [sys.executable, "-m", "native_model", "lab", str(ROOT / "scenes/small/fig12_simple_soil.yaml"),
           "--out", str(out), "--samples", "2", "--jitter", "0.05", "--size", "0.02,0.04",
           "--strain-max", "0.1", "--quiet"]
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    lab = json.loads((out / "lab.json").read_text())
    for key in ("friction_angle_deg", "cohesion_pa", "tensile_strength_pa", "bulk_density", "young_modulus_pa",
                "wall_friction_angle_deg"):
        v = lab[key]
        assert math.isfinite(v["value"]) and v["n"] >= 2 and v["from"], key
        assert v["ci95"][0] <= v["value"] <= v["ci95"][1], key
    assert lab["status"] == "complete" and lab["depth_m"] == 0.042
    for f in lab["figures"] + lab["curves"]:
        assert (out / f).stat().st_size > 0
    # the tool (mu 0.75) is stronger than this soil: the shear box fails it beside the plate, so the
    # interface is no stronger than the soil's own peak line (each test within its upper 95 % limits)
    phi_hi, c_hi = lab["friction_angle_deg"]["ci95"][1], lab["cohesion_pa"]["ci95"][1]
    for t in lab["tests"]["interface"]:
        assert t["tau"] <= c_hi + t["sigma_n"] * math.tan(math.radians(phi_hi)), t
    assert abs(lab["rate_check"]["q_peak_ratio"]["%g" % lab["plan"]["pressures"][1]] - 1.0) < 0.05


@pytest.mark.parametrize("args,key", [(["--material", "clay"], "--material"), (["--pressures", "1,-2"], "--pressures"),
                                      (["--tests", "triaxial"], "--tests"), (["--size", "0.04"], "--size"),
                                      (["--material", "wall"], "materials.wall"), (["--seat-window", "0"], "--seat-window"),
                                      (["--servo-fraction", "0"], "--servo-fraction")])
def test_lab_bad_option_is_one_line(tmp_path, args, key):
    cmd = [sys.executable, "-m", "soil_lab", str(ROOT / "scenes/small/fig12_simple_soil.yaml"),
           "--out", str(tmp_path / "x"), "--quiet"] + args
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and key in lines[0] and "Traceback" not in p.stderr, p.stderr
    assert not (tmp_path / "x" / "lab.json").exists()


@pytest.mark.parametrize("phi", [20.0, 30.0, 40.0])
def test_earthmoving_equation_is_rankine_for_a_smooth_vertical_wall(phi):
    """alpha = 90 deg, delta = c_a = 0: P = gamma d^2 K_p / 2 + 2 c d sqrt(K_p), K_p = tan^2(45 + phi/2),
    at the failure plane beta = 45 - phi/2 (Rankine's passive wedge); the draft is P."""
    from soil_lab.theory import blade_force, depth_exponent
    kp = math.tan(math.radians(45 + phi / 2)) ** 2
    for c in (0.0, 500.0):
        got = blade_force(0.03, 2.4e4, phi, c, 0.0, width=0.042)
        want = (2.4e4 * 0.03 ** 2 * kp / 2 + 2 * c * 0.03 * math.sqrt(kp)) * 0.042
        assert got["draft"] == pytest.approx(want, rel=1e-4)
        assert got["beta_deg"] == pytest.approx(45 - phi / 2, abs=0.1)
    depths = [0.015, 0.025, 0.035]
    b, _ = depth_exponent(depths, [blade_force(d, 2.4e4, phi, 0.0, 0.0)["draft"] for d in depths])
    assert b == pytest.approx(2.0, abs=1e-9)


def _fake_lab(monkeypatch, c0=2000.0, phi0=12.0, a=(0.8, 0.1), b=(-0.3, 0.4), overlap=0.05, by_kt=False,
              stiff=(0.0, 0.0)):
    """Replace the lab run by a known power law: c = c0 (kt/800)^a1 (mu/0.75)^a2 s^stiff0,
    tan phi = tan phi0 (kt/800)^b1 (mu/0.75)^b2 s^stiff1 (readings with narrow intervals; s the
    springs' scale); the mean overlap at the peaks ``overlap`` / s (x kt/800 with ``by_kt``: the
    links press the elements together), the max twice that."""
    import soil_lab.calibrate as cal
    runs = []

    def evaluate(scene, material, kt, mu, plan, stiffness=1.0, friction_knob="mu"):
        runs.append((kt, mu))
        k = kt if kt > 0 else 800.0            # no links (kt 0): the law at its reference kt
        c = c0 * (k / 800) ** a[0] * (mu / 0.75) ** a[1] * stiffness ** stiff[0]
        phi = math.degrees(math.atan(math.tan(math.radians(phi0)) * (k / 800) ** b[0] * (mu / 0.75) ** b[1]
                                     * stiffness ** stiff[1]))
        o = overlap / stiffness * (k / 800 if by_kt else 1.0)
        return {"kt": kt, friction_knob: mu, "friction_knob": friction_knob, "stiffness_scale": stiffness,
                "phi": fit.value(phi, 0.1, 10, "", 12), "c": fit.value(c, 5.0, 10, "", 12),
                "phi_c0": fit.value(phi, 0.1, 10, "", 12), "lab_seconds": 0.0,
                "overlap": {"mean": o, "max": 2.0 * o}}
    monkeypatch.setattr(cal, "evaluate", evaluate)
    return runs


def _law_inverse(c_t, phi_t, s, a=(0.8, 0.1), b=(-0.3, 0.4), stiff=(0.0, 0.0)):
    """(kt, mu) the fake law gives c_t, phi_t with at springs x s (two linear equations in logs)."""
    A = np.array([[a[0], a[1]], [b[0], b[1]]])
    y = np.array([math.log(c_t / 2000.0) - stiff[0] * math.log(s),
                  math.log(math.tan(math.radians(phi_t)) / math.tan(math.radians(12.0))) - stiff[1] * math.log(s)])
    x = np.linalg.solve(A, y)
    return 800.0 * math.exp(x[0]), 0.75 * math.exp(x[1])


def test_calibration_finds_the_parameters_of_a_known_soil(monkeypatch):
    """Against a known power law the search lands on the target within its tolerance in a few runs
    (three probes and Newton steps), and the parameters are the law's inverse."""
    from soil_lab.calibrate import Target, calibrate
    runs = _fake_lab(monkeypatch)
    kt_true, mu_true = 500.0, 0.4
    c_t = 2000.0 * (kt_true / 800) ** 0.8 * (mu_true / 0.75) ** 0.1
    phi_t = math.degrees(math.atan(math.tan(math.radians(12.0)) * (kt_true / 800) ** -0.3 * (mu_true / 0.75) ** 0.4))
    rec = calibrate(scene(), "soil", Target(phi_t, c_t), Plan(), max_runs=10, tolerance=0.01)
    assert rec["status"] == "reached" and rec["lab_runs"] <= 6, rec["lab_runs"]
    assert rec["result"]["kt"] == pytest.approx(kt_true, rel=0.05)
    assert rec["result"]["mu"] == pytest.approx(mu_true, rel=0.1)
    assert len(runs) == rec["lab_runs"] and runs[:3] == [(800.0, 0.75), (1600.0, 0.75), (800.0, 1.5)]


def test_calibration_stiffens_the_springs_until_the_overlaps_hold(monkeypatch):
    """A run nearest the target so far whose overlaps at the peaks exceed the bound (mean 0.1, max
    0.3 of the smaller radius) raises every spring by what it missed by (x 1.1) for the runs after it:
    with overlaps 0.25 / s (mean) and 0.5 / s (max) the first run at s = 1 misses the mean bound by 2.5,
    so the search goes on at s = 2.75 (mean 0.091, max 0.18) and lands on the target there, without
    starting its probes again; the record keeps both stiffnesses' runs, and the materials it writes
    carry the springs x 2.75, dashpots x sqrt(2.75)."""
    from soil_lab.calibrate import Target, calibrate
    runs = _fake_lab(monkeypatch, overlap=0.25)
    kt_true, mu_true = 500.0, 0.4
    c_t = 2000.0 * (kt_true / 800) ** 0.8 * (mu_true / 0.75) ** 0.1
    phi_t = math.degrees(math.atan(math.tan(math.radians(12.0)) * (kt_true / 800) ** -0.3 * (mu_true / 0.75) ** 0.4))
    rec = calibrate(scene(), "soil", Target(phi_t, c_t), Plan(), max_runs=12, tolerance=0.01)
    scales = [h["stiffness_scale"] for h in rec["history"]]
    assert scales[0] == 1.0 and all(x == pytest.approx(2.75) for x in scales[1:]), scales
    assert rec["status"] == "reached" and rec["result"]["stiffness_scale"] == pytest.approx(2.75)
    assert runs[:3] == [(800.0, 0.75), (1600.0, 0.75), (800.0, 1.5)]        # the probes, once
    soil = rec["materials"]["soil"]
    assert soil["kn"] == pytest.approx(1200 * 2.75) and soil["eta_n"] == pytest.approx(1.3 * math.sqrt(2.75), rel=1e-5)
    assert soil["kt"] == pytest.approx(rec["result"]["kt"], rel=1e-5) and rec["time"] == {"dt": "auto"}


def test_a_probe_over_the_bound_does_not_stiffen_the_springs(monkeypatch):
    """The links press the elements (overlap 0.08 kt / 800 / s): the start (k_t 800: max 0.16) and
    the target (k_t 500) keep the bound, the k_t x 2 probe (max 0.32) breaks it.  The probe is far
    from the target, so the springs stay as they are and the search lands at s = 1 (stiffening for
    the probe took the springs x 277 in 7 runs toward a band end, measured)."""
    from soil_lab.calibrate import Target, calibrate
    _fake_lab(monkeypatch, overlap=0.08, by_kt=True)
    kt_true, mu_true = 500.0, 0.4
    c_t = 2000.0 * (kt_true / 800) ** 0.8 * (mu_true / 0.75) ** 0.1
    phi_t = math.degrees(math.atan(math.tan(math.radians(12.0)) * (kt_true / 800) ** -0.3 * (mu_true / 0.75) ** 0.4))
    rec = calibrate(scene(), "soil", Target(phi_t, c_t), Plan(), max_runs=10, tolerance=0.01)
    assert rec["history"][1]["overlap"]["max"] > 0.3                       # the probe broke it
    assert {h["stiffness_scale"] for h in rec["history"]} == {1.0}
    assert rec["status"] == "reached" and rec["result"]["kt"] == pytest.approx(kt_true, rel=0.05)


def test_the_model_learns_what_the_springs_do_to_the_soil(monkeypatch):
    """Stiffer springs raise c (s^0.3) and phi (tan phi s^0.1), as measured on the poured soil.  The
    start breaks the bound (mean 0.25 / s), so the runs after it are at s = 2.75, where the start's
    knobs give another soil; the model's log s terms (fitted once the runs determine them) carry the
    search to the law's inverse at s = 2.75, within the tolerance and the bound."""
    from soil_lab.calibrate import Target, calibrate
    stiff = (0.3, 0.1)
    _fake_lab(monkeypatch, overlap=0.25, stiff=stiff)
    c_t, phi_t = 1500.0, 14.0
    rec = calibrate(scene(), "soil", Target(phi_t, c_t), Plan(), max_runs=12, tolerance=0.01)
    assert rec["status"] == "reached", [(h["kt"], h["mu"], h["stiffness_scale"]) for h in rec["history"]]
    s = rec["result"]["stiffness_scale"]
    assert s == pytest.approx(2.75) and rec["result"]["overlap"]["max"] <= 0.3
    kt, mu = _law_inverse(c_t, phi_t, s, stiff=stiff)
    assert rec["result"]["kt"] == pytest.approx(kt, rel=0.05) and rec["result"]["mu"] == pytest.approx(mu, rel=0.1)
    assert rec["sensitivities"]["dlogc_dlogs"] == pytest.approx(0.3, abs=1e-6)


def test_tool_calibration_steps_the_tool_friction_into_the_band(monkeypatch):
    """The tool's mu for delta in its band: against a known interface law tan(delta) = 0.8 mu_tool
    the search starts at the scene's tool mu (0.75: delta 31 deg) and lands in the middle half of 11-21
    deg (mid-band tan 16 deg / 0.8 = 0.358) within two runs; from mu 0.2 (delta 9.1 deg) likewise, and
    from 0.27 (delta 12.1 deg: in the band, off its middle) it steps on to the middle too; a band the law cannot give (the tool's friction capped
    at 0.5, as a sample that rolls instead of sliding would: delta at most 21.8 deg) says so."""
    import soil_lab.calibrate as cal
    seen, cap = [], [math.inf]

    def evaluate_tool(scene, material, soil, tool_mu, plan, friction_knob="mu"):
        seen.append(tool_mu)
        d = math.degrees(math.atan(0.8 * min(tool_mu, cap[0])))
        return {"mu": tool_mu, "delta": fit.value(d, 0.1, 10, "", 12), "adhesion": fit.value(0.0, 1.0, 10, "", 12),
                "tests": [], "lab_seconds": 0.0}
    monkeypatch.setattr(cal, "evaluate_tool", evaluate_tool)
    soil = {"kt": 800.0, "mu": 0.75, "stiffness_scale": 1.0}
    rec = cal.calibrate_tool(scene(), "soil", soil, (11.0, 21.0), Plan())
    assert rec["status"] == "reached" and 11.0 <= rec["result"]["wall_friction_angle_deg"]["value"] <= 21.0
    assert seen[0] == 0.75 and len(seen) == 2 and seen[1] == pytest.approx(math.tan(math.radians(16.0)) / 0.8)
    for mu0 in (0.2, 0.27):
        seen.clear()
        d = read_yaml(ROOT / "scenes" / "small" / "fig12_simple_soil.yaml")
        d["materials"]["wall"]["mu"] = mu0
        rec = cal.calibrate_tool(scene_from_dict(d, f"<tool mu {mu0}>"), "soil", soil, (11.0, 21.0), Plan())
        assert len(seen) == 2 and 13.5 <= rec["result"]["wall_friction_angle_deg"]["value"] <= 18.5, seen
    seen.clear()
    cap[0] = 0.5
    rec = cal.calibrate_tool(scene(), "soil", soil, (30.0, 40.0), Plan(), max_runs=3)
    assert rec["status"] == "not reached" and "outside" in rec["why"] and all(m <= 0.75 * 4 ** 3 for m in seen)


def test_calibration_says_when_a_soil_is_out_of_reach(monkeypatch):
    """phi barely follows the knobs (as with links): a target 30 deg above is not reached; the record
    says so, keeps the nearest run and stays within the knobs' bounds (1/8 to 8 x the start)."""
    from soil_lab.calibrate import Target, calibrate
    runs = _fake_lab(monkeypatch, b=(-0.02, 0.02))
    rec = calibrate(scene(), "soil", Target(45.0, 2000.0), Plan(), max_runs=8)
    assert rec["status"] == "not reached" and rec["why"]
    assert all(100.0 - 1e-9 <= kt <= 6400.0 + 1e-9 and 0.75 / 8 - 1e-12 <= mu <= 6.0 + 1e-12 for kt, mu in runs)


def test_friction_calibration_of_a_soil_without_links(monkeypatch):
    """A soil without links: mu alone, for the friction angle of the line through the origin.  Against
    a known law tan(phi) = tan(12 deg) (mu / 0.75)^0.4 the search lands within 0.2 deg in a few runs
    (the scene's mu, then x 2 or / 2, then Newton steps) and its mu is the law's inverse; a target
    the law cannot give within the bounds (mu up to 8 x the start) is "not reached", with the reason."""
    from soil_lab.calibrate import calibrate_friction
    runs = _fake_lab(monkeypatch)
    sc = poured(0.75)
    mu_true = 0.3
    phi_t = math.degrees(math.atan(math.tan(math.radians(12.0)) * (mu_true / 0.75) ** 0.4))
    rec = calibrate_friction(sc, "soil", phi_t, Plan(), max_runs=8, tolerance=0.01)
    assert rec["status"] == "reached" and rec["knobs"] == ["mu"] and rec["lab_runs"] <= 5, rec["lab_runs"]
    assert rec["result"]["mu"] == pytest.approx(mu_true, rel=0.05)
    assert runs[:2] == [(0.0, 0.75), (0.0, 0.375)]           # no links: kt stays 0
    assert "kt" not in rec["material_yaml"]["soil"]
    runs.clear()
    rec = calibrate_friction(sc, "soil", 40.0, Plan(), max_runs=6)
    assert rec["status"] == "not reached" and "rolling" in rec["why"]
    assert all(mu <= 6.0 + 1e-12 for _, mu in runs)


@pytest.mark.parametrize("scene_name,args,key", [("fig12_simple_soil", ["--phi", "95", "--c", "1000"], "--phi"),
                                                 ("fig12_simple_soil", ["--phi", "20"], "--c"),
                                                 ("fig12_simple_soil", ["--phi", "20", "--c", "-5"], "--c"),
                                                 ("cut_no_tension", ["--phi", "20", "--c", "1000"], "materials.soil.kt"),
                                                 ("fig12_simple_soil", ["--phi", "20", "--c", "1000", "--verify", "0"],
                                                  "--verify"),
                                                 ("fig12_simple_soil", ["--phi", "20", "--c", "1000", "--resume",
                                                                        "nothing.json"], "--resume"),
                                                 ("fig12_simple_soil", ["--phi", "20", "--c", "1000", "--resume",
                                                                        "rec.json"], "plan.samples"),
                                                 ("fig12_simple_soil", ["--phi", "20", "--c", "1000", "--resume",
                                                                        "rec.json", "--samples", "8", "--friction-knob",
                                                                        "mu_r", "--mu", "0.1"], "knobs")])
def test_calibrate_bad_input_is_one_line(tmp_path, scene_name, args, key):
    """One line, exit 2, no record: a bad target, a material without links, the pooled search without a
    check, and a record to resume that is missing, ran another protocol or searched another knob."""
    from soil_lab.lab import Plan, resolved
    from native_model import load_scene
    sc = load_scene(ROOT / f"scenes/small/{scene_name}.yaml")
    plan = Plan(samples=8, size=(0.04, 0.04), strain_max=0.15, rate=0.25)
    (tmp_path / "rec.json").write_text(json.dumps({
        "plan": {"pressures": list(resolved(sc, plan).pressures), "samples": 8, "size": [0.04, 0.04],
                 "strain_max": 0.15, "rate": 0.25}, "knobs": ["stiffness_scale", "kt", "mu"], "material": "soil",
        "history": [{"kt": 800.0, "mu": 0.75, "stiffness_scale": 1.0, "tests": []}]}))
    cmd = [sys.executable, "-m", "soil_lab", "calibrate", str(ROOT / f"scenes/small/{scene_name}.yaml"),
           "--out", str(tmp_path / "c"), "--quiet"] + args
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp_path)
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2 and len(lines) == 1 and key in lines[0], p.stderr
    assert not (tmp_path / "c" / "calibration.json").exists()


def _synthetic_lab(rng, phi, c, delta, c_a, rho, width):
    """A lab record of 3 x 3 biaxial and interface tests drawn about a known soil (scatter of the
    size the paper soil's lab shows)."""
    A = (1 + math.sin(math.radians(phi))) / (1 - math.sin(math.radians(phi)))
    biax, inter = [], []
    for p in (500.0, 1000.0, 2000.0):
        for _ in range(3):
            biax.append({"rate": 0.25, "pressure": p, "sigma3_peak": p, "bulk_density": rho + rng.normal(0, 20),
                         "sigma1_peak": A * p + 2 * c * math.sqrt(A) + rng.normal(0, 400)})
            sn = p * (1 + rng.normal(0, 0.05))
            inter.append({"pressure": p, "sigma_n": sn,
                          "tau": c_a + sn * math.tan(math.radians(delta)) + rng.normal(0, 60)})
    return {"plan": {"rate": 0.25}, "links": True, "depth_m": width, "tests": {"biaxial": biax, "interface": inter}}


def test_theory_band_from_joint_draws_covers_the_true_draft_and_is_narrower_than_the_corners():
    """The earthmoving equation's band from the joint uncertainty of the lab's readings (a bootstrap
    of the tests within each stress, phi and c refitted together): over 100 synthetic labs drawn about
    a known soil (phi 20 deg, c 2 kPa, delta 15 deg, c_a 300 Pa) its 95 % band holds the true draft in
    at least 80 % of them (measured 91 % over 200: a percentile bootstrap of 9 tests is a little
    short), and it is narrower than the band from the corners of the separate intervals, every time;
    the draws' draft equals blade_force's for the same readings."""
    from soil_lab import theory
    rng = np.random.default_rng(1)
    truth = dict(phi=20.0, c=2000.0, delta=15.0, c_a=300.0, rho=1600.0, width=0.042)
    g, depth = 9.81, 0.035
    true = theory.blade_force(depth, truth["rho"] * g, truth["phi"], truth["c"], truth["delta"], truth["c_a"],
                              width=truth["width"])["draft"]
    assert theory.drafts(depth, [truth["rho"] * g], [truth["phi"]], [truth["c"]], [truth["delta"]], [truth["c_a"]],
                         width=truth["width"])[0] == pytest.approx(true, rel=1e-12)
    hits = 0
    for trial in range(100):
        lab = _synthetic_lab(rng, **truth)
        lo, hi = theory.draft_band(lab, g, depth, theory.reading_draws(lab, draws=200, seed=trial))
        hits += lo <= true <= hi
        b = lab["tests"]["biaxial"]
        phi, c, _ = fit.mohr_coulomb([t["sigma3_peak"] for t in b], [t["sigma1_peak"] for t in b], "")
        d, ca = fit.coulomb([t["sigma_n"] for t in lab["tests"]["interface"]],
                            [t["tau"] for t in lab["tests"]["interface"]], "")
        rho = fit.mean_value([t["bulk_density"] for t in b], "")
        corner = [theory.blade_force(depth, rho["ci95"][k] * g, phi["ci95"][k], max(c["ci95"][k], 0.0),
                                     d["ci95"][k], max(ca["ci95"][k], 0.0), width=truth["width"])["draft"]
                  for k in (0, 1)]
        assert hi - lo < corner[1] - corner[0]
    assert hits >= 80, hits


def test_ratio_interval_is_the_t_interval_over_a_fixed_theory_and_covers_the_true_ratio():
    """Against an equation without scatter (every draw the same draft T) the ratio's interval is the
    DEM mean's t interval over T (to the draws' Monte Carlo error, 2 %); with scatter on both sides
    (4 packings about 60 N, the theory's draws lognormal about 100 N, 10 %) the 95 % interval holds
    the true ratio 0.6 in at least 90 of 100 trials."""
    from postprocess.stats import mean_ci
    from soil_lab.theory import ratio_interval
    dem = [52.0, 61.0, 58.0, 70.0]
    mean, ci, _ = mean_ci(dem)
    lo, hi = ratio_interval(dem, np.full(20000, 100.0))
    assert lo == pytest.approx((mean - ci) / 100.0, rel=0.02) and hi == pytest.approx((mean + ci) / 100.0, rel=0.02)
    rng = np.random.default_rng(3)
    hits = 0
    for trial in range(100):
        d = rng.normal(60.0, 8.0, 4)
        th = 100.0 * np.exp(rng.normal(0.0, 0.1) + rng.normal(0.0, 0.1, 2000))   # a lab read off by its own error
        lo, hi = ratio_interval(d, th, seed=trial)
        hits += lo <= 0.6 <= hi
    assert hits >= 90, hits


def test_a_packings_tests_start_from_copies_of_one_linked_sample(monkeypatch):
    """Every biaxial test of one packing starts from a copy of its sample seated and linked once (the
    next stress does not seat it again): the tests, curves and readings are the same to the last bit
    as with each test seating its own sample, and the seating runs once per packing, not per test."""
    import soil_lab.lab as lab
    sc = scene()
    plan = resolved(sc, Plan(pressures=(300.0, 900.0), samples=1, size=SMALL, strain_max=0.04, rate_check=0.0,
                             tests=("biaxial",)))
    seatings = []
    real = lab.linked_cell

    def counted(*args, **kw):
        seatings.append(args[3])
        return real(*args, **kw)
    monkeypatch.setattr(lab, "linked_cell", counted)
    shared, curves = run_biaxial(sc, plan, progress=False)
    assert seatings == [1]
    seat = lab.seated_cell
    monkeypatch.setattr(lab, "seated_cell", lambda *a, linked=None, **kw: seat(*a, linked=None, **kw))
    alone, curves_alone = run_biaxial(sc, plan, progress=False)
    assert seatings == [1, 1, 1]
    assert curves == curves_alone
    strip = [{k: v for k, v in t.items() if k != "seconds"} for t in shared]
    assert strip == [{k: v for k, v in t.items() if k != "seconds"} for t in alone]


def test_seating_judges_the_window_mean_when_a_wall_chatters(monkeypatch):
    """A wall that reads 1 % low with an 8 % spike every 7th interval (what a stiff poured sample's
    chattering element does, measured on the sandy loam) never holds 2 % for 10 intervals in a row;
    judged on the mean of 10 intervals (1 % low plus at most 2 spikes: within 0.7 %) it seats at the
    10th interval after the window fills."""
    from soil_lab import protocols

    class Clock:
        t, dt, source = 0.0, 1e-6, "fake"

        def stop(self, name):            # the seated platen is stopped (protocols' cell interface)
            pass

    count = {"n": 0}

    def fake_interval(cell, targets, modulus, st, integral):
        count["n"] += 1
        cell.t += st.servo_steps * cell.dt
        f = 1.08 if count["n"] % 7 == 0 else 0.99
        return None, {n: f * p for n, p in targets.items()}

    monkeypatch.setattr(protocols, "_interval", fake_interval)
    strict = Settings(max_seat_time=0.05)
    with pytest.raises(protocols.NotSeated, match="--seat-window"):
        protocols.consolidate(Clock(), {"left": 1000.0}, 1e6, strict)
    count["n"] = 0
    cell = Clock()
    took = protocols.consolidate(cell, {"left": 1000.0}, 1e6, Settings(max_seat_time=0.05, seat_window=10))
    assert count["n"] == 10
    assert took == pytest.approx(10 * 50 * 1e-6)


def test_the_model_steps_within_a_trust_region_that_shrinks_when_a_step_overshoots(monkeypatch):
    """Readings as scattered as 4 packings give (c hardly moving with k_t over the probes) ask for a
    far step; it is held to a factor of 2 per knob.  A step that lands farther from the target than
    the best run so far halves the region (in log) for the next."""
    import soil_lab.calibrate as cal
    from soil_lab.calibrate import Target, calibrate, model_step
    mk = lambda kt, mu, phi, c: {"kt": kt, "mu": mu, "stiffness_scale": 1.0, "phi": fit.value(phi, 0.1, 10, "", 12),
                                 "c": fit.value(c, 5.0, 10, "", 12)}
    runs = [mk(800.0, 0.75, 20.0, 2000.0), mk(1600.0, 0.75, 19.0, 2080.0), mk(800.0, 1.5, 24.0, 2010.0)]
    kt, mu, _ = model_step(runs, Target(20.0, 1400.0), (800.0, 0.75))
    assert kt == pytest.approx(800.0 / 2.0) and 0.75 / 2.0 <= mu <= 1.5          # the model asked for k_t / 1000
    _fake_lab(monkeypatch)
    evaluate, seen, limits = cal.evaluate, [], []

    def overshooting(scene, material, kt, mu, plan, stiffness=1.0, friction_knob="mu"):
        run = evaluate(scene, material, kt, mu, plan, stiffness, friction_knob)
        seen.append(run)
        if len(seen) == 4:                     # the first model step lands 15 deg off
            run["phi"] = fit.value(run["phi"]["value"] + 15.0, 0.1, 10, "", 12)
        return run
    real_step = cal.model_step

    def step(history, target, start, fk="mu", s=None, limit=math.log(2.0)):
        limits.append(limit)
        return real_step(history, target, start, fk, s, limit)
    monkeypatch.setattr(cal, "evaluate", overshooting)
    monkeypatch.setattr(cal, "model_step", step)
    calibrate(scene(), "soil", Target(14.0, 1500.0), Plan(), max_runs=6, tolerance=0.01)
    assert limits[0] == pytest.approx(math.log(2.0)) and limits[1] == pytest.approx(0.5 * math.log(2.0)), limits


def test_a_soil_found_on_lucky_packings_fails_its_verification(monkeypatch):
    """The search's packings read the known law; other packings read phi 8 deg higher (as the band's
    dry end did: 35.5 deg on the search's 4 packings, 29.5 [25.7, 33.3] on 8 others).  With verify 8
    the soil found is read on seeds 4-11 (after the search's 1-3): the target is outside that
    reading, so the record says "not reached" and why; where other packings read alike it is
    verified, and the Markdown says which."""
    import soil_lab.calibrate as cal
    from soil_lab.calibrate import Target, calibrate, markdown
    _fake_lab(monkeypatch)
    law, plans = cal.evaluate, []

    def packings(shift):
        def evaluate(scene, material, kt, mu, plan, stiffness=1.0, friction_knob="mu"):
            plans.append(plan)
            run = law(scene, material, kt, mu, plan, stiffness, friction_knob)
            if plan.first_seed > 1:
                run["phi"] = fit.value(run["phi"]["value"] + shift, 0.1, 10, "", 12)
            return run
        return evaluate
    c_t = 2000.0 * (500 / 800) ** 0.8 * (0.4 / 0.75) ** 0.1
    phi_t = math.degrees(math.atan(math.tan(math.radians(12.0)) * (500 / 800) ** -0.3 * (0.4 / 0.75) ** 0.4))
    for shift, verified in ((8.0, False), (0.0, True)):
        plans.clear()
        monkeypatch.setattr(cal, "evaluate", packings(shift))
        rec = calibrate(scene(), "soil", Target(phi_t, c_t), Plan(), max_runs=10, tolerance=0.01, verify=8)
        v = rec["verification"]
        assert plans[-1].first_seed == 4 and plans[-1].samples == 8 and v["seeds"] == [4, 11]
        assert all(p.first_seed == 1 and p.samples == 3 for p in plans[:-1])
        assert v["verified"] is verified and (rec["status"] == "reached") is verified
        assert verified or "outside" in rec["why"]
        assert ("**verified**" in markdown({**rec, "command": ""})) is verified


def _synthetic_record(noise, rng, kt_true=30000.0, mu_true=0.12):
    """A calibration record whose runs' peaks follow a known Mohr-Coulomb law in (k_t, mu_r):
    tan(45 + phi/2)^2 = N, K = 2 c sqrt(N), log N and log K linear in the knobs' logs, with a
    relative scatter ``noise`` on each peak (8 packings, 3 stresses a run)."""
    n = lambda kt, mu: math.exp(math.log(2.2) + 0.3 * math.log(kt / kt_true) + 0.25 * math.log(mu / mu_true))
    k = lambda kt, mu: math.exp(math.log(4.0e4) + 0.9 * math.log(kt / kt_true) - 0.02 * math.log(mu / mu_true))
    runs = []
    for kt, mu in ((34500.0, 0.034), (69000.0, 0.034), (34500.0, 0.068), (31130.0, 0.106), (29870.0, 0.162)):
        tests = [{"pressure": p, "seed": sd, "sigma3_peak": p, "sigma1_peak": (n(kt, mu) * p + k(kt, mu)) * (1 + noise * rng.normal())}
                 for p in (1000.0, 4000.0, 16000.0) for sd in range(1, 9)]
        runs.append({"kt": kt, "mu_r": mu, "stiffness_scale": 145.0, "tests": tests})
    N0, K0 = 2.2, 4.0e4
    phi = math.degrees(2 * math.atan(math.sqrt(N0)) - math.pi / 2)
    c = K0 / (2 * math.sqrt(N0))
    return {"knobs": ["stiffness_scale", "kt", "mu_r"], "history": runs,
            "target": {"friction_angle_deg": phi, "cohesion_pa": c}}, phi, c


def test_the_pooled_fit_recovers_the_knobs_of_a_known_law():
    """soil_lab.pooled on a search's runs whose peaks follow a known law: without scatter it finds
    the law's knobs for the target (1e-6) and a zero-width interval; with 4 % scatter on every peak
    the knobs near the law's and the interval around the target, narrower than the last run's alone."""
    from soil_lab.pooled import pooled
    rng = np.random.default_rng(4)
    rec, phi, c = _synthetic_record(0.0, rng)
    out = pooled(rec)
    assert out["kt"] == pytest.approx(30000.0, rel=1e-6) and out["mu_r"] == pytest.approx(0.12, rel=1e-6)
    assert out["friction_angle_deg"]["ci95"] == pytest.approx([phi, phi], abs=1e-6)
    assert out["tests"] == 120 and out["runs"] == 5
    rec, phi, c = _synthetic_record(0.04, rng)
    out = pooled(rec)
    # k_t is well determined; mu_r moves N by its 0.25 power only (as measured on the wet end), so
    # its value is loose (over 10 seeds of this record: k_t within 2 %, mu_r within 41 %)
    assert out["kt"] == pytest.approx(30000.0, rel=0.05) and out["mu_r"] == pytest.approx(0.12, rel=0.5)
    lo, hi = out["friction_angle_deg"]["ci95"]
    # one run alone (the last: 24 peaks): its line's slope and the phi interval it gives
    t = rec["history"][-1]["tests"]
    (slope, _), cov = np.polyfit([x["sigma3_peak"] for x in t], [x["sigma1_peak"] for x in t], 1, cov=True)
    phi_of = lambda n: math.degrees(2 * math.atan(math.sqrt(n)) - math.pi / 2)
    one = phi_of(slope + 1.96 * math.sqrt(cov[0, 0])) - phi_of(slope - 1.96 * math.sqrt(cov[0, 0]))
    assert lo < phi < hi and hi - lo < one, (lo, hi, one)       # 0.52-0.98 of it over 10 seeds
    lo, hi = out["cohesion_pa"]["ci95"]
    assert lo < c < hi


def test_pooled_on_a_record_that_cannot_fit_is_one_line(tmp_path):
    import subprocess
    import sys
    rec, _, _ = _synthetic_record(0.0, np.random.default_rng(1))
    rec["history"] = rec["history"][:2]
    f = tmp_path / "calibration.json"
    f.write_text(json.dumps(rec))
    p = subprocess.run([sys.executable, "-m", "soil_lab", "pooled", str(f)], capture_output=True, text=True)
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2 and len(lines) == 1 and "2 knob pairs" in lines[0]
    rec["history"] = _synthetic_record(0.0, np.random.default_rng(1))[0]["history"]
    f.write_text(json.dumps(rec))
    p = subprocess.run([sys.executable, "-m", "soil_lab", "pooled", str(f), "--out", str(tmp_path / "o.json")],
                       capture_output=True, text=True)
    assert p.returncode == 0 and "pooled fit of 120 peaks" in p.stdout
    assert json.loads((tmp_path / "o.json").read_text())["kt"] == pytest.approx(30000.0, rel=1e-6)


def _peaks_lab(monkeypatch, noise=0.04, kt_true=30000.0, mu_true=0.12, shift=None):
    """Replace the lab run by packings whose peaks follow a known Mohr-Coulomb law in (k_t, mu_r)
    (log N and log K linear in the knobs' logs: the form the pooled fit takes), each peak off the law
    by a relative scatter ``noise`` drawn from its (seed, stress) alone, so a packing reads alike at
    any knobs, as a real packing's disorder does; ``shift(seed)``: a further factor on a seed's
    peaks (packings that read high).  Readings (phi, c) from the line through the run's own peaks.
    Returns the list of (kt, mu_r, first seed, samples) the search ran."""
    import soil_lab.calibrate as cal
    from soil_lab.fit import mohr_coulomb
    n = lambda kt, mu: math.exp(math.log(2.2) + 0.3 * math.log(kt / kt_true) + 0.25 * math.log(mu / mu_true))
    k = lambda kt, mu: math.exp(math.log(4.0e4) + 0.9 * math.log(kt / kt_true) - 0.02 * math.log(mu / mu_true))
    calls = []

    def evaluate(scene, material, kt, mu, plan, stiffness=1.0, friction_knob="mu"):
        calls.append((kt, mu, plan.first_seed, plan.samples))
        tests = []
        for p in (1000.0, 4000.0, 16000.0):
            for sd in range(plan.first_seed, plan.first_seed + plan.samples):
                e = np.random.default_rng([sd, int(p)]).normal()
                f = (1 + noise * e) * (shift(sd) if shift else 1.0)
                tests.append({"pressure": p, "seed": sd, "sigma3_peak": p, "sigma1_peak": (n(kt, mu) * p + k(kt, mu)) * f})
        phi, c, _ = mohr_coulomb([t["sigma3_peak"] for t in tests], [t["sigma1_peak"] for t in tests], "fake")
        return {"kt": kt, friction_knob: mu, "friction_knob": friction_knob, "stiffness_scale": stiffness,
                "phi": phi, "c": c, "phi_c0": phi, "lab_seconds": 0.0, "tests": tests,
                "overlap": {"mean": 0.05, "max": 0.1}}
    monkeypatch.setattr(cal, "evaluate", evaluate)
    N0, K0 = 2.2, 4.0e4
    return calls, math.degrees(2 * math.atan(math.sqrt(N0)) - math.pi / 2), K0 / (2 * math.sqrt(N0))


def test_the_pooled_search_settles_on_the_law_and_checks_it_on_packings_it_never_used(monkeypatch):
    """Against packings that scatter their peaks by 4 % (a run's own phi interval some +-3 deg) the
    pooled search (probes, then steps on the fit of every peak so far) settles near the law's knobs for
    the target and reads them on seeds 9-16 (the search's own are 1-8): reached, the result that
    check's reading, the knobs within 5 % (k_t) and 30 % (mu_r: N follows it by its 0.25 power
    only) of the law's."""
    from soil_lab.calibrate import Target, calibrate, markdown
    calls, phi, c = _peaks_lab(monkeypatch)
    rec = calibrate(scene(), "soil", Target(phi, c), Plan(samples=8), max_runs=12, start=(34500.0, 0.05),
                    friction_knob="mu_r", verify=8, step="pooled")
    assert rec["status"] == "reached", rec["why"]
    assert calls[:3] == [(34500.0, 0.05, 1, 8), (69000.0, 0.05, 1, 8), (34500.0, 0.1, 1, 8)]
    assert all(cl[2:] == (1, 8) for cl in calls[:-1]) and calls[-1][2:] == (9, 8)
    v = rec["verification"]
    assert v["role"] == "check" and v["seeds"] == [9, 16] and rec["history"][-1] is v
    assert rec["result"]["kt"] == pytest.approx(30000.0, rel=0.05) and rec["result"]["mu_r"] == pytest.approx(0.12, rel=0.3)
    assert rec["result"]["friction_angle_deg"] == v["phi"]
    md = markdown({**rec, "command": ""})
    assert f"| check {len(rec['history'])} (seeds 9-16) **result** |" in md and "**verified**" in md


def test_a_failed_check_joins_the_fit_and_the_next_reads_other_packings(monkeypatch):
    """Seeds 9-16 read 30 % high (a lucky set the other way): the first check fails, its peaks join
    the fit (which then sits between the two sets), and the next check reads seeds 17-24, which read
    as the search's own: the search goes on instead of stopping on one reading."""
    from soil_lab.calibrate import Target, calibrate
    calls, phi, c = _peaks_lab(monkeypatch, shift=lambda sd: 1.3 if 9 <= sd <= 16 else 1.0)
    rec = calibrate(scene(), "soil", Target(phi, c), Plan(samples=8), max_runs=14, start=(34500.0, 0.05),
                    friction_knob="mu_r", verify=8, step="pooled")
    checks = [h for h in rec["history"] if h.get("role") == "check"]
    assert checks[0]["seeds"] == [9, 16] and not checks[0]["verified"]
    assert [cl[2] for cl in calls if cl[3] == 8 and cl[2] > 1][:2] == [9, 17]
    assert len(checks) >= 2 and checks[1]["seeds"] == [17, 24]


def test_a_search_resumed_from_its_record_keeps_its_runs_and_skips_the_probes(monkeypatch, tmp_path):
    """A search stopped after its probes (max_runs 3) and resumed from its record runs no probe again:
    the record's three runs come first, the new runs step from them, and it ends as the search run
    at one go does (the same knobs: the fake lab is deterministic)."""
    from soil_lab.calibrate import Target, calibrate
    calls, phi, c = _peaks_lab(monkeypatch)
    kw = dict(start=(34500.0, 0.05), friction_knob="mu_r", verify=8, step="pooled")
    whole = calibrate(scene(), "soil", Target(phi, c), Plan(samples=8), max_runs=12, **kw)
    first = calibrate(scene(), "soil", Target(phi, c), Plan(samples=8), max_runs=3, **kw)
    assert first["status"] == "not reached" and "did not settle" in first["why"]
    calls.clear()
    rec = calibrate(scene(), "soil", Target(phi, c), Plan(samples=8), max_runs=12, resumed=first["history"], **kw)
    assert len(calls) == len(whole["history"]) - 3 and calls[0][:2] != (34500.0, 0.05)
    assert rec["history"][:3] == first["history"]
    assert rec["result"]["kt"] == whole["result"]["kt"] and rec["status"] == whole["status"] == "reached"
    from soil_lab.calibrate import markdown
    md = markdown({**rec, "command": "", "wall_seconds": 60.0, "wall_seconds_resumed": 600.0})
    assert "in 1 min (11 min with the searches it resumed)" in md
