"""Tests of the gust components: fixed frequency grid, deterministic amplitudes, phases by seed."""

import math

import numpy as np
import pytest
from scipy import signal

from flotilla.flow import gusts
from flotilla.flow.gusts import (GUST_FREQUENCY_MAX, GUST_PERIOD, gust_components, gust_period,
                                 gust_speed)
from flotilla.flow.wind_spectra import GustParameters, wind_spectrum
from flotilla.forces.excitation_grid import synthesise

THREE_HOURS = 10800.0
CASE = ("npd", 20.0, 10.0)       # NPD spectrum, 20 m/s at 10 m: a typical design wind


def test_gust_period():
    assert gust_period(0.0) == GUST_PERIOD
    assert gust_period(600.0) == GUST_PERIOD
    assert gust_period(GUST_PERIOD) == GUST_PERIOD
    assert gust_period(GUST_PERIOD + 1.0) == 131072.0
    assert gust_period(131072.0) == 131072.0
    assert gust_period(2.0e5) == 262144.0
    assert GUST_PERIOD / 3600.0 == pytest.approx(18.2, abs=0.01)


def test_frequency_grid_and_deterministic_amplitudes():
    omega, amplitudes = gust_components(*CASE, seed=1, duration=THREE_HOURS)
    df = 1.0 / GUST_PERIOD
    n = int(GUST_FREQUENCY_MAX * GUST_PERIOD)                  # 32768 components, k = 1..n
    f = np.arange(1, n + 1) * df
    np.testing.assert_allclose(omega, 2.0 * np.pi * f, rtol=1e-15, atol=0.0)
    s = wind_spectrum("npd", f, 20.0, 10.0)
    # |A_k| = sqrt(2 S df): the same arithmetic, so rounding only
    np.testing.assert_allclose(np.abs(amplitudes), np.sqrt(2.0 * s * df), rtol=1e-14, atol=0.0)
    # so the variance over a full period, sum |A|^2 / 2, is sum S df (rounding of a sum)
    assert np.sum(np.abs(amplitudes) ** 2) / 2.0 == pytest.approx(np.sum(s) * df, rel=1e-12)


def test_same_seed_same_gusts_whatever_the_duration():
    short = gust_components(*CASE, seed=11, duration=600.0)
    for duration in (THREE_HOURS, GUST_PERIOD):
        longer = gust_components(*CASE, seed=11, duration=duration)
        np.testing.assert_array_equal(short[0], longer[0])      # bit for bit
        np.testing.assert_array_equal(short[1], longer[1])


def test_different_seeds_different_phases():
    omega_a, a = gust_components(*CASE, seed=1, duration=THREE_HOURS)
    omega_b, b = gust_components(*CASE, seed=2, duration=THREE_HOURS)
    np.testing.assert_array_equal(omega_a, omega_b)
    # same moduli: |exp(i phi)| differs from 1 by rounding only
    np.testing.assert_allclose(np.abs(a), np.abs(b), rtol=3e-15, atol=0.0)
    phase_change = np.angle(b / a)
    # independent uniform phases: practically none agree (the chance of |dphi| < 1e-6 is 3e-7
    # per component), and their differences are spread over the circle (mean resultant ~ 1/sqrt(n))
    assert np.mean(np.abs(phase_change) < 1e-6) < 1e-3
    assert abs(np.mean(np.exp(1j * phase_change))) < 0.05


def test_runs_longer_than_the_period_use_a_finer_grid():
    omega, _ = gust_components(*CASE, seed=1, duration=1.5 * GUST_PERIOD)
    assert omega[0] == pytest.approx(2.0 * np.pi / 131072.0, rel=1e-15)
    assert omega.size == int(GUST_FREQUENCY_MAX * 131072.0)


