"""The reference engine: the numpy equations of motion
(:class:`~flotilla.dynamics.equations.EquationsOfMotion`) advanced by the Python integrator
(:func:`flotilla.integrate.integrate`), outputs recorded at a fixed interval by dense output
(never by forcing steps), the state checked after every step."""

from __future__ import annotations

import time as _time
import warnings
from typing import Callable

import numpy as np
import xarray as xr

from ..conventions import quaternion_to_matrix
from ..dynamics.contacts import ContactEvents
from ..dynamics.equations import EquationsOfMotion
from ..dynamics.registry import N_SOURCES
from ..dynamics.stepping import CAPSIZED, NOT_FINITE
from ..dynamics.tilt import exceeds_tilt, watched_bodies
from ..errors import IntegrationError, RunInterrupted, SimulationError
from ..control.sampled import HeldLoads, new_sampler
from ..integrate import integrate
from ..integrate.runge_kutta import IntegrationResult
from ..model.plausibility import check_held_outputs
from .common import (Progress, WaveRecord, add_control_results, integrator_options, output_grid, results_dataset,
                     start_model, stopped_results, worst_body)
from .status import message


def check_state(model, watched: np.ndarray, layout, t: float, y: np.ndarray) -> None:
    """Raise :class:`SimulationError` if a body's state is not finite or a watched body
    (``dynamics.tilt``) has tilted beyond the limit (the compiled loop's ``stepping._check``)."""
    for body, name in enumerate(model.body_names):
        block = np.concatenate([y[layout.position][3 * body:3 * body + 3],
                                y[layout.velocity][6 * body:6 * body + 6]])
        if not np.all(np.isfinite(block)):
            raise SimulationError("its " + message(NOT_FINITE).removeprefix("the "), time=t, body=name)
    if not watched.any():
        return
    rotation = quaternion_to_matrix(y[layout.quaternion].reshape(-1, 4))
    for body, name in enumerate(model.body_names):
        if watched[body] and exceeds_tilt(np.ascontiguousarray(rotation[body])):
            raise SimulationError(message(CAPSIZED, rotation=rotation[body]), time=t, body=name)


