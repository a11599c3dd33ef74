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
from .dense_solve import lu_factor, lu_solve, pivoted_solve, schur_solve, structural_envelope
from ..forces.damping import accumulate_damping
from ..forces.excitation_grid import evaluate_grid, synthesise
from ..forces.hydrostatic import accumulate_hydrostatic
from ..forces.springs import accumulate_springs
from ..lines.catenary_force import accumulate_catenary
from ..model.model import Model
from ..radiation.convolution import convolution_arrays, history_rows, memory_integral_cached, memory_integral_kernel

ModelArrays = namedtuple("ModelArrays", [
    "n_bodies", "mass", "inertia", "added_mass",
    "hs_stiffness", "hs_static", "hs_rest_height", "hs_active",
    "damping_linear", "damping_quadratic",
    "spring_body_a", "spring_local_a", "spring_body_b", "spring_local_b", "spring_stiffness",
    "spring_relaxation_length", "spring_tension_only",
    "excitation_values", "excitation_derivatives", "excitation_time_step", "ramp_duration",
    "has_excitation",
    "conv", "has_convolution",
    "ss_diagonal", "ss_partner", "ss_coupling", "ss_input", "ss_gain", "ss_output", "ss_c",
    "line_body", "line_fairlead", "line_anchor_body", "line_anchor", "line_segment_start", "line_length",
    "line_weight", "line_stiffness", "line_joint_load", "line_on_seabed", "line_friction", "line_max_strain",
    "line_tolerance", "line_max_iterations",
    "joints",
    "contacts",
    "work",
])
"""Flat arrays of a compiled model (see :func:`pack_model` for shapes and units). ``contacts``
(``dynamics.contacts.ContactArrays``) also carries the run's event state (broken lines, sides,
the event log), mutable and fresh from each :func:`pack_model`; ``work`` (:data:`Workspace`)
the scratch arrays of the kernels, also fresh from each :func:`pack_model`."""

Workspace = namedtuple("Workspace", [
    "position", "rotation", "velocity", "forces", "mu", "tensions", "line_tension", "excitation", "applied",
    "acceleration", "inertia_global", "matrix", "right", "solution", "J", "Q", "phi", "multipliers", "X", "S",
    "bounds", "s_bounds", "columns", "counts", "no_step", "no_cache", "nu", "system", "points",
])
"""Scratch arrays of :func:`rhs_kernel` and :func:`breakdown_kernel`, allocated once per run
(:func:`new_workspace`) so that a right-hand side allocates nothing. B bodies, n = 6B, m joint
rows: position (B, 3), rotation (B, 3, 3), velocity (B, 6), forces (B, 6, N_SOURCES), mu (n,),
tensions (n_springs,), line_tension (n_lines, 2), excitation, applied, acceleration (n,),
inertia_global (B, 3, 3), matrix (n, n) the mass matrix, then its LU factor; right, solution
(n + m,); J (m, n), Q, phi, multipliers (m,); X (n, m), S (m, m) of the Schur complement
(``dense_solve.schur_solve``); bounds (2, n) int the envelope of the mass matrix's factor
(fixed, set by :func:`new_workspace`), s_bounds (2, m) int that of S
(``dense_solve.lu_envelope``); columns (m, n), counts (m,) int the non-zero columns of J's
rows; no_step (3,) zeros and no_cache (4, n): the ``step_cache`` and ``cache`` arguments of a
direct convolution (never written); nu (n,) the velocities flattened; system (n + m, n + m) of
the pivoted fallback solve; points (2, 3) of the catenary lines. A kernel's results never stay
in it: each call overwrites what it uses, so the kernels may share one."""

N_SOURCES = 6  # hydrostatic, radiation, excitation, connections, damping, user


