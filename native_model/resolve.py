"""The resolved scene: every element, wall and contact parameter written out as JSON.

Readable with the standard library alone (YADE runs on the system Python).  A 3D scene's carries
``dimensions: 3``, x, y, z and the spin vector of each element, and its walls as planes and meshes.
"""
import math

from .errors import SceneError
from .kernel3d.state import PLANE
from .params import NAMES


def _num(v):
    v = float(v)
    return v if math.isfinite(v) else ("inf" if v > 0 else "-inf")


def _tables(sim):
    """The element-element and element-wall parameter rows of the resolved scene."""
    s, names = sim.scene, sim.scene.material_names
    pairs = []
    for a in range(len(names)):
        for b in range(a, len(names)):
            pairs.append({"materials": [names[a], names[b]],
                          **{k: _num(sim.P[a, b, c]) for c, k in enumerate(NAMES)}})
    wall_pairs = []
    for a in s.particle_materials():
        for w in s.wall_materials():
            ia, iw = names.index(a), names.index(w)
            wall_pairs.append({"materials": [a, w],
                               **{k: _num(sim.PW[ia, iw, c]) for c, k in enumerate(NAMES)}})
    return pairs, wall_pairs


def resolved_scene3(sim):
    """A 3D scene (``dimensions: 3``) resolved: particles with x, y, z, the spin vector, mass and
    inertia; walls as planes (point, normal) and meshes (their triangles written out)."""
    s, p = sim.scene, sim.particles
    if s.stages:                      # the adapters run one stage of a 3D scene: a staged one would lose its stages
        raise SceneError(s.source, "stages", "a staged 3D scene cannot be resolved for YADE or LIGGGHTS yet",
                         "run it on native, or resolve a 3D scene without stages")
    names = s.material_names
    pairs, wall_pairs = _tables(sim)
    walls = []
    for b, name in enumerate(s.wall_names):
        sel = [k for k in range(len(s.face_kind)) if s.face_body[k] == b]
        k0 = sel[0]
        w = {"name": name, "material": names[s.wall_material[k0]], "velocity": [float(v) for v in s.face_vel[k0]]}
        if s.face_kind[k0] == PLANE:
            w.update(kind="plane", point=[float(v) for v in s.face_a[k0]],
                     normal=[float(v) for v in s.face_normal[k0]])
        else:
            w.update(kind="mesh", triangles=[[[float(v) for v in s.face_a[k]], [float(v) for v in s.face_b[k]],
                                              [float(v) for v in s.face_c[k]]] for k in sel])
        walls.append(w)
    return {
        "format": "native_model resolved scene 1", "dimensions": 3,
        "name": s.name, "source": s.source, "units": "SI", "mass": {"model": "sphere", "thickness": None},
        "gravity": [float(g) for g in s.gravity],
        "time": {"dt": sim.dt, "dt_auto": sim.dt_auto, "dt_bound": _num(sim.dt_bound), "duration": s.duration},
        "stages": [], "output": {"every": s.output_every},
        "laws": s.laws, "links": {"relink": s.relink, "form_on_contact": s.form_on_contact},
        "integrator": {"local_damping": s.local_damping},
        "tangential": {"slider_limits": s.slider_limits, "arm": s.arm},
        "materials": {m: {k: _num(v) for k, v in vals.items()} for m, vals in s.materials.items()},
        "contact_pairs": pairs, "wall_pairs": wall_pairs,
        "particles": [{"id": k, "x": float(s.x[k]), "y": float(s.y[k]), "z": float(s.z[k]), "r": float(s.r[k]),
                       "material": names[s.material[k]], "vx": float(s.vel[k, 0]), "vy": float(s.vel[k, 1]),
                       "vz": float(s.vel[k, 2]), "omega": [float(v) for v in s.omega[k]],
                       "fixed": bool(s.fixed[k]), "mass": float(p.mass[k]), "inertia": float(p.inertia[k])}
                      for k in range(s.n_particles)],
        "walls": walls,
    }


def resolved_scene(sim):
    if getattr(sim.scene, "dimensions", 2) == 3:
        return resolved_scene3(sim)
    s, p = sim.scene, sim.particles
    names = s.material_names
    pairs, wall_pairs = _tables(sim)
    return {
        "format": "native_model resolved scene 1",
        "name": s.name, "source": s.source, "units": "SI",
        "mass": {"model": s.mass_model, "thickness": s.thickness},
        "gravity": [float(g) for g in s.gravity],
        "time": {"dt": sim.dt, "dt_auto": sim.dt_auto, "dt_bound": _num(sim.dt_bound),
                 "duration": s.duration},
        "stages": s.stages, "block": s.block, "roots": s.roots, "blade": s.blade,
        "initial_links": [list(p) for p in s.initial_links],
        "initial_link_pairs": [list(p) for p in s.initial_link_pairs],
        "output": {"every": s.output_every},
        "laws": s.laws, "links": {"relink": s.relink, "form_on_contact": s.form_on_contact},
        "integrator": {"local_damping": s.local_damping},
        "tangential": {"slider_limits": s.slider_limits, "arm": s.arm},
        "materials": {m: {k: _num(v) for k, v in vals.items()} for m, vals in s.materials.items()},
        "contact_pairs": pairs, "wall_pairs": wall_pairs,
        "particles": [{"id": k, "x": float(s.x[k]), "y": float(s.y[k]), "r": float(s.r[k]),
                       "material": names[s.material[k]], "vx": float(s.vx[k]), "vy": float(s.vy[k]),
                       "omega": float(s.omega[k]), "fixed": bool(s.fixed[k]),
                       "mass": float(p.mass[k]), "inertia": float(p.inertia[k])}
                      for k in range(s.n_particles)],
        "walls": [{"from": [float(v) for v in s.wall_a[k]], "to": [float(v) for v in s.wall_b[k]],
                   "material": names[s.wall_material[k]], "tag": s.wall_tag[k], "body": s.wall_body[k]}
                  for k in range(len(s.wall_a))],
    }
