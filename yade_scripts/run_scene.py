# Run a resolved scene (python -m native_model resolve SCENE.yaml --out SCENE.json) in YADE.
#
#     yade -n -x yade_scripts/run_scene.py SCENE.json --out DIR
#
# Writes the common result layout (timeseries.csv, final.csv, meta.json with engine "yade").
# Runs on the system Python of Debian's yade package: standard library only, and the project's
# engine_rules package (standard library only too).
#
# What it expresses: the conventional DEM (linear spring + dashpot + Coulomb slider) with
# ViscElMat + Law2_ScGeom_ViscElPhys_Basic, 2D by blockedDOFs = 'zXY' (a 3D scene: free spheres,
# planes and meshes as facets, main3d) and the scene's own mass and
# inertia, walls and the blade as facets, the stages consolidation / form_links (container sides
# removed, fixed base) / settle / cutting.  It refuses, with one line and exit code 2, scenes with
# tensile links (YADE has no tensile dashpot; ViscEl no tension) or rolling resistance.
#
# Parameters: Ip2_ViscElMat_ViscElMat_ViscElPhys gives a contact a1 a2 / (a1 + a2) of the two
# materials' values (measured here; the docs say 2 a1 a2 / (a1 + a2)).  Each material therefore
# gets twice its Table value: equal materials then give their value, two materials the harmonic
# mean, which is the native mixing rule.  Element-wall contacts get the wall's values by a
# per-contact override (a labelled PyRunner, every step, on the interactions of wall bodies only).
import json
import math
import os
import random
import sys
import time

from yade import O, utils
from yade.wrapper import (ForceResetter, InsertionSortCollider, Bo1_Sphere_Aabb, Bo1_Facet_Aabb,
                          InteractionLoop, Ig2_Sphere_Sphere_ScGeom, Ig2_Facet_Sphere_ScGeom,
                          Ig2_Sphere_Sphere_ScGeom6D, Ig2_Facet_Sphere_ScGeom6D,
                          Ip2_ViscElMat_ViscElMat_ViscElPhys, Law2_ScGeom_ViscElPhys_Basic,
                          Ip2_CohFrictMat_CohFrictMat_CohFrictPhys, Law2_ScGeom6D_CohFrictPhys_CohesionMoment,
                          CohFrictMat, NewtonIntegrator, PyRunner, ViscElMat)

# yade -x runs this file with __file__ set to the yade binary: find the script by its argument
_HERE = os.path.dirname(os.path.abspath(next((a for a in [sys.argv[0]] + sys.argv if a.endswith("run_scene.py")),
                                              "yade_scripts/run_scene.py")))
CAPABILITIES = json.load(open(os.path.join(_HERE, "capabilities.json")))
# the rules every engine shares (engine_rules/, standard library only): Debian's Python that runs yade
# is not the project's environment, so the project's root goes on its path here, the one place
sys.path.insert(0, os.path.dirname(_HERE))
from engine_rules.bonds import bond_problem  # noqa: E402
from engine_rules.adapter_io import fmt, num, refuse  # noqa: E402
from engine_rules.options import option_problem  # noqa: E402
from engine_rules.planes import plane_inradius, plane_triangle  # noqa: E402
from engine_rules.placement import base_elements, blade_start, cutting_duration  # noqa: E402
from engine_rules.units import FINAL_COLUMNS, FINAL_COLUMNS_3D, out_of_plane_depth, units_block  # noqa: E402
SUPPORTED_LAWS = set(CAPABILITIES["laws"])
BOND_LAWS = set(CAPABILITIES["bond_laws"])      # expressed as CohFrict bonds when bond_problem allows
COLUMNS = ("t", "kinetic_energy", "elastic_energy", "potential_energy", "dissipated_energy",
           "external_work", "n_contacts", "n_links", "n_links_broken", "max_overlap_ratio", "stage")
BLADE_COLUMNS = ("blade_x", "blade_y", "blade_fx", "blade_fy")


def args():
    a = sys.argv[1:]
    if len(a) != 3 or a[1] != "--out":
        sys.stderr.write("usage: yade -n -x yade_scripts/run_scene.py SCENE.json --out DIR\n")
        sys.exit(2)
    return a[0], a[2]


