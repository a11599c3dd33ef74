"""Wave excitation synthesised once on a uniform time grid, then interpolated cheaply.

The reference :func:`~flotilla.forces.excitation.excitation_force` sums every wave component at
every call, ``O(n_c n)`` per evaluation. Here the *un-ramped* force and its time derivative,

    G(t)  = Re( sum_k X_k exp(-i w_k t) ),
    G'(t) = Re( sum_k -i w_k X_k exp(-i w_k t) ),

are computed once on the grid ``t_j = j dt`` (``j = 0..N``, ``N dt >= t_end``) by
:func:`synthesise` and then evaluated at any ``t`` by cubic Hermite interpolation
(:meth:`ExcitationGrid.evaluate`, and :func:`evaluate_grid` for compiled loops). The caller
applies the start-up ramp: ``F(t) = smooth_ramp(t, T) G(t)``.

The compiled engine never holds the whole grid: :class:`GridSynthesis` computes it block by
block (the segments or chunks below, each from the parameters of the whole grid, so the same
numbers bit for bit), and the run state holds a window of a few blocks (:func:`new_state`,
:data:`ExcitationState`), read by :func:`evaluate_window` and moved forward by the engine
between calls of the stepping loop (:class:`GridWindow`): memory independent of the duration.

Method of :func:`synthesise` (frequencies arbitrary, e.g. one random frequency per bin of an
irregular sea). The record is cut into segments of ``M`` points (``M = 16384``; one segment of
``M >= N`` points, a fast FFT length, for shorter records), each with its own expansion centre
``t_c = j_c dt`` (``t = t_c + s``, ``|s| <= M dt / 2``). With ``dw = 2 pi / (M dt)`` (2 pi over
the segment length) write ``w_k = m_k dw + e_k``, integer ``m_k``, ``|e_k| <= dw / 2``:

    exp(-i w_k t) = exp(-i m_k dw t) exp(-i e_k t_c) sum_p (-i e_k s)^p / p!,

so ``G(t_c + s) = sum_p (sigma^p / p!) R_p(t)`` with ``sigma = eps s`` (``eps = max |e_k|``,
``u_k = e_k / eps``) and ``R_p(t_j) = Re( (-i)^p sum_k X_k u_k^p exp(-i e_k t_c)
exp(-2 pi i m_k j / M) )``: each ``R_p`` on a segment is one real inverse FFT of length ``M``
(the bins ``m_k`` are folded modulo ``M`` and onto ``[0, M/2]``, so the samples are exact with no
Nyquist constraint on ``M``). The bins are shared by all segments; only the phases
``exp(-i e_k t_c)`` change. Since ``|e_k s| <= dw / 2 * M dt / 2 = pi / 2`` the series converges
without cancellation (its largest term is ~1.6 times the first); the number of terms ``P`` is the
smallest with ``x^P / P! <= 1e-3 tolerance`` (``x = eps max|s| <= pi / 2``), the bound of the
series' remainder: 15 terms for the default ``tolerance = 1e-6``. ``G'`` is the same sum with
amplitudes ``-i w_k X_k`` (so ``2 n`` real signals). Cost ``O(P n N log M + P n_c n N / M)``;
the small FFTs stay in cache (about 3 times faster per point than one FFT of the whole record).
Few components (``n_c (N + 1) <= 2e7`` or ``n_c <= 32``: regular waves; still water gives
zeros) are summed directly instead, ``O(n_c N n)`` by matrix products, exact to rounding.

Accuracy: grid values are exact to ~1e-9 of the force's standard deviation (truncation and
rounding); the interpolation error of a harmonic of frequency ``w`` is at most
``(w dt)^4 / 384`` of its amplitude, hence the default time step.
"""

from __future__ import annotations

import logging
import math
import time
from collections import namedtuple
from dataclasses import dataclass

import numpy as np
from numba import njit

logger = logging.getLogger(__name__)

MAX_TIME_STEP = 0.1
"""Largest default grid step [s]."""

DIRECT_LIMIT = 2.0e7
"""Direct summation when ``n_c * N`` is at most this (or ``n_c <= DIRECT_MAX_COMPONENTS``)."""

DIRECT_MAX_COMPONENTS = 32
"""Direct summation for at most this many components whatever the record length."""

SEGMENT_FFT_LENGTH = 16384
"""FFT length ``M`` and segment length (points) of the Taylor-FFT synthesis of long records."""

_WORK_ELEMENTS = 1 << 21
"""Target size (complex elements, 32 MiB) of the work arrays: time chunks of the direct sum,
column blocks of the FFT synthesis."""


