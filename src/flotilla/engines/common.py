"""What both engines share: the start of a run (:func:`start_model`), the integrator's options
from the model's settings, the output grid, and the results dataset built from a run's
records (:func:`results_dataset`)."""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import xarray as xr

from ..constraints.joint_kernels import joint_arrays, joint_motion_kernel, joint_terms, split_norms_kernel
from ..constraints.joint_kernels import new_state as new_joint_state
from ..conventions import euler_from_quaternion
from ..dynamics.contacts import contact_outputs, events_table
from ..dynamics.registry import FORCE_SOURCES
from ..errors import ModelError, PhysicsWarning
from ..forces.cranes import crane_outputs
from ..forces.excitation_grid import GridSynthesis
from ..integrate import IntegrationOptions
from ..kinematics import StateLayout
from ..radiation.convolution import MAX_STEP_SAMPLES
from ..record_reference import RecordReference
from ..results.dataset import build_dataset
from ..statics.start import apply_start
from ..waves.ramp import smooth_ramp


@dataclass
class Progress:
    """Callback data: simulated time [s], duration [s], wall time of the stepping loop [s], and
    the stage: ``"simulating"``, or ``"compiling"`` while the compiled engine loads its kernels
    from numba's cache or, on a first run on the machine, compiles them (minutes, once);
    ``compiled_functions``: while compiling, how many functions numba has compiled so far (of
    about :data:`flotilla.jit.COLD_COMPILE_FUNCTIONS`)."""

    time: float
    duration: float
    wall_time: float
    stage: str = "simulating"
    compiled_functions: int = 0


def start_model(model):
    """The model as its run starts: ``simulation.start_from`` applied (``statics.start``)."""
    return apply_start(model)


def integrator_options(model) -> IntegrationOptions:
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


def results_dataset(model, options: IntegrationOptions, y_out: np.ndarray, forces: np.ndarray,
                    tensions: np.ndarray, attributes: dict, joint_forces: np.ndarray | None = None,
                    line_tensions: np.ndarray | None = None, line_names: tuple[str, ...] | None = None,
                    event_log=(), first: int = 0, incident: np.ndarray | None = None) -> xr.Dataset:
    """The results dataset of a run from its output states (n_out, n_y) and force records.

    ``joint_forces`` (n_out, n_joints, 6): the joints' reactions (zeros if None); the joints'
    free coordinates and their rates are computed here from the states, and the largest constraint violation
    at the outputs is recorded in the attributes ``joint_violation_max_m`` / ``_rad``.
    ``event_log``: the run's events, rows (time, kind, object, value) (``dynamics.contacts``);
    the hawsers' tensions (after the other lines in ``line_tension``, equal at both ends), the
    fenders' forces and deflections are computed here from the output states.
    ``first``: the index of the first output of ``y_out`` on the output grid (0, or the first
    row of a chunk written by ``results.stream``); ``incident``: the run's :class:`WaveRecord`
    (one is made here if None; a streamed run keeps one for its chunks).
    """
    settings = model.settings
    layout = StateLayout(model.n_bodies, model.radiation.n_states)
    n_out, n_bodies = y_out.shape[0], model.n_bodies
    output_times = output_window(settings, first, n_out)
    q = y_out[:, layout.quaternion].reshape(n_out, n_bodies, 4)
    motion = np.concatenate([y_out[:, layout.position].reshape(n_out, n_bodies, 3),
                             euler_from_quaternion(q)], axis=2)
    velocity = y_out[:, layout.velocity].reshape(n_out, n_bodies, 6)
    incident = WaveRecord(model.waves, settings) if incident is None else incident
    eta = incident.rows(first, n_out) * smooth_ramp(output_times, settings.ramp_duration)
    joints = model.joints
    if joint_forces is None:
        joint_forces = np.zeros((n_out, joints.count, 6))
    joint_coordinate, joint_rate, violation = joint_records(joints, layout, y_out)
    if joints.count:
        attributes = {**attributes, "joint_violation_max_m": float(violation[0]),
                      "joint_violation_max_rad": float(violation[1])}
    wall = attributes["integration_wall_time_s"]
    attributes = {
        "status": "completed",          # a run that stopped says why (stopped_results)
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
        **model.second_order_loads.attributes,
        "real_time_factor": float(settings.duration / wall) if wall > 0 else float("inf"),
    }
    contacts = contact_outputs(model, layout, y_out, output_times, event_log)
    line_names = model.catenaries.names if line_names is None else line_names
    if line_tensions is None:
        line_tensions = np.zeros((n_out, len(line_names), 2))
    line_tensions = np.concatenate([np.reshape(line_tensions, (n_out, len(line_names), 2)),
                                    np.repeat(contacts["hawser_tension"][:, :, None], 2, axis=2)], axis=1)
    dataset = build_dataset(time=output_times, body_names=model.body_names, motion=motion, velocity=velocity,
                         wave_elevation=eta, connection_names=model.springs.names,
                         connection_force=tensions, force=forces, sources=FORCE_SOURCES,
                         attributes=attributes, joint_names=joints.names, joint_types=joints.type_names,
                         joint_motion_units=joints.motion_units, joint_force=joint_forces,
                         joint_motion=joint_coordinate, joint_velocity=joint_rate,
                         line_names=tuple(line_names) + model.hawsers.names, line_tension=line_tensions,
                         fender_names=model.fenders.names, fender_force=contacts["fender_force"],
                         fender_deflection=contacts["fender_deflection"], events=events_table(model, event_log),
                         wind_speed=model.wind_loads.speed(output_times))
    return _with_cranes(dataset, model, output_times, y_out, layout, contacts["hawser_tension"])


