"""Native modified-DEM engine for root-matted soil cutting (2D, NumPy + Numba).

Public API:
    load_scene(path) -> Scene          validate a scene file (SceneError on bad input)
    scene_from_dict(d, source)         the same from a dict
    Simulation(scene).run(out_dir)     run it; RunResult with the time series
"""
__version__ = "0.1.0"

from .errors import SceneError, UnstableRun  # noqa: E402
from .scene import Scene, load_scene, scene_from_dict  # noqa: E402
from .simulation import RunResult, Simulation  # noqa: E402

__all__ = ["SceneError", "UnstableRun", "Scene", "load_scene", "scene_from_dict",
           "Simulation", "RunResult", "__version__"]
