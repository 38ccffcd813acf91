"""The one place for JIT settings.

Every kernel in the engine is compiled with these options:

* ``cache=True``: compiled machine code is kept on disk so a warm start costs
  a fraction of a second instead of a cold compile (several seconds);
* ``fastmath=False``: no re-association of floating-point operations, so the
  same scene gives the same bits on every run and engines compare
  reproducibly;
* ``nogil=True``: kernels release the GIL.

Numba's cache checks only the timestamp of the file that holds a function,
not of the functions it inlines from other files (a kernel would keep a stale
contact law).  The cache therefore lives in a directory named after a hash of
the sources that hold jitted code (``JIT_SOURCES``): an edit of any of them
starts a fresh cache.  A user-set NUMBA_CACHE_DIR is honoured as the parent
directory.
"""
import hashlib
import os
from pathlib import Path

from numba import njit as _njit
from numba.core import config

JIT_OPTIONS = dict(cache=True, fastmath=False, nogil=True)

_PKG = Path(__file__).resolve().parent


JIT_SOURCES = ("jit.py", "params.py", "state.py", "neighbors.py", "kernel.py", "ceiling.py", "laws/*.py")


def _source_hash():
    h = hashlib.sha256()
    files = sorted({f for pattern in JIT_SOURCES for f in _PKG.glob(pattern)})
    for f in files:
        h.update(str(f.relative_to(_PKG)).encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


SOURCE_HASH = _source_hash()
_CACHE_PARENT = Path(os.environ.get("NUMBA_CACHE_DIR") or str(_PKG / "__pycache__"))
CACHE_DIR = str(_CACHE_PARENT / f"jit-{SOURCE_HASH}")


def _prune_stale_caches():
    """Caches of sources that no longer exist are dead weight (each edit made one)."""
    import shutil
    try:
        for d in _CACHE_PARENT.glob("jit-*"):
            if d.name != f"jit-{SOURCE_HASH}" and d.is_dir():
                shutil.rmtree(d, ignore_errors=True)
    except OSError:
        pass


if "NUMBA_CACHE_DIR" not in os.environ:     # a shared cache dir may hold other checkouts' caches
    _prune_stale_caches()


def _compile(fn, **extra):
    old = config.CACHE_DIR
    config.CACHE_DIR = CACHE_DIR
    try:
        return _njit(**JIT_OPTIONS, **extra)(fn)
    finally:
        config.CACHE_DIR = old


def njit(fn):
    """Compile ``fn`` with the project's JIT options (cache keyed by the package sources)."""
    return _compile(fn)


def njit_parallel(fn):
    """The same, with ``prange`` loops run on Numba's threads (``numba.set_num_threads``)."""
    return _compile(fn, parallel=True)


# OpenMP measured 1.6x faster than TBB for these kernels; a user's NUMBA_THREADING_LAYER wins
if "NUMBA_THREADING_LAYER" not in os.environ:
    config.THREADING_LAYER = "omp"
