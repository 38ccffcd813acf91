"""The laboratory programme on one material of a scene: biaxial tests at several confining stresses
(and a second rate), direct tension when the material has links, the soil sliding on the tool's
material; the readings with their uncertainty (lab.json) and the curves (CSV).

A 3D scene's material is tested in the 3D cell (``cell3d.py``): the compression test is then a
true-triaxial one (six platens, the four sides servo-held at the confining stress), under the same
name (``biaxial``: the curves and readings keep their columns), direct tension between grips of
its bottom and top layers, and the shear box extruded across y (``cell3d.shear_box3``).

Every sample is seated first at the scene's own mean overburden stress (the block's weight over its
width, halved: the stress the block's soil is linked at), linked as the scene links its block
(its form_links tolerance), then brought to the test's stress.
"""
import copy
import sys
import time
from dataclasses import asdict, dataclass, field
from typing import Optional, Tuple

import numpy as np

from native_model import SceneError, form_links

from . import fit
from .cell import PLATEN, build_cell, check_material, depth, stiffness_scale, wall_material
from .cell3d import PLATENS3, build_cell3, shear_box3, stiffness_scale3
from .protocols import Settings, biaxial, consolidate, interface, tension

TESTS = ("biaxial", "tension", "interface")


@dataclass(frozen=True)
class Plan:
    """What the lab runs (SI units)."""
    material: str = "soil"
    pressures: Optional[Tuple[float, ...]] = None   # Pa, confining and normal; None: 0.5, 1, 2 x the seat
    samples: int = 3                      # packings (seeds first_seed ... first_seed + samples - 1) per pressure
    first_seed: int = 1
    size: Tuple[float, float] = (0.04, 0.08)   # m, biaxial and tension sample (width, height)
    rate: float = 0.25                    # 1/s, axial strain rate of the biaxial tests
    rate_check: float = 0.5               # the second rate, a fraction of ``rate`` (one sample a pressure; 0: none)
    strain_max: float = 0.30              # biaxial axial strain at the end (the paper soil peaks at 10-25 %)
    tension_rate: float = 0.25            # 1/s
    tension_strain_max: float = 0.5
    interface_size: Tuple[float, float] = (0.04, 0.012)
    slide_speed: float = 0.01             # m/s
    slide_travel: float = 0.006           # m
    seat_pressure: Optional[float] = None  # Pa; None: the scene's mean overburden stress
    jitter: Optional[float] = None        # hex packings: None takes the block's
    tests: Tuple[str, ...] = TESTS
    threads: int = 1
    settings: Settings = field(default_factory=Settings)


def three(scene):
    return getattr(scene, "dimensions", 2) == 3


def cell_depth(scene):
    """The depth a cell's stresses are over: the 2D mass model's; 1 in 3D (whole stresses)."""
    return 1.0 if three(scene) else depth(scene)


def modulus_scale(scene, material):
    return stiffness_scale3(scene, material) if three(scene) else stiffness_scale(scene, material)


def seat_pressure(scene, d):
    """The block's mean overburden stress (Pa): half its weight over its width and depth (3D: over
    its footprint)."""
    mass, _ = scene.masses()
    if three(scene):
        L, W = scene.block["size"][:2]
        return 0.5 * float(np.linalg.norm(scene.gravity)) * float(mass[~scene.fixed].sum()) / (L * W)
    g = float(np.hypot(*scene.gravity))
    return 0.5 * g * float(mass[~scene.fixed].sum()) / (scene.block["size"][0] * d)


def sample_size(scene, size):
    """The compression and tension sample's size: (width, height) in 2D; in 3D (length, width,
    height), a (width, height) pair meaning a square section."""
    if three(scene) and len(size) == 2:
        return (size[0], size[0], size[1])
    return tuple(size)


def interface_size(scene, size):
    """The shear box sample: (length, height) in 2D; in 3D (length, width, height), a (length,
    height) pair meaning half the length across."""
    if three(scene) and len(size) == 2:
        return (size[0], 0.5 * size[0], size[1])
    return tuple(size)


