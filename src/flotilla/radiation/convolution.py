"""Radiation memory force by convolution over the velocity history.

``mu(t) = int_0^Tc K(tau) nu(t - tau) d tau``, the memory term of the Cummins equation, for the
6N generalised velocities ``nu`` (the radiation force is ``-A_inf nu' - mu``).

Discretisation (both engines):

- ``K`` is sampled at ``tau_m = m dt`` and drops linearly to zero over one more step: one zero
  sample is appended at ``Tc + dt`` (a continuous kernel; the trapezoid then gives the last
  stored sample its full weight). The velocity history is kept on the same uniform grid
  ``t_j = j dt`` in a ring buffer, filled after every accepted integrator step from the step's
  cubic Hermite interpolant of the velocity (values and accelerations at both ends), so the
  integrator's step size and the history grid are independent.
- At a stage time ``t`` with velocity ``nu`` (the stage's own value), let ``t_J`` be the last
  grid time not after the last accepted step. The lag interval ``[0, t - t_J]`` uses the
  trapezoid between ``K(0) nu`` and ``K(t - t_J) nu(t_J)``; the remaining lags
  ``t - t_J + m dt`` use the stored samples with ``K`` linearly interpolated at the shifted lags
  (trapezoid). The velocity before t = 0 is zero (the bodies start from rest history).
- Accuracy needs ``t - t_J`` small compared with the shortest period of interest, which is why
  the simulation limits the step to :data:`MAX_STEP_SAMPLES` kernel steps with this method.

:class:`ConvolutionMemory` evaluates this sum directly (the numpy reference, O(entries x lags)
per evaluation). The compiled engine evaluates *the same sum*, rearranged
(:func:`convolution_arrays`, :func:`memory_integral_kernel`):

- **Near part**, lags below ``P = block + ahead`` samples: the direct sum above on the kernel
  truncated there (its samples from P on set to zero), once per step at four fractions of the
  step and interpolated to the stages (:func:`history_cache_kernel`).
- **Far part**, lags from P on: it only needs velocities at least ``P - ahead`` samples old,
  and, with the kernel linear between its samples, it is *exactly* the linear interpolation in
  ``t`` of the grid sequence ``G_n = dt sum_{l >= P} K_l x_{n-l}`` (``x_j = nu_j``, half weight
  on ``x_0``, the trapezoid's end). ``G`` is computed ahead of the stored history, a block at a
  time, by overlap-save FFT convolution with a frequency-domain delay line of the input
  windows' spectra (Stockham 1966, Wefers 2015). ``ahead`` covers the longest step, so the
  blocks a step reads are always complete (:func:`advance_far_field`). The lags are partitioned
  non-uniformly (Gardner 1995): short blocks for the lags just past P, blocks a constant ratio
  longer further out (:func:`far_levels`), each level an overlap-save convolution of its own:
  ``O(entries x (ratio - 1) x levels)`` per sample, ``levels ~ log(lags / P) / log(ratio)``,
  instead of ``O(entries x lags)`` per evaluation.

The two agree with the direct sum to rounding (1e-12 relative, tests/radiation/
test_partitioned_convolution.py). The first block and the ratio are chosen by
:func:`choose_partition` to minimise the operation count per sample. FFTs inside numba come
from rocket-fft (pocketfft, the library numpy and scipy use).
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
import rocket_fft  # noqa: F401  (registers numpy.fft for numba: the far part's FFTs)
from numba import njit

MAX_STEP_SAMPLES = 4
"""With convolution radiation, the integrator step is limited to this many kernel steps."""


class ConvolutionMemory:
    """Mutable history and direct evaluation of the memory integral (the reference).

    Parameters
    ----------
    kernel : (n_lag, n, n) ``K(m dt)``, m = 0 .. n_lag - 1 [SI].
    dt : float, spacing of the kernel and history grids [s].
    max_step : largest integrator step [s]; sizes the ring buffer.
    """

    def __init__(self, kernel: np.ndarray, dt: float, max_step: float | None = None):
        kernel = np.asarray(kernel, dtype=float)
        n = kernel.shape[1]
        # the zero sample at Tc + dt (part of the kernel, see the module docstring) and one more
        # past it, so that interpolated lags reach the last sample
        self.kernel = np.concatenate([kernel, np.zeros((2, n, n))], axis=0)
        self.n_lag, self.n = kernel.shape[0] + 1, n
        self.dt = float(dt)
        # samples written by one step must not overwrite those still needed inside it
        ahead = 4 if max_step is None or not np.isfinite(max_step) else int(np.ceil(max_step / dt)) + 4
        self.capacity = self.n_lag + ahead
        self.history = np.zeros((self.capacity, self.n))
        self.count = 0                     # number of grid samples stored (indices 0 .. count-1)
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

ConvolutionArrays = namedtuple("ConvolutionArrays", [
    "rows", "cols", "near", "time_step", "ahead", "input_columns", "output_rows",
    "level_block", "level_parts", "level_spectra", "level_inputs", "spectra_re", "spectra_im", "n_inputs",
    "n_values",
])
"""The compiled convolution (:func:`convolution_arrays`). E significant entries ``(rows[e],
cols[e])``; ``near`` (E, P + 2) their kernels [SI] on lags 0 .. P - 1, then two zeros (the
near part); ``time_step`` dt [s]; ``ahead`` (:data:`FAR_AHEAD`); ``input_columns``,
``output_rows`` the velocities and forces that occur.

