"""Second-order force synthesis (flotilla.waves.second_order_synthesis) against closed forms
(regular and bichromatic seas), the literal double sum, and Newman's approximation."""

from __future__ import annotations

import numpy as np
import pytest

from flotilla.hydro.wamit_second_order import read_wamit_qtf
from flotilla.waves.second_order_synthesis import (commensurate_grid, complex_amplitudes,
                                                   difference_frequency_force, direct_double_sum,
                                                   mean_drift_force, newman_force, newman_transfer,
                                                   sum_frequency_force)

from support.paths import shared_data


@pytest.fixture(scope="module")
def semi():
    prefix = shared_data("wamit-iea15-semi", "IEA-15-240-RWT-UMaineSemi.12d").with_suffix("")
    return (read_wamit_qtf(str(prefix) + ".12d", gravity=9.80665),
            read_wamit_qtf(str(prefix) + ".12s", gravity=9.80665))


def _random_sea(n=10, step=2 * np.pi / 600.0, seed=4, band=(60, 300)):
    """Components on the grid ``m step`` (repeat period 600 s), m drawn in ``band``."""
    rng = np.random.default_rng(seed)
    index = np.sort(rng.choice(np.arange(*band), n, replace=False))
    return rng.uniform(0.1, 1.5, n), index * step, rng.uniform(0, 2 * np.pi, n), step


def _hermitian(n, dofs=3, seed=5):
    rng = np.random.default_rng(seed)
    raw = rng.normal(size=(n, n, dofs)) + 1j * rng.normal(size=(n, n, dofs))
    return 0.5 * (raw + np.conj(np.transpose(raw, (1, 0, 2)))), 0.5 * (raw + np.transpose(raw, (1, 0, 2)))


def test_regular_wave_mean_is_a_squared_times_the_diagonal(semi):
    difference, total = semi
    omega, amplitude, phase = difference.omega[7], 2.0, 0.7          # a node of the grid
    times = np.linspace(0.0, 200.0, 401)
    transfer = difference.at_components([omega], 0.0)
    force = difference_frequency_force([amplitude], [omega], [phase], transfer, times)
    q = difference.values[7, 7, 0, 0].real
    assert np.allclose(force, amplitude ** 2 * q[None, :], rtol=1e-12, atol=0)
    assert mean_drift_force([amplitude], [omega], [phase], transfer) == pytest.approx(amplitude ** 2 * q)
    # the sum-frequency force of a regular wave: a^2 |Q+(w, w)| at 2 w
    plus = total.values[7, 7, 0, 0]
    sum_force = sum_frequency_force([amplitude], [omega], [phase], total.at_components([omega], 0.0), times)
    expected = amplitude ** 2 * np.abs(plus)[None, :] * np.cos(
        2 * omega * times[:, None] - 2 * phase - np.angle(plus)[None, :])
    assert np.allclose(sum_force, expected, rtol=0, atol=1e-10 * np.abs(expected).max())


def test_bichromatic_sea_amplitude_and_phase(semi):
    difference, _ = semi
    w1, w2 = difference.omega[12], difference.omega[9]                 # w1 > w2
    a1, a2, p1, p2 = 1.5, 0.8, 0.3, 2.1
    times = np.linspace(0.0, 400.0, 1601)
    transfer = difference.at_components([w1, w2], 0.0)
    force = difference_frequency_force([a1, a2], [w1, w2], [p1, p2], transfer, times)
    q12 = difference.values[12, 9, 0, 0]
    mean = a1 ** 2 * difference.values[12, 12, 0, 0].real + a2 ** 2 * difference.values[9, 9, 0, 0].real
    expected = mean[None, :] + 2 * a1 * a2 * np.abs(q12)[None, :] * np.cos(
        (w1 - w2) * times[:, None] - (p1 - p2) - np.angle(q12)[None, :])
    assert np.allclose(force, expected, rtol=0, atol=1e-10 * np.abs(expected).max())
    slow = difference_frequency_force([a1, a2], [w1, w2], [p1, p2], transfer, times, include_mean=False)
    assert np.allclose(slow, expected - mean[None, :], rtol=0, atol=1e-10 * np.abs(expected).max())
    # surge: the amplitude really is 2 a1 a2 |Q12|
    assert np.ptp(slow[:, 0]) / 2 == pytest.approx(2 * a1 * a2 * abs(q12[0]), rel=1e-3)