def check_plan(scene, plan):
    """One line for what a scene's dimensions cannot run."""
    if three(scene):
        if len(plan.size) not in (2, 3):
            raise SceneError(scene.source, "--size", f"{plan.size}: give the sample's length,width,height (m)",
                             "e.g. --size 0.02,0.02,0.04 (or width,height for a square section)")
    elif len(plan.size) != 2:
        raise SceneError(scene.source, "--size", f"{plan.size}: a 2D sample is width,height (m)", "e.g. --size 0.04,0.08")


def resolved(scene, plan):
    """The plan with its defaults filled from the scene: the seat stress and the pressures."""
    from dataclasses import replace
    check_plan(scene, plan)
    seat = plan.seat_pressure if plan.seat_pressure is not None else seat_pressure(scene, cell_depth(scene))
    if not seat > 0:
        raise SceneError(scene.source, "gravity", "the scene has no weight to seat the lab samples at",
                         "give --seat-pressure (Pa)")
    press = plan.pressures if plan.pressures else tuple(f * seat for f in (0.5, 1.0, 2.0))
    return replace(plan, seat_pressure=seat, pressures=tuple(float(p) for p in press),
                   size=sample_size(scene, plan.size), interface_size=interface_size(scene, plan.interface_size))


def link_tolerance(scene):
    tol = [st["tolerance"] for st in scene.stages if st["kind"] == "form_links"]
    return tol[0] if tol else None


def has_links(scene, material):
    return float(scene.materials[material].get("kt", 0.0)) > 0.0


def deterministic(scene, plan):
    j = scene.block.get("jitter", 0.0) if plan.jitter is None else plan.jitter
    return scene.block["packing"] == "hex" and j == 0


def seeds(scene, plan):
    return [plan.first_seed] if deterministic(scene, plan) else list(range(plan.first_seed, plan.first_seed + plan.samples))


def _say(progress, text):
    if progress:
        print(f"[lab] {text}", file=sys.stderr, flush=True)


def new_cell(scene, material, size, seed, jitter=None, threads=1, walls=None, tool=None):
    """A fresh cell of the scene's dimensions (``cell.build_cell`` or ``cell3d.build_cell3``)."""
    build = build_cell3 if three(scene) else build_cell
    return build(scene, material, size, seed, jitter, threads, walls=walls, tool=tool)


def linked_cell(scene, plan, size, seed, seat_walls, walls=None, tool=None):
    """A sample seated by ``seat_walls`` at the overburden stress and linked as the scene links its
    block: what every test of one packing (seed) starts from, whatever stress it is then taken to."""
    st = plan.settings
    cell = new_cell(scene, plan.material, size, seed, plan.jitter, plan.threads, walls=walls, tool=tool)
    modulus = modulus_scale(scene, plan.material)
    seat = plan.seat_pressure
    if scene.block["packing"] == "poured" and "top" in seat_walls:
        consolidate(cell, {"top": seat}, modulus, st)      # settle it first as a pour does: from the top only
    consolidate(cell, {n: seat for n in seat_walls}, modulus, st)
    tol = link_tolerance(scene)
    links = form_links(cell.sim, tol) if (tol is not None and has_links(scene, plan.material)) else cell.n_links()
    return cell, {"seat_pressure": seat, "links_formed": links}


def seated_cell(scene, plan, size, seed, seat_walls, targets, walls=None, tool=None, linked=None):
    """A sample seated by ``seat_walls`` at the overburden stress, linked as the scene links its
    block, then brought to ``targets`` (platen -> Pa; none: left as seated).  ``linked`` (a dict)
    keeps each packing's linked sample: the next test of that packing starts from a copy of it
    (the whole state: the copy runs on exactly as the original would, tested), not a new seating."""
    key = (tuple(size), seed, tuple(seat_walls))
    if linked is not None and key in linked:
        cell, info = copy.deepcopy(linked[key])
    else:
        cell, info = linked_cell(scene, plan, size, seed, seat_walls, walls, tool)
        if linked is not None:
            linked[key] = copy.deepcopy((cell, info))
    if targets:
        consolidate(cell, targets, modulus_scale(scene, plan.material), plan.settings)
    return cell, info


BOX = ("bottom", "top", "left", "right")


def box(scene):
    """The compression cell's platens."""
    return PLATENS3 if three(scene) else BOX


