"""How flotilla compiles its kernels with numba: entry kernels and inner kernels.

The compiled engine hands two records to its kernels, the compiled model and the run state
(``dynamics.compiled``): a thousand and more scalars once numba flattens their arrays. numba gives
every ``@njit`` function a CPython wrapper that unboxes its arguments, and the wrapper's code grows
with the square of their number: for records this size it was most of a cold compile
(``benchmarks/results.md``), although only a few functions are ever called from Python.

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

from typing import Callable

from numba import njit
from numba.core.registry import CPUDispatcher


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
