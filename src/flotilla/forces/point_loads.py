"""Forces applied at points of bodies: placing body points, their velocities, and adding a
point force to the generalised force (force and moment about the CoG, global axes). Shared by
every connection (springs, hawsers, fenders, catenary lines), in numpy and compiled form.
A body index of -1 denotes the earth: its points are global and it takes no force."""

from __future__ import annotations

import numpy as np
from numba import njit


def add_point_forces(out: np.ndarray, position: np.ndarray, body: np.ndarray, point: np.ndarray,
                     force: np.ndarray) -> np.ndarray:
    """Add forces (n, 3) [N] acting at global points (n, 3) [m] of bodies (n,) to ``out`` (B, 6).

    position: (B, 3) CoGs [m]. Rows whose body is -1 (the earth) are skipped. Returns ``out``.
    """
    moving = body >= 0
    if moving.any():
        b = body[moving]
        arm = point[moving] - position[b]
        np.add.at(out, (b, slice(0, 3)), force[moving])
        np.add.at(out, (b, slice(3, 6)), np.cross(arm, force[moving]))
    return out


@njit(cache=True)
def point_position(body, local, position, rotation):
    """Global position (x, y, z) [m] of ``local`` on ``body`` (-1: ``local`` is global), as a
    tuple (no allocation)."""
    if body < 0:
        return local[0], local[1], local[2]
    S = rotation[body]
    return (position[body, 0] + S[0, 0] * local[0] + S[0, 1] * local[1] + S[0, 2] * local[2],
            position[body, 1] + S[1, 0] * local[0] + S[1, 1] * local[1] + S[1, 2] * local[2],
            position[body, 2] + S[2, 0] * local[0] + S[2, 1] * local[1] + S[2, 2] * local[2])


@njit(cache=True)
def place_point(body, local, position, rotation, x):
    """Global position ``x`` (3,) [m] of ``local`` on ``body`` (-1: ``local`` is global)."""
    x[0], x[1], x[2] = point_position(body, local, position, rotation)


@njit(cache=True)
def material_velocity(body, x, position, velocity, v):
    """Velocity ``v`` (3,) [m/s] of the point of ``body`` at the global position ``x`` (zero for
    the earth, ``body`` = -1)."""
    if body < 0:
        v[0] = 0.0
        v[1] = 0.0
        v[2] = 0.0
        return
    a0, a1, a2 = x[0] - position[body, 0], x[1] - position[body, 1], x[2] - position[body, 2]
    w0, w1, w2 = velocity[body, 3], velocity[body, 4], velocity[body, 5]
    v[0] = velocity[body, 0] + w1 * a2 - w2 * a1
    v[1] = velocity[body, 1] + w2 * a0 - w0 * a2
    v[2] = velocity[body, 2] + w0 * a1 - w1 * a0


@njit(cache=True)
def add_point_force(body, x, f0, f1, f2, position, out):
    """Add the force (f0, f1, f2) [N] acting at the global point ``x`` to ``out[body]`` (force
    and moment about the CoG); nothing for the earth."""
    if body < 0:
        return
    a0, a1, a2 = x[0] - position[body, 0], x[1] - position[body, 1], x[2] - position[body, 2]
    out[body, 0] += f0
    out[body, 1] += f1
    out[body, 2] += f2
    out[body, 3] += a1 * f2 - a2 * f1
    out[body, 4] += a2 * f0 - a0 * f2
    out[body, 5] += a0 * f1 - a1 * f0


