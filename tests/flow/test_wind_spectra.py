"""Tests of the wind gust spectra (one-sided, per Hz, longitudinal)."""

import math

import numpy as np
import pytest
from scipy import integrate

from flotilla.flow.wind_profile import WindProfile, speed_at_10m
from flotilla.flow.wind_spectra import (WIND_SPECTRA, GustParameters, spectrum_variance,
                                        wind_spectrum)

PARAMETERS = GustParameters(turbulence_intensity=0.12)
NPD = WindProfile("npd")


def quad_variance(name, speed, height, profile=WindProfile(), parameters=PARAMETERS):
    """integral_0^inf S df by adaptive quadrature, split at 0.01 and 1 Hz (the peaks of f S
    lie below 0.1 Hz; the f^-5/3 tail is integrated to infinity by quad's own mapping)."""
    def s(f):
        return float(wind_spectrum(name, f, speed, height, profile, parameters))

    opts = dict(epsabs=0.0, epsrel=1e-11, limit=500)
    return sum(integrate.quad(s, a, b, **opts)[0]
               for a, b in [(0.0, 0.01), (0.01, 1.0), (1.0, np.inf)])


@pytest.mark.parametrize("name", WIND_SPECTRA)
@pytest.mark.parametrize("speed, height, profile", [(20.0, 10.0, WindProfile()),
                                                    (35.0, 45.0, NPD),
                                                    (12.0, 90.0, WindProfile())])
def test_variance_closed_form_matches_quadrature(name, speed, height, profile):
    # quadrature to 1e-11; the closed forms are exact: 1e-6 is the required agreement
    value = quad_variance(name, speed, height, profile)
    assert value == pytest.approx(spectrum_variance(name, speed, height, profile, PARAMETERS),
                                  rel=1e-6)


@pytest.mark.parametrize("height, exponent", [(10.0, -0.125), (20.0, -0.125), (50.0, -0.275)])
def test_api_and_kaimal_variance_is_sigma_squared(height, exponent):
    speed = 25.0
    intensity = 0.15 * (height / 20.0) ** exponent        # API RP 2A I(z), z_s = 20 m
    assert spectrum_variance("api", speed, height) == pytest.approx((intensity * speed) ** 2,
                                                                    rel=1e-14)
    given = GustParameters(turbulence_intensity=0.09)
    assert spectrum_variance("api", speed, height, parameters=given) == pytest.approx(
        (0.09 * speed) ** 2, rel=1e-14)
    assert spectrum_variance("kaimal", speed, height, parameters=given) == pytest.approx(
        (0.09 * speed) ** 2, rel=1e-14)


# One value of each spectrum against its formula written out independently with `math`
# (agreement to rounding, 1e-13), and against the same number worked by hand to 4-5 digits.

def test_npd_value():
    # U0 = 20 m/s at z = 10 m, f = 0.01 Hz: ft = 172 * 0.01 * 2^-0.75 = 1.02272,
    # S = 320 * 2^2 / (1 + ft^0.468)^(5 / (3 * 0.468)) = 1280 / 12.028 = 106.42 m^2/s^2/Hz
    n = 0.468
    ft = 172.0 * 0.01 * (10.0 / 10.0) ** (2.0 / 3.0) * (20.0 / 10.0) ** -0.75
    expected = (320.0 * (20.0 / 10.0) ** 2 * (10.0 / 10.0) ** 0.45
                / (1.0 + ft ** n) ** (5.0 / (3.0 * n)))
    value = float(wind_spectrum("npd", 0.01, 20.0, 10.0, NPD))
    assert value == pytest.approx(expected, rel=1e-13)
    assert value == pytest.approx(106.42, rel=1e-4)


def test_npd_uses_the_speed_at_10m():
    # At 60 m the spectrum takes U0 (10 m) through the profile and z = 60 m
    u0 = speed_at_10m(30.0, 60.0, NPD)
    n = 0.468
    ft = 172.0 * 0.03 * 6.0 ** (2.0 / 3.0) * (u0 / 10.0) ** -0.75
    expected = 320.0 * (u0 / 10.0) ** 2 * 6.0 ** 0.45 / (1.0 + ft ** n) ** (5.0 / (3.0 * n))
    assert float(wind_spectrum("npd", 0.03, 30.0, 60.0, NPD)) == pytest.approx(expected, rel=1e-13)


