"""Tests of the WAMIT reader on the real RM3 and IEA-15 semi data, and on small synthetic files.

The ``.out`` tables are parsed here independently of ``flotilla.hydro.wamit`` so that the
values read from ``.1``/``.3``/``.hst`` are checked against what WAMIT printed.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from flotilla.errors import HydroDataError
from flotilla.hydro import HydroDatabase, load_database, read_wamit

from support.paths import find_shared, needs

RM3 = find_shared("wamit-rm3", "rm3")
IEA = find_shared("wamit-iea15-semi", "IEA-15-240-RWT-UMaineSemi")
RHO, G = 1025.0, 9.81

needs_rm3 = needs(RM3, ".out", "RM3 data")
needs_iea = needs(IEA, ".1", "IEA data")


# ---------------------------------------------------------------------------------------------
# Independent parsing of the .out file
# ---------------------------------------------------------------------------------------------

def _out_blocks(path: Path) -> dict:
    """{period label: text of the block} for the FORCE output blocks of a .out file."""
    text = path.read_text()
    force = text[text.index("Output from  WAMIT"):]
    blocks = {}
    for part in force.split("*" * 72)[1:]:
        header = part.strip().splitlines()[0]
        if "Wave period = infinite" in header:
            blocks["inf"] = part
        elif "Wave period = zero" in header:
            blocks["zero"] = part
        elif m := re.search(r"Wave period \(sec\) =\s*(\S+)", header):
            blocks[float(m.group(1))] = part
    return blocks


def _out_added_mass(block: str, n: int) -> tuple[np.ndarray, np.ndarray | None]:
    A, B = np.zeros((n, n)), np.zeros((n, n))
    start = block.index("ADDED-MASS")
    end = block.index("DIFFRACTION") if "DIFFRACTION" in block else len(block)
    has_b = False
    for line in block[start:end].splitlines():
        tokens = line.split()
        if len(tokens) in (3, 4) and tokens[0].isdigit() and tokens[1].isdigit():
            i, j = int(tokens[0]) - 1, int(tokens[1]) - 1
            A[i, j] = float(tokens[2])
            if len(tokens) == 4:
                B[i, j] = float(tokens[3])
                has_b = True
    return A, (B if has_b else None)


def _out_excitation(block: str) -> dict[int, tuple[float, float]]:
    """{mode (0-based): (Mod, Pha[deg])} of the diffraction exciting forces, first heading."""
    part = block[block.index("DIFFRACTION EXCITING FORCES"):]
    out = {}
    for line in part.splitlines():
        tokens = line.split()
        if len(tokens) == 3 and tokens[0].isdigit():
            out[int(tokens[0]) - 1] = (float(tokens[1]), float(tokens[2]))
    return out


def _out_restoring(path: Path) -> list[dict[tuple[int, int], float]]:
    """Per body {(i, j) 0-based: nondimensional C} from 'Hydrostatic and gravitational restoring'."""
    text = path.read_text()
    bodies = []
    for m in re.finditer(r"C\(3,3\),C\(3,4\),C\(3,5\):\s*(\S+)\s+(\S+)\s+(\S+)\s*\n"
                         r"\s*C\(4,4\),C\(4,5\),C\(4,6\):\s*(\S+)\s+(\S+)\s+(\S+)\s*\n"
                         r"\s*C\(5,5\),C\(5,6\):\s*(\S+)\s+(\S+)", text):
        v = [float(x) for x in m.groups()]
        bodies.append({(2, 2): v[0], (2, 3): v[1], (2, 4): v[2], (3, 3): v[3], (3, 4): v[4],
                       (3, 5): v[5], (4, 4): v[6], (4, 5): v[7]})
    return bodies


def _k_exponent(n: int) -> np.ndarray:
    rot = (np.arange(n) % 6 >= 3).astype(int)
    return 3 + rot[:, None] + rot[None, :]


# ---------------------------------------------------------------------------------------------
# RM3 (two bodies, with .out)
# ---------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def rm3() -> HydroDatabase:
    return read_wamit(RM3)


@pytest.fixture(scope="module")
def rm3_blocks() -> dict:
    return _out_blocks(Path(str(RM3) + ".out"))


@needs_rm3
def test_rm3_shapes_and_constants(rm3):
    assert rm3.body_names == ("1", "2")
    assert rm3.added_mass.shape == (260, 12, 12)
    assert rm3.radiation_damping.shape == (260, 12, 12)
    assert rm3.excitation.shape == (260, 1, 12)
    assert rm3.excitation.dtype == complex
    assert np.all(np.diff(rm3.omega) > 0)
    assert rm3.omega[0] == pytest.approx(2 * np.pi / 314.1593, rel=1e-6)
    assert rm3.omega[-1] == pytest.approx(2 * np.pi / 1.208306, rel=1e-6)
    np.testing.assert_allclose(rm3.directions, [0.0])
    assert rm3.gravity == 9.81 and rm3.water_density == RHO and np.isinf(rm3.water_depth)
    np.testing.assert_allclose(rm3.reference_points, [[0, 0, -0.72], [0, 0, -21.29]])
    np.testing.assert_allclose(rm3.displaced_volume, [725.833, 886.688], rtol=2e-6)
    # centre of buoyancy: body coordinates in the .out, global in the database
    np.testing.assert_allclose(rm3.center_of_buoyancy,
                               [[0, 3e-6, -0.72 - 0.572734], [0, -2e-6, -21.29 + 5.686012]], atol=1e-6)
    assert rm3.added_mass_infinite.shape == (12, 12)
    assert rm3.added_mass_zero.shape == (12, 12)
    assert "WAMIT 7.2" in rm3.source


@needs_rm3
def test_rm3_added_mass_and_damping_match_out(rm3, rm3_blocks):
    n = 12
    scale = RHO * 1.0 ** _k_exponent(n)
    for period in (314.1593, 8.055368, 1.208306):
        block = next(v for k, v in rm3_blocks.items()
                     if isinstance(k, float) and abs(k - period) < 1e-5 * period)
        A_out, B_out = _out_added_mass(block, n)
        k = int(np.argmin(np.abs(2 * np.pi / rm3.omega - period)))
        w = rm3.omega[k]
        np.testing.assert_allclose(rm3.added_mass[k] / scale, A_out, rtol=1e-5, atol=1e-12)
        np.testing.assert_allclose(rm3.radiation_damping[k] / (scale * w), B_out, rtol=1e-5,
                                   atol=1e-12)
    A_zero, _ = _out_added_mass(rm3_blocks["inf"], n)     # infinite period = zero frequency
    A_inf, _ = _out_added_mass(rm3_blocks["zero"], n)     # zero period = infinite frequency
    np.testing.assert_allclose(rm3.added_mass_zero / scale, A_zero, rtol=1e-5, atol=1e-12)
    np.testing.assert_allclose(rm3.added_mass_infinite / scale, A_inf, rtol=1e-5, atol=1e-12)
    # the zero-frequency limit continues the longest period; the infinite one the shortest
    assert rm3.added_mass_zero[2, 2] == pytest.approx(rm3.added_mass[0, 2, 2], rel=5e-3)
    assert rm3.added_mass_infinite[2, 2] != pytest.approx(rm3.added_mass_zero[2, 2], rel=0.1)


@needs_rm3
def test_rm3_heave_added_mass_magnitude(rm3):
    """Float heave added mass at low frequency: same order as its displaced mass."""
    mass = RHO * rm3.displaced_volume[0]
    ratio = rm3.added_mass[0, 2, 2] / mass
    assert 0.5 < ratio < 5.0
    # damping positive on the diagonal (energy radiated), zero-frequency damping limit -> 0.
    # (WAMIT's own values, also in the .out, turn slightly negative at high frequency: about
    # -0.3 % of the peak for heave above 5.1 rad/s, -0.2 % for spar surge above 4 rad/s.)
    resolved = rm3.omega < 5.0
    diagonal = np.diagonal(rm3.radiation_damping, axis1=1, axis2=2)[resolved]
    for k in (0, 2, 8):
        assert diagonal[:, k].min() > -1e-6 * diagonal[:, k].max()
    assert rm3.radiation_damping[0, 2, 2] < 1e-3 * rm3.radiation_damping[:, 2, 2].max()


@needs_rm3
def test_rm3_excitation_conjugated_against_out(rm3, rm3_blocks):
    """Flotilla's exp(-i w t) phase is minus WAMIT's printed Pha; moduli agree after scaling."""
    rot = (np.arange(12) % 6 >= 3).astype(int)
    scale = RHO * G * 1.0 ** (2 + rot)
    checked = 0
    for period in (314.1593, 8.055368, 3.141593, 1.208306):
        block = next(v for k, v in rm3_blocks.items()
                     if isinstance(k, float) and abs(k - period) < 1e-5 * period)
        table = _out_excitation(block)
        k = int(np.argmin(np.abs(2 * np.pi / rm3.omega - period)))
        X = rm3.excitation[k, 0] / scale
        big = max(mod for mod, _ in table.values())
        for mode, (mod, pha) in table.items():
            assert abs(X[mode]) == pytest.approx(mod, rel=1e-5, abs=1e-12)
            if mod > 1e-3 * big:
                # the .out prints Pha rounded to whole degrees
                error = np.angle(X[mode] * np.exp(1j * np.deg2rad(pha)), deg=True)
                assert abs(error) < 0.51, (period, mode, pha, np.angle(X[mode], deg=True))
                checked += 1
    assert checked > 20


@needs_rm3
def test_rm3_long_wave_physics(rm3):
    """Long waves: heave force -> C33 in phase with the elevation; surge force lags by 90 deg.

    With eta = Re(a exp(-i w t)) at the origin and waves travelling to +x, the fluid
    acceleration there is -i w^2 a exp(-i w t): a surge force (inertia) has phase -90 deg.
    """
    X = rm3.excitation[0, 0]
    C = rm3.hydrostatic_stiffness
    assert abs(X[2]) == pytest.approx(C[2, 2], rel=2e-3)
    assert abs(np.angle(X[2], deg=True)) < 0.1
    assert np.angle(X[0], deg=True) == pytest.approx(-90.0, abs=0.5)
    assert np.angle(X[6], deg=True) == pytest.approx(-90.0, abs=1.0)   # spar surge


@needs_rm3
def test_rm3_hydrostatics_match_out_and_geometry(rm3):
    printed = _out_restoring(Path(str(RM3) + ".out"))
    assert len(printed) == 2
    C = rm3.hydrostatic_stiffness
    assert C.shape == (12, 12)
    rot = (np.arange(6) % 6 >= 3).astype(int)
    for b, table in enumerate(printed):
        block = C[6 * b:6 * b + 6, 6 * b:6 * b + 6]
        scale = RHO * G * 1.0 ** (2 + rot[:, None] + rot[None, :])
        nondim = block / scale
        for (i, j), value in table.items():
            # the gravity term removed is ~ 0 here (Zg = 0 in body axes, Yg ~ 3e-6 m)
            assert nondim[i, j] == pytest.approx(value, rel=2e-4, abs=1e-2)
    assert np.all(C[0:6, 6:12] == 0) and np.all(C[6:12, 0:6] == 0)
    # waterplanes: float = annulus R 10 m / 3 m, spar = disk R 3 m (polygonal meshes)
    assert C[2, 2] / (RHO * G) == pytest.approx(np.pi * (10 ** 2 - 3 ** 2), rel=5e-3)
    assert C[8, 8] / (RHO * G) == pytest.approx(np.pi * 3 ** 2, rel=5e-3)
    # pressure-only C44 about the body origin P: rho g (Ixx + V (zb - zp)); zb global from .out
    for b, ixx in ((0, np.pi / 4 * (10 ** 4 - 3 ** 4)), (1, np.pi / 4 * 3 ** 4)):
        V = rm3.displaced_volume[b]
        zb, zp = rm3.center_of_buoyancy[b, 2], rm3.reference_points[b, 2]
        implied_ixx = C[6 * b + 3, 6 * b + 3] / (RHO * G) - V * (zb - zp)
        assert implied_ixx == pytest.approx(ixx, rel=0.03)


@needs_rm3
def test_rm3_select_body(rm3):
    spar = read_wamit(RM3, body_indices=[1])
    assert spar.body_names == ("2",)
    np.testing.assert_allclose(spar.reference_points, [[0, 0, -21.29]])
    np.testing.assert_array_equal(spar.added_mass, rm3.added_mass[:, 6:12, 6:12])
    np.testing.assert_array_equal(spar.excitation, rm3.excitation[..., 6:12])
    np.testing.assert_array_equal(spar.hydrostatic_stiffness, rm3.hydrostatic_stiffness[6:12, 6:12])
    assert spar.displaced_volume.shape == (1,)
    with pytest.raises(HydroDataError, match="body_indices"):
        read_wamit(RM3, body_indices=[2])


@needs_rm3
def test_load_database_dispatches_wamit(rm3):
    for source in (RM3, str(RM3) + ".out", Path(str(RM3) + ".1")):
        db = load_database(source)
        np.testing.assert_array_equal(db.added_mass, rm3.added_mass)


@needs_rm3
def test_phibody_rejected(tmp_path):
    prefix = tmp_path / "rm3"
    for suffix in (".1", ".3", ".hst"):
        (tmp_path / f"rm3{suffix}").symlink_to(Path(str(RM3) + suffix))
    text = Path(str(RM3) + ".out").read_text()
    text = text.replace("ZBODY =  -21.2900 PHIBODY =   0.0", "ZBODY =  -21.2900 PHIBODY =  30.0")
    (tmp_path / "rm3.out").write_text(text)
    with pytest.raises(HydroDataError, match="PHIBODY"):
        read_wamit(prefix)


# ---------------------------------------------------------------------------------------------
# IEA-15 UMaine semi (one body, no .out)
# ---------------------------------------------------------------------------------------------

@needs_iea
def test_iea_semi():
    with pytest.warns(UserWarning, match="no IEA-15-240-RWT-UMaineSemi.out"):
        db = read_wamit(IEA, displaced_volume=20206.35, water_depth=200.0)
    assert db.body_names == ("1",)
    assert db.added_mass.shape == (100, 6, 6)
    np.testing.assert_allclose(np.rad2deg(db.directions), np.arange(-180, 181, 10))
    assert db.excitation.shape == (100, 37, 6)
    assert db.water_depth == 200.0
    assert db.added_mass_infinite is not None and db.added_mass_zero is not None
    assert db.added_mass_infinite[2, 2] > 0
    np.testing.assert_allclose(db.reference_points, [[0, 0, 0]])
    np.testing.assert_allclose(db.displaced_volume, [20206.35])
    assert db.center_of_buoyancy is None
    C = db.hydrostatic_stiffness
    # waterplane: three 12.5 m columns and a 10 m central column
    area = 3 * np.pi * 6.25 ** 2 + np.pi * 5.0 ** 2
    assert C[2, 2] / (RHO * G) == pytest.approx(area, rel=0.02)
    # plausibility of volume vs waterplane: heave natural period of a semi ~ 20 s
    mass = RHO * db.displaced_volume[0]
    k = int(np.argmin(np.abs(db.omega - 2 * np.pi / 20.0)))
    period = 2 * np.pi * np.sqrt((mass + db.added_mass[k, 2, 2]) / C[2, 2])
    assert 17.0 < period < 24.0
    # the .1 lists only nonzero entries: omitted ones are zero
    assert db.added_mass[5, 0, 1] == 0.0 and db.added_mass_zero[0, 1] == 0.0
    # symmetric added mass where WAMIT lists both (1,5) and (5,1)
    # both (1,5) and (5,1) are listed; the low-order panel method is symmetric to a few %
    np.testing.assert_allclose(db.added_mass[:, 0, 4], db.added_mass[:, 4, 0], rtol=0.05)


@needs_iea
def test_iea_defaults_warn_about_depth():
    with pytest.warns(UserWarning) as record:
        db = read_wamit(IEA)
    messages = [str(w.message) for w in record]
    assert any("water depth unknown" in m for m in messages)
    assert any("centre of gravity at the body origin" in m for m in messages)
    assert np.isinf(db.water_depth) and db.displaced_volume is None


# ---------------------------------------------------------------------------------------------
# Synthetic files: scaling exponents with ULEN != 1, conjugation, gravity term, errors
# ---------------------------------------------------------------------------------------------

OUT_TEMPLATE = """ WAMIT  Version 7.2(x64)
 Gravity:     {g:.5f}                Length scale:        {L:.5f}
 Water depth:        {depth}
 BODY PARAMETERS:

 Body number: N= 1       Total panels:  100    Waterline panels:  10

 XBODY =    1.0000 YBODY =    2.0000 ZBODY =   -3.0000 PHIBODY =   0.0
 Volumes (VOLX,VOLY,VOLZ):           10.000      10.000      10.000
 Center of Buoyancy (Xb,Yb,Zb):     0.100000     0.000000    -1.000000
 Hydrostatic and gravitational restoring coefficients:
 Center of Gravity  (Xg,Yg,Zg):     0.500000     0.000000     2.000000

 ------------------------------------------------------------------------
 Wave period (sec) =  4.000000E+00        Wavenumber (kL) =  1.0E-01
 Wave period (sec) =  2.000000E+00        Wavenumber (kL) =  1.0E-01
