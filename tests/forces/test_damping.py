"""Additional damping (forces.damping): the quadratic term on the velocity relative to the
current, the linear term on the velocity over ground; the compiled kernel against it."""

import numpy as np

from flotilla.forces.damping import DampingModel, accumulate_damping, damping_force, new_state, pack
from flotilla.kinematics import Kinematics


def _kinematics(velocity):
    velocity = np.asarray(velocity, float).reshape(-1, 6)
    n = len(velocity)
    return Kinematics(np.zeros((n, 3)), np.repeat(np.eye(3)[None], n, axis=0), velocity)


def test_quadratic_damping_sees_the_current_and_linear_damping_does_not():
    linear = np.diag([10.0, 20.0, 0, 0, 0, 0])[None]
    quadratic = np.diag([3.0, 5.0, 0, 0, 0, 7.0])[None]
    current = np.array([[1.2, -0.5, 0, 0, 0, 0]])
    model = DampingModel(linear, quadratic, current)
    # at rest in the current the drag pulls along it: B_q |u_c| u_c, no linear force
    np.testing.assert_allclose(damping_force(model, _kinematics(np.zeros(6)))[0],
                               [3.0 * 1.2 * 1.2, -5.0 * 0.5 * 0.5, 0, 0, 0, 0], rtol=1e-15)
    # moving with the current: only the linear damping of the velocity over ground remains
    with_flow = damping_force(model, _kinematics([1.2, -0.5, 0, 0, 0, 0.1]))[0]
    np.testing.assert_allclose(with_flow, [-12.0, 10.0, 0, 0, 0, -7.0 * 0.01], rtol=1e-15)


def test_compiled_damping_matches_the_reference_with_a_current():
    rng = np.random.default_rng(3)
    model = DampingModel(rng.normal(size=(2, 6, 6)), rng.normal(size=(2, 6, 6)),
                         np.c_[rng.normal(size=(2, 3)), np.zeros((2, 3))])
    for _ in range(5):
        kinematics = _kinematics(rng.normal(size=(2, 6)))
        out = np.zeros((2, 6))
        accumulate_damping(pack(model), new_state(model), 0.0, kinematics.position, kinematics.rotation,
                           kinematics.velocity, out)
        np.testing.assert_allclose(out, damping_force(model, kinematics), rtol=1e-12, atol=1e-12)
