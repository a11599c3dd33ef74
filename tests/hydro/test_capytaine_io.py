"""Tests of the Capytaine reader and of Flotilla's netCDF writer (round trip).

The datasets are computed here with capytaine on very coarse meshes (a fraction of a second).
"""

from __future__ import annotations

import numpy as np
import pytest

from support.paths import optional_module
import xarray as xr

cpt = optional_module("capytaine")

from flotilla import __version__  # noqa: E402
from flotilla.errors import HydroDataError  # noqa: E402
from flotilla.hydro import HydroDatabase, load_database, read_capytaine, write_database  # noqa: E402
from flotilla.hydro.hydrostatics import gravity_stiffness  # noqa: E402

RHO = 1025.0
G = 9.81
BOX = dict(L=4.0, B=2.0, T=1.5)
ROTATION_CENTER = np.array([0.1, 0.0, -0.3])
CENTER_OF_MASS = np.array([0.05, 0.0, -0.2])
MASS = 3000.0


def _box_body(center_of_mass=CENTER_OF_MASS, mass=MASS):
    mesh = cpt.mesh_parallelepiped(size=(BOX["L"], BOX["B"], 2.0), center=(0, 0, 1.0 - BOX["T"]),
                                   resolution=(4, 2, 2))
    return cpt.FloatingBody(mesh=mesh, dofs=cpt.rigid_body_dofs(rotation_center=ROTATION_CENTER),
                            center_of_mass=center_of_mass, mass=mass, name="box")


@pytest.fixture(scope="module")
def single_ds() -> xr.Dataset:
    cpt.set_logging(level="ERROR")
    body = _box_body()
    test_matrix = xr.Dataset(coords={
        "omega": [0.0, 0.8, 1.5, np.inf], "wave_direction": [np.pi / 2, 0.0],
        "radiating_dof": list(body.dofs), "water_depth": [np.inf], "rho": [RHO]})
    return cpt.BEMSolver().fill_dataset(test_matrix, body)


@pytest.fixture(scope="module")
def single_nc(single_ds, tmp_path_factory):
    path = tmp_path_factory.mktemp("capy") / "single.nc"
    cpt.export_dataset(str(path), single_ds, format="netcdf")
    return path


@pytest.fixture(scope="module")
def multi_ds() -> xr.Dataset:
    cpt.set_logging(level="ERROR")
    rigid = cpt.rigid_body_dofs(rotation_center=(3.0, 1.0, -0.1))
    shuffled = {k: rigid[k] for k in ("Heave", "Yaw", "Surge", "Pitch", "Sway", "Roll")}
    spar = cpt.FloatingBody(
        mesh=cpt.mesh_vertical_cylinder(length=3.0, radius=1.0, center=(3, 1, -1.0), resolution=(1, 6, 3)),
        dofs=shuffled, center_of_mass=(3, 1, -1.2), mass=5000.0, name="spar")
    barge = cpt.FloatingBody(
        mesh=cpt.mesh_parallelepiped(size=(2.0, 2.0, 2.0), center=(-3, 0, -0.5), resolution=(2, 2, 2)),
        dofs=cpt.rigid_body_dofs(rotation_center=(-3, 0, -0.2)), center_of_mass=(-3, 0, -0.2),
        name="barge")
    system = cpt.Multibody([spar, barge])
    test_matrix = xr.Dataset(coords={"period": [2.0, 4.0, 8.0], "wave_direction": [0.0],
                                     "radiating_dof": list(system.dofs), "water_depth": [30.0]})
    return cpt.BEMSolver().fill_dataset(test_matrix, system)


# ---------------------------------------------------------------------------------------------
# Single body
# ---------------------------------------------------------------------------------------------

