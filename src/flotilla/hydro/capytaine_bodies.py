"""Per-body quantities of a Capytaine dataset: reference points, centres, displaced volumes,
and the hydrostatic stiffness without its gravity term.

Hydrostatic stiffness: the gravity term
---------------------------------------

Hydrostatic stiffness: the gravity term
---------------------------------------
Capytaine 3.0's ``FloatingBody.each_hydrostatic_stiffness`` (used by
``compute_hydrostatic_stiffness`` and so by ``assemble_dataset(hydrostatics=True)``) computes
for rigid DOFs, about the rotation centre ``c``::

    C44 = rho g (int (y - yc)^2 dS + V (zb - zc)) - m g (zg - zc)
    C46 = rho g (-V (xb - xc)) + m g (xg - xc)        (same pattern for C55, C56)

with ``m = body.mass`` or the displaced mass ``rho V`` when the mass is None, and ``zg`` from
``body.center_of_mass``: **the gravity term is included**. Flotilla stores the pressure part
only, so the reader subtracts :func:`flotilla.hydro.hydrostatics.gravity_stiffness` of each
body, with the centre of mass from the ``center_of_mass`` coordinate and the mass taken from the
translational diagonal of ``inertia_matrix`` (``compute_rigid_body_inertia`` builds it from the
same ``body.mass``, or ``rho V``), falling back to ``disp_mass`` if there is no inertia matrix.
Without ``center_of_mass`` the term cannot be removed: the matrix is kept as is, with a
warning. A stiffness that a user attached to the body (``body.hydrostatic_stiffness = ...``) is
indistinguishable in the dataset; pass ``hydrostatics_include_gravity=False`` for it. Files
written by :func:`write_database` are marked as pressure-only and are not modified.
"""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from ..errors import HydroDataError, HydroDataWarning
from .capytaine_layout import prepared, strings
from .hydrostatics import gravity_stiffness


def _body_axis(da: xr.DataArray, body_names: list[str], label: str) -> xr.DataArray | None:
    """``da`` reordered along ``body`` to follow ``body_names``; None if it cannot be matched."""
    if "body" not in da.dims:
        return None
    if "body" in da.coords:
        names = strings(da["body"].values)
        if set(body_names) <= set(names):
            return da.isel(body=[names.index(b) for b in body_names])
    if da.sizes["body"] == len(body_names):
        warnings.warn(f"Capytaine dataset {label}: body names of '{da.name}' do not match the DOF "
                      f"prefixes {body_names}; matched by position", HydroDataWarning, stacklevel=4)
        return da
    return None


def per_body_vector(ds: xr.Dataset, name: str, body_names: list[str], label: str) -> np.ndarray | None:
    """(B, 3) array of a per-body point (global frame), or None if absent/unmatched."""
    if name not in ds.variables:
        return None
    da = ds[name]
    for dim in list(da.dims):
        if dim not in ("body", "space_coordinate"):
            if da.sizes[dim] != 1:
                return None
            da = da.isel({dim: 0})
    if "space_coordinate" not in da.dims or da.sizes["space_coordinate"] != 3:
        return None
    if "space_coordinate" in da.coords:
        axes = strings(da["space_coordinate"].values)
        if set(axes) == {"x", "y", "z"}:
            da = da.isel(space_coordinate=[axes.index(a) for a in ("x", "y", "z")])
    if "body" in da.dims:
        da = _body_axis(da, body_names, label)
        if da is None:
            return None
        out = np.asarray(da.transpose("body", "space_coordinate").values, dtype=float)
    elif len(body_names) == 1:
        out = np.asarray(da.values, dtype=float).reshape(1, 3)
    else:
        return None
    return out.copy()


def _per_body_scalar(ds: xr.Dataset, name: str, body_names: list[str], label: str) -> np.ndarray | None:
    if name not in ds.variables:
        return None
    da = ds[name]
    for dim in list(da.dims):
        if dim != "body":
            if da.sizes[dim] != 1:
                return None
            da = da.isel({dim: 0})
    if "body" in da.dims:
        da = _body_axis(da, body_names, label)
        if da is None:
            return None
        return np.asarray(da.values, dtype=float).reshape(len(body_names)).copy()
    if len(body_names) == 1:
        return np.asarray(da.values, dtype=float).reshape(1).copy()
    return None


