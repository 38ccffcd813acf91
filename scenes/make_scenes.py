"""Write the paper's scenes (scenes/paper/) and their small twins (scenes/small/).

    python scenes/make_scenes.py          # rewrites the YAML files beside this script that differ
    python scenes/make_scenes.py --check  # compares only (exit 1 naming what differs)

Mass model: disk, 42 mm thick (m = 3.50e-4 kg for r = 1 mm at 2650 kg/m^3).  That is the
mass Table 3 implies: each of its six dashpots is the critical value 2 sqrt(m k) of the
spring beside it with one and the same m (soil 3.52e-4 / 3.52e-4 kg, root 3.50e-4 /
3.50e-4, wall 3.50e-4 / 3.50e-4 for normal / tangential), i.e. every contact of the
paper is critically damped (NOTES.md, README "Element mass").  The other readings, a
disk 1 m thick (per metre of depth) and the sphere, stay as a sensitivity set:
scenes/paper_mass/, written by this script too.

Roots are made of the lattice's own elements (form: lattice): the elements within d/2 of
a root's axis become root material, so every paper scene has the paper's 2856 elements.
"""
import copy
import json
import sys
from pathlib import Path

import yaml

HERE = Path(__file__).resolve().parent

TABLE3 = {
    "soil": {"density": 2650, "kn": 1200, "ks": 300, "eta_n": 1.30, "eta_s": 0.65, "mu": 0.75,
             "kt": 800, "cd": 0.125},
    "root": {"density": 2650, "kn": 1300, "ks": 350, "eta_n": 1.35, "eta_s": 0.70, "mu": 0.75,
             "kt": 12500, "cd": 0.125},
    "wall": {"kn": 12000, "ks": 3000, "eta_n": 4.10, "eta_s": 2.05, "mu": 0.75},
}

SIZES = {
    # block, depth, consolidation, settle, snapshot interval of the cut
    "paper": {"size": [0.120, 0.080], "rows": 48, "depth": 0.035, "consolidation": 1.0, "settle": 0.05,
              "snap": 0.05},
    "small": {"size": [0.040, 0.030], "rows": None, "depth": 0.012, "consolidation": 0.2, "settle": 0.05,
              "snap": 0.025},
}


THICKNESS = 0.042     # m: the disk thickness that gives Table 3's m = 3.5e-4 kg (r = 1 mm)


