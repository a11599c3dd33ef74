"""The compiled time-stepping loop of the equations of motion (numba).

The same algorithm as the reference :func:`flotilla.integrate.integrate` (explicit Runge-Kutta
with an embedded error estimate, the tableau's continuous extension for output, quaternion
renormalisation and, with joints, the projection onto them after every accepted step) with the radiation history updated after each
accepted step and the force breakdown recorded at each output time, all without a Python call
per step. :func:`advance` runs until a stop time and returns a status, so the caller can show
progress between chunks and turn a failure into a message.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..integrate.runge_kutta import FACTOR_MAX, FACTOR_MIN, SAFETY
from ..radiation.convolution import append_history_kernel, history_cache_kernel
from .compiled import breakdown_kernel, project_model, quaternion_matrix, rhs_kernel
from .event_location import dense_state, fire_events, locate_events

# status codes returned by advance
RUNNING = 0          # reached the chunk's stop time
FINISHED = 1         # reached the end of the simulation
STEP_TOO_SMALL = -1
NOT_FINITE = -2
CAPSIZED = -3
TOO_MANY_STEPS = -4
LINE_FAILED = -5     # a catenary line could not be solved (line_error holds line and status)

MAX_TILT = np.radians(60.0)


@njit(cache=True)
def _check(m, y, bad_body):
    """0 if the state is sound, else NOT_FINITE / CAPSIZED with the body in bad_body[0]."""
    b_count = m.n_bodies
    hs_active, rotations = m.hs_active, m.work.rotation      # fields of m before any loop (dynamics.compiled)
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
        if hs_active[b]:
            quaternion_matrix(y[3 * b_count + 4 * b:3 * b_count + 4 * b + 4], rotation)
            pitch = np.arcsin(min(1.0, max(-1.0, -rotation[2, 0])))
            roll = np.arctan2(rotation[2, 1], rotation[2, 2])
            if abs(roll) > MAX_TILT or abs(pitch) > MAX_TILT:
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


@njit(cache=True, _nrt=False)
def _attempt(m, A, b, e, c, adaptive, rtol, atol, t, h, y, f, k, y_stage, y_new, err, history, count, user,
             step_cache, cache, line_warm, line_error):
    """One attempted step [t, t + h]: the stages into k (s + 1, n) (k[0] = f), the new state
    into y_new and the embedded error into err; returns the error's RMS norm scaled by
    ``atol + rtol |y|`` (0 for a fixed-step method). Without numba's reference counting (no
    allocation here or below; ``dynamics.compiled``: the cuboid's right-hand side 5.2 -> 1.6 us)."""
    s = b.shape[0]
    n = y.shape[0]
    for i in range(n):
        k[0, i] = f[i]
    for st in range(1, s):
        for i in range(n):
            acc = 0.0
            for j in range(st):
                acc += A[st, j] * k[j, i]
            y_stage[i] = y[i] + h * acc
        rhs_kernel(t + c[st] * h, y_stage, m, history, count, user, k[st], step_cache, cache, line_warm, line_error)
    for i in range(n):
        acc = 0.0
        ea = 0.0
        for j in range(s):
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
def advance(m, A, b, e, c, beta, exponent, adaptive, rtol, atol, max_step, min_step, fixed_step,
            t_end, t_stop, max_steps, y, f, clock, counters, history, count, user,
            output_times, y_out, forces_out, tensions_out, bad_body, line_warm, line_error, lines_out,
            reactions_out, joint_violation):
    """Advance (clock[0] = t, clock[1] = h) from t to min(t_stop, t_end).

    Tableau: A (s, s), b (s,), e (s,) = b - b_hat (zeros for a fixed-step method), c (s,),
    beta (M, s + 1) continuous-extension coefficients. y, f (n_y,): state and f(t, y), updated
    in place. counters: [steps, rejected, rhs evaluations, next output index]. Outputs are
    written at output_times into y_out (n_out, n_y), forces_out (n_out, B, 6, 6) and
    tensions_out (n_out, n_springs), the joint reactions into reactions_out (n_out, n_joints, 6).
    With joints every accepted state is projected onto them (``EquationsOfMotion.project``) and
    joint_violation (2,) [m, rad] keeps the largest violation before a projection. Returns a
    status code (module constants); on failure the time is clock[0] and the body bad_body[0]
    (or -1).
    """
    s = b.shape[0]
    n = y.shape[0]
    b_count = m.n_bodies
    k = np.zeros((s + 1, n))
    y_stage = np.empty(n)
    y_new = np.empty(n)
    err = np.empty(n)
    f_new = np.empty(n)
    raw_end = np.empty(n)
    out_row = np.empty(n)
    end_delta = np.empty(n)
    n_out = output_times.shape[0]
    step_cache = np.zeros(3)
    cache = np.zeros((4, 6 * m.n_bodies))
    before = np.zeros(2)
    t = clock[0]
    h = clock[1]
    previous_rejected = False
    vel = slice(7 * b_count, 13 * b_count)
    # every field of m before the loop: a field read inside it defeats numba's reference-count
    # pruning, and the calls with m then count all of m's arrays (1.6-1.9 us a call measured in
    # a function with m used in a branch; see dynamics.compiled)
    has_events = m.contacts.sides.shape[0] > 0      # hawsers or fenders
    has_convolution, conv, has_joints = m.has_convolution, m.conv, m.joints.offsets[-1] > 0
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
        # the convolution's stored history is fixed during the step: evaluate it once
        if has_convolution:
            history_cache_kernel(conv, history, count, t, h, cache)
            step_cache[0] = 1.0
            step_cache[1] = t
            step_cache[2] = h
        err_norm = _attempt(m, A, b, e, c, adaptive, rtol, atol, t, h, y, f, k, y_stage, y_new, err, history, count,
                            user, step_cache, cache, line_warm, line_error)
        counters[2] += s - 1
        t_new = t + h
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
        status = _check(m, y_new, bad_body)
        if status != 0:
            clock[0] = t_new
            return status
        rhs_kernel(t_new, y_new, m, history, count, user, f_new, step_cache, cache, line_warm, line_error)
        counters[2] += 1
        if line_error[0] >= 0:
            clock[0] = t_new
            for i in range(n):
                y[i] = y_new[i]
            return LINE_FAILED
        counters[0] += 1
        for i in range(n):
            k[s, i] = f_new[i]
        # contact, slack and break events: the step ends at the first one (dynamics.event_location)
        if has_events:
            t_new = locate_events(m, t, h, y, k, beta, y_new, raw_end, f_new, history, count, user, step_cache,
                                  cache, line_warm, line_error, counters)
        if has_convolution:
            append_history_kernel(conv, history, count, t, y[vel], f[vel], t_new,
                                  y_new[vel], f_new[vel])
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
            breakdown_kernel(output_times[j_out], out_row, m, history, count, user,
                             forces_out[j_out], tensions_out[j_out], line_warm, line_error, lines_out[j_out],
                             reactions_out[j_out])
            counters[3] += 1
        if has_events:
            fire_events(m, t_new, y_new, f_new, history, count, user, line_warm, line_error, counters)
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
