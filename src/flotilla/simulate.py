"""Orchestration of a time-domain run: model -> integrator -> results dataset.

:func:`simulate` advances the state of a compiled :class:`~flotilla.model.model.Model` with the
chosen integrator, records the outputs at a fixed interval (dense output, never by forcing
steps), watches for instability, and returns an xarray Dataset (see ``flotilla.results``).
"""

from __future__ import annotations

import logging
import time as _time
from dataclasses import dataclass
from typing import Callable

import numpy as np
import xarray as xr

from .conventions import euler_from_quaternion
from .constraints.joints import joint_motion, violation_norms
from .dynamics.contacts import ContactEvents, contact_outputs, events_table
from .dynamics.equations import FORCE_SOURCES, EquationsOfMotion
from .kinematics import StateLayout
from .errors import IntegrationError, ModelError, SimulationError
from .integrate import IntegrationOptions, integrate
from .model.model import Model
from .radiation.convolution import MAX_STEP_SAMPLES
from .results.dataset import build_dataset
from .waves.ramp import smooth_ramp
from .waves.wave_field import elevation

log = logging.getLogger(__name__)

MAX_TILT = np.radians(60.0)
"""A floating body whose roll or pitch exceeds this has capsized or gone unstable: stop."""


@dataclass
class Progress:
    """Callback data: simulated time [s], duration [s], wall time of the stepping loop [s]."""

    time: float
    duration: float
    wall_time: float


def integrator_options(model: Model) -> IntegrationOptions:
    """Integrator options from the model's settings and the radiation method's step limit."""
    s = model.settings
    limit = np.inf
    if np.any(model.radiation.convolution_kernel):
        limit = MAX_STEP_SAMPLES * model.radiation.time_step
    max_step = min(s.max_step if s.max_step is not None else np.inf, limit, s.output_interval * 4)
    if model.moordyn is not None:
        max_step = min(max_step, model.moordyn.coupling_interval)
        if s.integrator == "rk4" and s.time_step > model.moordyn.coupling_interval * (1 + 1e-9):
            raise ModelError(f"simulation.time_step: {s.time_step} s is longer than moordyn.coupling_interval "
                             f"({model.moordyn.coupling_interval} s)")
    if s.integrator == "rk4":
        if s.time_step > limit * (1 + 1e-9):
            raise ModelError(f"simulation.time_step: {s.time_step} s is longer than the radiation convolution "
                             f"allows ({limit:.3g} s = {MAX_STEP_SAMPLES} kernel steps of "
                             f"{model.radiation.time_step} s); shorten it (rtol, atol and max_step do not apply to rk4)")
        return IntegrationOptions(method="rk4", fixed_step=s.time_step, rtol=s.rtol, atol=s.atol)
    return IntegrationOptions(method="rkv65", rtol=s.rtol, atol=s.atol, max_step=max_step)


def _check_state(model: Model, equations: EquationsOfMotion, t: float, y: np.ndarray) -> None:
    layout = equations.layout
    for body, name in enumerate(model.body_names):
        block = np.concatenate([y[layout.position][3 * body:3 * body + 3],
                                y[layout.velocity][6 * body:6 * body + 6]])
        if not np.all(np.isfinite(block)):
            raise SimulationError("its state is no longer finite (numerical instability)", time=t, body=name)
    if np.any(model.hydrostatics.stiffness):
        euler = euler_from_quaternion(y[layout.quaternion].reshape(-1, 4))
        for body, name in enumerate(model.body_names):
            if body in model.joints.fixed_bodies:
                continue   # a fixed structure (held by its weld to the earth)
            if np.any(model.hydrostatics.stiffness[body]) and np.max(np.abs(euler[body, :2])) > MAX_TILT:
                raise SimulationError(
                    f"roll {np.degrees(euler[body, 0]):.1f} deg, pitch {np.degrees(euler[body, 1]):.1f} deg "
                    f"exceed {np.degrees(MAX_TILT):.0f} deg: the body capsized or the motion went unstable "
                    "(linear hydrostatics no longer apply)", time=t, body=name)


ENGINES = ("auto", "compiled", "reference")


