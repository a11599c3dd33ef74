"""The second-order loads as harmonics (``forces.second_order``) against the literal double sum
over ordered pairs (``waves.second_order_synthesis.direct_double_sum``), on random seas and random
Hermitian / symmetric transfer matrices: agreement to round-off (1e-10 of the force's scale)."""

import numpy as np
import pytest

from flotilla.forces.excitation import excitation_force
from flotilla.forces.second_order import (difference_harmonics, harmonics_model, mean_harmonic, sum_harmonics,
                                          translation_phase)
from flotilla.waves.second_order_synthesis import direct_double_sum, newman_transfer


def _sea(n, rng, commensurate=False):
    omega = 0.3 + 0.05 * np.arange(n) if commensurate else np.sort(rng.uniform(0.3, 1.2, n))
    return rng.uniform(0.2, 1.5, n), omega, rng.uniform(0, 2 * np.pi, n)


def _hermitian(n, m, rng):
    q = rng.normal(size=(n, n, m)) + 1j * rng.normal(size=(n, n, m))
    return 0.5 * (q + np.conj(np.transpose(q, (1, 0, 2))))


def _series(omega, values, t):
    model = harmonics_model(omega, values, np.arange(values.shape[1]), values.shape[1], 0.0)
    return np.array([excitation_force(model, ti) for ti in t])


@pytest.mark.parametrize("commensurate", [False, True])
def test_difference_harmonics_are_the_double_sum(commensurate):
    rng = np.random.default_rng(3)
    a, w, p = _sea(9, rng, commensurate)
    q = _hermitian(9, 2, rng)
    omega, values = difference_harmonics(a * np.exp(1j * p), w, q)
    t = np.linspace(0.0, 300.0, 97)
    expected = direct_double_sum(a, w, p, q, t, "difference")
    np.testing.assert_allclose(_series(omega, values, t), expected, atol=1e-10 * np.abs(expected).max())
    assert np.all(omega >= 0.0)
    if commensurate:      # equal differences merged: at most one harmonic per multiple of the step
        assert len(omega) <= 9


def test_sum_harmonics_are_the_double_sum():
    rng = np.random.default_rng(4)
    a, w, p = _sea(7, rng)
    q = rng.normal(size=(7, 7, 3)) + 1j * rng.normal(size=(7, 7, 3))
    q = 0.5 * (q + np.transpose(q, (1, 0, 2)))
    omega, values = sum_harmonics(a * np.exp(1j * p), w, q)
    t = np.linspace(0.0, 100.0, 131)
    expected = direct_double_sum(a, w, p, q, t, "sum")
    np.testing.assert_allclose(_series(omega, values, t), expected, atol=1e-10 * np.abs(expected).max())


def test_regular_and_bichromatic_identities():
    """A regular wave: mean a^2 Q(w, w), sum-frequency amplitude a^2 |Q+(w, w)|; a bichromatic
    sea: difference-frequency amplitude 2 a1 a2 |Q(w1, w2)| (docs/conventions.md)."""
    q = np.array([[[2.0], [1.0 - 0.5j]], [[1.0 + 0.5j], [3.0]]])
    amplitude = np.array([0.8, 0.5 * np.exp(0.3j)])
    omega, values = difference_harmonics(amplitude, np.array([0.6, 0.7]), q)
    mean = values[omega == 0.0, 0].real.item()
    assert mean == pytest.approx(0.8 ** 2 * 2.0 + 0.5 ** 2 * 3.0)
    slow = values[np.isclose(omega, 0.1), 0].item()
    assert abs(slow) == pytest.approx(2 * 0.8 * 0.5 * abs(1.0 + 0.5j))
    omega, values = sum_harmonics(np.array([0.8]), np.array([0.6]), np.array([[[1.0 + 2.0j]]]))
    assert omega.tolist() == [1.2] and abs(values[0, 0]) == pytest.approx(0.64 * abs(1 + 2j))


def test_mean_harmonic_is_the_mean_of_newman():
    """The ``mean`` model is the mean of Newman's (and of the full QTF on its diagonal)."""
    rng = np.random.default_rng(5)
    a, w, p = _sea(6, rng)
    diagonal = rng.normal(size=(6, 2))
    amplitude = a * np.exp(1j * p)
    omega, values = difference_harmonics(amplitude, w, newman_transfer(diagonal))
    _, mean = mean_harmonic(amplitude, diagonal)
    np.testing.assert_allclose(values[omega == 0.0].real, mean.real, rtol=1e-13)


def test_translation_phase_is_the_moved_sea():
    """Shifting a body by d is the same as shifting the sea's phases by -k . d."""
    rng = np.random.default_rng(6)
    a, w, p = _sea(5, rng)
    k, beta, d = w ** 2 / 9.81, rng.uniform(0, 2 * np.pi, 5), np.array([12.0, -7.0])
    q = _hermitian(5, 1, rng)
    moved = q * translation_phase(k, beta, d, "difference")[..., None]
    local = a * np.exp(1j * (p + k * (np.cos(beta) * d[0] + np.sin(beta) * d[1])))
    t = np.linspace(0, 50, 11)
    np.testing.assert_allclose(direct_double_sum(a, w, p, moved, t, "difference"),
                               direct_double_sum(np.abs(local), w, np.angle(local), q, t, "difference"),
                               atol=1e-12 * np.abs(q).max())
