"""The equations of motion compiled with numba: the same right-hand side as
:class:`~flotilla.dynamics.equations.EquationsOfMotion` (the reference), over arrays.

Two records cross into the compiled functions, as MuJoCo's ``mjModel`` and ``mjData``:

- :data:`CompiledModel` (:func:`pack_model`): the immutable model, one namedtuple per concept:
  ``bodies`` (:data:`BodyArrays`), ``forces`` (``dynamics.registry.ForceArrays``: one record
  per registered force kind, packed by that kind's module), ``joints``
  (``constraints.joint_kernels.JointArrays``, also ``forces.joints``) and ``radiation``
  (:data:`RadiationArrays`: the convolution's ``radiation.convolution.ConvolutionArrays`` and
  the state-space realisation's :data:`StateSpaceArrays`). Options become arrays and flags;
  no Python object crosses the boundary.
- :data:`RunState` (:func:`new_run_state`): everything a run changes: the kernels' work arrays
  (:data:`Workspace`), each force kind's state (``dynamics.registry.ForceStates``: spring
  tensions, hawsers' ``broken`` flags, catenary warm starts and the first line error, ...), the
  radiation history and its count, the step's history cache, the events
  (``dynamics.contacts.EventState``), the user force, the state y and f(t, y), the clock,
  counters and the step work arrays (``dynamics.stepping.StepWork``).

Every force comes from its kind's compiled kernel (``dynamics.registry.accumulate_forces``),
written once beside its numpy reference. With joints :func:`_accelerations` solves the augmented
system of ``EquationsOfMotion._constrained`` and :func:`project_model` / :func:`project_kernel`
are the compiled ``EquationsOfMotion.project``. The state vector's layout is
``kinematics.StateLayout``: positions (3B), quaternions (4B), velocities (6B), then the
state-space radiation states.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

from ..conventions import quaternion_matrix
from ..jit import inner_kernel
from ..constraints.joint_kernels import JointState, joint_reactions, joint_terms, rotate_quaternion, split_norms_kernel
from .contacts import new_event_state
from .dense_solve import lu_factor, lu_solve, pivoted_solve, schur_solve, structural_envelope
from .registry import N_SOURCES, RADIATION, SPLASH_ZONE, USER, accumulate_forces, new_force_states, pack_forces
from ..forces.splash_zone import add_added_mass, add_added_mass_reaction
from .tilt import watched_bodies
from ..inertia import mass_matrix_kernel
from ..kinematics import StateLayout
from ..record_reference import RecordReference
from ..radiation.convolution import (convolution_arrays, convolution_state, history_rows, memory_integral_cached,
                                     memory_integral_kernel)

BodyArrays = namedtuple("BodyArrays", ["mass", "inertia", "added_mass", "watched"])
"""The bodies in the compiled model: ``mass`` (B,) [kg], ``inertia`` (B, 3, 3) [kg m^2] about
the CoGs in body axes, ``added_mass`` A_inf (6B, 6B) [kg, kg m, kg m^2] (global axes, at rest),
``watched`` (B,) bool the bodies whose tilt is checked (``dynamics.tilt``)."""

StateSpaceArrays = namedtuple("StateSpaceArrays", ["diagonal", "partner", "coupling", "input", "gain", "output",
                                                   "c"])
"""The state-space radiation realisation, one entry per state s (empty without one):
``z_s' = diagonal_s z_s + coupling_s z_partner(s) + gain_s nu_input(s)``,
``mu_output(s) += c_s z_s``; diagonal, coupling, gain, c (S,) float, partner, input, output
(S,) int."""

RadiationArrays = namedtuple("RadiationArrays", ["convolution", "has_convolution", "state_space"])
"""The radiation memory in the compiled model: ``convolution``
(``radiation.convolution.ConvolutionArrays``), ``has_convolution`` (False: no entry is
convolved), ``state_space`` (:data:`StateSpaceArrays`)."""

FROM_STEP_CACHE = np.True_
"""``cached`` argument of :func:`rhs_kernel` inside a step: the convolution may use the step's
history cache. Numpy booleans, not Python's ``True``/``False``: numba compiles a callee once per
*literal* argument value, and a literal flag would compile the whole right-hand side three times."""
CONVOLVE_DIRECTLY = np.False_
"""``cached`` argument of :func:`rhs_kernel` outside a step (see :data:`FROM_STEP_CACHE`)."""

CompiledModel = namedtuple("CompiledModel", ["n_bodies", "bodies", "forces", "joints", "radiation"])
"""The immutable compiled model (module docstring; :func:`pack_model`)."""

Workspace = namedtuple("Workspace", [
    "position", "rotation", "velocity", "forces", "mu", "applied", "acceleration", "inertia_global", "matrix",
    "right", "solution", "J", "Q", "phi", "multipliers", "X", "S", "bounds", "s_bounds", "columns", "counts", "nu",
    "system",
])
"""Scratch arrays of :func:`rhs_kernel` and :func:`breakdown_kernel`, allocated once per run
(:func:`new_workspace`) so that a right-hand side allocates nothing. B bodies, n = 6B, m joint
rows: position (B, 3) [m], rotation (B, 3, 3), velocity (B, 6) [m/s, rad/s], forces
(B, 6, N_SOURCES) [N, N m], mu (n,) [N, N m] the radiation memory, applied, acceleration (n,),
inertia_global (B, 3, 3) [kg m^2], matrix (n, n) the mass matrix, then its LU factor; right,
solution (n + m,); J (m, n), Q, phi, multipliers (m,); X (n, m), S (m, m) of the Schur
complement (``dense_solve.schur_solve``); bounds (2, n) int the envelope of the mass matrix's
factor (fixed, set by :func:`new_workspace`), s_bounds (2, m) int that of S
(``dense_solve.lu_envelope``); columns (m, n), counts (m,) int the non-zero columns of J's rows;
nu (n,) the velocities flattened; system (n + m, n + m) of the pivoted fallback solve. A
kernel's results never stay in it: each call overwrites what it uses."""

