"""The explicit Runge-Kutta driver: adaptive (embedded pairs) or fixed steps, dense output.

``integrate(rhs, t_span, y0, output_times, options)`` is a small ``solve_ivp``-like API:

* the step is a pure function, :func:`step`, of the right-hand side, the state, the first
  stage ``f0 = rhs(t, y)``, the step size, the tableau and a preallocated stage matrix;
* step-size control (embedded pairs): error norm = RMS over the components of
  ``err / (atol + rtol max(|y_n|, |y_{n+1}|))``; the step is accepted when the norm is <= 1;
  new step ``h * clip(0.9 norm^(-1/(q+1)), 0.2, 5)`` with ``q`` the lower order (5 for
  ``rkv65``); no growth right after a rejection. A step below ``min_step`` is an error;
* output times never shorten steps: the solution there comes from the dense output of the
  accepted step that contains them (:mod:`flotilla.integrate.dense_output`);
* ``f(t_{n+1}, y_{n+1})`` is evaluated once per accepted step (after ``project`` and
  ``on_step``); it is both the end slope of the dense output and the first stage of the next
  step.

Order of events for an accepted step from ``t`` to ``t_new``: raw ``y_new`` from the step ->
``y_new = project(y_new)`` -> ``f_new = rhs(t_new, y_new)`` -> ``on_step(t, y, f, t_new, y_new,
f_new)`` (if it returns an array, that is the new ``y_new`` and ``f_new`` is re-evaluated) ->
dense output at the output times in ``(t, t_new]``. With an event handler (``events``,
:mod:`flotilla.integrate.events`), an event found in the step moves ``t_new`` back to the event
(the state there from the continuous extension, projected, and ``f`` there) before ``on_step``;
the handler's ``fire`` runs after the dense output.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from flotilla.errors import IntegrationError
from flotilla.integrate.dense_output import evaluate_dense
from flotilla.integrate.events import locate as locate_event
from flotilla.integrate.tableaus import METHODS, Tableau

__all__ = ["IntegrationOptions", "IntegrationResult", "integrate", "step", "initial_step"]

RHS = Callable[[float, np.ndarray], np.ndarray]

#: Step-size controller constants.
SAFETY = 0.9
FACTOR_MIN = 0.2
FACTOR_MAX = 5.0


@dataclass
class IntegrationOptions:
    """Options of :func:`integrate` (times in s).

    Attributes
    ----------
    method:
        Name of a method in :data:`flotilla.integrate.METHODS` (``"rkv65"``, ``"rk4"``).
    rtol, atol:
        Relative and absolute tolerances of the local error per step (``atol`` a scalar or
        one value per state component, all > 0).
    first_step:
        Initial step; ``None``: automatic (Hairer, Norsett & Wanner, Solving ODEs I, II.4).
    max_step:
        Largest step.
    min_step:
        Smallest step the controller may take before giving up with an
        :class:`~flotilla.errors.IntegrationError` (the last step, shortened to end exactly at
        ``t_span[1]``, is exempt).
    fixed_step:
        If set, take fixed steps of this size (the last one shortened to end at ``t_span[1]``)
        without error control; required for methods without error estimate (``rk4``).
    max_steps:
        Largest number of step attempts (accepted + rejected).
    """

    method: str = "rkv65"
    rtol: float = 1e-6
    atol: float | np.ndarray = 1e-8
    first_step: float | None = None
    max_step: float = np.inf
    min_step: float = 1e-10
    fixed_step: float | None = None
    max_steps: int = 10_000_000


@dataclass
class IntegrationResult:
    """Result of :func:`integrate`."""

    t: np.ndarray  #: (n_out,) output times, s
    y: np.ndarray  #: (n_out, n_y) solution at the output times
    n_steps: int  #: accepted steps
    n_rejected: int  #: rejected steps
    n_rhs: int  #: right-hand-side evaluations
    wall_time: float  #: s, of the stepping loop only (without on_output)
    status: int = 0  #: 0: success (failures raise IntegrationError)
    output_wall_time: float = 0.0  #: s, spent in on_output


def step(
    rhs: RHS,
    t: float,
    y: np.ndarray,
    f0: np.ndarray,
    h: float,
    tableau: Tableau,
    k: np.ndarray,
) -> tuple[np.ndarray, np.ndarray | None]:
    """One explicit Runge-Kutta step from ``(t, y)`` with step ``h``.

    ``f0 = rhs(t, y)`` is the first stage (not re-evaluated); ``k`` is a workspace of at least
    ``s`` rows and ``len(y)`` columns that receives the stage derivatives (row ``i`` = stage
    ``i + 1``). Makes ``s - 1`` calls of ``rhs``. Returns the propagated solution ``y_new`` (a
    new array) and the error estimate ``h sum_i (b_i - b_hat_i) k_i`` (``y_new`` minus the
    embedded solution; ``None`` for a method without one).
    """
    s = tableau.n_stages
    c = tableau.c_tuple
    # Rows 0..s-1: A; row s: b; row s+1: b - b_hat (if embedded). Scaled by h once.
    hW = h * tableau.stacked_float
    k[0] = f0
    for i in range(1, s):
        k[i] = rhs(t + c[i] * h, y + np.dot(hW[i, :i], k[:i]))
    ks = k[:s]
    y_new = y + np.dot(hW[s], ks)
    err = np.dot(hW[s + 1], ks) if tableau.is_embedded else None
    return y_new, err


def _rms_norm(v: np.ndarray, scale: np.ndarray) -> float:
    r = v / scale
    return math.sqrt(float(np.dot(r, r)) / r.size)


def initial_step(
    rhs: RHS,
    t0: float,
    y0: np.ndarray,
    f0: np.ndarray,
    order: int,
    rtol: float,
    atol: float | np.ndarray,
    max_step: float = np.inf,
) -> tuple[float, int]:
    """Starting step of Hairer, Norsett & Wanner (Solving ODEs I, sec. II.4).

    ``order`` is the order ``q`` of the error estimate (local error ~ ``h^(q+1)``). Returns the
    step and the number of ``rhs`` evaluations used (1).
    """
    scale = atol + rtol * np.abs(y0)
    d0 = _rms_norm(y0, scale)
    d1 = _rms_norm(f0, scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, max_step)
    f1 = rhs(t0 + h0, y0 + h0 * f0)
    d2 = _rms_norm(np.asarray(f1, dtype=float) - f0, scale) / h0
    if not math.isfinite(d2):
        return h0, 1
    d = max(d1, d2)
    h1 = max(1e-6, h0 * 1e-3) if d <= 1e-15 else (0.01 / d) ** (1.0 / (order + 1))
    return min(100.0 * h0, h1, max_step), 1


# ---------------------------------------------------------------------------------------------
# Input checks.
# ---------------------------------------------------------------------------------------------


def _positive(name: str, value, *, allow_inf: bool = False) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if not (v > 0) or (math.isinf(v) and not allow_inf) or math.isnan(v):
        raise ValueError(f"{name} must be positive{'' if allow_inf else ' and finite'}, got {value!r}")
    return v


def _check_inputs(rhs, t_span, y0, output_times, options):
    if not callable(rhs):
        raise ValueError("rhs must be callable as rhs(t, y) -> dydt")
    if not isinstance(options, IntegrationOptions):
        raise ValueError(f"options must be an IntegrationOptions, got {type(options).__name__}")
    try:
        t0, t_end = (float(v) for v in t_span)
    except (TypeError, ValueError):
        raise ValueError(f"t_span must be a pair (t0, t_end) of numbers, got {t_span!r}") from None
    if not (math.isfinite(t0) and math.isfinite(t_end)):
        raise ValueError(f"t_span must be finite, got {t_span!r}")
    if not t_end > t0:
        raise ValueError(f"t_span must be increasing (t_end > t0), got {t_span!r}")

    y = np.array(y0, dtype=float)  # a copy
    if y.ndim != 1 or y.size == 0:
        raise ValueError(f"y0 must be a non-empty 1-D array, got shape {y.shape}")
    if not np.isfinite(y).all():
        bad = np.flatnonzero(~np.isfinite(y))
        raise ValueError(f"all components of y0 must be finite (not at indices {bad.tolist()})")
    n = y.size

    out_t = np.array(output_times, dtype=float).reshape(-1) if output_times is not None else None
    if out_t is None:
        raise ValueError("output_times must be an array of times (may be empty)")
    if not np.isfinite(out_t).all():
        raise ValueError("output_times must be finite")
    if out_t.size and np.any(np.diff(out_t) < 0):
        raise ValueError("output_times must be ascending")
    if out_t.size and (out_t[0] < t0 or out_t[-1] > t_end):
        raise ValueError(
            f"output_times must lie within t_span [{t0:.12g}, {t_end:.12g}] s, "
            f"got [{out_t[0]:.12g}, {out_t[-1]:.12g}] s"
        )

    method = options.method
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; available: {', '.join(sorted(METHODS))}")
    tableau = METHODS[method]

    fixed = options.fixed_step
    if fixed is not None:
        fixed = _positive("fixed_step", fixed)
    elif not tableau.is_embedded:
        raise ValueError(f"method {method!r} has no error estimate: set options.fixed_step")

    rtol = _positive("rtol", options.rtol)
    atol = np.asarray(options.atol, dtype=float)
    if atol.ndim == 0:
        atol_v = float(atol)
        if not (atol_v > 0 and math.isfinite(atol_v)):
            raise ValueError(f"atol must be positive and finite, got {options.atol!r}")
        atol = atol_v
    else:
        if atol.shape != (n,):
            raise ValueError(f"atol must be a scalar or have shape ({n},) like y0, got shape {atol.shape}")
        if not (np.all(atol > 0) and np.isfinite(atol).all()):
            raise ValueError("all components of atol must be positive and finite")
        atol = atol.copy()
    max_step = _positive("max_step", options.max_step, allow_inf=True)
    min_step = options.min_step
    try:
        min_step = float(min_step)
    except (TypeError, ValueError):
        raise ValueError(f"min_step must be a number, got {options.min_step!r}") from None
    if not (min_step >= 0 and math.isfinite(min_step)):
        raise ValueError(f"min_step must be >= 0 and finite, got {options.min_step!r}")
    if min_step > max_step:
        raise ValueError(f"min_step ({min_step:g} s) must not exceed max_step ({max_step:g} s)")
    first = options.first_step
    if first is not None:
        first = _positive("first_step", first)
        if first < min_step:
            raise ValueError(f"first_step ({first:g} s) must not be below min_step ({min_step:g} s)")
    max_steps = options.max_steps
    if not (isinstance(max_steps, (int, np.integer)) and max_steps > 0):
        raise ValueError(f"max_steps must be a positive integer, got {max_steps!r}")
    return tableau, t0, t_end, y, out_t, rtol, atol, max_step, min_step, first, fixed, int(max_steps)


def _as_state(value, n: int, what: str, t: float) -> np.ndarray:
    arr = np.array(value, dtype=float)  # a copy
    if arr.shape != (n,):
        raise ValueError(f"{what} must return an array of shape ({n},), got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise IntegrationError(f"{what} returned a non-finite state at t = {t:.12g} s", time=t)
    return arr


def _check_rhs_value(f, n: int, t: float) -> np.ndarray:
    if not isinstance(f, np.ndarray) or f.dtype != np.float64:
        f = np.asarray(f, dtype=float)
    if f.shape != (n,):
        raise ValueError(f"rhs must return an array of shape ({n},) like y0, got shape {f.shape}")
    if not np.isfinite(f).all():
        raise IntegrationError(f"the right-hand side is not finite at t = {t:.12g} s", time=t)
    return f


# ---------------------------------------------------------------------------------------------
# Driver.
# ---------------------------------------------------------------------------------------------


def integrate(
    rhs: RHS,
    t_span: tuple[float, float],
    y0: np.ndarray,
    output_times: np.ndarray,
    options: IntegrationOptions | None = None,
    *,
    on_step: Callable[..., np.ndarray | None] | None = None,
    project: Callable[[np.ndarray], np.ndarray] | None = None,
    on_output: Callable[[float, np.ndarray], None] | None = None,
    events=None,
    keep_outputs: bool = True,
) -> IntegrationResult:
    """Integrate ``dy/dt = rhs(t, y)`` over ``t_span`` from ``y0``; the solution at
    ``output_times``.

    Parameters
    ----------
    rhs:
        ``rhs(t, y) -> dydt``, returns a new float array of the shape of ``y0``. Must not keep
        or modify ``y`` (the stage states are temporaries).
    t_span:
        ``(t0, t_end)``, increasing, s.
    y0:
        Initial state (1-D, finite); used as given (``project`` is not applied to it).
    output_times:
        Ascending times within ``t_span``; they do not influence the steps.
    options:
        :class:`IntegrationOptions` (default: ``rkv65``, rtol 1e-6, atol 1e-8).
    on_step:
        ``on_step(t_old, y_old, f_old, t_new, y_new, f_new)`` after every accepted step, before
        the output interpolation of that step; may raise (it stops the integration). If it
        returns an array, it replaces ``y_new`` (then ``f_new`` is evaluated again, one extra
        ``rhs`` call). The arrays passed are never modified afterwards by the integrator, so
        they may be kept (e.g. in a history), but must not be modified in place.
    project:
        ``project(y) -> y`` applied to every accepted ``y_new`` (before ``on_step``), e.g.
        quaternion renormalisation. Dense output between steps is not projected (it ends at
        the projected values with a correction that keeps it C1).
    on_output:
        ``on_output(t_out, y_out)`` for every output time, in order, right after its value is
        interpolated (after ``on_step`` of the step that contains it), so that quantities
        depending on the history up to that time can be recorded. Its run time is excluded
        from ``wall_time`` and reported as ``output_wall_time``.
    events:
        An event handler (:mod:`flotilla.integrate.events`) or None. After every accepted step
        (after ``project``, before ``on_step``) its event functions are checked at the step
        end; at a change of side the step is cut at the earliest root on the continuous
        extension: the state there (projected), ``f`` evaluated there (again after ``fire`` if
        that changed the right-hand side; ``on_step`` gets the value before), and the outputs
        of the step up to the event come from the uncut step's interpolant. The next step
        starts at the event.
    keep_outputs:
        False: the outputs are only handed to ``on_output`` (which must copy what it keeps),
        not kept: ``result.y`` is empty (0, n_y) and memory does not grow with the number of
        outputs.

    Returns
    -------
    IntegrationResult

    Raises
    ------
    ValueError
        Invalid inputs (message says which).
    IntegrationError
        Step below ``min_step``, non-finite right-hand side or state, or too many steps; the
        message gives the time and the step size, ``.time`` the time.
    """
    if options is None:
        options = IntegrationOptions()
    (tableau, t0, t_end, y, out_t, rtol, atol, max_step, min_step, first, fixed,
     max_steps) = _check_inputs(rhs, t_span, y0, output_times, options)
    n = y.size
    s = tableau.n_stages
    beta = tableau.dense_float

    f = _check_rhs_value(rhs(t0, y), n, t0)
    n_rhs = 1

    n_out = out_t.size
    out_y = np.empty((n_out if keep_outputs else 0, n))
    i_out = int(np.searchsorted(out_t, t0, side="right"))
    if keep_outputs:
        out_y[:i_out] = y
    output_wall_time = 0.0
    if on_output is not None:
        for i in range(i_out):
            on_output(float(out_t[i]), out_y[i] if keep_outputs else y.copy())

    adaptive = fixed is None
    if adaptive:
        if first is None:
            h, used = initial_step(rhs, t0, y, f, tableau.embedded_order, rtol, atol, max_step)
            n_rhs += used
            h = max(h, min_step)
        else:
            h = min(first, max_step)
        exponent = tableau.error_exponent
        n_fixed = 0
    else:
        span_steps = (t_end - t0) / fixed
        n_fixed = round(span_steps)
        if abs(span_steps - n_fixed) > 1e-9 * max(1.0, span_steps):
            n_fixed = math.ceil(span_steps)
        n_fixed = max(n_fixed, 1)
        h = fixed
        exponent = 0.0

    k = np.zeros((s + 1, n))
    scale = np.empty(n)
    abs_y = np.abs(y)
    k_end = k[s]
    n_steps = 0
    n_cut = 0   # steps cut at an event (fixed steps: the grid goes on from the event)
    n_rejected = 0
    previous_rejected = False
    t = t0

    start = time.perf_counter()
    while t < t_end:
        if n_steps + n_rejected >= max_steps:
            raise IntegrationError(
                f"maximum number of steps ({max_steps}) reached at t = {t:.12g} s "
                f"(step size {h:.3g} s)",
                time=t,
            )
        if adaptive:
            last = t + h >= t_end
            if last:
                h = t_end - t
            t_new = t_end if last else t + h
        else:
            last = n_steps - n_cut + 1 >= n_fixed
            t_new = t_end if last else t0 + (n_steps - n_cut + 1) * fixed
            h = t_new - t

        y_new, err = step(rhs, t, y, f, h, tableau, k)
        n_rhs += s - 1

        if adaptive:
            abs_y_new = np.abs(y_new)
            np.maximum(abs_y, abs_y_new, out=scale)
            scale *= rtol
            scale += atol
            err_norm = _rms_norm(err, scale)
            if not err_norm <= 1.0:  # also NaN
                if not math.isfinite(err_norm):
                    raise IntegrationError(
                        f"non-finite right-hand side or state in the step from t = {t:.12g} s "
                        f"with step size {h:.3g} s",
                        time=t,
                    )
                n_rejected += 1
                previous_rejected = True
                h_new = h * max(FACTOR_MIN, SAFETY * err_norm ** -exponent)
                if h_new < min_step:
                    raise IntegrationError(
                        f"step size {h_new:.3g} s fell below min_step = {min_step:.3g} s at "
                        f"t = {t:.12g} s (error estimate {err_norm:.3g} times the tolerance): "
                        "the solution may be singular, discontinuous or stiff",
                        time=t,
                    )
                h = h_new
                continue
            if t_new == t:
                raise IntegrationError(
                    f"step size {h:.3g} s is too small for the time t = {t:.12g} s "
                    "(t + h == t in floating point)",
                    time=t,
                )
            factor = FACTOR_MAX if err_norm == 0.0 else min(FACTOR_MAX, SAFETY * err_norm ** -exponent)
            if previous_rejected:
                factor = min(factor, 1.0)
            previous_rejected = False
            h_next = min(h * factor, max_step)
            if h_next < min_step and not last:
                raise IntegrationError(
                    f"step size {h_next:.3g} s fell below min_step = {min_step:.3g} s at "
                    f"t = {t_new:.12g} s (error estimate {err_norm:.3g} times the tolerance): "
                    "the solution may be singular, discontinuous or stiff",
                    time=t_new,
                )
        # ---- the step is accepted
        modified = False
        if project is not None:
            y_new = _as_state(project(y_new), n, "project", t_new)
            modified = True
        f_new = rhs(t_new, y_new)
        n_rhs += 1
        if not (isinstance(f_new, np.ndarray) and f_new.shape == (n,) and f_new.dtype == np.float64):
            f_new = _check_rhs_value(f_new, n, t_new)
        # Fast finiteness test of both; the exact test only when it fails (overflow of the
        # product of huge but finite values must not raise).
        if not math.isfinite(np.dot(f_new, y_new)):
            if not np.isfinite(y_new).all():
                raise IntegrationError(
                    f"non-finite state at t = {t_new:.12g} s (step size {h:.3g} s)", time=t_new
                )
            _check_rhs_value(f_new, n, t_new)
        n_steps += 1
        k_end[:] = f_new
        delta = y_new - (y + np.dot(h * tableau.b_float, k[:s])) if modified else None
        fire = None
        cut = False      # the step ends at an event: the outputs keep the uncut step's delta
        if events is not None:
            located = locate_event(events, t, y, h, k, beta, delta, y_new)
            if located is not None:
                theta, y_event, indices, g_event, rates = located
                fire = (indices, g_event, rates)
                if theta < 1.0:
                    cut = True
                    t_new = t + theta * h
                    y_new = _as_state(project(y_event) if project is not None else y_event, n, "project", t_new)
                    f_new = _check_rhs_value(rhs(t_new, y_new), n, t_new)
                    n_rhs += 1
                    n_cut += 1
                    last = False
                    modified = True
        if on_step is not None:
            replaced = on_step(t, y, f, t_new, y_new, f_new)
            if replaced is not None:
                y_new = _as_state(replaced, n, "on_step", t_new)
                f_new = _check_rhs_value(rhs(t_new, y_new), n, t_new)
                n_rhs += 1
                modified = True

        # ---- dense output at the output times in (t, t_new]
        if i_out < n_out and out_t[i_out] <= t_new:
            j_out = int(np.searchsorted(out_t, t_new, side="right"))
            theta = (out_t[i_out:j_out] - t) / h
            if not cut and modified:
                delta = y_new - (y + np.dot(h * tableau.b_float, k[:s]))
            rows = out_y[i_out:j_out] if keep_outputs else np.empty((j_out - i_out, n))
            evaluate_dense(y, h, k, beta, theta, rows, delta)
            if out_t[j_out - 1] == t_new:
                rows[-1] = y_new
            if on_output is not None:
                started = time.perf_counter()
                for i in range(i_out, j_out):
                    on_output(float(out_t[i]), rows[i - i_out])
                output_wall_time += time.perf_counter() - started
            i_out = j_out

        if fire is not None and events.fire(t_new, y_new, *fire):
            f_new = _check_rhs_value(rhs(t_new, y_new), n, t_new)
            n_rhs += 1
        t, y, f = t_new, y_new, f_new
        if adaptive:
            h = h_next
            abs_y = abs_y_new if not modified else np.abs(y)
    wall_time = time.perf_counter() - start - output_wall_time

    return IntegrationResult(
        t=out_t,
        y=out_y,
        n_steps=n_steps,
        n_rejected=n_rejected,
        n_rhs=n_rhs,
        wall_time=wall_time,
        status=0,
        output_wall_time=output_wall_time,
    )
