"""The compiled time-stepping loop of the equations of motion (numba).

The same algorithm as the reference :func:`flotilla.integrate.integrate` (explicit Runge-Kutta
with an embedded error estimate, the tableau's continuous extension for output, quaternion
renormalisation and, with joints, the projection onto them after every accepted step) with the
radiation history updated after each accepted step and the force breakdown recorded at each
output time, all without a Python call per step. :func:`advance` runs until a stop time and
returns a status (:data:`STATUS` gives each one's meaning), so the caller can show progress
between chunks and turn a failure into a message.

Records: the compiled model and the run state (``dynamics.compiled``), the method
(:data:`Tableau`), the step control (:data:`StepOptions`), the outputs (:data:`Outputs`) and the
loop's work arrays (:data:`StepWork`, part of the run state).
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

from ..jit import inner_kernel
from ..integrate.runge_kutta import FACTOR_MAX, FACTOR_MIN, SAFETY
from ..lines.moordyn_native import couple_step, line_tensions as moordyn_line_tensions
from ..radiation.convolution import append_history_kernel, history_cache_kernel
from ..conventions import quaternion_matrix
from .compiled import FROM_STEP_CACHE, breakdown_kernel, project_model, rhs_kernel
from .event_location import dense_state, fire_events, locate_events
from .tilt import exceeds_tilt

# status codes returned by advance
RUNNING = 0          # reached the chunk's stop time
FINISHED = 1         # reached the end of the simulation
STEP_TOO_SMALL = -1
NOT_FINITE = -2
CAPSIZED = -3
TOO_MANY_STEPS = -4
LINE_FAILED = -5     # a catenary line could not be solved (the catenary state's error holds line and status)
MOORDYN_FAILED = -6  # a call to MoorDyn failed (the MoorDyn state's error says which, lines.moordyn_native)

STATUS = {RUNNING: "running", FINISHED: "finished", STEP_TOO_SMALL: "step too small", NOT_FINITE: "not finite",
          CAPSIZED: "capsized", TOO_MANY_STEPS: "too many steps", LINE_FAILED: "line failed",
          MOORDYN_FAILED: "MoorDyn failed"}
"""Name of each status code (the engines' messages: ``engines.status``)."""

Tableau = namedtuple("Tableau", ["A", "b", "e", "c", "beta", "exponent", "adaptive"])
"""The Runge-Kutta method: A (s, s), b (s,), e (s,) = b - b_hat (zeros for a fixed-step
method), c (s,), beta (M, s + 1) the continuous extension's coefficients, ``exponent`` of the
step-size control, ``adaptive`` (False: fixed steps)."""

StepOptions = namedtuple("StepOptions", ["rtol", "atol", "max_step", "min_step", "fixed_step", "t_end",
                                         "max_steps", "exact_stop"])
"""Step control: tolerances rtol, atol, step limits max_step, min_step [s], fixed_step [s] (a
fixed-step method), t_end [s] the end of the simulation, max_steps (accepted + rejected),
``exact_stop`` (bool): the last step of a call of :func:`advance` is shortened to end exactly
at its ``t_stop`` (the sampled controllers, ``flotilla.control``: the loads they hold change
there); False: a call ends at the first accepted step at or past ``t_stop``."""

Outputs = namedtuple("Outputs", ["times", "y", "forces", "tensions", "lines", "reactions"])
"""The records at the output times (n_out,) [s]: y (n_out, n_y), forces (n_out, B, 6, N_SOURCES),
tensions (n_out, n_springs), lines (n_out, n_lines, 2) [N] the fairlead and anchor tensions of
the catenary lines then of MoorDyn's lines, reactions (n_out, n_joints, 6) [N, N m]."""

StepWork = namedtuple("StepWork", ["k", "y_stage", "y_new", "err", "f_new", "raw_end", "out_row", "end_delta",
                                   "before"])
"""Work arrays of :func:`advance`: k (s + 1, n_y) the stages (the last row f at the step's end),
y_stage, y_new, err, f_new, raw_end (the step's end before it is normalised and projected),
out_row, end_delta (n_y,), before (2,) [m, rad] the violation before a projection."""


def new_step_work(n_stages: int, n: int) -> StepWork:
    """A :data:`StepWork` for a method of ``n_stages`` stages and a state of size n."""
    return StepWork(k=np.zeros((n_stages + 1, n)), y_stage=np.zeros(n), y_new=np.zeros(n), err=np.zeros(n),
                    f_new=np.zeros(n), raw_end=np.zeros(n), out_row=np.zeros(n), end_delta=np.zeros(n),
                    before=np.zeros(2))


@inner_kernel
def _check(m, s, y):
    """0 if the state is sound, else NOT_FINITE / CAPSIZED with the body in ``s.bad_body[0]``
    (the tilt of the watched bodies only: ``dynamics.tilt``)."""
    b_count = m.n_bodies
    watched, rotations, bad_body = m.bodies.watched, s.work.rotation, s.bad_body   # fields first
    for b in range(b_count):
        rotation = rotations[b]
        for i in range(3):
            if not np.isfinite(y[3 * b + i]):
                bad_body[0] = b
                return NOT_FINITE
        for i in range(6):
            if not np.isfinite(y[7 * b_count + 6 * b + i]):
                bad_body[0] = b
                return NOT_FINITE
        if watched[b]:
            quaternion_matrix(y[3 * b_count + 4 * b:3 * b_count + 4 * b + 4], rotation)
            if exceeds_tilt(rotation):
                bad_body[0] = b
                return CAPSIZED
    return 0


@njit(cache=True)
def _normalise(y, b_count):
    for b in range(b_count):
        j = 3 * b_count + 4 * b
        norm = np.sqrt(y[j] ** 2 + y[j + 1] ** 2 + y[j + 2] ** 2 + y[j + 3] ** 2)
        for i in range(4):
            y[j + i] /= norm


@inner_kernel(_nrt=False)
def _attempt(m, s, tableau, rtol, atol, t, h):
    """One attempted step [t, t + h] from (s.y, s.f): the stages into s.step.k (s + 1, n)
    (k[0] = f), the new state into s.step.y_new and the embedded error into s.step.err; returns
    the error's RMS norm scaled by ``atol + rtol |y|`` (0 for a fixed-step method). Without
    numba's reference counting (no allocation here or below; ``dynamics.compiled``)."""
    A, b, e, c, adaptive = tableau.A, tableau.b, tableau.e, tableau.c, tableau.adaptive
    y, f, work = s.y, s.f, s.step
    k, y_stage, y_new, err = work.k, work.y_stage, work.y_new, work.err
    stages = b.shape[0]
    n = y.shape[0]
    for i in range(n):
        k[0, i] = f[i]
    for st in range(1, stages):
        for i in range(n):
            acc = 0.0
            for j in range(st):
                acc += A[st, j] * k[j, i]
            y_stage[i] = y[i] + h * acc
        rhs_kernel(t + c[st] * h, y_stage, m, s, k[st], FROM_STEP_CACHE)
    for i in range(n):
        acc = 0.0
        ea = 0.0
        for j in range(stages):
            acc += b[j] * k[j, i]
            ea += e[j] * k[j, i]
        y_new[i] = y[i] + h * acc
        err[i] = h * ea
    if not adaptive:
        return 0.0
    total = 0.0
    for i in range(n):
        scale = atol + rtol * max(abs(y[i]), abs(y_new[i]))
        total += (err[i] / scale) ** 2
    return np.sqrt(total / n)


@njit(cache=True)
def advance(m, s, tableau, options, t_stop, outputs):
    """Advance the run state s (:data:`~flotilla.dynamics.compiled.RunState`: s.clock[0] = t,
    s.clock[1] = h; s.y, s.f the state and f(t, y), updated in place) of the compiled model m
    from t to min(t_stop, options.t_end) with the method ``tableau`` (:data:`Tableau`) and the
    step control ``options`` (:data:`StepOptions`). s.counters: [steps, rejected, rhs
    evaluations, next output index]. Outputs are written at outputs.times (:data:`Outputs`).
    With joints every accepted state is projected onto them (``EquationsOfMotion.project``) and
    s.joint_violation (2,) [m, rad] keeps the largest violation before a projection. With MoorDyn
    (``lines.moordyn_native``) each accepted step advances it to the step's end (its loads are
    then held over the next step), before the step's outputs, which read its line tensions.
    Returns a status code (module constants); on failure the time is s.clock[0] and the body
    s.bad_body[0] (or -1).
    """
    # every field before the loop: a field read inside it defeats numba's reference-count
    # pruning, and the calls with m and s then count all of their arrays (dynamics.compiled)
    y, f, clock, counters, memory, bad_body = s.y, s.f, s.clock, s.counters, s.memory, s.bad_body
    step_cache, cache, joint_violation, line_error = s.step_cache, s.history_cache, s.joint_violation, \
        s.forces.catenary.error
    work = s.step
    md_arrays, md_state, n_catenary = m.forces.moordyn, s.forces.moordyn, s.forces.catenary.tension.shape[0]
    k, y_new, f_new, raw_end, out_row, end_delta, before = work.k, work.y_new, work.f_new, work.raw_end, \
        work.out_row, work.end_delta, work.before
    beta, exponent, adaptive, stages = tableau.beta, tableau.exponent, tableau.adaptive, tableau.b.shape[0]
    rtol, atol, max_step, min_step = options.rtol, options.atol, options.max_step, options.min_step
    fixed_step, t_end, max_steps, exact_stop = options.fixed_step, options.t_end, options.max_steps, \
        options.exact_stop
    output_times, y_out, forces_out, tensions_out = outputs.times, outputs.y, outputs.forces, outputs.tensions
    lines_out, reactions_out = outputs.lines, outputs.reactions
    b_count = m.n_bodies
    has_events = s.events.sides.shape[0] > 0      # hawsers or fenders
    conv = m.radiation.convolution
    has_convolution, has_joints = m.radiation.has_convolution, m.joints.offsets[-1] > 0
    n = y.shape[0]
    n_out = output_times.shape[0]
    t = clock[0]
    h = clock[1]
    previous_rejected = False
    vel = slice(7 * b_count, 13 * b_count)
    bad_body[0] = -1
    while t < t_end - 1e-12 * max(1.0, abs(t_end)):
        if t >= t_stop:
            clock[0] = t
            clock[1] = h
            return RUNNING
        if counters[0] + counters[1] >= max_steps:
            clock[0] = t
            return TOO_MANY_STEPS
        if adaptive:
            if t + h >= t_end:
                h = t_end - t
        else:
            h = min(fixed_step, t_end - t)
        shortened = False        # exact_stop: this step ends at t_stop (h_proposed the controller's step)
        h_proposed = h
        if exact_stop and t + h > t_stop:
            h = t_stop - t
            shortened = True
        # the convolution's stored history is fixed during the step: evaluate it once
        if has_convolution:
            history_cache_kernel(conv, memory, t, h, cache)
            step_cache[0] = 1.0
            step_cache[1] = t
            step_cache[2] = h
        err_norm = _attempt(m, s, tableau, rtol, atol, t, h)
        counters[2] += stages - 1
        t_new = t_stop if shortened else t + h
        if adaptive:
            if not err_norm <= 1.0:
                if not np.isfinite(err_norm):
                    clock[0] = t
                    return NOT_FINITE
                counters[1] += 1
                previous_rejected = True
                h = h * max(FACTOR_MIN, SAFETY * err_norm ** -exponent)
                if h < min_step:
                    clock[0] = t
                    return STEP_TOO_SMALL
                continue
            factor = FACTOR_MAX if err_norm == 0.0 else min(FACTOR_MAX, SAFETY * err_norm ** -exponent)
            if previous_rejected:
                factor = min(factor, 1.0)
            previous_rejected = False
            h_next = min(h * factor, max_step)
            if shortened:       # a step cut short to stop does not shrink the next one
                h_next = max(h_next, min(h_proposed, max_step))
        else:
            h_next = fixed_step
        # accepted: project, check, evaluate f at the end, extend the radiation history
        for i in range(n):
            raw_end[i] = y_new[i]
        _normalise(y_new, b_count)
        if has_joints:
            project_model(m, y_new, before)
            for i in range(2):
                joint_violation[i] = max(joint_violation[i], before[i])
        status = _check(m, s, y_new)
        if status != 0:
            clock[0] = t_new
            return status
        rhs_kernel(t_new, y_new, m, s, f_new, FROM_STEP_CACHE)
        counters[2] += 1
        if line_error[0] >= 0:
            clock[0] = t_new
            for i in range(n):
                y[i] = y_new[i]
            return LINE_FAILED
        counters[0] += 1
        for i in range(n):
            k[stages, i] = f_new[i]
        # contact, slack and break events: the step ends at the first one (dynamics.event_location)
        if has_events:
            t_new = locate_events(m, s, t, h, beta)
        # MoorDyn to the step's end: its loads there are held over the next step (zero-order hold)
        if couple_step(md_arrays, md_state, t_new, y_new, b_count) != 0:
            clock[0] = t
            return MOORDYN_FAILED
        if has_convolution:
            append_history_kernel(conv, memory, t, y[vel], f[vel], t_new, y_new[vel], f_new[vel])
        for i in range(n):
            end_delta[i] = y_new[i] - raw_end[i]
        # dense output at the output times in (t, t_new]
        while counters[3] < n_out and output_times[counters[3]] <= t_new + 1e-12 * max(1.0, t_new):
            j_out = counters[3]
            theta = (output_times[j_out] - t) / h
            if theta > 1.0:
                theta = 1.0
            dense_state(y, h, k, beta, theta, end_delta, out_row)
            for i in range(n):
                y_out[j_out, i] = out_row[i]
            breakdown_kernel(output_times[j_out], out_row, m, s, forces_out[j_out], tensions_out[j_out],
                             lines_out[j_out, :n_catenary], reactions_out[j_out])
            if moordyn_line_tensions(md_state, lines_out[j_out, n_catenary:]) != 0:
                clock[0] = t_new
                return MOORDYN_FAILED
            counters[3] += 1
        if has_events:
            fire_events(m, s, t_new, y_new, f_new)
        for i in range(n):
            y[i] = y_new[i]
            f[i] = f_new[i]
        t = t_new
        h = h_next
        if adaptive and h < min_step and t < t_end:
            clock[0] = t
            return STEP_TOO_SMALL
    clock[0] = t
    clock[1] = h
    return FINISHED
