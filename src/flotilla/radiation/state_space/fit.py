"""The entry point of the state-space fit: bodies without interaction one by one, the disk
cache, and one BLAS thread while fitting."""

from __future__ import annotations

import logging
import time as _time
from contextlib import nullcontext

import numpy as np

from . import matrix_fit
from .cache import cache_path, fit_digest, read_fit, store_fit
from .realisation import RadiationStateSpace, block_diagonal

try:
    from threadpoolctl import threadpool_limits
except ImportError:         # a dependency (pyproject.toml); without it the threads are left alone
    threadpool_limits = None

log = logging.getLogger(__name__)


def single_threaded_blas():
    """A context in which BLAS runs one thread (restored afterwards), by ``threadpoolctl``.

    Every matrix of the fit is small (at most a few hundred rows): one BLAS thread per core
    makes such calls slower, and much slower on a loaded machine, where the waiting threads
    spin. Without ``threadpoolctl`` the threads are left as they are.
    """
    if threadpool_limits is None:
        log.debug("threadpoolctl is not installed: the fit runs with the default BLAS threads")
        return nullcontext()
    return threadpool_limits(limits=1, user_api="blas")


def fit_radiation(time: np.ndarray, kernel: np.ndarray, omega: np.ndarray | None = None,
                  added_mass: np.ndarray | None = None, damping: np.ndarray | None = None,
                  added_mass_infinite: np.ndarray | None = None, *, tolerance: float = 0.01,
                  max_order: int = 20, vector_fit_order: int = 64, significance: float = 1e-3,
                  inactive: float = 1e-6, reciprocity_tolerance: float = 0.05,
                  enforce_passivity: bool = True, passivity_slack: float = 0.0
                  ) -> RadiationStateSpace:
    """Realise the radiation kernels as a stable, passive, block-diagonal state-space system.

    Parameters
    ----------
    time : (n_lag,) uniform grid ``m dt`` [s] (as :class:`flotilla.model.RadiationKernel`).
    kernel : (n_lag, n, n) ``K(m dt)`` [SI]; zero after the last sample (cut-off ``Tc``).
    omega : (n_w,) reference frequencies [rad/s] for the frequency-domain targets (the
        database's); default: 200 frequencies up to the kernel's bandwidth.
    added_mass, damping : (n_w, n, n) database curves at ``omega``; optional, only used to
        report the errors against the database (``database_*_errors``).
    added_mass_infinite : (n, n) ``A_inf``, needed with ``added_mass`` for that report.
    tolerance : relative accuracy target (time domain, B and A), 1 % by default.
    max_order : largest number of states per entry with ERA's poles.
    vector_fit_order : largest number of states per entry with vector fitting's poles (tried
        when ERA's do not meet the target; 0: ERA only).
    significance : entries below ``significance * sqrt(peak_kk peak_jj)`` are dropped.
    inactive : DOFs whose diagonal peak is below ``inactive`` x the largest diagonal peak of the
        same kind (translation / rotation) are dropped entirely.
    reciprocity_tolerance : a pair (k, j), (j, k) is realised by its symmetric part
        ``(K_kj + K_jk) / 2`` when ``max |K_kj - K_jk| / 2`` is within this fraction of the
        entry's peak (``asymmetry``), and left to convolution otherwise.
    enforce_passivity : perturb the residues until the realisation is passive (default).
    passivity_slack : where the data are not passive themselves, the passivity step moves the
        fit away from them; an entry is kept when its errors after that step are within
        ``tolerance * (1 + passivity_slack)`` and left to convolution otherwise. Default 0:
        every realised entry meets ``tolerance``.
    """
    arguments = (time, kernel, omega, added_mass, damping, added_mass_infinite, tolerance,
                 max_order, vector_fit_order, significance, inactive, reciprocity_tolerance,
                 enforce_passivity, passivity_slack)
    bodies = uncoupled_bodies(np.asarray(kernel))
    if bodies is not None:
        return fit_bodies(bodies, arguments)
    path = cache_path(arguments)
    system = read_fit(path)
    if system is None:
        with single_threaded_blas():
            system = matrix_fit.fit_matrix(*arguments)
        store_fit(path, system)
    return system


def uncoupled_bodies(kernel: np.ndarray) -> list[slice] | None:
    """The 6-DOF blocks of the bodies when ``kernel`` (n_lag, n, n) has no entry between two
    bodies (no hydrodynamic interaction) and more than one body; else None."""
    n = kernel.shape[1]
    if n <= 6 or n % 6:
        return None
    body = np.arange(n) // 6
    between = body[:, None] != body[None, :]
    peak = np.abs(kernel).max(axis=0)
    if np.any(peak[between] != 0.0):
        return None
    return [slice(6 * b, 6 * b + 6) for b in range(n // 6)]


_OPTION_NAMES = ("tolerance", "max_order", "vector_fit_order", "significance", "inactive",
                 "reciprocity_tolerance", "enforce_passivity", "passivity_slack")


def fit_bodies(bodies: list[slice], arguments) -> RadiationStateSpace:
    """Fit each body's 6 x 6 block on its own (the fit of a block-diagonal kernel is
    block-diagonal: every entry, its passivity and its fallback belong to one body) and put the
    blocks together. Identical bodies are fitted once (in this call, and across runs through
    the cache): a grid of 32 equal modules costs one 6-DOF fit, not a 192 x 192 one."""
    time, kernel, omega, added_mass, damping, added_mass_infinite, *options = arguments
    started = _time.perf_counter()

    def part(a, s, lead):
        return None if a is None else np.ascontiguousarray(np.asarray(a)[(slice(None),) * lead + (s, s)])

    fitted: dict[str, RadiationStateSpace] = {}
    systems = []
    for s in bodies:
        block = (time, part(kernel, s, 1), omega, part(added_mass, s, 1),
                 part(damping, s, 1), part(added_mass_infinite, s, 0))
        key = fit_digest(block + tuple(options)).hexdigest()
        if key not in fitted:
            fitted[key] = fit_radiation(*block, **dict(zip(_OPTION_NAMES, options)))
        systems.append(fitted[key])
    system = block_diagonal(systems)
    log.info("radiation state space: %d bodies without interaction, fitted as %d distinct 6-DOF blocks",
             len(bodies), len(fitted))
    matrix_fit.report(system, _time.perf_counter() - started)
    return system