def run(model, *, progress: Callable[[Progress], None] | None = None, stream=None) -> xr.Dataset:
    """Run ``model`` with the reference engine (see :func:`flotilla.simulate.simulate`).

    ``stream``: a :class:`~flotilla.results.stream.ResultsStream`, or None to keep every output
    in memory. With a stream the records (states, force breakdowns, tensions) are kept in a
    window of ``stream.rows`` outputs or more, of which all but the outputs of the last step
    or two are handed to the stream when it is full (so an event at the end of a step is in the
    log before the outputs before it are written), and the integrator
    (``flotilla.integrate.integrate``) keeps no output (``keep_outputs``): what still grows with
    the duration is the output grid (8 bytes an output) and, with sampled controllers, their
    records (``control.sampled``).
    Returns the results dataset (opened from the final file with a stream).
    """
    model = start_model(model)
    settings = model.settings
    options = integrator_options(model)
    equations = EquationsOfMotion(model, max_step=options.max_step if options.fixed_step is None
                                  else options.fixed_step)
    y0 = equations.initial_state()
    equations.start_mooring(y0)
    events = ContactEvents(model, equations.layout, equations.broken, y0) if equations.has_contacts else None
    duration = settings.duration
    output_times = output_grid(settings)
    n_out = len(output_times)
    watched = watched_bodies(model)
    longest_step = options.fixed_step if options.fixed_step is not None else options.max_step
    kept = int(np.ceil(longest_step / settings.output_interval)) + 2    # outputs of the last step or two
    rows = n_out if stream is None else int(min(n_out, max(stream.rows, 2 * kept)))
    check_held_outputs(model, None if stream is None else rows)    # a run holding every output must fit in memory
    incident = WaveRecord(model.waves, settings) if stream is not None else None

    forces = np.zeros((rows, model.n_bodies, 6, N_SOURCES))
    tensions = np.zeros((rows, model.springs.count))
    reactions = np.zeros((rows, model.joints.count, 6))
    line_names = equations.line_names()
    line_tensions = np.zeros((rows, len(line_names), 2))
    # outputs recorded; the output index of the window's first row; the wall time [s] spent
    # writing windows to the stream (left out of integration_wall_time_s: the loop's alone)
    state = {"k": 0, "first": 0, "writing": 0.0}
    wall_start = _time.perf_counter()
    layout = equations.layout

    def on_step(t0, y0_, f0, t1, y1, f1):
        check_state(model, watched, layout, t1, y1)
        equations.accept_step(t0, y0_, f0, t1, y1, f1)
        state["t"] = t1                    # the last accepted time, for an interrupted run
        if progress is not None:
            progress(Progress(t1, duration, _time.perf_counter() - wall_start))
        return None

    states = np.zeros((rows, layout.size))     # the outputs so far, kept for a run that stops
    records = (states, forces, tensions, reactions, line_tensions)

    def on_output(t, y):
        k = state["k"] - state["first"]
        if k == rows:
            flush()
            k = state["k"] - state["first"]
        states[k] = y
        forces[k], tensions[k], reactions[k] = equations.force_breakdown(t, y, reactions=True)
        line_tensions[k] = equations.line_tensions(y)
        state["k"] += 1

    def flush():
        """Hand the window's outputs but the last ``kept`` to the stream; move those to its front."""
        written = rows - kept
        writing = _time.perf_counter()
        with warnings.catch_warnings():          # the final chunk warns once for the run
            warnings.simplefilter("ignore")
            stream.append(record(states[:written], {"integration_wall_time_s": 0.0}))
        state["writing"] += _time.perf_counter() - writing
        for array in records:
            array[:kept] = array[written:]
            array[kept:] = 0.0
        state["first"] += written

    def project(y):
        if not equations.has_joints:
            return EquationsOfMotion.normalise(y, layout)
        return equations.project(y)

    sampler = new_sampler(model, HeldLoads(thrust=equations.thruster_force, body=equations.held_user_load))
    def record(y_out, attributes: dict) -> xr.Dataset:
        """The results of the outputs ``y_out`` (the window's first ones, or all of them)."""
        filled = slice(0, len(y_out))
        if model.joints.count:   # the drift of one step, before it was projected away
            attributes["joint_step_violation_max_m"] = float(equations.step_violation[0])
            attributes["joint_step_violation_max_rad"] = float(equations.step_violation[1])
        results = results_dataset(model, options, y_out, forces[filled], tensions[filled], attributes,
                                  joint_forces=reactions[filled], line_tensions=line_tensions[filled],
                                  line_names=line_names, event_log=events.log if events is not None else (),
                                  first=state["first"], incident=incident)
        return add_control_results(results, sampler)

    def finish(y_out, attributes: dict) -> xr.Dataset:
        if stream is None:
            return record(y_out, attributes)
        return stream.finish(record(states[:state["k"] - state["first"]], attributes))

    def stopped(filled: int, stop: dict) -> xr.Dataset:
        filled = max(filled - state["first"], 1)
        return finish(states[:filled], {"engine": "reference", "integration_wall_time_s":
                                        float(_time.perf_counter() - wall_start - state["writing"]), **stop})

    try:
        if sampler is None:
            result = integrate(equations, (0.0, duration), y0, output_times, options, on_step=on_step,
                               project=project, on_output=on_output, events=events, keep_outputs=stream is None)
        else:
            result = _sampled(equations, sampler, duration, y0, output_times, options, on_step, project, on_output,
                              events, keep_outputs=stream is None)
    except IntegrationError as exc:
        y_bad = getattr(exc, "state", None)
        body = worst_body(model, y_bad) if y_bad is not None else None
        error = SimulationError(str(exc), time=exc.time, body=body)
        raise stopped_results(stopped, state["k"], error, "failed", exc.time, body) from None
    except SimulationError as error:
        raise stopped_results(stopped, state["k"], error, "failed", error.time, error.body) from None
    except KeyboardInterrupt:
        t = float(state.get("t", 0.0))
        raise stopped_results(stopped, state["k"], RunInterrupted(t), "interrupted", t, None) from None
    finally:
        equations.close()

    return finish(result.y, {"engine": "reference", "integrator_steps": int(result.n_steps),
                             "integrator_rejected_steps": int(result.n_rejected),
                             "integrator_rhs_evaluations": int(result.n_rhs),
                             "integration_wall_time_s": float(result.wall_time - state["writing"])})


def _sampled(equations, sampler, duration, y0, output_times, options, on_step, project, on_output, events,
             keep_outputs: bool = True):
    """``integrate`` segment by segment between the sample times of the controllers
    (``control.sampled``): each segment ends exactly at a sample, where the controllers set the
    loads held over the next one. Returns one ``IntegrationResult`` over the whole run (its
    outputs empty without ``keep_outputs``)."""
    t, y = 0.0, np.array(y0, dtype=float)
    outputs, n_steps, n_rejected, n_rhs, wall = [], 0, 0, 0, 0.0
    last = {}

    def keep_last(t0, y0_, f0, t1, y1, f1):
        replaced = on_step(t0, y0_, f0, t1, y1, f1)
        last["y"] = y1 if replaced is None else replaced
        return replaced

    while True:
        if sampler.due(t):
            sampler.sample(t, y)
        stop = min(duration, sampler.next_time)
        if stop <= t + 1e-12 * max(1.0, stop):     # the end reached within rounding
            break
        # the outputs of this segment: in (t, stop], and t = 0 in the first one
        after = output_times >= t if t == 0.0 else output_times > t
        inside = np.minimum(output_times[after & (output_times <= stop + 1e-9 * max(1.0, stop))], stop)
        result = integrate(equations, (t, stop), y, inside, options, on_step=keep_last, project=project,
                           on_output=on_output, events=events, keep_outputs=keep_outputs)
        outputs.append(result.y)
        n_steps, n_rejected, n_rhs = n_steps + result.n_steps, n_rejected + result.n_rejected, n_rhs + result.n_rhs
        wall += result.wall_time
        y = last["y"]
        t = stop
        if t >= duration - 1e-12 * max(1.0, duration):
            break
    return IntegrationResult(t=output_times, y=np.concatenate(outputs), n_steps=n_steps, n_rejected=n_rejected,
                             n_rhs=n_rhs, wall_time=wall)
