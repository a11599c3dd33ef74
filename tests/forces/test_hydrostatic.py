"""Hydrostatic restoring: small motions follow -C x exactly (first order); the restoring
follows the heading (a barge yawed 90 deg resists roll with its own roll stiffness)."""

import numpy as np

from flotilla.conventions import rotation_matrix_from_euler
from flotilla.kinematics import Kinematics
from flotilla.forces.hydrostatic import HydrostaticModel, hydrostatic_force


def _barge():
    C = np.zeros((6, 6))
    C[2, 2], C[3, 3], C[4, 4] = 2.0e7, 3.0e9, 9.0e9     # roll and pitch stiffness differ
    C[2, 4] = C[4, 2] = 1.0e7
    return HydrostaticModel(C[None], np.zeros((1, 6)), np.array([1.5]))


def _kin(z, euler):
    return Kinematics(np.array([[5.0, -3.0, z]]), rotation_matrix_from_euler(*euler)[None], np.zeros((1, 6)))


def test_small_motion_is_linear_restoring():
    model = _barge()
    x = np.array([0.0, 0.0, 0.01, 1e-4, -2e-4, 0.0])
    f = hydrostatic_force(model, _kin(1.5 + x[2], x[3:]))[0]
    np.testing.assert_allclose(f, -model.stiffness[0] @ x, rtol=1e-6, atol=1e-3)


def test_restoring_follows_the_heading():
    model = _barge()
    roll = 0.02
    f0 = hydrostatic_force(model, _kin(1.5, (roll, 0.0, 0.0)))[0]
    f90 = hydrostatic_force(model, _kin(1.5, (roll, 0.0, np.pi / 2)))[0]
    # at yaw 90 deg the body's roll axis is the global y axis: the moment rotates with it
    np.testing.assert_allclose(f0[3], -3.0e9 * roll, rtol=1e-12)
    np.testing.assert_allclose(f90[4], f0[3], rtol=1e-12)
    np.testing.assert_allclose(f90[3], 0.0, atol=1e-3)


def test_static_force_at_rest():
    static = np.array([[0, 0, 1.0e5, 2.0e4, -1.0e4, 0]], float)
    model = HydrostaticModel(_barge().stiffness, static, np.array([1.5]))
    np.testing.assert_allclose(hydrostatic_force(model, _kin(1.5, (0, 0, 0)))[0], static[0])