def test_single_body_values(single_ds):
    db = read_capytaine(single_ds)
    assert db.body_names == ("box",)
    np.testing.assert_allclose(db.omega, [0.8, 1.5])
    np.testing.assert_allclose(db.directions, [0.0, np.pi / 2])
    assert db.water_density == RHO and db.gravity == G and np.isinf(db.water_depth)
    np.testing.assert_allclose(db.reference_points, [ROTATION_CENTER])
    dofs = ["Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw"]
    for k, w in enumerate(db.omega):
        A = single_ds.added_mass.sel(omega=w, influenced_dof=dofs, radiating_dof=dofs).values
        B = single_ds.radiation_damping.sel(omega=w, influenced_dof=dofs, radiating_dof=dofs).values
        np.testing.assert_array_equal(db.added_mass[k], A)
        np.testing.assert_array_equal(db.radiation_damping[k], B)
        for d, beta in enumerate(db.directions):
            sel = dict(omega=w, wave_direction=beta, influenced_dof=dofs)
            total = (single_ds.Froude_Krylov_force.sel(sel) + single_ds.diffraction_force.sel(sel)).values
            np.testing.assert_allclose(db.excitation[k, d], total, rtol=1e-12)   # no conjugation
    dof = dict(influenced_dof=dofs, radiating_dof=dofs)
    np.testing.assert_array_equal(db.added_mass_zero, single_ds.added_mass.sel(omega=0.0, **dof).values)
    np.testing.assert_array_equal(db.added_mass_infinite,
                                  single_ds.added_mass.sel(omega=np.inf, **dof).values)
    V = BOX["L"] * BOX["B"] * BOX["T"]
    np.testing.assert_allclose(db.displaced_volume, [V], rtol=1e-9)
    np.testing.assert_allclose(db.center_of_buoyancy, [[0, 0, -BOX["T"] / 2]], atol=1e-9)


