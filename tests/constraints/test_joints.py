"""Unit tests of the joint constraints: Jacobian and bias against finite differences of the
violation function, free coordinates, actuators, reactions, projection, redundancy."""

import numpy as np
import pytest

from flotilla.constraints.joints import (BALL, FIXED, HINGE, PRISMATIC, JointModel, constraint_terms,
                                         frame_of_axis, joint_actuator_force, joint_motion,
                                         project_positions, project_velocities, reaction_on_second_body,
                                         redundant_joints, rest_kinematics)
from flotilla.conventions import quaternion_to_matrix
from flotilla.kinematics import Kinematics, StateLayout
from flotilla.frequency.linear import _rotation

REST = np.array([[0.0, 0.0, 2.87], [52.56, 0.0, 1.68]])


def _model(kind, earth=False, axis=(0.3, 1.0, -0.2), stiffness=0.0, damping=0.0):
    point = np.array([26.28, 3.0, 6.02])
    frame = frame_of_axis(axis) if kind in (HINGE, PRISMATIC) else np.eye(3)
    a = -1 if earth else 0
    local_a = point if earth else point - REST[0]
    return JointModel(names=("j",), kind=np.array([kind]), body_a=np.array([a]), body_b=np.array([1]),
                      local_a=local_a[None], local_b=(point - REST[1])[None],
                      frame_a=frame[None], frame_b=frame[None], stiffness=np.array([stiffness]),
                      damping=np.array([damping]))


def _random_state(rng, scale=0.3):
    position = REST + scale * rng.normal(size=(2, 3))
    q = np.hstack([np.ones((2, 1)), scale * rng.normal(size=(2, 3))])
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    velocity = rng.normal(size=(2, 6)) * np.array([1.0, 1.0, 1.0, 0.1, 0.1, 0.1])
    return position, q, velocity


def _moved(position, rotation, velocity, eps):
    """State after moving for eps with the constant generalised velocity (global omega)."""
    pos = position + eps * velocity[:, :3]
    rot = np.stack([_rotation(eps * velocity[b, 3:]) @ rotation[b] for b in range(len(position))])
    return Kinematics(pos, rot, velocity)


KINDS = [(HINGE, False), (FIXED, False), (BALL, False), (PRISMATIC, False),
         (HINGE, True), (FIXED, True), (BALL, True), (PRISMATIC, True)]


@pytest.mark.parametrize("kind, earth", KINDS)
def test_jacobian_and_bias_match_finite_differences(kind, earth):
    rng = np.random.default_rng(10 + kind + 4 * earth)
    model = _model(kind, earth)
    for _ in range(5):
        position, q, velocity = _random_state(rng)
        rotation = quaternion_to_matrix(q)
        kin = Kinematics(position, rotation, velocity)
        J, Q, phi = constraint_terms(model, kin)
        eps = 1e-6
        plus, minus = _moved(position, rotation, velocity, eps), _moved(position, rotation, velocity, -eps)
        Jp, _, phi_p = constraint_terms(model, plus)
        Jm, _, phi_m = constraint_terms(model, minus)
        rate_fd = (phi_p - phi_m) / (2 * eps)
        np.testing.assert_allclose(J @ velocity.ravel(), rate_fd, rtol=1e-6, atol=1e-7)
        # Q = -Jdot nu, Jdot from the motion with constant nu
        jdot_nu = (Jp - Jm) @ velocity.ravel() / (2 * eps)
        np.testing.assert_allclose(Q, -jdot_nu, rtol=1e-5, atol=1e-7)
        # second derivative of phi along the motion: phi'' = J nu' + Jdot nu = -Q for nu' = 0
        h = 1e-3
        phi_p2 = constraint_terms(model, _moved(position, rotation, velocity, h))[2]
        phi_m2 = constraint_terms(model, _moved(position, rotation, velocity, -h))[2]
        second = (phi_p2 - 2 * phi + phi_m2) / h**2
        np.testing.assert_allclose(second, -Q, rtol=1e-4, atol=1e-5)


@pytest.mark.parametrize("kind", [HINGE, FIXED, BALL, PRISMATIC])
def test_rest_state_satisfies_constraints_and_rank(kind):
    model = _model(kind)
    J, Q, phi = constraint_terms(model, rest_kinematics(2, REST))
    assert np.max(np.abs(phi)) < 1e-12
    assert np.linalg.matrix_rank(J) == J.shape[0] == (5, 6, 3, 5)[kind]
    assert redundant_joints(model, J) == (0, [])


def _on_manifold(model, rng):
    layout = StateLayout(2)
    position, q, velocity = _random_state(rng, 0.05)
    y = layout.pack(position, q, velocity)
    weight = np.diag(np.tile([1.0, 1.0, 1.0, 300.0, 300.0, 300.0], 2))
    y, iterations = project_positions(model, layout, y, weight)
    kin = layout.kinematics(y)
    J, _, phi = constraint_terms(model, kin)
    assert np.max(np.abs(phi)) < 1e-12 and iterations <= 6
    nu = project_velocities(J, y[layout.velocity], weight)
    assert np.max(np.abs(J @ nu)) < 1e-10
    y[layout.velocity] = nu
    return layout, y