Far part: ``n_levels`` levels (0: none), level v with blocks of ``level_block[v]`` samples
for ``level_parts[v]`` partitions of lags starting at ``level_block[v] + ahead`` (the levels
tile the lags from P to the kernel's end, blocks
growing by a constant ratio: non-uniform partitioning, Gardner 1995). Flat, so that one type
serves any number of levels: ``spectra_re``, ``spectra_im`` (real and imaginary parts), at
``level_spectra[v]`` the (Q, E, block + 1) array of ``dt`` times the FFT (length 2 block) of
each partition (zero-padded); ``n_inputs`` the size of the input spectra's rings and
``n_values`` the length of each level's ring of ``G`` (:data:`ConvolutionState`). Immutable:
what a run changes is in :data:`ConvolutionState`."""

ConvolutionState = namedtuple("ConvolutionState", [
    "history", "count", "inputs_re", "inputs_im", "values", "state", "total_re", "total_im",
])
"""The run state of the compiled convolution (:func:`convolution_state`): ``history`` (rows, n)
[m/s, rad/s] the ring buffer of velocities on the grid ``j dt`` and ``count`` (1,) int the
samples stored; ``inputs_re``, ``inputs_im`` (n_inputs,) at ``level_inputs[v]`` the ring
(Q, n, block + 1) of the spectra of the last Q input windows; ``values`` (n_levels, n_values, n)
the rings of each level's ``G_n`` [N, N m]; ``state`` (n_levels,) int the next block of each
level; ``total_re``, ``total_im`` (n, largest block + 1) scratch of :func:`advance_far_field`
(allocated once: zeroing them per call cost more than the blocks)."""


def convolution_state(conv: ConvolutionArrays, history: np.ndarray, count: np.ndarray) -> ConvolutionState:
    """A fresh :data:`ConvolutionState` over the ring buffer ``history`` (rows, n) and its
    ``count`` (1,) int (kept, not copied); the far part is computed by :func:`restart_far_field`."""
    n = history.shape[1]
    largest = max((int(b) for b in conv.level_block), default=0)
    return ConvolutionState(history=history, count=count, inputs_re=np.zeros(conv.n_inputs),
                            inputs_im=np.zeros(conv.n_inputs),
                            values=np.zeros((conv.level_block.shape[0], conv.n_values, n)),
                            state=np.zeros(conv.level_block.shape[0], dtype=np.int64),
                            total_re=np.zeros((n, largest + 1)), total_im=np.zeros((n, largest + 1)))


def significant_kernel_entries(kernel: np.ndarray, threshold: float = 1e-3, reference: np.ndarray | None = None
                               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rows, columns and kernels of the non-zero entries of ``kernel`` whose peak exceeds
    ``threshold`` times ``sqrt(peak_kk peak_jj)`` of the full kernels ``reference`` (default:
    ``kernel`` itself; see ``retardation.significant_entries``). Pass the full kernels when
    ``kernel`` holds only the entries a state-space fit left over: their own diagonal may be
    zero, which would otherwise drop every left-over coupling entry. The kernels (E, n_lag + 2)
    end with the zero sample at Tc + dt and one more zero (as :class:`ConvolutionMemory`)."""
    from .retardation import significant_entries
    peak = np.abs(kernel).max(axis=0)
    if threshold > 0:
        scale_peak = peak if reference is None else np.abs(reference).max(axis=0)
        mask = significant_entries(scale_peak, threshold) & (peak > 0)
    else:
        mask = peak > 0
    rows, cols = np.nonzero(mask)
    padded = np.zeros((len(rows), kernel.shape[0] + 2))
    padded[:, :-2] = kernel[:, rows, cols].T
    return rows.astype(np.int64), cols.astype(np.int64), padded