@dataclass(frozen=True, eq=False)
class ExcitationGrid:
    """Un-ramped excitation and its time derivative on the grid ``t_j = j time_step``.

    Attributes
    ----------
    time_step : grid step ``dt`` [s], > 0.
    values : (N + 1, n) float, ``G(t_j)`` [N, N m] (read-only, C-contiguous).
    derivatives : (N + 1, n) float, ``G'(t_j)`` [N/s, N m/s] (read-only, C-contiguous).
    t_end : end of the time span the grid was made for [s]; ``N dt >= t_end``.
    n_terms : number of Taylor terms used by :func:`synthesise` (0: direct summation or built
        by hand); information only.

    The ramp is *not* applied: the force is ``smooth_ramp(t, T) * evaluate(t)``.
    """

    time_step: float
    values: np.ndarray
    derivatives: np.ndarray
    t_end: float
    n_terms: int = 0

    def __post_init__(self) -> None:
        dt = float(self.time_step)
        if not (np.isfinite(dt) and dt > 0.0):
            raise ValueError(f"time_step must be positive and finite, got {self.time_step!r}")
        arrays = []
        for name in ("values", "derivatives"):
            a = np.asarray(getattr(self, name), dtype=float)
            if a.flags.writeable or not a.flags.c_contiguous:   # copy unless already frozen
                a = np.array(a, order="C")
            if a.ndim != 2 or a.shape[0] < 2:
                raise ValueError(f"ExcitationGrid.{name} must have shape (N + 1, n), N >= 1")
            a.flags.writeable = False
            arrays.append(a)
        if arrays[0].shape != arrays[1].shape:
            raise ValueError(f"values {arrays[0].shape} and derivatives {arrays[1].shape} differ")
        t_end = float(self.t_end)
        if not (np.isfinite(t_end) and 0.0 <= t_end <= (arrays[0].shape[0] - 1) * dt * (1 + 1e-12)):
            raise ValueError(f"t_end = {self.t_end!r} is outside the grid [0, "
                             f"{(arrays[0].shape[0] - 1) * dt!r}]")
        object.__setattr__(self, "time_step", dt)
        object.__setattr__(self, "values", arrays[0])
        object.__setattr__(self, "derivatives", arrays[1])
        object.__setattr__(self, "t_end", t_end)
        object.__setattr__(self, "n_terms", int(self.n_terms))

    @property
    def n_intervals(self) -> int:
        """Number ``N`` of grid intervals."""
        return int(self.values.shape[0] - 1)

    @property
    def n_dofs(self) -> int:
        """Number ``n`` of force components (generalised coordinates)."""
        return int(self.values.shape[1])

    @property
    def grid_end(self) -> float:
        """Last grid time ``N dt`` [s] (>= ``t_end``)."""
        return self.n_intervals * self.time_step

    def times(self) -> np.ndarray:
        """(N + 1,) grid times ``j dt`` [s]."""
        return np.arange(self.n_intervals + 1) * self.time_step

    def evaluate_many(self, times) -> np.ndarray:
        """:meth:`evaluate` at every time of ``times`` (m,) [s]: (m, n), vectorised."""
        dt = self.time_step
        x = np.asarray(times, dtype=float).reshape(-1) / dt
        i = np.clip(np.floor(x).astype(np.int64), 0, self.n_intervals - 1)
        tau = (x - i)[:, None]
        v0, v1 = self.values[i], self.values[i + 1]
        d0, d1 = self.derivatives[i] * dt, self.derivatives[i + 1] * dt
        return (v0 + tau * (d0 + tau * ((3.0 * (v1 - v0) - 2.0 * d0 - d1)
                                        + tau * (2.0 * (v0 - v1) + d0 + d1))))

    def evaluate(self, t: float) -> np.ndarray:
        """(n,) un-ramped force ``G(t)`` by cubic Hermite interpolation (reference version).

        Same rule as :func:`evaluate_grid`: the interval ``i = floor(t / dt)`` is clamped to
        ``[0, N - 1]``, so outside the grid the first or last cubic is extrapolated.
        """
        dt = self.time_step
        x = float(t) / dt
        i = min(max(int(math.floor(x)), 0), self.n_intervals - 1)
        tau = x - i
        v0, v1 = self.values[i], self.values[i + 1]
        d0, d1 = self.derivatives[i] * dt, self.derivatives[i + 1] * dt
        return (v0 + tau * (d0 + tau * ((3.0 * (v1 - v0) - 2.0 * d0 - d1)
                                        + tau * (2.0 * (v0 - v1) + d0 + d1))))