RunState = namedtuple("RunState", [
    "work", "forces", "memory", "step_cache", "history_cache", "events", "user", "y", "f", "clock",
    "counters", "bad_body", "joint_violation", "step",
])
"""The mutable state of one compiled run (:func:`new_run_state`): ``work`` (:data:`Workspace`),
``forces`` (``dynamics.registry.ForceStates``), ``memory`` the radiation convolution's
``radiation.convolution.ConvolutionState`` (the ring buffer of velocities ``history``, its
``count``, the far part's rings), ``step_cache`` (3,) = [use, t0, h] and ``history_cache`` (4, 6B):
the convolution's stored-history part for the current step [t0, t0 + h], used when use > 0;
``events`` (``dynamics.contacts.EventState``), ``user`` (B, 6) [N, N m] an extra applied force
(zeros on the compiled path), ``y``, ``f`` (n_y,) the state and f(t, y), ``clock`` (2,) [t, h]
[s], ``counters`` (4,) int [steps, rejected steps, rhs evaluations, next output index],
``bad_body`` (1,) int the body of a failure (-1: none), ``joint_violation`` (2,) [m, rad] the
largest violation before a projection, ``step`` (``dynamics.stepping.StepWork``) the stepping
loop's work arrays (None-free: empty when no loop runs)."""


