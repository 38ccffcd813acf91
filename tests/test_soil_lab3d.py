"""The 3D lab cell (soil_lab/cell3d.py) against an independent answer: a perfect FCC sample pressed
in uniaxial strain between six frictionless platens reads, once at rest, the platen stresses of the
linear static spring network of the same spheres (tests/static_network.py, a sparse solve of the
contacts' normal and tangential springs with the spheres' rotations, no time stepping)."""
import numpy as np
import pytest

from native_model import SceneError, scene_from_dict
from soil_lab.cell3d import PLATENS3, build_cell3

from static_network import platen_forces

KN, KS = 1200.0, 300.0


def scene3(**block):
    return scene_from_dict({
        "name": "lab3", "dimensions": 3, "time": {"dt": "auto"},
        "materials": {"soil": {"density": 2650.0, "kn": KN, "ks": KS, "eta_n": 0.01, "eta_s": 0.005, "mu": 0.9},
                      "wall": {"kn": KN, "ks": KS, "eta_n": 0.01, "eta_s": 0.005, "mu": 0.3}},
        "block": {"packing": "fcc", "size": [0.02, 0.02, 0.02], "radius": 0.001, "material": "soil",
                  "container": {"material": "wall"}, **block},
        "integrator": {"local_damping": 0.3},
        "stages": [{"kind": "consolidation", "duration": 0.01, "output_every": 0.01}]}, "<lab3>")


def test_a_3d_cell_in_uniaxial_strain_reads_the_static_spring_network_s_stresses():
    """An FCC sample 12 mm across (256 spheres of r = 1 mm, touching), the top platen pressed in by
    a strain of 1e-3 over 0.02 s and held 0.035 s (local damping 0.3 brings it to rest): the six
    platen stresses (mean over the last 0.005 s) equal the static network's within 1e-3; the
    lateral stress is the network's too (its in-plane contacts open: a lateral expansion of a few
    1e-5 into the side platens)."""
    cell = build_cell3(scene3(), "soil", (0.012, 0.012, 0.012), seed=0, jitter=0.0)
    p = cell.sim.particles
    pos0 = p.pos.copy()
    lo = np.array([cell.position(n) for n in ("left", "front", "bottom")])
    hi = np.array([cell.position(n) for n in ("right", "back", "top")])
    height = cell.box()[2]
    cell.set_speed("top", 1e-3 * height / 0.02)
    cell.advance(int(round(0.02 / cell.dt)))
    cell.set_speed("top", 0.0)
    moved = hi[2] - cell.position("top")
    assert moved == pytest.approx(1e-3 * height, rel=0.01)
    cell.advance(int(round(0.03 / cell.dt)))
    got = cell.stresses(cell.advance(int(round(0.005 / cell.dt)))[0])
    force, _ = platen_forces(pos0, p.radius, KN, KS, KN, lo, hi, {"top": moved})
    L, W, H = cell.box()
    area = {"bottom": L * W, "top": L * W, "left": W * H, "right": W * H, "front": L * H, "back": L * H}
    for name in PLATENS3:
        assert got[name] == pytest.approx(force[name] / area[name], rel=1e-3), name
    assert got["top"] > 3.0 * got["left"] > 0.0


def test_a_3d_cell_samples_the_block_s_packing():
    """The sample is the scene's block in small: its FCC lattice (jittered as asked) or a poured
    packing of its polydispersity; the platens start touching the outer spheres."""
    cell = build_cell3(scene3(jitter=0.05, seed=2), "soil", (0.012, 0.012, 0.012), seed=7)
    r = cell.sim.particles.radius
    assert r.min() < 1e-3 and r.min() >= 0.95e-3 and cell.sim.scene.n_particles == 256
    pos = cell.sim.particles.pos
    assert cell.position("bottom") == pytest.approx(float(np.min(pos[:, 2] - r)))
    assert cell.position("right") == pytest.approx(float(np.max(pos[:, 0] + r)))
    poured = build_cell3(scene_from_dict({**scene3().raw, "block": {"packing": "poured", "size": [0.02, 0.02, 0.02],
                                                                    "radius": 0.001, "polydispersity": 0.2,
                                                                    "material": "soil",
                                                                    "container": {"material": "wall"}}}, "<p>"),
                         "soil", (0.012, 0.012, 0.012), seed=3)
    rp = poured.sim.particles.radius
    assert rp.max() <= 1.2e-3 and rp.min() >= 0.8e-3 and np.ptp(rp) > 0.2e-3
    with pytest.raises(SceneError, match="no blade or wall material"):
        build_cell3(scene_from_dict({**scene3().raw, "block": {"packing": "fcc", "size": [0.02, 0.02, 0.02],
                                                               "radius": 0.001, "material": "soil"}}, "<bare>"),
                    "soil", (0.012, 0.012, 0.012), seed=0)


