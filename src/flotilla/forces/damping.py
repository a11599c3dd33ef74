"""Additional (viscous, empirical) damping about each centre of gravity, global axes.

``F = -B_lin nu - B_quad (|nu| * nu)`` per body, with ``nu`` the body's 6 generalised velocities
[m/s, rad/s] and ``B_lin``, ``B_quad`` 6 x 6 matrices [N s/m ...], [N s^2/m^2 ...].
"""

from __future__ import annotations

from collections import namedtuple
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


# -- compiled ------------------------------------------------------------------------------------
DampingArrays = namedtuple("DampingArrays", ["linear", "quadratic"])
"""The damping in the compiled model (:func:`pack`): ``linear``, ``quadratic`` (B, 6, 6) as in
:class:`DampingModel`."""

NO_STATE = np.zeros(0)
"""The run state of a force kind that keeps none (``dynamics.registry``): an empty array."""


def pack(model: DampingModel) -> DampingArrays:
    """The :data:`DampingArrays` of ``model``."""
    f8 = lambda a: np.ascontiguousarray(a, dtype=np.float64)  # noqa: E731
    return DampingArrays(linear=f8(model.linear), quadratic=f8(model.quadratic))


def new_state(model: DampingModel):
    """The damping keeps no run state: :data:`NO_STATE`."""
    return NO_STATE


@njit(cache=True)
def accumulate_damping(damping, state, t, position, rotation, velocity, out):
    """Compiled :func:`damping_force` (the force kinds' signature, ``dynamics.registry``): adds to
    ``out`` (B, 6); velocity (B, 6) [m/s, rad/s]; the other arguments are not used."""
    linear, quadratic = damping.linear, damping.quadratic
    for b in range(velocity.shape[0]):
        for i in range(6):
            acc = 0.0
            for j in range(6):
                v = velocity[b, j]
                acc += linear[b, i, j] * v + quadratic[b, i, j] * abs(v) * v
            out[b, i] -= acc
