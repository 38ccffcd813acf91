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
