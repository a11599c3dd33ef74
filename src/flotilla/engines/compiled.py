"""The compiled engine: packs the model (``dynamics.compiled.pack_model``) and its run state
(``dynamics.compiled.new_run_state``), runs the numba stepping loop (``dynamics.stepping``) in
chunks of simulated time (progress between chunks), turns status codes into messages
(:mod:`.status`), and builds the same results dataset as the reference engine."""

from __future__ import annotations

import contextlib
import time as _time
import warnings
from typing import Callable

import numpy as np
import xarray as xr

from ..dynamics import stepping
from ..dynamics.compiled import CONVOLVE_DIRECTLY, breakdown_kernel, new_run_state, pack_model, rhs_kernel
from ..dynamics.equations import initial_state
from ..dynamics.registry import N_SOURCES
from ..errors import RunInterrupted, SimulationError, TruncatedResultsWarning
from ..forces.excitation_grid import GridWindow, grid_end
from ..integrate import METHODS
from ..integrate.runge_kutta import initial_step
from ..control.sampled import HeldLoads, new_sampler
from ..jit import compiling, counting_compiles
from ..kinematics import StateLayout
from ..lines import moordyn_native
from ..radiation.convolution import restart_far_field
from ..record_reference import RecordReference
from ..model.plausibility import check_held_outputs
from .common import (Progress, WaveRecord, add_control_results, integrator_options, output_count, output_window,
                     results_dataset, start_model, stopped_results)
from .status import message

CHUNKS = 200
"""Number of chunks a run is split into for progress reports."""

ENTRY_KERNELS = (stepping.advance, rhs_kernel, breakdown_kernel, restart_far_field)
"""The kernels Python calls (``flotilla.jit``): their first calls compile or load the rest."""


def run(model, *, progress: Callable[[Progress], None] | None = None, stream=None) -> xr.Dataset:
    """Run ``model`` with the compiled engine (see :func:`flotilla.simulate.simulate`).

    ``stream``: a :class:`~flotilla.results.stream.ResultsStream`, or None to keep every output
    in memory. With a stream the loop writes its outputs into a window of ``stream.rows``
    outputs or more (:func:`window_rows`), handed to the stream whenever the window is full:
    each call of ``stepping.advance`` is stopped where the window ends, less one step (a step
    that ends past its stop still writes the outputs it covers), which leaves the results
    unchanged (the loop keeps its step size between calls). With sampled controllers the loop
    already stops at every sample with its steps cut there, so no stop is added: the window
    then holds at least the outputs of one progress chunk (``duration / CHUNKS``).
    With MoorDyn (``lines.moordyn_native``) the loop calls MoorDyn's C API after every accepted
    step; MoorDyn is started, and closed at the end, in Python (``moordyn_coupling.start_coupling``).

    The grids of the loads synthesised in time (``forces.excitation_grid``: the excitation, the
    second-order loads) are held a window of a few blocks at a time in the run state, moved
    forward between calls of ``stepping.advance`` (:func:`grid_windows`); a call that would
    run past a window stops one step before its end instead, without cutting a step
    (:func:`_grid_stop`), which leaves the results unchanged. So memory does not grow with the
    duration when the outputs stream. Returns the results dataset (opened from the final file
    with a stream).
    """
    with contextlib.ExitStack() as cleanup:
        return _run(model, progress, stream, cleanup)