def simulate(model: Model, *, progress: Callable[[Progress], None] | None = None,
             engine: str = "auto") -> xr.Dataset:
    """Run the time-domain simulation of ``model``; return the results dataset.

    ``engine``: "compiled" (numba kernels and stepping loop, no Python call per step),
    "reference" (the numpy implementation, one Python call per right-hand side), or "auto":
    compiled unless the model has a Python user force or MoorDyn, which need the reference path.
    ``progress`` is called with a :class:`Progress` (after every step on the reference path,
    after every chunk of simulated time on the compiled one).
    Raises :class:`SimulationError` (when, which body, why) if the run fails numerically.
    """
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {ENGINES}, got {engine!r}")
    if engine == "compiled" and model.user_force is not None:
        raise ValueError("the compiled engine cannot call a Python user force; use engine='reference'")
    if engine == "compiled" and model.moordyn is not None:
        raise ValueError("the compiled engine cannot call MoorDyn; use engine='reference'")
    if engine == "reference" or (engine == "auto" and (model.user_force is not None or model.moordyn is not None)):
        return simulate_reference(model, progress=progress)
    from .simulate_compiled import simulate_compiled
    return simulate_compiled(model, progress=progress)


def simulate_reference(model: Model, *, progress: Callable[[Progress], None] | None = None) -> xr.Dataset:
    """The reference (numpy) implementation of :func:`simulate`."""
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

    n_bodies, n_sources = model.n_bodies, len(FORCE_SOURCES)
    forces = np.zeros((n_out, n_bodies, 6, n_sources))
    tensions = np.zeros((n_out, model.springs.count))
    reactions = np.zeros((n_out, model.joints.count, 6))
    line_names = equations.line_names()
    line_tensions = np.zeros((n_out, len(line_names), 2))
    state = {"k": 0}
    wall_start = _time.perf_counter()

    def on_step(t0, y0_, f0, t1, y1, f1):
        _check_state(model, equations, t1, y1)
        equations.accept_step(t0, y0_, f0, t1, y1, f1)
        if progress is not None:
            progress(Progress(t1, duration, _time.perf_counter() - wall_start))
        return None

    def on_output(t, y):
        k = state["k"]
        forces[k], tensions[k], reactions[k] = equations.force_breakdown(t, y, reactions=True)
        line_tensions[k] = equations.line_tensions(y)
        state["k"] = k + 1

    layout = equations.layout

    def project(y):
        if not equations.has_joints:
            return EquationsOfMotion.normalise(y, layout)
        return equations.project(y)

    try:
        result = integrate(equations, (0.0, duration), y0, output_times, options,
                           on_step=on_step, project=project, on_output=on_output, events=events)
    except IntegrationError as exc:
        y_bad = getattr(exc, "state", None)
        body = None
        if y_bad is not None:
            body = _worst_body(model, equations, y_bad)
        raise SimulationError(str(exc), time=exc.time, body=body) from None
    finally:
        equations.close()

    attributes = {"engine": "reference", "integrator_steps": int(result.n_steps),
                  "integrator_rejected_steps": int(result.n_rejected),
                  "integrator_rhs_evaluations": int(result.n_rhs),
                  "integration_wall_time_s": float(result.wall_time)}
    if model.joints.count:   # the drift of one step, before it was projected away
        attributes["joint_step_violation_max_m"] = float(equations.step_violation[0])
        attributes["joint_step_violation_max_rad"] = float(equations.step_violation[1])
    return results_dataset(model, options, result.y, forces, tensions, attributes, joint_forces=reactions,
                           line_tensions=line_tensions, line_names=line_names,
                           event_log=events.log if events is not None else ())