"""


def _write_synthetic(directory: Path, L: float = 2.0, with_out: bool = True) -> Path:
    prefix = directory / "syn"
    lines1 = [" WAMIT Numeric Output -- Filename  syn.1"]
    lines1 += [f" -1.000000E+00     1     1  1.000000E+00", f"  0.000000E+00     1     1  0.500000E+00"]
    for per in (2.0, 4.0):
        lines1.append(f"  {per:.6E}     1     1  2.000000E+00  3.000000E+00")
        lines1.append(f"  {per:.6E}     4     4  5.000000E+00  7.000000E+00")
        lines1.append(f"  {per:.6E}     1     5  1.100000E+00  1.300000E+00")
    (directory / "syn.1").write_text("\n".join(lines1) + "\n")
    lines3 = []
    for per in (4.0, 2.0):
        for beta in (90.0, 0.0):
            lines3.append(f"  {per:.6E}  {beta:.6E}     1  1.0  90.0  0.000000E+00  1.000000E+00")
            lines3.append(f"  {per:.6E}  {beta:.6E}     4  1.0  45.0  5.000000E-01  5.000000E-01")
    (directory / "syn.3").write_text("\n".join(lines3) + "\n")
    lines_h = [f"     {i}     {j}   {v:.6E}" for (i, j, v) in
               ((3, 3, 4.0), (3, 5, 0.5), (5, 3, 0.5), (4, 4, 30.0), (5, 5, 40.0), (4, 6, -1.0),
                (5, 6, 0.2))]
    (directory / "syn.hst").write_text("\n".join(lines_h) + "\n")
    if with_out:
        (directory / "syn.out").write_text(OUT_TEMPLATE.format(g=9.80665, L=L, depth="50.000"))
    return prefix


def test_synthetic_scaling_conjugation_and_gravity(tmp_path):
    L, g, rho = 2.0, 9.80665, 1000.0
    db = read_wamit(_write_synthetic(tmp_path, L), water_density=rho)
    assert db.gravity == g and db.water_depth == 50.0
    np.testing.assert_allclose(db.omega, [2 * np.pi / 4.0, 2 * np.pi / 2.0])
    np.testing.assert_allclose(db.directions, [0.0, np.pi / 2])
    w = db.omega
    np.testing.assert_allclose(db.added_mass[:, 0, 0], 2.0 * rho * L ** 3)
    np.testing.assert_allclose(db.added_mass[:, 3, 3], 5.0 * rho * L ** 5)
    np.testing.assert_allclose(db.added_mass[:, 0, 4], 1.1 * rho * L ** 4)
    assert np.all(db.added_mass[:, 4, 0] == 0.0)                     # omitted entry
    np.testing.assert_allclose(db.radiation_damping[:, 0, 0], 3.0 * rho * L ** 3 * w)
    np.testing.assert_allclose(db.radiation_damping[:, 3, 3], 7.0 * rho * L ** 5 * w)
    np.testing.assert_allclose(db.radiation_damping[:, 0, 4], 1.3 * rho * L ** 4 * w)
    assert db.added_mass_zero[0, 0] == pytest.approx(1.0 * rho * L ** 3)
    assert db.added_mass_infinite[0, 0] == pytest.approx(0.5 * rho * L ** 3)
    # WAMIT 0 + 1i (exp(+i w t)) -> -1i in Flotilla; 0.5 + 0.5i -> 0.5 - 0.5i
    np.testing.assert_allclose(db.excitation[:, :, 0], -1j * rho * g * L ** 2)
    np.testing.assert_allclose(db.excitation[:, :, 3], (0.5 - 0.5j) * rho * g * L ** 3)
    assert np.all(db.excitation[:, :, 1] == 0)
    # reference point, volume, centre of buoyancy (global)
    np.testing.assert_allclose(db.reference_points, [[1.0, 2.0, -3.0]])
    np.testing.assert_allclose(db.displaced_volume, [10.0])
    np.testing.assert_allclose(db.center_of_buoyancy, [[1.1, 2.0, -4.0]])
    # hydrostatics: scaled, then the gravity term of m = rho V at G (0.5, 0, 2 in body axes) removed
    C = db.hydrostatic_stiffness
    rg, m = rho * g, rho * 10.0
    assert C[2, 2] == pytest.approx(4.0 * rg * L ** 2)
    assert C[2, 4] == pytest.approx(0.5 * rg * L ** 3) and C[4, 2] == pytest.approx(0.5 * rg * L ** 3)
    assert C[3, 3] == pytest.approx(30.0 * rg * L ** 4 + m * g * 2.0)
    assert C[4, 4] == pytest.approx(40.0 * rg * L ** 4 + m * g * 2.0)
    assert C[3, 5] == pytest.approx(-1.0 * rg * L ** 4 - m * g * 0.5)
    assert C[4, 5] == pytest.approx(0.2 * rg * L ** 4)


def test_synthetic_out_overrides_arguments(tmp_path):
    prefix = _write_synthetic(tmp_path, L=2.0)
    with pytest.warns(UserWarning, match="replaced by the .out value"):
        db = read_wamit(prefix, gravity=9.7, ulen=1.0, water_density=1000.0)
    assert db.gravity == 9.80665
    assert db.added_mass[0, 0, 0] == pytest.approx(2.0 * 1000.0 * 8.0)


def test_synthetic_without_out_uses_arguments(tmp_path):
    prefix = _write_synthetic(tmp_path, with_out=False)
    with pytest.warns(UserWarning):
        db = read_wamit(prefix, gravity=9.8, ulen=3.0, water_density=1000.0, water_depth=80.0,
                        displaced_volume=12.0)
    assert db.gravity == 9.8 and db.water_depth == 80.0
    assert db.added_mass[0, 0, 0] == pytest.approx(2.0 * 1000.0 * 27.0)
    assert db.hydrostatic_stiffness[3, 3] == pytest.approx(30.0 * 1000.0 * 9.8 * 81.0)  # no term
    np.testing.assert_allclose(db.displaced_volume, [12.0])


def test_missing_files_named(tmp_path):
    with pytest.raises(HydroDataError, match=str(tmp_path / "nothing.1")):
        read_wamit(tmp_path / "nothing")
    prefix = _write_synthetic(tmp_path)
    (tmp_path / "syn.3").unlink()
    with pytest.raises(HydroDataError, match=re.escape(str(tmp_path / "syn.3"))):
        read_wamit(prefix)


def test_mismatched_period_column_detected(tmp_path):
    prefix = _write_synthetic(tmp_path)
    text = (tmp_path / "syn.out").read_text().replace("4.000000E+00", "9.000000E+00")
    (tmp_path / "syn.out").write_text(text)
    with pytest.raises(HydroDataError, match="IPEROUT"):
        read_wamit(prefix)


def test_generalised_modes_rejected(tmp_path):
    prefix = _write_synthetic(tmp_path)
    with (tmp_path / "syn.1").open("a") as handle:
        handle.write("  2.000000E+00     7     7  1.000000E+00  1.000000E+00\n")
    with pytest.raises(HydroDataError, match="generalised modes"):
        read_wamit(prefix)


@needs_rm3
def test_copy_of_rm3_reads_the_same(tmp_path, rm3):
    """The reader does not depend on the header line of .1 (the IEA files have none)."""
    for suffix in (".3", ".hst", ".out"):
        shutil.copy(str(RM3) + suffix, tmp_path / f"rm3{suffix}")
    lines = Path(str(RM3) + ".1").read_text().splitlines()
    (tmp_path / "rm3.1").write_text("\n".join(lines[1:]) + "\n")
    db = read_wamit(tmp_path / "rm3")
    np.testing.assert_array_equal(db.added_mass, rm3.added_mass)
