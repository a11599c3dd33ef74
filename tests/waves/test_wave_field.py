"""Tests of regular and irregular wave fields, the elevation convention and the ramp."""

import numpy as np
import pytest
from scipy import integrate

from flotilla.waves import (WaveComponents, elevation, irregular_wave, jonswap, regular_wave,
                            significant_band, smooth_ramp, still_water, wavenumber)

G = 9.81


@pytest.fixture(scope="module")
def three_hour_sea():
    hs, tp, duration = 2.0, 10.0, 3 * 3600.0
    return hs, tp, duration, irregular_wave("jonswap", hs, tp, 0.3, 42, duration, np.inf, G)


# --- regular waves and the phase convention ---------------------------------------------------

def test_regular_wave_is_periodic_in_space():
    w, depth = 0.7, 30.0
    wave = regular_wave(1.5, w, np.deg2rad(30.0), phase=0.4, depth=depth, g=G)
    lam = 2 * np.pi / wavenumber(w, depth, G)
    b = np.deg2rad(30.0)
    t = np.linspace(0.0, 40.0, 201)
    shifted = elevation(wave, t, x=lam * np.cos(b), y=lam * np.sin(b))
    np.testing.assert_allclose(shifted, elevation(wave, t), atol=1e-12)
    # a shift along the crest (perpendicular to the direction) changes nothing either
    np.testing.assert_allclose(elevation(wave, t, x=-17.0 * np.sin(b), y=17.0 * np.cos(b)),
                               elevation(wave, t), atol=1e-12)


@pytest.mark.parametrize("direction, unit", [(0.0, (1.0, 0.0)), (np.pi / 2, (0.0, 1.0)),
                                             (np.pi, (-1.0, 0.0))])
def test_crest_travels_towards_the_direction(direction, unit):
    """A crest at x = 0 at t = 0 is at L/4 along the direction at t = T/4."""
    a, w = 1.0, 0.9
    wave = regular_wave(a, w, direction, g=G)
    lam, period = 2 * np.pi / wave.wavenumber[0], 2 * np.pi / w
    assert elevation(wave, 0.0) == pytest.approx(a, abs=1e-15)
    s = np.linspace(-0.1, 0.1, 201) * lam + lam / 4  # positions around L/4 along the direction
    eta = elevation(wave, period / 4, x=s * unit[0], y=s * unit[1])
    assert s[np.argmax(eta)] == pytest.approx(lam / 4, abs=1e-9 * lam)
    assert eta.max() == pytest.approx(a, abs=1e-12)
    # ... and not a quarter wavelength the other way
    assert elevation(wave, period / 4, x=-lam / 4 * unit[0], y=-lam / 4 * unit[1]) == \
        pytest.approx(-a, abs=1e-12)


def test_complex_amplitude_convention():
    """eta(x, y, t) = Re(A exp(i (k.x - w t))) with A = a exp(i phase)."""
    wave = regular_wave(0.8, 1.1, 2.0, phase=-1.3, depth=25.0, g=G)
    A = wave.complex_amplitudes()[0]
    assert A == pytest.approx(0.8 * np.exp(-1.3j), abs=1e-15)
    t, x, y = np.linspace(0, 30, 50), 12.0, -7.0
    k, b, w = wave.wavenumber[0], wave.direction[0], wave.omega[0]
    expected = np.real(A * np.exp(1j * (k * (x * np.cos(b) + y * np.sin(b)) - w * t)))
    np.testing.assert_allclose(wave.elevation(t, x, y), expected, atol=1e-13)


def test_elevation_broadcasts_and_still_water():
    wave = regular_wave(1.0, 0.5, 0.0, g=G)
    out = elevation(wave, np.zeros((2, 3)), x=np.array([0.0, 1.0, 2.0]))
    assert out.shape == (2, 3)
    assert isinstance(elevation(wave, 1.0), float)
    calm = still_water()
    assert calm.n_components == 0
    np.testing.assert_array_equal(elevation(calm, np.arange(4.0)), 0.0)


def test_components_are_read_only_and_validated():
    wave = regular_wave(1.0, 0.5, 0.0, g=G)
    with pytest.raises(ValueError):
        wave.amplitude[0] = 2.0
    with pytest.raises(ValueError):
        WaveComponents([1.0, 2.0], [1.0], [0.0], [0.0], [0.1])
    with pytest.raises(ValueError):
        regular_wave(1.0, 0.0, 0.0)


# --- irregular waves ----------------------------------------------------------------------------

