"""Random components of the longitudinal gust at the reference height, the same for every run
length.

The gust u'(t) [m/s] is a sum of harmonics on a fixed frequency grid,

    u'(t) = Re( sum_k A_k exp(-i omega_k t) ),   omega_k = 2 pi f_k,   f_k = k df,

(the ``exp(-i omega t)`` convention of ``flotilla.conventions`` and of
:mod:`flotilla.forces.excitation`), with:

- ``df = 1 / T_g`` [Hz], ``T_g = gust_period(duration)``: :data:`GUST_PERIOD` = 65536 s
  (18.2 h) for every run up to that long, the next power of two [s] >= ``duration`` beyond. The
  gust repeats after T_g.
- ``k = 1 .. floor(f_max / df)``, ``f_max = frequency_max`` [Hz] (default
  :data:`GUST_FREQUENCY_MAX`); no mean (k = 0) term: the mean wind is the profile's.
- ``|A_k| = sqrt(2 S(f_k) df)`` [m/s], deterministic, with S the one-sided spectrum per Hz of
  :func:`flotilla.flow.wind_spectra.wind_spectrum` at the reference height. The variance of
  u' over a full period is then exactly ``sum_k S(f_k) df``, the spectrum's integral over the
  band by the rectangle rule.
- ``arg A_k`` uniform in [0, 2 pi), drawn by ``numpy.random.default_rng(seed)`` for all k at once
  in order of k. Since neither df nor the draws depend on the duration (up to T_g), the same
  seed gives the same gust whatever the run length: a 10-minute run is the first 10 minutes
  of the 3-hour run. A run longer than :data:`GUST_PERIOD` gets a longer period, so a finer
  grid and another gust.

Components with S(f_k) = 0 are dropped after the draw (so the others keep their phases).
The spectrum's energy above f_max and below df is left out.
"""

from __future__ import annotations

import math

import numpy as np

from .wind_profile import WindProfile, check_height, check_speed
from .wind_spectra import GustParameters, wind_spectrum

GUST_PERIOD = 65536.0
"""s: frequency spacing df = 1/GUST_PERIOD; gusts repeat after 18.2 h."""

GUST_FREQUENCY_MAX = 0.5
"""Hz: default upper end of the generated band."""

_WORK_ELEMENTS = 1 << 21
"""Complex elements of the work array of :func:`gust_speed` (32 MiB)."""


def gust_period(duration: float) -> float:
    """Period T_g [s] of the gust of a run lasting ``duration`` [s] (finite, >= 0):
    :data:`GUST_PERIOD`, or the next power of two (s) >= ``duration`` for longer runs."""
    if not (np.isscalar(duration) and np.isfinite(duration) and duration >= 0.0):
        raise ValueError(f"duration must be finite and >= 0 [s], got {duration!r}")
    if duration <= GUST_PERIOD:
        return GUST_PERIOD
    period = 2.0 ** math.ceil(math.log2(duration))
    return period if period >= duration else 2.0 * period


def gust_components(name: str, speed: float, height: float, seed: int, duration: float,
                    profile: WindProfile = WindProfile(),
                    parameters: GustParameters = GustParameters(),
                    frequency_max: float = GUST_FREQUENCY_MAX) -> tuple[np.ndarray, np.ndarray]:
    """omega (n,) [rad/s] and complex amplitudes A (n,) [m/s] of the longitudinal gust
    ``u'(t) = Re sum_k A_k exp(-i omega_k t)`` at ``height`` (module doc).

    Parameters
    ----------
    name : a spectrum of :data:`flotilla.flow.wind_spectra.WIND_SPECTRA`, or ``"none"`` (no
        gust: empty arrays).
    speed : 1-hour mean wind speed [m/s] at ``height`` (finite, >= 0; 0 gives empty arrays).
    height : reference height [m above still water] (> 0), where the gust is generated.
    seed : seed of ``numpy.random.default_rng`` for the phases.
    duration : run length [s] (finite, >= 0); sets the period (:func:`gust_period`).
    profile, parameters : as for :func:`~flotilla.flow.wind_spectra.wind_spectrum`.
    frequency_max : upper end f_max [Hz] of the band (finite, > 0).

    Returns ``(omega, A)``: float (n,) ascending and complex (n,), n = 0 in calm air.
    """
    speed = check_speed(speed)
    height = check_height(height)
    period = gust_period(duration)
    if not (np.isscalar(frequency_max) and np.isfinite(frequency_max) and frequency_max > 0.0):
        raise ValueError(f"frequency_max must be finite and > 0 [Hz], got {frequency_max!r}")
    empty = (np.zeros(0), np.zeros(0, dtype=complex))
    if str(name).strip().lower() == "none" or speed == 0.0:
        return empty
    df = 1.0 / period
    n = int(math.floor(frequency_max * period * (1.0 + 1e-12)))
    f = np.arange(1, n + 1) * df
    s = wind_spectrum(name, f, speed, height, profile, parameters)
    phase = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, n)
    keep = s > 0.0
    amplitudes = np.sqrt(2.0 * s[keep] * df) * np.exp(1j * phase[keep])
    return 2.0 * np.pi * f[keep], amplitudes


def gust_speed(omega: np.ndarray, amplitudes: np.ndarray, t: float | np.ndarray) -> np.ndarray:
    """The gust ``u'(t) = Re sum_k A_k exp(-i omega_k t)`` [m/s] at times ``t`` [s], by direct
    summation (``O(n t.size)``: for tests and small records; long records are synthesised by
    :func:`flotilla.forces.excitation_grid.synthesise`).

    omega : (n,) [rad/s]; amplitudes : (n,) complex [m/s]; t : float or array [s].
    Returns an array of the shape of ``t`` [m/s].
    """
    w = np.asarray(omega, dtype=float).ravel()
    a = np.asarray(amplitudes, dtype=complex).ravel()
    if w.shape != a.shape:
        raise ValueError(f"omega {w.shape} and amplitudes {a.shape} must have the same shape")
    tt = np.asarray(t, dtype=float)
    flat = tt.ravel()
    out = np.zeros(flat.size)
    if w.size:
        chunk = max(1, _WORK_ELEMENTS // w.size)
        for i0 in range(0, flat.size, chunk):
            block = flat[i0:i0 + chunk]
            out[i0:i0 + block.size] = (np.exp(-1j * np.multiply.outer(block, w)) @ a).real
    return out.reshape(tt.shape)