def results_dataset(model: Model, options: IntegrationOptions, y_out: np.ndarray, forces: np.ndarray,
                    tensions: np.ndarray, attributes: dict, joint_forces: np.ndarray | None = None,
                    line_tensions: np.ndarray | None = None, line_names: tuple[str, ...] | None = None,
                    event_log=()) -> xr.Dataset:
    """The results dataset of a run from its output states (n_out, n_y) and force records.

    ``joint_forces`` (n_out, n_joints, 6): the joints' reactions (zeros if None); the joints'
    free coordinates and their rates are computed here from the states, and the largest constraint violation
    at the outputs is recorded in the attributes ``joint_violation_max_m`` / ``_rad``.
    ``event_log``: the run's events, rows (time, kind, object, value) (``dynamics.contacts``);
    the hawsers' tensions (after the other lines in ``line_tension``, equal at both ends), the
    fenders' forces and deflections are computed here from the output states.
    """
    settings = model.settings
    layout = StateLayout(model.n_bodies, model.radiation.n_states)
    n_out, n_bodies = y_out.shape[0], model.n_bodies
    output_times = output_grid(settings)
    q = y_out[:, layout.quaternion].reshape(n_out, n_bodies, 4)
    motion = np.concatenate([y_out[:, layout.position].reshape(n_out, n_bodies, 3),
                             euler_from_quaternion(q)], axis=2)
    velocity = y_out[:, layout.velocity].reshape(n_out, n_bodies, 6)
    eta = elevation(model.waves, output_times) * smooth_ramp(output_times, settings.ramp_duration)
    joints = model.joints
    if joint_forces is None:
        joint_forces = np.zeros((n_out, joints.count, 6))
    joint_coordinate = np.zeros((n_out, joints.count))
    joint_rate = np.zeros((n_out, joints.count))
    if joints.count:
        violation = np.zeros(2)
        for k in range(n_out):
            kinematics = layout.kinematics(y_out[k])
            joint_coordinate[k], joint_rate[k] = joint_motion(joints, kinematics)
            np.maximum(violation, violation_norms(joints, kinematics), out=violation)
        attributes = {**attributes, "joint_violation_max_m": float(violation[0]),
                      "joint_violation_max_rad": float(violation[1])}
    wall = attributes["integration_wall_time_s"]
    attributes = {
        "case_name": model.name,
        "case_text": model.case_text,
        "integrator": options.method,
        "rtol": options.rtol,
        "atol": float(np.max(options.atol)),
        **attributes,
        "radiation": model.radiation.method,
        "radiation_states": int(model.radiation.n_states),
        "radiation_convolved_entries": int(np.count_nonzero(np.any(model.radiation.convolution_kernel, axis=0))),
        "radiation_cutoff_time_s": float(model.radiation.cutoff_time),
        "radiation_kernel_time_step_s": float(model.radiation.time_step),
        "real_time_factor": float(settings.duration / wall) if wall > 0 else float("inf"),
    }
    contacts = contact_outputs(model, layout, y_out, output_times, event_log)
    line_names = model.catenaries.names if line_names is None else line_names
    if line_tensions is None:
        line_tensions = np.zeros((n_out, len(line_names), 2))
    line_tensions = np.concatenate([np.reshape(line_tensions, (n_out, len(line_names), 2)),
                                    np.repeat(contacts["hawser_tension"][:, :, None], 2, axis=2)], axis=1)
    return build_dataset(time=output_times, body_names=model.body_names, motion=motion, velocity=velocity,
                         wave_elevation=eta, connection_names=model.springs.names,
                         connection_force=tensions, force=forces, sources=FORCE_SOURCES,
                         attributes=attributes, joint_names=joints.names, joint_types=joints.type_names,
                         joint_motion_units=joints.motion_units, joint_force=joint_forces,
                         joint_motion=joint_coordinate, joint_velocity=joint_rate,
                         line_names=tuple(line_names) + model.hawsers.names, line_tension=line_tensions,
                         fender_names=model.fenders.names, fender_force=contacts["fender_force"],
                         fender_deflection=contacts["fender_deflection"], events=events_table(model, event_log))


def output_grid(settings) -> np.ndarray:
    """Output times [s]: every output_interval from 0 to the duration."""
    n_out = int(np.floor(settings.duration / settings.output_interval + 1e-9)) + 1
    return np.arange(n_out) * settings.output_interval


def _worst_body(model: Model, equations: EquationsOfMotion, y: np.ndarray) -> str | None:
    layout = equations.layout
    v = y[layout.velocity].reshape(model.n_bodies, 6)
    bad = ~np.all(np.isfinite(v), axis=1)
    if bad.any():
        return model.body_names[int(np.argmax(bad))]
    return model.body_names[int(np.argmax(np.abs(v).max(axis=1)))]