def main():
    scene_path, out = args()
    try:
        scene = json.load(open(scene_path))
    except (OSError, ValueError) as exc:
        refuse(scene_path, f"cannot read the resolved scene ({exc})", "write it with python -m native_model resolve")
    if scene.get("dimensions", 2) not in CAPABILITIES.get("dimensions", [2]):
        refuse(scene_path, f"dimensions {scene.get('dimensions')!r} is not one this adapter runs", "give a 2D or 3D scene")
    if scene.get("dimensions", 2) == 3:
        if "maxwell_tension" in scene["laws"] or "rolling_resistance" in scene["laws"]:
            refuse(scene_path, f"a 3D scene with {', '.join(l for l in scene['laws'] if l not in SUPPORTED_LAWS)}: "
                   "this YADE adapter runs 3D scenes with ViscEl contacts only so far", "run it on the native engine")
        why = option_problem(scene, CAPABILITIES)
        if why:
            refuse(scene_path, f"YADE cannot run this scene: {why}", "run it on the native engine")
        return main3d(scene, scene_path, out)
    bonded = "maxwell_tension" in scene["laws"]
    missing = [law for law in scene["laws"] if law not in SUPPORTED_LAWS | BOND_LAWS]
    if missing:
        refuse(scene_path, f"scene uses {', '.join(missing)}, which this YADE adapter cannot express "
               "(ViscEl has no tension and no tensile dashpot, no rolling resistance here)",
               "run it on the native engine, or drop those laws for a cross-check")
    why = option_problem(scene, CAPABILITIES)
    if why:
        refuse(scene_path, f"YADE cannot run this scene: {why}", "run it on the native engine")
    if bonded:
        why = bond_problem(scene)
        if why:
            refuse(scene_path, f"scene uses maxwell_tension, which this YADE adapter expresses only as "
                   f"CohFrictMat bonds, and {why}",
                   "run it on the native engine, or make it YADE-compatible (README: cross-checks)")
    os.makedirs(out, exist_ok=True)
    rng = random.Random(0)            # utils.sphere without color= would reseed the global RNG

    # ------------------------------------------------------------ materials and bodies
    mats = {}
    pair = {tuple(p["materials"]): p for p in scene["contact_pairs"]}
    radius_of = {p["material"]: p["r"] for p in scene["particles"]}

    def material(name, own, density, cohesive):
        if not bonded:
            return ViscElMat(kn=2 * num(own["kn"]), ks=2 * num(own["ks"]), cn=2 * num(own["eta_n"]),
                             cs=2 * num(own["eta_s"]), frictionAngle=math.atan(num(own["mu"])),
                             density=density, label=name)
        # CohFrict: k_n = E r for two equal spheres, k_s = poisson k_n, bond strengths = cohesion r^2
        # (normal: ft_max, shear: fs_max; bond_problem has checked both are given)
        r = radius_of.get(name, 1.0)

        def cohesion(key):
            strength = num(own.get(key, "inf"))
            if not cohesive:
                return 0.0
            return strength / r ** 2 if math.isfinite(strength) else 1e300
        return CohFrictMat(young=num(own["kn"]) / r, poisson=num(own["ks"]) / num(own["kn"]),
                           frictionAngle=math.atan(num(own["mu"])), density=density, isCohesive=cohesive,
                           normalCohesion=cohesion("ft_max"), shearCohesion=cohesion("fs_max"),
                           momentRotationLaw=False, label=name)

    for name, m in scene["materials"].items():
        own = pair.get((name, name))
        if own is None:
            continue
        mats[name] = O.materials.append(material(name, own, float(m.get("density", 1000.0)),
                                                 num(own["kt"]) > 0))
    for w in scene["walls"]:               # wall materials (their values come from the override)
        if w["material"] not in mats:
            mats[w["material"]] = O.materials.append(material(w["material"], scene["materials"][w["material"]],
                                                              1000.0, False))
    wall_params = {tuple(p["materials"]): p for p in scene["wall_pairs"]}

    particles = scene["particles"]
    ids = []
    for p in particles:
        b = utils.sphere((p["x"], p["y"], 0.0), p["r"], material=mats[p["material"]],
                         color=(rng.random(), rng.random(), rng.random()), fixed=False)
        b.state.mass = p["mass"]
        b.state.inertia = (p["inertia"],) * 3
        b.state.vel = (p["vx"], p["vy"], 0.0)
        b.state.angVel = (0.0, 0.0, p["omega"])
        b.state.blockedDOFs = "xyzXYZ" if p["fixed"] else "zXY"
        ids.append(O.bodies.append(b))
    rmax = max(p["r"] for p in particles)
    # a facet is a triangle; its section by z = 0 is the segment, and a sphere (|z| < r) also sees
    # its sections nearby, which are longer by (length) * |z| / (2 half): half = 1000 r keeps that
    # below 0.05 % of the segment's length
    half = 1000 * rmax

    def facet_for(a, b, material):
        # one triangle whose section by the plane z = 0 is exactly the segment a-b
        dx, dy = b[0] - a[0], b[1] - a[1]
        v1 = (a[0] - 0.5 * dx, a[1] - 0.5 * dy, -half)
        v2 = (b[0] + 0.5 * dx, b[1] + 0.5 * dy, -half)
        v3 = (0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), half)
        return utils.facet((v1, v2, v3), material=mats[material], color=(0.5, 0.5, 0.5), wire=False)

    walls = []      # (body id, tag, material)
    for w in scene["walls"]:
        f = facet_for(w["from"], w["to"], w["material"])
        walls.append((O.bodies.append(f), w["tag"], w["material"], w))
    blade_ids = [bid for bid, tag, _, _ in walls if tag == "blade"]
    # the blade waits far away until the cutting stage places it
    for bid in blade_ids:
        O.bodies[bid].state.pos = O.bodies[bid].state.pos + (0.0, 10.0, 0.0)

    g = scene["gravity"]
    dt = scene["time"]["dt"]
    O.dt = dt
    damping = float(scene.get("integrator", {}).get("local_damping", 0.0))
    if bonded:
        bo1 = Bo1_Sphere_Aabb(label="bo1s")
        # the relative velocity at the contact point, as the torque (tangential.arm: contact_point)
        ig2 = Ig2_Sphere_Sphere_ScGeom6D(avoidGranularRatcheting=False, label="ig2ss")
        ip2 = Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=False, label="cohesiveIp")
        loop = InteractionLoop([ig2, Ig2_Facet_Sphere_ScGeom6D()], [ip2],
                               [Law2_ScGeom6D_CohFrictPhys_CohesionMoment(label="cohesiveLaw")],
                               label="interactions")
    else:
        bo1 = Bo1_Sphere_Aabb(label="bo1s")
        loop = InteractionLoop([Ig2_Sphere_Sphere_ScGeom(avoidGranularRatcheting=False, label="ig2ss"),
                                Ig2_Facet_Sphere_ScGeom()],
                               [Ip2_ViscElMat_ViscElMat_ViscElPhys()], [Law2_ScGeom_ViscElPhys_Basic()],
                               label="interactions")
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([bo1, Bo1_Facet_Aabb()], label="collider"),
        loop,
        PyRunner(command="wall_override()", iterPeriod=1, label="wallOverride"),
        NewtonIntegrator(damping=damping, gravity=(g[0], g[1], 0.0), label="newton"),
    ]
    wall_material = {bid: m for bid, _, m, _ in walls}
    particle_material = {bid: p["material"] for bid, p in zip(ids, particles)}
    acc = {"work": 0.0, "impulse": [0.0, 0.0], "bonds_made": 0}

    def wall_override():
        # element-wall contacts take the wall's values; the blade's force and work accumulate
        for bid, m in wall_material.items():
            for i in O.interactions.withBody(bid):
                if not i.isReal:
                    continue
                other = i.id2 if i.id1 == bid else i.id1
                vals = wall_params[(particle_material[other], m)]
                if i.phys.kn != num(vals["kn"]):
                    i.phys.kn, i.phys.ks = num(vals["kn"]), num(vals["ks"])
                    if not bonded:
                        i.phys.cn, i.phys.cs = num(vals["eta_n"]), num(vals["eta_s"])
                    i.phys.tangensOfFrictionAngle = num(vals["mu"])
        for bid in blade_ids:
            f = O.forces.f(bid)
            v = O.bodies[bid].state.vel
            acc["impulse"][0] += f[0] * O.dt
            acc["impulse"][1] += f[1] * O.dt
            acc["work"] -= (f[0] * v[0] + f[1] * v[1]) * O.dt
    builtins = __import__("builtins")
    builtins.wall_override = wall_override

    # ------------------------------------------------------------ measurements
    def measure():
        ke = pe = 0.0
        for bid in ids:
            b = O.bodies[bid]
            if b.state.blockedDOFs == "xyzXYZ":
                continue
            v, w = b.state.vel, b.state.angVel
            ke += 0.5 * b.state.mass * (v[0] ** 2 + v[1] ** 2) + 0.5 * b.state.inertia[2] * w[2] ** 2
            pe -= b.state.mass * (g[0] * b.state.pos[0] + g[1] * b.state.pos[1])
        el = 0.0
        nc = 0
        nl = 0
        maxov = 0.0
        for i in O.interactions:
            if not i.isReal:
                continue
            un = i.geom.penetrationDepth
            if bonded and hasattr(i.phys, "cohesionBroken") and not i.phys.cohesionBroken:
                nl += 1
                if un < 0:          # a stretched bond: its spring energy
                    el += 0.5 * i.phys.kn * un * un
            if un <= 0:
                continue
            nc += 1
            fs = i.phys.shearForce
            el += 0.5 * i.phys.kn * un * un
            if i.phys.ks > 0:
                el += 0.5 * (fs[0] ** 2 + fs[1] ** 2 + fs[2] ** 2) / i.phys.ks
            r = min(O.bodies[k].shape.radius for k in (i.id1, i.id2) if hasattr(O.bodies[k].shape, "radius"))
            maxov = max(maxov, un / r)
        return {"kinetic_energy": ke, "elastic_energy": el, "potential_energy": pe,
                "dissipated_energy": float("nan"),      # ViscEl does not track its dissipation
                "external_work": acc["work"], "n_contacts": nc, "n_links": nl,
                "n_links_broken": max(acc["bonds_made"] - nl, 0), "max_overlap_ratio": maxov}

    has_blade = bool(blade_ids)
    cols = COLUMNS + (BLADE_COLUMNS if has_blade else ())
    ts = open(os.path.join(out, "timeseries.csv"), "w")
    ts.write(",".join(cols) + "\n")
    blade_state = {"x": float("nan"), "y": float("nan"), "impulse": [0.0, 0.0], "t": 0.0}

    def row(stage):
        r = measure()
        r["t"] = O.iter * dt
        r["stage"] = stage
        if has_blade:
            d = r["t"] - blade_state["t"]
            imp = acc["impulse"]
            f = [(imp[k] - blade_state["impulse"][k]) / d if d > 0 else 0.0 for k in range(2)]
            blade_state["impulse"], blade_state["t"] = list(imp), r["t"]
            front = O.bodies[blade_ids[0]]
            r.update(blade_x=blade_state["x"] + (front.state.pos[0] - blade_state.get("p0", front.state.pos[0])),
                     blade_y=blade_state["y"], blade_fx=f[0], blade_fy=f[1])
        ts.write(",".join(fmt(r[c]) for c in cols) + "\n")
        ts.flush()
        for c in ("kinetic_energy", "elastic_energy"):
            if not math.isfinite(r[c]):
                return False
        return True

    meta = {"engine": "yade", "engine_version": "2023.02a", "scene": scene["name"], "dt": dt,
            "steps": 0, "wall_seconds": 0.0, "n_particles": len(particles), "status": "running",
            "laws": scene["laws"], "mass_model": scene["mass"]["model"], "threads": 1,
            "block": scene.get("block"), "blade": scene.get("blade"), "stages": [],
            "units": units_block(cols + FINAL_COLUMNS, out_of_plane_depth(
                scene["mass"]["model"], scene["mass"].get("thickness"), [p["r"] for p in particles]))}

    def write_meta():
        tmp = os.path.join(out, "meta.json.tmp")
        with open(tmp, "w") as fh:
            json.dump(meta, fh, indent=2, sort_keys=True)
        os.replace(tmp, os.path.join(out, "meta.json"))
    write_meta()

    def elements():
        out = []
        for bid in ids:
            b = O.bodies[bid]
            out.append((b.state.pos[0], b.state.pos[1], b.shape.radius, b.state.blockedDOFs == "xyzXYZ"))
        return out

    stages = scene.get("stages") or [{"kind": "run", "duration": scene["time"]["duration"],
                                      "output_every": scene["output"]["every"]}]
    block = scene.get("block")
    t0 = time.time()
    step_seconds = 0.0
    status, message = "ok", ""
    for k, st in enumerate(stages):
        info = {"kind": st["kind"], "t_start": O.iter * dt}
        if st["kind"] == "form_links":
            if bonded:     # bonds between every pair closer than (1 + tol)(r_i + r_j), in one step
                f = 1.0 + float(st.get("tolerance", 0.02))
                bo1.aabbEnlargeFactor = f
                ig2.interactionDetectionFactor = f
                ip2.setCohesionNow = True
                O.step()
                ip2.setCohesionNow = False
                bo1.aabbEnlargeFactor = 1.0
                ig2.interactionDetectionFactor = 1.0
                # stress-free at the gap it is made across, as native's form_links: a CohFrict bond
                # pulls with k_n (penetrationDepth - unp), so its rest is set to that gap
                for i in O.interactions:
                    if i.isReal and hasattr(i.phys, "unp") and not i.phys.cohesionBroken \
                            and i.geom.penetrationDepth < 0:
                        i.phys.unp = i.geom.penetrationDepth
                acc["bonds_made"] = sum(1 for i in O.interactions if i.isReal and hasattr(i.phys, "cohesionBroken")
                                        and not i.phys.cohesionBroken)
                info["links_formed"] = acc["bonds_made"]
            if st.get("remove_container_sides", True):
                for bid, tag, _, _ in walls:
                    if tag == "container_side":
                        O.bodies.erase(bid)
                        del wall_material[bid]
            if block and block.get("fixed_base"):
                base = base_elements(elements(), block)
                for k in base:
                    b = O.bodies[ids[k]]
                    b.state.blockedDOFs = "xyzXYZ"
                    b.state.vel = (0, 0, 0)
                    b.state.angVel = (0, 0, 0)
                info["fixed_base_elements"] = len(base)
            meta["stages"].append(info)
            continue
        duration = st["duration"]
        if st["kind"] == "cutting":
            bl = scene["blade"]
            surface, tip_y, front, pts = blade_start(elements(), block, bl)
            for j, bid in enumerate(blade_ids):
                O.bodies.erase(bid)
                f = facet_for(pts[j], pts[(j + 1) % len(pts)], bl["material"])
                f.state.vel = (bl["speed"], 0.0, 0.0)
                nid = O.bodies.append(f)
                wall_material[nid] = bl["material"]
                del wall_material[bid]
                blade_ids[j] = nid
            blade_state.update(x=front, y=tip_y, p0=O.bodies[blade_ids[0]].state.pos[0], t=O.iter * dt,
                               impulse=list(acc["impulse"]))
            info.update(blade_x0=front, tip_y=tip_y, surface=surface)
            if duration == "auto":
                duration = cutting_duration(block, bl)
        n_steps = max(1, int(round(duration / dt)))
        every = max(1, int(round(st["output_every"] / dt)))
        done = 0
        while done < n_steps:
            if not row(st["kind"]):
                status, message = "unstable", f"non-finite energy at t = {O.iter * dt:.6g} s"
                break
            n = min(every, n_steps - done)
            t_loop = time.perf_counter()
            run_steps(n)
            step_seconds += time.perf_counter() - t_loop      # YADE's loop alone, no rows
            done += n
        info["t_end"] = O.iter * dt
        meta["stages"].append(info)
        if status != "ok":
            break
        if st["kind"] == "cutting":
            for bid in blade_ids:
                O.bodies[bid].state.vel = (0, 0, 0)
    if status == "ok":
        row(stages[-1]["kind"])
    ts.close()
    with open(os.path.join(out, "final.csv"), "w") as fh:
        fh.write("id,material,x,y,r,vx,vy,omega,theta,fixed\n")
        for k, (bid, p) in enumerate(zip(ids, particles)):
            b = O.bodies[bid]
            fh.write(",".join([str(k), p["material"], fmt(b.state.pos[0]), fmt(b.state.pos[1]), fmt(p["r"]),
                               fmt(b.state.vel[0]), fmt(b.state.vel[1]), fmt(b.state.angVel[2]),
                               fmt(b.state.rot()[2]), str(int(b.state.blockedDOFs == "xyzXYZ"))]) + "\n")
    meta.update(steps=O.iter, wall_seconds=time.time() - t0, step_seconds=step_seconds, status=status,
                message=message)
    write_meta()
    if status != "ok":
        sys.stderr.write(f"unstable: {scene_path}: {message}\n")
        sys.exit(3)