def _run(model, progress, stream, cleanup: contextlib.ExitStack) -> xr.Dataset:
    """:func:`run`, with MoorDyn's release on ``cleanup``."""
    model = start_model(model)
    settings = model.settings
    options = integrator_options(model)
    tableau = METHODS[options.method]
    compiled = pack_model(model)
    layout = StateLayout(model.n_bodies, model.radiation.n_states)
    y, _ = initial_state(model)
    s = new_run_state(model, compiled, y, max_step=options.max_step if options.fixed_step is None else options.fixed_step,
                      step=stepping.new_step_work(tableau.n_stages, layout.size))
    mooring = _start_moordyn(model, layout, s, cleanup)
    # the kernels receive both records by address (flotilla.record_reference); Python reads the namedtuples
    model_ref, state_ref = RecordReference(compiled), RecordReference(s)
    # the first calls compile (or load) the kernels, outside the timed loop; one process at a time
    entries = ENTRY_KERNELS
    if progress is not None and not all(entry.signatures for entry in entries):
        progress(Progress(0.0, settings.duration, 0.0, stage="compiling"))
    # sampled controllers (flotilla.control): their first sample before f(0) and the outputs at 0
    sampler = new_sampler(model, HeldLoads(thrust=s.forces.thrusters.force, body=s.user))
    if sampler is not None:
        sampler.sample(0.0, s.y)
    duration = settings.duration
    chunk = duration / CHUNKS
    n_out = output_count(settings)
    longest_step = options.fixed_step if options.fixed_step is not None else options.max_step
    rows = None if stream is None else window_rows(stream.rows, longest_step, settings.output_interval,
                                                   chunk if sampler is not None else 0.0, n_out)
    check_held_outputs(model, rows)      # a run holding every output must fit in memory
    windows = grid_windows(model, s)

    def compiled_so_far(count: int) -> None:
        if progress is not None:
            progress(Progress(0.0, settings.duration, 0.0, stage="compiling", compiled_functions=count))

    with compiling(*entries), counting_compiles(compiled_so_far):
        outputs, method, control = _start(model, compiled, s, model_ref, state_ref, layout, tableau, options, rows)
    if sampler is not None:        # every call of advance ends exactly at its stop time
        control = control._replace(exact_stop=True)
    line_error = s.forces.catenary.error
    line_names = tuple(model.catenaries.names) + moordyn_native.line_names(model.moordyn, s.forces.moordyn)
    started = _time.perf_counter()
    status = stepping.RUNNING
    # the index on the output grid of the window's first row; the wall time [s] spent writing
    # windows to the stream and synthesising the grids' windows (not the stepping loop's:
    # integration_wall_time_s leaves them out)
    window = {"first": 0, "writing": 0.0}
    incident = WaveRecord(model.waves, settings) if stream is not None else None

    def outside_loop() -> float:
        return window["writing"] + sum(grid.synthesis_wall_time for grid in windows)

    def record(filled: int, stop: dict | None = None) -> xr.Dataset:
        """The results of the first ``filled`` outputs of the window (all of them when the run
        completed without a stream)."""
        attributes = {"engine": "compiled", "integrator_steps": int(s.counters[0]),
                      "integrator_rejected_steps": int(s.counters[1]),
                      "integrator_rhs_evaluations": int(s.counters[2]),
                      "integration_wall_time_s": float(_time.perf_counter() - started - outside_loop()),
                      **(stop or {})}
        if model.joints.count:   # the drift of one step, before it was projected away
            attributes["joint_step_violation_max_m"] = float(s.joint_violation[0])
            attributes["joint_step_violation_max_rad"] = float(s.joint_violation[1])
        part = slice(0, filled)
        results = results_dataset(model, options, outputs.y[part], outputs.forces[part], outputs.tensions[part],
                                  attributes, joint_forces=outputs.reactions[part], line_tensions=outputs.lines[part],
                                  line_names=line_names, event_log=_event_log(s), first=window["first"],
                                  incident=incident)
        return add_control_results(results, sampler)

    def finish(filled: int, stop: dict | None = None) -> xr.Dataset:
        """The results of the run: in memory, or the stream's last chunk and its final file."""
        if stream is None:
            return record(filled, stop)
        return stream.finish(record(int(s.counters[3]), stop))

    def flush() -> None:
        """Hand the window's outputs but the last to the stream; the last one (whole) becomes
        the first row of the next window, so the final chunk is never empty."""
        nonlocal outputs
        filled = int(s.counters[3])
        if filled < 2:
            return
        writing = _time.perf_counter()
        with warnings.catch_warnings():          # the final chunk warns once for the run
            warnings.simplefilter("ignore")
            stream.append(record(filled - 1))
        window["writing"] += _time.perf_counter() - writing
        for array in outputs[1:]:
            array[0] = array[filled - 1]
            array[1:] = 0.0
        window["first"] += filled - 1
        first = window["first"]
        outputs = outputs._replace(times=output_window(settings, first, min(rows, n_out - first)))
        s.counters[3] = 1

    def window_stop() -> float:
        """The latest time a call of advance may stop without passing the window's end."""
        if stream is None or window["first"] + rows >= n_out:
            return np.inf
        return float(outputs.times[-1]) - longest_step

    try:
        while status == stepping.RUNNING:
            stop = min(duration, s.clock[0] + chunk)
            if sampler is not None:
                stop = min(stop, sampler.next_time)
                if stream is not None and window_stop() < stop:
                    flush()
            elif stream is not None:
                if s.clock[0] >= window_stop():
                    flush()
                stop = min(stop, window_stop())
            stop, exact = _grid_stop(windows, float(s.clock[0]), stop, control.exact_stop, longest_step)
            status = stepping.advance(model_ref, state_ref, method,
                                      control if exact == control.exact_stop else control._replace(exact_stop=exact),
                                      stop, outputs)
            if sampler is not None and status == stepping.RUNNING and sampler.due(float(s.clock[0])):
                sampler.sample(float(s.clock[0]), s.y)
                rhs_kernel(float(s.clock[0]), s.y, model_ref, state_ref, s.f, CONVOLVE_DIRECTLY)   # the new loads
                s.counters[2] += 1
            if progress is not None:
                progress(Progress(float(s.clock[0]), duration, _time.perf_counter() - started))
    except KeyboardInterrupt:     # between chunks: the outputs so far are whole
        t = float(s.clock[0])
        raise stopped_results(finish, int(s.counters[3]), RunInterrupted(t), "interrupted", t, None) from None
    if status != stepping.FINISHED:
        t = float(s.clock[0])
        if status == stepping.MOORDYN_FAILED:       # as the reference engine: MoorDyn's own error
            moordyn_native.raise_failure(s.forces.moordyn, mooring)
        try:
            if status == stepping.LINE_FAILED:
                _raise_line_error(model, layout, s.y, line_error, t)
            bad = int(s.bad_body[0])
            rotation = s.work.rotation[bad] if status == stepping.CAPSIZED and bad >= 0 else None
            raise SimulationError(message(status, min_step=options.min_step, max_steps=options.max_steps,
                                          rotation=rotation), time=t, body=model.body_names[bad] if bad >= 0 else None)
        except SimulationError as error:
            raise stopped_results(finish, int(s.counters[3]), error, "failed", t, error.body) from None
    return finish(len(outputs.times))


