"""Tests of the QTF containers (flotilla.hydro.qtf) on small synthetic grids."""

from __future__ import annotations

import numpy as np
import pytest

from flotilla.errors import HydroDataError
from flotilla.hydro.qtf import (DIFFERENCE, SUM, MeanDriftCoefficients, QuadraticTransferFunction,
                                mean_drift_from_entries, qtf_from_entries)

OMEGA = np.array([0.3, 0.5, 0.8, 1.0])


def _lower_triangle_entries(function, headings=(0.0,), dofs=range(6)):
    """Entries omega_1 >= omega_2 (and any heading pair) of Q = function(w1, w2, b1, b2, dof)."""
    rows = []
    for i, w1 in enumerate(OMEGA):
        for w2 in OMEGA[:i + 1]:
            for b1 in headings:
                for b2 in headings:
                    for k in dofs:
                        rows.append((w1, w2, b1, b2, k, function(w1, w2, b1, b2, k)))
    w1, w2, b1, b2, k, v = (np.array(c) for c in zip(*rows))
    return w1, w2, b1, b2, k.astype(int), v.astype(complex)


def _difference(w1, w2, b1, b2, k):
    """A Hermitian test function: real on the diagonal, conj under exchange."""
    return (k + 1) * (w1 * w2 + np.cos(b1 - b2)) + 1j * (k + 1) * (w1 - w2) * (1.0 + b1 + b2)


def _build(kind, function, headings=(0.0,), **kw):
    return qtf_from_entries(kind, *_lower_triangle_entries(function, headings), n_bodies=1,
                            water_density=1025.0, gravity=9.81, source="test.12d", **kw)


def test_difference_qtf_fills_the_other_triangle_hermitian():
    qtf = _build(DIFFERENCE, _difference, headings=(0.0, np.pi / 2))
    assert qtf.available.all()
    for i, w1 in enumerate(OMEGA):
        for j, w2 in enumerate(OMEGA):
            for h, b1 in enumerate((0.0, np.pi / 2)):
                for l, b2 in enumerate((0.0, np.pi / 2)):
                    expected = _difference(w1, w2, b1, b2, 2) if i >= j else \
                        np.conj(_difference(w2, w1, b2, b1, 2))
                    assert qtf.values[i, j, h, l, 2] == pytest.approx(expected, abs=1e-12)
    drift = qtf.mean_drift().unidirectional()
    assert drift[:, 0, 0] == pytest.approx(OMEGA ** 2 + 1.0)


def test_sum_qtf_is_symmetric():
    qtf = _build(SUM, lambda w1, w2, b1, b2, k: (w1 + 2j * w2) * (k + 1))
    assert np.allclose(qtf.values, np.transpose(qtf.values, (1, 0, 3, 2, 4)), atol=0)
    assert qtf.values[0, 2, 0, 0, 0] == pytest.approx(0.8 + 0.6j)


def test_interpolation_is_bilinear_and_exact_at_nodes():
    qtf = _build(DIFFERENCE, _difference)
    assert qtf.interpolate(0.5, 0.3, 0.0, 0.0)[1] == pytest.approx(_difference(0.5, 0.3, 0, 0, 1))
    # the centre of the cell [0.5, 0.8] x [0.3, 0.5]: the mean of its four nodes
    nodes = [_difference(0.5, 0.3, 0, 0, 1), _difference(0.8, 0.3, 0, 0, 1),
             _difference(0.5, 0.5, 0, 0, 1), _difference(0.8, 0.5, 0, 0, 1)]
    nodes[2] = nodes[2].real                   # the diagonal is a mean drift: real
    assert qtf.interpolate(0.65, 0.4, 0.0, 2 * np.pi)[1] == pytest.approx(np.mean(nodes))
    matrix = qtf.at_components([0.3, 0.65, 1.0], 0.0)
    assert matrix.shape == (3, 3, 6)
    assert np.allclose(matrix, np.conj(np.transpose(matrix, (1, 0, 2))))


def test_coverage_errors_name_the_file_and_the_pair():
    qtf = _build(DIFFERENCE, _difference)
    with pytest.raises(HydroDataError, match=r"test\.12d.*omega = \(1\.2, 0\.5\) rad/s"):
        qtf.interpolate(1.2, 0.5, 0.0, 0.0)
    with pytest.raises(HydroDataError, match=r"test\.12d.*headings = \(0, 30\) deg"):
        qtf.at_components([0.5, 0.6], [0.0, np.radians(30.0)])


def test_incomplete_grid_is_reported():
    w1, w2, b1, b2, k, v = _lower_triangle_entries(_difference)
    hole = (w1 == 0.8) & (w2 == 0.5)
    qtf = qtf_from_entries(DIFFERENCE, w1[~hole], w2[~hole], b1[~hole], b2[~hole], k[~hole],
                           v[~hole], n_bodies=1, water_density=1025.0, gravity=9.81,
                           source="holes.12d")
    assert not qtf.available[2, 1].any() and not qtf.available[1, 2].any()
    qtf.interpolate(0.4, 0.3, 0.0, 0.0)          # away from the hole: fine
    with pytest.raises(HydroDataError, match=r"holes\.12d is incomplete near omega = \(0\.7"):
        qtf.interpolate(0.7, 0.45, 0.0, 0.0)


