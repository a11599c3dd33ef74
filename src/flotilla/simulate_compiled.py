"""Driver of the compiled engine: packs the model, runs the numba stepping loop in chunks of
simulated time (progress between chunks), turns status codes into messages, and builds the same
results dataset as the reference engine."""

from __future__ import annotations

import time as _time
from typing import Callable

import numpy as np
import xarray as xr

from .dynamics.compiled import (NO_CACHE, N_SOURCES, breakdown_kernel, history_capacity, pack_model, project_model,
                                rhs_kernel)
from .dynamics import stepping
from .dynamics.contacts import start_events
from .dynamics.equations import warn_initial_violation
from .kinematics import StateLayout
from .errors import SimulationError
from .integrate import METHODS
from .radiation.convolution import restart_far_field
from .integrate.runge_kutta import initial_step
from .model.model import Model
from .simulate import MAX_TILT, Progress, integrator_options, output_grid, results_dataset

CHUNKS = 200
"""Number of chunks a run is split into for progress reports."""


def simulate_compiled(model: Model, *, progress: Callable[[Progress], None] | None = None) -> xr.Dataset:
    """Run ``model`` with the compiled engine (see :func:`flotilla.simulate.simulate`)."""
    settings = model.settings
    options = integrator_options(model)
    tableau = METHODS[options.method]
    adaptive = options.fixed_step is None
    arrays = pack_model(model)
    layout = StateLayout(model.n_bodies, model.radiation.n_states)
    step_limit = options.max_step if adaptive else options.fixed_step
    history = np.zeros((history_capacity(model, step_limit, arrays), model.n_dofs))
    count = np.zeros(1, dtype=np.int64)
    y = layout.pack(model.initial_position, model.initial_quaternion, model.initial_velocity)
    joint_violation = np.zeros(2)     # [m, rad] largest violation before a projection
    if model.joints.count:            # as EquationsOfMotion.initial_state
        stepping._normalise(y, model.n_bodies)
        project_model(arrays, y, joint_violation)
        warn_initial_violation(joint_violation)
        joint_violation[:] = 0.0
    history[0] = y[layout.velocity]
    count[0] = 1
    restart_far_field(arrays.conv, history, count)
    start_events(arrays.contacts, model, layout.kinematics(y))
    user = np.zeros((model.n_bodies, 6))
    f = np.empty_like(y)
    no_cache = np.zeros((4, model.n_dofs))
    line_warm = model.catenaries.new_warm_start()
    line_error = np.array([-1, 0], dtype=np.int64)
    rhs_kernel(0.0, y, arrays, history, count, user, f, NO_CACHE, no_cache, line_warm, line_error)
    _raise_line_error(model, layout, y, line_error, 0.0)

    output_times = output_grid(settings)
    n_out = len(output_times)
    y_out = np.zeros((n_out, layout.size))
    forces = np.zeros((n_out, model.n_bodies, 6, N_SOURCES))
    tensions = np.zeros((n_out, model.springs.count))
    line_tensions = np.zeros((n_out, model.catenaries.count, 2))
    reactions = np.zeros((n_out, model.joints.count, 6))
    y_out[0] = y
    breakdown_kernel(0.0, y, arrays, history, count, user, forces[0], tensions[0], line_warm, line_error,
                     line_tensions[0], reactions[0])
    counters = np.array([0, 0, 1, 1], dtype=np.int64)

    if adaptive:
        def rhs(t, state):
            out = np.empty_like(state)
            rhs_kernel(t, state, arrays, history, count, user, out, NO_CACHE, no_cache, line_warm, line_error)
            return out
        atol = float(np.max(options.atol))
        h0, used = initial_step(rhs, 0.0, y, f, tableau.embedded_order, options.rtol, atol, options.max_step)
        counters[2] += used
        h0 = max(h0, options.min_step)
        e = np.ascontiguousarray(tableau.e_float)
        exponent = tableau.error_exponent
    else:
        h0 = options.fixed_step
        e = np.zeros(tableau.n_stages)
        exponent = 0.0
    clock = np.array([0.0, h0])
    bad_body = np.array([-1], dtype=np.int64)
    A = np.ascontiguousarray(tableau.A_float)
    b = np.ascontiguousarray(tableau.b_float)
    c = np.ascontiguousarray(tableau.c_float)
    beta = np.ascontiguousarray(tableau.dense_float)
    duration = settings.duration
    chunk = duration / CHUNKS

    def run(stop):
        return stepping.advance(
            arrays, A, b, e, c, beta, exponent, adaptive, options.rtol, float(np.max(options.atol)),
            float(options.max_step) if np.isfinite(options.max_step) else 1e300, options.min_step,
            float(options.fixed_step or 0.0), duration, stop, options.max_steps, y, f, clock, counters,
            history, count, user, output_times, y_out, forces, tensions, bad_body, line_warm, line_error,
            line_tensions, reactions, joint_violation)

    run(0.0)   # compiles (or loads from the cache) outside the timed loop; returns at once
    started = _time.perf_counter()
    status = stepping.RUNNING
    while status == stepping.RUNNING:
        status = run(min(duration, clock[0] + chunk))
        if progress is not None:
            progress(Progress(float(clock[0]), duration, _time.perf_counter() - started))
    wall = _time.perf_counter() - started
    if status == stepping.LINE_FAILED:
        _raise_line_error(model, layout, y, line_error, float(clock[0]))
    if status != stepping.FINISHED:
        raise SimulationError(_failure_message(status, clock, options),
                              time=float(clock[0]),
                              body=model.body_names[bad_body[0]] if bad_body[0] >= 0 else None)
    attributes = {"engine": "compiled", "integrator_steps": int(counters[0]),
                  "integrator_rejected_steps": int(counters[1]),
                  "integrator_rhs_evaluations": int(counters[2]),
                  "integration_wall_time_s": float(wall)}
    if model.joints.count:   # the drift of one step, before it was projected away
        attributes["joint_step_violation_max_m"] = float(joint_violation[0])
        attributes["joint_step_violation_max_rad"] = float(joint_violation[1])
    return results_dataset(model, options, y_out, forces, tensions, attributes, joint_forces=reactions,
                           line_tensions=line_tensions, event_log=_event_log(arrays))


