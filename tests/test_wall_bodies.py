"""One contact per element per wall body.  A body made of several segments (the blade polygon, a floor
in pieces) touches an element once, through the closest of its segments (edge or vertex), and the
tangential spring carries over when the element slides from one segment to the next.  Segments of
different bodies stay separate contacts (the container's concave corners: floor and side).

Each test holds the one-body result against an analytic answer or a single-segment twin, and shows
that segments taken as separate bodies (what the engine did before) double the contact there."""
import math

import numpy as np
import pytest

from helpers import run, scene

R = 1.0e-3
SOIL = {"density": 2650.0, "kn": 1200.0, "ks": 300.0, "eta_n": 0.0, "eta_s": 0.0, "mu": 0.3}
WALL = {"kn": 12000.0, "ks": 3000.0, "eta_n": 0.0, "eta_s": 0.0, "mu": 0.3}
M = 4.0 / 3.0 * math.pi * R ** 3 * 2650.0          # sphere mass of the test element


def _walls(segments, body):
    return [{"from": list(a), "to": list(b), "material": "wall", **({"body": body} if body else {})}
            for a, b in segments]


def test_an_element_resting_on_the_joint_of_a_split_floor_sits_at_one_contacts_overlap():
    g = 9.81
    wall = dict(WALL, eta_n=2 * math.sqrt(M * WALL["kn"]))      # critically damped: it settles
    split = [((-0.01, 0.0), (0.0, 0.0)), ((0.0, 0.0), (0.01, 0.0))]
    overlap = {}
    for body in ("floor", None):
        sc = scene([{"x": 0.0, "y": R, "r": R, "material": "soil"}],
                   materials={"soil": dict(SOIL), "wall": wall}, walls=_walls(split, body),
                   dt=1e-7, duration=4e-3, gravity=(0.0, -g))
        sim, res = run(sc)
        overlap[body] = R - sim.particles.pos[0, 1]
        assert res.timeseries["n_contacts"][-1] == (1 if body else 2)
    assert overlap["floor"] == pytest.approx(M * g / WALL["kn"], rel=1e-6)
    assert overlap[None] == pytest.approx(M * g / (2 * WALL["kn"]), rel=1e-6)   # two segments: twice the stiffness


def _impact_duration(walls, vy=0.05, y0=-R - 1e-5, dt=1e-8):
    sc = scene([{"x": 0.0, "y": y0, "r": R, "material": "soil", "vy": vy}],
               materials={"soil": dict(SOIL), "wall": dict(WALL)}, walls=walls, dt=dt, duration=6e-4, every=dt)
    _, res = run(sc)
    return np.count_nonzero(res.timeseries["n_contacts"] > 0) * dt


def test_an_impact_on_a_convex_vertex_lasts_as_long_as_one_on_a_flat_wall():
    """The blade's tip: two segments meeting at a vertex the element hits head on."""
    wedge = [((0.0, 0.0), (-0.005, 0.005)), ((0.0, 0.0), (0.005, 0.005))]      # a V pointing down at the element
    flat = [((-0.01, 0.0), (0.01, 0.0))]
    analytic = math.pi * math.sqrt(M / WALL["kn"])                            # half a period of the contact spring
    t_flat = _impact_duration(_walls(flat, None))
    t_tip = _impact_duration(_walls(wedge, "blade"))
    t_two = _impact_duration(_walls(wedge, None))
    assert t_flat == pytest.approx(analytic, rel=2e-3)
    assert t_tip == pytest.approx(t_flat, abs=2e-8)
    assert t_two == pytest.approx(analytic / math.sqrt(2.0), rel=2e-3)        # two contacts: k doubled


