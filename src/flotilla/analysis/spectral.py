"""Spectral densities of time records, in circular frequency.

Spectra here are one-sided densities in rad/s: ``S(omega)`` [unit^2 s/rad] with
``integral_0^inf S d omega = variance``; ``S(omega) = S_f(f) / (2 pi)`` at ``omega = 2 pi f``
for a density ``S_f`` per Hz.
"""

from __future__ import annotations

import numpy as np

from .harmonics import uniform_time_step

_DEFAULT_MIN_SEGMENT = 256
_DEFAULT_SEGMENTS = 8


def _segment_length(n: int, dt: float, segment_duration: float | None) -> int:
    """Samples per Welch segment: ``segment_duration / dt``, or by default n / 8 (>= 256)."""
    if segment_duration is None:
        return min(n, max(_DEFAULT_MIN_SEGMENT, n // _DEFAULT_SEGMENTS))
    if not segment_duration > 0.0:
        raise ValueError(f"segment_duration must be positive, got {segment_duration!r}")
    return int(min(n, max(2, round(segment_duration / dt))))


def response_spectrum(t: np.ndarray, x: np.ndarray, segment_duration: float | None = None,
                      window: str = "hann",
                      overlap: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """One-sided spectral density of a record by Welch's method, in rad/s units.

    Each segment has its mean removed (``detrend="constant"``) and is tapered by ``window``;
    the periodograms of segments overlapping by ``overlap`` are averaged
    (:func:`scipy.signal.welch`, ``scaling="density"``), then converted from Hz to rad/s.

    Parameters
    ----------
    t : (n_t,) uniformly sampled times [s].
    x : (n_t,) or (n_t, ...) records [unit], time along axis 0.
    segment_duration : length of the Welch segments [s] (sets the resolution
        ``2 pi / segment_duration`` rad/s); default ``n_t / 8`` samples (at least 256, at most
        the whole record).
    window : window name for :func:`scipy.signal.get_window`.
    overlap : fraction of a segment shared with the next, in [0, 1).

    Returns
    -------
    omega : (n_omega,) [rad/s], from 0 to the Nyquist frequency ``pi / dt``.
    S : (n_omega, ...) [unit^2 s/rad].
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if x.shape[:1] != t.shape:
        raise ValueError(f"x has {x.shape[:1]} samples along axis 0, t has {t.shape}")
    if not 0.0 <= overlap < 1.0:
        raise ValueError(f"overlap must be in [0, 1), got {overlap!r}")
    dt = uniform_time_step(t)
    nperseg = _segment_length(t.size, dt, segment_duration)
    from scipy import signal      # here, not at the top: a slow import that a run's summary does not need
    f, density = signal.welch(x, fs=1.0 / dt, window=window, nperseg=nperseg,
                              noverlap=int(overlap * nperseg), detrend="constant",
                              return_onesided=True, scaling="density", axis=0)
    return 2.0 * np.pi * f, density / (2.0 * np.pi)


def spectral_moment(omega: np.ndarray, S: np.ndarray, n: int = 0) -> float | np.ndarray:
    """Spectral moment ``m_n = integral omega^n S(omega) d omega`` (trapezoidal rule).

    Parameters
    ----------
    omega : (n_omega,) ascending [rad/s].
    S : (n_omega, ...) spectral density [unit^2 s/rad], frequency along axis 0.
    n : order of the moment (>= 0 unless omega > 0).

    Returns
    -------
    float or ndarray of shape ``S.shape[1:]`` [unit^2 (rad/s)^n].
    """
    omega = np.asarray(omega, dtype=float)
    S = np.asarray(S, dtype=float)
    if omega.ndim != 1 or S.shape[:1] != omega.shape:
        raise ValueError(f"S must have {omega.shape} values along axis 0, got {S.shape}")
    weight = (omega ** n).reshape((-1,) + (1,) * (S.ndim - 1))
    moment = np.trapezoid(weight * S, omega, axis=0)
    return float(moment) if np.ndim(moment) == 0 else moment
