"""Write scenes/verification/*.yaml (sphere mass, no tension: every engine can run them) and
scenes/verification/expected.yaml, their analytic answers (final velocities of element 0).

    python scenes/make_verification.py
"""
import math
from pathlib import Path

import yaml

HERE = Path(__file__).resolve().parent / "verification"
R, RHO = 1.0e-3, 2650.0
M = 4.0 / 3.0 * math.pi * R ** 3 * RHO
I = 0.4 * M * R * R


def wall_scene(name, vx, vy, kn=1200.0, ks=300.0, eta_n=0.0, eta_s=0.0, mu=0.3, gravity=(0.0, 0.0),
               duration=None, y0=None, dt=None, resolution=200):
    tc = math.pi * math.sqrt(M / kn)
    duration = duration or 1.6 * tc
    m = {"kn": kn, "ks": ks, "eta_n": eta_n, "eta_s": eta_s, "mu": mu}
    return {"name": name, "mass": {"model": "sphere"}, "gravity": list(gravity),
            "time": {"dt": dt or tc / resolution, "duration": duration}, "output": {"every": duration / 40},
            "materials": {"soil": {"density": RHO, **m}, "wall": dict(m)},
            "particles": [{"x": 0.0, "y": y0 if y0 is not None else R + 1e-7, "r": R, "material": "soil",
                           "vx": vx, "vy": vy, "omega": 0.0}],
            "walls": [{"from": [-0.2, 0.0], "to": [0.2, 0.0], "material": "wall"}],
            "checks": {"initial_overlap_tolerance": 0.05},
            # the conventions all three engines share: the tangential force acts at the contact
            # point (moment arm r - overlap/2), the slider caps the spring (the answers below are
            # those of rigid bodies: the arm moves the spin by about overlap / 2r, 0.2 % here)
            "tangential": {"arm": "contact_point", "slider_limits": "spring"}}


def scenes(resolution=200):
    """name -> (scene dict, analytic final velocities); dt = contact duration / resolution."""
    out = {}
    zeta = 0.3
    theta = math.pi - 2 * math.asin(zeta)
    e = math.exp(-zeta * theta / math.sqrt(1 - zeta ** 2))
    out["normal_damped"] = (wall_scene("normal_damped", 0.0, -0.05, eta_n=2 * zeta * math.sqrt(1200 * M), resolution=resolution),
                            {"vx": 0.0, "vy": 0.05 * e, "omega": 0.0})
    mu, vn, vt = 0.3, 0.05, 0.25
    jn = 2 * M * vn
    out["oblique_sliding"] = (wall_scene("oblique_sliding", vt, -vn, mu=mu, resolution=resolution),
                              {"vx": vt - mu * jn / M, "vy": vn, "omega": -R * mu * jn / I})
    vt = 0.025
    out["oblique_sticking"] = (wall_scene("oblique_sticking", vt, -vn, ks=1200 / 3.5, mu=1e6, resolution=resolution),
                               {"vx": vt * (1 - 2 / 3.5), "vy": vn, "omega": -2 * vt / 3.5 * M * R / I})
    kn = 1e4
    d = wall_scene("rolling", 0.2, 0.0, kn=kn, ks=kn / 4, eta_n=2 * 0.5 * math.sqrt(kn * M), mu=0.3,
                   gravity=(0.0, -9.81), duration=0.03, y0=R - M * 9.81 / kn, dt=2e-6)
    for m in d["materials"].values():
        m["eta_s"] = 2 * 0.5 * math.sqrt(kn / 4 * M / 3.5)
    # dx: the distance it travels, sliding until v = omega r at t_r = 2 v0 / (7 mu g), then rolling
    v0, g, T = 0.2, 9.81, 0.03
    t_r = 2 * v0 / (7 * mu * g)
    dx = v0 * t_r - 0.5 * mu * g * t_r ** 2 + v0 * 5 / 7 * (T - t_r)
    out["rolling"] = (d, {"vx": v0 * 5 / 7, "vy": 0.0, "omega": -v0 * 5 / 7 / R, "dx": dx})
    return out


def files():
    out, expected = {}, {}
    for name, (d, exp) in scenes().items():
        out[HERE / f"{name}.yaml"] = ("# Written by scenes/make_verification.py; analytic answer in expected.yaml\n"
                                      + yaml.safe_dump(d, sort_keys=False, default_flow_style=None))
        expected[name] = {k: float(v) for k, v in exp.items()}
    out[HERE / "expected.yaml"] = ("# Analytic final velocities (vx, vy m/s; omega rad/s) of element 0; dx (m): the\n"
                                   "# distance it travels (rolling)\n"
                                   + yaml.safe_dump(expected, sort_keys=True))
    return out


if __name__ == "__main__":
    import sys

    import writer
    sys.exit(writer.main(__doc__.splitlines()[0], files()))
