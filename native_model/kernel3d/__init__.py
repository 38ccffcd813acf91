"""The 3D kernel: spheres, planes and mesh triangles, the same laws and contact sequence as 2D
(``laws/``, ``kernel/contact.py``), its own rooms where a vector replaces a scalar:

* ``state``: the structure-of-arrays tuples (Spheres, Faces, Pairs3, FacePairs);
* ``geometry``: sphere-face distances (planes, triangles);
* ``neighbors``: cell lists and face candidates (the history merges are 2D's);
* ``pairs``, ``faces``: the contact and link forces;
* ``integrate``: the kick and drift;
* ``loop``: the step loop and its entry points per physics.
"""
from .layout import *          # noqa: F401,F403  (the array layout is public)
from .layout import __all__ as _layout
from .layout import NSETTINGS3, S_GZ
from .loop import ADVANCE3, advance3_for, rebuild_lists3
from .state import PLANE, TRIANGLE

__all__ = list(_layout) + ["NSETTINGS3", "S_GZ", "ADVANCE3", "advance3_for", "rebuild_lists3", "PLANE",
                           "TRIANGLE"]