def _network_modulus(pos, r, lo, hi, m0, da):
    """Young's modulus and Poisson's ratio of the static network along z under a constant lateral
    stress: the sample pressed by m0 on all six platens (every contact closed: the answer is linear
    from there), then the top by da more with the sides moved so their stresses stay the preload's
    (solved from two more solves, the network being linear while no contact opens)."""
    size = hi - lo
    area = np.array([size[1] * size[2], size[0] * size[2], size[0] * size[1]])

    def sides(extra):
        moves = {n: m0 for n in PLATENS3}
        for n, v in extra.items():
            moves[n] += v
        f, _ = platen_forces(pos, r, KN, KS, KN, lo, hi, moves)
        return np.array([0.5 * (f["left"] + f["right"]) / area[0], 0.5 * (f["front"] + f["back"]) / area[1],
                         0.5 * (f["top"] + f["bottom"]) / area[2]])
    base = sides({})
    top = sides({"top": da}) - base
    ex = sides({"left": da, "right": da}) - base
    ey = sides({"front": da, "back": da}) - base
    a, b = np.linalg.solve(np.array([[ex[0], ey[0]], [ex[1], ey[1]]]), -top[:2])   # lateral stresses unchanged
    dsz = top[2] + a * ex[2] + b * ey[2]
    ez = da / size[2]
    return dsz / ez, np.array([2 * a * da / size[0], 2 * b * da / size[1]]) / ez, base


def test_a_3d_triaxial_test_reads_the_static_network_s_modulus_and_poisson_ratio():
    """The triaxial test (protocols.consolidate, then protocols.biaxial with the four sides
    servo-held) on a perfect FCC sample: seated isotropically at 1.5 kPa, every platen reads it within
    the servo's 2 %; compressed axially at 0.05/s to 1.5e-3 with the sides held, the sides read
    the confining stress within 2 % and the slope of q against the axial strain over 3e-4 .. 1.2e-3
    is the static network's Young's modulus under a constant lateral stress (tests/static_network.py,
    the same spheres seated at the same stress) within 1 %, the volumetric strain's slope
    1 - 2 nu within 0.02 of the network's (a wave crosses the 12 mm sample some 40 times per 1e-3 of
    strain; measured: E 5.572e5 against 5.568e5 Pa, 1 - 2 nu 0.683 against 0.694)."""
    from soil_lab.cell3d import stiffness_scale3
    from soil_lab.protocols import Settings, biaxial, consolidate
    sc = scene3()
    cell = build_cell3(sc, "soil", (0.012, 0.012, 0.012), seed=0, jitter=0.0)
    p = cell.sim.particles
    pos0, r = p.pos.copy(), p.radius.copy()
    lo = np.array([cell.position(n) for n in ("left", "front", "bottom")])
    hi = np.array([cell.position(n) for n in ("right", "back", "top")])
    modulus = stiffness_scale3(sc, "soil")
    st = Settings(servo_steps=20, record_every=2)
    sigma0 = 1500.0
    consolidate(cell, {n: sigma0 for n in PLATENS3}, modulus, st)
    seated = cell.stresses(cell.advance(st.servo_steps)[0])
    for n in PLATENS3:
        assert seated[n] == pytest.approx(sigma0, rel=0.02), n
    m0 = float(np.mean([hi[2] - cell.position("top"), cell.position("bottom") - lo[2]]))
    rows = biaxial(cell, sigma0, 0.05, 1.5e-3, modulus, st)
    ea = np.array([x["axial_strain"] for x in rows])
    q = np.array([x["q"] for x in rows])
    ev = np.array([x["volumetric_strain"] for x in rows])
    s3 = np.array([x["sigma3"] for x in rows])
    fit = (ea > 3e-4) & (ea < 1.2e-3)
    assert np.count_nonzero(fit) >= 10
    assert np.all(np.abs(s3[fit] / sigma0 - 1.0) < 0.02)
    E = np.polyfit(ea[fit], q[fit], 1)[0]
    slope_v = np.polyfit(ea[fit], ev[fit], 1)[0]
    E_net, lateral, base = _network_modulus(pos0, r, lo, hi, m0, 1e-6)
    nu_net = -lateral.mean()
    print(f"engine E {E:.5g} Pa, dev/dea {slope_v:.4f}; network E {E_net:.5g} Pa, nu {lateral}, "
          f"preload {base} Pa at m0 {m0:.3g} m")
    assert E == pytest.approx(E_net, rel=0.01)
    assert slope_v == pytest.approx(1.0 - 2.0 * nu_net, abs=0.02)