@pytest.mark.parametrize("times_kind", ["dividing", "offset", "other_step", "scattered"])
def test_fast_paths_equal_the_double_sum(times_kind):
    amplitudes, frequencies, phases, step = _random_sea()
    difference, total = _hermitian(len(amplitudes))
    times = {"dividing": np.arange(0.0, 1200.0, 0.5),                 # 2 pi / (step dt) = 1200
             "offset": 17.3 + np.arange(0.0, 900.0, 0.5),
             "other_step": np.arange(0.0, 900.0, 0.37),
             "scattered": np.sort(np.random.default_rng(1).uniform(0.0, 900.0, 400))}[times_kind]
    for kind, transfer, function in (("difference", difference, difference_frequency_force),
                                     ("sum", total, sum_frequency_force)):
        reference = direct_double_sum(amplitudes, frequencies, phases, transfer, times, kind)
        fast = function(amplitudes, frequencies, phases, transfer, times)
        assert np.abs(fast - reference).max() <= 1e-10 * np.abs(reference).max(), kind


def test_not_commensurate_frequencies_use_the_exact_matrix_form():
    amplitudes, frequencies, phases, _ = _random_sea()
    frequencies = frequencies + np.random.default_rng(2).uniform(0.0, 1e-3, len(frequencies))
    assert commensurate_grid(frequencies) is None
    difference, total = _hermitian(len(amplitudes))
    times = np.arange(0.0, 600.0, 0.7)
    for kind, transfer, function in (("difference", difference, difference_frequency_force),
                                     ("sum", total, sum_frequency_force)):
        reference = direct_double_sum(amplitudes, frequencies, phases, transfer, times, kind)
        fast = function(amplitudes, frequencies, phases, transfer, times)
        assert np.abs(fast - reference).max() <= 1e-10 * np.abs(reference).max(), kind


def test_commensurate_grid_is_found_and_checked():
    step = 2 * np.pi / 10800.0
    index = np.array([3000, 3018, 3037, 3500])
    grid = commensurate_grid(index * step)
    assert grid is not None and grid.step == pytest.approx(step, rel=1e-12)
    assert grid.index.tolist() == (index - 3000).tolist()
    assert commensurate_grid(index * step, step=step * 2) is None


def test_full_qtf_restricted_to_newman_equals_newman(semi):
    difference, _ = semi
    amplitudes, frequencies, phases, step = _random_sea(n=14, band=(30, 120))   # 0.31-1.26 rad/s
    diagonal = difference.mean_drift().interpolate(frequencies, 0.0).real     # (n, 6)
    assert np.any(diagonal[:, 4] < 0) and np.any(diagonal[:, 4] > 0)   # both signs of pitch
    times = np.arange(0.0, 1200.0, 0.5)
    newman = newman_force(amplitudes, frequencies, phases, diagonal, times)
    full = difference_frequency_force(amplitudes, frequencies, phases, newman_transfer(diagonal), times)
    assert np.abs(newman - full).max() <= 1e-10 * np.abs(full).max()
    reference = direct_double_sum(amplitudes, frequencies, phases, newman_transfer(diagonal), times[::97],
                                  "difference")
    assert np.abs(newman[::97] - reference).max() <= 1e-10 * np.abs(reference).max()
    # the mean of Newman's force over the repeat period is the exact mean drift
    assert newman.mean(axis=0) == pytest.approx(np.sum(amplitudes[:, None] ** 2 * diagonal, axis=0),
                                                rel=1e-10)


def test_newman_has_no_sum_frequency_content():
    omega = np.array([0.8, 0.9])
    diagonal = np.array([[2.0], [3.0]])
    times = np.arange(0.0, 2 * np.pi / 0.1, 0.05)
    force = newman_force([1.0, 1.0], omega, [0.0, 0.0], diagonal, times)[:, 0]
    # 2 + 3 + 2 sqrt(6) cos(0.1 t): nothing at 1.6, 1.7 or 1.8 rad/s
    assert force == pytest.approx(5.0 + 2 * np.sqrt(6.0) * np.cos(0.1 * times), abs=1e-12)


def test_complex_amplitudes():
    assert complex_amplitudes([2.0], [np.pi / 2])[0] == pytest.approx(2j)
