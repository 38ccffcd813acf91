"""Write scenes/verification3d/: the 2D verification scenes laid in the x-z plane of a 3D scene
(their answers are the 2D ones: tests/test_3d.py holds the two engines equal to round-off), a
sphere at rest on a two-triangle mesh across its joint (floor.stl), and expected.yaml.

    python scenes/make_verification3d.py

Axes: x along the cut, y across, z up; a 2D scene's y is z, its spin omega is -omega_y, and a
horizontal floor segment becomes the plane z = const with its normal up.
"""
import math
from pathlib import Path

import yaml

from make_verification import HERE as HERE_2D, M, R, scenes as scenes_2d

HERE = Path(__file__).resolve().parent / "verification3d"
TWO_DISKS = HERE_2D / "two_disks.yaml"


def as_3d(d):
    """A 2D scene dict laid in the x-z plane (y -> z, omega -> -omega_y, a floor segment -> a plane)."""
    out = {"name": d["name"], "dimensions": 3}
    g = d.get("gravity", [0.0, 0.0])
    out["gravity"] = [g[0], 0.0, g[1]]
    out.update({k: v for k, v in d.items() if k not in ("name", "mass", "particles", "walls", "gravity")})
    out["particles"] = []
    for p in d["particles"]:
        q = {"x": p["x"], "y": 0.0, "z": p["y"], "r": p["r"], "material": p["material"]}
        for k, v in (("vx", p.get("vx", 0.0)), ("vz", p.get("vy", 0.0))):
            if v:
                q[k] = v
        if p.get("omega", 0.0):
            q["omega"] = [0.0, -p["omega"], 0.0]
        if "fixed" in p:
            q["fixed"] = p["fixed"]
        out["particles"].append(q)
    walls = []
    for w in d.get("walls", []):
        (ax, ay), (bx, by) = w["from"], w["to"]
        if ay != by or bx <= ax:
            raise ValueError(f"{d['name']}: only floors (horizontal segments, elements above) are laid in 3D")
        walls.append({"kind": "plane", "point": [0.0, 0.0, ay], "normal": [0.0, 0.0, 1.0], "material": w["material"]})
    out["walls"] = walls
    return out


def two_triangles_stl(half=0.01):
    """A square floor z = 0 of two triangles sharing the diagonal through the origin (ASCII STL)."""
    corners = [(-half, -half), (half, -half), (half, half), (-half, half)]
    tris = [(0, 1, 2), (0, 2, 3)]
    lines = ["solid floor"]
    for t in tris:
        lines += ["  facet normal 0 0 1", "    outer loop"]
        lines += [f"      vertex {corners[k][0]:.6g} {corners[k][1]:.6g} 0" for k in t]
        lines += ["    endloop", "  endfacet"]
    return "\n".join(lines + ["endsolid floor"]) + "\n"


def rest_on_mesh(kn=1.0e4, g=9.81):
    """A sphere dropped onto the mesh's joint settles at the overlap m g / k_n, one contact."""
    m = {"kn": kn, "ks": kn / 4, "eta_n": 2 * 0.7 * math.sqrt(kn * M), "eta_s": 2 * 0.7 * math.sqrt(kn / 4 * M / 3.5),
         "mu": 0.3}
    return {"name": "rest_on_mesh", "dimensions": 3, "gravity": [0.0, 0.0, -g],
            "time": {"dt": 2e-6, "duration": 0.02}, "output": {"every": 0.0005},
            "materials": {"soil": {"density": 2650.0, **m}, "wall": dict(m)},
            "particles": [{"x": 0.0, "y": 0.0, "z": R, "r": R, "material": "soil"}],
            "walls": [{"kind": "mesh", "file": "floor.stl", "material": "wall"}]}, M * g / kn


def files():
    out, expected = {}, {}
    head = "# Written by scenes/make_verification3d.py; analytic answer in expected.yaml\n"
    two = yaml.safe_load(TWO_DISKS.read_text())
    cases = {name: (d, exp) for name, (d, exp) in scenes_2d().items()}
    cases["two_disks"] = (two, None)
    for name, (d, exp) in cases.items():
        out[HERE / f"{name}.yaml"] = head + yaml.safe_dump(as_3d(d), sort_keys=False, default_flow_style=None)
        if exp is not None:
            e = {"vx": exp["vx"], "vy": 0.0, "vz": exp["vy"], "wx": 0.0, "wy": 0.0 - exp["omega"], "wz": 0.0}
            if "dx" in exp:
                e["dx"] = exp["dx"]
            expected[name] = {k: float(v) for k, v in e.items()}
    d, overlap = rest_on_mesh()
    out[HERE / "rest_on_mesh.yaml"] = head + yaml.safe_dump(d, sort_keys=False, default_flow_style=None)
    out[HERE / "floor.stl"] = two_triangles_stl()
    expected["rest_on_mesh"] = {"overlap": float(overlap), "n_contacts": 1}
    out[HERE / "expected.yaml"] = ("# Analytic answers of element 0: final velocities (m/s) and spins (rad/s); dx (m)\n"
                                   "# the distance it travels (rolling); overlap (m) at rest and the contacts it has\n"
                                   + yaml.safe_dump(expected, sort_keys=True))
    return out


if __name__ == "__main__":
    import sys

    import writer
    sys.exit(writer.main(__doc__.splitlines()[0], files()))
