"""Write the benchmark scenes (every engine runs them): the paper's hex block of 2856 elements
and a 16x larger one of 45,984 (96 rows of 240/239), settling under gravity in their container, no tension, sphere
mass, no stages; and the 3D bench, the paper's 120 x 80 mm block 40 mm across as an FCC packing (every sphere touching twelve: dense from the first step) of
63,504 spheres of r = 1 mm settling in a container of planes (native and LIGGGHTS: YADE's adapter is 2D so far).

    python scenes/bench/make_bench.py
"""
from pathlib import Path

import yaml

HERE = Path(__file__).resolve().parent
MATS = {"soil": {"density": 2650, "kn": 1200, "ks": 300, "eta_n": 0.01, "eta_s": 0.005, "mu": 0.75},
        "wall": {"kn": 12000, "ks": 3000, "eta_n": 0.04, "eta_s": 0.02, "mu": 0.75}}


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
            "materials": MATS, "tangential": {"slider_limits": "spring", "arm": "contact_point"},
            "block": {"packing": "fcc", "size": list(size), "radius": 1.0e-3,
                      "material": "soil", "container": {"material": "wall"}}}


def files():
    out = {HERE / f"{name}.yaml": "# Written by scenes/bench/make_bench.py\n"
           + yaml.safe_dump(scene(name, size, rows), sort_keys=False, default_flow_style=None)
           for name, size, rows in (("settle_2856", (0.12, 0.08), 48), ("settle_45984", (0.48, 0.32), 192))}
    out[HERE / "settle3d_63504.yaml"] = ("# Written by scenes/bench/make_bench.py\n"
                                         + yaml.safe_dump(scene3d("settle3d_63504", (0.12, 0.04, 0.08)),
                                                          sort_keys=False, default_flow_style=None))
    return out


if __name__ == "__main__":
    import sys
    sys.path.insert(0, str(HERE.parent))
    import writer
    sys.exit(writer.main(__doc__.splitlines()[0], files()))
