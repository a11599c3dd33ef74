"""The engines that run a compiled model in the time domain, behind one registry.

- ``reference`` (:mod:`.reference`): the numpy equations of motion
  (``dynamics.equations.EquationsOfMotion``) with the Python integrator (``flotilla.integrate``),
  one Python call per right-hand side; it alone runs a Python user force.
- ``compiled`` (:mod:`.compiled`): the numba kernels and stepping loop (``dynamics.compiled``,
  ``dynamics.stepping``), no Python call per step; MoorDyn through its C API
  (``lines.moordyn_native``).

Both start from :func:`.common.start_model` (``simulation.start_from``) and
``dynamics.equations.initial_state``, build the same results (:func:`.common.results_dataset`)
and word their failures from one table (:mod:`.status`). :data:`ENGINES` maps each name to its
run function; :func:`choose` resolves ``"auto"``.
"""

from __future__ import annotations

from typing import Callable

from . import compiled, reference
from .common import Progress

ENGINES: dict[str, Callable] = {"reference": reference.run, "compiled": compiled.run}
"""Engine name -> run function ``run(model, progress=None, stream=None) -> xarray.Dataset``."""

ENGINE_NAMES = ("auto",) + tuple(ENGINES)


def choose(model, engine: str = "auto") -> str:
    """The engine that runs ``model``: ``engine``, or for "auto" the compiled one unless the model
    has a Python user force (which needs the reference engine). MoorDyn runs in both."""
    if engine not in ENGINE_NAMES:
        raise ValueError(f"engine must be one of {ENGINE_NAMES}, got {engine!r}")
    needs_python = model.user_force is not None
    if engine == "compiled" and model.user_force is not None:
        raise ValueError("the compiled engine cannot call a Python user force; use engine='reference'")
    if engine == "auto":
        return "reference" if needs_python else "compiled"
    return engine


def run(model, *, engine: str = "auto", progress: Callable[[Progress], None] | None = None, stream=None):
    """Run ``model`` with the chosen engine (:func:`choose`); the results dataset. ``stream``: a
    :class:`~flotilla.results.stream.ResultsStream` the outputs are written to while the run
    goes (None: all in memory)."""
    return ENGINES[choose(model, engine)](model, progress=progress, stream=stream)


__all__ = ["ENGINES", "ENGINE_NAMES", "Progress", "choose", "run"]