def read_reference_points(ds: xr.Dataset, body_names: list[str], label: str) -> np.ndarray:
    for name in ("reference_points", "rotation_center"):
        points = per_body_vector(ds, name, body_names, label)
        if points is not None:
            if np.any(np.isnan(points)):
                bad = [b for b, p in zip(body_names, points) if np.any(np.isnan(p))]
                warnings.warn(f"Capytaine dataset {label}: no rotation centre for bodies {bad}; "
                              f"using (0, 0, 0)", HydroDataWarning, stacklevel=3)
                points = np.nan_to_num(points)
            return points
    warnings.warn(f"Capytaine dataset {label}: no 'rotation_center'; moments are assumed to be "
                  f"about (0, 0, 0) for every body", HydroDataWarning, stacklevel=3)
    return np.zeros((len(body_names), 3))


def from_attrs(ds: xr.Dataset, name: str, shape: tuple[int, ...]) -> np.ndarray | None:
    """A per-body quantity stored as a global attribute (flattened), if it has the right size."""
    if name not in ds.attrs:
        return None
    try:
        values = np.asarray(ds.attrs[name], dtype=float).ravel()
    except (TypeError, ValueError):
        return None
    return values.reshape(shape) if values.size == int(np.prod(shape)) else None


def read_displaced_volume(ds: xr.Dataset, body_names: list[str], rho: float, label: str) -> np.ndarray | None:
    """Displaced volume per body [m^3]: ``displaced_volume`` (variable or attribute), else
    capytaine's ``disp_mass`` / rho."""
    volume = _per_body_scalar(ds, "displaced_volume", body_names, label)
    if volume is None:
        volume = from_attrs(ds, "displaced_volume", (len(body_names),))
    if volume is not None:
        return volume
    mass = _per_body_scalar(ds, "disp_mass", body_names, label)
    return None if mass is None else mass / rho


def remove_gravity(ds: xr.Dataset, stiffness: np.ndarray, present: np.ndarray,
                    body_names: list[str], reference_points: np.ndarray,
                    displaced_volume: np.ndarray | None, rho: float, g: float,
                    label: str) -> tuple[np.ndarray, bool]:
    """Subtract each body's gravity stiffness (capytaine includes it); see the module docstring."""
    cog = per_body_vector(ds, "center_of_mass", body_names, label)
    if cog is None or np.any(np.isnan(cog)):
        warnings.warn(f"Capytaine dataset {label}: no 'center_of_mass'; the gravity term of the "
                      f"hydrostatic stiffness cannot be removed and the matrix is used as is", HydroDataWarning,
                      stacklevel=3)
        return stiffness, False
    inertia = None
    if "inertia_matrix" in ds.variables:
        try:
            da = prepared(ds, "inertia_matrix", ["influenced_dof", "radiating_dof"], label)
            inertia = ([r.lower() for r in strings(da["influenced_dof"].values)],
                       [c.lower() for c in strings(da["radiating_dof"].values)],
                       np.asarray(da.values, dtype=float))
        except HydroDataError:
            inertia = None
    out = stiffness.copy()
    single = len(body_names) == 1
    for b, body in enumerate(body_names):
        mass = _body_mass(inertia, body, single)
        if mass is None:
            if displaced_volume is None:
                warnings.warn(f"Capytaine dataset {label}: mass of body {body!r} unknown; the gravity "
                              f"term of its hydrostatic stiffness is kept", HydroDataWarning, stacklevel=3)
                continue
            mass = rho * displaced_volume[b]
        block = slice(6 * b, 6 * b + 6)
        term = gravity_stiffness(mass, cog[b], reference_points[b], g)
        out[block, block] -= np.where(present[block, block], term, 0.0)
    return out, True


def _body_mass(inertia, body: str, single: bool) -> float | None:
    """Mass [kg] on the translational diagonal of capytaine's inertia matrix (None if absent)."""
    if inertia is None:
        return None
    rows, cols, values = inertia
    for dof in ("surge", "sway", "heave"):
        name = dof if single else f"{body}__{dof}".lower()
        if name in rows and name in cols:
            value = values[rows.index(name), cols.index(name)]
            if np.isfinite(value) and value > 0:
                return float(value)
    return None