FAR_AHEAD = MAX_STEP_SAMPLES + 3
"""Samples the far part is computed ahead of the stored history: a step of up to
:data:`MAX_STEP_SAMPLES` kernel steps reads ``G`` up to that many samples + 2 past the last
stored sample (see :func:`advance_far_field`)."""


def far_levels(n_lag: int, first_block: int, ratio: int, ahead: int = FAR_AHEAD) -> list[tuple[int, int, int]]:
    """(block, start lag, partitions) of each far level for a kernel of ``n_lag`` samples: the
    first level starts at ``first_block + ahead`` with blocks of ``first_block``; each level
    covers ``ratio - 1`` of its blocks, up to where the next level (blocks ``ratio`` times
    longer) may start, and the last one reaches the kernel's end. Empty for ``first_block`` 0."""
    levels = []
    block = first_block
    start = block + ahead
    while block and start < n_lag:
        parts = -(-(n_lag - start) // block)
        if ratio > 1:
            parts = min(parts, ratio - 1)
        levels.append((block, start, parts))
        start += parts * block
        block *= ratio
    return levels


def _cost(n_lag, n_entries, n_inputs, first_block, ratio, ahead=FAR_AHEAD):
    """Operation count per history sample (the model of :func:`choose_partition`)."""
    if first_block == 0:
        return 3.0 * n_lag * n_entries
    total = 3.0 * (first_block + ahead) * n_entries
    for block, _, parts in far_levels(n_lag, first_block, ratio, ahead):
        total += n_entries * 4.0 * parts * (block + 1) / block + 2 * n_inputs * 10.0 * np.log2(2 * block)
    return total


def choose_partition(n_lag: int, n_entries: int, n_inputs: int, ahead: int = FAR_AHEAD) -> tuple[int, int]:
    """First block (samples, a power of two; 0: no far part) and growth ratio of the far
    levels that minimise the operation count per history sample. Per sample and entry: the
    near part's four interpolated sums over ``block + ahead`` lags per step of ~4 samples (~3
    flops a lag), each level's ``Q (block + 1) / block`` complex multiply-adds (~4 flops); per
    input and output, two FFTs of length ``2 block`` per block (~5 log2 flops a sample)."""
    options = [(0, 1)] + [(2 ** p, r) for p in range(3, 11) for r in (2, 4, 8)
                          if 2 ** p + ahead < n_lag]
    return min(options, key=lambda o: _cost(n_lag, n_entries, n_inputs, o[0], o[1], ahead))


def convolution_arrays(kernel: np.ndarray, dt: float, *, threshold: float = 1e-3,
                       reference: np.ndarray | None = None, first_block: int | None = None,
                       ratio: int | None = None) -> ConvolutionArrays:
    """The compiled convolution of ``kernel`` (n_lag, n, n) at spacing ``dt`` [s]: significant
    entries as :func:`significant_kernel_entries`, split into the near and far parts (module
    docstring); far levels of :func:`far_levels` (default block and ratio from
    :func:`choose_partition`; ``first_block`` 0: all near; ``ratio`` 1: one uniform level)."""
    n = kernel.shape[1]
    rows, cols, padded = significant_kernel_entries(kernel, threshold, reference)
    n_e = len(rows)
    n_lag = padded.shape[1] - 1            # real samples, the zero at Tc + dt included
    inputs_used = np.unique(cols)
    chosen = choose_partition(n_lag, n_e, len(inputs_used))
    first_block = chosen[0] if first_block is None else first_block
    ratio = (chosen[1] if chosen[0] else 2) if ratio is None else ratio
    ahead = FAR_AHEAD
    levels = far_levels(n_lag, first_block, ratio, ahead) if n_e else []
    split = levels[0][1] if levels else n_lag
    near = np.zeros((n_e, split + 2))
    near[:, :split] = padded[:, :split]
    spectra, spectra_at, inputs_at = [], [], []
    size_spectra = size_inputs = 0
    for block, start, parts in levels:
        chunk = np.zeros((n_e, parts * block))
        stop = min(n_lag, start + parts * block)
        chunk[:, :stop - start] = padded[:, start:stop]
        chunk = chunk.reshape(n_e, parts, block).transpose(1, 0, 2)
        spectra.append((dt * np.fft.rfft(chunk, 2 * block, axis=-1)).ravel())
        spectra_at.append(size_spectra)
        inputs_at.append(size_inputs)
        size_spectra += spectra[-1].size
        size_inputs += parts * n * (block + 1)
    spectra = np.concatenate(spectra) if spectra else np.zeros(0, dtype=complex)
    largest = max((b for b, _, _ in levels), default=0)
    n_values = 2 * (largest + ahead) + 8 if levels else 1
    i8 = lambda values: np.array(values, dtype=np.int64)  # noqa: E731
    return ConvolutionArrays(
        rows=rows, cols=cols, near=near, time_step=float(dt), ahead=int(ahead),
        input_columns=inputs_used.astype(np.int64), output_rows=np.unique(rows).astype(np.int64),
        level_block=i8([b for b, _, _ in levels]), level_parts=i8([q for _, _, q in levels]), level_spectra=i8(spectra_at), level_inputs=i8(inputs_at),
        spectra_re=np.ascontiguousarray(spectra.real), spectra_im=np.ascontiguousarray(spectra.imag),
        n_inputs=int(size_inputs), n_values=int(n_values))


def history_rows(conv: ConvolutionArrays, n_lag: int, max_step: float) -> int:
    """Rows of the ring buffer of velocities for a kernel of ``n_lag`` samples and steps up to
    ``max_step`` [s]: the kernel, the step, and the far part's input windows (with room for
    :func:`restart_far_field` on a full buffer)."""
    windows = max([(q + 5) * b + conv.ahead for b, q in zip(conv.level_block, conv.level_parts)], default=0)
    return n_lag + 2 + int(np.ceil(max_step / conv.time_step)) + 4 + int(windows)


@njit(cache=True)
def _ring(c, size):
    return ((c % size) + size) % size


@njit(cache=True)
def _advance_level(conv, memory, v):
    """Every block of level v whose inputs are stored: block b (samples ``b block`` ..
    ``+ block - 1``) needs the velocities up to ``b block - ahead - 1``. Overlap-save: the
    window spectrum W_c (samples ``c block - ahead - block`` .. ``+ 2 block - 1``) is formed once,
    for c = b - 1; block b is the second half of ``IFFT(sum_q W_(b-q-1) H_q)``."""
    ahead, values, state = conv.ahead, memory.values, memory.state
    history, count, total_re, total_im = memory.history, memory.count, memory.total_re, memory.total_im
    spectra_re, spectra_im, inputs_re, inputs_im = conv.spectra_re, conv.spectra_im, memory.inputs_re, \
        memory.inputs_im
    rows, cols, input_columns, output_rows = conv.rows, conv.cols, conv.input_columns, conv.output_rows
    block, n_part = conv.level_block[v], conv.level_parts[v]
    h0, w0 = conv.level_spectra[v], conv.level_inputs[v]
    n, n_e, n_f = history.shape[1], rows.shape[0], block + 1
    capacity = history.shape[0]
    n_values = values.shape[1]
    while count[0] >= state[v] * block - ahead:
        b = state[v]
        slot = _ring(b - 1, n_part)
        first = (b - 1) * block - ahead - block
        # every input window in one batched FFT (one call per block: the calls cost more than
        # the short transforms themselves)
        windows = np.empty((input_columns.shape[0], 2 * block))
        for a in range(input_columns.shape[0]):
            j = input_columns[a]
            for i in range(2 * block):
                s = first + i
                if s < 0:
                    windows[a, i] = 0.0
                else:
                    x = history[s % capacity, j]
                    windows[a, i] = 0.5 * x if s == 0 else x
        spectrum = np.fft.rfft(windows)
        for a in range(input_columns.shape[0]):
            at = w0 + (slot * n + input_columns[a]) * n_f
            for f in range(n_f):
                inputs_re[at + f] = spectrum[a, f].real
                inputs_im[at + f] = spectrum[a, f].imag
        for r in output_rows:
            for f in range(n_f):
                total_re[r, f] = 0.0
                total_im[r, f] = 0.0
        # real and imaginary parts in separate arrays: the products vectorise along f
        for q in range(n_part):
            w_at = w0 + _ring(b - q - 1, n_part) * n * n_f
            h_at = h0 + q * n_e * n_f
            for e in range(n_e):
                r = rows[e]
                wc = w_at + cols[e] * n_f
                he = h_at + e * n_f
                t_re, t_im = total_re[r], total_im[r]
                for f in range(n_f):
                    a_re, a_im = inputs_re[wc + f], inputs_im[wc + f]
                    b_re, b_im = spectra_re[he + f], spectra_im[he + f]
                    t_re[f] += a_re * b_re - a_im * b_im
                    t_im[f] += a_re * b_im + a_im * b_re
        products = np.empty((output_rows.shape[0], n_f), dtype=np.complex128)
        for a in range(output_rows.shape[0]):
            r = output_rows[a]
            for f in range(n_f):
                products[a, f] = total_re[r, f] + 1j * total_im[r, f]
        out = np.fft.irfft(products, 2 * block)
        for a in range(output_rows.shape[0]):
            r = output_rows[a]
            for i in range(block):
                values[v, (b * block + i) % n_values, r] = out[a, block + i]
        state[v] = b + 1


@njit(cache=True)
def advance_far_field(conv, memory):
    """Compute every far block, of every level, whose inputs are stored in ``memory``
    (:data:`ConvolutionState`, :func:`_advance_level`)."""
    n_levels = conv.level_block.shape[0]
    if n_levels == 0:
        return
    count, state = memory.count, memory.state
    for v in range(n_levels):
        if count[0] >= state[v] * conv.level_block[v] - conv.ahead:
            _advance_level(conv, memory, v)


@njit(cache=True)
def restart_far_field(conv, memory):
    """Recompute the far part from the stored history (at the start of a run, count = 1; or
    after the history was set by hand). The blocks a step can read are complete when the ring
    buffer holds ``(Q + 5) block + ahead`` samples of every level (:func:`history_rows`)."""
    count = memory.count
    memory.inputs_re[:] = 0.0
    memory.inputs_im[:] = 0.0
    memory.values[:] = 0.0
    for v in range(conv.level_block.shape[0]):
        last = (count[0] + conv.ahead) // conv.level_block[v]
        memory.state[v] = max(0, last - conv.level_parts[v] - 2)
    advance_far_field(conv, memory)


@njit(cache=True)
def _far_part(conv, values, j_last, delta, out):
    """Add the far part at ``t = t_J + delta``: each level's ``G`` (``values``) interpolated
    linearly (exact, see the module docstring)."""
    output_rows, dt = conv.output_rows, conv.time_step
    n_levels, n_values = values.shape[0], values.shape[1]
    if n_levels == 0:
        return
    x = delta / dt
    i0 = int(np.floor(x))
    f = x - i0
    a = (j_last + i0) % n_values
    b = (j_last + i0 + 1) % n_values
    for v in range(n_levels):
        for r in output_rows:
            out[r] += (1.0 - f) * values[v, a, r] + f * values[v, b, r]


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
def memory_integral_kernel(conv, memory, t, velocity, out):
    """Compiled :meth:`ConvolutionMemory.integral` (near part directly, far part from ``G``);
    writes ``mu`` (n,) into ``out``; memory the :data:`ConvolutionState`."""
    rows, cols, near, dt = conv.rows, conv.cols, conv.near, conv.time_step
    history, count, values = memory.history, memory.count, memory.values
    out[:] = 0.0
    j_last, delta = _last_sample(dt, count, t)
    _recent_part(rows, cols, near, dt, history, j_last, delta, velocity, out)
    _history_part(rows, cols, near, dt, history, j_last, delta, out)
    _far_part(conv, values, j_last, delta, out)


@njit(cache=True)
def history_cache_kernel(conv, memory, t0, h, cache):
    """Once per attempted step [t0, t0 + h]: the near part's stored-history sum at the
    fractions 0, 1/3, 2/3, 1 of the step, ``cache`` (4, n). The samples do not change during
    the step, and that sum is a smooth function of the stage time (the kernel is continuous),
    so the stages interpolate it with the cubic through these points
    (:func:`memory_integral_cached`) instead of convolving again: half the work of the 8 stages.
    The direct evaluation interpolates K linearly between its samples, so as a function of the
    stage time it is piecewise linear with kinks every dt; the cubic follows the smooth exact
    convolution instead. Both are within the scheme's own discretisation error, of order
    (w_max dt)^2 / 8 (2e-3 of the memory force for w_max = 2.5 rad/s, dt = 0.05 s); whole runs
    with and without the cache agree to 1e-5 in the motions (tests/dynamics/test_compiled.py).
    The far part is not cached: its linear interpolation of ``G`` is exact and costs O(n).
    """
    rows, cols, near, dt = conv.rows, conv.cols, conv.near, conv.time_step
    history, count = memory.history, memory.count
    j_last, delta = _last_sample(dt, count, t0)
    for k in range(4):
        cache[k, :] = 0.0
        _history_part(rows, cols, near, dt, history, j_last, delta + k * h / 3.0, cache[k])


@njit(cache=True)
def memory_integral_cached(conv, memory, t0, h, cache, t, velocity, out):
    """Memory integral at a stage time t in [t0, t0 + h] from the step's history cache."""
    rows, cols, near, dt = conv.rows, conv.cols, conv.near, conv.time_step
    history, count, values = memory.history, memory.count, memory.values
    j_last, delta0 = _last_sample(dt, count, t0)
    s = (t - t0) / h if h > 0.0 else 0.0
    a, b = s - 1.0 / 3.0, s - 2.0 / 3.0
    l0 = -4.5 * a * b * (s - 1.0)
    l1 = 13.5 * s * b * (s - 1.0)
    l2 = -13.5 * s * a * (s - 1.0)
    l3 = 4.5 * s * a * b
    for i in range(out.shape[0]):
        out[i] = l0 * cache[0, i] + l1 * cache[1, i] + l2 * cache[2, i] + l3 * cache[3, i]
    _recent_part(rows, cols, near, dt, history, j_last, delta0 + (t - t0), velocity, out)
    _far_part(conv, values, j_last, delta0 + (t - t0), out)


@njit(cache=True)
def append_history_kernel(conv, memory, t0, v0, a0, t1, v1, a1):
    """Compiled :meth:`ConvolutionMemory.append_step` (Hermite cubic over the step), then the
    far part's blocks that the new samples complete (:func:`advance_far_field`)."""
    dt = conv.time_step
    history, count = memory.history, memory.count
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
    advance_far_field(conv, memory)
