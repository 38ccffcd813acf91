"""The compiled kernel: one jitted call advances many steps.  Its rooms:

* ``layout``: the indices of the kernel's small arrays and its status codes;
* ``contact``: the contact sequence every compressed contact runs (pairs and walls);
* ``pairs``: element pairs in contact or linked;
* ``walls``: elements against wall segments, one contact per wall body;
* ``integrate``: the kick and drift (leapfrog) and local damping;
* ``threads``: the pair list cut into blocks of equal work, the threaded step;
* ``loop``: the step loop (rebuild, forces, kick, drift) and its entry points per physics.

The kernels never see a scene: ``simulation.py`` builds the arrays (``state.py``, ``params.py``)
and calls :func:`advance_for`'s step loop.  What is exported here is what the rest of the engine
uses; benchmarks and tests may reach into the rooms.
"""
from .layout import *          # noqa: F401,F403  (the array layout is public)
from .layout import __all__ as _layout
from .loop import ADVANCE, advance_for, rebuild_lists
from .pairs import pair_forces
from .threads import plan_split
from .integrate import kick_drift_range

__all__ = list(_layout) + ["ADVANCE", "advance_for", "rebuild_lists", "pair_forces", "plan_split",
                           "kick_drift_range"]
