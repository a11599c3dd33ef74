"""The equations of motion compiled with numba: the same right-hand side as
:class:`~flotilla.dynamics.equations.EquationsOfMotion` (the reference), over flat arrays.

:func:`pack_model` turns a :class:`~flotilla.model.model.Model` into :class:`ModelArrays`, a
namedtuple of arrays that numba functions take as one argument (options become arrays and
flags; no Python object crosses the boundary). The radiation history (``history``, ``count``)
is mutable state and passed separately. Every force comes from the force module's own compiled
kernel (``accumulate_*``), so each force is written once in its compiled form beside its numpy
reference. Joints (``ModelArrays.joints``, kernels in ``constraints.joint_kernels``): with them
:func:`_accelerations` solves the augmented system of ``EquationsOfMotion._constrained`` and
:func:`project_model` / :func:`project_kernel` are the compiled ``EquationsOfMotion.project``.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

from ..constraints.joint_kernels import (accumulate_joint_actuators, joint_arrays, joint_reactions, joint_terms,
                                         rotate_quaternion, split_norms_kernel)
from .contacts import accumulate_contacts, contact_arrays
from ..forces.damping import accumulate_damping
from ..forces.excitation_grid import evaluate_grid, synthesise
from ..forces.hydrostatic import accumulate_hydrostatic
from ..forces.springs import accumulate_springs
from ..lines.catenary_force import accumulate_catenary
from ..model.model import Model
from ..radiation.convolution import memory_integral_cached, memory_integral_kernel, significant_kernel_entries
from .state import StateLayout

ModelArrays = namedtuple("ModelArrays", [
    "n_bodies", "mass", "inertia", "added_mass",
    "hs_stiffness", "hs_static", "hs_rest_height", "hs_active",
    "damping_linear", "damping_quadratic",
    "spring_body_a", "spring_local_a", "spring_body_b", "spring_local_b", "spring_stiffness",
    "spring_relaxation_length", "spring_tension_only",
    "excitation_values", "excitation_derivatives", "excitation_time_step", "ramp_duration",
    "has_excitation",
    "conv_rows", "conv_cols", "conv_kernels", "conv_time_step", "has_convolution",
    "ss_diagonal", "ss_partner", "ss_coupling", "ss_input", "ss_gain", "ss_output", "ss_c",
    "line_body", "line_fairlead", "line_anchor_body", "line_anchor", "line_segment_start", "line_length",
    "line_weight", "line_stiffness", "line_joint_load", "line_on_seabed", "line_friction", "line_max_strain",
    "line_tolerance", "line_max_iterations",
    "joints",
    "contacts",
])
"""Flat arrays of a compiled model (see :func:`pack_model` for shapes and units). ``contacts``
(``dynamics.contacts.ContactArrays``) also carries the run's event state (broken lines, sides,
the event log), mutable and fresh from each :func:`pack_model`."""

N_SOURCES = 6  # hydrostatic, radiation, excitation, connections, damping, user


def pack_model(model: Model, *, kernel_threshold: float = 1e-3) -> ModelArrays:
    """Arrays of ``model`` for the compiled kernels.

    The excitation is synthesised once on a uniform grid (``forces.excitation_grid``) covering
    the duration; convolution kernels keep the entries above ``kernel_threshold`` (relative to
    ``sqrt(peak_kk peak_jj)``; 0 keeps every non-zero entry).
    """
    n = model.n_dofs
    springs = model.springs
    ex = model.excitation
    has_excitation = ex.omega.size > 0 and bool(np.any(ex.amplitudes))
    if has_excitation:
        grid = synthesise(ex.omega, ex.amplitudes, model.settings.duration + 1.0)
        values, derivatives, dt_ex = grid.values, grid.derivatives, grid.time_step
    else:
        values, derivatives, dt_ex = np.zeros((2, n)), np.zeros((2, n)), 1.0
    radiation = model.radiation
    has_convolution = bool(np.any(radiation.convolution_kernel))
    if has_convolution:
        rows, cols, kernels = significant_kernel_entries(radiation.convolution_kernel, kernel_threshold,
                                                         reference=radiation.kernel)
    else:
        rows, cols, kernels = np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, 2))
    f8 = lambda a: np.ascontiguousarray(a, dtype=np.float64)  # noqa: E731
    return ModelArrays(
        n_bodies=model.n_bodies, mass=f8(model.mass), inertia=f8(model.inertia),
        added_mass=f8(radiation.added_mass_infinite),
        hs_stiffness=f8(model.hydrostatics.stiffness), hs_static=f8(model.hydrostatics.static_force),
        hs_rest_height=f8(model.hydrostatics.rest_height),
        hs_active=np.array([bool(np.any(k)) for k in model.hydrostatics.stiffness]),
        damping_linear=f8(model.damping.linear), damping_quadratic=f8(model.damping.quadratic),
        spring_body_a=np.ascontiguousarray(springs.body_a, dtype=np.int64), spring_local_a=f8(springs.local_a),
        spring_body_b=np.ascontiguousarray(springs.body_b, dtype=np.int64), spring_local_b=f8(springs.local_b),
        spring_stiffness=f8(springs.stiffness), spring_relaxation_length=f8(springs.relaxation_length),
        spring_tension_only=np.ascontiguousarray(springs.tension_only, dtype=np.bool_),
        excitation_values=f8(values), excitation_derivatives=f8(derivatives),
        excitation_time_step=float(dt_ex), ramp_duration=float(ex.ramp_duration),
        has_excitation=has_excitation,
        conv_rows=rows, conv_cols=cols, conv_kernels=f8(kernels),
        conv_time_step=float(radiation.time_step), has_convolution=has_convolution,
        **_state_space_arrays(radiation.state_space),
        **dict(zip(LINE_FIELDS, model.catenaries.kernel_arguments())),
        joints=joint_arrays(model.joints),
        contacts=contact_arrays(model),
    )


LINE_FIELDS = ("line_body", "line_fairlead", "line_anchor_body", "line_anchor", "line_segment_start", "line_length",
               "line_weight", "line_stiffness", "line_joint_load", "line_on_seabed", "line_friction",
               "line_max_strain", "line_tolerance", "line_max_iterations")


def _state_space_arrays(system) -> dict:
    """Flat per-state arrays of a state-space radiation model (empty when there is none):
    z_s' = diagonal_s z_s + coupling_s z_partner(s) + gain_s nu_input(s);
    mu_output(s) += c_s z_s."""
    if system is None:
        empty_f, empty_i = np.zeros(0), np.zeros(0, dtype=np.int64)
        return dict(ss_diagonal=empty_f, ss_partner=empty_i, ss_coupling=empty_f, ss_input=empty_i,
                    ss_gain=empty_f, ss_output=empty_i, ss_c=empty_f)
    f8 = lambda a: np.ascontiguousarray(a, dtype=np.float64)  # noqa: E731
    i8 = lambda a: np.ascontiguousarray(a, dtype=np.int64)  # noqa: E731
    return dict(ss_diagonal=f8(system.state_diagonal), ss_partner=i8(system.state_partner),
                ss_coupling=f8(system.state_coupling), ss_input=i8(system.state_input),
                ss_gain=f8(system.state_gain), ss_output=i8(system.state_output), ss_c=f8(system.state_c))


def history_capacity(model: Model, max_step: float) -> int:
    """Rows of the radiation ring buffer for a step limit ``max_step`` [s]."""
    n_lag = model.radiation.convolution_kernel.shape[0]
    return n_lag + int(np.ceil(max_step / model.radiation.time_step)) + 4


@njit(cache=True)
def quaternion_matrix(q, out):
    """Rotation matrix of the unit quaternion q (w, x, y, z) into out (3, 3)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    out[0, 0] = 1 - 2 * (y * y + z * z)
    out[0, 1] = 2 * (x * y - w * z)
    out[0, 2] = 2 * (x * z + w * y)
    out[1, 0] = 2 * (x * y + w * z)
    out[1, 1] = 1 - 2 * (x * x + z * z)
    out[1, 2] = 2 * (y * z - w * x)
    out[2, 0] = 2 * (x * z - w * y)
    out[2, 1] = 2 * (y * z + w * x)
    out[2, 2] = 1 - 2 * (x * x + y * y)


