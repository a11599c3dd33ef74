"""Wind gust spectra: one-sided densities per Hz of the longitudinal wind-speed fluctuation.

Every spectrum here is a one-sided spectral density ``S(f)`` [m^2/s^2/Hz] of the longitudinal
(along-wind) fluctuation u'(t) of the wind speed [m/s] at the reference height, a function of
the frequency f [Hz] (not rad/s), with ``variance = integral_0^inf S(f) df`` [m^2/s^2]. The
wind is given by its 1-hour mean ``speed`` U [m/s] at the reference ``height`` z [m above
still water]; U10 and U0 are the 1-hour means at 10 m, from U at z through the mean profile
(:func:`flotilla.flow.wind_profile.speed_at_10m`). Forms:

- ``api`` (API RP 2A-WSD sec. 2.3.2):
  ``S(f) = sigma^2 / (f_p (1 + 1.5 f / f_p)^(5/3))``, ``f_p = a U / z`` [Hz],
  ``a = api_peak_coefficient`` (API: 0.01 <= a <= 0.1, typically 0.025), ``sigma = I U``,
  ``I = 0.15 (z / z_s)^-0.125`` for ``z <= z_s = 20 m`` and ``0.15 (z / z_s)^-0.275`` above,
  unless ``turbulence_intensity`` gives I. Variance sigma^2 exactly; ``f S`` peaks at f_p.
- ``npd`` (the Frøya spectrum, Andersen & Løvseth; ISO 19901-1 A.7, DNV-RP-C205 sec.
  2.3.4):
  ``S(f) = 320 (U0/10)^2 (z/10)^0.45 / (1 + ft^n)^(5/(3n))``,
  ``ft = 172 f (z/10)^(2/3) (U0/10)^-0.75``, ``n = 0.468`` (U0 in m/s, z in m, f in Hz).
  Variance ``320 (U0/10)^2 (z/10)^0.45 / c * G(1/n) G(2/(3n)) / (n G(5/(3n)))`` with
  ``ft = c f`` and G the gamma function (a Beta integral); ``f S`` peaks at ``ft = 1.5^(1/n)``.
- ``davenport`` (Davenport 1961; DNV-RP-C205 sec. 2.3.4):
  ``f S(f) = 4 kappa U10^2 x^2 / (1 + x^2)^(4/3)``, ``x = 1200 f / U10`` (1200 m),
  ``kappa = surface_drag``. Variance ``6 kappa U10^2``; ``f S`` peaks at ``x = sqrt(3)``.
- ``harris`` (Harris 1971; DNV-RP-C205 sec. 2.3.4):
  ``f S(f) = 4 kappa U10^2 x / (2 + x^2)^(5/6)``, ``x = 1800 f / U10`` (1800 m).
  Variance ``4 kappa U10^2 2^(-1/3) (sqrt(pi)/2) G(1/3) / G(5/6)``; ``f S`` peaks at
  ``x = sqrt(3)``.
- ``kaimal`` (IEC 61400-1 ed. 3, longitudinal component):
  ``S(f) = 4 sigma^2 (L/U) / (1 + 6 f L / U)^(5/3)``, ``L = 8.1 Lambda``,
  ``Lambda = 0.7 min(z, 60 m)``, ``sigma = I U``, ``I = turbulence_intensity`` (required:
  IEC's own I depends on the turbine class, so there is no default). Variance sigma^2
  exactly; ``f S`` peaks at ``f L / U = 1/4``.

Every variance above is a closed form (:func:`spectrum_variance`). ``S(0)`` is finite (0 for
Davenport); frequencies < 0 give 0. ``speed == 0`` (calm) gives S = 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .wind_profile import WindProfile, check_height, check_speed, speed_at_10m

WIND_SPECTRA: tuple[str, ...] = ("api", "npd", "davenport", "harris", "kaimal")
"""Names accepted by :func:`wind_spectrum` (case-insensitive)."""

API_SURFACE_LAYER = 20.0
"""z_s [m] of API's turbulence intensity."""