def pack_model(model, *, kernel_threshold: float = 1e-3, convolution_block: int | None = None) -> CompiledModel:
    """The :data:`CompiledModel` of ``model`` (a :class:`~flotilla.model.model.Model`).

    The excitation is interpolated on a uniform grid covering the duration
    (``forces.excitation_grid``), held a window at a time in the run state (:func:`new_run_state`
    synthesises its first blocks, the engine the next ones); convolution kernels keep the entries
    above ``kernel_threshold`` (relative to ``sqrt(peak_kk peak_jj)``; 0 keeps every non-zero
    entry).
    """
    radiation = model.radiation
    conv = convolution_arrays(radiation.convolution_kernel, radiation.time_step, threshold=kernel_threshold,
                              reference=radiation.kernel, first_block=convolution_block)
    f8 = lambda a: np.ascontiguousarray(a, dtype=np.float64)  # noqa: E731
    forces = pack_forces(model)
    bodies = BodyArrays(mass=f8(model.mass), inertia=f8(model.inertia), added_mass=f8(radiation.added_mass_infinite),
                        watched=watched_bodies(model))
    radiation_arrays = RadiationArrays(convolution=conv, has_convolution=bool(np.any(radiation.convolution_kernel)),
                                       state_space=_state_space_arrays(radiation.state_space))
    return CompiledModel(n_bodies=model.n_bodies, bodies=bodies, forces=RecordReference(forces),
                         joints=RecordReference(forces.joints), radiation=RecordReference(radiation_arrays))


def new_run_state(model, compiled: CompiledModel, y: np.ndarray, *, max_step: float, step=None) -> RunState:
    """A fresh :data:`RunState` for a run of ``model`` (its :data:`CompiledModel` ``compiled``)
    from the state ``y`` (copied): a radiation history holding y's velocities
    (``radiation.convolution.restart_far_field`` is the caller's, once the history is final),
    the events' sides of y, a ring buffer for steps up to ``max_step`` [s]; ``step``: the
    stepping loop's work arrays (``dynamics.stepping.new_step_work``; an empty one if None)."""
    layout = StateLayout(model.n_bodies, model.radiation.n_states)
    n, b = model.n_dofs, model.n_bodies
    y = np.array(y, dtype=float)
    history = np.zeros((history_capacity(model, max_step, compiled), n))
    history[0] = y[layout.velocity]
    forces = new_force_states(model)
    if step is None:
        from .stepping import new_step_work
        step = new_step_work(0, y.shape[0])
    return RunState(
        work=RecordReference(new_workspace(b, model.joints.n_rows, model.radiation.added_mass_infinite)),
        forces=RecordReference(forces), memory=convolution_state(compiled.radiation.convolution, history, np.ones(1, dtype=np.int64)),
        step_cache=np.zeros(3),
        history_cache=np.zeros((4, n)),
        events=RecordReference(new_event_state(model, layout.kinematics(y), forces.hawsers.broken)),
        user=np.zeros((b, 6)), y=y, f=np.zeros_like(y), clock=np.zeros(2), counters=np.zeros(4, dtype=np.int64),
        bad_body=np.array([-1], dtype=np.int64), joint_violation=np.zeros(2), step=RecordReference(step))


def new_workspace(n_bodies: int, joint_rows: int, added_mass: np.ndarray) -> Workspace:
    """A :data:`Workspace` for ``n_bodies`` bodies and joint rows; its ``bounds`` hold the
    envelope of the mass matrix's LU factor, fixed by the pattern of ``M_rb(S)`` (6 x 6 blocks)
    and of ``added_mass`` (``dense_solve.structural_envelope``)."""
    b, n, m = n_bodies, 6 * n_bodies, joint_rows
    pattern = (np.asarray(added_mass) != 0.0) | np.kron(np.eye(b, dtype=bool), np.ones((6, 6), dtype=bool))
    bounds = np.zeros((2, n), dtype=np.int64)
    structural_envelope(pattern, bounds)
    return Workspace(
        position=np.zeros((b, 3)), rotation=np.zeros((b, 3, 3)), velocity=np.zeros((b, 6)),
        forces=np.zeros((b, 6, N_SOURCES)), mu=np.zeros(n), applied=np.zeros(n), acceleration=np.zeros(n),
        inertia_global=np.zeros((b, 3, 3)), matrix=np.zeros((n, n)), right=np.zeros(n + m), solution=np.zeros(n + m),
        J=np.zeros((m, n)), Q=np.zeros(m), phi=np.zeros(m), multipliers=np.zeros(m), X=np.zeros((n, m)),
        S=np.zeros((m, m)), bounds=bounds, s_bounds=np.zeros((2, m), dtype=np.int64),
        columns=np.zeros((m, n), dtype=np.int64), counts=np.zeros(m, dtype=np.int64), nu=np.zeros(n),
        system=np.zeros((n + m, n + m)))


