"""Radiation memory force by direct convolution over the velocity history (reference method).

``mu(t) = int_0^Tc K(tau) nu(t - tau) d tau``, the memory term of the Cummins equation, for the
6N generalised velocities ``nu`` (the radiation force is ``-A_inf nu' - mu``).

Discretisation:

- ``K`` is sampled at ``tau_m = m dt``; the velocity history is kept on the same uniform grid
  ``t_j = j dt`` in a ring buffer, filled after every accepted integrator step from the step's
  cubic Hermite interpolant of the velocity (values and accelerations at both ends), so the
  integrator's step size and the history grid are independent.
- At a stage time ``t`` with velocity ``nu`` (the stage's own value), let ``t_J`` be the last
  grid time not after the last accepted step. The lag interval ``[0, t - t_J]`` uses the
  trapezoid between ``K(0) nu`` and ``K(t - t_J) nu(t_J)``; the remaining lags
  ``t - t_J + m dt`` use the stored samples with ``K`` linearly interpolated at the shifted lags
  (trapezoid). The velocity before t = 0 is zero (the bodies start from rest history).
- Accuracy needs ``t - t_J`` small compared with the shortest period of interest, which is why
  the simulation limits the step to a few ``dt`` when this method is used.
"""

from __future__ import annotations

import numpy as np
from numba import njit


class ConvolutionMemory:
    """Mutable history and evaluation of the memory integral.

    Parameters
    ----------
    kernel : (n_lag, n, n) ``K(m dt)``, m = 0 .. n_lag - 1 [SI].
    dt : float, spacing of the kernel and history grids [s].
    max_step : largest integrator step [s]; sizes the ring buffer.
    """

    def __init__(self, kernel: np.ndarray, dt: float, max_step: float | None = None):
        kernel = np.asarray(kernel, dtype=float)
        self.n_lag, self.n = kernel.shape[0], kernel.shape[1]
        # one zero sample past the cut-off, so that interpolated lags reach the last sample
        self.kernel = np.concatenate([kernel, np.zeros((1, self.n, self.n))], axis=0)
        self.dt = float(dt)
        # samples written by one step must not overwrite those still needed inside it
        ahead = 4 if max_step is None or not np.isfinite(max_step) else int(np.ceil(max_step / dt)) + 4
        self.capacity = self.n_lag + ahead
        self.history = np.zeros((self.capacity, self.n))
        self.count = 0                     # number of grid samples stored (indices 0 .. count-1)
        self._weights_cache: dict[int, np.ndarray] = {}

    # -- history ----------------------------------------------------------------------------
    def start(self, velocity0: np.ndarray) -> None:
        """Reset the history with the velocity at t = 0."""
        self.history[:] = 0.0
        self.history[0] = velocity0
        self.count = 1

    def append_step(self, t0: float, v0: np.ndarray, a0: np.ndarray,
                    t1: float, v1: np.ndarray, a1: np.ndarray) -> None:
        """Store the velocity at every grid time in (t0, t1] from the step's Hermite cubic.

        v0, v1 : velocities at the step ends; a0, a1 : their time derivatives (accelerations).
        """
        h = t1 - t0
        first = self.count
        last = int(np.floor(t1 / self.dt + 1e-9))
        for j in range(first, last + 1):
            s = (j * self.dt - t0) / h
            s = min(max(s, 0.0), 1.0)
            h00 = 2 * s**3 - 3 * s**2 + 1
            h10 = s**3 - 2 * s**2 + s
            h01 = -2 * s**3 + 3 * s**2
            h11 = s**3 - s**2
            self.history[j % self.capacity] = h00 * v0 + h10 * h * a0 + h01 * v1 + h11 * h * a1
        self.count = max(self.count, last + 1)

    # -- evaluation ---------------------------------------------------------------------------
    def _interpolated_kernel(self, lag: float) -> np.ndarray:
        x = lag / self.dt
        i = int(np.floor(x))
        if i >= self.n_lag:
            return np.zeros((self.n, self.n))
        f = x - i
        return (1.0 - f) * self.kernel[i] + f * self.kernel[i + 1]

    def integral(self, t: float, velocity: np.ndarray) -> np.ndarray:
        """Memory integral ``mu(t)`` (n,) given the current velocity ``velocity`` at time t."""
        newest = self.count - 1
        j_last = min(newest, int(np.floor(t / self.dt + 1e-9)))
        delta = t - j_last * self.dt
        if delta < 0.0:
            delta = 0.0
        v_last = self.history[j_last % self.capacity]
        k0 = self.kernel[0]
        k_delta = self._interpolated_kernel(delta)
        total = 0.5 * delta * (k0 @ velocity + k_delta @ v_last)
        # remaining lags: delta + m dt, m = 0..M, samples j_last - m
        x = delta / self.dt
        i0 = int(np.floor(x))
        f = x - i0
        m_max = min(j_last, self.n_lag - 1 - i0)
        if m_max < 0:
            return total
        shifted = (1.0 - f) * self.kernel[i0:i0 + m_max + 1] + f * self.kernel[i0 + 1:i0 + m_max + 2]
        indices = (j_last - np.arange(m_max + 1)) % self.capacity
        samples = self.history[indices]
        weights = np.full(m_max + 1, self.dt)
        weights[0] *= 0.5
        weights[-1] *= 0.5
        if m_max == 0:
            weights[0] = 0.0
        total += np.einsum("m,mij,mj->i", weights, shifted, samples)
        return total


