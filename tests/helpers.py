"""Small scene builders for the tests (scenes as dicts, validated by the real loader)."""
import math

import numpy as np

from native_model import Simulation, scene_from_dict

SOIL = {"density": 2650.0, "kn": 1200.0, "ks": 300.0, "eta_n": 0.0, "eta_s": 0.0, "mu": 0.75}
WALL = {"kn": 12000.0, "ks": 3000.0, "eta_n": 0.0, "eta_s": 0.0, "mu": 0.75}


def scene(particles, materials=None, walls=(), mass=None, dt=1e-6, duration=1e-3, every=None,
          gravity=(0.0, 0.0), **extra):
    d = {"name": "test", "mass": mass or {"model": "sphere"}, "gravity": list(gravity),
         "time": {"dt": dt, "duration": duration}, "output": {"every": every or duration},
         "materials": materials or {"soil": dict(SOIL), "wall": dict(WALL)},
         "particles": list(particles), "walls": list(walls)}
    d.update(extra)
    return scene_from_dict(d, source="<test>")


def mass_of(r, rho, mass):
    """(m, I) of one element under a mass-model dict."""
    if mass["model"] == "sphere":
        m = 4.0 / 3.0 * math.pi * r ** 3 * rho
        return m, 0.4 * m * r * r
    m = math.pi * r * r * mass["thickness"] * rho
    return m, 0.5 * m * r * r


MASS_MODELS = [{"model": "sphere"}, {"model": "disk", "thickness": 0.025}]
MASS_IDS = ["sphere", "disk"]


def run(sc, **kw):
    sim = Simulation(sc, **kw)
    res = sim.run()
    return sim, res


def contact_duration(res, dt):
    """Time with at least one contact, from a series written every step."""
    return np.count_nonzero(res.timeseries["n_contacts"] > 0) * dt