def test_netcdf_equals_memory(single_ds, single_nc):
    a, b = read_capytaine(single_ds), read_capytaine(single_nc)
    for name in ("omega", "directions", "added_mass", "radiation_damping", "excitation",
                 "added_mass_zero", "added_mass_infinite", "hydrostatic_stiffness",
                 "reference_points", "displaced_volume", "center_of_buoyancy"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert str(single_nc) in b.source and b.metadata["capytaine_version"] == cpt.__version__


def test_excitation_from_components_and_complex_dimension(single_ds):
    from capytaine.io.xarray import separate_complex_values

    reference = read_capytaine(single_ds)
    split = separate_complex_values(single_ds.drop_vars("excitation_force"))
    assert "complex" in split.dims
    db = read_capytaine(split)
    np.testing.assert_allclose(db.excitation, reference.excitation, rtol=1e-12)


def test_hydrostatics_pressure_only(single_ds):
    """Capytaine includes -m g zg etc.; the reader removes it (pressure part only)."""
    db = read_capytaine(single_ds)
    C = db.hydrostatic_stiffness
    capy = single_ds.hydrostatic_stiffness.values
    np.testing.assert_allclose(capy - C, gravity_stiffness(MASS, CENTER_OF_MASS, ROTATION_CENTER, G),
                               atol=1e-9)
    # Independent: capytaine's own stiffness with the centre of mass at the rotation centre
    # (where the gravity term vanishes) is the pressure part.
    pressure = _box_body(center_of_mass=ROTATION_CENTER).compute_hydrostatic_stiffness(rho=RHO, g=G)
    np.testing.assert_allclose(C, pressure.values, rtol=1e-10, atol=1e-8)
    # and the analytic terms that do not depend on the mesh resolution
    V = BOX["L"] * BOX["B"] * BOX["T"]
    rg = RHO * G
    assert C[2, 2] == pytest.approx(rg * BOX["L"] * BOX["B"])
    assert C[3, 5] == pytest.approx(-rg * V * (0.0 - ROTATION_CENTER[0]))
    assert C[2, 4] == pytest.approx(-rg * BOX["L"] * BOX["B"] * (0.0 - ROTATION_CENTER[0]))
    assert db.metadata["hydrostatic_gravity_removed"] is True


def test_hydrostatics_gravity_flag(single_ds):
    db = read_capytaine(single_ds, hydrostatics_include_gravity=False)
    np.testing.assert_array_equal(db.hydrostatic_stiffness, single_ds.hydrostatic_stiffness.values)


def test_missing_rotation_center_warns(single_ds):
    ds = single_ds.drop_vars("rotation_center")
    with pytest.warns(UserWarning, match="rotation_center"):
        db = read_capytaine(ds)
    np.testing.assert_array_equal(db.reference_points, np.zeros((1, 3)))


# ---------------------------------------------------------------------------------------------
# Multibody
# ---------------------------------------------------------------------------------------------

def test_multibody_order_and_dofs(multi_ds):
    db = read_capytaine(multi_ds)
    assert db.body_names == ("spar", "barge")
    periods = np.array([8.0, 4.0, 2.0])
    np.testing.assert_allclose(db.omega, 2 * np.pi / periods)
    assert db.water_depth == 30.0 and db.water_density == 1000.0
    np.testing.assert_allclose(db.reference_points, [[3, 1, -0.1], [-3, 0, -0.2]])
    names = [f"{b}__{d}" for b in db.body_names for d in ("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")]
    for k, T in enumerate(periods):
        A = multi_ds.added_mass.sel(period=T, influenced_dof=names, radiating_dof=names).values
        np.testing.assert_array_equal(db.added_mass[k], A)
        X = multi_ds.excitation_force.sel(period=T, influenced_dof=names).values
        np.testing.assert_array_equal(db.excitation[k], X)
    # spar heave-pitch coupling lands at (2, 4) although capytaine listed Heave first, Pitch 4th
    assert db.added_mass[0, 2, 2] == multi_ds.added_mass.sel(
        period=8.0, influenced_dof="spar__Heave", radiating_dof="spar__Heave").item()
    disp = multi_ds.disp_mass.sel(body=["spar", "barge"]).values / 1000.0
    np.testing.assert_allclose(db.displaced_volume, disp)
    # gravity removed per body with its own mass and centre of mass
    capy = multi_ds.hydrostatic_stiffness.sel(influenced_dof=names, radiating_dof=names).values
    term = np.zeros((12, 12))
    term[:6, :6] = gravity_stiffness(5000.0, (3, 1, -1.2), (3, 1, -0.1), G)
    term[6:, 6:] = gravity_stiffness(1000.0 * disp[1], (-3, 0, -0.2), (-3, 0, -0.2), G)
    np.testing.assert_allclose(capy - db.hydrostatic_stiffness, term, atol=1e-9)


def test_non_rigid_dof_rejected(single_ds):
    names = [n if n != "Roll" else "Bulge" for n in single_ds.influenced_dof.values.astype(str)]
    ds = single_ds.assign_coords(influenced_dof=names, radiating_dof=names)
    with pytest.raises(HydroDataError, match="Bulge"):
        read_capytaine(ds)


def test_missing_dofs_filled_with_zeros(single_ds):
    keep = ["Surge", "Heave", "Pitch"]
    ds = single_ds.sel(influenced_dof=keep, radiating_dof=keep)
    with pytest.warns(UserWarning, match="absent"):
        db = read_capytaine(ds)
    assert np.all(db.added_mass[:, 1, :] == 0) and np.all(db.added_mass[:, :, 5] == 0)
    assert db.added_mass[0, 4, 2] == ds.added_mass.sel(omega=0.8, influenced_dof="Pitch",
                                                       radiating_dof="Heave").item()
    assert db.metadata["absent_dofs"] == {"box": ["sway", "roll", "yaw"]}


# ---------------------------------------------------------------------------------------------
# Errors
# ---------------------------------------------------------------------------------------------

def test_missing_file(tmp_path):
    path = tmp_path / "absent.nc"
    with pytest.raises(HydroDataError, match="absent.nc.*does not exist"):
        read_capytaine(path)


def test_not_a_netcdf(tmp_path):
    path = tmp_path / "text.nc"
    path.write_text("this is not a netCDF file\n")
    with pytest.raises(HydroDataError, match="text.nc.*not a readable netCDF"):
        read_capytaine(path)


def test_missing_variables(single_ds, tmp_path):
    ds = single_ds.drop_vars(["added_mass"])
    with pytest.raises(HydroDataError, match="added_mass"):
        read_capytaine(ds)
    ds = single_ds.drop_vars(["excitation_force", "diffraction_force"])
    path = tmp_path / "no_diffraction.nc"
    cpt.export_dataset(str(path), ds, format="netcdf")
    with pytest.raises(HydroDataError, match="no_diffraction.nc.*excitation_force"):
        read_capytaine(path)


def test_several_rho_rejected(single_ds):
    ds = xr.concat([single_ds, single_ds.assign_coords(rho=1000.0)], dim="rho")
    with pytest.raises(HydroDataError, match="rho"):
        read_capytaine(ds)


# ---------------------------------------------------------------------------------------------
# Writer and round trip
# ---------------------------------------------------------------------------------------------

FIELDS = ("omega", "directions", "added_mass", "radiation_damping", "excitation", "reference_points",
          "added_mass_infinite", "added_mass_zero", "hydrostatic_stiffness", "displaced_volume",
          "center_of_buoyancy")


def _assert_same(a: HydroDatabase, b: HydroDatabase):
    assert a.body_names == b.body_names
    for name in FIELDS:
        x, y = getattr(a, name), getattr(b, name)
        if x is None:
            assert y is None, name
        else:
            np.testing.assert_array_equal(x, y, err_msg=name)
    assert (a.water_density, a.gravity, a.water_depth) == (b.water_density, b.gravity, b.water_depth)
    assert a.source == b.source
    assert a.metadata == b.metadata


@pytest.mark.parametrize("which", ["single", "multi"])
def test_round_trip(which, single_ds, multi_ds, tmp_path):
    db = read_capytaine(single_ds if which == "single" else multi_ds)
    path = tmp_path / "db.nc"
    write_database(db, path)
    assert path.stat().st_mode & 0o777 == 0o644
    back = read_capytaine(path)
    _assert_same(db, back)
    # writing again over the same file works, and leaves no temporary file behind
    write_database(back, path)
    assert [p.name for p in tmp_path.iterdir()] == ["db.nc"]
    _assert_same(db, load_database(path))


def test_round_trip_synthetic_without_optional_fields(tmp_path):
    rng = np.random.default_rng(1)
    n, nw, nd = 12, 3, 2
    db = HydroDatabase(
        body_names=("1", "hull_2"), omega=np.array([0.3, 0.7, 1.1]), directions=np.array([-np.pi, 0.5]),
        added_mass=rng.normal(size=(nw, n, n)), radiation_damping=rng.normal(size=(nw, n, n)),
        excitation=rng.normal(size=(nw, nd, n)) + 1j * rng.normal(size=(nw, nd, n)),
        reference_points=rng.normal(size=(2, 3)), water_density=1025.0, gravity=9.80665,
        water_depth=np.inf, source="synthetic", metadata={"note": "x", "values": [1, 2]})
    write_database(db, tmp_path / "s.nc")
    _assert_same(db, read_capytaine(tmp_path / "s.nc"))


def test_written_file_attributes(single_ds, tmp_path):
    db = read_capytaine(single_ds)
    path = write_database(db, tmp_path / "attrs.nc")
    with xr.open_dataset(path) as ds:
        for name in list(ds.data_vars) + list(ds.coords):
            assert "units" in ds[name].attrs and "long_name" in ds[name].attrs, name
        assert ds.attrs["flotilla_version"] == __version__
        assert ds.attrs["source"] == db.source
        assert "complex" in ds.dims and list(ds["complex"].values) == ["re", "im"]
        assert ds["hydrostatic_stiffness"].attrs["flotilla_content"] == "pressure only"
        # capytaine-compatible names
        for name in ("added_mass", "radiation_damping", "excitation_force", "rotation_center"):
            assert name in ds.variables


def test_write_to_missing_directory(single_ds, tmp_path):
    db = read_capytaine(single_ds)
    with pytest.raises(HydroDataError, match="does not exist"):
        write_database(db, tmp_path / "nope" / "db.nc")


def test_load_database_dispatch(single_ds, single_nc, tmp_path):
    np.testing.assert_array_equal(load_database(single_ds).added_mass,
                                  read_capytaine(single_nc).added_mass)
    np.testing.assert_array_equal(load_database(single_nc).added_mass,
                                  read_capytaine(single_nc).added_mass)
    with pytest.raises(HydroDataError, match="not found"):
        load_database(tmp_path / "nothing_here")


def test_volume_and_buoyancy_from_attributes(single_ds):
    ds = single_ds.drop_vars(["disp_mass", "center_of_buoyancy"])
    ds.attrs.update(displaced_volume=11.5, center_of_buoyancy=[0.0, 0.1, -0.7])
    db = read_capytaine(ds)
    np.testing.assert_allclose(db.displaced_volume, [11.5])
    np.testing.assert_allclose(db.center_of_buoyancy, [[0.0, 0.1, -0.7]])