def grid_windows(model, s) -> list[GridWindow]:
    """The windows of the run state ``s`` on the grids of the loads synthesised in time
    (``forces.excitation_grid``): the first-order excitation and the second-order drift and
    sum-frequency loads, as the force registry packs them (``dynamics.registry``)."""
    t_end, loads = grid_end(model.settings), model.second_order_loads
    return [GridWindow(part, t_end, state) for part, state in ((model.excitation, s.forces.excitation),
                                                               (loads.drift, s.forces.drift),
                                                               (loads.sum_frequency, s.forces.sum_frequency))]


def _grid_stop(windows: list[GridWindow], t: float, stop: float, exact: bool,
               longest_step: float) -> tuple[float, bool]:
    """The stop time [s] of the next call of ``stepping.advance`` from ``t`` [s] and whether its
    last step ends exactly there, once the grids' windows are moved to start at ``t``.

    ``stop`` and ``exact`` are the call planned (``exact``: its last step is cut to end at
    ``stop``, which reads the grids up to ``stop``; else the last step may end up to
    ``longest_step`` [s] past it). When the windows do not reach that far, the call stops at the
    end of the windows less one step, without cutting a step (``exact`` False): every step of
    it ends before ``stop`` as it would have in the call planned, the loop keeps its step size
    between calls, so the steps and the results are the same."""
    reach = min(grid.cover(t) for grid in windows)
    if stop <= (reach if exact else reach - longest_step):
        return stop, exact
    earlier = reach - longest_step
    if not earlier > t:
        raise RuntimeError(f"the excitation's window ends at {reach} s, too close to t = {t} s for a step of "
                           f"{longest_step} s (forces.excitation_grid.window_blocks)")
    return earlier, False


def window_rows(rows: int, longest_step: float, output_interval: float, stop_interval: float, n_out: int) -> int:
    """Rows of a streamed run's output window: ``rows``, or more so that one step
    (``longest_step`` [s]) and, with sampled controllers, the time between two stops of the
    loop (``stop_interval`` [s]) fit in it with room to spare; at most ``n_out``."""
    needed = max(longest_step, stop_interval) / output_interval
    return int(min(n_out, max(rows, 2 * int(np.ceil(needed)) + 4)))


def compile_kernels(progress: Callable[[Progress], None] | None = None) -> float:
    """Compile (or load from numba's cache) the compiled engine's kernels, by a 1-second run of
    the built-in example ``tc1`` in still water; returns the wall time [s]. Every case has the
    same kernel signatures, so this serves all later runs (``flotilla compile``: before a study or
    in a container image). ``progress``: as for :func:`run` (the compile's stage only)."""
    import yaml
    from ..case.load import load_case
    from ..examples import example_path
    from ..model.compile import compile_case
    started = _time.perf_counter()
    path = example_path("tc1")
    data = yaml.safe_load(path.read_text())
    data["waves"] = {"type": "none"}
    data["simulation"].update(duration=1.0, output_interval=0.5, start_from="rest")
    def compile_stage(p: Progress) -> None:
        if progress is not None and p.stage == "compiling":
            progress(p)

    run(compile_case(load_case(yaml.safe_dump(data), base_directory=path.parent), progress=False),
        progress=compile_stage)
    return _time.perf_counter() - started


