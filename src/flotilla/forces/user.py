"""User forces: a Python callable ``f(t, state) -> generalised forces per body``.

The callable receives the time [s] and a :class:`UserState` (read-only views of positions,
Euler angles, rotation matrices and velocities) and returns an array of shape (B, 6) (or
anything reshapeable to it): force [N] and moment about each CoG [N m], global axes. It runs in
Python at every right-hand-side evaluation (the documented slow path).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..kinematics import Kinematics
from ..errors import SimulationError


@dataclass(frozen=True)
class UserState:
    """What a user force sees. Shapes: position (B, 3) [m], euler (B, 3) [rad] roll/pitch/yaw,
    rotation (B, 3, 3), velocity (B, 6) [m/s, rad/s] global axes; body_names (B,)."""

    body_names: tuple[str, ...]
    position: np.ndarray
    euler: np.ndarray
    rotation: np.ndarray
    velocity: np.ndarray


UserForce = Callable[[float, UserState], np.ndarray]


def user_force(function: UserForce, body_names: tuple[str, ...], t: float,
               kinematics: Kinematics) -> np.ndarray:
    """Evaluate a user force and check its shape and finiteness."""
    state = UserState(body_names, kinematics.position.copy(), kinematics.euler_angles(),
                      kinematics.rotation.copy(), kinematics.velocity.copy())
    value = np.asarray(function(t, state), dtype=float)
    try:
        value = value.reshape(len(body_names), 6)
    except ValueError:
        raise SimulationError(
            f"the user force returned shape {value.shape}; expected ({len(body_names)}, 6)",
            time=t) from None
    if not np.all(np.isfinite(value)):
        raise SimulationError("the user force returned a non-finite value", time=t)
    return value
