"""Linear springs between a body point and a fixed anchor or a point on another body.

Seed 001, eq. 16-19: with end points ``x1`` (on the first body) and ``x2`` (anchor or point on
the second body), ``r_s = x1 - x2``, ``F1 = -k (r_s - l_eq r_s / |r_s|)`` on the first end and
``F2 = -F1`` on the second. The tension ``T = k (|r_s| - l_eq)`` [N] is positive when stretched;
a tension-only spring carries ``max(T, 0)``. Points move with their bodies exactly (large
rotations), and moments about each CoG follow from the current lever arms.
"""

from __future__ import annotations

from collections import namedtuple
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


# -- compiled ------------------------------------------------------------------------------------
SpringArrays = namedtuple("SpringArrays", ["body_a", "local_a", "body_b", "local_b", "stiffness",
                                           "relaxation_length", "tension_only"])
"""The springs in the compiled model (:func:`pack`): the arrays of :class:`SpringModel`
(contiguous, int64 body indices, bool ``tension_only``)."""

SpringState = namedtuple("SpringState", ["tensions"])
"""The springs' part of the run state (:func:`new_state`): ``tensions`` (n,) [N] of the last
evaluation (a work array, overwritten by every call of :func:`accumulate_springs`)."""


def pack(model: SpringModel) -> SpringArrays:
    """The :data:`SpringArrays` of ``model``."""
    f8 = lambda a: np.ascontiguousarray(a, dtype=np.float64)  # noqa: E731
    i8 = lambda a: np.ascontiguousarray(a, dtype=np.int64)  # noqa: E731
    return SpringArrays(body_a=i8(model.body_a), local_a=f8(np.reshape(model.local_a, (-1, 3))),
                        body_b=i8(model.body_b), local_b=f8(np.reshape(model.local_b, (-1, 3))),
                        stiffness=f8(model.stiffness), relaxation_length=f8(model.relaxation_length),
                        tension_only=np.ascontiguousarray(model.tension_only, dtype=np.bool_))


def new_state(model: SpringModel) -> SpringState:
    """A fresh :data:`SpringState`."""
    return SpringState(tensions=np.zeros(model.count))


@njit(cache=True)
def accumulate_springs(springs, state, t, position, rotation, velocity, out):
    """Compiled :func:`spring_force` (the force kinds' signature, ``dynamics.registry``): adds to
    ``out`` (B, 6) and writes ``state.tensions`` (n,) [N]; position (B, 3) [m], rotation
    (B, 3, 3), velocity (B, 6) (not used); t [s] not used."""
    body_a, local_a, body_b, local_b = springs.body_a, springs.local_a, springs.body_b, springs.local_b
    stiffness, relaxation_length, tension_only = springs.stiffness, springs.relaxation_length, springs.tension_only
    tensions = state.tensions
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