@njit(cache=True)
def smooth_ramp_scalar(t, duration):
    if duration <= 0.0 or t >= duration:
        return 1.0
    if t <= 0.0:
        return 0.0
    return 0.5 * (1.0 - np.cos(np.pi * t / duration))


@njit(cache=True)
def _kinematics(m, y, position, rotation, velocity):
    b_count = m.n_bodies
    for b in range(b_count):
        for i in range(3):
            position[b, i] = y[3 * b + i]
        quaternion_matrix(y[3 * b_count + 4 * b:3 * b_count + 4 * b + 4], rotation[b])
        for i in range(6):
            velocity[b, i] = y[7 * b_count + 6 * b + i]


@njit(cache=True)
def _sources(m, t, position, rotation, velocity, history, count, step_cache, cache, forces, mu, tensions,
             line_warm, line_error, line_tension):
    """Each force source into forces (B, 6, N_SOURCES) except radiation; mu (n,) memory.

    step_cache = [use, t0, h]: when use > 0 the convolution's stored-history part comes from
    ``cache`` (4, n), filled once for the step [t0, t0 + h] (radiation.convolution)."""
    forces[:] = 0.0
    accumulate_hydrostatic(m.hs_stiffness, m.hs_static, m.hs_rest_height, position, rotation, forces[:, :, 0])
    if m.has_excitation:
        excitation = np.empty(6 * m.n_bodies)
        evaluate_grid(m.excitation_values, m.excitation_derivatives, m.excitation_time_step, t, excitation)
        ramp = smooth_ramp_scalar(t, m.ramp_duration)
        for b in range(m.n_bodies):
            for i in range(6):
                forces[b, i, 2] = ramp * excitation[6 * b + i]
    accumulate_springs(m.spring_body_a, m.spring_local_a, m.spring_body_b, m.spring_local_b,
                       m.spring_stiffness, m.spring_relaxation_length, m.spring_tension_only,
                       position, rotation, forces[:, :, 3], tensions)
    accumulate_joint_actuators(m.joints, position, rotation, velocity, forces[:, :, 3])
    accumulate_contacts(m.contacts, position, rotation, velocity, forces[:, :, 3])
    accumulate_damping(m.damping_linear, m.damping_quadratic, velocity, forces[:, :, 4])
    if m.line_length.shape[0] > 0:
        failed, status = accumulate_catenary(
            m.line_body, m.line_fairlead, m.line_anchor_body, m.line_anchor, m.line_segment_start, m.line_length,
            m.line_weight, m.line_stiffness, m.line_joint_load, m.line_on_seabed, m.line_friction,
            m.line_max_strain, m.line_tolerance, m.line_max_iterations, position, rotation, forces[:, :, 3],
            line_tension[:, 0], line_tension[:, 1], line_warm)
        if failed >= 0 and line_error[0] < 0:
            line_error[0] = failed
            line_error[1] = status
    if m.has_convolution:
        nu = velocity.ravel()
        if step_cache[0] > 0.0:
            memory_integral_cached(m.conv_rows, m.conv_cols, m.conv_kernels, m.conv_time_step, history, count,
                                   step_cache[1], step_cache[2], cache, t, nu, mu)
        else:
            memory_integral_kernel(m.conv_rows, m.conv_cols, m.conv_kernels, m.conv_time_step,
                                   history, count, t, nu, mu)
    else:
        mu[:] = 0.0