def test_api_value():
    # U = 20 m/s at z = 10 m, f = 0.05 Hz: I = 0.15 * 0.5^-0.125 = 0.163576, sigma = 3.27153,
    # f_p = 0.025 * 20 / 10 = 0.05 Hz, S = sigma^2 / (f_p * 2.5^(5/3)) = 46.483 m^2/s^2/Hz
    sigma = 0.15 * (10.0 / 20.0) ** -0.125 * 20.0
    f_p = 0.025 * 20.0 / 10.0
    expected = sigma ** 2 / (f_p * (1.0 + 1.5 * 0.05 / f_p) ** (5.0 / 3.0))
    value = float(wind_spectrum("api", 0.05, 20.0, 10.0))
    assert value == pytest.approx(expected, rel=1e-13)
    assert value == pytest.approx(46.483, rel=1e-4)


def test_davenport_value():
    # U10 = 20 m/s, f = 0.02 Hz: x = 1200 * 0.02 / 20 = 1.2,
    # f S = 4 * 0.002 * 400 * 1.44 / 2.44^(4/3) = 1.40283, S = 70.14 m^2/s^2/Hz
    x = 1200.0 * 0.02 / 20.0
    expected = 4.0 * 0.002 * 20.0 ** 2 * x ** 2 / (1.0 + x ** 2) ** (4.0 / 3.0) / 0.02
    value = float(wind_spectrum("davenport", 0.02, 20.0, 10.0))
    assert value == pytest.approx(expected, rel=1e-13)
    assert value == pytest.approx(70.14, rel=1e-4)


def test_harris_value():
    # U10 = 20 m/s, f = 0.02 Hz: x = 1800 * 0.02 / 20 = 1.8,
    # f S = 4 * 0.002 * 400 * 1.8 / 5.24^(5/6) = 1.44873, S = 72.435 m^2/s^2/Hz
    x = 1800.0 * 0.02 / 20.0
    expected = 4.0 * 0.002 * 20.0 ** 2 * x / (2.0 + x ** 2) ** (5.0 / 6.0) / 0.02
    value = float(wind_spectrum("harris", 0.02, 20.0, 10.0))
    assert value == pytest.approx(expected, rel=1e-13)
    assert value == pytest.approx(72.435, rel=1e-4)


def test_kaimal_value():
    # U = 12 m/s at z = 90 m (above 60 m: Lambda = 42 m, L = 340.2 m), I = 0.14, f = 0.05 Hz:
    # sigma = 1.68, S = 4 * 1.68^2 * 28.35 / (1 + 6 * 0.05 * 28.35)^(5/3) = 320.06 / 42.650
    # = 7.5043 m^2/s^2/Hz
    parameters = GustParameters(turbulence_intensity=0.14)
    length = 8.1 * 0.7 * 60.0
    sigma = 0.14 * 12.0
    expected = 4.0 * sigma ** 2 * length / 12.0 / (1.0 + 6.0 * 0.05 * length / 12.0) ** (5.0 / 3.0)
    value = float(wind_spectrum("kaimal", 0.05, 12.0, 90.0, parameters=parameters))
    assert value == pytest.approx(expected, rel=1e-13)
    assert value == pytest.approx(7.5043, rel=1e-4)


def peak_frequency(name, speed, height, profile=WindProfile()):
    """Frequency [Hz] of the maximum of f S(f), derived from each form (module doc):
    d/dx [x^2 (1 + x^2)^(-4/3)] = 0 and d/dx [x (2 + x^2)^(-5/6)] = 0 at x^2 = 3;
    d/dy [y (1 + 6 y)^(-5/3)] = 0 at y = 1/4; d/du [u (1 + 1.5 u)^(-5/3)] = 0 at u = 1;
    d/dy [y (1 + y^n)^(-5/(3n))] = 0 at y^n = 3/2."""
    if name == "davenport":
        return math.sqrt(3.0) * speed_at_10m(speed, height, profile) / 1200.0
    if name == "harris":
        return math.sqrt(3.0) * speed_at_10m(speed, height, profile) / 1800.0
    if name == "kaimal":
        return speed / (4.0 * 8.1 * 0.7 * min(height, 60.0))
    if name == "api":
        return 0.025 * speed / height
    u0 = speed_at_10m(speed, height, profile)
    return 1.5 ** (1.0 / 0.468) / (172.0 * (height / 10.0) ** (2.0 / 3.0) * (u0 / 10.0) ** -0.75)


