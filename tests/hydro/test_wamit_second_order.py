"""WAMIT second-order readers on the IEA-15 semi's .12d/.12s and on small synthetic files.

The raw files are parsed here with numpy.loadtxt, independently of the reader.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from flotilla.errors import HydroDataError
from flotilla.hydro.qtf import DIFFERENCE, SUM
from flotilla.hydro.wamit_second_order import read_wamit_mean_drift, read_wamit_qtf

from support.paths import shared_data

RHO, G, ULEN = 1025.0, 9.80665, 1.0


@pytest.fixture(scope="module")
def semi_files():
    prefix = shared_data("wamit-iea15-semi", "IEA-15-240-RWT-UMaineSemi.12d").with_suffix("")
    return Path(str(prefix) + ".12d"), Path(str(prefix) + ".12s")


@pytest.fixture(scope="module")
def difference(semi_files):
    return read_wamit_qtf(semi_files[0], water_density=RHO, gravity=G, ulen=ULEN)


@pytest.fixture(scope="module")
def total_sum(semi_files):
    return read_wamit_qtf(semi_files[1], water_density=RHO, gravity=G, ulen=ULEN)


def _scale(mode: int) -> float:
    return RHO * G * ULEN ** (1 if mode <= 3 else 2)


def test_semi_grid_heading_and_kind(difference, total_sum):
    assert difference.kind == DIFFERENCE and total_sum.kind == SUM
    # the files hold 46 frequencies, 0.25 to 2.5 rad/s by 0.05 (periods printed to 5 digits: 5e-5 relative)
    assert len(difference.omega) == 46
    assert difference.omega == pytest.approx(0.25 + 0.05 * np.arange(46), rel=5e-5)
    assert difference.headings.tolist() == [0.0]
    assert difference.available.all() and total_sum.available.all()


@pytest.mark.parametrize("which", [0, 1])
def test_semi_values_are_dimensional_and_conjugated(semi_files, difference, total_sum, which):
    raw = np.loadtxt(semi_files[which])
    qtf = (difference, total_sum)[which]
    rng = np.random.default_rng(3)
    for row in raw[rng.choice(len(raw), 40, replace=False)]:
        w1, w2 = 2 * np.pi / row[0], 2 * np.pi / row[1]
        mode = int(row[4])
        i = int(np.argmin(np.abs(qtf.omega - w1)))
        j = int(np.argmin(np.abs(qtf.omega - w2)))
        expected = (row[7] - 1j * row[8]) * _scale(mode)
        if i == j and which == 0:
            expected = expected.real
        assert qtf.values[i, j, 0, 0, mode - 1] == pytest.approx(expected, rel=1e-12, abs=1e-9)


def test_semi_files_hold_one_triangle_and_the_container_both(semi_files, difference, total_sum):
    raw_d, raw_s = (np.loadtxt(p) for p in semi_files)
    # .12d lists PER_1 <= PER_2 only (omega_1 >= omega_2); .12s mostly the other way round
    assert np.all(raw_d[:, 0] <= raw_d[:, 1])
    assert len(raw_d) == 6 * 46 * 47 // 2
    d = difference.values
    assert np.allclose(d, np.conj(np.transpose(d, (1, 0, 3, 2, 4))), rtol=0, atol=1e-9 * np.abs(d).max())
    s = total_sum.values
    assert np.array_equal(s, np.transpose(s, (1, 0, 3, 2, 4)))
    assert not np.allclose(d[5, 2, 0, 0, 0], d[2, 5, 0, 0, 0])   # not trivially real


def test_semi_difference_diagonal_is_real_mean_drift(semi_files, difference):
    raw = np.loadtxt(semi_files[0])
    diagonal = raw[raw[:, 0] == raw[:, 1]]
    for mode in (1, 3, 5):                       # surge, heave, pitch: head-on symmetric modes
        rows = diagonal[diagonal[:, 4] == mode]
        everything = raw[raw[:, 4] == mode]
        assert np.abs(rows[:, 8]).max() < 1e-7 * np.abs(everything[:, 7] + 1j * everything[:, 8]).max()
    drift = difference.mean_drift()
    surge = drift.unidirectional()[:, 0, 0]
    per = 2 * np.pi / difference.omega
    rows = diagonal[diagonal[:, 4] == 1]
    assert surge == pytest.approx(np.interp(per[::-1], rows[::-1, 0], rows[::-1, 7])[::-1] * _scale(1),
                                  rel=1e-9)
    # waves travelling to +x push the semi to +x once they are short enough to be reflected
    assert np.all(surge[difference.omega >= 0.6] > 0.0)


def test_semi_coverage_errors(difference, total_sum):
    with pytest.raises(HydroDataError, match=r"12d does not cover omega = \(0\.2, 0\.2\) rad/s, headings = \(0, 0\) deg"):
        difference.at_components([0.2, 0.6], 0.0)
    with pytest.raises(HydroDataError, match=r"12s does not cover .*headings = \(90, 90\) deg"):
        total_sum.at_components([0.4, 0.6], np.pi / 2)


def _row(per1, per2, beta1, beta2, mode, re, im):
    mod, pha = abs(re + 1j * im), np.degrees(np.angle(re + 1j * im))
    return f"{per1:12.5E} {per2:12.5E} {beta1:10.3f} {beta2:10.3f} {mode:4d} " \
           f"{mod:12.5E} {pha:12.5E} {re:12.5E} {im:12.5E}\n"


def test_synthetic_two_bodies_one_triangle_negative_modes(tmp_path):
    periods = (10.0, 8.0, 6.0)
    lines = ["  WAMIT second-order file written by hand\n"]
    for a, per1 in enumerate(periods):
        for per2 in periods[:a + 1]:                            # PER_1 <= PER_2 only
            for mode in (1, 5, 7, 12):
                value = (mode + per1 / 10) + 1j * (0.0 if per1 == per2 else mode - per2 / 10)
                lines.append(_row(per1, per2, 0.0, 0.0, mode, value.real, value.imag))
    lines.append(_row(10.0, 10.0, 0.0, 0.0, -3, 9.0, 0.0))
    path = tmp_path / "two.12d"
    path.write_text("".join(lines))
    with pytest.warns(UserWarning, match=r"two\.12d: 1 rows with negative mode numbers"):
        qtf = read_wamit_qtf(path, water_density=1000.0, gravity=10.0, ulen=2.0,
                             reference_points=[[0, 0, 0], [50, 0, -5]])
    assert qtf.n_bodies == 2 and qtf.body_names == ("1", "2")
    assert qtf.reference_points[1].tolist() == [50.0, 0.0, -5.0]
    assert qtf.dofs_present.tolist() == [True, False, False, False, True, False,
                                         True, False, False, False, False, True]
    w = 2 * np.pi / np.array(periods)                          # ascending: 0.628, 0.785, 1.047
    assert qtf.omega == pytest.approx(np.sort(w))
    # row (PER_1 = 6, PER_2 = 10, mode 12): a moment of body 2, scaled by rho g L^2
    expected = np.conj((12 + 0.6) + 1j * (12 - 1.0)) * 1000.0 * 10.0 * 4.0
    assert qtf.values[2, 0, 0, 0, 11] == pytest.approx(expected)
    assert qtf.values[0, 2, 0, 0, 11] == pytest.approx(np.conj(expected))
    # mode 7: surge of body 2, a force, scaled by rho g L
    assert qtf.values[1, 1, 0, 0, 6] == pytest.approx((7 + 0.8) * 1000.0 * 10.0 * 2.0)
    assert qtf.values[0, 0, 0, 0, 2] == 0.0                    # the skipped row (mode -3)


def test_synthetic_sum_file_in_frequencies(tmp_path):
    path = tmp_path / "freq.12s"
    path.write_text(_row(0.5, 0.7, 0.0, 0.0, 3, 1.0, 2.0) + _row(0.5, 0.5, 0.0, 0.0, 3, 3.0, 0.5)
                    + _row(0.7, 0.7, 0.0, 0.0, 3, 4.0, -1.0))
    qtf = read_wamit_qtf(path, gravity=9.81, abscissa="frequency")
    assert qtf.omega.tolist() == [0.5, 0.7]
    assert qtf.values[1, 0, 0, 0, 2] == pytest.approx((1.0 - 2.0j) * 1025 * 9.81)
    assert qtf.values[0, 0, 0, 0, 2] == pytest.approx((3.0 - 0.5j) * 1025 * 9.81)   # sum: complex
    with pytest.raises(HydroDataError, match="abscissa"):
        read_wamit_qtf(path, gravity=9.81, abscissa="hertz")


def test_synthetic_mean_drift_files(tmp_path):
    momentum = tmp_path / "drift.8"
    rows = []
    for per in (12.0, 8.0):
        for mode in (1, 2, 6):
            rows.append(f"{per:12.5E} {180.0:10.3f} {180.0:10.3f} {mode:4d} {1.0:12.5E} {0.0:12.5E} "
                        f"{-mode * per / 10:12.5E} {0.0:12.5E}\n")
    momentum.write_text("".join(rows))
    drift = read_wamit_mean_drift(momentum, water_density=1025.0, gravity=9.81)
    assert drift.metadata["method"] == "momentum"
    assert drift.dofs_present.tolist() == [True, True, False, False, False, True]
    assert drift.headings == pytest.approx([np.pi])
    assert drift.unidirectional()[:, 0, 5] == pytest.approx(
        [-6 * 1.2 * 1025 * 9.81, -6 * 0.8 * 1025 * 9.81])   # ascending omega: 12 s first
    # older single-heading layout of a pressure file
    pressure = tmp_path / "old.9"
    pressure.write_text(" 1.0E+01  90.0  3  2.0  0.0  2.0  0.0\n 5.0E+00  90.0  3  1.0  0.0  1.0  0.0\n")
    old = read_wamit_mean_drift(pressure, gravity=9.81)
    assert old.values[:, 0, 0, 2].real == pytest.approx([2.0 * 1025 * 9.81, 1.0 * 1025 * 9.81])
    bad = tmp_path / "bad.9"
    bad.write_text(" 1.0E+01  90.0  3  2.0\n")
    with pytest.raises(HydroDataError, match=r"bad\.9, line 1: expected 7 or 8 columns"):
        read_wamit_mean_drift(bad, gravity=9.81)