def joint_records(joints, layout: StateLayout, y_out: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The joints' free coordinates and their rates (n_out, n_joints) [rad or m, rad/s or m/s]
    at the output states ``y_out`` (n_out, n_y), and the largest constraint violation over them
    (2,) [m, rad], by the compiled joint kernels (``constraints.joint_kernels``, equal to the
    numpy ``joint_motion`` and ``violation_norms`` to rounding) called output by output."""
    n_out = y_out.shape[0]
    coordinate, rate, violation = np.zeros((n_out, joints.count)), np.zeros((n_out, joints.count)), np.zeros(2)
    if not joints.count:
        return coordinate, rate, violation
    arrays, work = RecordReference(joint_arrays(joints)), new_joint_state(joints)
    rows = joints.n_rows
    J, Q, phi, norms = np.zeros((rows, 6 * layout.n_bodies)), np.zeros(rows), np.zeros(rows), np.zeros(2)
    value, speed = np.zeros(joints.count), np.zeros(joints.count)
    for k in range(n_out):
        kinematics = layout.kinematics(y_out[k])
        position, rotation, velocity = (np.ascontiguousarray(a) for a in (kinematics.position, kinematics.rotation,
                                                                          kinematics.velocity))
        joint_terms(arrays, work, position, rotation, velocity, J, Q, phi)
        split_norms_kernel(arrays, phi, norms)
        np.maximum(violation, norms, out=violation)
        joint_motion_kernel(arrays, work, position, rotation, velocity, value, speed)
        coordinate[k], rate[k] = value, speed
    return coordinate, rate, violation


def _with_cranes(dataset: xr.Dataset, model, times: np.ndarray, y_out: np.ndarray, layout,
                 hawser_tension: np.ndarray) -> xr.Dataset:
    """The results with the cranes' wire_tension, wire_length and wire_unstretched_length
    (time, crane) (``forces.cranes.crane_outputs``; a crane dimension of size 0 without cranes)."""
    n_out, b = y_out.shape[0], model.n_bodies
    wires = crane_outputs(model.cranes, model.hawsers, times, y_out[:, layout.position].reshape(n_out, b, 3),
                          y_out[:, layout.quaternion].reshape(n_out, b, 4), hawser_tension)
    described = {"wire_tension": ("tension of the crane's hoist wire", "N"),
                 "wire_length": ("length of the crane's hoist wire, boom tip to hook (stretched)", "m"),
                 "wire_unstretched_length": ("unstretched length of the crane's hoist wire (hoist schedule)", "m")}
    return dataset.assign_coords(crane=("crane", np.array(list(model.cranes.names), dtype=str))).assign(
        {name: (("time", "crane"), wires[name], {"long_name": text, "units": unit})
         for name, (text, unit) in described.items()})


def wave_record(waves, settings) -> np.ndarray:
    """The incident elevation [m] at the global origin at every output time (no ramp): the
    components' sum sampled on the output grid by the excitation's synthesis
    (``forces.excitation_grid.GridSynthesis``, ``Re(sum a exp(i p) exp(-i w t))``, exact to about
    1e-9 of the record's size), instead of the direct sum over components x outputs. The
    engines take it a chunk at a time (:class:`WaveRecord`), the same numbers."""
    return WaveRecord(waves, settings).rows(0, output_count(settings))


class WaveRecord:
    """The incident elevation [m] at the global origin at the output times (no ramp), a few
    outputs at a time: :meth:`rows` synthesises only the blocks of the output grid it needs
    (``forces.excitation_grid.GridSynthesis`` on the output grid, the numbers of the whole
    record bit for bit) and keeps the last two, so a run streamed in chunks holds two blocks
    of the record (at most 2 x 2^21 / (n_components + 2) outputs, or 2 x 16,384), never all
    of it."""

    KEPT_BLOCKS = 2

    def __init__(self, waves, settings):
        self.n_outputs = output_count(settings)
        self.synthesis = None
        if waves.n_components:
            amplitude = (waves.amplitude * np.exp(1j * waves.phase))[:, None]
            last = float(output_window(settings, self.n_outputs - 1, 1)[0])
            self.synthesis = GridSynthesis(waves.omega, amplitude, last, settings.output_interval, samples=True)
        self._blocks: dict[int, np.ndarray] = {}

    def rows(self, first: int, count: int) -> np.ndarray:
        """(count,) the elevation [m] at the outputs ``first .. first + count - 1``."""
        out = np.zeros(int(count))
        if self.synthesis is None or count <= 0:
            return out
        size = self.synthesis.block_rows
        for block in range(first // size, (first + count - 1) // size + 1):
            values = self._block(block)
            lo, hi = max(first, block * size), min(first + count, block * size + values.size)
            out[lo - first:hi - first] = values[lo - block * size:hi - block * size]
        return out

    def _block(self, block: int) -> np.ndarray:
        if block not in self._blocks:
            size = self.synthesis.block_rows
            values, derivatives = np.zeros((size, 1)), np.zeros((size, 1))
            written = self.synthesis.fill(block, values, derivatives)
            while len(self._blocks) >= self.KEPT_BLOCKS:
                self._blocks.pop(next(iter(self._blocks)))
            self._blocks[block] = values[:written, 0].copy()
        return self._blocks[block]


def output_count(settings) -> int:
    """Number of outputs: every output_interval from 0 to the duration."""
    return int(np.floor(settings.duration / settings.output_interval + 1e-9)) + 1


def output_window(settings, first: int, count: int) -> np.ndarray:
    """(count,) the output times [s] ``first .. first + count - 1`` (those of :func:`output_grid`)."""
    return np.arange(int(first), int(first) + int(count)) * settings.output_interval


def output_grid(settings) -> np.ndarray:
    """Output times [s]: every output_interval from 0 to the duration."""
    return output_window(settings, 0, output_count(settings))


def worst_body(model, y: np.ndarray) -> str | None:
    """The body to blame for a failure at state y: the first with a non-finite velocity, else the
    fastest."""
    layout = StateLayout(model.n_bodies, model.radiation.n_states)
    v = y[layout.velocity].reshape(model.n_bodies, 6)
    bad = ~np.all(np.isfinite(v), axis=1)
    if bad.any():
        return model.body_names[int(np.argmax(bad))]
    return model.body_names[int(np.argmax(np.abs(v).max(axis=1)))]


def add_control_results(results: xr.Dataset, sampler) -> xr.Dataset:
    """The results with the sampled controllers' records at the output times
    (``control.sampled.Sampler.records``: thrust, thruster_azimuth, dp_estimate, ...), and the
    attribute ``control_samples``; unchanged without a sampler."""
    if sampler is None:
        return results
    from ..control.positioning import DP_COORDINATES, DP_LOADS
    records = sampler.records(results["time"].values)
    out = results.assign(records)
    if "dp_estimate" in records:
        out = out.assign_coords(dp_coordinate=list(DP_COORDINATES), dp_load=list(DP_LOADS))
    out.attrs["control_samples"] = int(sum(sampler.counts))
    fallbacks = sum(getattr(controller, "qp_failures", 0) for controller in sampler.controllers)
    if fallbacks:
        warnings.warn(f"dynamic_positioning: the quadratic allocation failed at {fallbacks} samples; the "
                      "pseudo-inverse allocated there (results attribute dp_allocation_fallbacks)", PhysicsWarning,
                      stacklevel=3)
    out.attrs["dp_allocation_fallbacks"] = int(fallbacks)
    return out
def stop_attributes(status: str, message: str, time: float, body: str | None) -> dict:
    """Attributes of the results of a run that did not complete: ``status`` ("failed" or
    "interrupted"), ``status_message``, ``stop_time_s`` [s] and ``stop_body`` ("" if none)."""
    return {"status": status, "status_message": message, "stop_time_s": float(time), "stop_body": body or ""}


def stopped_results(build, filled: int, error: BaseException, status: str, time: float, body: str | None):
    """Attach to ``error`` (a SimulationError or RunInterrupted) the results of the ``filled``
    outputs recorded before the stop, built by ``build(filled, attributes)``; returns ``error``.
    A failure to build them (a programming error) leaves ``error.results`` None, so the stop's
    own message is never hidden by another."""
    try:
        error.results = build(max(int(filled), 1), stop_attributes(status, str(error), time, body))
    except Exception as exc:            # noqa: BLE001 - the run's own error must reach the user
        error.results = None
        error.add_note(f"(the results up to the stop could not be assembled: {exc!r})")
    return error