def run_biaxial(scene, plan, progress):
    st, modulus = plan.settings, modulus_scale(scene, plan.material)
    platens = box(scene)
    tests, curves = [], []
    runs = [(p, s, plan.rate) for p in plan.pressures for s in seeds(scene, plan)]
    if plan.rate_check:
        runs += [(p, seeds(scene, plan)[0], plan.rate * plan.rate_check) for p in plan.pressures]
    linked = {}
    for k, (p, seed, rate) in enumerate(runs):
        t0 = time.perf_counter()
        cell, info = seated_cell(scene, plan, plan.size, seed, platens, {n: p for n in platens}, linked=linked)
        density = cell.solid_mass() / (cell.extent() * cell.depth)
        rows = biaxial(cell, p, rate, plan.strain_max, modulus, st)
        i = fit.peak(rows)
        q = fit.smooth([r["q"] for r in rows], 5)
        tail = [r for r in rows if r["axial_strain"] >= 0.8 * plan.strain_max]
        test = {"test": k, "pressure": p, "seed": seed, "rate": rate, "sigma3_peak": rows[i]["sigma3"],
                "sigma1_peak": rows[i]["sigma3"] + q[i], "q_peak": float(q[i]),
                "axial_strain_at_peak": rows[i]["axial_strain"],
                # element-element overlaps at the peak, over the smaller radius (a calibrated soil keeps
                # them below 0.1 mean and 0.3 max: the linear springs' range)
                "mean_overlap_at_peak": rows[i]["mean_overlap_ratio"],
                "max_overlap_at_peak": rows[i]["max_overlap_ratio"],
                "sigma3_residual": float(np.mean([r["sigma3"] for r in tail])),
                "sigma1_residual": float(np.mean([r["sigma1"] for r in tail])),
                "young_modulus_e50": fit.secant_modulus([r["axial_strain"] for r in rows], q),
                "bulk_density": density, "n_elements": int(cell.sim.scene.n_particles),
                "links_at_start": rows[0]["n_links"], "links_at_end": rows[-1]["n_links"],
                "seconds": time.perf_counter() - t0, **info}
        tests.append(test)
        curves += [{"test": k, "pressure": p, "seed": seed, "rate": rate, **r} for r in rows]
        _say(progress, f"biaxial {k + 1}/{len(runs)}: sigma3 {p:g} Pa, seed {seed}, rate {rate:g}/s: "
                       f"q_peak {test['q_peak']:.4g} Pa at {100 * test['axial_strain_at_peak']:.2g} % "
                       f"({test['seconds']:.1f} s)")
    return tests, curves


def run_tension(scene, plan, progress):
    st = plan.settings
    tests, curves = [], []
    for k, seed in enumerate(seeds(scene, plan)):
        t0 = time.perf_counter()
        cell, info = seated_cell(scene, plan, plan.size, seed, box(scene), {})
        rows, geo = tension(cell, plan.tension_rate, plan.tension_strain_max, st)
        i = fit.peak(rows, "force", window=3)
        f = fit.smooth([r["force"] for r in rows], 3)
        test = {"test": k, "seed": seed, "peak_force": float(f[i]),
                "tensile_strength": float(f[i]) / cell.section_area(geo),
                "strain_at_peak": rows[i]["strain"], "links_at_start": rows[0]["n_links"],
                "links_at_end": rows[-1]["n_links"], "seconds": time.perf_counter() - t0, **geo, **info}
        tests.append(test)
        curves += [{"test": k, "seed": seed, **r} for r in rows]
        _say(progress, f"tension {k + 1}: seed {seed}: {test['tensile_strength']:.4g} Pa "
                       f"({test['seconds']:.1f} s)")
    return tests, curves


SHEAR_BOX = ("plate_left", "bottom", "plate_right", "top", "left", "right")