def _state_space_arrays(system) -> StateSpaceArrays:
    """The :data:`StateSpaceArrays` of a state-space radiation model (empty when there is none)."""
    if system is None:
        empty_f, empty_i = np.zeros(0), np.zeros(0, dtype=np.int64)
        return StateSpaceArrays(diagonal=empty_f, partner=empty_i, coupling=empty_f, input=empty_i, gain=empty_f,
                                output=empty_i, c=empty_f)
    f8 = lambda a: np.ascontiguousarray(a, dtype=np.float64)  # noqa: E731
    i8 = lambda a: np.ascontiguousarray(a, dtype=np.int64)  # noqa: E731
    return StateSpaceArrays(diagonal=f8(system.state_diagonal), partner=i8(system.state_partner),
                            coupling=f8(system.state_coupling), input=i8(system.state_input),
                            gain=f8(system.state_gain), output=i8(system.state_output), c=f8(system.state_c))


def history_capacity(model, max_step: float, compiled: CompiledModel) -> int:
    """Rows of the radiation ring buffer for a step limit ``max_step`` [s]
    (``radiation.convolution.history_rows``)."""
    return history_rows(compiled.radiation.convolution, model.radiation.convolution_kernel.shape[0], max_step)


# The kernels that take the whole CompiledModel ``m`` or RunState ``s`` and run at every
# right-hand side read all the fields they need *at the top, before any call, branch or loop*:
# a field read after a call (which may raise, so it ends a basic block), in an ``if`` or in a
# loop defeats numba's reference-count pruning, which then counts every array of the record
# (over a hundred) at the function's entry and exit, a cost larger than the whole 6-DOF
# right-hand side (benchmarks/profile_rhs.py; figures in benchmarks/results.md).
#
# Even then, each namedtuple of arrays read from a record is counted. So :func:`rhs_kernel` and
# :func:`breakdown_kernel` (and ``stepping._attempt``, the stages of a step) are compiled
# without numba's reference counting (``_nrt=False``): nothing below them allocates (work
# arrays in :data:`Workspace` and the force kinds' states; the pivoted fallback solve in
# place), which numba checks when it compiles them (from an empty cache: a cached callee
# hides an allocation), and every array they touch is owned by the caller for the whole call.

@njit(cache=True)
def _kinematics(b_count, y, position, rotation, velocity):
    """Positions (B, 3) [m], rotations (B, 3, 3) and velocities (B, 6) of the state y."""
    for b in range(b_count):
        for i in range(3):
            position[b, i] = y[3 * b + i]
        quaternion_matrix(y[3 * b_count + 4 * b:3 * b_count + 4 * b + 4], rotation[b])
        for i in range(6):
            velocity[b, i] = y[7 * b_count + 6 * b + i]


@inner_kernel
def _sources(m, s, t, position, rotation, velocity, cached, forces):
    """Each force source into forces (B, 6, N_SOURCES) except radiation and the user force
    (``dynamics.registry.accumulate_forces``); the radiation memory into ``s.work.mu`` (6B,);
    with ``cached`` the convolution's stored-history part comes from the step's history cache
    when ``s.step_cache[0] > 0`` (``radiation.convolution``)."""
    # every field first (see above)
    arrays, states, radiation, w = m.forces, s.forces, m.radiation, s.work
    memory, step_cache, cache, nu, mu = s.memory, s.step_cache, s.history_cache, w.nu, w.mu
    conv, has_convolution = radiation.convolution, radiation.has_convolution
    forces[:] = 0.0
    accumulate_forces(arrays, states, t, position, rotation, velocity, forces)
    _memory_source(conv, has_convolution, memory, step_cache, cache, t, velocity, cached, nu, mu)