def test_discretisation_rules(three_hour_sea):
    hs, tp, duration, sea = three_hour_sea
    w = sea.omega
    n = sea.n_components
    w0, w1 = w.min(), w.max()
    # bins of equal width dw <= 2 pi / duration, one frequency in each
    band = significant_band(lambda om: jonswap(om, hs, tp), np.geomspace(0.1, 20.0, 40001))
    dw_bound = 2 * np.pi / duration
    assert n >= (w1 - w0) / dw_bound
    assert np.all(np.diff(w) > 0.0)
    assert np.all(sea.direction == 0.3)
    np.testing.assert_allclose(sea.wavenumber, w ** 2 / G, rtol=1e-15)
    assert np.all((sea.phase >= 0.0) & (sea.phase < 2 * np.pi))
    assert band.omega_min == pytest.approx(w0, rel=2e-3)
    assert band.omega_max == pytest.approx(w1, rel=2e-3)


def test_band_keeps_the_energy_fraction(three_hour_sea):
    hs, tp, duration, sea = three_hour_sea
    m0 = hs ** 2 / 16
    assert 0.999 <= sea.energy_fraction < 0.9995
    # the amplitudes give the band's m0 (midpoint rule): sum a^2 / 2 == m0 truncated
    assert sea.variance() == pytest.approx(sea.energy_fraction * m0, rel=1e-3)
    assert sea.variance() == pytest.approx(m0, rel=2e-3)


def test_time_sampled_variance_of_three_hours(three_hour_sea):
    """Variance of a 3 h record, sampled every 2 s, within 3 % of m0.

    Unlike ``sum a^2 / 2`` (exact), the variance of one 3 h record fluctuates around m0 with a
    standard deviation of about 2 % for this spectrum, whatever the number of components (it is
    the finite record length, ~1000 peak periods, that sets it). The seed is fixed, so the test
    is deterministic. Aliasing of the 2 s sampling does not bias a variance.
    """
    hs, tp, duration, sea = three_hour_sea
    t = np.arange(0.0, duration, 2.0)
    eta = elevation(sea, t)
    assert abs(eta.mean()) < 0.02 * hs
    assert eta.var() == pytest.approx(hs ** 2 / 16, rel=0.03)


def test_no_repetition_within_or_after_the_duration():
    """The record does not repeat at 2 pi / dw (it would, exactly, with bin-centre frequencies)."""
    duration, w0, w1 = 600.0, 0.4, 3.0
    sea = irregular_wave("pierson_moskowitz", 1.0, 8.0, 0.0, 7, duration, np.inf, G,
                         omega_min=w0, omega_max=w1)
    n = sea.n_components
    dw = (w1 - w0) / n
    assert n == int(np.ceil((w1 - w0) * duration / (2 * np.pi)))
    assert dw <= 2 * np.pi / duration
    lower_edges = w0 + np.arange(n) * dw
    assert np.all((sea.omega >= lower_edges) & (sea.omega < lower_edges + dw))
    lag = 2 * np.pi / dw  # >= duration
    t = np.arange(0.0, lag, 0.25)
    rho = np.corrcoef(elevation(sea, t), elevation(sea, t + lag))[0, 1]
    assert abs(rho) < 0.3
    # Neither does its envelope (group structure): with frequencies on a grid of spacing dw the
    # analytic signal would repeat up to a constant phase factor, the envelope exactly.
    assert abs(np.corrcoef(envelope(sea, t), envelope(sea, t + lag))[0, 1]) < 0.3
    centres = lower_edges + 0.5 * dw
    gridded = WaveComponents(centres, sea.amplitude, sea.phase, sea.direction, centres ** 2 / G)
    np.testing.assert_allclose(envelope(gridded, t + lag), envelope(gridded, t), rtol=1e-8)
    # ... and the elevation itself when the frequencies are integer multiples of dw
    multiples = (np.arange(n) + np.round(w0 / dw) + 0.5) * dw
    periodic = WaveComponents(multiples, sea.amplitude, sea.phase, sea.direction,
                              multiples ** 2 / G)
    np.testing.assert_allclose(elevation(periodic, t + 2 * lag), elevation(periodic, t),
                               atol=1e-9)


def envelope(components, t):
    """|sum_j A_j exp(-i w_j t)| [m]: the envelope of the elevation at the origin."""
    return np.abs(np.exp(-1j * np.multiply.outer(t, components.omega))
                  @ components.complex_amplitudes())