def pack_model(model: Model, *, kernel_threshold: float = 1e-3, convolution_block: int | None = None) -> ModelArrays:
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
    conv = convolution_arrays(radiation.convolution_kernel, radiation.time_step, threshold=kernel_threshold,
                              reference=radiation.kernel, first_block=convolution_block)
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
        conv=conv, has_convolution=has_convolution,
        **_state_space_arrays(radiation.state_space),
        **dict(zip(LINE_FIELDS, model.catenaries.kernel_arguments())),
        joints=joint_arrays(model.joints),
        contacts=contact_arrays(model),
        work=new_workspace(model.n_bodies, springs.count, model.catenaries.count, model.joints.n_rows,
                           radiation.added_mass_infinite),
    )


def new_workspace(n_bodies: int, n_springs: int, n_lines: int, joint_rows: int,
                  added_mass: np.ndarray) -> Workspace:
    """A :data:`Workspace` for ``n_bodies`` bodies, springs, catenary lines and joint rows; its
    ``bounds`` hold the envelope of the mass matrix's LU factor, fixed by the pattern of
    ``M_rb(S)`` (6 x 6 blocks) and of ``added_mass`` (``dense_solve.structural_envelope``)."""
    b, n, m = n_bodies, 6 * n_bodies, joint_rows
    pattern = (np.asarray(added_mass) != 0.0) | np.kron(np.eye(b, dtype=bool), np.ones((6, 6), dtype=bool))
    bounds = np.zeros((2, n), dtype=np.int64)
    structural_envelope(pattern, bounds)
    return Workspace(
        position=np.zeros((b, 3)), rotation=np.zeros((b, 3, 3)), velocity=np.zeros((b, 6)),
        forces=np.zeros((b, 6, N_SOURCES)), mu=np.zeros(n), tensions=np.zeros(n_springs),
        line_tension=np.zeros((n_lines, 2)), excitation=np.zeros(n), applied=np.zeros(n), acceleration=np.zeros(n),
        inertia_global=np.zeros((b, 3, 3)), matrix=np.zeros((n, n)), right=np.zeros(n + m), solution=np.zeros(n + m),
        J=np.zeros((m, n)), Q=np.zeros(m), phi=np.zeros(m), multipliers=np.zeros(m), X=np.zeros((n, m)),
        S=np.zeros((m, m)), bounds=bounds, s_bounds=np.zeros((2, m), dtype=np.int64),
        columns=np.zeros((m, n), dtype=np.int64), counts=np.zeros(m, dtype=np.int64),
        no_step=np.zeros(3), no_cache=np.zeros((4, n)), nu=np.zeros(n), system=np.zeros((n + m, n + m)),
        points=np.zeros((2, 3)))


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


def history_capacity(model: Model, max_step: float, arrays: ModelArrays) -> int:
    """Rows of the radiation ring buffer for a step limit ``max_step`` [s]
    (``radiation.convolution.history_rows``)."""
    return history_rows(arrays.conv, model.radiation.convolution_kernel.shape[0], max_step)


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


