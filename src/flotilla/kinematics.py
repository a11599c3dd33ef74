"""Layout of the flat state vector and the kinematics derived from it.

For ``B`` moving bodies the state vector ``y`` is, in this order:

- ``position``   (B, 3): centre of gravity [m], global frame;
- ``quaternion`` (B, 4): orientation, unit quaternion (w, x, y, z), body to global;
- ``velocity``   (B, 6): velocity of the centre of gravity [m/s] and angular velocity [rad/s],
  both in global axes (DOF order surge..yaw, so ``velocity.ravel()`` is the 6B generalised
  velocity of the Cummins equation);
- ``extra``      (n_extra,): states of force modules that carry their own (for example a
  state-space radiation model), in the order the model lists them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .conventions import euler_from_rotation_matrix, quaternion_to_matrix


@dataclass(frozen=True)
class StateLayout:
    """Index ranges of each part of the state vector."""

    n_bodies: int
    n_extra: int = 0

    @property
    def position(self) -> slice:
        return slice(0, 3 * self.n_bodies)

    @property
    def quaternion(self) -> slice:
        return slice(3 * self.n_bodies, 7 * self.n_bodies)

    @property
    def velocity(self) -> slice:
        return slice(7 * self.n_bodies, 13 * self.n_bodies)

    @property
    def extra(self) -> slice:
        return slice(13 * self.n_bodies, 13 * self.n_bodies + self.n_extra)

    @property
    def size(self) -> int:
        return 13 * self.n_bodies + self.n_extra

    def pack(self, position: np.ndarray, quaternion: np.ndarray, velocity: np.ndarray,
             extra: np.ndarray | None = None) -> np.ndarray:
        y = np.zeros(self.size)
        y[self.position] = np.ravel(position)
        y[self.quaternion] = np.ravel(quaternion)
        y[self.velocity] = np.ravel(velocity)
        if self.n_extra:
            y[self.extra] = 0.0 if extra is None else np.ravel(extra)
        return y

    def kinematics(self, y: np.ndarray) -> "Kinematics":
        b = self.n_bodies
        quaternion = y[self.quaternion].reshape(b, 4)
        return Kinematics(
            position=y[self.position].reshape(b, 3),
            rotation=quaternion_to_matrix(quaternion),
            velocity=y[self.velocity].reshape(b, 6),
        )


@dataclass(frozen=True)
class Kinematics:
    """Positions, orientations and velocities of all moving bodies at one instant.

    position : (B, 3) [m] centre of gravity, global frame.
    rotation : (B, 3, 3) rotation matrices, body to global.
    velocity : (B, 6) [m/s, rad/s] CoG velocity and angular velocity, global axes.
    """

    position: np.ndarray
    rotation: np.ndarray
    velocity: np.ndarray

    def euler_angles(self) -> np.ndarray:
        """(B, 3) roll, pitch, yaw [rad] (seed 001 eq. 6-8)."""
        return euler_from_rotation_matrix(self.rotation)

    def points(self, body: np.ndarray, local: np.ndarray) -> np.ndarray:
        """Global positions [m] of points given in body axes relative to the CoG.

        body : (n,) body index per point; local : (n, 3) offsets [m] in body axes.
        """
        return self.position[body] + np.einsum("nij,nj->ni", self.rotation[body], local)

    def point_velocities(self, body: np.ndarray, offset_global: np.ndarray) -> np.ndarray:
        """Velocities [m/s] of points at global offsets from their body's CoG."""
        v = self.velocity[body]
        return v[:, :3] + np.cross(v[:, 3:], offset_global)