@pytest.mark.parametrize("kind", [HINGE, PRISMATIC])
def test_free_coordinate_rate_and_actuator_power(kind):
    rng = np.random.default_rng(3)
    model = _model(kind, stiffness=2.0e8, damping=3.0e7)
    layout, y = _on_manifold(model, rng)
    kin = layout.kinematics(y)
    value, rate = joint_motion(model, kin)
    eps = 1e-6
    vp, _ = joint_motion(model, _moved(kin.position, kin.rotation, kin.velocity, eps))
    vm, _ = joint_motion(model, _moved(kin.position, kin.rotation, kin.velocity, -eps))
    assert rate[0] == pytest.approx((vp[0] - vm[0]) / (2 * eps), rel=1e-6, abs=1e-9)
    assert abs(value[0]) > 1e-3
    # the actuator's power is -(k x + c x') x'
    power = np.sum(joint_actuator_force(model, kin) * kin.velocity)
    expected = -(2.0e8 * value[0] + 3.0e7 * rate[0]) * rate[0]
    assert power == pytest.approx(expected, rel=1e-8)


@pytest.mark.parametrize("kind", [HINGE, FIXED, BALL, PRISMATIC])
def test_reaction_is_jt_lambda_and_does_no_work(kind):
    rng = np.random.default_rng(5)
    model = _model(kind)
    layout, y = _on_manifold(model, rng)
    kin = layout.kinematics(y)
    J, _, _ = constraint_terms(model, kin)
    lam = rng.normal(size=J.shape[0]) * 1e6
    reaction = reaction_on_second_body(model, kin, lam, J)[0]
    f = (J.T @ lam).reshape(2, 6)
    # body b gets the reaction; moved from the joint point to its CoG it is f[1]
    p_b = kin.rotation[1] @ model.local_b[0]
    np.testing.assert_allclose(reaction[:3], f[1, :3], rtol=1e-12)
    np.testing.assert_allclose(reaction[3:] + np.cross(p_b, reaction[:3]), f[1, 3:], rtol=1e-9, atol=1e-3)
    # body a gets the opposite force and, about the same point x_b, the opposite moment
    arm = kin.position[1] + p_b - kin.position[0]
    np.testing.assert_allclose(f[0, :3], -reaction[:3], rtol=1e-12, atol=1e-6)
    np.testing.assert_allclose(f[0, 3:] - np.cross(arm, f[0, :3]), -reaction[3:], rtol=1e-8, atol=1e-2)
    # no work on an admissible motion
    assert abs(lam @ (J @ kin.velocity.ravel())) < 1e-8 * np.abs(lam).max()
    if kind == HINGE:        # no moment about the hinge axis
        axis = kin.rotation[0] @ model.axis_a[0]
        assert abs(reaction[3:] @ axis) < 1e-8 * np.linalg.norm(reaction[3:])


def test_redundant_joints_are_named():
    frame = frame_of_axis([0, 1, 0])
    points = np.array([[26.28, -10.0, 6.02], [26.28, 10.0, 6.02], [26.28, 0.0, 6.02]])
    model = JointModel(names=("h1", "h2", "b3"), kind=np.array([HINGE, HINGE, BALL]),
                       body_a=np.array([0, 0, -1]), body_b=np.array([1, 1, 1]),
                       local_a=np.stack([points[0] - REST[0], points[1] - REST[0], points[2]]),
                       local_b=points - REST[1], frame_a=np.stack([frame, frame, np.eye(3)]),
                       frame_b=np.stack([frame, frame, np.eye(3)]), stiffness=np.zeros(3), damping=np.zeros(3))
    J, _, _ = constraint_terms(model, rest_kinematics(2, REST))
    deficiency, names = redundant_joints(model, J)
    assert deficiency == 5
    assert names == ["h1", "h2"]


@pytest.mark.parametrize("kind, earth", KINDS)
def test_project_state_reaches_the_manifold_with_one_evaluation_when_close(kind, earth):
    from flotilla.constraints.joints import project_state
    rng = np.random.default_rng(7)
    model = _model(kind, earth)
    layout, y = _on_manifold(model, rng)
    weight = np.diag(np.tile([1.0, 1.0, 1.0, 300.0, 300.0, 300.0], 2))
    for size in (1e-7, 1e-3):        # a small drift (one quadratic step) and a large one (iterated)
        disturbed = y.copy()
        disturbed[layout.position] += size * rng.normal(size=6)
        disturbed[layout.velocity] += 1e-3 * rng.normal(size=12)
        projected, phi0 = project_state(model, layout, disturbed, weight)
        J, _, phi = constraint_terms(model, layout.kinematics(projected))
        assert np.max(np.abs(phi0)) > 0.1 * size
        assert np.max(np.abs(phi)) < 1e-12
        # velocities use the Jacobian before the last (<= 1e-6) correction: J nu ~ |dx| |nu| / L
        assert np.max(np.abs(J @ projected[layout.velocity])) < 1e-8
