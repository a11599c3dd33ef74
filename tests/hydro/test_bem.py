"""Tests of flotilla.hydro.bem and flotilla.hydro.geometry (Capytaine 3.0, coarse meshes)."""

from __future__ import annotations

import numpy as np
import pytest

from support.paths import optional_module

optional_module("capytaine")

from flotilla.errors import BEMError  # noqa: E402
from flotilla.hydro.bem import BodyGeometry, cache_key, compute_database  # noqa: E402
from flotilla.hydro.database import HydroDatabase  # noqa: E402
from flotilla.hydro.geometry import (box_meshes, build_body_meshes, lid_z,  # noqa: E402
                                     mesh_hydrostatics, pressure_stiffness)

RHO, G = 1025.0, 9.81


def box(name="box", length=10.0, beam=8.0, draft=3.0, center=(0.0, 0.0), zg=0.5, **kw):
    return BodyGeometry(name, "box", {"length": length, "beam": beam, "draft": draft},
                        center, (center[0], center[1], zg), **kw)


def run(bodies, omega=(0.8, 1.3), directions=(0.0,), depth=np.inf, panel=2.0, **kw):
    kw.setdefault("cache_dir", False)
    kw.setdefault("progress", False)
    return compute_database(bodies, np.asarray(omega), np.asarray(directions), depth, RHO, G,
                            panel_size=panel, **kw)


@pytest.fixture(scope="module")
def single_box_db():
    return run([box()], omega=(0.6, 1.0, 1.5), directions=np.deg2rad([0.0, 45.0]))


# --- hydrostatics -----------------------------------------------------------------------------

@pytest.mark.parametrize("symmetric", [False, True])
def test_box_hydrostatics(symmetric):
    L, B, T, zg = 45.0, 45.0, 8.96, 2.87
    hull, lid = box_meshes(L, B, T, (0.0, 0.0), panel_size=3.0, symmetric=symmetric)
    assert float(np.max(hull.vertices[:, 2])) <= 1e-12  # immersed part only
    hs = mesh_hydrostatics(hull, (0.0, 0.0, zg))
    V = L * B * T
    assert hs["volume"] == pytest.approx(V, rel=5e-3)
    np.testing.assert_allclose(hs["center_of_buoyancy"], [0.0, 0.0, -T / 2], atol=1e-9)
    C = pressure_stiffness(hs, RHO, G)
    assert C[2, 2] == pytest.approx(RHO * G * L * B, rel=5e-3)
    assert C[3, 3] == pytest.approx(RHO * G * (L * B ** 3 / 12 + V * (-T / 2 - zg)), rel=1e-2)
    assert C[4, 4] == pytest.approx(RHO * G * (B * L ** 3 / 12 + V * (-T / 2 - zg)), rel=1e-2)


def test_database_hydrostatics_off_centre(single_box_db):
    # off-centre box, reference point not above the centre of buoyancy
    L, B, T = 10.0, 8.0, 3.0
    b = BodyGeometry("b", "box", {"length": L, "beam": B, "draft": T}, (3.0, -2.0), (2.0, -1.5, 0.4))
    hull, _ = build_body_meshes(b, panel_size=2.0, lid=False)
    hs = mesh_hydrostatics(hull, b.rotation_center)
    C = pressure_stiffness(hs, RHO, G)
    V = L * B * T
    dx, dy = 3.0 - 2.0, -2.0 + 1.5
    assert C[2, 3] == pytest.approx(RHO * G * L * B * dy)
    assert C[2, 4] == pytest.approx(-RHO * G * L * B * dx)
    assert C[3, 5] == pytest.approx(-RHO * G * V * dx)
    assert C[4, 5] == pytest.approx(-RHO * G * V * dy)
    assert C[3, 3] == pytest.approx(RHO * G * (L * B ** 3 / 12 + L * B * dy ** 2 + V * (-1.5 - 0.4)))
    db = single_box_db
    K = db.hydrostatic_stiffness
    assert K[2, 2] == pytest.approx(RHO * G * L * B, rel=5e-3)
    assert db.displaced_volume[0] == pytest.approx(V, rel=5e-3)
    np.testing.assert_allclose(db.center_of_buoyancy[0], [0, 0, -T / 2], atol=1e-9)