def base(size, name, roots=12.0e-3, speed=0.4, cd=0.125, tension=True, blade=True, packing="hex",
         seed=None, rolling=False, yade_compatible=False, sphere_mass=False, slider=None, arm=None,
         thickness=THICKNESS, true_sphere=False, bevel=None):
    s = SIZES[size]
    mats = copy.deepcopy(TABLE3)
    for m in ("soil", "root"):
        if tension:
            mats[m]["cd"] = cd
        else:
            mats[m].pop("kt")
            mats[m].pop("cd")
    if rolling:
        for m in ("soil", "root", "wall"):
            mats[m].update(kr=1.0e-3, mu_r=0.1)
    if yade_compatible:
        # what YADE's CohFrictMat bonds express: k_t = k_n, no dashpots (Cundall's local damping
        # instead), a strength (0.2 N: Table 3's soil link at its c_d) instead of a distance, and
        # the same strength in shear (a CohFrict bond carries shear; laws/bond.py)
        for m in mats.values():
            m.update(eta_n=0.0, eta_s=0.0)
        for m in ("soil", "root"):
            mats[m].update(kt=mats[m]["kn"], cd=1.0, ft_max=0.2, fs_max=0.2)
    block = {"packing": packing, "size": s["size"], "radius": 1.0e-3, "material": "soil",
             "container": {"material": "wall"}, "fixed_base": True}
    if packing == "hex" and s["rows"]:
        block["rows"] = s["rows"]
    if packing == "poured":
        block.update(seed=seed, polydispersity=0.15)
    mass = {"model": "disk", "thickness": thickness}
    if sphere_mass:
        # LIGGGHTS knows only spheres: sphere mass and inertia, with densities scaled so that each
        # element weighs what the disk does (rho 3 t / (4 r)); the forces, the dashpots' fraction
        # of critical and the stable dt stay those of the disk scene, I is 0.4 m r^2
        mass = {"model": "sphere"}
        for m in ("soil", "root"):
            mats[m]["density"] = round(mats[m]["density"] * 3.0 * thickness / (4.0 * 1.0e-3), 6)
    if true_sphere:
        mass = {"model": "sphere"}
    d = {"name": name, "mass": mass, "gravity": [0.0, -9.81],
         "time": {"dt": 1.0e-5}, "materials": mats, "block": block}
    if roots:
        d["roots"] = {"material": "root", "diameter": 4.0e-3, "spacing": roots, "orientation": "vertical",
                      "form": "lattice"}
    stages = [{"kind": "consolidation", "duration": s["consolidation"], "output_every": 1.0e-2},
              {"kind": "form_links", "tolerance": 0.02},
              {"kind": "settle", "duration": s["settle"], "output_every": 1.0e-2,
               "snapshot_every": s["settle"] / 2}]
    if blade:
        d["blade"] = {"material": "wall", "thickness": 5.0e-3, "tip_angle": 11.3, "depth": s["depth"],
                      "speed": speed, "start_gap": 3.0e-3}
        if bevel:
            d["blade"]["bevel"] = bevel
        stages.append({"kind": "cutting", "output_every": 1.0e-3, "snapshot_every": s["snap"]})
    else:
        stages[-1]["duration"] = 4 * s["settle"]
        stages[-1]["snapshot_every"] = s["settle"]
    d["stages"] = stages
    if slider:
        d["tangential"] = {"slider_limits": slider}
    if yade_compatible and arm is None:
        arm = "contact_point"       # YADE's tangential force acts at the contact point
    if arm:
        d.setdefault("tangential", {})["arm"] = arm
    if yade_compatible:
        d["integrator"] = {"local_damping": 0.2}
        d["links"] = {"relink": False, "form_on_contact": False}
    return d


def family(size):
    """name -> scene dict: the paper's figures."""
    out = {
        "fig07_no_tension": base(size, "fig07_no_tension", tension=False, blade=False),
        "fig07_tension": base(size, "fig07_tension", blade=False),
        "fig09_root12_v04": base(size, "fig09_root12_v04"),
        "fig12_simple_soil": base(size, "fig12_simple_soil", roots=None),
        "fig13_root12_v08": base(size, "fig13_root12_v08", speed=0.8),
        "fig14_root08": base(size, "fig14_root08", roots=8.0e-3),
        "fig14_root20": base(size, "fig14_root20", roots=20.0e-3),
        "rolling_root12_v04": base(size, "rolling_root12_v04", rolling=True),
        # the cross-check scene: no tension, no roots, the conventions of YADE's ViscEl and
        # LIGGGHTS (the slider caps the tangential spring, the dashpot adds on top; the tangential
        # force acts at the contact point): YADE can run it too
        "cut_no_tension": base(size, "cut_no_tension", roots=None, tension=False, slider="spring",
                               arm="contact_point"),
        # the same with sphere mass (elements as heavy as the disks): LIGGGHTS can run it too
        "cut_no_tension_sphere": base(size, "cut_no_tension_sphere", roots=None, tension=False,
                                      sphere_mass=True, slider="spring", arm="contact_point"),
        # the bonded cross-check scene: YADE-compatible bonds (README: cross-checks)
        "cut_bonded_yade": base(size, "cut_bonded_yade", roots=None, yade_compatible=True),
    }
    for cd in (0.04, 0.08, 0.12, 0.16):
        key = f"fig08_cd{int(round(cd * 100)):02d}"
        out[key] = base(size, key, cd=cd)
    return out


def mass_sensitivity():
    """name -> scene dict: the paper's simple-soil and 12 mm root cuts under the other two
    readings of the element mass.  Per metre of depth (disk 1 m thick: 8.3 g an element,
    Table 3's element-element dashpots 0.29 of critical, the wall's 0.21) and the true sphere
    (1.1e-5 kg: the dashpots are 5-15 x critical, dt: auto takes what that needs)."""
    out = {}
    for fig, roots in (("fig12_simple_soil", None), ("fig09_root12_v04", 12.0e-3)):
        out[f"disk1m_{fig}"] = base("paper", f"disk1m_{fig}", roots=roots, thickness=1.0)
        d = base("paper", f"sphere_{fig}", roots=roots, true_sphere=True)
        d["time"] = {"dt": "auto"}
        out[f"sphere_{fig}"] = d
    return out


