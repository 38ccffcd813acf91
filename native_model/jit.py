"""The one place for JIT settings.

Every kernel in the engine is compiled with these options:

* ``cache=True``: compiled machine code is kept on disk (``__pycache__``) so a
  warm start costs a fraction of a second instead of a cold compile;
* ``fastmath=False``: no re-association of floating-point operations, so the
  same scene gives the same bits on every run and engines compare
  reproducibly;
* ``nogil=True``: kernels release the GIL.
"""
from numba import njit as _njit

JIT_OPTIONS = dict(cache=True, fastmath=False, nogil=True)


def njit(fn):
    """Compile ``fn`` with the project's JIT options."""
    return _njit(**JIT_OPTIONS)(fn)
