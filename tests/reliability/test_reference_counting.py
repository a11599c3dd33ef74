"""The compiled kernels give the same numbers without numba's private ``_nrt=False`` option.

The right-hand side, the force breakdown and the stages of a step are compiled without numba's
reference counting (``_nrt=False``, ``dynamics.compiled``), an option numba does not document
and may drop (pyproject.toml bounds numba's version for it); the kernels they call inherit it
when numba compiles them for the engine. Reference counting only manages the arrays' memory, so
dropping the option must change no number. Recompiling the engine both ways takes many minutes
(the right-hand side alone over a minute each way); instead a representative set of the kernels
that do the numbers under it (a force kind and the point loads it applies, the joints' rows and
reactions, the excitation's window, the radiation convolution, the mass matrix and the dense
solves) has each its Python function compiled afresh twice, with ``_nrt=False`` (as in the
engine) and with ``_nrt=True`` (each compiles its own body; the kernels it calls are shared),
and both are called on the same random inputs: every output (the return value and every array
written in place) must be equal bit for bit. The ``_nrt=False`` compile also refuses an
allocation in the kernel's own body, which a cached callee would hide in the engine
(docs/architecture.md).

Reference: the same kernel compiled with reference counting; tolerance 0."""

from __future__ import annotations

import numpy as np
from numba import njit

from flotilla.constraints import joint_kernels
from flotilla.constraints.joints import FIXED, HINGE, PRISMATIC, JointModel, frame_of_axis
from flotilla.dynamics import dense_solve
from flotilla.forces import excitation_grid, point_loads, springs
from flotilla.inertia import mass_matrix_kernel
from flotilla.radiation import convolution
from flotilla.record_reference import RecordReference



def _twins(kernel):
    """The kernel's Python function compiled afresh without and with reference counting."""
    function = kernel.py_func
    return njit(_nrt=False)(function), njit(_nrt=True)(function)


def _assert_same_outputs(kernel, inputs, trials: int = 3):
    """``kernel`` compiled both ways on ``inputs(rng)`` (a list of arguments, made again for each
    twin from the same seed): equal returns and equal arrays after the call, bit for bit."""
    without, with_counting = _twins(kernel)
    for trial in range(trials):
        first, second = inputs(np.random.default_rng(trial)), inputs(np.random.default_rng(trial))
        returned = without(*first), with_counting(*second)
        np.testing.assert_array_equal(np.asarray(returned[0]), np.asarray(returned[1]))
        for a, b in zip(_arrays(first), _arrays(second)):
            np.testing.assert_array_equal(a, b)


def _arrays(arguments):
    """Every array in ``arguments`` (records and references walked)."""
    for argument in arguments:
        if isinstance(argument, RecordReference):
            yield from _arrays([argument.value])
        elif isinstance(argument, np.ndarray):
            yield argument
        elif isinstance(argument, tuple):
            yield from _arrays(argument)


def _joints() -> JointModel:
    rest = np.array([[0.0, 0.0, 2.87], [52.56, 0.0, 1.68], [105.12, 3.0, 1.9]])
    specs = [(HINGE, 0, 1, [26.28, 0.0, 6.02], [0.0, 1.0, 0.0], 2e8, 3e7),
             (FIXED, -1, 2, [120.0, 3.0, 5.0], [1.0, 0.0, 0.0], 0.0, 0.0),
             (PRISMATIC, 1, 2, [78.8, 1.5, 6.0], [0.3, 1.0, -0.2], 1e7, 2e6)]
    local_a = [np.asarray(p) if a < 0 else np.asarray(p) - rest[a] for _, a, _, p, _, _, _ in specs]
    frames = np.array([frame_of_axis(axis) if kind in (HINGE, PRISMATIC) else np.eye(3)
                       for kind, _, _, _, axis, _, _ in specs])
    return JointModel(names=("h", "f", "p"), kind=np.array([s[0] for s in specs]),
                      body_a=np.array([s[1] for s in specs]), body_b=np.array([s[2] for s in specs]),
                      local_a=np.array(local_a), local_b=np.array([np.asarray(s[3]) - rest[s[2]] for s in specs]),
                      frame_a=frames, frame_b=frames, stiffness=np.array([s[5] for s in specs]),
                      damping=np.array([s[6] for s in specs]), baumgarte_alpha=0.3, baumgarte_beta=0.3)


def _body_kinematics(rng, n_bodies):
    from flotilla.conventions import quaternion_to_matrix
    q = np.hstack([np.ones((n_bodies, 1)), 0.3 * rng.normal(size=(n_bodies, 3))])
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return (np.ascontiguousarray(rng.normal(scale=50.0, size=(n_bodies, 3))), quaternion_to_matrix(q),
            np.ascontiguousarray(rng.normal(size=(n_bodies, 6))))