@njit(cache=True)
def _state_space_output(m, y, mu):
    """mu += C z for the state-space radiation states z = y[13 B:]."""
    offset = 13 * m.n_bodies
    for s in range(m.ss_c.shape[0]):
        mu[m.ss_output[s]] += m.ss_c[s] * y[offset + s]


@njit(cache=True)
def mass_matrix_kernel(m, rotation, matrix, inertia_global):
    """``M_rb(S) + A_inf`` (6B, 6B) into matrix (``EquationsOfMotion.mass_matrix``) and the
    inertia tensors about the CoGs in global axes ``S I S^T`` into inertia_global (B, 3, 3)."""
    matrix[:] = m.added_mass
    for b in range(m.n_bodies):
        S = rotation[b]
        ig = inertia_global[b]
        ig[:] = S @ m.inertia[b] @ S.T
        i = 6 * b
        for k in range(3):
            matrix[i + k, i + k] += m.mass[b]
            for l in range(3):
                matrix[i + 3 + k, i + 3 + l] += ig[k, l]


@njit(cache=True)
def _accelerations(m, position, rotation, velocity, applied, mu, acceleration, J, multipliers):
    """Solve (M_rb(S) + A_inf) nu' = applied + gyroscopic - mu; applied (n,). With joints the
    augmented system of ``EquationsOfMotion._constrained`` (Baumgarte's stabilisation), with the
    constraint Jacobian into J (m, n) and the multipliers lambda into multipliers (m,)."""
    b_count = m.n_bodies
    n = 6 * b_count
    rows = multipliers.shape[0]
    system = np.zeros((n + rows, n + rows))
    right = np.empty(n + rows)
    matrix = system[:n, :n]
    inertia_global = np.empty((b_count, 3, 3))
    mass_matrix_kernel(m, rotation, matrix, inertia_global)
    for b in range(b_count):
        o = velocity[b, 3:6]
        lw = inertia_global[b] @ o
        i = 6 * b
        gyro = (-(o[1] * lw[2] - o[2] * lw[1]), -(o[2] * lw[0] - o[0] * lw[2]), -(o[0] * lw[1] - o[1] * lw[0]))
        for k in range(6):
            right[i + k] = applied[i + k] - mu[i + k]
        for k in range(3):
            right[i + 3 + k] += gyro[k]
    if rows == 0:
        acceleration[:] = np.linalg.solve(matrix, right)
        return
    jt = m.joints
    Q = np.empty(rows)
    phi = np.empty(rows)
    joint_terms(jt, position, rotation, velocity, J, Q, phi)
    nu = velocity.ravel()
    for r in range(rows):
        rate = 0.0
        for k in range(n):
            system[n + r, k] = J[r, k]
            system[k, n + r] = -J[r, k]
            rate += J[r, k] * nu[k]
        right[n + r] = Q[r] - 2.0 * jt.alpha * rate - jt.beta ** 2 * phi[r]
    solution = np.linalg.solve(system, right)
    acceleration[:] = solution[:n]
    multipliers[:] = solution[n:]


