"""How the engine is compiled: numba options, the cached entry points and their staleness.

Every compiled function of the engine goes through :func:`jit` (pieces, inlined into their
callers) or :func:`entry` (the few functions Python calls, cached on disk with
``cache=True``).  Three things are settled here once:

* ``error_model="numpy"``: a division by zero gives inf or NaN as in NumPy (then a status),
  never a ``ZeroDivisionError`` from inside the engine.
* No fast-math flags, not even ``contract`` (fused multiply-add): numba emits the code it
  runs in the compiling process and the object code it caches on disk with different
  code-generation settings, and LLVM fused differently in the two.  With ``contract`` a
  freshly compiled engine and the same engine loaded from the cache gave different last
  bits in 209 of the bench's 10,000 trajectories (F_p,avg and t_M1.5 by up to 1.9e-9
  relative), so a run resumed in a new process would not have been bit-identical to an
  uninterrupted one; without it the two agree bit for bit (``tests/sim/test_first_run.py``
  checks 2,000 trajectories).  It was worth about 5 % of the engine's time.
* Cache freshness.  numba keys a cached function on its own source file only, so a cached
  engine would survive an edit of the load models it has inlined.  The entry points' cache
  stamp is therefore a hash of every source file that holds a compiled piece (recorded by
  :func:`jit`), so any edit of the physics recompiles the engine.
* The threading layer: GNU OpenMP aborts a process that forks after using it (the campaign
  runner's process pool does), so unless ``NUMBA_THREADING_LAYER`` is set, the fork-safe
  layers are used (TBB if installed, else numba's workqueue).  The workqueue layer does not
  take concurrent launches, so :func:`robustqual.sim.kernel.run_batch` holds a lock.
"""
from __future__ import annotations

import hashlib
import inspect
import os

import numba
from numba.core import caching
from numba.extending import overload, register_jitable

__all__ = ["jit", "jitable", "overload_with", "entry", "source_stamp", "SOURCES"]

if "NUMBA_THREADING_LAYER" not in os.environ:
    numba.config.THREADING_LAYER = "forksafe"

_OPTIONS = dict(error_model="numpy")
#: Source files of every compiled piece (their hash is the entry points' cache stamp);
#: this file too, for the options above.
SOURCES: set[str] = {__file__}


def jit(func=None, *, inline=False):
    """Compile ``func`` with the engine's options (a piece of the engine).

    ``inline=True`` inlines it into its callers at numba's level: for the small pieces of
    the right-hand side, whose calls would otherwise cost more than their arithmetic
    (reference counts of the table arrays).
    """
    if func is None:
        return lambda f: jit(f, inline=inline)
    SOURCES.add(inspect.getfile(func))
    return numba.njit(**_OPTIONS, inline="always" if inline else "never")(func)


def jitable(*funcs):
    """Let compiled code call these plain Python functions (the models' physics).

    They stay what they are for Python callers (NumPy on arrays); inside compiled code a
    call to them, also from one of them to another, is compiled from their source with
    the engine's options (numba's ``register_jitable``).
    """
    for func in funcs:
        SOURCES.add(inspect.getfile(func))
        register_jitable(**_OPTIONS)(func)


def overload_with(py_func):
    """Decorator: compiled code calling ``py_func`` runs the decorated function instead.

    For a primitive whose compiled form differs from its NumPy form (both documented).
    """
    def wrap(impl):
        SOURCES.add(inspect.getfile(py_func))
        SOURCES.add(inspect.getfile(impl))
        def typing(*args):
            return impl
        typing.__signature__ = inspect.signature(py_func)   # numba matches signatures
        overload(py_func, jit_options=_OPTIONS)(typing)
        return impl
    return wrap


def source_stamp(paths=None) -> str:
    """SHA-256 over the contents of ``paths`` (default :data:`SOURCES`, sorted by path) and
    numba's version."""
    h = hashlib.sha256(numba.__version__.encode())
    for path in sorted(SOURCES if paths is None else paths):
        with open(path, "rb") as f:
            h.update(os.path.basename(path).encode() + f.read())
    return h.hexdigest()


class _StampedCache(caching.FunctionCache):
    """numba's per-function cache, with :func:`source_stamp` of the sources compiled so far
    (``sources``) as the freshness stamp."""

    def __init__(self, py_func):
        super().__init__(py_func)
        self.sources = tuple(sorted(SOURCES))
        self._cache_file._source_stamp = source_stamp(self.sources)


def entry(**options):
    """Decorator for a compiled entry point, cached on disk (``cache=True`` and fresh).

    Apply it after every piece the entry point calls has been compiled with :func:`jit`
    (its module's imports come first), so that the stamp covers them.
    """
    def wrap(func):
        SOURCES.add(inspect.getfile(func))
        disp = numba.njit(cache=True, **_OPTIONS, **options)(func)
        try:
            disp._cache = _StampedCache(disp.py_func)
        except (AttributeError, TypeError):    # another numba: its own per-file cache stamp
            pass
        return disp
    return wrap
