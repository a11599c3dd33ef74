"""Capytaine datasets (netCDF or in memory) to and from :class:`HydroDatabase`, and
:func:`load_database`, which reads a database of any supported format.

- :mod:`.capytaine_read`: :func:`read_capytaine` (what it relies on in Capytaine's layout);
- :mod:`.capytaine_bodies`: per-body quantities, the hydrostatic stiffness's gravity term;
- :mod:`.capytaine_write`: :func:`write_database`, :func:`database_to_dataset`;
- :mod:`.capytaine_layout`: the names shared by the reader and the writer.
"""

from __future__ import annotations

import os
from pathlib import Path

import xarray as xr

from ..errors import HydroDataError
from .capytaine_layout import FREQUENCY_DIMS  # noqa: F401  (re-exported)
from .capytaine_read import read_capytaine
from .capytaine_write import database_to_dataset, write_database  # noqa: F401  (re-exported)
from .database import HydroDatabase

__all__ = ["read_capytaine", "write_database", "load_database"]

_NETCDF_SUFFIXES = {".nc", ".nc4", ".netcdf", ".cdf", ".h5", ".hdf5"}
_WAMIT_SUFFIXES = {".1", ".3", ".hst", ".out"}


def load_database(source: str | os.PathLike | xr.Dataset, **kwargs) -> HydroDatabase:
    """Read a hydrodynamic database of any supported format.

    - an ``xarray.Dataset`` or a path ending in ``.nc`` (netCDF): :func:`read_capytaine`;
    - a WAMIT file (``.1``, ``.3``, ``.hst``, ``.out``) or a WAMIT prefix (``prefix.1`` exists):
      :func:`flotilla.hydro.wamit.read_wamit` on the prefix.

    Keyword arguments are passed to the reader.
    """
    if isinstance(source, xr.Dataset):
        return read_capytaine(source, **kwargs)
    path = Path(source)
    if path.suffix.lower() in _NETCDF_SUFFIXES:
        return read_capytaine(path, **kwargs)
    from .wamit import read_wamit

    if path.suffix.lower() in _WAMIT_SUFFIXES:
        return read_wamit(path.with_suffix(""), **kwargs)
    if Path(str(path) + ".1").exists():
        return read_wamit(path, **kwargs)
    if path.is_file():
        return read_capytaine(path, **kwargs)  # netCDF without the usual suffix
    raise HydroDataError(f"hydrodynamic database {path}: not found (expected a netCDF file or a "
                         f"WAMIT prefix with {path}.1, .3, .hst)")

