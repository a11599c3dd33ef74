"""The layout of Capytaine datasets shared by the reader and the writer: dimension and DOF
names, the pressure-only mark, capytaine's defaults, and two helpers on variables."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import xarray as xr

from ..conventions import DOF_NAMES
from ..errors import HydroDataError

FREQUENCY_DIMS: tuple[str, ...] = ("omega", "freq", "period", "wavenumber", "wavelength")
"""Names capytaine uses for the frequency-like dimension."""

CAPYTAINE_DOF_NAMES: tuple[str, ...] = tuple(name.capitalize() for name in DOF_NAMES)
PRESSURE_ONLY = "pressure only"
DEFAULT_RHO = 1000.0  # capytaine's defaults, used only if the dataset has no value
DEFAULT_G = 9.81


def strings(values) -> list[str]:
    out = []
    for value in np.atleast_1d(values):
        if isinstance(value, bytes):
            value = value.decode()
        out.append(str(value))
    return out



def prepared(ds: xr.Dataset, name: str, keep: Sequence[str], label: str) -> xr.DataArray:
    """Variable with only the ``keep`` dimensions (size-1 extra dims dropped), in that order."""
    da = ds[name]
    for dim in da.dims:
        if dim in keep:
            continue
        if da.sizes[dim] == 1:
            da = da.isel({dim: 0})
        else:
            raise HydroDataError(
                f"Capytaine dataset {label}: variable '{name}' depends on '{dim}' "
                f"({da.sizes[dim]} values); select one value first, e.g. ds.isel({dim}=0)")
    for dim in keep:
        if dim not in da.dims:
            da = da.expand_dims(dim) if dim in da.coords else da
    return da.transpose(*[d for d in keep if d in da.dims])

