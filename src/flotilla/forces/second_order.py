"""Second-order wave loads as series of harmonics: the mean and slowly varying drift (mean drift
alone, Newman's approximation or the full difference-frequency QTF) and the sum-frequency force.

Convention (``docs/conventions.md``, "Second-order wave loads"): components of complex amplitude
``A_i = a_i exp(i p_i)`` at the global origin give, over all ordered pairs,

    F-(t) = Re sum_i sum_j A_i conj(A_j) Q-_ij exp(-i (w_i - w_j) t),
    F+(t) = Re sum_i sum_j A_i A_j       Q+_ij exp(-i (w_i + w_j) t).

Since ``Q-`` is Hermitian and ``Q+`` symmetric, the pairs (i, j) and (j, i) are one harmonic:
``F-`` is the harmonics ``X = |A_i|^2 Q-_ii`` at frequency 0 and ``X = 2 A_i conj(A_j) Q-_ij``
at ``w_i - w_j`` for ``i > j``; ``F+`` is ``A_i^2 Q+_ii`` at ``2 w_i`` and ``2 A_i A_j Q+_ij``
at ``w_i + w_j`` for ``i < j``. Harmonics of one frequency are merged (a sea on a uniform
frequency grid has few distinct differences). Each series is a
:class:`~flotilla.forces.excitation.ExcitationModel`, so both engines treat it exactly as the
first-order excitation: the reference engine sums it (``forces.excitation.excitation_force``),
the compiled one synthesises it once on a time grid and interpolates
(``forces.excitation_grid``), with the same start-up ramp.

The forces stay in the global frame at the rest position (as the first order, seed 000); a
body's transfer functions are moved to its centre of gravity and, when a database body is
reused at another horizontal position (``hydrodynamics.interaction: false``), shifted in phase
by ``exp(i (k_i - k_j) . d)`` (difference) or ``exp(i (k_i + k_j) . d)`` (sum).

Drift models (``hydrodynamics.second_order.drift``):

- ``mean``: the harmonic at frequency 0 only, from the mean drift coefficients
  ``Q-(w_i, w_i, b_i, b_i)`` of each component: ``F = sum_i a_i^2 Q-_ii``.
- ``newman``: ``Q-_ij = sign sqrt(|Q-_ii Q-_jj|)`` for diagonal values of the same sign, 0
  otherwise (OpenFAST HydroDyn's geometric mean, ``waves.second_order_synthesis.newman_transfer``;
  components of different directions use their own diagonals), so no ``2 w`` content and the
  exact mean.
- ``full_qtf``: ``Q-(w_i, w_j, b_i, b_j)`` interpolated on the QTF's bi-frequency and heading grids.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..waves.second_order_synthesis import newman_transfer
from .excitation import ExcitationModel

DRIFT_MODELS = ("none", "mean", "newman", "full_qtf")
"""The values of ``hydrodynamics.second_order.drift``."""

_MERGE_RTOL = 1e-12
"""Harmonics whose frequencies differ by at most this times the largest one are merged."""


def no_harmonics(n_dofs: int, ramp_duration: float = 0.0) -> ExcitationModel:
    """An empty series (no second-order load) over ``n_dofs`` generalised coordinates."""
    return ExcitationModel(np.zeros(0), np.zeros((0, n_dofs), dtype=complex), float(ramp_duration))


@dataclass(frozen=True)
class SecondOrderLoads:
    """The second-order wave loads of a model.

    drift : the mean and slow drift as harmonics (``omega >= 0``) [N, N m] over the model's 6B
        DOFs (moments about the CoGs, global axes); empty without drift.
    sum_frequency : the sum-frequency force as harmonics; empty without it.
    attributes : what ran and from which data, for the results' attributes
        (``second_order_drift``, ``second_order_drift_data``, ...).
    """

    drift: ExcitationModel
    sum_frequency: ExcitationModel
    attributes: dict = field(default_factory=dict)

    @staticmethod
    def none(n_dofs: int, ramp_duration: float = 0.0) -> "SecondOrderLoads":
        """No second-order load."""
        return SecondOrderLoads(no_harmonics(n_dofs, ramp_duration), no_harmonics(n_dofs, ramp_duration),
                                {"second_order_drift": "none", "second_order_sum_frequency": "none"})

    def mean_drift(self) -> np.ndarray:
        """(6B,) the mean drift force [N, N m]: the zero-frequency harmonic."""
        zero = self.drift.omega == 0.0
        return self.drift.amplitudes[zero].real.sum(axis=0)


def _merged(omega: np.ndarray, amplitudes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Harmonics of equal frequency merged (their complex amplitudes summed), zeros dropped."""
    if omega.size == 0:
        return omega, amplitudes
    scale = max(float(np.abs(omega).max()), 1e-300)
    keys = np.round(omega / (_MERGE_RTOL * scale)).astype(np.int64)
    unique, inverse = np.unique(keys, return_inverse=True)
    merged = np.zeros((len(unique), amplitudes.shape[1]), dtype=complex)
    np.add.at(merged, inverse, amplitudes)
    frequency = np.zeros(len(unique))
    np.add.at(frequency, inverse, omega)
    frequency /= np.bincount(inverse)
    keep = np.any(merged != 0.0, axis=1)
    return frequency[keep], merged[keep]