def _event_log(arrays) -> np.ndarray:
    """The events the run recorded (rows time, kind, object, value; ``dynamics.contacts``)."""
    recorded, dropped = arrays.contacts.count
    if dropped:
        import warnings
        warnings.warn(f"{recorded + dropped} events, only the first {recorded} are in the results", stacklevel=3)
    return arrays.contacts.log[:recorded].copy()


def _raise_line_error(model: Model, layout: StateLayout, y: np.ndarray, line_error: np.ndarray, t: float) -> None:
    """Turn a catenary failure recorded by the kernels into a SimulationError (which line, why)."""
    if line_error[0] < 0:
        return
    from .lines.catenary import LineError
    from .lines.catenary_force import raise_line_error
    try:
        raise_line_error(model.catenaries, layout.kinematics(y), int(line_error[0]), int(line_error[1]))
    except LineError as exc:
        body = model.body_names[int(model.catenaries.body[line_error[0]])]
        raise SimulationError(str(exc), time=t, body=body) from None


def _failure_message(status: int, clock: np.ndarray, options) -> str:
    if status == stepping.STEP_TOO_SMALL:
        return (f"the step size fell below min_step = {options.min_step:.3g} s (the solution may be "
                "singular, discontinuous or unstable)")
    if status == stepping.NOT_FINITE:
        return "the state is no longer finite (numerical instability)"
    if status == stepping.CAPSIZED:
        return (f"roll or pitch exceeds {np.degrees(MAX_TILT):.0f} deg: the body capsized or the motion went "
                "unstable (linear hydrostatics no longer apply)")
    if status == stepping.TOO_MANY_STEPS:
        return f"the maximum number of steps ({options.max_steps}) was reached"
    return f"the integrator stopped with status {status}"
