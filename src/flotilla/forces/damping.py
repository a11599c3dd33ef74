"""Additional (viscous, empirical) damping about each centre of gravity, global axes.

``F = -B_lin nu - B_quad (|nu| * nu)`` per body, with ``nu`` the body's 6 generalised velocities
[m/s, rad/s] and ``B_lin``, ``B_quad`` 6 x 6 matrices [N s/m ...], [N s^2/m^2 ...].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ..kinematics import Kinematics


@dataclass(frozen=True)
class DampingModel:
    """linear, quadratic : (B, 6, 6)."""

    linear: np.ndarray
    quadratic: np.ndarray


def damping_force(model: DampingModel, kinematics: Kinematics) -> np.ndarray:
    """(B, 6) damping generalised force [N, N m]."""
    nu = kinematics.velocity
    return -(np.einsum("bij,bj->bi", model.linear, nu)
             + np.einsum("bij,bj->bi", model.quadratic, np.abs(nu) * nu))


@njit(cache=True)
def accumulate_damping(linear, quadratic, velocity, out):
    """Compiled :func:`damping_force`: adds to ``out`` (B, 6); velocity (B, 6)."""
    for b in range(velocity.shape[0]):
        for i in range(6):
            acc = 0.0
            for j in range(6):
                v = velocity[b, j]
                acc += linear[b, i, j] * v + quadratic[b, i, j] * abs(v) * v
            out[b, i] -= acc
