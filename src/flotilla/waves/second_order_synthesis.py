"""Second-order wave forces on a time grid, from wave components and a QTF (pure numpy).

Convention (``docs/conventions.md``, "Second-order wave loads"): components of complex
amplitude ``A_i = a_i exp(i p_i)`` at the global origin and frequency ``w_i`` give::

    F-(t) = Re sum_i sum_j A_i conj(A_j) Q-_ij exp(-i (w_i - w_j) t)      (mean and slow drift)
    F+(t) = Re sum_i sum_j A_i A_j       Q+_ij exp(-i (w_i + w_j) t)      (sum frequency)

over all ordered pairs, with the transfer matrix ``Q_ij = Q(w_i, w_j, b_i, b_j)`` of the
components (``QuadraticTransferFunction.at_components``), shape (n, n, n_dofs).

Method. When the frequencies are commensurate, ``w_i = w_0 + m_i dw`` with integers ``m_i``
(the sea repeats with period ``2 pi / dw``), the n^2 pair terms collapse once onto the
distinct difference (or sum) harmonics ``k = m_i - m_j`` (``m_i + m_j``)::

    F-(t) = Re sum_k H_k exp(-i k dw t),  H_k = sum_{m_i - m_j = k} A_i conj(A_j) Q-_ij

and the harmonic sum is evaluated by one FFT when the time grid is uniform with a step that
divides the period (``N = 2 pi / (dw dt)`` an integer; the record is the FFT's output, tiled),
otherwise directly over the at most ``2 max(m) + 1`` harmonics (cost ``n_times x n_harmonics``,
never a double loop per time step). Frequencies that are not commensurate fall back to an exact
matrix form, ``Re sum_i E_i(t) sum_j Q_ij conj(E_j(t))`` with ``E_i = A_i exp(-i w_i t)``
(cost ``n_times x n^2``). Every path is exact to round-off; ``direct_double_sum`` is the
literal double sum, kept as the reference of the tests.

Newman's approximation (:func:`newman_force`) is OpenFAST HydroDyn's geometric-mean form
(Standing's version): ``F = |sum_{Q_ii > 0} A_i sqrt(Q_ii) E_i|^2 - |sum_{Q_ii < 0} A_i
sqrt(-Q_ii) E_i|^2``, i.e. the full difference QTF ``Q_ij = sign sqrt(|Q_ii Q_jj|)`` for
diagonal values of the same sign and 0 otherwise (:func:`newman_transfer`); it has difference
frequencies only (no ``2 w`` content) and the exact mean ``sum a_i^2 Q_ii``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["complex_amplitudes", "commensurate_grid", "difference_frequency_force",
           "sum_frequency_force", "mean_drift_force", "newman_transfer", "newman_force",
           "direct_double_sum", "CommensurateGrid"]

_COMMENSURATE_RTOL = 1e-12
"""Largest |w_i - (w_0 + m_i dw)| relative to max(w) for frequencies to count as on a grid."""
_MAX_FFT_LENGTH = 1 << 24
_MAX_DIVISOR = 1024
_CHUNK_ELEMENTS = 1 << 21


class CommensurateGrid(NamedTuple):
    """Frequencies ``w_i = reference + index[i] * step`` [rad/s]."""

    reference: float
    step: float
    index: np.ndarray


def complex_amplitudes(amplitudes, phases) -> np.ndarray:
    """``A_i = a_i exp(i p_i)``: amplitudes [m], phases [rad] at the global origin."""
    return np.asarray(amplitudes, dtype=float) * np.exp(1j * np.asarray(phases, dtype=float))


def commensurate_grid(frequencies, step: float | None = None) -> CommensurateGrid | None:
    """The grid ``w_i = w_0 + m_i step`` of the frequencies [rad/s], or None if there is none.

    ``step`` [rad/s] is checked when given; otherwise it is the smallest spacing of the
    distinct frequencies divided by 1, 2, ..., 1024, the first that fits.
    """
    w = np.asarray(frequencies, dtype=float).ravel()
    reference = float(w.min())
    tolerance = _COMMENSURATE_RTOL * max(float(np.abs(w).max()), 1e-300)
    if step is not None:
        candidates = [float(step)]
    else:
        distinct = np.unique(w)
        if len(distinct) == 1:
            return CommensurateGrid(reference, 1.0, np.zeros(len(w), dtype=int))
        smallest = float(np.min(np.diff(distinct)))
        candidates = [smallest / k for k in range(1, _MAX_DIVISOR + 1)]
    for candidate in candidates:
        if not candidate > 0:
            continue
        index = np.rint((w - reference) / candidate)
        if np.all(np.abs(w - (reference + index * candidate)) <= tolerance):
            return CommensurateGrid(reference, candidate, index.astype(np.int64))
    return None


def _uniform_step(times: np.ndarray) -> float | None:
    if len(times) < 2:
        return None
    steps = np.diff(times)
    dt = (times[-1] - times[0]) / (len(times) - 1)
    if dt > 0 and np.all(np.abs(steps - dt) <= 1e-9 * dt):
        return float(dt)
    return None


def _harmonic_sum(coefficients: np.ndarray, harmonics: np.ndarray, grid_step: float,
                  carrier: float, times: np.ndarray) -> np.ndarray:
    """``sum_k c_k exp(-i (carrier + harmonics_k step) t)`` at ``times``: (n_times, n_dofs).

    ``coefficients`` (n_k, n_dofs) complex, ``harmonics`` (n_k,) distinct integers.
    """
    n_times = len(times)
    out = np.zeros((n_times, coefficients.shape[1]), dtype=complex)
    if len(harmonics) == 0 or n_times == 0:
        return out
    dt = _uniform_step(times)
    if dt is not None:
        periods = 2.0 * np.pi / (grid_step * dt)
        length = int(round(periods))
        if (length >= 1 and abs(periods - length) <= 1e-9 * periods
                and length <= min(_MAX_FFT_LENGTH, max(16 * n_times, 4096))):
            start = times[0]
            spectrum = np.zeros((length, coefficients.shape[1]), dtype=complex)
            shifted = coefficients * np.exp(-1j * harmonics * grid_step * start)[:, None]
            np.add.at(spectrum, np.mod(harmonics, length), shifted)
            record = np.fft.fft(spectrum, axis=0)                      # sum_k x_k e^{-2 pi i k n / N}
            values = record[np.arange(n_times) % length]
            return values * np.exp(-1j * carrier * times)[:, None]
    return _frequency_sum(coefficients, carrier + harmonics * grid_step, times)


def _frequency_sum(coefficients: np.ndarray, frequencies: np.ndarray, times: np.ndarray) -> np.ndarray:
    """``sum_k c_k exp(-i frequencies_k t)`` at ``times``: (n_times, n_dofs), any frequencies.

    On a uniform time grid the phase matrix of one block of ``B`` samples is computed once and
    each later block advances the coefficients by ``exp(-i nu (t_q - t_0))`` (evaluated
    directly, not accumulated): ``n_times x n_k`` multiply-adds and ``B x n_k`` exponentials.
    """
    n_times, n_k = len(times), len(frequencies)
    out = np.zeros((n_times, coefficients.shape[1]), dtype=complex)
    if n_k == 0 or n_times == 0:
        return out
    dt = _uniform_step(times)
    if dt is None:
        chunk = max(1, _CHUNK_ELEMENTS // n_k)
        for begin in range(0, n_times, chunk):
            t = times[begin:begin + chunk]
            out[begin:begin + chunk] = np.exp(-1j * np.outer(t, frequencies)) @ coefficients
        return out
    block = int(min(n_times, max(64, np.sqrt(n_times * 16))))
    local = np.exp(-1j * np.outer(np.arange(block) * dt, frequencies))           # (B, n_k)
    for begin in range(0, n_times, block):
        start = times[0] + begin * dt
        count = min(block, n_times - begin)
        advanced = coefficients * np.exp(-1j * frequencies * start)[:, None]
        out[begin:begin + count] = local[:count] @ advanced
    return out


def _pair_sum(amplitude: np.ndarray, frequencies: np.ndarray, transfer: np.ndarray,
              times: np.ndarray, kind: str, grid: CommensurateGrid | None) -> np.ndarray:
    """Re of the double sum for ``kind`` 'difference' or 'sum' (see the module docstring)."""
    second = np.conj(amplitude) if kind == "difference" else amplitude
    products = amplitude[:, None, None] * second[None, :, None] * transfer    # (n, n, d)
    n_dofs = transfer.shape[2]
    if grid is not None:
        m = grid.index
        pair = (m[:, None] - m[None, :]) if kind == "difference" else (m[:, None] + m[None, :])
        harmonics, inverse = np.unique(pair.ravel(), return_inverse=True)
        coefficients = np.zeros((len(harmonics), n_dofs), dtype=complex)
        np.add.at(coefficients, inverse, products.reshape(-1, n_dofs))
        carrier = 0.0 if kind == "difference" else 2.0 * grid.reference
        return _harmonic_sum(coefficients, harmonics, grid.step, carrier, times).real
    out = np.zeros((len(times), n_dofs))
    n = len(amplitude)
    # sum_i E_i(t) sum_j c_ij E'_j(t), c_ij = A_i A'_j Q_ij: one matrix product for all DOFs
    stacked = np.transpose(products, (1, 2, 0)).reshape(n, n_dofs * n)        # [j, (dof, i)]
    chunk = max(1, _CHUNK_ELEMENTS // max(n * n_dofs, 1))
    for begin in range(0, len(times), chunk):
        t = times[begin:begin + chunk]
        first = np.exp(-1j * np.outer(t, frequencies))                         # (T, n)
        other = np.conj(first) if kind == "difference" else first
        inner = (other @ stacked).reshape(len(t), n_dofs, n)                  # [t, dof, i]
        out[begin:begin + chunk] = np.einsum("ti,tdi->td", first, inner).real
    return out


def _inputs(amplitudes, frequencies, phases, transfer, times):
    amplitude = complex_amplitudes(amplitudes, phases).ravel()
    frequencies = np.asarray(frequencies, dtype=float).ravel()
    transfer = np.asarray(transfer, dtype=complex)
    times = np.atleast_1d(np.asarray(times, dtype=float))
    n = len(amplitude)
    if frequencies.shape != (n,):
        raise ValueError(f"frequencies must have shape ({n},), got {frequencies.shape}")
    if transfer.ndim == 2:
        transfer = transfer[:, :, None]
    if transfer.shape[:2] != (n, n):
        raise ValueError(f"transfer must have shape ({n}, {n}, n_dofs), got {transfer.shape}")
    return amplitude, frequencies, transfer, times


def difference_frequency_force(amplitudes, frequencies, phases, transfer, times, *,
                               frequency_step: float | None = None,
                               include_mean: bool = True) -> np.ndarray:
    """Mean and slowly varying force ``F-(t)`` [N, N m] on ``times`` [s]: (n_times, n_dofs).

    Parameters
    ----------
    amplitudes, frequencies, phases : (n,) [m], [rad/s], [rad] of the components.
    transfer : (n, n, n_dofs) complex, ``Q-(w_i, w_j, b_i, b_j)`` [N/m^2, N/m].
    times : (n_times,) [s].
    frequency_step : the grid step of commensurate frequencies [rad/s] (inferred if None).
    include_mean : False to leave out the pairs of equal frequency (the mean drift).
    """
    amplitude, frequencies, transfer, times = _inputs(amplitudes, frequencies, phases, transfer, times)
    grid = commensurate_grid(frequencies, frequency_step)
    if not include_mean:
        same = np.abs(frequencies[:, None] - frequencies[None, :]) <= \
            _COMMENSURATE_RTOL * np.abs(frequencies).max()
        transfer = np.where(same[:, :, None], 0.0, transfer)
    return _pair_sum(amplitude, frequencies, transfer, times, "difference", grid)


def sum_frequency_force(amplitudes, frequencies, phases, transfer, times, *,
                        frequency_step: float | None = None) -> np.ndarray:
    """Sum-frequency force ``F+(t)`` [N, N m] on ``times`` [s]: (n_times, n_dofs).
    ``transfer`` is ``Q+(w_i, w_j, b_i, b_j)`` (n, n, n_dofs); other arguments as
    :func:`difference_frequency_force`."""
    amplitude, frequencies, transfer, times = _inputs(amplitudes, frequencies, phases, transfer, times)
    grid = commensurate_grid(frequencies, frequency_step)
    return _pair_sum(amplitude, frequencies, transfer, times, "sum", grid)


def mean_drift_force(amplitudes, frequencies, phases, transfer) -> np.ndarray:
    """Mean force [N, N m] (n_dofs,): ``Re sum_{w_i = w_j} A_i conj(A_j) Q-_ij``; for
    components of distinct frequencies ``sum_i a_i^2 Re Q-_ii``."""
    amplitude, frequencies, transfer, _ = _inputs(amplitudes, frequencies, phases, transfer, 0.0)
    same = np.abs(frequencies[:, None] - frequencies[None, :]) <= \
        _COMMENSURATE_RTOL * np.abs(frequencies).max()
    products = amplitude[:, None, None] * np.conj(amplitude)[None, :, None] * transfer
    return np.sum(np.where(same[:, :, None], products, 0.0), axis=(0, 1)).real


def newman_transfer(diagonal) -> np.ndarray:
    """Newman's difference QTF (n, n, n_dofs) from the mean drift coefficients ``Q_ii``
    (n, n_dofs) [N/m^2, N/m] of the components: ``sqrt(Q_ii Q_jj)`` when both are positive,
    ``-sqrt(Q_ii Q_jj)`` when both are negative, 0 when their signs differ (OpenFAST
    HydroDyn's form)."""
    q = np.asarray(diagonal, dtype=float)
    if q.ndim == 1:
        q = q[:, None]
    positive = np.sqrt(np.clip(q, 0.0, None))
    negative = np.sqrt(np.clip(-q, 0.0, None))
    return (positive[:, None, :] * positive[None, :, :] - negative[:, None, :] * negative[None, :, :]
            ).astype(complex)


def newman_force(amplitudes, frequencies, phases, diagonal, times, *,
                 frequency_step: float | None = None) -> np.ndarray:
    """Slow drift by Newman's approximation [N, N m] on ``times``: (n_times, n_dofs).

    ``diagonal`` (n, n_dofs): the mean drift coefficients ``Re Q-(w_i, w_i, b_i, b_i)`` of the
    components [N/m^2, N/m]. Computed as two first-order-like sums (module docstring), so the
    cost is that of a linear synthesis.
    """
    amplitude = complex_amplitudes(amplitudes, phases).ravel()
    frequencies = np.asarray(frequencies, dtype=float).ravel()
    times = np.atleast_1d(np.asarray(times, dtype=float))
    q = np.asarray(diagonal, dtype=float)
    if q.ndim == 1:
        q = q[:, None]
    if q.shape[0] != len(amplitude):
        raise ValueError(f"diagonal must have shape ({len(amplitude)}, n_dofs), got {q.shape}")
    positive = amplitude[:, None] * np.sqrt(np.clip(q, 0.0, None))
    negative = amplitude[:, None] * np.sqrt(np.clip(-q, 0.0, None))
    grid = commensurate_grid(frequencies, frequency_step)
    if grid is not None:
        p = _harmonic_sum(positive, grid.index, grid.step, grid.reference, times)
        n = _harmonic_sum(negative, grid.index, grid.step, grid.reference, times)
    else:
        p = _frequency_sum(positive, frequencies, times)
        n = _frequency_sum(negative, frequencies, times)
    return np.abs(p) ** 2 - np.abs(n) ** 2


def direct_double_sum(amplitudes, frequencies, phases, transfer, times, kind: str) -> np.ndarray:
    """The literal double sum over ordered pairs (``kind`` 'difference' or 'sum'), one pair at
    a time: the O(n^2 n_times) reference the fast paths are tested against."""
    amplitude, frequencies, transfer, times = _inputs(amplitudes, frequencies, phases, transfer, times)
    out = np.zeros((len(times), transfer.shape[2]))
    for i in range(len(amplitude)):
        for j in range(len(amplitude)):
            if kind == "difference":
                coefficient = amplitude[i] * np.conj(amplitude[j]) * transfer[i, j]
                frequency = frequencies[i] - frequencies[j]
            elif kind == "sum":
                coefficient = amplitude[i] * amplitude[j] * transfer[i, j]
                frequency = frequencies[i] + frequencies[j]
            else:
                raise ValueError(f"kind must be 'difference' or 'sum', got {kind!r}")
            out += (coefficient[None, :] * np.exp(-1j * frequency * times)[:, None]).real
    return out