# The kernels that take the whole ModelArrays ``m`` and run at every right-hand side read all
# the fields they need *at the top, before any call, branch or loop*: a field of ``m`` read
# after a call (which may raise, so it ends a basic block), in an ``if`` or in a loop defeats
# numba's reference-count pruning, which then counts every array of ``m`` (about 120) at the
# function's entry and exit: about 1.5 us per call, more than the whole 6-DOF right-hand side
# (measured with benchmarks/profile_rhs.py).
#
# Even then, each namedtuple of arrays read from ``m`` is counted (~0.4 us a call for the joints,
# the contacts, the lines, the convolution). So :func:`rhs_kernel` and :func:`breakdown_kernel`
# (and ``stepping._attempt``, the stages of a step) are compiled without numba's reference
# counting (``_nrt=False``): nothing below them allocates (work arrays in :data:`Workspace`; the
# pivoted fallback solve in place), which numba checks at compile time, and every array they
# touch is owned by the caller for the whole call. Measured: the cuboid's right-hand side
# 5.2 -> 1.6 us, its 3-hour run 4,200 -> 10,300 times real time.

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
    # every field first (see above)
    jt, contacts, excitation, nu, points = m.joints, m.contacts, m.work.excitation, m.work.nu, m.work.points
    hs = (m.hs_stiffness, m.hs_static, m.hs_rest_height)
    ex = (m.excitation_values, m.excitation_derivatives, m.excitation_time_step, m.ramp_duration, m.has_excitation)
    springs = (m.spring_body_a, m.spring_local_a, m.spring_body_b, m.spring_local_b, m.spring_stiffness,
               m.spring_relaxation_length, m.spring_tension_only)
    damping = (m.damping_linear, m.damping_quadratic)
    lines = (m.line_body, m.line_fairlead, m.line_anchor_body, m.line_anchor, m.line_segment_start, m.line_length,
             m.line_weight, m.line_stiffness, m.line_joint_load, m.line_on_seabed, m.line_friction,
             m.line_max_strain, m.line_tolerance, m.line_max_iterations)
    convolution = (m.conv, m.has_convolution)
    connections = forces[:, :, 3]
    forces[:] = 0.0
    accumulate_hydrostatic(hs[0], hs[1], hs[2], position, rotation, forces[:, :, 0])
    _excitation_source(ex[0], ex[1], ex[2], ex[3], ex[4], t, excitation, forces[:, :, 2])
    accumulate_springs(springs[0], springs[1], springs[2], springs[3], springs[4], springs[5], springs[6],
                       position, rotation, connections, tensions)
    if jt.kind.shape[0] > 0:
        accumulate_joint_actuators(jt, position, rotation, velocity, connections)
    if contacts.sides.shape[0] > 0:
        accumulate_contacts(contacts, position, rotation, velocity, connections)
    accumulate_damping(damping[0], damping[1], velocity, forces[:, :, 4])
    _catenary_source(lines, position, rotation, connections, line_tension, line_warm, line_error, points)
    _memory_source(convolution, history, count, step_cache, cache, t, velocity, nu, mu)


@njit(cache=True)
def _excitation_source(values, derivatives, time_step, ramp_duration, has_excitation, t, excitation, out):
    """The ramped wave excitation at t into out (B, 6) [N, N m] (``forces.excitation_grid``);
    excitation (6B,) is a work array."""
    if not has_excitation:
        return
    evaluate_grid(values, derivatives, time_step, t, excitation)
    ramp = smooth_ramp_scalar(t, ramp_duration)
    for b in range(out.shape[0]):
        for i in range(6):
            out[b, i] = ramp * excitation[6 * b + i]


@njit(cache=True)
def _catenary_source(lines, position, rotation, out, line_tension, line_warm, line_error, points):
    """The quasi-static catenary lines' forces added to out (B, 6) (``lines.catenary_force``),
    their fairlead and anchor tensions into line_tension (n_lines, 2); the first line that
    cannot be solved into line_error [line, status]. lines: the ``line_*`` arrays of
    :data:`ModelArrays` in their order."""
    (body, fairlead, anchor_body, anchor, segment_start, length, weight, stiffness, joint_load, on_seabed,
     friction, max_strain, tolerance, max_iterations) = lines
    if length.shape[0] == 0:
        return
    failed, status = accumulate_catenary(
        body, fairlead, anchor_body, anchor, segment_start, length, weight, stiffness, joint_load, on_seabed,
        friction, max_strain, tolerance, max_iterations, position, rotation, out, line_tension[:, 0],
        line_tension[:, 1], line_warm, points)
    if failed >= 0 and line_error[0] < 0:
        line_error[0] = failed
        line_error[1] = status


