"""NEMOH v3 reader on the OC3 Hywind spar case (NEMOH v3.0.2, one body, moments about
z = -78 m): sanity checks that could fail, and cross-checks between NEMOH's own files, parsed
here independently of the reader."""

from __future__ import annotations

import re
import shutil

import numpy as np
import pytest

from flotilla.errors import HydroDataError
from flotilla.hydro.nemoh import read_nemoh, read_nemoh_calculation, read_nemoh_qtf
from flotilla.hydro.qtf import DIFFERENCE, SUM

from support.paths import shared_data

RHO, G = 1025.0, 9.81


@pytest.fixture(scope="module")
def case():
    return shared_data("nemoh-oc3-hywind")


@pytest.fixture(scope="module")
def database(case):
    with pytest.warns(UserWarning, match="Nemoh.cal asks for 26 frequencies but the results hold 128"):
        return read_nemoh(case)


def _tec_zones(path):
    zones, rows = [], None
    for line in path.read_text().splitlines():
        if line.lower().startswith("zone"):
            rows = []
            zones.append((line, rows))
        elif rows is not None and line.strip():
            rows.append([float(v) for v in line.split()])
    return [(title, np.array(r)) for title, r in zones]


def test_calculation_file(case):
    calculation = read_nemoh_calculation(case)
    assert calculation.water_density == RHO and calculation.gravity == G
    assert calculation.water_depth == np.inf                     # DEPTH 0: infinite
    assert len(calculation.bodies) == 1
    body = calculation.bodies[0]
    assert body.dofs == [0, 1, 2, 3, 4, 5] and body.forces == [0, 1, 2, 3, 4, 5]
    assert body.reference_point.tolist() == [0.0, 0.0, -78.0]


def test_database_layout(database):
    assert database.body_names == ("1",)
    assert len(database.omega) == 128
    assert database.omega[0] == pytest.approx(0.025) and database.omega[-1] == pytest.approx(6.0)
    assert database.directions.tolist() == [0.0]
    assert database.reference_points.tolist() == [[0.0, 0.0, -78.0]]
    assert database.water_depth == np.inf
    assert database.displaced_volume == pytest.approx([32081.97])
    assert database.center_of_buoyancy[0] == pytest.approx([0.0, 0.0, -62.066])


def test_added_mass_symmetric_positive_and_as_in_the_tec_file(case, database):
    A, B = database.added_mass, database.radiation_damping
    assert np.abs(A - np.transpose(A, (0, 2, 1))).max() < 1e-4 * np.abs(A).max()
    assert np.all(A[:, 0, 0] > 0) and np.all(A[:, 2, 2] > 0) and np.all(A[:, 4, 4] > 0)
    # radiation damping is positive where the mesh resolves the waves (this case's damping
    # goes slightly negative above 3.2 rad/s in heave and 5.4 rad/s in every mode)
    resolved = database.omega <= 3.0
    assert np.all(np.diagonal(B[resolved], axis1=1, axis2=2) >= 0.0)
    # surge-pitch coupling about z = -78 m: the added mass acts above the point, A15 > 0
    assert np.all(A[:, 0, 4] > 0)
    for title, table in _tec_zones(case / "results" / "RadiationCoefficients.tec"):
        motion = int(re.search(r"DoF\s+(\d+)", title).group(1)) - 1
        assert table[:, 0] == pytest.approx(database.omega, rel=1e-3)
        for force in range(6):
            scale_a = np.abs(A[:, force, :]).max() + 1e-300
            scale_b = np.abs(B[:, force, :]).max() + 1e-300
            assert np.abs(table[:, 1 + 2 * force] - A[:, force, motion]).max() < 1e-5 * scale_a
            assert np.abs(table[:, 2 + 2 * force] - B[:, force, motion]).max() < 1e-5 * scale_b