def blade_sides():
    """name -> scene dict: the simple-soil cut with the bevel on the front (facing the soil) and on
    both sides; the default (back: a vertical front face) is scenes/paper/fig12_simple_soil.yaml."""
    return {f"bevel_{side}_fig12_simple_soil": base("paper", f"bevel_{side}_fig12_simple_soil", roots=None,
                                                    bevel=side) for side in ("front", "both")}


def poured_fig07():
    """name -> scene dict: Fig. 7's block on the packing a soil bin has, poured (rained under gravity
    from a loose grid, radii 1 mm +- 15 %, seed 0; the findings vary the seed), without and with
    tension.  No roots: straight roots are chosen on a lattice's sites, which a poured block has none
    of before it settles; Fig. 7's claim is about the soil's tension."""
    return {name: base("paper", name, roots=None, tension=tension, blade=False, packing="poured", seed=0)
            for name, tension in (("fig07_no_tension", False), ("fig07_tension", True))}


# The calibrated sandy loam (docs/sandy_loam.md).  The calibration starts from Table 3's materials on
# the packing a soil bin has (poured, radii 1 mm +- 15 %: a jittered hex lattice of equal disks is a
# crystal whose friction angle its geometry sets, 35-38 deg at any mu from 0.2 to 0.4 once the springs
# are stiff), with rolling resistance (circular elements need it to reach a real soil's friction
# angle; kr = 0.5 kn r^2, the start's mu_r 0.4 of r_eff), links of c_d 0.11 and the tool's mu at
# tan 16 deg (the middle of steel's 11-21 deg on sandy clay loams); the calibration scales every
# spring and searches k_t, mu_r and the tool's mu (python -m soil_lab calibrate ... --stiffness-scale).
SANDY_LOAM_START = {"cd": 0.11, "kr": 6.0e-4, "mu_r": 0.4, "tool_mu": 0.287}


def sandy_loam_start():
    """name -> scene dict: the calibration's starting scene (paper size, Table 3's springs)."""
    d = base("paper", "calibration_start", roots=None, packing="poured", seed=0)
    st = SANDY_LOAM_START
    for m in ("soil", "root"):
        d["materials"][m].update(cd=st["cd"], kr=st["kr"], mu_r=st["mu_r"])
    d["materials"]["wall"]["mu"] = st["tool_mu"]
    return {"calibration_start": d}


# The calibrated soils: the records the calibration wrote (every lab run, the result, the command),
# copied here; the scenes take their materials from them.  target: phi 28 deg, c 12 kPa (the two sandy
# loams that bracket the paper's 24.7 % moisture, interpolated); phi22 and phi35: the band's ends
# (22 deg, 13.8 kPa and 35 deg, 9.7 kPa).
SOILS = {"target": "sandy loam, phi 28 deg, c 12 kPa", "phi22": "the band's wet end, phi 22 deg, c 13.8 kPa",
         "phi35": "the band's dry end, phi 35 deg, c 9.7 kPa"}
CALIBRATION = HERE / "sandy_loam" / "calibration"
# a poured block is at rest 0.3 s into its pour with these springs (kinetic energy 1.6e-8 J of a
# 0.38 J potential energy, the contacts unchanged after; measured on the calibrated springs):
# 0.4 s of consolidation instead of the paper's 1.0 s
SANDY_LOAM_CONSOLIDATION = 0.4


def calibrated_materials(record):
    """The scene materials from a calibration record: its soil and tool; the root as Table 3 has it
    relative to the soil (kn, ks, the dashpots and k_t by Table 3's root / soil ratios, the rest the
    soil's)."""
    mats = copy.deepcopy(record["materials"])
    soil = mats["soil"]
    root = dict(soil)
    for k in ("kn", "ks", "eta_n", "eta_s", "kt"):
        root[k] = float(f"{soil[k] * TABLE3['root'][k] / TABLE3['soil'][k]:.6g}")
    return {"soil": soil, "root": root, "wall": mats["wall"]}