def difference_harmonics(amplitude: np.ndarray, omega: np.ndarray, transfer: np.ndarray
                         ) -> tuple[np.ndarray, np.ndarray]:
    """The harmonics of ``F-`` (module docstring): frequencies (n_h,) >= 0 [rad/s] and complex
    amplitudes (n_h, m) [N, N m] from the components' complex amplitudes ``amplitude`` (n,) [m],
    frequencies ``omega`` (n,) [rad/s] and a Hermitian transfer matrix ``transfer`` (n, n, m)
    [N/m^2, N/m]."""
    i, j = np.tril_indices(len(omega))
    factor = np.where(i == j, 1.0, 2.0)[:, None]
    values = factor * (amplitude[i] * np.conj(amplitude[j]))[:, None] * transfer[i, j]
    difference = omega[i] - omega[j]
    negative = difference < 0.0          # the same harmonic at |w|, conjugate amplitude
    values[negative] = np.conj(values[negative])
    return _merged(np.abs(difference), values)


def sum_harmonics(amplitude: np.ndarray, omega: np.ndarray, transfer: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
    """The harmonics of ``F+`` (module docstring), as :func:`difference_harmonics` for a
    symmetric transfer matrix (n, n, m)."""
    i, j = np.triu_indices(len(omega))
    factor = np.where(i == j, 1.0, 2.0)[:, None]
    values = factor * (amplitude[i] * amplitude[j])[:, None] * transfer[i, j]
    return _merged(omega[i] + omega[j], values)


def mean_harmonic(amplitude: np.ndarray, diagonal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The mean drift as one harmonic at frequency 0: ``sum_i |A_i|^2 Q-_ii`` (1, m) from the
    diagonal ``diagonal`` (n, m) [N/m^2, N/m]."""
    value = (np.abs(amplitude) ** 2) @ np.asarray(diagonal, dtype=float)
    return np.zeros(1), value[None, :].astype(complex)


def drift_transfer(model: str, diagonal: np.ndarray | None, full: np.ndarray | None) -> np.ndarray:
    """The difference transfer matrix (n, n, m) of the drift model ``newman`` (from the diagonal
    (n, m)) or ``full_qtf`` (``full`` itself)."""
    if model == "newman":
        return newman_transfer(diagonal)
    if model == "full_qtf":
        return full
    raise ValueError(f"drift model {model!r} has no transfer matrix (one of 'newman', 'full_qtf')")


def harmonics_model(omega: np.ndarray, amplitudes: np.ndarray, dof_map: np.ndarray, n_dofs: int,
                    ramp_duration: float) -> ExcitationModel:
    """The harmonics over the data's DOFs (n_h, m) placed in the model's ``n_dofs`` DOFs at
    ``dof_map`` (m,), as an :class:`ExcitationModel`."""
    full = np.zeros((len(omega), n_dofs), dtype=complex)
    full[:, dof_map] = amplitudes
    return ExcitationModel(np.asarray(omega, dtype=float).copy(), full, float(ramp_duration))


def translation_phase(wavenumber: np.ndarray, direction: np.ndarray, offset: np.ndarray, kind: str) -> np.ndarray:
    """(n, n) the phase factors of a body moved by the horizontal ``offset`` (2,) [m]:
    ``exp(i (k_i - k_j) . d)`` for ``kind`` ``difference``, ``exp(i (k_i + k_j) . d)`` for ``sum``
    (components' wavenumbers [rad/m] and directions [rad])."""
    phase = wavenumber * (np.cos(direction) * offset[0] + np.sin(direction) * offset[1])
    sign = -1.0 if kind == "difference" else 1.0
    return np.exp(1j * (phase[:, None] + sign * phase[None, :]))