def test_capytaine_stiffness_agrees_without_gravity_term():
    """Capytaine's matrix about G (gravity term zero there) agrees up to its quadrature error.

    Capytaine integrates (y - yc)^2 over the waterplane with one point per panel, which misses
    A h^2 / 12 for square panels of side h; everything else agrees to round-off.
    """
    import capytaine as cpt

    hull, _ = box_meshes(10.0, 8.0, 3.0, (0.0, 0.0), panel_size=1.0)
    rc = (0.0, 0.0, 0.5)
    body = cpt.FloatingBody(mesh=hull, dofs=cpt.rigid_body_dofs(rotation_center=rc),
                            center_of_mass=rc)
    theirs = body.compute_hydrostatic_stiffness(rho=RHO, g=G).values
    mine = pressure_stiffness(mesh_hydrostatics(hull, rc), RHO, G)
    quadrature_error = RHO * G * (10.0 * 8.0) * 1.0 ** 2 / 12
    for i in (3, 4):
        assert mine[i, i] - theirs[i, i] == pytest.approx(quadrature_error, rel=1e-6)
        theirs[i, i] = mine[i, i]
    np.testing.assert_allclose(theirs, mine, rtol=1e-9, atol=1e-9 * np.abs(mine).max())


@pytest.mark.parametrize("lift", [0.5, 0.0])
def test_mesh_file_kind(tmp_path, lift):
    """A mesh file (WAMIT .gdf) is placed at ``center`` and clipped at z = 0."""
    hull, top = box_meshes(6.0, 4.0, 3.0, (0.0, 0.0), panel_size=1.0)
    # a closed box lifted by 0.5 m: the file has panels above the waterline that must be
    # clipped away; not lifted: its deck lies at z = 0 and must be dropped
    closed = hull.join_meshes(top)
    verts = closed.vertices + np.array([0.0, 0.0, lift])
    faces = closed.faces
    lines = ["flotilla test", "1.0 9.81", "0 0", str(len(faces))]
    lines += [" ".join(f"{c:.6f}" for c in verts[i]) for f in faces for i in f]
    path = tmp_path / "hull.gdf"
    path.write_text("\n".join(lines) + "\n")
    body = BodyGeometry("m", "mesh", {"path": str(path), "scale": 2.0}, (10.0, 5.0), (10.0, 5.0, 0.0))
    mesh, lid = build_body_meshes(body, panel_size=1.0)
    assert float(mesh.vertices[:, 2].max()) <= 1e-9
    assert lid is not None and lid.nb_faces > 0
    assert np.allclose(lid.vertices[:, 2], lid_z(mesh, 1.0))
    hs = mesh_hydrostatics(mesh)
    # scaled box 12 x 8, bottom at 2 * (-3 + lift)
    draft = 2.0 * (3.0 - lift)
    assert hs["area"] == pytest.approx(12.0 * 8.0, rel=1e-9)
    assert hs["volume"] == pytest.approx(12.0 * 8.0 * draft, rel=1e-9)
    np.testing.assert_allclose(hs["center_of_buoyancy"], [10.0, 5.0, -draft / 2], atol=1e-9)
    assert not np.any(np.isclose(mesh.faces_centers[:, 2], 0.0))


# --- BEM results ------------------------------------------------------------------------------

def test_database_shape_and_limits(single_box_db):
    db = single_box_db
    assert isinstance(db, HydroDatabase)
    assert db.body_names == ("box",)
    np.testing.assert_allclose(db.omega, [0.6, 1.0, 1.5])
    assert db.added_mass.shape == (3, 6, 6) and db.excitation.shape == (3, 2, 6)
    assert db.added_mass_infinite is not None and db.added_mass_zero is not None  # deep water
    assert np.all(np.isfinite(db.added_mass_infinite))
    np.testing.assert_allclose(db.reference_points, [[0.0, 0.0, 0.5]])
    # heave added mass between its infinite- and zero-frequency limits, roughly
    assert db.added_mass_infinite[2, 2] < db.added_mass_zero[2, 2]
    panels = db.metadata["panels"]["box"]
    assert panels["hull"] > 0 and panels["lid"] > 0
    assert -3.0 < panels["lid_z"] < 0.0  # interior lid below the free surface, above the keel


