"""Native modified-DEM engine for root-matted soil cutting (2D disks and 3D spheres, NumPy + Numba).

Public API (``__all__``; the soil lab, the studies, the benchmarks and the pipeline use only this):
    load_scene(path) -> Scene          validate a scene file (SceneError on bad input)
    scene_from_dict(d, source)         the same from a dict; read_yaml(path) the file as a dict
    Simulation(scene).run(out_dir)     run it; RunResult with the time series
    Simulation3D(scene).run(out_dir)   the same for a ``dimensions: 3`` scene (spheres, planes, meshes)
    resolved_scene(scene)              every element and parameter as JSON (the YADE/LIGGGHTS adapters)
    signature(scene)                   the hash a saved state is keyed on (what shapes it before the cut)
    consolidation_key(scene)           the same without c_d: states a larger c_d can share (--shared-state)
    form_links(sim, tol), remove_walls(sim, walls)   the stage actions a driver outside the engine uses
    energy_residual(...)               the energy budget's residual of a run's rows
    packing_state(sim)                 overlaps (over the smaller radius) and coordination of the state now
and the modules ``builders`` (block, root and blade geometry), ``params`` (the parameter tables'
columns, ``sim.P[mi, mj, params.KN]``) and ``scene_keys`` (the scene format as a table: keys, units, defaults).  The kernel's rooms (``kernel``, ``kernel3d``, ``jit``,
``state``, ``stability``) are the engine's own; the benchmarks that time them (benchmarks/ceiling.py,
ceiling3d.py, ablation.py, machine.py, probes.py) may reach them, listed in ``INTERNAL_FOR_BENCHMARKS``.
"""
__version__ = "0.1.0"

from . import builders, params, scene_keys  # noqa: E402
from .errors import SceneError, UnstableRun  # noqa: E402
from .resolve import resolved_scene  # noqa: E402
from .result import RunResult  # noqa: E402
from .run import consolidation_key, form_links, remove_walls, signature  # noqa: E402
from .sanity import energy_residual, packing_state  # noqa: E402
from .scene import Scene, load_scene, read_yaml, scene_from_dict  # noqa: E402
from .simulation import Simulation  # noqa: E402
from .simulation3d import Simulation3D  # noqa: E402

__all__ = ["SceneError", "UnstableRun", "Scene", "load_scene", "scene_from_dict", "read_yaml",
           "Simulation", "Simulation3D", "RunResult", "resolved_scene", "signature", "consolidation_key",
           "form_links", "remove_walls",
           "energy_residual", "packing_state", "builders", "params", "scene_keys", "__version__"]

# the engine's own rooms that the benchmarks time directly (nothing else outside the engine uses them)
INTERNAL_FOR_BENCHMARKS = ("kernel", "kernel3d", "jit", "state", "stability", "params")
