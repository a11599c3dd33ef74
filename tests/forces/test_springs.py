"""Springs (seed 001 eq. 16-19): pretension at rest, exact geometry under large rotation,
mirror symmetry, tension-only behaviour."""

import numpy as np

from flotilla.conventions import rotation_matrix_from_euler
from flotilla.kinematics import Kinematics
from flotilla.forces.springs import SpringModel, spring_force, spring_tensions


def _model(tension_only=False, k=1000.0, l_eq=8.0):
    return SpringModel(names=("s",), body_a=np.array([0]), local_a=np.array([[1.0, 2.0, 0.5]]),
                       body_b=np.array([-1]), local_b=np.array([[11.0, 2.0, 0.5]]),
                       stiffness=np.array([k]), relaxation_length=np.array([l_eq]),
                       tension_only=np.array([tension_only]))


def _kin(position=(0, 0, 0), euler=(0, 0, 0)):
    return Kinematics(np.array([position], float), rotation_matrix_from_euler(*euler)[None], np.zeros((1, 6)))


def test_tension_and_force_at_rest():
    model = _model()
    tension = spring_tensions(model, _kin())[0]
    np.testing.assert_allclose(tension, [1000.0 * (10.0 - 8.0)])
    f = spring_force(model, _kin())[0]
    np.testing.assert_allclose(f[:3], [2000.0, 0, 0])            # pulls the body towards +x anchor
    np.testing.assert_allclose(f[3:], np.cross([1.0, 2.0, 0.5], [2000.0, 0, 0]))


def test_large_rotation_uses_the_rotated_lever_arm():
    model = _model()
    euler = (0.0, 0.0, np.pi / 2)                     # yaw 90 deg: the point moves to (-2, 1, 0.5)
    kin = _kin(euler=euler)
    point = np.array([-2.0, 1.0, 0.5])
    r = point - np.array([11.0, 2.0, 0.5])
    length = np.linalg.norm(r)
    force = -1000.0 * (length - 8.0) * r / length
    f = spring_force(model, kin)[0]
    np.testing.assert_allclose(f[:3], force, rtol=1e-12)
    np.testing.assert_allclose(f[3:], np.cross(point, force), rtol=1e-12, atol=1e-9)


def test_mirrored_spring_gives_mirrored_force():
    model = _model()
    mirrored = SpringModel(names=("m",), body_a=np.array([0]), local_a=np.array([[1.0, -2.0, 0.5]]),
                           body_b=np.array([-1]), local_b=np.array([[11.0, -2.0, 0.5]]),
                           stiffness=np.array([1000.0]), relaxation_length=np.array([8.0]),
                           tension_only=np.array([False]))
    f = spring_force(model, _kin(position=(0.3, 0.2, 0.1)))[0]
    g = spring_force(mirrored, _kin(position=(0.3, -0.2, 0.1)))[0]
    # mirror y -> -y: forces (fx, -fy, fz), moments (-mx, my, -mz)
    np.testing.assert_allclose(g, f * np.array([1, -1, 1, -1, 1, -1]), rtol=1e-12, atol=1e-9)


def test_tension_only_spring_goes_slack():
    model = _model(tension_only=True, l_eq=12.0)
    assert spring_tensions(model, _kin())[0][0] == 0.0
    np.testing.assert_allclose(spring_force(model, _kin()), 0.0)
    compressive = _model(tension_only=False, l_eq=12.0)
    assert spring_tensions(compressive, _kin())[0][0] == -2000.0


def test_body_to_body_spring_is_action_reaction():
    model = SpringModel(names=("c",), body_a=np.array([0]), local_a=np.array([[1.0, 0.0, 0.0]]),
                        body_b=np.array([1]), local_b=np.array([[-1.0, 0.5, 0.0]]),
                        stiffness=np.array([500.0]), relaxation_length=np.array([3.0]),
                        tension_only=np.array([False]))
    kin = Kinematics(np.array([[0.0, 0, 0], [6.0, 1.0, 0.5]]),
                     np.stack([rotation_matrix_from_euler(0.1, 0.2, 0.3), rotation_matrix_from_euler(-0.2, 0.1, 1.0)]),
                     np.zeros((2, 6)))
    f = spring_force(model, kin)
    np.testing.assert_allclose(f[0, :3], -f[1, :3], rtol=1e-12)
    # total moment about the origin vanishes (the force is central along the spring)
    total = sum(np.cross(kin.position[b], f[b, :3]) + f[b, 3:] for b in range(2))
    np.testing.assert_allclose(total, 0.0, atol=1e-9)
