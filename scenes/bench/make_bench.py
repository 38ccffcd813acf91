"""Write the benchmark scenes (every engine runs them): the paper's hex block of 2856 elements
and a 16x larger one of 45,984 (96 rows of 240/239), settling under gravity in their container, no tension, sphere
mass, no stages; and the 3D bench, the paper's 120 x 80 mm block 40 mm across as an FCC packing (every sphere touching twelve: dense from the first step) of
63,504 spheres of r = 1 mm settling in a container of planes, and the same block cut: a 5 mm blade across its
width (blade_plane_strain.stl), its tip 35 mm deep, pushed through at 0.8 m/s.

    python scenes/bench/make_bench.py
"""
from pathlib import Path

import yaml

HERE = Path(__file__).resolve().parent
MATS = {"soil": {"density": 2650, "kn": 1200, "ks": 300, "eta_n": 0.01, "eta_s": 0.005, "mu": 0.75},
        "wall": {"kn": 12000, "ks": 3000, "eta_n": 0.04, "eta_s": 0.02, "mu": 0.75}}
# the 3D bench's walls carry the soil's own values: YADE's ViscEl rule then gives the element-wall
# contacts their values by itself, and its run is YADE's, not a per-step Python override's
MATS3 = {"soil": MATS["soil"], "wall": {k: v for k, v in MATS["soil"].items() if k != "density"}}


def scene(name, size, rows, steps=2000, dt=1.0e-6):
    return {"name": name, "mass": {"model": "sphere"}, "gravity": [0.0, -9.81],
            "time": {"dt": dt, "duration": steps * dt}, "output": {"every": steps * dt / 4},
            "materials": MATS,
            # the conventions all three engines share (README: cross-checks)
            "tangential": {"slider_limits": "spring", "arm": "contact_point"},
            "block": {"packing": "hex", "size": list(size), "radius": 1.0e-3, "rows": rows,
                      "material": "soil", "container": {"material": "wall"}}}


def scene3d(name, size, steps=2000, dt=1.0e-6):
    return {"name": name, "dimensions": 3, "gravity": [0.0, 0.0, -9.81],
            "time": {"dt": dt, "duration": steps * dt}, "output": {"every": steps * dt / 4},
            "materials": MATS3, "tangential": {"slider_limits": "spring", "arm": "contact_point"},
            "block": {"packing": "fcc", "size": list(size), "radius": 1.0e-3,
                      "material": "soil", "container": {"material": "wall"}}}


def box_stl(name, lo, hi):
    """A closed box lo-hi (x, y, z) as 12 triangles (ASCII STL), outward normals."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    v = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0), (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
    quads = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (2, 3, 7, 6), (1, 2, 6, 5), (0, 4, 7, 3)]
    lines = [f"solid {name}"]
    for a, b, c, d in quads:
        for t in ((a, b, c), (a, c, d)):
            lines += ["  facet normal 0 0 0", "    outer loop"]
            lines += [f"      vertex {v[k][0]:.6g} {v[k][1]:.6g} {v[k][2]:.6g}" for k in t]
            lines += ["    endloop", "  endfacet"]
    return "\n".join(lines + [f"endsolid {name}"]) + "\n"


def cut3d(name, size, depth=0.035, speed=0.8, steps=2000, dt=1.0e-6):
    """The dense 3D cut: the FCC block in a floor and three sides (the left one open), a 5 mm blade
    across the whole width (plane strain) with its tip `depth` below the top, its front face on the
    block's left edge, moving +x through the packing."""
    L, W, H = size
    d = scene3d(name, size, steps, dt)
    d["block"].pop("container")
    d["walls"] = [{"kind": "plane", "point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0], "material": "wall"},
                  {"kind": "plane", "point": [L, 0.0, 0.0], "normal": [-1.0, 0.0, 0.0], "material": "wall"},
                  {"kind": "plane", "point": [0.0, 0.0, 0.0], "normal": [0.0, 1.0, 0.0], "material": "wall"},
                  {"kind": "plane", "point": [0.0, W, 0.0], "normal": [0.0, -1.0, 0.0], "material": "wall"},
                  {"kind": "mesh", "file": "blade_plane_strain.stl", "material": "wall", "velocity": [speed, 0.0, 0.0]}]
    return d, box_stl("blade", (-0.005, -0.001, H - depth), (0.0, W + 0.001, H + 0.02))


def files():
    out = {HERE / f"{name}.yaml": "# Written by scenes/bench/make_bench.py\n"
           + yaml.safe_dump(scene(name, size, rows), sort_keys=False, default_flow_style=None)
           for name, size, rows in (("settle_2856", (0.12, 0.08), 48), ("settle_45984", (0.48, 0.32), 192))}
    out[HERE / "settle3d_63504.yaml"] = ("# Written by scenes/bench/make_bench.py\n"
                                         + yaml.safe_dump(scene3d("settle3d_63504", (0.12, 0.04, 0.08)),
                                                          sort_keys=False, default_flow_style=None))
    d, blade = cut3d("cut3d_63504", (0.12, 0.04, 0.08))
    out[HERE / "cut3d_63504.yaml"] = ("# Written by scenes/bench/make_bench.py\n"
                                      + yaml.safe_dump(d, sort_keys=False, default_flow_style=None))
    out[HERE / "blade_plane_strain.stl"] = blade
    return out


if __name__ == "__main__":
    import sys
    sys.path.insert(0, str(HERE.parent))
    import writer
    sys.exit(writer.main(__doc__.splitlines()[0], files()))