def test_sliding_across_a_joint_gives_no_bump_and_the_budget_closes():
    """An element sliding and rolling along a floor in three pieces of one body moves as on one
    segment (the tangential spring carried across both joints), and the energy budget closes."""
    g = 9.81
    mats = {"soil": dict(SOIL), "wall": dict(WALL, eta_n=2 * math.sqrt(M * WALL["kn"]), eta_s=0.02)}
    start = {"x": -0.0015, "y": R - M * g / WALL["kn"], "r": R, "material": "soil", "vx": 0.2, "omega": 0.0}
    pieces = [((-0.01, 0.0), (-0.001, 0.0)), ((-0.001, 0.0), (0.0004, 0.0)), ((0.0004, 0.0), (0.01, 0.0))]
    runs = {}
    for name, walls in (("one", _walls([((-0.01, 0.0), (0.01, 0.0))], None)), ("pieces", _walls(pieces, "floor")),
                        ("separate", _walls(pieces, None))):
        sc = scene([dict(start)], materials=mats, walls=walls, dt=1e-7, duration=2e-2, every=1e-5,
                   gravity=(0.0, -g))
        sim, res = run(sc)
        runs[name] = (sim, res)
    one, pieces_ = runs["one"][1].timeseries, runs["pieces"][1].timeseries
    assert runs["one"][0].particles.pos[0, 0] > 0.001                        # it crossed both joints
    for c in ("kinetic_energy", "elastic_energy", "dissipated_energy"):
        assert np.allclose(pieces_[c], one[c], rtol=1e-7, atol=1e-22), c
    assert np.allclose(runs["pieces"][0].particles.pos, runs["one"][0].particles.pos, rtol=0, atol=1e-12)
    def budget(ts):
        return (ts["kinetic_energy"] + ts["elastic_energy"] + ts["potential_energy"] + ts["dissipated_energy"]
                - ts["external_work"])
    total = budget(pieces_)
    # closes as on one segment (the carried spring books nothing), to the leapfrog's O(dt) with dashpots
    assert np.allclose(total, budget(one), rtol=1e-9, atol=1e-18)
    assert np.abs(total - total[0]).max() < 2e-4 * total[0]
    # as separate bodies the joints are felt (a second contact with the joint's end point)
    assert not np.allclose(runs["separate"][1].timeseries["elastic_energy"], one["elastic_energy"], rtol=1e-3, atol=0)


def test_the_blade_is_one_body_and_the_container_sides_are_their_own():
    from native_model import load_scene, Simulation
    from pathlib import Path
    sc = load_scene(Path(__file__).resolve().parents[1] / "scenes" / "small" / "cut_no_tension.yaml")
    tags = np.array(sc.wall_tag)
    body = Simulation(sc).walls.body
    assert len(set(body[tags == "blade"])) == 1
    others = body[tags != "blade"]
    assert len(set(others)) == len(others) and not set(others) & set(body[tags == "blade"])
    # blade.contacts: segments makes each of its segments a body of its own (YADE's facets)
    import yaml
    from native_model import scene_from_dict
    d = yaml.safe_load((Path(__file__).resolve().parents[1] / "scenes" / "small" / "cut_no_tension.yaml").read_text())
    d["blade"]["contacts"] = "segments"
    sc2 = scene_from_dict(d)
    body2 = Simulation(sc2).walls.body
    assert len(set(body2[np.array(sc2.wall_tag) == "blade"])) == 4


@pytest.mark.parametrize("contacts", ["body", "segments"])
def test_an_element_pushed_inside_the_blade_leaves_through_the_nearest_face(contacts):
    """An element whose centre has been pushed 0.3 r inside the blade's front face (no gravity, at rest,
    the blade still) is pushed back out in front, through the nearest face.  Before, the contact
    normal pointed from the element to the nearest point of the face, now behind it: the face pushed
    the element on through the blade and out of its back.  With the blade as separate segments (YADE's
    facets) that is still what happens: the check is the closed body's."""
    from native_model import Simulation, scene_from_dict
    from native_model.run.blade import place_blade
    d = {"name": "inside", "mass": {"model": "disk", "thickness": 0.042}, "gravity": [0.0, 0.0],
         "time": {"dt": 1e-6, "duration": 1e-3}, "output": {"every": 1e-4},
         "materials": {"soil": dict(SOIL), "wall": dict(WALL)},
         "block": {"packing": "hex", "size": [0.008, 0.004], "radius": R, "material": "soil"},
         "blade": {"material": "wall", "depth": 0.002, "speed": 0.4, "start_gap": 3e-3, "contacts": contacts}}
    sim = Simulation(scene_from_dict(d, "<inside>"))
    front, tip = place_blade(sim)
    p = sim.particles
    p.pos[1:, 0] += 0.05                                    # the rest of the block out of the way
    p.pos[0] = (front - 0.3 * R, tip + 10 * R)              # centre 0.3 r behind the front face
    sim._rebuild_now()
    sim.step_rows(1000)
    x = p.pos[0, 0]
    if contacts == "body":
        assert x > front + 0.5 * R                          # out in front, and moving away
    else:
        assert x < front - 0.35 * R                         # segments: pushed deeper in