def test_excitation_phase_follows_the_project_convention(database):
    X = database.excitation[:, 0, :]
    C33 = database.hydrostatic_stiffness[2, 2]
    assert C33 == pytest.approx(RHO * G * 132.5878, rel=2e-3)        # waterplane of Hydrostatics.dat
    # long waves: heave force -> C33 a, in phase with the elevation at the origin
    assert abs(X[0, 2]) == pytest.approx(C33, rel=0.02)
    assert np.degrees(np.angle(X[0, 2])) == pytest.approx(0.0, abs=0.5)
    # surge: inertia force ~ d(u)/dt, u in phase with eta: with exp(-i w t) a lag of 90 deg
    # (WAMIT's exp(+i w t) would give +90 deg); pitch about z = -78 m follows surge
    long = database.omega < 0.36                                       # k r < 0.1
    assert np.degrees(np.angle(X[long, 0])) == pytest.approx(-90.0, abs=1.0)
    assert np.degrees(np.angle(X[long, 4])) == pytest.approx(-90.0, abs=2.5)


def test_fe_dat_gives_the_same_excitation(case, database, tmp_path):
    copy = tmp_path / "case"
    shutil.copytree(case, copy)
    (copy / "results" / "ExcitationForce.tec").unlink()
    with pytest.warns(UserWarning, match="Nemoh.cal asks"):
        from_fe = read_nemoh(copy)
    assert from_fe.metadata["excitation_file"].endswith("Fe.dat")
    X, Y = database.excitation, from_fe.excitation
    assert np.abs(X - Y).max() < 2e-4 * np.abs(X).max()


def test_difference_qtf(case):
    qtf = read_nemoh_qtf(case)
    assert qtf.kind == DIFFERENCE
    assert qtf.omega == pytest.approx(np.linspace(0.25, 1.5, 26))
    assert qtf.available.all() and qtf.reference_points.tolist() == [[0.0, 0.0, -78.0]]
    raw = np.loadtxt(case / "results" / "QTF" / "OUT_QTFM_N_0.dat", skiprows=1)
    assert np.all(raw[:, 0] >= raw[:, 1])                                  # lower triangle only
    row = raw[(np.isclose(raw[:, 0], 0.6)) & (np.isclose(raw[:, 1], 0.45)) & (raw[:, 4] == 5)][0]
    value = (row[7] + 1j * row[8]) * RHO * G                               # no conjugation
    assert qtf.values[7, 4, 0, 0, 4] == pytest.approx(value)
    assert qtf.values[4, 7, 0, 0, 4] == pytest.approx(np.conj(value))
    drift = qtf.mean_drift().unidirectional()[:, 0, 0]
    # waves travelling to +x push the spar to +x (below the band where this mesh's drift
    # turns negative, 0.75-0.95 rad/s, and jumps at 1.0-1.05 rad/s: see the report)
    low = qtf.omega <= 0.7
    assert np.all(drift[low] > 0)
    assert drift[low] == pytest.approx(raw[(raw[:, 0] == raw[:, 1]) & (raw[:, 4] == 1)][:, 7][low] * RHO * G)


def test_sum_qtf(case):
    qtf = read_nemoh_qtf(case / "results" / "QTF" / "OUT_QTFP_N_0.dat")
    assert qtf.kind == SUM
    assert np.array_equal(qtf.values, np.transpose(qtf.values, (1, 0, 3, 2, 4)))
    with pytest.raises(HydroDataError, match=r"OUT_QTFP_N_0\.dat does not cover omega = \(1\.6, 0\.3\)"):
        qtf.interpolate(1.6, 0.3, 0.0, 0.0)


def test_missing_qtf_is_reported(tmp_path, case):
    copy = tmp_path / "case"
    (copy / "results").mkdir(parents=True)
    shutil.copy(case / "Nemoh.cal", copy / "Nemoh.cal")
    with pytest.raises(HydroDataError, match=r"no sum-frequency QTF .*OUT_QTFP_N"):
        read_nemoh_qtf(copy, SUM)
