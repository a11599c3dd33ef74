"""Conventions used by all of Flotilla: written once here, documented in ``docs/conventions.md``.

- Units: SI everywhere (m, kg, s, N, N m, rad). Degrees only at the edges (case file, CLI).
- Global frame: right-handed, x and y horizontal, z up, still water level at z = 0.
- Degrees of freedom per body, in this order: surge, sway, heave, roll, pitch, yaw. A system of
  ``B`` bodies has ``6 B`` DOFs ordered body by body (body 0's six DOFs first).
- Generalised force and velocity of a body: force [N] and moment [N m] about its centre of
  gravity in global axes; velocity [m/s] of the centre of gravity and angular velocity [rad/s],
  both in global axes.
- Orientation: rotation matrix ``S`` maps body axes to global axes, ``xi = xi_0 + S x``
  (seed 001, eq. 5). Euler angles follow seed 001 eq. 6-8:
  ``S = S1(yaw) S2(pitch) S3(roll)`` = ``Rz(psi) Ry(theta) Rx(phi)``: yaw about z, then pitch
  about the once-rotated y, then roll about the body x (intrinsic z-y'-x'').
- Internally the orientation is a unit quaternion ``(w, x, y, z)``, body-to-global.
- Complex amplitudes: ``x(t) = Re(X exp(-i omega t))`` (Capytaine's convention; WAMIT's values
  are complex conjugates and are converted by the reader).
- Wave direction: the direction waves travel *to*, counter-clockwise from global +x
  (Capytaine's and WAMIT's beta). 180 deg is head seas for a bow pointing to +x.
- Incident wave elevation: ``eta(x, y, t) = Re(a exp(i (k (x cos b + y sin b) - omega t)))``,
  so the phase of every excitation force is referenced to the elevation at the global origin.
"""

from __future__ import annotations

import numpy as np
from numba import njit

DOF_NAMES: tuple[str, ...] = ("surge", "sway", "heave", "roll", "pitch", "yaw")
"""Degree-of-freedom names in Flotilla's order."""

DOF_UNITS: tuple[str, ...] = ("m", "m", "m", "rad", "rad", "rad")
VELOCITY_UNITS: tuple[str, ...] = ("m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s")
FORCE_UNITS: tuple[str, ...] = ("N", "N", "N", "N m", "N m", "N m")

# Names Capytaine (and others) use for rigid-body DOFs, mapped to Flotilla's index.
DOF_ALIASES: dict[str, int] = {
    "surge": 0, "sway": 1, "heave": 2, "roll": 3, "pitch": 4, "yaw": 5,
}


def dof_index(name: str) -> int:
    """Index (0-5) of a rigid-body DOF name, case-insensitive ('Heave' -> 2)."""
    key = name.strip().lower()
    if key not in DOF_ALIASES:
        raise KeyError(f"unknown degree of freedom {name!r}; expected one of {DOF_NAMES}")
    return DOF_ALIASES[key]


# ---------------------------------------------------------------------------------------------
# Rotations. Scalar functions over small arrays; vectorised forms where noted.
# ---------------------------------------------------------------------------------------------