def sandy_loam_scene(name, record, roots=None, speed=0.4, depth=None, architecture=None):
    d = base("paper", name, roots=roots, speed=speed, packing="poured", seed=0)
    d["materials"] = calibrated_materials(record)
    d["time"] = dict(record["time"])
    d["stages"][0]["duration"] = SANDY_LOAM_CONSOLIDATION
    if depth is not None:
        d["blade"]["depth"] = depth
    if architecture:
        d["roots"] = architecture
    return d


WHEAT = {"architecture": "cplantbox", "material": "root", "parameters": "wheat.xml", "age": 14, "seed": 1,
         "plants": {"spacing": [0.04, 0.1], "reach": 0.15}}


def sandy_loam():
    """folder -> {name -> scene dict}: the paper's cuts on each calibrated soil whose record exists (a
    band end's once its record is verified; the target's was checked by the pipeline's 8-packing lab,
    docs/sandy_loam.md).
    The target soil: simple soil, straight roots 8, 12, 20 mm apart at 0.4 m/s, the 12 mm roots at
    0.8 m/s, and a grown wheat mat (14 days); the band's ends: simple soil and the 12 mm roots."""
    out = {}
    for soil in SOILS:
        path = CALIBRATION / f"{soil}.json"
        if not path.is_file():
            continue
        rec = json.loads(path.read_text())
        if soil != "target" and not (rec["status"] == "reached" and rec.get("verification", {}).get("verified")):
            continue      # a band end's soil is cut once it is verified on other packings (calibrate --verify)
        scenes = {"simple_soil": sandy_loam_scene("simple_soil", rec),
                  "root12_v04": sandy_loam_scene("root12_v04", rec, roots=12.0e-3)}
        if soil == "target":
            scenes.update({
                "root08_v04": sandy_loam_scene("root08_v04", rec, roots=8.0e-3),
                "root20_v04": sandy_loam_scene("root20_v04", rec, roots=20.0e-3),
                "root12_v08": sandy_loam_scene("root12_v08", rec, roots=12.0e-3, speed=0.8),
                "wheat_14d": sandy_loam_scene("wheat_14d", rec, architecture=copy.deepcopy(WHEAT)),
            })
        out["sandy_loam" if soil == "target" else f"sandy_loam_{soil}"] = scenes
    return out


HEADER = """# Written by scenes/make_scenes.py ({size}); edit that script, not this file.
# Mass: {mass}.
"""


def mass_note(d):
    m = d["mass"]
    if m["model"] == "disk":
        why = ("Table 3's element mass, 3.5e-4 kg at r = 1 mm" if m["thickness"] == THICKNESS
               else "per metre of depth: a sensitivity reading")
        return f"disk {m['thickness']:g} m thick ({why}; see make_scenes.py)"
    if d["materials"]["soil"]["density"] != TABLE3["soil"]["density"]:
        return "sphere, densities scaled to the 42 mm disk's element mass (see make_scenes.py)"
    return "sphere of the material's density (a sensitivity reading; see make_scenes.py)"


def files():
    out = {}
    sets = [(size, f"{size}_", family(size)) for size in SIZES]
    sets.append(("paper_mass", "paper_mass_", mass_sensitivity()))
    sets.append(("paper_blade", "paper_blade_", blade_sides()))
    sets.append(("paper_poured", "paper_poured_", poured_fig07()))
    sets.append(("sandy_loam", "sandy_loam_", sandy_loam_start()))
    for folder, scenes in sandy_loam().items():
        sets.append((folder, f"{folder}_", scenes))
    for folder, prefix, scenes in sets:
        for name, d in scenes.items():
            d["name"] = f"{prefix}{name}"
            out[HERE / folder / f"{name}.yaml"] = (HEADER.format(size=folder, mass=mass_note(d))
                                                   + yaml.safe_dump(d, sort_keys=False, default_flow_style=None))
    return out


if __name__ == "__main__":
    import writer
    sys.exit(writer.main(__doc__.splitlines()[0], files()))