@njit(cache=True)
def evaluate_grid(values, derivatives, time_step, t, out):
    """Un-ramped excitation at scalar time ``t`` [s] into ``out`` (n,), by cubic Hermite
    interpolation of ``values`` / ``derivatives`` (N + 1, n) on the grid ``j time_step``.

    Compiled (numba), no allocation: for use inside compiled integrator loops. The interval
    ``i = floor(t / time_step)`` is clamped to ``[0, N - 1]``: beyond the end of the grid (or
    before 0) the last (first) interval's cubic is *extrapolated*, which is accurate only a small
    fraction of a step outside. It is the caller's job to size the grid (``t_end`` of
    :func:`synthesise`) to cover every time it evaluates, including integrator stages.
    """
    n_int = values.shape[0] - 1
    x = t / time_step
    i = int(math.floor(x))
    if i < 0:
        i = 0
    elif i > n_int - 1:
        i = n_int - 1
    _hermite(values, derivatives, i, x - i, time_step, out)


@njit(cache=True)
def _hermite(values, derivatives, row, tau, time_step, out):
    """The cubic Hermite interpolant between rows ``row`` and ``row + 1`` of ``values`` /
    ``derivatives`` (m, n) at the fraction ``tau`` of the interval ``time_step`` [s], into
    ``out`` (n,): the arithmetic :func:`evaluate_grid` and :func:`evaluate_window` share."""
    for c in range(values.shape[1]):
        v0 = values[row, c]
        v1 = values[row + 1, c]
        d0 = derivatives[row, c] * time_step
        d1 = derivatives[row + 1, c] * time_step
        out[c] = v0 + tau * (d0 + tau * ((3.0 * (v1 - v0) - 2.0 * d0 - d1)
                                         + tau * (2.0 * (v0 - v1) + d0 + d1)))


@njit(cache=True)
def evaluate_window(values, derivatives, first, n_intervals, time_step, t, out):
    """:func:`evaluate_grid` of a grid of ``n_intervals`` intervals of which ``values`` and
    ``derivatives`` (m, n) hold the rows ``first ..`` (a :class:`GridWindow`): the same
    interval (clamped to the whole grid) and the same arithmetic, so the same numbers as
    :func:`evaluate_grid` of the whole grid. Compiled, no allocation. An interval outside the
    window gives NaN (the engine keeps every time it evaluates inside: a NaN stops the run as a
    state that is not finite, never a wrong force)."""
    x = t / time_step
    i = int(math.floor(x))
    if i < 0:
        i = 0
    elif i > n_intervals - 1:
        i = n_intervals - 1
    tau = x - i
    row = i - first
    if row < 0 or row + 1 >= values.shape[0]:
        for c in range(values.shape[1]):
            out[c] = np.nan
        return
    _hermite(values, derivatives, row, tau, time_step, out)


ExcitationArrays = namedtuple("ExcitationArrays", ["time_step", "n_intervals", "ramp_duration", "active"])
"""The wave excitation in the compiled model (:func:`pack`): the grid's step ``time_step`` [s]
and its number of intervals ``n_intervals`` (the grid ``j time_step``, ``j = 0..n_intervals``,
of :func:`synthesise`), the ramp's ``ramp_duration`` [s], ``active`` False in still water. The
grid's values are in the run state (:data:`ExcitationState`), a window of it at a time."""

ExcitationState = namedtuple("ExcitationState", ["force", "values", "derivatives", "first"])
"""The excitation's run state: ``force`` (6B,) [N, N m] work array (the un-ramped force);
``values``, ``derivatives`` (m, 6B) [N, N m; N/s, N m/s] the grid rows ``first[0] ..
first[0] + m - 1`` (``first`` (1,) int), a window of whole blocks of the grid's synthesis
(:class:`GridSynthesis`) that the compiled engine slides along the run (:class:`GridWindow`);
the whole grid when it is shorter than the window, zeros (2, 6B) in still water."""

GRID_MARGIN = 1.0
"""Time [s] the grids cover past the duration (the last step's stages, rounding)."""


def grid_end(settings) -> float:
    """The end [s] of the span the grids of a run with ``settings`` (``model.SimulationSettings``) cover."""
    return float(settings.duration) + GRID_MARGIN


def step_bound(settings) -> float:
    """An upper bound [s] of the integrator steps of a run with ``settings``: rk4's
    ``time_step``, else four output intervals (``engines.common.integrator_options``)."""
    if settings.integrator == "rk4" and settings.time_step is not None:
        return float(settings.time_step)
    return 4.0 * float(settings.output_interval)


def _is_active(model) -> bool:
    return model.omega.size > 0 and bool(np.any(model.amplitudes))