NPD_EXPONENT = 0.468
"""n of the NPD spectrum."""

DAVENPORT_LENGTH = 1200.0
"""Length scale [m] of the Davenport spectrum."""

HARRIS_LENGTH = 1800.0
"""Length scale [m] of the Harris spectrum."""


@dataclass(frozen=True)
class GustParameters:
    """Parameters of the gust spectra (each is used by the spectra named).

    turbulence_intensity : I = sigma / U (dimensionless, > 0). ``kaimal``: required.
        ``api``: None gives API's own I(z).
    surface_drag : kappa of ``davenport`` and ``harris`` (dimensionless, > 0).
    api_peak_coefficient : a in ``f_p = a U(z) / z`` of ``api`` (dimensionless, > 0).
    """

    turbulence_intensity: float | None = None
    surface_drag: float = 0.002
    api_peak_coefficient: float = 0.025

    def __post_init__(self) -> None:
        ti = self.turbulence_intensity
        if ti is not None and not (np.isfinite(ti) and ti > 0.0):
            raise ValueError(f"turbulence_intensity must be finite and > 0 (or None), "
                             f"got {ti!r}")
        if not (np.isfinite(self.surface_drag) and self.surface_drag > 0.0):
            raise ValueError(f"surface_drag must be finite and > 0, got {self.surface_drag!r}")
        if not (np.isfinite(self.api_peak_coefficient) and self.api_peak_coefficient > 0.0):
            raise ValueError(f"api_peak_coefficient must be finite and > 0, "
                             f"got {self.api_peak_coefficient!r}")


def _key(name: str) -> str:
    key = str(name).strip().lower()
    if key not in WIND_SPECTRA:
        raise ValueError(f"unknown wind spectrum {name!r}; expected one of {WIND_SPECTRA}")
    return key


def _api_sigma_fp(speed: float, height: float, parameters: GustParameters) -> tuple[float, float]:
    """(sigma [m/s], f_p [Hz]) of the API spectrum."""
    intensity = parameters.turbulence_intensity
    if intensity is None:
        power = -0.125 if height <= API_SURFACE_LAYER else -0.275
        intensity = 0.15 * (height / API_SURFACE_LAYER) ** power
    return intensity * speed, parameters.api_peak_coefficient * speed / height


def _npd_level_scale(u0: float, height: float) -> tuple[float, float]:
    """(S(0) [m^2/s^2/Hz], c [s]) of the NPD spectrum, ``ft = c f``."""
    level = 320.0 * (u0 / 10.0) ** 2 * (height / 10.0) ** 0.45
    return level, 172.0 * (height / 10.0) ** (2.0 / 3.0) * (u0 / 10.0) ** -0.75


def _kaimal_sigma_length(speed: float, height: float,
                         parameters: GustParameters) -> tuple[float, float]:
    """(sigma [m/s], L [m]) of the Kaimal spectrum."""
    if parameters.turbulence_intensity is None:
        raise ValueError("turbulence_intensity is required by the kaimal spectrum, got None; "
                         "expected a value > 0")
    return parameters.turbulence_intensity * speed, 8.1 * 0.7 * min(height, 60.0)