@njit(cache=True)
def _gauss_newton_step(J, phi, weight, y, b_count, X):
    """X = W^-1 J^T; positions and quaternions of y moved by dx = -X (J X)^-1 phi."""
    X[:] = np.linalg.solve(weight, J.T)
    dx = -(X @ np.linalg.solve(J @ X, phi))
    for b in range(b_count):
        for i in range(3):
            y[3 * b + i] += dx[6 * b + i]
        rotate_quaternion(y[3 * b_count + 4 * b:3 * b_count + 4 * b + 4], dx[6 * b + 3:6 * b + 6])


@njit(cache=True)
def project_kernel(jt, b_count, y, weight, before, tolerance=1e-12, quadratic=1e-6, max_iterations=8):
    """Compiled :func:`~flotilla.constraints.joints.project_state`: y (positions, quaternions,
    then velocities) projected onto the joints in place, weight W (6B, 6B) the mass matrix;
    before (2,) = the largest violation [m, rad] of y before the correction."""
    rows = jt.offsets[-1]
    n = 6 * b_count
    position = np.empty((b_count, 3))
    rotation = np.empty((b_count, 3, 3))
    velocity = np.zeros((b_count, 6))          # J and phi do not depend on it (Q is not used)
    J = np.empty((rows, n))
    Q = np.empty(rows)
    phi = np.empty(rows)
    X = np.empty((n, rows))
    have_x = False
    for iteration in range(max_iterations):
        for b in range(b_count):
            for i in range(3):
                position[b, i] = y[3 * b + i]
            quaternion_matrix(y[3 * b_count + 4 * b:3 * b_count + 4 * b + 4], rotation[b])
        joint_terms(jt, position, rotation, velocity, J, Q, phi)
        if iteration == 0:
            split_norms_kernel(jt, phi, before)
        size = np.max(np.abs(phi)) if rows > 0 else 0.0
        have_x = False
        if size <= tolerance:
            break
        _gauss_newton_step(J, phi, weight, y, b_count, X)
        have_x = True
        if size <= quadratic:
            break
    if not have_x:
        X[:] = np.linalg.solve(weight, J.T)
    nu = y[7 * b_count:13 * b_count].copy()
    correction = X @ np.linalg.solve(J @ X, J @ nu)
    for k in range(n):
        y[7 * b_count + k] = nu[k] - correction[k]


@njit(cache=True)
def project_model(m, y, before):
    """``EquationsOfMotion.project`` after the normalisation: y (normalised quaternions) moved
    onto the joints in place, mass-weighted with ``M_rb(S) + A_inf`` at y; before (2,) the
    violation [m, rad] before (zeros without joints)."""
    b_count = m.n_bodies
    if m.joints.offsets[-1] == 0:
        before[:] = 0.0
        return
    rotation = np.empty((b_count, 3, 3))
    for b in range(b_count):
        quaternion_matrix(y[3 * b_count + 4 * b:3 * b_count + 4 * b + 4], rotation[b])
    weight = np.empty((6 * b_count, 6 * b_count))
    mass_matrix_kernel(m, rotation, weight, np.empty((b_count, 3, 3)))
    project_kernel(m.joints, b_count, y, weight, before)


NO_CACHE = np.zeros(3)
"""``step_cache`` argument meaning: convolve directly (no per-step history cache)."""