# -- compiled kernels ---------------------------------------------------------------------------
# The same scheme as ConvolutionMemory, over the significant entries only: ``rows``, ``cols``
# (n_e,) and ``kernels`` (n_e, n_lag + 1) with a zero sample appended; ``history`` is the ring
# buffer (capacity, n) and ``count`` a one-element array holding the number of stored samples.

def significant_kernel_entries(kernel: np.ndarray, threshold: float = 1e-3, reference: np.ndarray | None = None
                               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rows, columns and padded kernels of the non-zero entries of ``kernel`` whose peak exceeds
    ``threshold`` times ``sqrt(peak_kk peak_jj)`` of the full kernels ``reference`` (default:
    ``kernel`` itself; see ``retardation.significant_entries``). Pass the full kernels when
    ``kernel`` holds only the entries a state-space fit left over: their own diagonal may be
    zero, which would otherwise drop every left-over coupling entry."""
    from .retardation import significant_entries
    peak = np.abs(kernel).max(axis=0)
    if threshold > 0:
        scale_peak = peak if reference is None else np.abs(reference).max(axis=0)
        mask = significant_entries(scale_peak, threshold) & (peak > 0)
    else:
        mask = peak > 0
    rows, cols = np.nonzero(mask)
    padded = np.zeros((len(rows), kernel.shape[0] + 1))
    padded[:, :-1] = kernel[:, rows, cols].T
    return rows.astype(np.int64), cols.astype(np.int64), padded


@njit(cache=True)
def _history_part(rows, cols, kernels, dt, history, j_last, delta, out):
    """Add ``sum_m w_m K(delta + m dt) nu(t_J - m dt)`` (the stored samples) to ``out``.

    Trapezoid weights w_m (1/2 at m = 0 and m_max), K interpolated linearly between its
    samples. Four entries at a time, each with its own sum in the same order as one entry
    alone (so the result is the same to the last bit): the four independent sums hide the
    latency of the floating-point additions, which bounds a single running sum."""
    n_lag = kernels.shape[1] - 1
    capacity = history.shape[0]
    x = delta / dt
    i0 = int(np.floor(x))
    f = x - i0
    m_max = min(j_last, n_lag - 1 - i0)
    if m_max <= 0:
        return
    last = j_last % capacity
    wrap = min(last, m_max - 1)        # lags 1 .. wrap at rows last - m, the rest at last - m + capacity
    end_row = (last - m_max) % capacity
    g = 1.0 - f
    n_e = rows.shape[0]
    e = 0
    while e + 4 <= n_e:
        K0, K1, K2, K3 = kernels[e], kernels[e + 1], kernels[e + 2], kernels[e + 3]
        c0, c1, c2, c3 = cols[e], cols[e + 1], cols[e + 2], cols[e + 3]
        s0 = 0.5 * (g * K0[i0] + f * K0[i0 + 1]) * history[last, c0]
        s1 = 0.5 * (g * K1[i0] + f * K1[i0 + 1]) * history[last, c1]
        s2 = 0.5 * (g * K2[i0] + f * K2[i0 + 1]) * history[last, c2]
        s3 = 0.5 * (g * K3[i0] + f * K3[i0 + 1]) * history[last, c3]
        for m in range(1, m_max):
            r = last - m if m <= wrap else last - m + capacity
            i = i0 + m
            s0 += (g * K0[i] + f * K0[i + 1]) * history[r, c0]
            s1 += (g * K1[i] + f * K1[i + 1]) * history[r, c1]
            s2 += (g * K2[i] + f * K2[i + 1]) * history[r, c2]
            s3 += (g * K3[i] + f * K3[i + 1]) * history[r, c3]
        i = i0 + m_max
        s0 += 0.5 * (g * K0[i] + f * K0[i + 1]) * history[end_row, c0]
        s1 += 0.5 * (g * K1[i] + f * K1[i + 1]) * history[end_row, c1]
        s2 += 0.5 * (g * K2[i] + f * K2[i + 1]) * history[end_row, c2]
        s3 += 0.5 * (g * K3[i] + f * K3[i + 1]) * history[end_row, c3]
        out[rows[e]] += dt * s0
        out[rows[e + 1]] += dt * s1
        out[rows[e + 2]] += dt * s2
        out[rows[e + 3]] += dt * s3
        e += 4
    for e in range(e, n_e):
        K = kernels[e]
        c = cols[e]
        total = 0.5 * (g * K[i0] + f * K[i0 + 1]) * history[last, c]
        for m in range(1, m_max):
            r = last - m if m <= wrap else last - m + capacity
            total += (g * K[i0 + m] + f * K[i0 + m + 1]) * history[r, c]
        total += 0.5 * (g * K[i0 + m_max] + f * K[i0 + m_max + 1]) * history[end_row, c]
        out[rows[e]] += dt * total


@njit(cache=True)
def _recent_part(rows, cols, kernels, dt, history, j_last, delta, velocity, out):
    """Add the trapezoid over the lags [0, delta] (current velocity to the last sample)."""
    n_lag = kernels.shape[1] - 1
    last = j_last % history.shape[0]
    x = delta / dt
    i0 = int(np.floor(x))
    f = x - i0
    for e in range(rows.shape[0]):
        K = kernels[e]
        k_delta = (1.0 - f) * K[i0] + f * K[i0 + 1] if i0 < n_lag else 0.0
        out[rows[e]] += 0.5 * delta * (K[0] * velocity[cols[e]] + k_delta * history[last, cols[e]])


@njit(cache=True)
def _last_sample(dt, count, t):
    """Index of the last stored sample not after t, and t minus its time (>= 0)."""
    j_last = min(count[0] - 1, int(np.floor(t / dt + 1e-9)))
    delta = t - j_last * dt
    return j_last, (delta if delta > 0.0 else 0.0)


@njit(cache=True)
def memory_integral_kernel(rows, cols, kernels, dt, history, count, t, velocity, out):
    """Compiled :meth:`ConvolutionMemory.integral`; writes ``mu`` (n,) into ``out``."""
    out[:] = 0.0
    j_last, delta = _last_sample(dt, count, t)
    _recent_part(rows, cols, kernels, dt, history, j_last, delta, velocity, out)
    _history_part(rows, cols, kernels, dt, history, j_last, delta, out)


@njit(cache=True)
def history_cache_kernel(rows, cols, kernels, dt, history, count, t0, h, cache):
    """Once per attempted step [t0, t0 + h]: the stored-history part of the memory integral at
    the fractions 0, 1/3, 2/3, 1 of the step, ``cache`` (4, n). The samples do not change during
    the step, and the history part is a smooth function of the stage time (the kernel is
    continuous), so the stages interpolate it with the cubic through these points
    (:func:`memory_integral_cached`) instead of convolving again: half the work of the 8 stages.
    The direct evaluation interpolates K linearly between its samples, so as a function of the
    stage time it is piecewise linear with kinks every dt; the cubic follows the smooth exact
    convolution instead. Both are within the scheme's own discretisation error, of order
    (w_max dt)^2 / 8 (2e-3 of the memory force for w_max = 2.5 rad/s, dt = 0.05 s); whole runs
    with and without the cache agree to 1e-5 in the motions (tests/dynamics/test_compiled.py).
    """
    j_last, delta = _last_sample(dt, count, t0)
    for k in range(4):
        cache[k, :] = 0.0
        _history_part(rows, cols, kernels, dt, history, j_last, delta + k * h / 3.0, cache[k])


@njit(cache=True)
def memory_integral_cached(rows, cols, kernels, dt, history, count, t0, h, cache, t, velocity, out):
    """Memory integral at a stage time t in [t0, t0 + h] from the step's history cache."""
    j_last, delta0 = _last_sample(dt, count, t0)
    s = (t - t0) / h if h > 0.0 else 0.0
    a, b = s - 1.0 / 3.0, s - 2.0 / 3.0
    l0 = -4.5 * a * b * (s - 1.0)
    l1 = 13.5 * s * b * (s - 1.0)
    l2 = -13.5 * s * a * (s - 1.0)
    l3 = 4.5 * s * a * b
    for i in range(out.shape[0]):
        out[i] = l0 * cache[0, i] + l1 * cache[1, i] + l2 * cache[2, i] + l3 * cache[3, i]
    _recent_part(rows, cols, kernels, dt, history, j_last, delta0 + (t - t0), velocity, out)


@njit(cache=True)
def append_history_kernel(dt, history, count, t0, v0, a0, t1, v1, a1):
    """Compiled :meth:`ConvolutionMemory.append_step` (Hermite cubic over the step)."""
    capacity = history.shape[0]
    h = t1 - t0
    first = count[0]
    last = int(np.floor(t1 / dt + 1e-9))
    for j in range(first, last + 1):
        s = (j * dt - t0) / h
        s = min(max(s, 0.0), 1.0)
        h00 = 2 * s**3 - 3 * s**2 + 1
        h10 = s**3 - 2 * s**2 + s
        h01 = -2 * s**3 + 3 * s**2
        h11 = s**3 - s**2
        row = j % capacity
        for i in range(history.shape[1]):
            history[row, i] = h00 * v0[i] + h10 * h * a0[i] + h01 * v1[i] + h11 * h * a1[i]
    if last + 1 > count[0]:
        count[0] = last + 1