def wind_spectrum(name: str, frequency: float | np.ndarray, speed: float, height: float,
                  profile: WindProfile = WindProfile(),
                  parameters: GustParameters = GustParameters()) -> np.ndarray:
    """S(f) [m^2/s^2/Hz], f [Hz] >= 0, for a 1-hour mean ``speed`` [m/s] at ``height`` [m].

    One-sided density per Hz of the longitudinal wind-speed fluctuation at ``height``
    (module doc for each form).

    Parameters
    ----------
    name : one of :data:`WIND_SPECTRA` (case-insensitive).
    frequency : f [Hz], float or array, finite; values < 0 give 0.
    speed : 1-hour mean wind speed [m/s] at ``height`` (finite, >= 0; 0 gives zeros).
    height : reference height [m above still water] (> 0).
    profile : mean profile, for U10 / U0 at 10 m (``npd``, ``davenport``, ``harris``).
    parameters : :class:`GustParameters`.

    Returns an array of the shape of ``frequency`` (0-d for a scalar) [m^2/s^2/Hz].
    """
    key = _key(name)
    speed = check_speed(speed)
    height = check_height(height)
    f = np.asarray(frequency, dtype=float)
    if not np.all(np.isfinite(f)):
        raise ValueError(f"frequency must be finite [Hz], got {frequency!r}")
    out = np.zeros_like(f)
    if speed == 0.0:
        if key == "kaimal":
            _kaimal_sigma_length(speed, height, parameters)     # same check as for wind
        return out
    pos = f >= 0.0
    fp = f[pos]
    with np.errstate(over="ignore"):       # at huge f a power overflows and S is 0
        if key == "api":
            sigma, f_peak = _api_sigma_fp(speed, height, parameters)
            s = sigma ** 2 / (f_peak * (1.0 + 1.5 * fp / f_peak) ** (5.0 / 3.0))
        elif key == "npd":
            level, scale = _npd_level_scale(speed_at_10m(speed, height, profile), height)
            n = NPD_EXPONENT
            s = level / (1.0 + (scale * fp) ** n) ** (5.0 / (3.0 * n))
        elif key == "davenport":
            u10 = speed_at_10m(speed, height, profile)
            x = DAVENPORT_LENGTH * fp / u10       # S = f S / f with x^2 / f = x L / U10
            s = (4.0 * parameters.surface_drag * u10 * DAVENPORT_LENGTH * x
                 / (1.0 + x * x) ** (4.0 / 3.0))
        elif key == "harris":
            u10 = speed_at_10m(speed, height, profile)
            x = HARRIS_LENGTH * fp / u10          # S = f S / f with x / f = L / U10
            s = 4.0 * parameters.surface_drag * u10 * HARRIS_LENGTH / (2.0 + x * x) ** (5.0 / 6.0)
        else:
            sigma, length = _kaimal_sigma_length(speed, height, parameters)
            y = fp * length / speed
            s = 4.0 * sigma ** 2 * (length / speed) / (1.0 + 6.0 * y) ** (5.0 / 3.0)
    out[pos] = s
    return out


def spectrum_variance(name: str, speed: float, height: float,
                      profile: WindProfile = WindProfile(),
                      parameters: GustParameters = GustParameters()) -> float:
    """Variance ``integral_0^inf S(f) df`` [m^2/s^2] of the spectrum named ``name`` (closed
    forms of the module doc), for a 1-hour mean ``speed`` [m/s] at ``height`` [m]."""
    key = _key(name)
    speed = check_speed(speed)
    height = check_height(height)
    if key == "kaimal":
        sigma, _ = _kaimal_sigma_length(speed, height, parameters)
        return sigma ** 2
    if speed == 0.0:
        return 0.0
    if key == "api":
        return _api_sigma_fp(speed, height, parameters)[0] ** 2
    if key == "npd":
        level, scale = _npd_level_scale(speed_at_10m(speed, height, profile), height)
        n = NPD_EXPONENT
        shape = (math.gamma(1.0 / n) * math.gamma(2.0 / (3.0 * n))
                 / (n * math.gamma(5.0 / (3.0 * n))))
        return level / scale * shape
    u10 = speed_at_10m(speed, height, profile)
    if key == "davenport":
        return 6.0 * parameters.surface_drag * u10 ** 2
    shape = (2.0 ** (-1.0 / 3.0) * 0.5 * math.sqrt(math.pi) * math.gamma(1.0 / 3.0)
             / math.gamma(5.0 / 6.0))
    return 4.0 * parameters.surface_drag * u10 ** 2 * shape
