"""The 3D kernel's array layout: 2D's (``kernel/layout.py``: acc, meas, ctrl, status codes, the
settings' first 12 slots) with gravity's third component after them.  vsync is (N, 6): the
synchronous velocity and spin."""
from ..kernel.layout import *          # noqa: F401,F403
from ..kernel.layout import __all__ as _shared
from ..kernel.layout import NSETTINGS as _N2

S_GZ = _N2
NSETTINGS3 = _N2 + 1

__all__ = list(_shared) + ["S_GZ", "NSETTINGS3"]