def test_no_gust():
    for omega, amplitudes in (gust_components("none", 20.0, 10.0, 1, 600.0),
                              gust_components(" None ", 20.0, 10.0, 1, 600.0),
                              gust_components("npd", 0.0, 10.0, 1, 600.0)):
        assert omega.shape == (0,) and omega.dtype == float
        assert amplitudes.shape == (0,) and amplitudes.dtype == complex


def test_frequency_max_sets_the_band():
    omega, _ = gust_components(*CASE, seed=1, duration=600.0, frequency_max=0.1)
    assert omega.size == int(0.1 * GUST_PERIOD)
    assert omega[-1] / (2.0 * np.pi) <= 0.1


def test_zero_density_components_are_dropped_after_the_draw(monkeypatch):
    """Components where S = 0 are left out and the others keep their phases."""
    reference = gust_components(*CASE, seed=5, duration=600.0)

    def every_other(name, f, *args):
        s = wind_spectrum(name, f, *args)
        s[1::2] = 0.0                               # k = 2, 4, 6, ...
        return s

    monkeypatch.setattr(gusts, "wind_spectrum", every_other)
    omega, amplitudes = gust_components(*CASE, seed=5, duration=600.0)
    np.testing.assert_array_equal(omega, reference[0][0::2])
    np.testing.assert_array_equal(amplitudes, reference[1][0::2])


def test_gust_speed_matches_the_synthesised_grid():
    # 3276 components below 0.05 Hz over 2 min: the direct sum against the grid values of
    # excitation_grid.synthesise, which are exact to ~1e-9 of the standard deviation: 1e-7.
    omega, amplitudes = gust_components(*CASE, seed=3, duration=120.0, frequency_max=0.05)
    grid = synthesise(omega, amplitudes[:, None], 120.0)
    u = gust_speed(omega, amplitudes, grid.times())
    scale = math.sqrt(np.sum(np.abs(amplitudes) ** 2) / 2.0)
    np.testing.assert_allclose(u, grid.values[:, 0], rtol=0.0, atol=1e-7 * scale)
    assert gust_speed(omega, amplitudes, 0.0).shape == ()
    assert float(gust_speed(omega, amplitudes, 0.0)) == pytest.approx(np.sum(amplitudes.real),
                                                                      rel=1e-12)


def test_variance_over_a_full_period_is_exact():
    """Sampled at 0.5 s over exactly one period (131072 points), the harmonics k = 1..32768 are
    discretely orthogonal, so the mean square is sum |A|^2 / 2 = sum S df exactly. The grid
    values are exact to ~1e-9 of the standard deviation: the mean square to 1e-8 relative."""
    omega, amplitudes = gust_components(*CASE, seed=4, duration=THREE_HOURS)
    grid = synthesise(omega, amplitudes[:, None], GUST_PERIOD - 0.5, time_step=0.5)
    u = grid.values[:, 0]
    assert u.size == 131072
    target = np.sum(np.abs(amplitudes) ** 2) / 2.0
    assert np.mean(u ** 2) == pytest.approx(target, rel=1e-8)
    assert abs(np.mean(u)) < 1e-8 * math.sqrt(target)


def three_hour_record(seed):
    """(u at the grid times, grid step, omega, amplitudes) of a 3-hour gust record."""
    omega, amplitudes = gust_components(*CASE, seed=seed, duration=THREE_HOURS)
    grid = synthesise(omega, amplitudes[:, None], THREE_HOURS)
    return grid.values[:, 0], grid.time_step, omega, amplitudes


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_three_hour_record_variance(seed):
    """The sample variance of one 3-hour record against sum S df (the band's variance).

    Over a record of length T shorter than the period the harmonics are not orthogonal, so
    the sample variance scatters about sum S df. For a Gaussian process its relative standard
    deviation is r = sqrt(integral S^2 df / T) / sigma^2 (from Var = (2/T) integral R^2 dtau),
    here 4.8 % (the rectangle sums over the generated band). Running 20 seeds (0..19) gave a
    scatter of 4.0 % about a mean of 0.999 (deterministic amplitudes remove the amplitude part
    of the spread), so the tolerance is 4 r = 19 %, about 4.8 standard deviations of the
    observed scatter."""
    u, _, omega, amplitudes = three_hour_record(seed)
    df = 1.0 / GUST_PERIOD
    s = np.abs(amplitudes) ** 2 / (2.0 * df)                   # S(f_k)
    target = np.sum(s) * df
    r = math.sqrt(np.sum(s ** 2) * df / THREE_HOURS) / target
    assert 0.04 < r < 0.06                                     # the 4.8 % quoted above
    assert np.var(u) == pytest.approx(target, rel=4.0 * r)


