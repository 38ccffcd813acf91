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
contact law), nor of the module constants it freezes in.  The cache therefore
lives in a directory named after a hash of every module of the package that
holds jitted code (it uses ``njit``) and of every package module those import,
found by reading their imports (:func:`jitted_sources`): a new jitted module,
or an edit of any of them, starts a fresh cache.  A user-set NUMBA_CACHE_DIR is honoured as the parent
directory.

Several processes may fill one cache at once (the pipeline, a user's own
parallel runs).  Two things keep every entry correct (issue: a poisoned cache
aborted every later run with ``LLVM ERROR: Symbol not found: allocate_sched``):

* Numba's parallel runtime is started when this module is imported, before any
  kernel loads.  A caller compiled in a process that had loaded its parallel
  callee from the cache is cached without the hook that starts the runtime,
  yet its machine code needs the runtime's symbols; with the runtime always
  started first, such an entry (and every other) loads and runs correctly.
* Each kernel's cache is a :class:`LockedCache`: a save (read the index, add
  the entry, write the index and the data) holds an exclusive lock on
  ``jit-<hash>.lock`` beside the cache, a load a shared one, so two processes
  never interleave their index updates (Numba's own save is a read-modify-write
  of the index: two writers could point one signature at the other's code).
  Compiling itself runs in parallel; only the writes are serialised.  An entry
  that cannot be read (truncated, foreign, an older Numba) is recompiled, with
  one warning line naming the cache directory.
"""
import contextlib
import fcntl
import hashlib
import os
import sys
from pathlib import Path

from numba import njit as _njit
from numba.core import config
from numba.core.caching import FunctionCache

JIT_OPTIONS = dict(cache=True, fastmath=False, nogil=True)

_PKG = Path(__file__).resolve().parent


def _package_imports(path, pkg):
    """The package's modules that module ``path`` imports (relative imports and imports by the
    package's own name), as files."""
    import ast
    tree = ast.parse(path.read_text(), str(path))
    here = path.parent
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = here
                for _ in range(node.level - 1):
                    base = base.parent
            elif node.module and node.module.split(".")[0] == pkg.name:
                base = pkg.parent
            else:
                continue
            parts = (node.module or "").split(".") if node.module else []
            target = base.joinpath(*parts) if parts else base
            names = [a.name for a in node.names]
            candidates = [target.with_suffix(".py"), target / "__init__.py"]
            candidates += [target / f"{n}.py" for n in names] + [target / n / "__init__.py" for n in names]
            found.update(c for c in candidates if c.is_file())
    return found


def jitted_sources(pkg=None):
    """Every module of the package that holds jitted code, and every package module those
    import (transitively): the files a compiled kernel may depend on."""
    pkg = Path(pkg or _PKG)
    todo = [f for f in pkg.rglob("*.py") if "njit" in f.read_text() and "__pycache__" not in f.parts]
    seen = set()
    while todo:
        f = todo.pop()
        if f in seen:
            continue
        seen.add(f)
        todo.extend(_package_imports(f, pkg) - seen)
    return sorted(seen)


def _source_hash(pkg=None):
    pkg = Path(pkg or _PKG)
    h = hashlib.sha256()
    for f in jitted_sources(pkg):
        h.update(str(f.relative_to(pkg)).encode())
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
            if d.name == f"jit-{SOURCE_HASH}" or d.name == f"jit-{SOURCE_HASH}.lock":
                continue
            if d.is_dir():
                shutil.rmtree(d, ignore_errors=True)
            elif d.suffix == ".lock":
                d.unlink(missing_ok=True)
    except OSError:
        pass


if "NUMBA_CACHE_DIR" not in os.environ:     # a shared cache dir may hold other checkouts' caches
    _prune_stale_caches()

LOCK_FILE = str(_CACHE_PARENT / f"jit-{SOURCE_HASH}.lock")


@contextlib.contextmanager
def cache_lock(exclusive=True):
    """An advisory lock on this source hash's cache, shared by every process that uses it
    (released by the kernel if the holder dies).  Where the lock cannot be had (a read-only
    cache parent) the cache is used unlocked, as Numba would."""
    try:
        Path(LOCK_FILE).parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(LOCK_FILE, os.O_RDWR | os.O_CREAT, 0o666)
    except OSError:
        yield
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX if exclusive else fcntl.LOCK_SH)
        yield
    finally:
        os.close(fd)


_warned = set()


class LockedCache(FunctionCache):
    """Numba's function cache with its index updates serialised across processes, and an
    unreadable entry treated as missing (recompiled and written again)."""

    def load_overload(self, sig, target_context):
        try:
            with cache_lock(exclusive=False):
                return super().load_overload(sig, target_context)
        except Exception as exc:        # a corrupt or foreign entry: compile instead
            name = getattr(self, "_name", "kernel")
            if name not in _warned:
                _warned.add(name)
                print(f"warning: JIT cache entry of {name} unreadable ({type(exc).__name__}); "
                      f"recompiling it (the cache is {CACHE_DIR}; deleting it is always safe)",
                      file=sys.stderr)
            return None

    def save_overload(self, sig, data):
        try:
            with cache_lock(exclusive=True):
                try:
                    super().save_overload(sig, data)
                except OSError:
                    raise
                except Exception:           # the function's index itself is unreadable: start it anew
                    Path(self._cache_file._index_path).unlink(missing_ok=True)
                    super().save_overload(sig, data)
        except OSError as exc:          # a full or read-only disk: run uncached
            if "(save)" not in _warned:
                _warned.add("(save)")
                print(f"warning: cannot write the JIT cache in {CACHE_DIR} ({exc.strerror or exc}); "
                      "kernels compiled in this run are not kept", file=sys.stderr)


def start_parallel_runtime():
    """Start Numba's threading layer now (idempotent), before any kernel loads from the cache."""
    from numba.np.ufunc import parallel
    parallel._launch_threads()


def _compile(fn, **extra):
    old = config.CACHE_DIR
    config.CACHE_DIR = CACHE_DIR
    try:
        disp = _njit(**JIT_OPTIONS, **extra)(fn)
        disp._cache = LockedCache(disp.py_func)
        return disp
    finally:
        config.CACHE_DIR = old


def njit(fn):
    """Compile ``fn`` with the project's JIT options (cache keyed by the package sources)."""
    return _compile(fn)


def njit_inline(fn):
    """The same, inlined into its callers by Numba itself (a helper that takes arrays: called,
    it costs its callers several times their own work, measured on the pair loop)."""
    return _compile(fn, inline="always")


def njit_step(fn):
    """The same, marked always-inline for LLVM: a stage of the step (forces, kick, drift) that the
    step loop calls once a step with the state's tuples of arrays (some 50 arrays, each passed as a
    seven-word struct).  Inlined, a 16-element step without contacts took 1.2-1.5 us against 1.8
    (measured); the atomic reference counts Numba puts on every array at a call's entry and exit
    stay even so (a third of that step, perf), and inlining the stages into Numba's own IR instead
    (``njit_inline``) took them to 0.8-0.9 us but doubled the step loops' compile (docs/speed.md)."""
    return _compile(fn, forceinline=True)


def njit_parallel(fn):
    """The same, with ``prange`` loops run on Numba's threads (``numba.set_num_threads``)."""
    return _compile(fn, parallel=True)


# OpenMP measured 1.6x faster than TBB for these kernels; a user's NUMBA_THREADING_LAYER wins
if "NUMBA_THREADING_LAYER" not in os.environ:
    config.THREADING_LAYER = "omp"

start_parallel_runtime()
