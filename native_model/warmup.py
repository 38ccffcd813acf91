"""Compile every step-loop variant into the JIT cache, so a user's first run steps at once.

``tools/setup.sh`` runs ``python -m native_model compile``.  Each variant of
``kernel.ADVANCE`` and ``kernel3d.ADVANCE3`` (the physics a scene uses: tension
and rolling resistance on or off; 2D or 3D) is compiled from a two-element scene
that asks for that physics; the neighbour rebuild comes with the first.  The
variants are compiled in separate processes, two at a time (this machine's
cores): the cache's lock serialises only their writes (jit.py).  A 3D step loop
takes about two minutes to compile cold on one core here (a 2D one well under
one), which is why the 3D ones are here too: a first 3D run, and the tests,
would otherwise pay it in the run.
"""
import subprocess
import sys
import time

# (tension, rolling) -> the materials a two-element scene needs for that step loop
_BASE = {"density": 2650.0, "kn": 1200.0, "ks": 300.0, "eta_n": 1.3, "eta_s": 0.65, "mu": 0.75}
VARIANTS = {
    "contact": {},
    "tension": {"kt": 800.0, "cd": 0.125},
    "rolling": {"kr": 1.0e-4, "mu_r": 0.1},
    "tension_rolling": {"kt": 800.0, "cd": 0.125, "kr": 1.0e-4, "mu_r": 0.1},
}


def variant_scene(name):
    """A two-element scene, with a wall, whose physics selects step loop ``name`` (``3d_<name>``:
    two spheres on a plane, the 3D engine's loop)."""
    from .scene import scene_from_dict
    three = name.startswith("3d_")
    soil = dict(_BASE, **VARIANTS[name[3:] if three else name])
    d = {"name": f"compile_{name}", "time": {"dt": 1.0e-6, "duration": 1.0e-5}, "output": {"every": 1.0e-5},
         "materials": {"soil": soil, "wall": {k: v for k, v in _BASE.items() if k != "density"}}}
    if three:
        d.update(dimensions=3, gravity=[0.0, 0.0, -9.81],
                 particles=[{"x": 0.0, "y": 0.0, "z": 0.0011, "r": 1.0e-3, "material": "soil"},
                            {"x": 0.0021, "y": 0.0, "z": 0.0011, "r": 1.0e-3, "material": "soil"}],
                 walls=[{"kind": "plane", "point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0], "material": "wall"}])
    else:
        d.update(mass={"model": "disk", "thickness": 0.042},
                 particles=[{"x": 0.0, "y": 0.0011, "r": 1.0e-3, "material": "soil"},
                            {"x": 0.0021, "y": 0.0011, "r": 1.0e-3, "material": "soil"}],
                 walls=[{"from": [-0.01, 0.0], "to": [0.01, 0.0], "material": "wall"}])
    return scene_from_dict(d, source=f"<compile {name}>")


def all_variants():
    """Every step loop's name: the 3D ones (``3d_<name>``) first, the longest compiles started first."""
    return [f"3d_{n}" for n in VARIANTS] + list(VARIANTS)


def compile_variant(name):
    """Compile (or load) one step loop; returns (seconds, laws)."""
    from .simulation import Simulation
    from .simulation3d import Simulation3D
    scene = variant_scene(name)
    sim = (Simulation3D if name.startswith("3d_") else Simulation)(scene)
    t0 = time.perf_counter()
    sim.compile()
    return time.perf_counter() - t0, sim.scene.laws


def compile_all(progress=True, jobs=2):
    """Every variant, ``jobs`` processes at a time; raises RuntimeError naming a variant that failed."""
    t0 = time.perf_counter()
    names = all_variants()
    count = len(names)
    running = []
    failed = []
    while names or running:
        while names and len(running) < jobs:
            name = names.pop(0)
            cmd = [sys.executable, "-c", f"from native_model.warmup import _child; _child({name!r})"]
            running.append((name, subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                                   text=True)))
        name, proc = running.pop(0)
        out, err = proc.communicate()
        if proc.returncode != 0:
            failed.append(f"{name} (exit {proc.returncode}: {(err.strip().splitlines() or ['?'])[-1]})")
        elif progress:
            print(f"[compile] {out.strip()}", file=sys.stderr, flush=True)
    if failed:
        raise RuntimeError("compiling the step loops failed: " + "; ".join(failed))
    if progress:
        print(f"[compile] all {count} step loops in the cache ({time.perf_counter() - t0:.0f} s)",
              file=sys.stderr, flush=True)


def _child(name):
    seconds, laws = compile_variant(name)
    print(f"{name:18s} {seconds:6.1f} s  ({' + '.join(laws)})")
