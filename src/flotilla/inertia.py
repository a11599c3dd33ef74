"""The inertia of the bodies: ``M_rb(S) + A_inf``, one formula for both engines, the statics,
the frequency domain and the model.

``M_rb(S)`` (6B, 6B) is block-diagonal: per body ``m I_3`` (translations) and the inertia
tensor about the CoG in global axes ``I_G = S I S^T`` (rotations), with ``S`` (3, 3) the
body-to-global rotation and ``I`` (3, 3) [kg m^2] the tensor in body axes; ``A_inf`` (6B, 6B)
[kg, kg m, kg m^2] is the infinite-frequency added mass (global axes, at rest).
:func:`mass_matrix_kernel` is compiled (it allocates nothing: the right-hand side calls it) and
:func:`mass_matrix` is its numpy front.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def mass_matrix_kernel(added_mass, mass, inertia_cog, rotation, matrix, inertia_global):
    """``M_rb(S) + A_inf`` (6B, 6B) into matrix (``EquationsOfMotion.mass_matrix``) and the
    inertia tensors about the CoGs in global axes ``S I S^T`` into inertia_global (B, 3, 3);
    added_mass A_inf (6B, 6B), mass (B,) [kg], inertia_cog (B, 3, 3) [kg m^2] in body axes.
    Element loops, not ``matrix[:] = added_mass``: numba's array assignment cannot rule out
    overlap and costs over a microsecond here."""
    for i in range(added_mass.shape[0]):
        for j in range(added_mass.shape[1]):
            matrix[i, j] = added_mass[i, j]
    for b in range(mass.shape[0]):
        S = rotation[b]
        inertia = inertia_cog[b]
        ig = inertia_global[b]
        for k in range(3):
            for l in range(3):
                acc = 0.0
                for p in range(3):
                    acc += S[k, p] * (inertia[p, 0] * S[l, 0] + inertia[p, 1] * S[l, 1] + inertia[p, 2] * S[l, 2])
                ig[k, l] = acc
        i = 6 * b
        for k in range(3):
            matrix[i + k, i + k] += mass[b]
            for l in range(3):
                matrix[i + 3 + k, i + 3 + l] += ig[k, l]


def mass_matrix(mass: np.ndarray, inertia: np.ndarray, rotation: np.ndarray | None = None,
                added_mass: np.ndarray | None = None) -> np.ndarray:
    """``M_rb(S) + A_inf`` (6B, 6B): mass (B,) [kg], inertia (B, 3, 3) [kg m^2] in body axes,
    rotation (B, 3, 3) (identity, the rest orientation, if None), added_mass (6B, 6B) (zeros if
    None)."""
    return mass_matrix_and_inertia(mass, inertia, rotation, added_mass)[0]


def mass_matrix_and_inertia(mass: np.ndarray, inertia: np.ndarray, rotation: np.ndarray | None = None,
                            added_mass: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """:func:`mass_matrix` and the inertia tensors about the CoGs in global axes ``S I S^T``
    (B, 3, 3) [kg m^2]."""
    mass = np.ascontiguousarray(mass, dtype=float).reshape(-1)
    b = mass.shape[0]
    rotation = np.broadcast_to(np.eye(3), (b, 3, 3)) if rotation is None else rotation
    added = np.zeros((6 * b, 6 * b)) if added_mass is None else added_mass
    matrix = np.empty((6 * b, 6 * b))
    inertia_global = np.empty((b, 3, 3))
    mass_matrix_kernel(np.ascontiguousarray(added, dtype=float), mass,
                       np.ascontiguousarray(inertia, dtype=float).reshape(b, 3, 3),
                       np.ascontiguousarray(rotation, dtype=float).reshape(b, 3, 3), matrix, inertia_global)
    return matrix, inertia_global