@pytest.mark.parametrize("name", WIND_SPECTRA)
def test_peak_of_f_times_s(name):
    speed, height = 22.0, 30.0
    fp = peak_frequency(name, speed, height)

    def fs(f):
        return f * wind_spectrum(name, f, speed, height, parameters=PARAMETERS)

    f = fp * np.logspace(-1.0, 1.0, 20001)           # one decade either side
    # the grid's maximum is within one grid step (a factor 10^(2/20000)) of the derived peak
    assert f[np.argmax(fs(f))] == pytest.approx(fp, rel=2.5e-4)
    for eps in (1e-2, 1e-4):                          # and fp is the exact maximum
        assert fs(fp) > fs(fp * (1.0 + eps))
        assert fs(fp) > fs(fp * (1.0 - eps))


@pytest.mark.parametrize("name", WIND_SPECTRA)
def test_positive_finite_and_one_sided(name):
    f = np.concatenate([[0.0], np.logspace(-6.0, 2.0, 400)])
    s = wind_spectrum(name, f, 15.0, 25.0, NPD, PARAMETERS)
    assert s.shape == f.shape
    assert np.all(np.isfinite(s))
    assert np.all(s[1:] > 0.0)
    assert s[0] == 0.0 if name == "davenport" else s[0] > 0.0   # Davenport's S(0) is 0
    np.testing.assert_array_equal(wind_spectrum(name, [-1.0, -1e-3], 15.0, 25.0,
                                                parameters=PARAMETERS), 0.0)
    # the tail falls as f^-5/3 (Kolmogorov) in every form. NPD's local slope is
    # -5/3 ft^n / (1 + ft^n), within 0.4 % of -5/3 at 1-2 kHz (ft^n ~ 300): 1 % tolerance
    tail = wind_spectrum(name, [1000.0, 2000.0], 15.0, 25.0, NPD, PARAMETERS)
    assert tail[1] / tail[0] == pytest.approx(2.0 ** (-5.0 / 3.0), rel=1e-2)


@pytest.mark.parametrize("name", WIND_SPECTRA)
def test_calm_gives_zero(name):
    np.testing.assert_array_equal(wind_spectrum(name, [0.0, 0.1], 0.0, 10.0,
                                                parameters=PARAMETERS), 0.0)
    assert spectrum_variance(name, 0.0, 10.0, parameters=PARAMETERS) == 0.0


def test_name_is_case_insensitive():
    assert float(wind_spectrum(" Harris ", 0.02, 20.0, 10.0)) == float(
        wind_spectrum("harris", 0.02, 20.0, 10.0))


def test_unknown_name_lists_the_spectra():
    with pytest.raises(ValueError, match="unknown wind spectrum 'jonswap'") as error:
        wind_spectrum("jonswap", 0.1, 20.0, 10.0)
    assert all(name in str(error.value) for name in WIND_SPECTRA)
    with pytest.raises(ValueError, match="unknown wind spectrum"):
        spectrum_variance("none", 20.0, 10.0)


@pytest.mark.parametrize("call, parameter", [
    (lambda: wind_spectrum("api", 0.1, 20.0, 0.0), "height"),
    (lambda: wind_spectrum("npd", 0.1, 20.0, -5.0), "height"),
    (lambda: wind_spectrum("davenport", 0.1, -1.0, 10.0), "speed"),
    (lambda: spectrum_variance("harris", -1.0, 10.0), "speed"),
    (lambda: wind_spectrum("harris", np.nan, 20.0, 10.0), "frequency"),
    (lambda: wind_spectrum("kaimal", 0.1, 20.0, 10.0), "turbulence_intensity"),
    (lambda: spectrum_variance("kaimal", 20.0, 10.0), "turbulence_intensity"),
    (lambda: GustParameters(turbulence_intensity=0.0), "turbulence_intensity"),
    (lambda: GustParameters(surface_drag=-0.002), "surface_drag"),
    (lambda: GustParameters(api_peak_coefficient=np.inf), "api_peak_coefficient"),
])
def test_bad_input_names_the_parameter(call, parameter):
    with pytest.raises(ValueError, match=rf"^{parameter}\b"):
        call()