@njit(cache=True)
def _memory_source(convolution, history, count, step_cache, cache, t, velocity, nu, mu):
    """The convolution's memory force mu (6B,) [N, N m] at t (zero without convolved entries);
    from the step's history cache when step_cache[0] > 0 (``radiation.convolution``).
    convolution: (conv, has_convolution) of :data:`ModelArrays`."""
    conv, has_convolution = convolution
    if not has_convolution:
        mu[:] = 0.0
        return
    for b in range(velocity.shape[0]):          # nu (6B,) work array: velocity flattened
        for i in range(6):
            nu[6 * b + i] = velocity[b, i]
    if step_cache[0] > 0.0:
        memory_integral_cached(conv, history, count, step_cache[1], step_cache[2], cache, t, nu, mu)
    else:
        memory_integral_kernel(conv, history, count, t, nu, mu)


@njit(cache=True)
def _state_space_output(ss_output, ss_c, y, offset, mu):
    """mu += C z for the state-space radiation states z = y[offset:] (offset = 13 B)."""
    for s in range(ss_c.shape[0]):
        mu[ss_output[s]] += ss_c[s] * y[offset + s]


@njit(cache=True)
def mass_matrix_kernel(added_mass, mass, inertia_cog, rotation, matrix, inertia_global):
    """``M_rb(S) + A_inf`` (6B, 6B) into matrix (``EquationsOfMotion.mass_matrix``) and the
    inertia tensors about the CoGs in global axes ``S I S^T`` into inertia_global (B, 3, 3);
    added_mass A_inf (6B, 6B), mass (B,) [kg], inertia_cog (B, 3, 3) [kg m^2] in body axes.
    Element loops, not ``matrix[:] = added_mass``: numba's array assignment cannot rule out
    overlap and costs over a microsecond here."""
    for i in range(added_mass.shape[0]):
        for j in range(added_mass.shape[1]):
            matrix[i, j] = added_mass[i, j]
    for b in range(mass.shape[0]):
        S = rotation[b]
        inertia = inertia_cog[b]
        ig = inertia_global[b]
        for k in range(3):
            for l in range(3):
                acc = 0.0
                for p in range(3):
                    acc += S[k, p] * (inertia[p, 0] * S[l, 0] + inertia[p, 1] * S[l, 1] + inertia[p, 2] * S[l, 2])
                ig[k, l] = acc
        i = 6 * b
        for k in range(3):
            matrix[i + k, i + k] += mass[b]
            for l in range(3):
                matrix[i + 3 + k, i + 3 + l] += ig[k, l]


@njit(cache=True)
def _inertial_right_side(velocity, applied, mu, inertia_global, right):
    """``applied - mu`` plus the gyroscopic moments ``-omega x (S I S^T) omega`` into the first
    6B entries of right [N, N m]."""
    for b in range(velocity.shape[0]):
        o = velocity[b, 3:6]
        ig = inertia_global[b]
        lw0 = ig[0, 0] * o[0] + ig[0, 1] * o[1] + ig[0, 2] * o[2]
        lw1 = ig[1, 0] * o[0] + ig[1, 1] * o[1] + ig[1, 2] * o[2]
        lw2 = ig[2, 0] * o[0] + ig[2, 1] * o[1] + ig[2, 2] * o[2]
        i = 6 * b
        for k in range(6):
            right[i + k] = applied[i + k] - mu[i + k]
        right[i + 3] += -(o[1] * lw2 - o[2] * lw1)
        right[i + 4] += -(o[2] * lw0 - o[0] * lw2)
        right[i + 5] += -(o[0] * lw1 - o[1] * lw0)