def yade_gives(pair, materials, want, used):
    """True when ViscEl's own rule already gives the element-wall contact ``used`` = (element
    material, wall material) the scene's values ``want``: each material carries twice its value
    and a contact gets a1 a2 / (a1 + a2) of them, the friction angle the smaller one.  Then no
    per-step override is needed (a Python loop over the walls' contacts: on a large 3D scene the
    run would be that loop's, not YADE's)."""
    a = pair.get((used[0], used[0])) or materials[used[0]]
    b = pair.get((used[1], used[1])) or materials[used[1]]
    for key in ("kn", "ks", "eta_n", "eta_s"):
        x, y = 2 * num(a[key]), 2 * num(b[key])
        got = x * y / (x + y) if x + y > 0 else 0.0
        if not math.isclose(got, num(want[key]), rel_tol=1e-12, abs_tol=0.0):
            return False
    return math.isclose(min(math.atan(num(a["mu"])), math.atan(num(b["mu"]))), math.atan(num(want["mu"])),
                        rel_tol=1e-12)


def main3d(scene, scene_path, out):
    """A 3D scene (dimensions: 3): spheres free in every direction, planes as two large facets and
    meshes as their facets, ViscEl contacts (element-wall values by the same override as 2D), one
    run.  Note: YADE touches each facet of a mesh on its own (a sphere on the joint of two has two
    contacts); native and LIGGGHTS touch a mesh once."""
    os.makedirs(out, exist_ok=True)
    rng = random.Random(0)
    mats = {}
    pair = {tuple(p["materials"]): p for p in scene["contact_pairs"]}
    for name, m in scene["materials"].items():
        own = pair.get((name, name)) or scene["materials"][name]
        mats[name] = O.materials.append(ViscElMat(
            kn=2 * num(own["kn"]), ks=2 * num(own["ks"]), cn=2 * num(own["eta_n"]), cs=2 * num(own["eta_s"]),
            frictionAngle=math.atan(num(own["mu"])), density=float(m.get("density", 1000.0)), label=name))
    wall_params = {tuple(p["materials"]): p for p in scene["wall_pairs"]}
    particles = scene["particles"]
    ids = []
    for p in particles:
        b = utils.sphere((p["x"], p["y"], p["z"]), p["r"], material=mats[p["material"]],
                         color=(rng.random(), rng.random(), rng.random()), fixed=False)
        b.state.mass = p["mass"]
        b.state.inertia = (p["inertia"],) * 3
        b.state.vel = (p["vx"], p["vy"], p["vz"])
        b.state.angVel = tuple(p["omega"])
        b.state.blockedDOFs = "xyzXYZ" if p["fixed"] else ""
        ids.append(O.bodies.append(b))
    rmax = max(p["r"] for p in particles)
    lo = [min(p[c] for p in particles) for c in "xyz"]
    hi = [max(p[c] for p in particles) for c in "xyz"]
    centre = [0.5 * (a + b) for a, b in zip(lo, hi)]
    duration = scene["time"]["duration"]
    wall_material = {}
    for w in scene["walls"]:
        if w["kind"] == "plane":
            tris = [plane_triangle(w["point"], w["normal"], centre,
                                   plane_inradius(particles, w["velocity"], duration, rmax))]
        else:
            tris = w["triangles"]
        for t in tris:
            f = utils.facet([tuple(v) for v in t], material=mats[w["material"]], color=(0.5, 0.5, 0.5), wire=False)
            f.state.vel = tuple(w["velocity"])
            wall_material[O.bodies.append(f)] = w["material"]
    particle_material = {bid: p["material"] for bid, p in zip(ids, particles)}
    g = scene["gravity"]
    dt = scene["time"]["dt"]
    O.dt = dt

    used = {(pm, wm) for pm in set(particle_material.values()) for wm in set(wall_material.values())}

    def wall_override3():
        for bid, m in wall_material.items():
            for i in O.interactions.withBody(bid):
                if not i.isReal:
                    continue
                vals = wall_params[(particle_material[i.id2 if i.id1 == bid else i.id1], m)]
                if i.phys.kn != num(vals["kn"]):
                    i.phys.kn, i.phys.ks = num(vals["kn"]), num(vals["ks"])
                    i.phys.cn, i.phys.cs = num(vals["eta_n"]), num(vals["eta_s"])
                    i.phys.tangensOfFrictionAngle = num(vals["mu"])
    __import__("builtins").wall_override3 = wall_override3
    override = any(u in wall_params and not yade_gives(pair, scene["materials"], wall_params[u], u) for u in used)
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Facet_Aabb()], label="collider"),
        InteractionLoop([Ig2_Sphere_Sphere_ScGeom(avoidGranularRatcheting=False), Ig2_Facet_Sphere_ScGeom()],
                        [Ip2_ViscElMat_ViscElMat_ViscElPhys()], [Law2_ScGeom_ViscElPhys_Basic()]),
    ] + ([PyRunner(command="wall_override3()", iterPeriod=1)] if override else []) + [
        NewtonIntegrator(damping=float(scene.get("integrator", {}).get("local_damping", 0.0)), gravity=tuple(g)),
    ]
    cols = COLUMNS[:-1]
    ts = open(os.path.join(out, "timeseries.csv"), "w")
    ts.write(",".join(cols) + "\n")

    def row3():
        ke = pe = el = 0.0
        nc = 0
        for bid in ids:
            b = O.bodies[bid]
            if b.state.blockedDOFs == "xyzXYZ":
                continue
            v, w = b.state.vel, b.state.angVel
            ke += 0.5 * b.state.mass * (v[0] ** 2 + v[1] ** 2 + v[2] ** 2) + 0.5 * b.state.inertia[0] * (
                w[0] ** 2 + w[1] ** 2 + w[2] ** 2)
            pe -= b.state.mass * (g[0] * b.state.pos[0] + g[1] * b.state.pos[1] + g[2] * b.state.pos[2])
        for i in O.interactions:
            if i.isReal and i.geom.penetrationDepth > 0:
                nc += 1
                fs = i.phys.shearForce
                el += 0.5 * i.phys.kn * i.geom.penetrationDepth ** 2 + (
                    0.5 * (fs[0] ** 2 + fs[1] ** 2 + fs[2] ** 2) / i.phys.ks if i.phys.ks > 0 else 0.0)
        r = {"t": O.iter * dt, "kinetic_energy": ke, "elastic_energy": el, "potential_energy": pe,
             "dissipated_energy": float("nan"), "external_work": float("nan"), "n_contacts": nc, "n_links": 0,
             "n_links_broken": 0, "max_overlap_ratio": float("nan")}
        ts.write(",".join(fmt(r[c]) for c in cols) + "\n")
        return math.isfinite(ke) and math.isfinite(el)

    meta = {"engine": "yade", "engine_version": "2023.02a", "dimensions": 3, "scene": scene["name"], "dt": dt,
            "steps": 0, "wall_seconds": 0.0, "n_particles": len(particles), "status": "running",
            "laws": scene["laws"], "mass_model": "sphere", "threads": 1,
            "wall_override": override, "units": units_block(cols + FINAL_COLUMNS_3D, None)}
    t0 = time.time()
    step_seconds = 0.0
    n_steps = max(1, int(round(duration / dt)))
    every = max(1, int(round(scene["output"]["every"] / dt)))
    status, message, done = "ok", "", 0
    while done < n_steps:
        if not row3():
            status, message = "unstable", f"non-finite energy at t = {O.iter * dt:.6g} s"
            break
        n = min(every, n_steps - done)
        t_loop = time.perf_counter()
        run_steps(n)
        step_seconds += time.perf_counter() - t_loop
        done += n
    if status == "ok":
        row3()
    ts.close()
    with open(os.path.join(out, "final.csv"), "w") as fh:
        fh.write(",".join(FINAL_COLUMNS_3D) + "\n")
        for k, (bid, p) in enumerate(zip(ids, particles)):
            b = O.bodies[bid]
            fh.write(",".join([str(k), p["material"]] + [fmt(b.state.pos[c]) for c in range(3)] + [fmt(p["r"])]
                              + [fmt(b.state.vel[c]) for c in range(3)] + [fmt(b.state.angVel[c]) for c in range(3)]
                              + [str(int(p["fixed"]))]) + "\n")
    meta.update(steps=O.iter, wall_seconds=time.time() - t0, step_seconds=step_seconds, status=status,
                message=message)
    with open(os.path.join(out, "meta.json"), "w") as fh:
        json.dump(meta, fh, indent=2, sort_keys=True)
    if status != "ok":
        sys.stderr.write(f"unstable: {scene_path}: {message}\n")
        sys.exit(3)


def run_steps(n):
    """O.run(n) and wait for it. Not O.run(n, True): its wait polls every 40 ms (measured: 40 calls of
    8 steps of one sphere take 1.61 s that way, 0.005 s polling every 20 us), so with a row every few
    steps YADE's time was its wait."""
    O.run(n)
    while O.running:
        time.sleep(2e-5)


main()