def shear_box_walls(tool, radius, travel):
    """The interface shear box: a fixed plate of the tool's material under the sample, and a frame
    (a frictionless top platen and frictionless sides that stop 0.3 radii above the plate, so no
    element passes under them) that carries the soil along the plate.  The plate is one wall body of
    three collinear segments (an element touches it once): the middle one (``bottom``) is where the
    stresses are read, under the sample's interior for the whole slide (``travel`` plus 4 radii from
    the frame's sides), so that the elements the frame's sides wedge against the plate are not."""
    def walls(x0, y0, x1, y1, over):
        lift, long, margin = 0.3 * radius, 3.0 * (x1 - x0), 4.0 * radius
        a, b = x0 + travel + margin, x1 - margin
        if b - a < 4.0 * radius:
            raise ValueError(f"the interface sample ({1e3 * (x1 - x0):.3g} mm) is too short for a slide of "
                             f"{1e3 * travel:.3g} mm: make it longer than the travel plus 12 radii")
        segs = [((x0 - long, y0), (a, y0), tool, "plate"), ((a, y0), (b, y0), tool, "plate"),
                ((b, y0), (x1 + long, y0), tool, "plate"), ((x0 - over, y1), (x1 + over, y1), PLATEN),
                ((x0, y0 + lift), (x0, y1 + over), PLATEN), ((x1, y0 + lift), (x1, y1 + over), PLATEN)]
        return segs, SHEAR_BOX
    return walls


def run_interface(scene, plan, progress):
    st, modulus = plan.settings, modulus_scale(scene, plan.material)
    tool = wall_material(scene)
    walls = (shear_box3 if three(scene) else shear_box_walls)(tool, float(scene.block["radius"]), plan.slide_travel)
    tests, curves = [], []
    runs = [(p, s) for p in plan.pressures for s in seeds(scene, plan)]
    linked = {}
    for k, (p, seed) in enumerate(runs):
        t0 = time.perf_counter()
        cell, info = seated_cell(scene, plan, plan.interface_size, seed, ("top",), {"top": p}, walls=walls, tool=tool,
                                 linked=linked)
        rows = interface(cell, p, plan.slide_speed, plan.slide_travel, modulus, st)
        steady = [r for r in rows if r["slip"] >= plan.slide_travel / 3.0]
        tau = float(np.mean([r["tau"] for r in steady]))
        sn = float(np.mean([r["sigma_n"] for r in steady]))
        test = {"test": k, "pressure": p, "seed": seed, "tau": tau, "sigma_n": sn, "ratio": tau / sn,
                "seconds": time.perf_counter() - t0, **info}
        tests.append(test)
        curves += [{"test": k, "pressure": p, "seed": seed, **r} for r in rows]
        _say(progress, f"interface {k + 1}/{len(runs)}: sigma_n {p:g} Pa, seed {seed}: tau/sigma_n "
                       f"{test['ratio']:.3f} ({test['seconds']:.1f} s)")
    return tests, curves