def pack(model, t_end: float) -> ExcitationArrays:
    """The :data:`ExcitationArrays` of ``model`` (``forces.excitation.ExcitationModel``) for a
    grid covering [0, ``t_end``] [s] (:func:`synthesise`); nothing is synthesised here."""
    if not _is_active(model):
        return ExcitationArrays(time_step=1.0, n_intervals=1, ramp_duration=float(model.ramp_duration), active=False)
    synthesis = GridSynthesis(model.omega, model.amplitudes, t_end)
    return ExcitationArrays(time_step=float(synthesis.time_step), n_intervals=int(synthesis.n_intervals),
                            ramp_duration=float(model.ramp_duration), active=True)


def frozen(a) -> np.ndarray:
    """``a`` as a read-only C-contiguous float64 array (no copy if it is one already).

    A grid from :func:`synthesise` is read-only, and numba types a read-only array apart from a
    writable one: every grid in the compiled model is read-only, the zeros of an inactive one
    too, so that one compiled signature serves every case."""
    out = np.ascontiguousarray(a, dtype=np.float64)
    if out.flags.writeable:
        out = out.copy() if out is a else out
        out.flags.writeable = False
    return out


def window_blocks(synthesis: "GridSynthesis", longest_step: float) -> int:
    """Blocks of a :class:`GridWindow` on ``synthesis`` for steps up to ``longest_step`` [s]:
    two, or more so that the window reaches one step and two grid intervals past the end of
    the block it starts with."""
    block_time = synthesis.block_rows * synthesis.time_step
    return 2 + int(math.floor((max(float(longest_step), 0.0) + 2.0 * synthesis.time_step) / block_time))


def new_state(model, t_end: float, longest_step: float = 0.0) -> ExcitationState:
    """A fresh :data:`ExcitationState` for ``model`` (``ExcitationModel``) whose grid covers [0,
    ``t_end``] [s] (the same as :func:`pack`'s), holding the first :func:`window_blocks` blocks
    (for steps up to ``longest_step`` [s]), synthesised here; the whole grid if it is shorter."""
    n = model.amplitudes.shape[1]
    if not _is_active(model):
        return ExcitationState(force=np.zeros(n), values=np.zeros((2, n)), derivatives=np.zeros((2, n)),
                               first=np.zeros(1, dtype=np.int64))
    synthesis = GridSynthesis(model.omega, model.amplitudes, t_end)
    rows = min(synthesis.n_points, window_blocks(synthesis, longest_step) * synthesis.block_rows)
    values, derivatives = np.zeros((rows, n)), np.zeros((rows, n))
    synthesis.fill(0, values, derivatives)
    return ExcitationState(force=np.zeros(n), values=values, derivatives=derivatives, first=np.zeros(1, dtype=np.int64))