def test_joints_springs_and_point_loads():
    joints = _joints()
    arrays = joint_kernels.joint_arrays(joints)
    m, n = joints.n_rows, 18

    def terms(rng):
        return [arrays, joint_kernels.new_state(joints), *_body_kinematics(rng, 3), np.zeros((m, n)), np.zeros(m),
                np.zeros(m)]

    def reactions(rng):
        position, rotation, velocity = _body_kinematics(rng, 3)
        J = np.zeros((m, n))
        joint_kernels.joint_terms(arrays, joint_kernels.new_state(joints), position, rotation, velocity, J,
                                  np.zeros(m), np.zeros(m))
        return [arrays, joint_kernels.new_state(joints), rotation, J, 1e6 * rng.normal(size=m),
                np.zeros((joints.count, 6))]

    spring_model = springs.SpringModel(names=("a", "b", "c"), body_a=np.array([0, 1, 2]),
                                       local_a=np.array([[20.0, 5.0, 1.0], [-20.0, 3.0, 0.5], [0.0, -20.0, 2.0]]),
                                       body_b=np.array([-1, 0, 1]),
                                       local_b=np.array([[200.0, 50.0, 0.0], [20.0, -5.0, 1.0], [10.0, 5.0, 0.0]]),
                                       stiffness=np.array([1e5, 2e6, 3e4]),
                                       relaxation_length=np.array([150.0, 30.0, 40.0]),
                                       tension_only=np.array([True, False, True]))

    def spring_forces(rng):
        return [springs.pack(spring_model), springs.new_state(spring_model), 0.0, *_body_kinematics(rng, 3),
                np.zeros((3, 6))]

    def point_force(rng):
        return [np.int64(1), rng.normal(size=3), *(float(v) for v in rng.normal(size=3) * 1e5),
                rng.normal(size=(3, 3)), np.zeros((3, 6))]

    _assert_same_outputs(joint_kernels.joint_terms, terms)
    _assert_same_outputs(joint_kernels.joint_reactions, reactions)
    _assert_same_outputs(springs.accumulate_springs, spring_forces)
    _assert_same_outputs(point_loads.add_point_force, point_force)


def test_excitation_window_and_convolution():
    rng = np.random.default_rng(4)
    omega = rng.uniform(0.3, 2.0, 400)
    amplitudes = 1e5 * (rng.normal(size=(400, 6)) + 1j * rng.normal(size=(400, 6)))
    grid = excitation_grid.synthesise(omega, amplitudes, 600.0)

    def window(rng):
        first = 2000
        return [np.array(grid.values[first:first + 3000]), np.array(grid.derivatives[first:first + 3000]),
                np.int64(first), np.int64(grid.n_intervals), grid.time_step,
                float(rng.uniform(first * grid.time_step, (first + 2990) * grid.time_step)), np.zeros(6)]

    n_lag, n = 400, 6
    lags = np.arange(n_lag)[:, None, None] * 0.05
    kernel = np.exp(-0.3 * lags) * np.cos(lags * np.random.default_rng(2).uniform(0.5, 1.5, size=(1, n, n)))
    conv = convolution.convolution_arrays(kernel, 0.05, threshold=0.0)

    def memory(rng):
        history = rng.normal(size=(convolution.history_rows(conv, n_lag, 0.5), n))
        state = convolution.convolution_state(conv, history, np.array([history.shape[0] - 12], dtype=np.int64))
        convolution.restart_far_field(conv, state)
        t = (history.shape[0] - 13) * 0.05 + 0.021
        return [conv, state, t, rng.normal(size=n), np.zeros(n)]

    _assert_same_outputs(excitation_grid.evaluate_window, window)
    _assert_same_outputs(convolution.memory_integral_kernel, memory)


def _positive_real(rng, n):
    a = rng.normal(size=(n, n))
    skew = 0.1 * rng.normal(size=(n, n))
    return 1e6 * (a @ a.T + n * np.eye(n) + skew - skew.T)


def test_mass_matrix_and_dense_solves():
    n, rows = 18, 5

    def mass(rng):
        _, rotation, _ = _body_kinematics(rng, 3)
        return [_positive_real(rng, n), 1e7 * rng.uniform(1, 2, 3), 1e9 * np.stack([np.eye(3)] * 3), rotation,
                np.zeros((n, n)), np.zeros((3, 3, 3))]

    def factor(rng):
        return [_positive_real(rng, n)]

    def solve(rng):
        lu = _positive_real(rng, n)
        dense_solve.lu_factor(lu)
        bounds = np.zeros((2, n), dtype=np.int64)
        dense_solve.lu_envelope(lu, bounds)
        return [lu, bounds, rng.normal(size=n)]

    def schur(rng):
        lu, bounds, _ = solve(rng)
        J = np.where(rng.uniform(size=(rows, n)) < 0.4, rng.normal(size=(rows, n)), 0.0)
        J[np.arange(rows), np.arange(rows)] = 1.0
        return [lu, bounds, J, rng.normal(size=n + rows), np.zeros((n, rows)), np.zeros((rows, rows)),
                np.zeros((2, rows), dtype=np.int64), np.zeros((rows, n), dtype=np.int64),
                np.zeros(rows, dtype=np.int64), np.zeros(n + rows)]

    def pivoted(rng):
        return [rng.normal(size=(n, n)), rng.normal(size=n)]

    _assert_same_outputs(mass_matrix_kernel, mass)
    _assert_same_outputs(dense_solve.lu_factor, factor)
    _assert_same_outputs(dense_solve.schur_solve, schur)
    _assert_same_outputs(dense_solve.pivoted_solve, pivoted)