def test_deterministic_given_a_seed():
    args = ("jonswap", 3.0, 9.0, 1.0)
    a = irregular_wave(*args, 123, 1800.0, 40.0, G)
    b = irregular_wave(*args, 123, 1800.0, 40.0, G)
    c = irregular_wave(*args, 124, 1800.0, 40.0, G)
    for name in ("omega", "amplitude", "phase", "direction", "wavenumber"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert not np.array_equal(a.phase, c.phase)
    np.testing.assert_allclose(a.wavenumber * np.tanh(a.wavenumber * 40.0) * G, a.omega ** 2,
                               rtol=1e-12)


def test_explicit_band_and_component_count():
    hs, tp = 2.0, 8.0
    sea = irregular_wave("jonswap", hs, tp, 0.0, 1, 1000.0, np.inf, G, gamma=2.0,
                         omega_min=0.5, omega_max=1.5, n_components=400)
    assert sea.n_components == 400
    assert 0.5 < sea.omega.min() < 0.5 + 1.0 / 400
    assert 1.5 - 1.0 / 400 < sea.omega.max() < 1.5
    expected = integrate.quad(lambda w: jonswap(w, hs, tp, gamma=2.0), 0.5, 1.5)[0]
    assert sea.energy_fraction == pytest.approx(expected / (hs ** 2 / 16), rel=1e-8)
    with pytest.raises(ValueError, match="too few"):
        irregular_wave("jonswap", hs, tp, 0.0, 1, 1000.0, np.inf, G, omega_min=0.5,
                       omega_max=1.5, n_components=100)


def test_significant_band_level_set():
    w = np.linspace(0.0, 10.0, 10001)
    s = np.exp(-0.5 * ((w - 5.0) / 0.5) ** 2)  # Gaussian: 99 % within +-2.576 sigma
    band = significant_band(s, w, 0.99)
    assert band.omega_min == pytest.approx(5.0 - 2.576 * 0.5, abs=2e-3)
    assert band.omega_max == pytest.approx(5.0 + 2.576 * 0.5, abs=2e-3)
    assert 0.99 <= band.energy_fraction < 0.9902


# --- ramp ---------------------------------------------------------------------------------------

def test_smooth_ramp():
    t = np.array([-1.0, 0.0, 2.5, 5.0, 7.5, 10.0, 12.0])
    np.testing.assert_allclose(smooth_ramp(t, 10.0),
                               [0.0, 0.0, 0.5 * (1 - np.cos(np.pi / 4)), 0.5,
                                0.5 * (1 - np.cos(3 * np.pi / 4)), 1.0, 1.0], atol=1e-15)
    np.testing.assert_array_equal(smooth_ramp(t, 0.0), 1.0)
    assert smooth_ramp(3.0, 10.0) == pytest.approx(0.5 * (1 - np.cos(0.3 * np.pi)))
    assert isinstance(smooth_ramp(3.0, 10.0), float)
    with pytest.raises(ValueError):
        smooth_ramp(t, -1.0)


def test_spectrum_function_and_single_bound():
    from flotilla.waves import pierson_moskowitz
    by_name = irregular_wave("pierson_moskowitz", 1.5, 7.0, 0.0, 5, 900.0, np.inf, G)
    by_function = irregular_wave(pierson_moskowitz, 1.5, 7.0, 0.0, 5, 900.0, np.inf, G)
    np.testing.assert_allclose(by_function.omega, by_name.omega, rtol=1e-3)
    assert by_function.energy_fraction == pytest.approx(by_name.energy_fraction, abs=1e-4)
    capped = irregular_wave("pierson_moskowitz", 1.5, 7.0, 0.0, 5, 900.0, np.inf, G,
                            omega_max=2.0)
    assert capped.omega.max() < 2.0
    assert capped.omega.min() == pytest.approx(by_name.omega.min(), abs=2 * np.pi / 900.0)
    assert capped.energy_fraction < 0.999


def test_the_results_wave_record_is_the_direct_sum_of_the_components():
    # the output record is synthesised on the output grid (engines.common.wave_record); against
    # the direct sum over components x outputs: the synthesis is exact to about 1e-9 of the
    # record (Taylor series truncated at 1e-9, rounding of the FFTs), tolerance 1e-8
    from types import SimpleNamespace
    from flotilla.engines.common import output_grid, wave_record
    from flotilla.waves.wave_field import elevation, irregular_wave
    waves = irregular_wave("jonswap", 2.5, 10.0, 3.14159, 2, 10800.0, float("inf"), 9.81)
    settings = SimpleNamespace(duration=10800.0, output_interval=0.5)
    record = wave_record(waves, settings)
    direct = elevation(waves, output_grid(settings))
    assert record.shape == direct.shape and waves.n_components > 1000
    np.testing.assert_allclose(record, direct, rtol=0, atol=1e-8 * np.abs(direct).max())