def test_the_lab_command_runs_triaxial_tests_on_a_3d_scene(tmp_path):
    """``python -m soil_lab`` on a 3D scene runs the triaxial test in the 3D cell (one sample of the
    slab cut's soil, 10 x 10 x 20 mm, at the three default stresses): lab.json says so and carries
    phi, c, E50, the density and (direct tension) the tensile strength with their intervals; the sides' servo holds the confining stress
    within 20 % on every recorded row and 3 % on their mean (measured at 0.05/s: within 17 %, the
    worst at 53 Pa as the peak passes; at 0.25/s the sides lag to 1.9x) and the density is the elements' mass over the seated box (solid
    fraction between a loose random packing's 0.55 and FCC's 0.74); a size of four numbers is
    refused in one line."""
    import json
    import math
    import subprocess
    import sys
    from pathlib import Path
    import pandas as pd
    root = Path(__file__).resolve().parents[1]
    scene = str(root / "scenes/small3d/slab_cut.yaml")
    out = tmp_path / "lab3"
    p = subprocess.run([sys.executable, "-m", "soil_lab", scene, "--out", str(out), "--tests", "biaxial,tension",
                        "--samples", "1", "--size", "0.01,0.02", "--strain-max", "0.03", "--rate", "0.05", "--rate-check", "0",
                        "--quiet"], capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    lab = json.loads((out / "lab.json").read_text())
    assert lab["dimensions"] == 3 and "triaxial" in lab["compression_test"] and lab["plan"]["size"] == [0.01, 0.01, 0.02]
    for key in ("friction_angle_deg", "cohesion_pa", "bulk_density", "young_modulus_pa"):
        v = lab[key]
        assert math.isfinite(v["value"]) and v["n"] == 3 and v["ci95"][0] <= v["value"] <= v["ci95"][1], key
    t = lab["tests"]["tension"][0]
    assert lab["tensile_strength_pa"]["value"] == pytest.approx(t["peak_force"] / (t["length"] * t["width"]))
    assert t["links_at_end"] < t["links_at_start"]          # pulled through
    curves = pd.read_csv(out / "biaxial.csv")
    held = curves["sigma3"] / curves["pressure"] - 1.0
    assert held.abs().max() < 0.20 and abs(held.mean()) < 0.03, held.describe()
    assert 0.55 * 2650.0 < lab["bulk_density"]["value"] < 0.74 * 2650.0
    for f in lab["figures"] + lab["curves"]:
        assert (out / f).stat().st_size > 0
    p = subprocess.run([sys.executable, "-m", "soil_lab", scene, "--out", str(tmp_path / "x"), "--size",
                        "0.01,0.01,0.01,0.01", "--quiet"], capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1 and "--size" in p.stderr, p.stderr
    assert not (tmp_path / "x" / "lab.json").exists()


def test_the_3d_pull_is_what_the_links_across_a_section_carry():
    """Direct tension in the 3D cell (protocols.tension: the platens taken away, grips of the bottom
    and top layers, the top pulled up): a perfect FCC sample, every touching pair linked
    (k_t 800 N/m, c_d 0.125), 10 x 10 x 30 mm, pulled to 4 % nominal strain before any link breaks;
    the pull read from the grip's power equals the sum of the link forces' vertical parts across
    each of three horizontal sections between the grips within 1 % (measured within 0.2 %) (the 2D test's check, test_soil_lab.py), and the stress is that
    pull over the sample's section."""
    from native_model import form_links
    from soil_lab.protocols import Settings, tension
    raw = scene3().raw
    raw["materials"]["soil"].update(kt=800.0, eta_t=1.0e9, cd=0.125)
    sc = scene_from_dict(raw, "<lab3 linked>")
    cell = build_cell3(sc, "soil", (0.01, 0.01, 0.03), seed=0, jitter=0.0)
    assert form_links(cell.sim, 0.02) > 0
    n0 = cell.n_links()
    rows, geo = tension(cell, 0.25, 0.04, Settings())
    assert cell.n_links() == n0 and rows[-1]["strain"] >= 0.04
    pull = rows[-1]["force"]
    assert pull > 0 and rows[-1]["stress"] == pytest.approx(pull / (geo["length"] * geo["width"]), rel=1e-12)
    # a row's pull is the mean over its interval, and before any link breaks it rises linearly: at
    # the row's end (where the links are read) it is half a row's rise more (2.6 % here; at 0.05/s 0.5 %)
    pull += 0.5 * (rows[-1]["force"] - rows[-2]["force"])
    i, j, f = cell.sim.links()
    p = cell.sim.particles.pos
    d = p[j] - p[i]
    free = cell.sim.particles.fixed == 0
    lo, hi = float(p[free, 2].min()), float(p[free, 2].max())     # between the grips
    for z in np.linspace(lo, hi, 5)[1:-1] + 1e-4:
        cross = (np.minimum(p[i, 2], p[j, 2]) < z) & (np.maximum(p[i, 2], p[j, 2]) > z)
        carried = float(np.sum(f[cross] * np.abs(d[cross, 2]) / np.linalg.norm(d[cross], axis=1)))
        assert carried == pytest.approx(pull, rel=0.01), z


def test_the_3d_shear_box_slides_along_a_plate_weaker_than_the_soil():
    """The interface test in 3D (cell3d.shear_box3: the 2D shear box extruded across y, the frame
    carrying a poured soil without links, mu 0.75, along a plate of mu 0.1 under a servo-held normal
    stress): every test's tau / sigma_n on the plate's middle is the plate's mu within 5 % (below
    it by at most that, the contacts on the plate sliding; above it the Coulomb slider cannot go:
    measured 0.0994 and 0.0982 at 100 and 250 Pa; the plate's middle reads 106 and 231 Pa of
    normal stress under the top's 100 and 250) and the adhesion is zero within 2 Pa.  (At a plate mu of 0.2
    the reading fell to 0.178-0.185, measured with the top's servo on the 2D modulus scale: the spheres next to the plate begin to roll, as in 2D when the
    tool is stronger than the soil; docs/soil_lab.md.)"""
    from soil_lab.lab import Plan, readings, resolved, run_interface
    raw = scene3().raw
    raw["block"] = {"packing": "poured", "size": [0.02, 0.02, 0.02], "radius": 0.001, "polydispersity": 0.2,
                    "material": "soil", "container": {"material": "wall"}}
    raw["gravity"] = [0.0, 0.0, -9.81]
    raw["materials"]["soil"]["mu"] = 0.75
    raw["materials"]["wall"]["mu"] = 0.1
    sc = scene_from_dict(raw, "<poured 3D, plate mu 0.1>")
    plan = resolved(sc, Plan(samples=1, pressures=(100.0, 250.0), interface_size=(0.03, 0.01), tests=("interface",)))
    assert plan.interface_size == (0.03, 0.015, 0.01)
    tests, curves = run_interface(sc, plan, progress=False)
    for t in tests:
        print(f"sigma_n {t['pressure']:g} Pa: tau/sigma_n {t['ratio']:.4f}, read sigma_n {t['sigma_n']:.1f} Pa")
        assert 0.95 * 0.1 <= t["ratio"] <= 0.1 * 1.001
        assert t["sigma_n"] == pytest.approx(t["pressure"], rel=0.10)     # the top's servo; the middle reads more
    lab = readings(sc, plan, [], None, tests)
    assert abs(lab["wall_adhesion_pa"]["value"]) < 2.0


def _pulled_network(pos, r, k, grip, L0):
    """EA (N per unit strain) of the central spring network of every touching pair (stiffness k,
    pulling or pushing alike), the spheres within ``grip`` of the bottom held, those within ``grip``
    of the top moved up together: a sparse linear solve, nothing of the engine's."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as spl
    n = len(r)
    i, j = np.triu_indices(n, 1)
    dvec = pos[j] - pos[i]
    dist = np.linalg.norm(dvec, axis=1)
    touch = dist <= (r[i] + r[j]) * (1 + 1e-9)
    i, j, nv = i[touch], j[touch], dvec[touch] / dist[touch][:, None]
    z = pos[:, 2]
    lo, hi = float(np.min(z - r)), float(np.max(z + r))
    bottom, top = z - r < lo + grip, z + r > hi - grip
    u0 = np.zeros((n, 3))
    u0[top, 2] = 1e-6
    known = np.repeat(bottom | top, 3)
    rows, cols, vals = [], [], []
    for a, b, m in zip(i, j, nv):
        blk = k * np.outer(m, m)
        for p_, q_, sgn in ((a, a, 1), (b, b, 1), (a, b, -1), (b, a, -1)):
            rr, cc = np.meshgrid(np.arange(3 * p_, 3 * p_ + 3), np.arange(3 * q_, 3 * q_ + 3), indexing="ij")
            rows.append(rr.ravel())
            cols.append(cc.ravel())
            vals.append(sgn * blk.ravel())
    K = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(3 * n, 3 * n))
    free = ~known
    u = u0.ravel().copy()
    Kff = K[free][:, free] + sp.identity(int(free.sum())) * 1e-9 * k       # floppy surface modes held
    u[free] = spl.spsolve(Kff.tocsc(), -K[free][:, known] @ u[known])
    f = K @ u
    return float(np.sum(f.reshape(n, 3)[top, 2])) / (1e-6 / L0)


def test_a_3d_root_sheet_s_axial_stiffness_is_its_spring_network_s():
    """soil_lab/roots.py on a 3D root sheet (4 mm thick, 20 mm long, 14 and 28 mm wide, perfect FCC
    spheres, every touching pair linked: nothing else within the reach 1.125 (r_i + r_j)): with k_n = k_t (links pulling, contacts pushing: one spring each way)
    and k_s = 0 the sample is a linear central spring network, and its EA read from the lab's
    tension test (slope of the pull against the strain, 0.1 .. 0.5 %) equals the network's, solved
    statically, within 3 % (measured 1.5 %).  Per metre of sheet the reading grows with the width
    (1437, 1784, 1969 N/m at 14, 28, 56 mm: the free edges are softer), so sheets are compared at
    one width."""
    from soil_lab.roots import axial_stiffness
    raw = scene3().raw
    raw["materials"]["root"] = {"density": 2650.0, "kn": 1000.0, "ks": 0.0, "eta_n": 0.01, "eta_s": 0.0,
                                "mu": 0.5, "kt": 1000.0, "cd": 0.125}
    sc = scene_from_dict(raw, "<root sheet>")
    for width in (0.014, 0.028):
        got = axial_stiffness(sc, "root", 0.004, 0.02, width=width)
        cell = build_cell3(sc, "root", (0.004, width, 0.02), seed=1, jitter=0.0)
        p = cell.sim.particles
        ref = _pulled_network(p.pos.copy(), p.radius.copy(), 1000.0, 3.0 * 1e-3, got["geometry"]["height"])
        print(f"width {width * 1e3:g} mm: EA {got['ea']:.5g} N (network {ref:.5g}), {got['ea_per_m']:.5g} N/m")
        assert got["links_at_end"] == got["links"] and got["rows_fitted"] >= 5
        assert got["ea"] == pytest.approx(ref, rel=0.03)
        assert got["ea_per_m"] == pytest.approx(got["ea"] / got["geometry"]["width"])


@pytest.mark.parametrize("scene,args,key", [("small/fig13_root12_v08.yaml", ["--material", "clay"], "--material"),
                                            ("small/cut_no_tension.yaml", ["--material", "soil"], "materials.soil.kt"),
                                            ("small/fig13_root12_v08.yaml", ["--diameter", "-1"], "--diameter")])
def test_root_stiffness_bad_input_is_one_line(tmp_path, scene, args, key):
    import subprocess
    import sys
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    p = subprocess.run([sys.executable, "-m", "soil_lab", "root-stiffness", str(root / "scenes" / scene), *args],
                       capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1 and key in p.stderr, p.stderr


def test_the_calibration_search_refuses_a_3d_scene_in_one_line(tmp_path):
    import subprocess
    import sys
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    p = subprocess.run([sys.executable, "-m", "soil_lab", "calibrate", str(root / "scenes/small3d/slab_cut.yaml"),
                        "--phi", "28", "--c", "1000", "--out", str(tmp_path / "cal")],
                       capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1 and "dimensions" in p.stderr, p.stderr
    assert not (tmp_path / "cal").exists()