def test_inconsistent_triangles_warn():
    w1, w2, b1, b2, k, v = _lower_triangle_entries(_difference, dofs=[0])
    off = w1 > w2
    w1 = np.concatenate([w1, w2[off]])
    w2 = np.concatenate([w2, w1[:len(off)][off]])
    b1, b2, k = (np.concatenate([a, a[off]]) for a in (b1, b2, k))
    v = np.concatenate([v, v[off]])               # not conjugated: inconsistent
    with pytest.warns(UserWarning, match="both triangles"):
        qtf_from_entries(DIFFERENCE, w1, w2, b1, b2, k, v, n_bodies=1, water_density=1025.0,
                         gravity=9.81, source="both.12d")


def test_container_rejects_a_non_hermitian_difference_qtf():
    qtf = _build(DIFFERENCE, _difference)
    values = qtf.values.copy()
    values[1, 0, 0, 0, 0] += 1.0
    with pytest.raises(HydroDataError, match="Hermitian"):
        QuadraticTransferFunction(DIFFERENCE, qtf.omega, qtf.headings, values, qtf.available,
                                  qtf.body_names, qtf.reference_points, 1025.0, 9.81, "x")


def test_moved_to_moves_moments_like_first_order():
    qtf = _build(DIFFERENCE, _difference)
    point = np.array([[1.0, -2.0, 3.0]])
    moved = qtf.moved_to(point)
    force = qtf.values[2, 1, 0, 0, :3]
    expected = qtf.values[2, 1, 0, 0, 3:] - np.cross(point[0], force)
    assert moved.values[2, 1, 0, 0, 3:] == pytest.approx(expected)
    assert moved.values[2, 1, 0, 0, :3] == pytest.approx(force)


def test_mean_drift_coefficients_complete_heading_pairs_and_interpolate():
    omega = np.repeat([0.4, 0.6], 2)
    b1 = np.tile([0.0, 0.5], 2)
    b2 = np.zeros(4)
    value = np.array([1.0, 2.0 + 1.0j, 3.0, 4.0 - 2.0j])
    drift = mean_drift_from_entries(omega, b1, b2, np.zeros(4, int), value, n_bodies=1,
                                    water_density=1025.0, gravity=9.81, source="drift.9")
    assert isinstance(drift, MeanDriftCoefficients)
    assert drift.available[:, :, :, 0].sum() == 6          # (0, 0.5) completed by conjugation
    assert drift.values[0, 0, 1, 0] == pytest.approx(2.0 - 1.0j)
    assert drift.interpolate(0.5, 0.0)[0] == pytest.approx(2.0)
    with pytest.raises(HydroDataError, match=r"drift\.9 are incomplete"):
        drift.interpolate(0.5, 0.5, 0.5)                   # (0.5, 0.5) not given
    with pytest.raises(HydroDataError, match=r"drift\.9 do not cover omega = 0\.7"):
        drift.interpolate(0.7, 0.0)


def test_components_of_several_directions_take_their_heading_pair():
    headings = (0.0, np.pi / 2)
    qtf = _build(DIFFERENCE, _difference, headings=headings)
    matrix = qtf.at_components([0.8, 0.5], [np.pi / 2, 0.0])
    assert matrix[0, 1, 3] == pytest.approx(_difference(0.8, 0.5, np.pi / 2, 0.0, 3))
    assert matrix[1, 0, 3] == pytest.approx(np.conj(_difference(0.8, 0.5, np.pi / 2, 0.0, 3)))
    # halfway between the headings: the mean of the two heading nodes (linear in heading)
    halfway = qtf.interpolate(0.8, 0.5, np.pi / 4, 0.0)[3]
    assert halfway == pytest.approx(0.5 * (_difference(0.8, 0.5, 0.0, 0.0, 3)
                                           + _difference(0.8, 0.5, np.pi / 2, 0.0, 3)))
    with pytest.raises(HydroDataError, match=r"headings = \(180, 0\) deg"):
        qtf.interpolate(0.8, 0.5, np.pi, 0.0)


def test_unidirectional_components_take_the_separable_path_exactly():
    """One direction for every component: ``W Q W^T`` per DOF equals the pointwise multilinear
    interpolation (round-off), headings between nodes included; holes are still reported."""
    qtf = _build(DIFFERENCE, _difference, headings=(0.0, 0.5))
    w = np.array([0.3, 0.41, 0.5, 0.77, 0.93, 1.0])
    for heading in (0.0, 0.2, 0.5):
        fast = qtf.at_components(w, heading)
        pointwise = qtf.interpolate(w[:, None], w[None, :], heading, heading)
        np.testing.assert_allclose(fast, pointwise, rtol=0, atol=1e-13 * np.abs(pointwise).max())
        np.testing.assert_array_equal(qtf.at_components(w, heading, dofs=[4])[:, :, 0], fast[:, :, 4])
    w1, w2, b1, b2, k, v = _lower_triangle_entries(_difference)
    hole = (w1 == 0.8) & (w2 == 0.5)
    holed = qtf_from_entries(DIFFERENCE, w1[~hole], w2[~hole], b1[~hole], b2[~hole], k[~hole], v[~hole],
                             n_bodies=1, water_density=1025.0, gravity=9.81, source="holes.12d")
    holed.at_components([0.3, 0.4], 0.0)
    with pytest.raises(HydroDataError, match=r"holes\.12d is incomplete"):
        holed.at_components([0.45, 0.7], 0.0)