@inner_kernel
def _memory_source(conv, has_convolution, memory, step_cache, cache, t, velocity, cached, nu, mu):
    """The convolution's memory force mu (6B,) [N, N m] at t (zero without convolved entries);
    from the step's history cache (4, 6B) when ``cached`` and step_cache[0] > 0
    (``radiation.convolution``); nu (6B,) work array."""
    if not has_convolution:
        mu[:] = 0.0
        return
    for b in range(velocity.shape[0]):          # nu (6B,) work array: velocity flattened
        for i in range(6):
            nu[6 * b + i] = velocity[b, i]
    if cached and step_cache[0] > 0.0:
        memory_integral_cached(conv, memory, step_cache[1], step_cache[2], cache, t, nu, mu)
    else:
        memory_integral_kernel(conv, memory, t, nu, mu)


@njit(cache=True)
def _state_space_output(ss, y, offset, mu):
    """mu += C z for the state-space radiation states z = y[offset:] (offset = 13 B)."""
    output, c = ss.output, ss.c
    for k in range(c.shape[0]):
        mu[output[k]] += c[k] * y[offset + k]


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
def _constraint_right_side(jt, work, position, rotation, velocity, J, Q, phi, right):
    """The joints' rows of the augmented system: J (m, n) into J and ``Q - 2 alpha J nu -
    beta^2 phi`` into right[6B:] (Baumgarte's stabilisation, ``EquationsOfMotion._constrained``);
    Q, phi (m,) work arrays, work the joints' ``JointState``."""
    n = J.shape[1]
    joint_terms(jt, work, position, rotation, velocity, J, Q, phi)
    for r in range(J.shape[0]):
        rate = 0.0
        for k in range(n):
            rate += J[r, k] * velocity[k // 6, k % 6]
        right[n + r] = Q[r] - 2.0 * jt.alpha * rate - jt.beta ** 2 * phi[r]


@njit(cache=True)
def _fallback_solve(added_mass, mass, inertia, rotation, J, right, inertia_global, system, solution, splash_arrays,
                    splash_state):
    """Solve the augmented system ``[M -J^T; J 0] solution = right`` with row pivoting
    (``dense_solve.pivoted_solve``), when the unpivoted factor of :func:`_accelerations` meets a
    pivot that is not positive; the arguments of :func:`mass_matrix_kernel`, system (n + m,
    n + m) a work array, the splash-zone loads' arrays and state (their added mass,
    ``forces.splash_zone.add_added_mass``). A singular system gives NaN (the integrator then stops: not finite)."""
    n = added_mass.shape[0]
    rows = J.shape[0]
    for i in range(n + rows):
        for j in range(n + rows):
            system[i, j] = 0.0
    mass_matrix_kernel(added_mass, mass, inertia, rotation, system[:n, :n], inertia_global)
    add_added_mass(splash_arrays, splash_state, system[:n, :n])
    for r in range(rows):
        for k in range(n):
            system[n + r, k] = J[r, k]
            system[k, n + r] = -J[r, k]
    for k in range(n + rows):
        solution[k] = right[k]
    if not pivoted_solve(system, solution):
        for k in range(n + rows):
            solution[k] = np.nan


@inner_kernel
def _accelerations(m, s, position, rotation, velocity, applied, mu):
    """Solve (M_rb(S) + A_inf) nu' = applied + gyroscopic - mu into ``w.acceleration`` (6B,);
    applied (n,). With joints the augmented system of ``EquationsOfMotion._constrained``
    (Baumgarte's stabilisation), with the constraint Jacobian into w.J (m, n) and the
    multipliers lambda into w.multipliers (m,). ``M`` is factored in place by LU
    (``dense_solve``), the joints by the Schur complement; :func:`_fallback_solve` (row
    pivoting) only if a pivot is not positive; s the :data:`RunState` (work arrays)."""
    jt, bodies, w, joint_work = m.joints, m.bodies, s.work, s.forces.joints
    added_mass, mass, inertia = bodies.added_mass, bodies.mass, bodies.inertia
    acceleration, J, multipliers = w.acceleration, w.J, w.multipliers
    matrix, right, solution, inertia_global, Q, phi, X, S = w.matrix, w.right, w.solution, w.inertia_global, w.Q, \
        w.phi, w.X, w.S
    bounds, s_bounds, columns, counts, system = w.bounds, w.s_bounds, w.columns, w.counts, w.system
    splash_arrays, splash_state = m.forces.splash_zone, s.forces.splash_zone
    n = 6 * m.n_bodies
    rows = multipliers.shape[0]
    mass_matrix_kernel(added_mass, mass, inertia, rotation, matrix, inertia_global)
    add_added_mass(splash_arrays, splash_state, matrix)       # the splash-zone loads' A33 (forces.splash_zone)
    _inertial_right_side(velocity, applied, mu, inertia_global, right)
    if rows > 0:
        _constraint_right_side(jt, joint_work, position, rotation, velocity, J, Q, phi, right)
    solved = lu_factor(matrix)
    if solved and rows == 0:
        for k in range(n):
            acceleration[k] = right[k]
        lu_solve(matrix, bounds, acceleration)
        return
    if solved:
        solved = schur_solve(matrix, bounds, J, right, X, S, s_bounds, columns, counts, solution)
    if not solved:
        _fallback_solve(added_mass, mass, inertia, rotation, J, right, inertia_global, system, solution, splash_arrays,
                        splash_state)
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
    work = JointState(np.zeros((14, 3)), np.zeros(6))
    have_x = False
    for iteration in range(max_iterations):
        for b in range(b_count):
            for i in range(3):
                position[b, i] = y[3 * b + i]
            quaternion_matrix(y[3 * b_count + 4 * b:3 * b_count + 4 * b + 4], rotation[b])
        joint_terms(jt, work, position, rotation, velocity, J, Q, phi)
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


@inner_kernel
def project_model(m, y, before):
    """``EquationsOfMotion.project`` after the normalisation: y (normalised quaternions) moved
    onto the joints in place, mass-weighted with ``M_rb(S) + A_inf`` at y; before (2,) the
    violation [m, rad] before (zeros without joints)."""
    b_count, bodies, jt = m.n_bodies, m.bodies, m.joints
    if jt.offsets[-1] == 0:
        before[:] = 0.0
        return
    rotation = np.empty((b_count, 3, 3))
    for b in range(b_count):
        quaternion_matrix(y[3 * b_count + 4 * b:3 * b_count + 4 * b + 4], rotation[b])
    weight = np.empty((6 * b_count, 6 * b_count))
    mass_matrix_kernel(bodies.added_mass, bodies.mass, bodies.inertia, rotation, weight, np.empty((b_count, 3, 3)))
    project_kernel(jt, b_count, y, weight, before)


@njit(cache=True)
def _applied(forces, user, applied):
    """applied (6B,) = the sum of the applied sources of forces (B, 6, N_SOURCES) (all but the
    radiation) with the user force (B, 6) [N, N m], which is also stored as the user source."""
    for b in range(user.shape[0]):
        for i in range(6):
            forces[b, i, USER] = user[b, i]
            total = 0.0
            for source in range(forces.shape[2]):
                if source != RADIATION:
                    total += forces[b, i, source]
            applied[6 * b + i] = total


@njit(cache=True, _nrt=False)
def rhs_kernel(t, y, m, s, dy, cached):
    """Compiled right-hand side ``dy = f(t, y)`` of the compiled model m with the run state s
    (:data:`RunState`; ``s.user`` (B, 6) is an extra applied force, zeros on the compiled path);
    with ``cached`` the convolution may use the step's history cache (``s.step_cache``; False:
    convolve directly). The catenary lines' warm start is updated and their first failure
    recorded in ``s.forces.catenary.error`` [line, status] (-1: none)."""
    b_count = m.n_bodies
    n = 6 * b_count
    ss, w, user = m.radiation.state_space, s.work, s.user
    position, rotation, velocity, forces, mu = w.position, w.rotation, w.velocity, w.forces, w.mu
    applied, acceleration = w.applied, w.acceleration
    _kinematics(b_count, y, position, rotation, velocity)
    _sources(m, s, t, position, rotation, velocity, cached, forces)
    _state_space_output(ss, y, 13 * b_count, mu)
    _applied(forces, user, applied)
    _accelerations(m, s, position, rotation, velocity, applied, mu)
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
    _state_space_derivative(ss, y, b_count, dy)


@njit(cache=True)
def _state_space_derivative(ss, y, b_count, dy):
    """z_s' = diagonal_s z_s + coupling_s z_partner(s) + gain_s nu_input(s) into dy[13 B:] for
    the state-space radiation states z = y[13 B:] (:data:`StateSpaceArrays`)."""
    diagonal, partner, coupling, state_input, gain = ss.diagonal, ss.partner, ss.coupling, ss.input, ss.gain
    offset = 13 * b_count
    for k in range(diagonal.shape[0]):
        dy[offset + k] = (diagonal[k] * y[offset + k] + coupling[k] * y[offset + partner[k]]
                          + gain[k] * y[7 * b_count + state_input[k]])


@njit(cache=True, _nrt=False)
def breakdown_kernel(t, y, m, s, forces, tensions, line_tension, reactions):
    """Forces by source into forces (B, 6, N_SOURCES), the spring tensions into tensions
    (n_springs,), the catenary lines' fairlead and anchor tensions into line_tension
    (n_lines, 2) [N] and the joint reactions into reactions (n_joints, 6) [N, N m] at (t, y),
    as ``EquationsOfMotion.force_breakdown(..., reactions=True)``: the radiation source is
    ``-A_inf nu' - mu`` (the convolution direct, not from the step's cache)."""
    b_count = m.n_bodies
    n = 6 * b_count
    w, jt, ss, user = s.work, m.joints, m.radiation.state_space, s.user
    added_mass = m.bodies.added_mass
    spring_tensions, catenary_tension = s.forces.springs.tensions, s.forces.catenary.tension
    position, rotation, velocity, mu, applied, acceleration = w.position, w.rotation, w.velocity, w.mu, w.applied, \
        w.acceleration
    J, multipliers = w.J, w.multipliers
    splash_arrays, splash_state = m.forces.splash_zone, s.forces.splash_zone
    _kinematics(b_count, y, position, rotation, velocity)
    _sources(m, s, t, position, rotation, velocity, CONVOLVE_DIRECTLY, forces)
    _state_space_output(ss, y, 13 * b_count, mu)
    _applied(forces, user, applied)
    _accelerations(m, s, position, rotation, velocity, applied, mu)
    joint_reactions(jt, s.forces.joints, rotation, J, multipliers, reactions)
    for b in range(b_count):
        for i in range(6):
            k = 6 * b + i
            acc = 0.0
            for j in range(n):
                acc += added_mass[k, j] * acceleration[j]
            forces[b, i, RADIATION] = -acc - mu[k]
    add_added_mass_reaction(splash_arrays, splash_state, acceleration, forces[:, :, SPLASH_ZONE])
    for k in range(tensions.shape[0]):
        tensions[k] = spring_tensions[k]
    for k in range(line_tension.shape[0]):
        line_tension[k, 0] = catenary_tension[k, 0]
        line_tension[k, 1] = catenary_tension[k, 1]
