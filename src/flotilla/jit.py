"""How flotilla compiles its kernels with numba: entry kernels and inner kernels.

The compiled engine hands two records to its kernels, the compiled model and the run state
(``dynamics.compiled``), by address (:mod:`flotilla.record_reference`): by value they are a
thousand and more scalars once numba flattens their arrays. numba gives every ``@njit`` function
a CPython wrapper that unboxes its arguments, and the wrapper's code grows with the square of
their number: for records this size it was most of a cold compile (``benchmarks/results.md``),
although only a few functions are ever called from Python.

- ``@njit(cache=True)``, numba's own, for an **entry kernel**: one that Python calls
  (``dynamics.stepping.advance``, ``dynamics.compiled.rhs_kernel``, ...), and for small helpers
  (vectors, scalars) that tests call beside their numpy reference.
- :func:`inner_kernel` for a function that only compiled code calls and that takes records: no
  CPython or C wrapper is generated. Called from Python it raises :class:`TypeError` (the native
  function would crash without its wrapper).

Both cache their machine code (``cache=True``, in ``NUMBA_CACHE_DIR``). Arguments that select a
branch are passed as numpy scalars (``np.True_``, ``np.int64(3)``), not Python literals: numba
compiles a callee once per literal argument *value*.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path
from typing import Callable, Iterator

from numba import njit
from numba.core.registry import CPUDispatcher

try:
    import fcntl
except ImportError:        # not POSIX: no lock, each process compiles for itself
    fcntl = None

LOCK_NAME = "flotilla-compile.lock"
"""The lock file, in the folder where numba caches the entry kernels (:func:`compiling`)."""


class InnerKernel(CPUDispatcher):
    """A numba dispatcher compiled without a CPython wrapper: compiled code calls it, Python
    may not."""

    def __call__(self, *args, **kwargs):
        raise TypeError(f"{self.py_func.__module__}.{self.py_func.__qualname__} is an inner compiled kernel "
                        "(flotilla.jit.inner_kernel): only compiled code may call it")


def inner_kernel(function: Callable | None = None, **options) -> Callable:
    """Compile ``function`` as an inner kernel (module docstring); ``options`` go to
    :func:`numba.njit` (``_nrt=False``, ...). Use as ``@inner_kernel`` or ``@inner_kernel(...)``."""
    def compile_inner(f: Callable) -> InnerKernel:
        dispatcher = njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, **options)(f)
        dispatcher.__class__ = InnerKernel
        return dispatcher
    return compile_inner(function) if function is not None else compile_inner


def _lock_path(dispatcher) -> Path:
    """The lock file beside numba's cache of ``dispatcher`` (``NUMBA_CACHE_DIR``, or the
    package's ``__pycache__``, or numba's user-wide fallback), else in the temporary folder."""
    cache = getattr(dispatcher, "_cache", None)
    folder = getattr(cache, "_cache_path", None)
    if folder and os.access(folder, os.W_OK):
        return Path(folder) / LOCK_NAME
    return Path(tempfile.gettempdir()) / f"{LOCK_NAME}.{os.getuid() if hasattr(os, 'getuid') else 0}"


@contextlib.contextmanager
def compiling(*entries) -> Iterator[None]:
    """Hold a lock, shared by every process of the machine that uses the same numba cache,
    around the first calls of the entry kernels ``entries`` in this process: a process that finds
    another one compiling them waits, then loads the machine code that one wrote to the cache,
    instead of compiling it again beside it (parallel studies, test workers, a second command
    started during a first one's compile). Nothing is held once they are compiled or loaded in
    this process, nor where the platform has no ``fcntl``."""
    if fcntl is None or all(entry.signatures for entry in entries):
        yield
        return
    path = _lock_path(entries[0])
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a") as handle:
        fcntl.flock(handle.fileno(), fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle.fileno(), fcntl.LOCK_UN)


def compile_in_progress(*entries) -> bool:
    """True if another process holds the compile lock of ``entries`` (:func:`compiling`): it is
    compiling them now. False where the platform has no ``fcntl``."""
    if fcntl is None or not entries:
        return False
    path = _lock_path(entries[0])
    if not Path(path).exists():
        return False
    with open(path, "a") as handle:
        try:
            fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            return True
        fcntl.flock(handle.fileno(), fcntl.LOCK_UN)
    return False


def kernels_cached(*entries) -> bool:
    """True if numba's cache holds machine code of every entry kernel of ``entries`` for this
    machine, this numba and the present source, so that a first call loads it instead of
    compiling (or if this process has them already). It reads numba's cache index (a private
    part of numba, whose version the package bounds); if that cannot be read it answers True,
    the answer that changes nothing."""
    import hashlib
    try:
        for entry in entries:
            if entry.signatures:
                continue
            overloads = entry._cache._cache_file._load_index()
            magic = entry.targetctx.codegen().magic_tuple()
            code = hashlib.sha256(entry.py_func.__code__.co_code).hexdigest()
            if not any(key[1] == magic and key[2][0] == code for key in overloads):
                return False
    except Exception:         # noqa: BLE001 -- numba's layout changed: assume cached
        return True
    return True


@contextlib.contextmanager
def counting_compiles(callback: Callable[[int], None]) -> Iterator[None]:
    """Within it, ``callback(n)`` after the n-th function numba compiles in this process (numba's
    ``numba:compile`` events: compiles only, not loads from the cache); for a progress report."""
    from numba.core import event

    class _Counter(event.Listener):
        count = 0

        def on_start(self, ev) -> None:
            pass

        def on_end(self, ev) -> None:
            _Counter.count += 1
            callback(_Counter.count)

    with event.install_listener("numba:compile", _Counter()):
        yield


COLD_COMPILE_FUNCTIONS = 277
"""About how many functions a cold compile of the compiled engine compiles (numba's compile
events of ``flotilla compile`` on an empty cache; ``benchmarks/results.md``): the scale of the
progress shown meanwhile. Approximate: the progress stops short of 100 % if more."""


def compile_share(count: int) -> int:
    """The share [%] of a cold compile that ``count`` compiled functions are (of
    :data:`COLD_COMPILE_FUNCTIONS`), at most 99 until the compile ends."""
    return min(99, round(100 * count / COLD_COMPILE_FUNCTIONS))
