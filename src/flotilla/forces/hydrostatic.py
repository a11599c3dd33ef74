"""Hydrostatic restoring force: linear stiffness about the centre of gravity, yaw-following.

For each body, with Euler angles (roll, pitch, yaw) of ``S = Rz(yaw) Ry(pitch) Rx(roll)``, the
heave displacement ``dz`` and the tilt (roll, pitch) are measured in the heading frame
``H = Rz(yaw)``, where the linear restoring matrix ``C`` (pressure part about the CoG; gravity
adds nothing about the CoG) applies unchanged whatever the heading::

    f_H = f_static - C (0, 0, dz, roll, pitch, 0)
    F = H f_H[0:3],   M = H f_H[3:6]

``f_static`` is the constant force at rest (buoyancy rho g V minus weight m g, and the moment of
the buoyancy about the CoG). For small angles this is exactly ``f_static - C x`` of the linear
model (the yaw column of ``C``, non-zero only when buoyancy and gravity are not vertically
aligned, is reproduced by rotating ``f_static`` with the heading).
"""

from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..conventions import euler_angles
from ..kinematics import Kinematics


@dataclass(frozen=True)
class HydrostaticModel:
    """stiffness : (B, 6, 6) [N/m, N, N m/rad] about each CoG, heading frame.
    static_force : (B, 6) [N, N m] constant force at rest, heading frame.
    rest_height : (B,) [m] z of each CoG at rest (the reference of the heave displacement)."""

    stiffness: np.ndarray
    static_force: np.ndarray
    rest_height: np.ndarray


def hydrostatic_force(model: HydrostaticModel, kinematics: Kinematics) -> np.ndarray:
    """(B, 6) hydrostatic generalised force [N, N m] about each CoG, global axes."""
    euler = kinematics.euler_angles()
    n = len(model.rest_height)
    displacement = np.zeros((n, 6))
    displacement[:, 2] = kinematics.position[:, 2] - model.rest_height
    displacement[:, 3] = euler[:, 0]
    displacement[:, 4] = euler[:, 1]
    local = model.static_force - np.einsum("bij,bj->bi", model.stiffness, displacement)
    cos_yaw, sin_yaw = np.cos(euler[:, 2]), np.sin(euler[:, 2])
    out = np.empty_like(local)
    for k in (0, 3):
        out[:, k] = cos_yaw * local[:, k] - sin_yaw * local[:, k + 1]
        out[:, k + 1] = sin_yaw * local[:, k] + cos_yaw * local[:, k + 1]
        out[:, k + 2] = local[:, k + 2]
    return out


# -- compiled ------------------------------------------------------------------------------------
HydrostaticArrays = namedtuple("HydrostaticArrays", ["stiffness", "static_force", "rest_height", "active"])
"""The hydrostatics in the compiled model (:func:`pack`): ``stiffness`` (B, 6, 6),
``static_force`` (B, 6), ``rest_height`` (B,) as in :class:`HydrostaticModel`; ``active`` (B,)
bool: the bodies with a non-zero stiffness (floating bodies)."""


def pack(model: HydrostaticModel) -> HydrostaticArrays:
    """The :data:`HydrostaticArrays` of ``model``."""
    f8 = lambda a: np.ascontiguousarray(a, dtype=np.float64)  # noqa: E731
    return HydrostaticArrays(stiffness=f8(model.stiffness), static_force=f8(model.static_force),
                             rest_height=f8(model.rest_height),
                             active=np.array([bool(np.any(k)) for k in model.stiffness], dtype=np.bool_))


def new_state(model: HydrostaticModel):
    """The hydrostatics keep no run state (``forces.damping.NO_STATE``)."""
    from .damping import NO_STATE
    return NO_STATE


@njit(cache=True)
def accumulate_hydrostatic(hydrostatics, state, t, position, rotation, velocity, out):
    """Compiled :func:`hydrostatic_force` (the force kinds' signature, ``dynamics.registry``):
    adds the force of every body to ``out`` (B, 6); position (B, 3) [m], rotation (B, 3, 3);
    the other arguments are not used. Euler angles from ``conventions.euler_angles``."""
    stiffness, static_force, rest_height = hydrostatics.stiffness, hydrostatics.static_force, \
        hydrostatics.rest_height
    for b in range(rest_height.shape[0]):
        roll, pitch, yaw = euler_angles(rotation[b])
        heave = position[b, 2] - rest_height[b]
        c, s = np.cos(yaw), np.sin(yaw)
        for k in (0, 3):
            l0 = _restoring(stiffness[b], static_force[b], k, heave, roll, pitch)
            l1 = _restoring(stiffness[b], static_force[b], k + 1, heave, roll, pitch)
            l2 = _restoring(stiffness[b], static_force[b], k + 2, heave, roll, pitch)
            out[b, k] += c * l0 - s * l1
            out[b, k + 1] += s * l0 + c * l1
            out[b, k + 2] += l2


@njit(cache=True)
def _restoring(stiffness, static_force, i, heave, roll, pitch):
    """Entry i of ``f_static - C (0, 0, heave, roll, pitch, 0)`` in the heading frame [N, N m]."""
    return static_force[i] - stiffness[i, 2] * heave - stiffness[i, 3] * roll - stiffness[i, 4] * pitch
