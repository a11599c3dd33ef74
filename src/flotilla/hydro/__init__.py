"""Frequency-domain hydrodynamic databases: one container, several readers.

- :class:`HydroDatabase`: the container every reader returns (``database.py``).
- :func:`read_capytaine`: Capytaine netCDF files / ``xarray`` datasets, and Flotilla's own files.
- :func:`write_database`: Flotilla's netCDF format (Capytaine layout), read back by
  :func:`read_capytaine`.
- :func:`read_wamit`: WAMIT ``.1``, ``.3``, ``.hst`` (+ ``.out``) files.
- :func:`load_database`: dispatch on the kind of source.
- :func:`read_nemoh`: NEMOH v3 results (``Nemoh.cal`` folder).
- Second order: :class:`QuadraticTransferFunction`, :class:`MeanDriftCoefficients`
  (``qtf.py``), :func:`read_wamit_qtf`, :func:`read_wamit_mean_drift`, :func:`read_nemoh_qtf`.
"""

from .capytaine_io import load_database, read_capytaine, write_database
from .database import HydroDatabase
from .nemoh import read_nemoh, read_nemoh_qtf
from .qtf import MeanDriftCoefficients, QuadraticTransferFunction
from .wamit import read_wamit
from .wamit_second_order import read_wamit_mean_drift, read_wamit_qtf

__all__ = ["HydroDatabase", "read_capytaine", "read_wamit", "write_database", "load_database",
           "read_nemoh", "read_nemoh_qtf", "QuadraticTransferFunction", "MeanDriftCoefficients",
           "read_wamit_qtf", "read_wamit_mean_drift"]
