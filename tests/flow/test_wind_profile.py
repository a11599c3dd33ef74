"""Tests of the mean wind profile (power, log and NPD laws)."""

import math

import numpy as np
import pytest

from flotilla.flow.wind_profile import (PROFILE_KINDS, WindProfile, mean_wind_speed,
                                        speed_at_10m)

HEIGHTS = np.array([1.5, 10.0, 33.0, 80.0, 150.0])


def npd_by_hand(u0, z):
    """U(z) = U0 (1 + C ln(z / 10)), C = 0.0573 sqrt(1 + 0.148 U0), written independently."""
    c = 0.0573 * math.sqrt(1.0 + 0.148 * u0)
    return u0 * (1.0 + c * math.log(z / 10.0))


def test_power_law_closed_form():
    profile = WindProfile("power", exponent=0.14)
    u = mean_wind_speed(18.0, 30.0, HEIGHTS, profile)
    expected = [18.0 * (z / 30.0) ** 0.14 for z in HEIGHTS]
    np.testing.assert_allclose(u, expected, rtol=1e-14, atol=0.0)  # same formula: rounding
    # the default is DNV's open-sea exponent 0.12
    assert mean_wind_speed(20.0, 10.0, 100.0) == pytest.approx(20.0 * 10.0 ** 0.12, rel=1e-14)


def test_log_law_closed_form():
    profile = WindProfile("log", roughness=0.002)
    u = mean_wind_speed(25.0, 10.0, HEIGHTS, profile)
    expected = [25.0 * math.log(z / 0.002) / math.log(10.0 / 0.002) for z in HEIGHTS]
    np.testing.assert_allclose(u, expected, rtol=1e-14, atol=0.0)  # same formula: rounding


def test_npd_closed_form_from_10m():
    profile = WindProfile("npd")
    u = mean_wind_speed(20.0, 10.0, HEIGHTS, profile)
    np.testing.assert_allclose(u, [npd_by_hand(20.0, z) for z in HEIGHTS], rtol=1e-14, atol=0.0)
    # by hand: C = 0.0573 * sqrt(3.96) = 0.11402556, U(100) = 20 (1 + C ln 10) = 25.251071
    assert mean_wind_speed(20.0, 10.0, 100.0, profile) == pytest.approx(25.251071, rel=1e-7)


@pytest.mark.parametrize("kind", PROFILE_KINDS)
@pytest.mark.parametrize("height", [3.0, 10.0, 47.0])
def test_identity_at_the_reference_height(kind, height):
    # power and log are exact up to rounding; npd goes through the root U0 found to
    # ~1e-14 relative, then back: 1e-12 leaves a wide margin.
    u = mean_wind_speed(23.0, height, height, WindProfile(kind))
    assert u == pytest.approx(23.0, rel=1e-12)


@pytest.mark.parametrize("height", [2.0, 60.0, 140.0])
def test_npd_round_trip(height):
    """10 m -> height -> 10 m returns U0 (the root is solved to ~1e-14 relative)."""
    profile = WindProfile("npd")
    u0 = 31.0
    u_h = mean_wind_speed(u0, 10.0, height, profile)
    assert u_h == pytest.approx(npd_by_hand(u0, height), rel=1e-14)
    assert speed_at_10m(u_h, height, profile) == pytest.approx(u0, rel=1e-12)
    # and the profile through the solved U0 gives the same speeds at other heights
    np.testing.assert_allclose(mean_wind_speed(u_h, height, HEIGHTS, profile),
                               mean_wind_speed(u0, 10.0, HEIGHTS, profile), rtol=1e-12)


def test_speed_at_10m_power_and_log():
    assert speed_at_10m(20.0, 40.0) == pytest.approx(20.0 * 0.25 ** 0.12, rel=1e-14)
    log = WindProfile("log", roughness=1e-3)
    assert speed_at_10m(20.0, 40.0, log) == pytest.approx(
        20.0 * math.log(1e4) / math.log(4e4), rel=1e-14)


@pytest.mark.parametrize("kind", PROFILE_KINDS)
def test_calm_and_shapes(kind):
    profile = WindProfile(kind)
    np.testing.assert_array_equal(mean_wind_speed(0.0, 20.0, HEIGHTS, profile), 0.0)
    assert speed_at_10m(0.0, 20.0, profile) == 0.0
    assert isinstance(mean_wind_speed(10.0, 20.0, 5.0, profile), float)
    assert mean_wind_speed(10.0, 20.0, np.ones((2, 3)), profile).shape == (2, 3)


def test_kind_is_case_insensitive():
    assert WindProfile(" NPD ").kind == "npd"


@pytest.mark.parametrize("call, parameter", [
    (lambda: mean_wind_speed(20.0, 0.0, 5.0), "height"),
    (lambda: mean_wind_speed(20.0, -3.0, 5.0), "height"),
    (lambda: mean_wind_speed(20.0, 10.0, [5.0, 0.0]), "z"),
    (lambda: mean_wind_speed(20.0, 10.0, np.nan), "z"),
    (lambda: mean_wind_speed(-1.0, 10.0, 5.0), "speed"),
    (lambda: mean_wind_speed(np.inf, 10.0, 5.0), "speed"),
    (lambda: speed_at_10m(20.0, 0.0, WindProfile("npd")), "height"),
    (lambda: WindProfile("cubic"), "kind"),
    (lambda: WindProfile("power", exponent=-0.1), "exponent"),
    (lambda: WindProfile("log", roughness=0.0), "roughness"),
    (lambda: mean_wind_speed(20.0, 10.0, 0.05, WindProfile("log", roughness=0.1)), "z"),
    (lambda: mean_wind_speed(20.0, 0.05, 10.0, WindProfile("log", roughness=0.1)), "height"),
    # 1 cm: the npd profile reaches at most ~4.4 m/s there (its maximum over U0)
    (lambda: speed_at_10m(10.0, 0.01, WindProfile("npd")), "speed"),
    (lambda: mean_wind_speed(20.0, 10.0, 1e-4, WindProfile("npd")), "z"),
])
def test_bad_input_names_the_parameter(call, parameter):
    with pytest.raises(ValueError, match=rf"^{parameter}\b"):
        call()