def test_three_hour_record_welch_spectrum():
    """Welch's estimate of a 3-hour record against the formula, as the power in the band
    0.005-0.4 Hz (70 % of the generated variance).

    Welch: Hann window, 16384-point segments (Delta f = 1.4e-3 Hz, fine enough that the
    spectrum's curvature biases a bin by well under 1 % from 0.005 Hz up), no overlap, so the
    14 segments are independent and each bin is a chi-square with 2 * 14 degrees of freedom:
    relative spread 1/sqrt(14). Summing the bins of the band averages over an effective
    n_eff = (sum S)^2 / sum S^2 bins (62 here); Hann makes neighbouring bins correlated
    (coefficients 4/9 and 1/36 at one and two bins), which multiplies the variance of the sum
    by 1 + 2 (4/9 + 1/36) = 1.94. So the relative standard deviation of the band power is
    sqrt(1.94 / (14 n_eff)) = 4.7 %, and the tolerance is 4 times that (19 %). Running 20
    seeds gave a scatter of 4.7 % about a mean of 1.004, as predicted."""
    u, dt, _, _ = three_hour_record(7)
    nperseg = 16384
    f, p = signal.welch(u, fs=1.0 / dt, window="hann", nperseg=nperseg, noverlap=0)
    band = (f >= 0.005) & (f <= 0.4)
    s = wind_spectrum("npd", f[band], 20.0, 10.0)
    n_segments = u.size // nperseg
    n_eff = np.sum(s) ** 2 / np.sum(s ** 2)
    spread = math.sqrt(1.94 / (n_segments * n_eff))
    assert n_segments == 14 and 0.04 < spread < 0.055
    df_all = 1.0 / GUST_PERIOD
    f_all = np.arange(1, int(GUST_FREQUENCY_MAX * GUST_PERIOD) + 1) * df_all
    s_all = wind_spectrum("npd", f_all, 20.0, 10.0)
    in_band = (f_all >= 0.005) & (f_all <= 0.4)
    assert np.sum(s_all[in_band]) / np.sum(s_all) > 0.65       # most of the energy
    assert np.sum(p[band]) == pytest.approx(np.sum(s), rel=4.0 * spread)


@pytest.mark.parametrize("call, parameter", [
    (lambda: gust_components("jonswap", 20.0, 10.0, 1, 600.0), "unknown wind spectrum"),
    (lambda: gust_components("npd", -2.0, 10.0, 1, 600.0), "speed"),
    (lambda: gust_components("npd", 20.0, 0.0, 1, 600.0), "height"),
    (lambda: gust_components("npd", 20.0, 10.0, 1, -1.0), "duration"),
    (lambda: gust_components("npd", 20.0, 10.0, 1, 600.0, frequency_max=0.0), "frequency_max"),
    (lambda: gust_components("kaimal", 20.0, 10.0, 1, 600.0, parameters=GustParameters()),
     "turbulence_intensity"),
    (lambda: gust_period(np.nan), "duration"),
    (lambda: gust_speed(np.ones(3), np.ones(2), 0.0), "omega"),
])
def test_bad_input_names_the_parameter(call, parameter):
    with pytest.raises(ValueError, match=rf"^{parameter}\b"):
        call()
