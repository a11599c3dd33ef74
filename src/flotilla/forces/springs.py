"""Linear springs between a body point and a fixed anchor or a point on another body.

Seed 001, eq. 16-19: with end points ``x1`` (on the first body) and ``x2`` (anchor or point on
the second body), ``r_s = x1 - x2``, ``F1 = -k (r_s - l_eq r_s / |r_s|)`` on the first end and
``F2 = -F1`` on the second. The tension ``T = k (|r_s| - l_eq)`` [N] is positive when stretched;
a tension-only spring carries ``max(T, 0)``. Points move with their bodies exactly (large
rotations), and moments about each CoG follow from the current lever arms.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ..kinematics import Kinematics
from .point_loads import add_point_force, add_point_forces, point_position


@dataclass(frozen=True)
class SpringModel:
    """Arrays over the n springs.

    body_a, body_b : (n,) int, moving-body index of each end, -1 for a fixed (earth) point.
    local_a, local_b : (n, 3) [m] end points in body axes relative to the CoG, or global
        coordinates for fixed ends.
    stiffness : (n,) [N/m]; relaxation_length : (n,) [m]; tension_only : (n,) bool.
    """

    names: tuple[str, ...]
    body_a: np.ndarray
    local_a: np.ndarray
    body_b: np.ndarray
    local_b: np.ndarray
    stiffness: np.ndarray
    relaxation_length: np.ndarray
    tension_only: np.ndarray

    @property
    def count(self) -> int:
        return len(self.names)


def end_points(model: SpringModel, kinematics: Kinematics) -> tuple[np.ndarray, np.ndarray]:
    """Global positions [m] of both ends of every spring, each (n, 3)."""

    def place(body, local):
        out = local.copy()
        moving = body >= 0
        if moving.any():
            out[moving] = kinematics.points(body[moving], local[moving])
        return out

    return place(model.body_a, model.local_a), place(model.body_b, model.local_b)


def spring_tensions(model: SpringModel, kinematics: Kinematics) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Tensions [N] (n,), unit vectors from end b to end a (n, 3), and both end points."""
    xa, xb = end_points(model, kinematics)
    r = xa - xb
    length = np.linalg.norm(r, axis=1)
    safe = np.where(length > 0, length, 1.0)
    tension = model.stiffness * (length - model.relaxation_length)
    tension = np.where(model.tension_only, np.maximum(tension, 0.0), tension)
    tension = np.where(length > 0, tension, 0.0)
    return tension, r / safe[:, None], xa, xb


def spring_force(model: SpringModel, kinematics: Kinematics) -> np.ndarray:
    """(B, 6) generalised force [N, N m] of all springs on the moving bodies."""
    n_bodies = kinematics.position.shape[0]
    out = np.zeros((n_bodies, 6))
    if model.count == 0:
        return out
    tension, unit, xa, xb = spring_tensions(model, kinematics)
    force_a = -tension[:, None] * unit
    add_point_forces(out, kinematics.position, model.body_a, xa, force_a)
    return add_point_forces(out, kinematics.position, model.body_b, xb, -force_a)


@njit(cache=True)
def accumulate_springs(body_a, local_a, body_b, local_b, stiffness, relaxation_length, tension_only,
                       position, rotation, out, tensions):
    """Compiled :func:`spring_force`: adds to ``out`` (B, 6) and writes ``tensions`` (n,) [N]."""
    for s in range(stiffness.shape[0]):
        xa = point_position(body_a[s], local_a[s], position, rotation)
        xb = point_position(body_b[s], local_b[s], position, rotation)
        r0, r1, r2 = xa[0] - xb[0], xa[1] - xb[1], xa[2] - xb[2]
        length = np.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
        tension = 0.0
        if length > 0.0:
            tension = stiffness[s] * (length - relaxation_length[s])
            if tension_only[s] and tension < 0.0:
                tension = 0.0
        tensions[s] = tension
        if length == 0.0 or tension == 0.0:
            continue
        f = -tension / length
        add_point_force(body_a[s], xa, f * r0, f * r1, f * r2, position, out)
        add_point_force(body_b[s], xb, -f * r0, -f * r1, -f * r2, position, out)