class GridWindow:
    """A run's window on its excitation grid, slid along the run by the compiled engine.

    ``model`` (``ExcitationModel``) and ``t_end`` [s] as given to :func:`pack` and
    :func:`new_state`; ``state`` the run's :data:`ExcitationState` (its arrays are the ones the
    kernels read, refilled here in place). :meth:`cover` moves the window forward by whole
    blocks so that it starts with the block of a given time, shifting the blocks it keeps and
    synthesising only the new ones (each block once in a run that goes forward); the numbers are
    those of the whole grid (:class:`GridSynthesis`). The synthesis' own arrays are made at the
    first move (a window holding the whole grid never moves).
    """

    def __init__(self, model, t_end: float, state: ExcitationState):
        self.state = state
        self.active = _is_active(model)
        self.rows = state.values.shape[0]
        self.synthesis = GridSynthesis(model.omega, model.amplitudes, t_end) if self.active else None
        if self.active and self.rows < min(self.synthesis.n_points, 2 * self.synthesis.block_rows):
            raise ValueError(f"the window's {self.rows} rows are fewer than the grid's or two blocks")
        self.synthesis_wall_time = 0.0
        """Wall time [s] spent synthesising blocks."""

    def end_time(self) -> float:
        """The latest time [s] the window serves (``evaluate_window`` reads rows ``i`` and
        ``i + 1``); infinite when it holds the end of the grid (or in still water)."""
        if not self.active:
            return math.inf
        first = int(self.state.first[0])
        if first + self.rows >= self.synthesis.n_points:
            return math.inf
        return (first + self.rows - 2) * self.synthesis.time_step

    def cover(self, t: float) -> float:
        """Move the window to start with the block holding the grid interval of ``t`` [s]
        (never backwards); returns :meth:`end_time`."""
        if not self.active or self.rows >= self.synthesis.n_points:
            return math.inf
        synthesis, state = self.synthesis, self.state
        block_rows = synthesis.block_rows
        row = min(max(int(math.floor(t / synthesis.time_step)), 0), synthesis.n_intervals - 1)
        current, target = int(state.first[0]) // block_rows, row // block_rows
        kept_blocks = self.rows // block_rows
        target = min(target, max(0, synthesis.n_blocks - kept_blocks))   # the last window ends with the grid
        if target > current:
            started = time.perf_counter()
            shift = (target - current) * block_rows
            values, derivatives = state.values, state.derivatives
            keep = kept_blocks * block_rows - shift
            fresh = 0
            if keep > 0:
                values[:keep] = values[shift:shift + keep]
                derivatives[:keep] = derivatives[shift:shift + keep]
                fresh = keep
            synthesis.fill(target + fresh // block_rows, values[fresh:], derivatives[fresh:])
            state.first[0] = target * block_rows
            self.synthesis_wall_time += time.perf_counter() - started
        return self.end_time()


@njit(cache=True)
def smooth_ramp_scalar(t, duration):
    """The start-up ramp of ``waves.ramp.smooth_ramp`` at a scalar t [s] (compiled)."""
    if duration <= 0.0 or t >= duration:
        return 1.0
    if t <= 0.0:
        return 0.0
    return 0.5 * (1.0 - np.cos(np.pi * t / duration))


@njit(cache=True)
def accumulate_excitation(excitation, state, t, position, rotation, velocity, out):
    """The ramped wave excitation at t [s] added to out (B, 6) [N, N m] (the force kinds'
    signature, ``dynamics.registry``), from the window of the grid in ``state``
    (:func:`evaluate_window`); the kinematics are not used."""
    time_step, n_intervals, ramp_duration, active = excitation.time_step, excitation.n_intervals, \
        excitation.ramp_duration, excitation.active
    force, values, derivatives, first = state.force, state.values, state.derivatives, state.first
    if not active:
        return
    evaluate_window(values, derivatives, first[0], n_intervals, time_step, t, force)
    ramp = smooth_ramp_scalar(t, ramp_duration)
    for b in range(out.shape[0]):
        for i in range(6):
            out[b, i] += ramp * force[6 * b + i]


def default_time_step(omega_max: float, tolerance: float = 1e-6) -> float:
    """Grid step [s] with cubic Hermite error ``(omega_max dt)^4 / 384 <= tolerance``, <= 0.1 s.

    ``omega_max`` [rad/s] is the highest (absolute) frequency; 0 gives :data:`MAX_TIME_STEP`.
    """
    if not (np.isfinite(tolerance) and tolerance > 0.0):
        raise ValueError(f"tolerance must be positive, got {tolerance!r}")
    w = abs(float(omega_max))
    if w == 0.0:
        return MAX_TIME_STEP
    return min(MAX_TIME_STEP, (384.0 * tolerance) ** 0.25 / w)


def taylor_terms(x: float, tolerance: float) -> int:
    """Smallest ``P >= 1`` with ``x^P / P! <= 1e-3 tolerance``: terms ``p = 0..P-1`` of the
    series of ``exp(-i y)``, ``|y| <= x``, whose remainder is bounded by ``x^P / P!``."""
    target = 1e-3 * tolerance
    term, p = 1.0, 0
    while True:
        p += 1
        term *= x / p
        if term <= target:
            return p
        if p > 200:
            raise ValueError(f"Taylor series does not converge fast enough (x = {x!r})")


def synthesise(omega, amplitudes, t_end: float, time_step: float | None = None, *,
               tolerance: float = 1e-6, samples: bool = False) -> ExcitationGrid:
    """Un-ramped excitation ``G(t_j)`` and ``G'(t_j)`` on a uniform grid covering ``[0, t_end]``.

    Parameters
    ----------
    omega : (n_c,) component frequencies [rad/s], arbitrary real (a negative frequency is the
        same harmonic as its absolute value with the conjugate amplitude).
    amplitudes : (n_c, n) complex amplitudes ``X_k`` [N, N m], as in
        :class:`~flotilla.forces.excitation.ExcitationModel`. ``n_c = 0`` (still water) gives
        zeros.
    t_end : end of the span to cover [s], >= 0.
    time_step : grid step [s]; None: :func:`default_time_step` of the highest frequency, reduced
        so that ``N dt = t_end`` exactly. Given: used as is, ``N = ceil(t_end / dt)``.
    tolerance : relative accuracy target: interpolation error (through the default step) and,
        times 1e-3, the truncation of the Taylor series.
    samples : the caller wants the grid values themselves (a record sampled at ``time_step``),
        not an interpolation between them: no warning about a step coarse for interpolation.

    Returns
    -------
    :class:`ExcitationGrid` with ``N + 1`` points, ``N >= 1``. Memory: two (N + 1, n) float
    arrays (e.g. 3 h at 0.04 s for 192 DOF: 2 x 0.4 GB); :class:`GridSynthesis` computes the
    same numbers a few blocks at a time.
    """
    synthesis = GridSynthesis(omega, amplitudes, t_end, time_step, tolerance=tolerance, samples=samples)
    values = np.zeros((synthesis.n_points, synthesis.n_dofs))
    derivatives = np.zeros((synthesis.n_points, synthesis.n_dofs))
    synthesis.fill(0, values, derivatives)
    values.flags.writeable = False
    derivatives.flags.writeable = False
    return ExcitationGrid(time_step=synthesis.time_step, values=values, derivatives=derivatives, t_end=synthesis.t_end,
                          n_terms=synthesis.n_terms)


class GridSynthesis:
    """The grid of :func:`synthesise` (same arguments), computed block by block.

    The grid's ``N + 1`` rows are cut into blocks of :attr:`block_rows` consecutive rows: the
    time chunks of the direct sum, the segments of the Taylor-FFT method (module doc). Every
    parameter of the method (step, FFT length, bins, expansion centres, number of terms) is fixed
    by the whole grid, and each block is computed on its own from them, so a block holds the
    same numbers, bit for bit, whichever other blocks are computed: :func:`synthesise` is
    :meth:`fill` of every block, :class:`GridWindow` keeps a few blocks of a run's grid.

    Attributes: ``time_step`` [s], ``n_intervals`` ``N``, ``n_points`` ``N + 1``, ``n_dofs`` ``n``,
    ``t_end`` [s], ``block_rows``, ``n_blocks``, ``n_terms`` (0 for the direct sum or zeros).
    Memory: the amplitudes folded onto the FFT bins, (2n, n_c) complex, and work arrays of at
    most 32 MiB, whatever the length of the grid; nothing is computed before the first
    :meth:`fill`.
    """

    def __init__(self, omega, amplitudes, t_end: float, time_step: float | None = None, *,
                 tolerance: float = 1e-6, samples: bool = False):
        w = np.array(omega, dtype=float, ndmin=1)
        x_amp = np.asarray(amplitudes, dtype=complex)            # read only: no copy
        if w.ndim != 1:
            raise ValueError("omega must be one-dimensional")
        if x_amp.ndim != 2 or x_amp.shape[0] != w.size:
            raise ValueError(f"amplitudes must have shape (n_c, n) = ({w.size}, n), "
                             f"got {x_amp.shape}")
        if not (np.all(np.isfinite(w)) and np.all(np.isfinite(x_amp))):
            raise ValueError("omega and amplitudes must be finite")
        t_end = float(t_end)
        if not (np.isfinite(t_end) and t_end >= 0.0):
            raise ValueError(f"t_end must be finite and >= 0, got {t_end!r}")
        if not (np.isfinite(tolerance) and tolerance > 0.0):
            raise ValueError(f"tolerance must be positive, got {tolerance!r}")
        n_c, n = x_amp.shape
        w_max = float(np.max(np.abs(w))) if n_c else 0.0

        if time_step is None:
            dt = default_time_step(w_max, tolerance)
            n_int = max(1, math.ceil(t_end / dt))
            if t_end > 0.0:
                dt = t_end / n_int
        else:
            dt = float(time_step)
            if not (np.isfinite(dt) and dt > 0.0):
                raise ValueError(f"time_step must be positive and finite, got {time_step!r}")
            n_int = max(1, math.ceil(t_end / dt * (1.0 - 1e-12)))
            if not samples and (w_max * dt) ** 4 / 384.0 > tolerance:
                logger.warning("excitation grid step %.4g s is coarse for %.4g rad/s: Hermite "
                               "interpolation error up to %.2g of an amplitude", dt, w_max,
                               (w_max * dt) ** 4 / 384.0)

        # G' is G with amplitudes -i w X; negative frequencies fold onto |w| with conj amplitudes
        # (:meth:`_amplitudes`, made when needed: no copy of the amplitudes is held before)
        self._x, self._signed = x_amp, w
        w = np.abs(w)

        self.time_step, self.n_intervals, self.n_points, self.n_dofs, self.t_end = dt, n_int, n_int + 1, n, t_end
        self._w, self._both, self._tolerance = w, None, tolerance
        self._plan = None
        self.n_terms = 0
        if n_c == 0 or not np.any(x_amp):
            self.method, self.block_rows = "zeros", self.n_points
        elif n_c <= DIRECT_MAX_COMPONENTS or n_c * self.n_points <= DIRECT_LIMIT:
            self.method = "direct"
            self.block_rows = max(1, min(self.n_points, _WORK_ELEMENTS // n_c, _WORK_ELEMENTS // (2 * n)))
        else:
            self.method = "taylor"
            if self.n_points <= SEGMENT_FFT_LENGTH:          # one segment; M >= N keeps |e s| <= pi / 2
                self._fft_len, self.block_rows = next_regular_length(n_int), self.n_points
            else:
                self._fft_len = self.block_rows = SEGMENT_FFT_LENGTH
            self._dw = 2.0 * np.pi / (self._fft_len * dt)
            m = np.rint(w / self._dw)
            self._e = w - m * self._dw
            self._m = m.astype(np.int64) % self._fft_len
            self._eps = float(np.max(np.abs(self._e)))
            seg_len = self.block_rows
            half = max(seg_len // 2, seg_len - 1 - seg_len // 2)                # max |j - j_c|
            self.n_terms = taylor_terms(self._eps * half * dt, tolerance) if self._eps > 0.0 else 1
        self.n_blocks = -(-self.n_points // self.block_rows)

    def fill(self, first_block: int, values: np.ndarray, derivatives: np.ndarray) -> int:
        """Blocks ``first_block``, ``first_block + 1``, ... into the rows of ``values`` and
        ``derivatives`` (m, n) (row 0 is grid row ``first_block * block_rows``), as many whole
        blocks as fit in m rows and in the grid; returns the number of rows written. Rows past
        them are left as they are."""
        j_start = int(first_block) * self.block_rows
        if not 0 <= j_start < self.n_points:
            raise ValueError(f"block {first_block} is outside the grid's {self.n_blocks} blocks")
        capacity = values.shape[0] if self.n_points - j_start <= values.shape[0] else \
            values.shape[0] // self.block_rows * self.block_rows
        end = min(self.n_points, j_start + capacity)
        if end <= j_start:
            raise ValueError(f"{values.shape[0]} rows hold no whole block of {self.block_rows} rows")
        if self.method == "zeros":
            values[:end - j_start] = 0.0
            derivatives[:end - j_start] = 0.0
        for j0 in range(j_start, end, self.block_rows):
            rows = slice(j0 - j_start, min(j0 + self.block_rows, self.n_points) - j_start)
            if self.method == "direct":
                self._direct_block(j0, values, derivatives, rows)
            elif self.method == "taylor":
                self._taylor_block(j0, values, derivatives, rows)
        return end - j_start

    def _amplitudes(self, components=slice(None), columns=slice(None)) -> np.ndarray:
        """The amplitudes ``a`` of ``[G | G']`` (rows ``components`` of the n_c, ``columns`` of the
        2n): ``X`` and ``-i w X``, conjugated for a negative frequency."""
        n = self.n_dofs
        wanted = np.arange(2 * n)[columns]
        x, signed = self._x[components], self._signed[components]
        a = np.empty((x.shape[0], wanted.size), dtype=complex)
        values, rates = wanted < n, wanted >= n
        a[:, values] = x[:, wanted[values]]
        a[:, rates] = (-1j * signed[:, None]) * x[:, wanted[rates] - n]
        negative = signed < 0.0
        if np.any(negative):
            a[negative] = np.conj(a[negative])
        return a

    def _direct_block(self, j0: int, values: np.ndarray, derivatives: np.ndarray, rows: slice) -> None:
        """``[values | derivatives][rows] = Re(sum_k a_k exp(-i w_k j dt))``, ``j = j0 ..``, by
        one product with the table of the block's phases (computed once)."""
        if self._both is None:
            self._both = self._amplitudes()
        w, a, dt = self._w, self._both, self.time_step
        if self._plan is None:
            self._plan = np.exp(-1j * np.multiply.outer(np.arange(self.block_rows) * dt, w))   # (chunk, n_c)
        table = self._plan
        count = rows.stop - rows.start
        shifted = np.exp(-1j * w * (j0 * dt))[:, None] * a
        _store(values, derivatives, rows, 0, (table[:count] @ shifted).real)

    def _taylor_plan(self) -> dict:
        """The amplitudes folded onto the FFT bins and the work arrays of the Taylor-FFT method."""
        fft_len, m, e, eps = self._fft_len, self._m, self._e, self._eps
        # Re(d exp(-2 pi i m j / M)) as irfft with norm "forward" (Y_0 + 2 Re sum Y_m e^{+2 pi i m j
        # / M} [+ Nyquist]): a bin m <= M/2 takes conj(d), a bin m > M/2 takes d at M - m; weight
        # 1/2 for interior bins, 1 for 0 and M/2. With d_p = b (-i u)^p: conj(d_p) = conj(b) (i u)^p.
        upper = m > fft_len // 2
        folded = np.where(upper, fft_len - m, m)
        weight = np.where((folded == 0) | (2 * folded == fft_len), 1.0, 0.5)
        order = np.argsort(folded, kind="stable")
        bins, starts = np.unique(folded[order], return_index=True)
        u = e / eps if eps > 0.0 else np.zeros_like(e)
        # Layout (columns, components): the bin sums run along contiguous rows. The amplitudes
        # conjugated below M/2, weighted, in the bins' order (one copy of a: the largest array)
        q = np.where(upper, -1j * u, 1j * u)[order][None, :]
        n_cols, lower, weights = 2 * self.n_dofs, ~upper[order], weight[order][:, None]
        a_fold = np.empty((n_cols, order.size), dtype=complex)              # (2n, n_c)
        step = max(1, _WORK_ELEMENTS // max(order.size, 1))                 # columns at a time: 32 MiB
        for c0 in range(0, n_cols, step):
            part = self._amplitudes(order, slice(c0, c0 + step))
            part[lower] = np.conj(part[lower])
            part *= weights
            a_fold[c0:c0 + step] = part.T
        e_fold = np.where(upper, e, -e)[order][None, :]     # conj(exp(-i e t_c)) = exp(+i e t_c)
        block = max(1, min(n_cols, _WORK_ELEMENTS // fft_len))
        return {"bins": bins, "starts": starts, "q": q, "a_fold": a_fold, "e_fold": e_fold, "block": block,
                "spectrum": np.zeros((block, fft_len // 2 + 1), dtype=complex)}

    def _taylor_block(self, j0: int, values: np.ndarray, derivatives: np.ndarray, rows: slice) -> None:
        """``[values | derivatives][rows] = Re(sum_k a_k exp(-i w_k j dt))``, ``j = j0 ..``: the
        segment from ``j0`` by the Taylor-FFT method (module doc)."""
        if self._plan is None:
            self._plan = self._taylor_plan()
        plan = self._plan
        bins, starts, q, a_fold, e_fold, block, spectrum = plan["bins"], plan["starts"], plan["q"], \
            plan["a_fold"], plan["e_fold"], plan["block"], plan["spectrum"]
        fft_len, seg_len, eps, dt, n_terms = self._fft_len, self.block_rows, self._eps, self.time_step, self.n_terms
        n_cols = 2 * self.n_dofs
        count = rows.stop - rows.start
        j_c = j0 + seg_len // 2
        local = np.arange(j0, j0 + count)
        sigma = eps * (local - j_c) * dt                                 # (rows,)
        phase = np.exp(-1j * e_fold * (j_c * dt))                        # (1, n_c)
        wrap = local % fft_len
        contiguous = wrap[0] + count <= fft_len
        for c0 in range(0, n_cols, block):
            c1 = min(c0 + block, n_cols)
            nb = c1 - c0
            d = a_fold[c0:c1] * phase                                    # (nb, n_c)
            coef = np.ones(count)
            acc = np.zeros((nb, count))
            for p in range(n_terms):
                if p:
                    d *= q
                    coef *= sigma / p
                spectrum[:nb, bins] = np.add.reduceat(d, starts, axis=1)
                r_p = np.fft.irfft(spectrum[:nb], n=fft_len, axis=1, norm="forward")
                r_p = r_p[:, wrap[0]:wrap[0] + count] if contiguous else r_p[:, wrap]
                if p:
                    r_p *= coef
                acc += r_p
            _store(values, derivatives, rows, c0, acc.T)


def _store(values: np.ndarray, derivatives: np.ndarray, rows: slice, c0: int,
           data: np.ndarray) -> None:
    """Write ``data`` (rows, nb), columns ``c0..c0+nb`` of ``[values | derivatives]``."""
    n = values.shape[1]
    c1 = c0 + data.shape[1]
    if c0 < n:
        values[rows, c0:min(c1, n)] = data[:, :min(c1, n) - c0]
    if c1 > n:
        derivatives[rows, max(c0, n) - n:c1 - n] = data[:, max(c0, n) - c0:]


def next_regular_length(n: int) -> int:
    """The smallest ``2^a 3^b 5^c >= n`` (``n >= 1``): a length the real FFT does fast (as
    ``scipy.fft.next_fast_len(n, real=True)``, without importing scipy.fft for it)."""
    if n <= 6:
        return max(1, n)
    best = 1 << (n - 1).bit_length()            # a power of two >= n
    five = 1
    while five < best:
        three = five
        while three < best:
            length = three << max(0, (-(-n // three) - 1).bit_length())   # three x the power of two >= n / three
            best = min(best, length)
            three *= 3
        five *= 5
    return best
