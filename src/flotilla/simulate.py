"""The public front of a time-domain run: :func:`simulate` (model -> results dataset).

The engines live in :mod:`flotilla.engines` (the reference numpy engine and the compiled numba
engine, a registry of both, one table of failure messages); this module only chooses one and
runs it. The results dataset is described in ``flotilla.results``.
"""

from __future__ import annotations

from typing import Callable

import xarray as xr

from .engines import ENGINE_NAMES as ENGINES
from .engines import run as _run
from .engines.common import Progress

__all__ = ["ENGINES", "Progress", "simulate"]


def simulate(model, *, progress: Callable[[Progress], None] | None = None, engine: str = "auto") -> xr.Dataset:
    """Run the time-domain simulation of ``model`` (a :class:`~flotilla.model.model.Model`);
    return the results dataset.

    ``engine``: "compiled" (numba kernels and stepping loop, no Python call per step),
    "reference" (the numpy implementation, one Python call per right-hand side), or "auto":
    compiled unless the model has a Python user force or MoorDyn, which need the reference path
    (``flotilla.engines.choose``). ``simulation.start_from`` is applied when the run starts.
    ``progress`` is called with a :class:`Progress` (after every step on the reference path,
    after every chunk of simulated time on the compiled one).
    Raises :class:`~flotilla.errors.SimulationError` (when, which body, why) if the run fails
    numerically.
    """
    return _run(model, engine=engine, progress=progress)