def _start(model, compiled, s, model_ref, state_ref, layout: StateLayout, tableau, options, rows: int | None = None):
    """f(0), the outputs at t = 0, the first step size and the stepping records; the first call of
    ``stepping.advance`` (to t = 0: nothing is integrated). ``compiled`` and ``s`` are the
    records, ``model_ref`` and ``state_ref`` their references for the kernels. Returns (outputs,
    tableau record, step options). ``rows``: the outputs' rows (a streamed run's window), None for all."""
    settings = model.settings
    adaptive = options.fixed_step is None
    restart_far_field(compiled.radiation.convolution, s.memory)
    rhs_kernel(0.0, s.y, model_ref, state_ref, s.f, CONVOLVE_DIRECTLY)
    _raise_line_error(model, layout, s.y, s.forces.catenary.error, 0.0)
    n_out = output_count(settings) if rows is None else int(rows)
    output_times = output_window(settings, 0, n_out)
    outputs = stepping.Outputs(times=output_times, y=np.zeros((n_out, layout.size)),
                               forces=np.zeros((n_out, model.n_bodies, 6, N_SOURCES)),
                               tensions=np.zeros((n_out, model.springs.count)),
                               lines=np.zeros((n_out, model.catenaries.count + len(s.forces.moordyn.lines), 2)),
                               reactions=np.zeros((n_out, model.joints.count, 6)))
    outputs.y[0] = s.y
    breakdown_kernel(0.0, s.y, model_ref, state_ref, outputs.forces[0], outputs.tensions[0],
                     outputs.lines[0, :model.catenaries.count], outputs.reactions[0])
    if len(s.forces.moordyn.lines):          # MoorDyn's line tensions at t = 0 (lines.moordyn_native)
        moordyn_native.line_tensions(s.forces.moordyn, outputs.lines[0, model.catenaries.count:])
    s.counters[:] = (0, 0, 1, 1)
    if adaptive:
        def rhs(t, state):
            out = np.empty_like(state)
            rhs_kernel(t, state, model_ref, state_ref, out, CONVOLVE_DIRECTLY)
            return out
        atol = float(np.max(options.atol))
        h0, used = initial_step(rhs, 0.0, s.y, s.f, tableau.embedded_order, options.rtol, atol, options.max_step)
        s.counters[2] += used
        h0 = max(h0, options.min_step)
        e = np.ascontiguousarray(tableau.e_float)
        exponent = tableau.error_exponent
    else:
        h0 = options.fixed_step
        e = np.zeros(tableau.n_stages)
        exponent = 0.0
    s.clock[:] = (0.0, h0)
    method = stepping.Tableau(A=np.ascontiguousarray(tableau.A_float), b=np.ascontiguousarray(tableau.b_float),
                              e=e, c=np.ascontiguousarray(tableau.c_float),
                              beta=np.ascontiguousarray(tableau.dense_float), exponent=float(exponent),
                              adaptive=adaptive)
    control = stepping.StepOptions(
        rtol=float(options.rtol), atol=float(np.max(options.atol)),
        max_step=float(options.max_step) if np.isfinite(options.max_step) else 1e300,
        min_step=float(options.min_step), fixed_step=float(options.fixed_step or 0.0), t_end=float(settings.duration),
        max_steps=int(options.max_steps), exact_stop=False)
    stepping.advance(model_ref, state_ref, method, control, 0.0, outputs)
    return outputs, method, control


def _start_moordyn(model, layout: StateLayout, s, cleanup: contextlib.ExitStack):
    """MoorDyn started at the run's initial state and attached to the run state ``s``
    (``lines.moordyn_native``), released by ``cleanup``; None without MoorDyn."""
    if model.moordyn is None:
        return None
    from ..lines.moordyn_coupling import start_coupling
    mooring = start_coupling(model.moordyn, layout.kinematics(s.y))
    cleanup.callback(mooring.close)
    moordyn_native.attach(s.forces.moordyn, mooring)
    cleanup.callback(moordyn_native.detach, s.forces.moordyn, mooring)
    return mooring


def _event_log(s) -> np.ndarray:
    """The events the run recorded (rows time, kind, object, value; ``dynamics.contacts``)."""
    recorded, dropped = s.events.count
    if dropped:
        warnings.warn(f"{recorded + dropped} events, only the first {recorded} are in the results", TruncatedResultsWarning, stacklevel=3)
    return s.events.log[:recorded].copy()


def _raise_line_error(model, layout: StateLayout, y: np.ndarray, line_error: np.ndarray, t: float) -> None:
    """Turn a catenary failure recorded by the kernels into a SimulationError (which line, why)."""
    if line_error[0] < 0:
        return
    from ..lines.catenary import LineError
    from ..lines.catenary_force import raise_line_error
    try:
        raise_line_error(model.catenaries, layout.kinematics(y), int(line_error[0]), int(line_error[1]))
    except LineError as exc:
        body = model.body_names[int(model.catenaries.body[line_error[0]])]
        raise SimulationError(str(exc), time=t, body=body) from None