def test_symmetric_box_matrices(single_box_db):
    db = single_box_db
    for w in range(len(db.omega)):
        A, B = db.added_mass[w], db.radiation_damping[w]
        scale = np.sqrt(np.abs(np.diag(A)))
        An = A / np.outer(scale, scale)
        Bn = B / np.outer(scale, scale) / db.omega[w]
        assert np.max(np.abs(An - An.T)) < 0.02
        assert np.max(np.abs(Bn - Bn.T)) < 0.02
        eig = np.linalg.eigvalsh(0.5 * (Bn + Bn.T))
        assert eig.min() > -0.01 * eig.max()


def test_translation_phase():
    """Moving a body by d along the wave direction multiplies its excitation by exp(i k d)."""
    beta, d, omega = np.deg2rad(30.0), 7.0, np.array([0.9])
    k = omega[0] ** 2 / G
    shift = (d * np.cos(beta), d * np.sin(beta))
    a = run([box()], omega=omega, directions=[beta], remove_irregular_frequencies=False)
    assert a.metadata["panels"]["box"]["lid"] == 0
    b = run([box(center=shift)], omega=omega, directions=[beta], remove_irregular_frequencies=False)
    expected = a.excitation * np.exp(1j * k * d)
    np.testing.assert_allclose(b.excitation, expected, rtol=0, atol=0.01 * np.abs(a.excitation).max())
    # force-by-force check on the large components
    for j in (0, 1, 2, 3, 4):
        assert abs(b.excitation[0, 0, j] - expected[0, 0, j]) <= 0.01 * abs(expected[0, 0, j])
    np.testing.assert_allclose(b.added_mass, a.added_mass, rtol=1e-3, atol=1e-6 * np.abs(a.added_mass).max())


def test_cache_hit(tmp_path, caplog):
    bodies = [box()]
    args = dict(omega=(0.7, 1.1), directions=(0.0, 1.0), cache_dir=tmp_path)
    first = run(bodies, **args)
    files = list(tmp_path.glob("*.nc"))
    assert len(files) == 1
    key = cache_key(bodies, np.array([0.7, 1.1]), np.array([0.0, 1.0]), np.inf, RHO, G,
                    panel_size=2.0, interaction=True, remove_irregular_frequencies=True)
    assert files[0].name == f"{key}.nc"
    caplog.set_level("INFO", logger="flotilla.hydro.bem")
    second = run(bodies, **args)
    assert any("cache hit" in r.getMessage() for r in caplog.records)
    for name in ("omega", "directions", "added_mass", "radiation_damping", "excitation",
                 "added_mass_infinite", "added_mass_zero", "hydrostatic_stiffness",
                 "displaced_volume", "center_of_buoyancy", "reference_points"):
        np.testing.assert_array_equal(getattr(second, name), getattr(first, name), err_msg=name)
    assert second.body_names == first.body_names
    # any input change is another key
    other = cache_key(bodies, np.array([0.7, 1.1]), np.array([0.0, 1.0]), np.inf, RHO, G,
                      panel_size=2.5, interaction=True, remove_irregular_frequencies=True)
    assert other != key


def test_cache_key_uses_mesh_content(tmp_path):
    path = tmp_path / "a.gdf"
    path.write_text("x\n1 9.81\n0 0\n0\n")
    body = BodyGeometry("m", "mesh", {"path": str(path)}, (0.0, 0.0), (0.0, 0.0, 0.0))
    args = (np.array([1.0]), np.array([0.0]), np.inf, RHO, G)
    kw = dict(panel_size=1.0, interaction=True, remove_irregular_frequencies=True)
    k1 = cache_key([body], *args, **kw)
    path.write_text("y\n1 9.81\n0 0\n0\n")
    assert cache_key([body], *args, **kw) != k1