@njit(cache=True)
def _constraint_right_side(jt, position, rotation, velocity, J, Q, phi, right):
    """The joints' rows of the augmented system: J (m, n) into J and ``Q - 2 alpha J nu -
    beta^2 phi`` into right[6B:] (Baumgarte's stabilisation, ``EquationsOfMotion._constrained``);
    Q, phi (m,) work arrays."""
    n = J.shape[1]
    joint_terms(jt, position, rotation, velocity, J, Q, phi)
    for r in range(J.shape[0]):
        rate = 0.0
        for k in range(n):
            rate += J[r, k] * velocity[k // 6, k % 6]
        right[n + r] = Q[r] - 2.0 * jt.alpha * rate - jt.beta ** 2 * phi[r]


@njit(cache=True)
def _fallback_solve(added_mass, mass, inertia, rotation, J, right, inertia_global, system, solution):
    """Solve the augmented system ``[M -J^T; J 0] solution = right`` with row pivoting
    (``dense_solve.pivoted_solve``), when the unpivoted factor of :func:`_accelerations` meets a
    pivot that is not positive; the arguments of :func:`mass_matrix_kernel`, system (n + m,
    n + m) a work array. A singular system gives NaN (the integrator then stops: not finite)."""
    n = added_mass.shape[0]
    rows = J.shape[0]
    for i in range(n + rows):
        for j in range(n + rows):
            system[i, j] = 0.0
    mass_matrix_kernel(added_mass, mass, inertia, rotation, system[:n, :n], inertia_global)
    for r in range(rows):
        for k in range(n):
            system[n + r, k] = J[r, k]
            system[k, n + r] = -J[r, k]
    for k in range(n + rows):
        solution[k] = right[k]
    if not pivoted_solve(system, solution):
        for k in range(n + rows):
            solution[k] = np.nan


@njit(cache=True)
def _accelerations(m, position, rotation, velocity, applied, mu, acceleration, J, multipliers):
    """Solve (M_rb(S) + A_inf) nu' = applied + gyroscopic - mu; applied (n,). With joints the
    augmented system of ``EquationsOfMotion._constrained`` (Baumgarte's stabilisation), with the
    constraint Jacobian into J (m, n) and the multipliers lambda into multipliers (m,).
    ``M`` is factored in place by LU (``dense_solve``), the joints by the Schur complement;
    :func:`_fallback_solve` (row pivoting) only if a pivot is not positive."""
    w, jt, added_mass, mass, inertia = m.work, m.joints, m.added_mass, m.mass, m.inertia
    matrix, right, solution, inertia_global, Q, phi, X, S = w.matrix, w.right, w.solution, w.inertia_global, w.Q, \
        w.phi, w.X, w.S
    bounds, s_bounds, columns, counts, system = w.bounds, w.s_bounds, w.columns, w.counts, w.system
    n = 6 * m.n_bodies
    rows = multipliers.shape[0]
    mass_matrix_kernel(added_mass, mass, inertia, rotation, matrix, inertia_global)
    _inertial_right_side(velocity, applied, mu, inertia_global, right)
    if rows > 0:
        _constraint_right_side(jt, position, rotation, velocity, J, Q, phi, right)
    solved = lu_factor(matrix)
    if solved and rows == 0:
        for k in range(n):
            acceleration[k] = right[k]
        lu_solve(matrix, bounds, acceleration)
        return
    if solved:
        solved = schur_solve(matrix, bounds, J, right, X, S, s_bounds, columns, counts, solution)
    if not solved:
        _fallback_solve(added_mass, mass, inertia, rotation, J, right, inertia_global, system, solution)
    for k in range(n):
        acceleration[k] = solution[k]
    for r in range(rows):
        multipliers[r] = solution[n + r]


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
    mass_matrix_kernel(m.added_mass, m.mass, m.inertia, rotation, weight, np.empty((b_count, 3, 3)))
    project_kernel(m.joints, b_count, y, weight, before)


NO_CACHE = np.zeros(3)
"""``step_cache`` argument meaning: convolve directly (no per-step history cache)."""


@njit(cache=True, _nrt=False)
def rhs_kernel(t, y, m, history, count, user, dy, step_cache, cache, line_warm, line_error):
    """Compiled right-hand side ``dy = f(t, y)``; ``user`` (B, 6) is an extra applied force
    (zeros on the compiled path, the user hook's value on the slow path); ``step_cache`` and
    ``cache`` as in :func:`_sources` (pass ``NO_CACHE`` and any (4, n) array to convolve
    directly); ``line_warm`` (n_lines, 2) is the catenary lines' warm start (updated) and
    ``line_error`` [line, status] records the first line that could not be solved (-1: none)."""
    b_count = m.n_bodies
    n = 6 * b_count
    w = m.work
    position, rotation, velocity, forces, mu = w.position, w.rotation, w.velocity, w.forces, w.mu
    tensions, line_tension, applied, acceleration, J, multipliers = (w.tensions, w.line_tension, w.applied,
                                                                     w.acceleration, w.J, w.multipliers)
    ss = (m.ss_diagonal, m.ss_partner, m.ss_coupling, m.ss_input, m.ss_gain, m.ss_output, m.ss_c)
    _kinematics(m, y, position, rotation, velocity)
    _sources(m, t, position, rotation, velocity, history, count, step_cache, cache, forces, mu, tensions,
             line_warm, line_error, line_tension)
    _state_space_output(ss[5], ss[6], y, 13 * b_count, mu)
    for b in range(b_count):
        for i in range(6):
            applied[6 * b + i] = (forces[b, i, 0] + forces[b, i, 2] + forces[b, i, 3] + forces[b, i, 4]
                                  + user[b, i])
    _accelerations(m, position, rotation, velocity, applied, mu, acceleration, J, multipliers)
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
    _state_space_derivative(ss[0], ss[1], ss[2], ss[3], ss[4], y, b_count, dy)


@njit(cache=True)
def _state_space_derivative(diagonal, partner, coupling, state_input, gain, y, b_count, dy):
    """z_s' = diagonal_s z_s + coupling_s z_partner(s) + gain_s nu_input(s) into dy[13 B:] for
    the state-space radiation states z = y[13 B:] (``_state_space_arrays``)."""
    offset = 13 * b_count
    for s in range(diagonal.shape[0]):
        dy[offset + s] = (diagonal[s] * y[offset + s] + coupling[s] * y[offset + partner[s]]
                          + gain[s] * y[7 * b_count + state_input[s]])


@njit(cache=True, _nrt=False)
def breakdown_kernel(t, y, m, history, count, user, forces, tensions, line_warm, line_error, line_tension,
                     reactions):
    """Forces by source (B, 6, N_SOURCES), spring tensions and the joint reactions (n_joints, 6)
    [N, N m] at (t, y), as ``EquationsOfMotion.force_breakdown(..., reactions=True)``: the
    radiation source is ``-A_inf nu' - mu``."""
    b_count = m.n_bodies
    n = 6 * b_count
    w, jt, added_mass, ss_output, ss_c = m.work, m.joints, m.added_mass, m.ss_output, m.ss_c
    position, rotation, velocity, mu, applied, acceleration = w.position, w.rotation, w.velocity, w.mu, w.applied, \
        w.acceleration
    no_step, no_cache, J, multipliers = w.no_step, w.no_cache, w.J, w.multipliers
    _kinematics(m, y, position, rotation, velocity)
    _sources(m, t, position, rotation, velocity, history, count, no_step, no_cache, forces, mu, tensions,
             line_warm, line_error, line_tension)
    _state_space_output(ss_output, ss_c, y, 13 * b_count, mu)
    for b in range(b_count):
        for i in range(6):
            forces[b, i, 5] = user[b, i]
            applied[6 * b + i] = forces[b, i, 0] + forces[b, i, 2] + forces[b, i, 3] + forces[b, i, 4] + user[b, i]
    _accelerations(m, position, rotation, velocity, applied, mu, acceleration, J, multipliers)
    joint_reactions(jt, rotation, J, multipliers, reactions)
    for b in range(b_count):
        for i in range(6):
            k = 6 * b + i
            acc = 0.0
            for j in range(n):
                acc += added_mass[k, j] * acceleration[j]
            forces[b, i, 1] = -acc - mu[k]