@njit(cache=True)
def rhs_kernel(t, y, m, history, count, user, dy, step_cache, cache, line_warm, line_error):
    """Compiled right-hand side ``dy = f(t, y)``; ``user`` (B, 6) is an extra applied force
    (zeros on the compiled path, the user hook's value on the slow path); ``step_cache`` and
    ``cache`` as in :func:`_sources` (pass ``NO_CACHE`` and any (4, n) array to convolve
    directly); ``line_warm`` (n_lines, 2) is the catenary lines' warm start (updated) and
    ``line_error`` [line, status] records the first line that could not be solved (-1: none)."""
    b_count = m.n_bodies
    n = 6 * b_count
    position = np.empty((b_count, 3))
    rotation = np.empty((b_count, 3, 3))
    velocity = np.empty((b_count, 6))
    forces = np.empty((b_count, 6, N_SOURCES))
    mu = np.empty(n)
    tensions = np.empty(m.spring_stiffness.shape[0])
    _kinematics(m, y, position, rotation, velocity)
    line_tension = np.empty((m.line_length.shape[0], 2))
    _sources(m, t, position, rotation, velocity, history, count, step_cache, cache, forces, mu, tensions,
             line_warm, line_error, line_tension)
    _state_space_output(m, y, mu)
    applied = np.empty(n)
    for b in range(b_count):
        for i in range(6):
            applied[6 * b + i] = (forces[b, i, 0] + forces[b, i, 2] + forces[b, i, 3] + forces[b, i, 4]
                                  + user[b, i])
    acceleration = np.empty(n)
    rows = m.joints.offsets[-1]
    _accelerations(m, position, rotation, velocity, applied, mu, acceleration, np.empty((rows, n)), np.empty(rows))
    for b in range(b_count):
        for i in range(3):
            dy[3 * b + i] = velocity[b, i]
        q = y[3 * b_count + 4 * b:3 * b_count + 4 * b + 4]
        o = velocity[b, 3:6]
        j = 3 * b_count + 4 * b
        dy[j] = -0.5 * (o[0] * q[1] + o[1] * q[2] + o[2] * q[3])
        dy[j + 1] = 0.5 * (q[0] * o[0] + o[1] * q[3] - o[2] * q[2])
        dy[j + 2] = 0.5 * (q[0] * o[1] + o[2] * q[1] - o[0] * q[3])
        dy[j + 3] = 0.5 * (q[0] * o[2] + o[0] * q[2] - o[1] * q[1])
    for k in range(n):
        dy[7 * b_count + k] = acceleration[k]
    offset = 13 * b_count
    for s in range(m.ss_c.shape[0]):
        dy[offset + s] = (m.ss_diagonal[s] * y[offset + s] + m.ss_coupling[s] * y[offset + m.ss_partner[s]]
                          + m.ss_gain[s] * y[7 * b_count + m.ss_input[s]])


@njit(cache=True)
def breakdown_kernel(t, y, m, history, count, user, forces, tensions, line_warm, line_error, line_tension,
                     reactions):
    """Forces by source (B, 6, N_SOURCES), spring tensions and the joint reactions (n_joints, 6)
    [N, N m] at (t, y), as ``EquationsOfMotion.force_breakdown(..., reactions=True)``: the
    radiation source is ``-A_inf nu' - mu``."""
    b_count = m.n_bodies
    n = 6 * b_count
    position = np.empty((b_count, 3))
    rotation = np.empty((b_count, 3, 3))
    velocity = np.empty((b_count, 6))
    mu = np.empty(n)
    _kinematics(m, y, position, rotation, velocity)
    _sources(m, t, position, rotation, velocity, history, count, np.zeros(3), np.zeros((4, n)), forces, mu, tensions,
             line_warm, line_error, line_tension)
    _state_space_output(m, y, mu)
    applied = np.empty(n)
    for b in range(b_count):
        for i in range(6):
            forces[b, i, 5] = user[b, i]
            applied[6 * b + i] = forces[b, i, 0] + forces[b, i, 2] + forces[b, i, 3] + forces[b, i, 4] + user[b, i]
    acceleration = np.empty(n)
    rows = m.joints.offsets[-1]
    J = np.empty((rows, n))
    multipliers = np.empty(rows)
    _accelerations(m, position, rotation, velocity, applied, mu, acceleration, J, multipliers)
    joint_reactions(m.joints, rotation, J, multipliers, reactions)
    radiation = -(m.added_mass @ acceleration) - mu
    for b in range(b_count):
        for i in range(6):
            forces[b, i, 1] = radiation[6 * b + i]