def rotation_matrix_from_euler(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rotation matrix S (body to global) from Euler angles [rad], seed 001 eq. 8.

    ``S = Rz(yaw) @ Ry(pitch) @ Rx(roll)``.
    """
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


GIMBAL_LOCK = 1.0 - 1e-12
"""``|S[2, 0]|`` above this is pitch = +-pi/2 (gimbal lock): roll is set to zero."""


@njit(cache=True)
def euler_angles(S):
    """Euler angles ``(roll, pitch, yaw)`` [rad] of one rotation matrix S (3, 3), inverse of
    eq. 8: pitch in [-pi/2, pi/2], roll and yaw in (-pi, pi]; at gimbal lock
    (:data:`GIMBAL_LOCK`) roll is zero. The one source of this formula: compiled (callable
    from the kernels, which allocate nothing) and used by :func:`euler_from_rotation_matrix`."""
    pitch = np.arcsin(min(1.0, max(-1.0, -S[2, 0])))
    if abs(S[2, 0]) > GIMBAL_LOCK:
        return 0.0, pitch, np.arctan2(-S[0, 1], S[1, 1])
    return np.arctan2(S[2, 1], S[2, 2]), pitch, np.arctan2(S[1, 0], S[0, 0])


@njit(cache=True)
def _euler_stack(S, out):
    for k in range(S.shape[0]):
        out[k, 0], out[k, 1], out[k, 2] = euler_angles(S[k])


def euler_from_rotation_matrix(S: np.ndarray) -> np.ndarray:
    """Euler angles (roll, pitch, yaw) [rad] of a rotation matrix, inverse of eq. 8
    (:func:`euler_angles`). Works on a single (3, 3) matrix or a stack (..., 3, 3)."""
    S = np.asarray(S, dtype=float)
    flat = np.ascontiguousarray(S.reshape(-1, 3, 3))
    out = np.empty((flat.shape[0], 3))
    _euler_stack(flat, out)
    return out.reshape(S.shape[:-2] + (3,))


def quaternion_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrix (..., 3, 3) of unit quaternions (..., 4) ordered (w, x, y, z)."""
    q = np.asarray(q, dtype=float)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    S = np.empty(q.shape[:-1] + (3, 3))
    S[..., 0, 0] = 1 - 2 * (y * y + z * z)
    S[..., 0, 1] = 2 * (x * y - w * z)
    S[..., 0, 2] = 2 * (x * z + w * y)
    S[..., 1, 0] = 2 * (x * y + w * z)
    S[..., 1, 1] = 1 - 2 * (x * x + z * z)
    S[..., 1, 2] = 2 * (y * z - w * x)
    S[..., 2, 0] = 2 * (x * z - w * y)
    S[..., 2, 1] = 2 * (y * z + w * x)
    S[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return S


@njit(cache=True)
def quaternion_matrix(q, out):
    """Rotation matrix of the unit quaternion q (w, x, y, z) into out (3, 3), compiled (the
    compiled kernels' :func:`quaternion_to_matrix`)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    out[0, 0] = 1 - 2 * (y * y + z * z)
    out[0, 1] = 2 * (x * y - w * z)
    out[0, 2] = 2 * (x * z + w * y)
    out[1, 0] = 2 * (x * y + w * z)
    out[1, 1] = 1 - 2 * (x * x + z * z)
    out[1, 2] = 2 * (y * z - w * x)
    out[2, 0] = 2 * (x * z - w * y)
    out[2, 1] = 2 * (y * z + w * x)
    out[2, 2] = 1 - 2 * (x * x + y * y)


def quaternion_from_matrix(S: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z), w >= 0, of a rotation matrix (Shepperd's method)."""
    S = np.asarray(S, dtype=float)
    tr = S[0, 0] + S[1, 1] + S[2, 2]
    candidates = np.array([tr, S[0, 0], S[1, 1], S[2, 2]])
    k = int(np.argmax(candidates))
    if k == 0:
        w = 0.5 * np.sqrt(1.0 + tr)
        q = np.array([w, (S[2, 1] - S[1, 2]) / (4 * w), (S[0, 2] - S[2, 0]) / (4 * w),
                      (S[1, 0] - S[0, 1]) / (4 * w)])
    elif k == 1:
        x = 0.5 * np.sqrt(1.0 + 2 * S[0, 0] - tr)
        q = np.array([(S[2, 1] - S[1, 2]) / (4 * x), x, (S[0, 1] + S[1, 0]) / (4 * x),
                      (S[0, 2] + S[2, 0]) / (4 * x)])
    elif k == 2:
        y = 0.5 * np.sqrt(1.0 + 2 * S[1, 1] - tr)
        q = np.array([(S[0, 2] - S[2, 0]) / (4 * y), (S[0, 1] + S[1, 0]) / (4 * y), y,
                      (S[1, 2] + S[2, 1]) / (4 * y)])
    else:
        z = 0.5 * np.sqrt(1.0 + 2 * S[2, 2] - tr)
        q = np.array([(S[1, 0] - S[0, 1]) / (4 * z), (S[0, 2] + S[2, 0]) / (4 * z),
                      (S[1, 2] + S[2, 1]) / (4 * z), z])
    if q[0] < 0:
        q = -q
    return q / np.linalg.norm(q)


def quaternion_from_euler(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of the Euler angles of :func:`rotation_matrix_from_euler`."""
    return quaternion_from_matrix(rotation_matrix_from_euler(roll, pitch, yaw))


def euler_from_quaternion(q: np.ndarray) -> np.ndarray:
    """Euler angles (roll, pitch, yaw) [rad] of unit quaternions (..., 4)."""
    return euler_from_rotation_matrix(quaternion_to_matrix(q))


def skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrix: ``skew(a) @ b == cross(a, b)``."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def rigid_transform_matrix(offset: np.ndarray) -> np.ndarray:
    """6x6 matrix T moving a generalised force from point P to point Q = P + offset.

    With ``f_P = (F, M_P)``: ``f_Q = T @ f_P`` where ``M_Q = M_P - offset x F``. The transpose maps
    generalised velocities from Q to P: ``nu_P = T.T @ nu_Q`` (``v_P = v_Q + omega x (P - Q)``).
    Matrices of moments-about-a-point (added mass, damping, excitation) move from P to Q as
    ``A_Q = T @ A_P @ T.T`` and ``X_Q = T @ X_P``.
    """
    T = np.eye(6)
    T[3:6, 0:3] = -skew(np.asarray(offset, dtype=float))
    return T