def test_interaction_blocks():
    bodies = [box("a", center=(0.0, 0.0)), box("b", center=(12.0, 0.0), zg=0.3)]
    omega, dirs = (0.9, 1.4), (0.0, np.pi / 2)
    coupled = run(bodies, omega=omega, directions=dirs, interaction=True, panel=2.5)
    alone = run(bodies, omega=omega, directions=dirs, interaction=False, panel=2.5)
    assert coupled.body_names == alone.body_names == ("a", "b")
    for db in (coupled, alone):
        assert db.added_mass.shape == (2, 12, 12) and db.excitation.shape == (2, 2, 12)
    off = (slice(0, 6), slice(6, 12))
    for name in ("added_mass", "radiation_damping"):
        assert np.all(getattr(alone, name)[:, off[0], off[1]] == 0.0)
        assert np.all(getattr(alone, name)[:, off[1], off[0]] == 0.0)
    assert np.all(alone.added_mass_infinite[off] == 0.0)
    diag = np.abs(np.diagonal(coupled.added_mass, axis1=1, axis2=2))
    scale = np.sqrt(np.einsum("wi,wj->wij", diag, diag))
    coupling = np.abs(coupled.added_mass[:, off[0], off[1]]) / scale[:, off[0], off[1]]
    assert coupling.max() > 1e-2
    # in isolation, the second body's coefficients do not depend on the first body
    single = run([bodies[1]], omega=omega, directions=dirs, panel=2.5)
    np.testing.assert_allclose(alone.added_mass[:, 6:, 6:], single.added_mass, rtol=1e-6)
    np.testing.assert_allclose(alone.excitation[..., 6:], single.excitation, rtol=1e-6)
    np.testing.assert_allclose(alone.hydrostatic_stiffness[6:, 6:], single.hydrostatic_stiffness)


# --- errors -----------------------------------------------------------------------------------

@pytest.mark.parametrize("geometry, field", [
    (BodyGeometry("x", "box", {"length": 10.0, "beam": 8.0, "draft": 0.0}, (0, 0), (0, 0, 0)), "draft"),
    (BodyGeometry("x", "box", {"length": 10.0, "beam": -8.0, "draft": 2.0}, (0, 0), (0, 0, 0)), "beam"),
    (BodyGeometry("x", "box", {"length": 10.0, "draft": 2.0}, (0, 0), (0, 0, 0)), "beam"),
    (BodyGeometry("x", "cylinder", {"radius": 3.0, "draft": -1.0}, (0, 0), (0, 0, 0)), "draft"),
    (BodyGeometry("x", "box", {"length": 1.0, "beam": 1.0, "draft": 1.0, "drift": 1},
                  (0, 0), (0, 0, 0)), "drift"),
    (BodyGeometry("x", "mesh", {"path": "/nonexistent/hull.gdf"}, (0, 0), (0, 0, 0)), "path"),
    (BodyGeometry("x", "sphere", {"radius": 1.0}, (0, 0), (0, 0, 0)), "kind"),
    (BodyGeometry("x", "box", {"length": 1.0, "beam": 1.0, "draft": 1.0}, (0, np.nan), (0, 0, 0)), "center"),
    (BodyGeometry("x", "box", {"length": 1.0, "beam": 1.0, "draft": 1.0}, (0, 0), (0, 0)), "rotation_center"),
])
def test_bad_geometry(geometry, field):
    with pytest.raises(BEMError, match=field):
        run([geometry])


def test_bad_inputs():
    with pytest.raises(BEMError, match="unique"):
        run([box("a"), box("a", center=(20.0, 0.0))])
    with pytest.raises(BEMError, match="omega"):
        run([box()], omega=(0.0, 1.0))
    with pytest.raises(BEMError, match="panel_size"):
        run([box()], panel=0.0)
    with pytest.raises(BEMError, match="water depth|draft"):
        run([box(draft=3.0)], depth=2.0)
    with pytest.raises(BEMError, match="k h"):
        run([box()], omega=(0.02, 1.0), depth=30.0)