def readings(scene, plan, biax, tens, inter):
    """lab.json's readings from the tests, each with its uncertainty and the tests it came from."""
    out = {}
    main = [t for t in biax if t["rate"] == plan.rate]
    ids = [t["test"] for t in main]
    if main:
        word = "triaxial" if three(scene) else "biaxial"
        src = (f"Mohr-Coulomb line through the peak (sigma3, sigma1) of {len(main)} {word} tests "
               f"({len(plan.pressures)} confining stresses x {len(main) // len(plan.pressures)} samples)")
        phi, c, line = fit.mohr_coulomb_or_none([t["sigma3_peak"] for t in main], [t["sigma1_peak"] for t in main], src)
        out["friction_angle_deg"], out["cohesion_pa"] = dict(phi, tests=ids), dict(c, tests=ids)
        out["friction_angle_c0_deg"] = dict(fit.mohr_coulomb_c0(
            [t["sigma3_peak"] for t in main], [t["sigma1_peak"] for t in main],
            src + ", held through the origin (c = 0: the secant angle)"), tests=ids)
        out["mohr_coulomb_line"] = line
        phr, cr, _ = fit.mohr_coulomb_or_none([t["sigma3_residual"] for t in main], [t["sigma1_residual"] for t in main],
                                      src.replace("peak", "residual (last 20 % of strain)"))
        out["friction_angle_residual_deg"], out["cohesion_residual_pa"] = dict(phr, tests=ids), dict(cr, tests=ids)
        out["young_modulus_pa"] = dict(fit.mean_value([t["young_modulus_e50"] for t in main],
                                                      f"E50, secant at half the peak deviator, mean of the {word} "
                                                      "tests"), tests=ids)
        out["bulk_density"] = dict(fit.mean_value([t["bulk_density"] for t in main],
                                                  "element mass over the seated sample's "
                                                  + ("volume" if three(scene) else "area and depth")
                                                  + f" (kg/m^3), mean of the {word} tests"), tests=ids)
        slow = {t["pressure"]: t for t in biax if t["rate"] != plan.rate}
        pairs = [(t, slow[t["pressure"]]) for t in main if t["seed"] == slow.get(t["pressure"], {}).get("seed")]
        out["rate_check"] = {"rates": [plan.rate, plan.rate * plan.rate_check],
                             "q_peak_ratio": {f"{a['pressure']:g}": b["q_peak"] / a["q_peak"] for a, b in pairs},
                             "from": "the first sample at each confining stress, again at the second rate"}
    if tens is not None:
        if tens:
            out["tensile_strength_pa"] = dict(fit.mean_value([t["tensile_strength"] for t in tens],
                                                             "direct tension, peak pull over the sample's "
                                                             + ("section" if three(scene) else "width and depth")
                                                             + ", mean of the samples"),
                                              tests=[t["test"] for t in tens])
        else:
            out["tensile_strength_pa"] = {"value": 0.0, "std_error": 0.0, "ci95": [0.0, 0.0], "n": 0,
                                          "from": "no links: the material carries no tension", "tests": []}
    if inter:
        src = f"Coulomb line tau = c_a + sigma_n tan(delta) through {len(inter)} interface tests"
        d, ca = fit.coulomb([t["sigma_n"] for t in inter], [t["tau"] for t in inter], src)
        ids = [t["test"] for t in inter]
        out["wall_friction_angle_deg"], out["wall_adhesion_pa"] = dict(d, tests=ids), dict(ca, tests=ids)
        out["wall_friction_angle_c0_deg"] = dict(fit.coulomb_c0([t["sigma_n"] for t in inter], [t["tau"] for t in inter],
                                                                src + ", held through the origin (no adhesion)"),
                                                 tests=ids)
    return out


def _units2(scene, d):
    return {"depth_m": d, "depth_from": f"{scene.mass_model} mass model" +
            (" (disk thickness)" if scene.mass_model == "disk" else " (mean element diameter)"),
            "stress_units": f"Pa of the {d:g} m out-of-plane depth; compression positive"}


def _units3():
    return {"dimensions": 3, "stress_units": "Pa (whole stresses of a 3D sample); compression positive",
            "compression_test": "true triaxial: six frictionless platens, the four sides servo-held at the "
                                "confining stress, the top driven down (the curves keep the biaxial test's name)"}


def run_lab(scene, plan, progress=False):
    """Run the plan on the scene's material; returns (lab dict, curves dict name -> rows)."""
    check_material(scene, plan.material)
    plan = resolved(scene, plan)
    t0 = time.perf_counter()
    d = cell_depth(scene)
    linked = has_links(scene, plan.material)
    biax = curves_b = tens = curves_t = inter = curves_i = None
    if "biaxial" in plan.tests:
        biax, curves_b = run_biaxial(scene, plan, progress)
    if "tension" in plan.tests:
        tens, curves_t = run_tension(scene, plan, progress) if linked else ([], [])
    if "interface" in plan.tests:
        inter, curves_i = run_interface(scene, plan, progress)
    lab = {"status": "complete", "scene": scene.source, "material": plan.material,
           "engine_version": __import__("native_model").__version__,
           **(_units3() if three(scene) else _units2(scene, d)),
           "gravity": "off in the samples (the platens set the stresses)",
           "packing": scene.block["packing"], "deterministic_packing": deterministic(scene, plan),
           "seeds": seeds(scene, plan), "links": linked,
           "plan": {k: v for k, v in asdict(plan).items() if k != "settings"}, "servo": asdict(plan.settings),
           **readings(scene, plan, biax or [], tens, inter or []),
           "tests": {"biaxial": biax or [], "tension": tens or [], "interface": inter or []},
           "wall_seconds": time.perf_counter() - t0}
    return lab, {"biaxial": curves_b or [], "tension": curves_t or [], "interface": curves_i or []}
