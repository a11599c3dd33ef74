"""Additional (viscous, empirical) damping about each centre of gravity, global axes.

``F = -B_lin nu - B_quad (|nu_r| * nu_r)`` per body, with ``nu`` the body's 6 generalised
velocities [m/s, rad/s], ``nu_r = nu - u_c`` its velocity relative to the current (``u_c`` the
current's velocity at the CoG at rest in the three translations, zero in the rotations) and
``B_lin``, ``B_quad`` 6 x 6 matrices [N s/m ...], [N s^2/m^2 ...]. The quadratic term is a drag,
so it acts on the velocity through the water; the linear term stays on the velocity over ground
(a tuned damping of the motions, which a current must not turn into a steady force). Without a
current ``nu_r = nu``.
"""

from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..kinematics import Kinematics


@dataclass(frozen=True)
class DampingModel:
    """linear, quadratic : (B, 6, 6); current : (B, 6) [m/s] the current's velocity at each CoG
    (zero rotations; None: no current)."""

    linear: np.ndarray
    quadratic: np.ndarray
    current: np.ndarray | None = None

    @property
    def current_velocity(self) -> np.ndarray:
        """(B, 6) [m/s] :attr:`current`, zeros if None."""
        return np.zeros(self.linear.shape[:2]) if self.current is None else self.current


def damping_force(model: DampingModel, kinematics: Kinematics) -> np.ndarray:
    """(B, 6) damping generalised force [N, N m]."""
    nu = kinematics.velocity
    relative = nu - model.current_velocity
    return -(np.einsum("bij,bj->bi", model.linear, nu)
             + np.einsum("bij,bj->bi", model.quadratic, np.abs(relative) * relative))


# -- compiled ------------------------------------------------------------------------------------
DampingArrays = namedtuple("DampingArrays", ["linear", "quadratic", "current"])
"""The damping in the compiled model (:func:`pack`): ``linear``, ``quadratic`` (B, 6, 6) and
``current`` (B, 6) [m/s] as in :class:`DampingModel`."""

NO_STATE = np.zeros(0)
"""The run state of a force kind that keeps none (``dynamics.registry``): an empty array."""


def pack(model: DampingModel) -> DampingArrays:
    """The :data:`DampingArrays` of ``model``."""
    f8 = lambda a: np.ascontiguousarray(a, dtype=np.float64)  # noqa: E731
    return DampingArrays(linear=f8(model.linear), quadratic=f8(model.quadratic), current=f8(model.current_velocity))


def new_state(model: DampingModel):
    """The damping keeps no run state: :data:`NO_STATE`."""
    return NO_STATE


@njit(cache=True)
def accumulate_damping(damping, state, t, position, rotation, velocity, out):
    """Compiled :func:`damping_force` (the force kinds' signature, ``dynamics.registry``): adds to
    ``out`` (B, 6); velocity (B, 6) [m/s, rad/s]; the other arguments are not used."""
    linear, quadratic, current = damping.linear, damping.quadratic, damping.current
    for b in range(velocity.shape[0]):
        for i in range(6):
            acc = 0.0
            for j in range(6):
                v = velocity[b, j]
                r = v - current[b, j]
                acc += linear[b, i, j] * v + quadratic[b, i, j] * abs(r) * r
            out[b, i] -= acc