def test_finite_depth_mixed_green_functions():
    """Shallow-enough frequencies use the finite-depth Green function, the others deep water."""
    db = run([box()], omega=(0.5, 2.0), directions=(0.0,), depth=30.0)
    assert db.water_depth == 30.0
    assert db.metadata["deep_water_green_function_omega"] == 2.0
    assert db.added_mass_zero is None and db.added_mass_infinite is not None
    for name in ("added_mass", "radiation_damping", "excitation"):
        assert np.all(np.isfinite(getattr(db, name)))
    deep = run([box()], omega=(0.5, 2.0), directions=(0.0,), depth=np.inf)
    np.testing.assert_allclose(db.added_mass[1], deep.added_mass[1], rtol=1e-12)
    # at omega = 0.5 (k h = 1.1) the bottom matters
    assert abs(db.added_mass[0, 2, 2] / deep.added_mass[0, 2, 2] - 1) > 0.01


def test_lid_removes_irregular_frequency():
    """10 x 8 x 3 m box: first irregular frequency near 2.33 rad/s (Capytaine's estimate)."""
    omega = (2.25, 2.3, 2.35, 2.4)
    bare = run([box()], omega=omega, panel=1.0, remove_irregular_frequencies=False)
    lid = run([box()], omega=omega, panel=1.0, remove_irregular_frequencies=True)
    assert bare.radiation_damping[:, 2, 2].min() < 0.0  # the spurious resonance
    b33, a33 = lid.radiation_damping[:, 2, 2], lid.added_mass[:, 2, 2]
    assert np.all(b33 > 0) and np.all(np.diff(b33) < 0) and np.all(np.diff(a33) > 0)


def test_body_order_is_kept():
    """Bodies keep the caller's order (not Capytaine's or alphabetical)."""
    z, a = box("zeta"), box("alpha", center=(14.0, 0.0), zg=0.2)
    first = run([z, a], omega=(1.0,), panel=2.5)
    second = run([a, z], omega=(1.0,), panel=2.5)
    assert first.body_names == ("zeta", "alpha") and second.body_names == ("alpha", "zeta")
    np.testing.assert_allclose(first.reference_points, [[0, 0, 0.5], [14, 0, 0.2]])
    swap = np.r_[6:12, 0:6]
    np.testing.assert_allclose(first.added_mass[:, swap][:, :, swap], second.added_mass,
                               rtol=1e-9, atol=1e-9 * np.abs(first.added_mass).max())
    np.testing.assert_allclose(first.excitation[..., swap], second.excitation,
                               rtol=1e-9, atol=1e-9 * np.abs(first.excitation).max())


def test_cylinder():
    R, T = 3.0, 4.0
    body = BodyGeometry("cyl", "cylinder", {"radius": R, "draft": T}, (5.0, -2.0), (5.0, -2.0, -1.0))
    hull, lid = build_body_meshes(body, panel_size=1.5)
    hs = mesh_hydrostatics(hull, body.rotation_center)
    assert hs["volume"] == pytest.approx(np.pi * R ** 2 * T, rel=0.05)  # polygonal section
    np.testing.assert_allclose(hs["center_of_buoyancy"], [5.0, -2.0, -T / 2], atol=1e-9)
    assert lid is not None and np.all(lid.vertices[:, 2] < 0)
    db = run([body], omega=(0.8, 1.2), directions=(0.0, np.pi / 2), panel=1.5)
    A = db.added_mass
    assert A[0, 0, 0] == pytest.approx(A[0, 1, 1], rel=0.02)  # axisymmetric
    # same excitation magnitude for waves along x and along y (surge vs sway)
    assert abs(db.excitation[0, 0, 0]) == pytest.approx(abs(db.excitation[0, 1, 1]), rel=0.02)
    assert np.all(np.diagonal(db.radiation_damping, axis1=1, axis2=2)[:, :3] > 0)


def test_depth_criteria_use_the_dispersion_relation():
    """The k h of the finite-depth checks is the dispersion relation's
    (flotilla.waves.dispersion, one implementation): omega^2 h / g = k h tanh(k h)."""
    from flotilla.hydro.bem import _wavenumber_depth
    omega = np.array([0.05, 0.3, 1.0, 2.5, 6.0])
    depth, gravity = 40.0, 9.81
    kh = _wavenumber_depth(omega, depth, gravity)
    np.testing.assert_allclose(kh * np.tanh(kh), omega ** 2 * depth / gravity, rtol=1e-13)
