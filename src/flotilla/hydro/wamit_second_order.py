"""WAMIT second-order output files to Flotilla's QTF containers (:mod:`flotilla.hydro.qtf`).

Files (``p`` the file prefix, e.g. ``.../IEA-15-240-RWT-UMaineSemi``):

``p.7``, ``p.8``, ``p.9`` -- mean drift forces from the control surface, momentum conservation
  (surge, sway and yaw only) and pressure integration (six DOFs)::

      PER  BETA_1[deg]  BETA_2[deg]  I  Mod  Pha[deg]  Re  Im        (older files: one BETA)

``p.10d``, ``p.11d``, ``p.12d`` -- difference-frequency QTFs; ``p.10s``, ``p.11s``, ``p.12s``
  sum-frequency QTFs (``.10``: the quadratic part only, ``.11``: from the indirect method,
  ``.12``: the direct method, i.e. total)::

      PER_1  PER_2  BETA_1[deg]  BETA_2[deg]  I  Mod  Pha[deg]  Re  Im

``PER`` are wave periods [s] (WAMIT's default ``IPEROUT = 1``); give
``abscissa="frequency"`` for files written with radian frequencies (``IPEROUT = 2``). Only one
triangle of the bi-frequency grid may be listed (the IEA-15 semi's ``.12d`` lists
``PER_1 <= PER_2``, its ``.12s`` mostly the other one); the container fills the other from
the symmetry of the QTF. ``I`` runs over 1..6 NBODY, body ``b`` (0-based) owning
``6 b + 1 .. 6 b + 6``; rows with a negative ``I`` are skipped with a warning.

Normalisation (WAMIT manual, "second-order" chapter; OpenFAST HydroDyn's ``WAMIT2`` module
redimensionalises the same way)::

    Fbar = F / (rho g L^k)      k = 1 for forces, k = 2 for moments  (per product of amplitudes)

with ``L = ULEN``, and the mean drift the same per wave amplitude squared.

Convention: WAMIT writes the second-order force as
``Re sum_i sum_j [A_i conj(A_j) F-_ij exp(+i (w_i - w_j) t) + A_i A_j F+_ij exp(+i (w_i + w_j) t)]``
over all ordered pairs, with ``exp(+i w t)`` phasors (``A = conj`` of Flotilla's complex
amplitude). Taking the complex conjugate of each term (the real part is unchanged) gives
Flotilla's form with ``Q = conj(Re + i Im) rho g L^k``: the conjugation, as for first order, is
the only conversion; the double sum and the per-product normalisation are the same.

Moments are about the body-coordinate origin ``(XBODY, YBODY, ZBODY)`` (taken from ``p.out``
when present, else the ``reference_points`` argument, else the origin), global axes
(``PHIBODY = 0``). ``g`` and ``ULEN`` come from ``p.out`` when present, else the arguments.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np

from ..errors import HydroDataError, HydroDataWarning
from .qtf import (DIFFERENCE, SUM, MeanDriftCoefficients, QuadraticTransferFunction,
                  mean_drift_from_entries, qtf_from_entries)
from .wamit import _read_table, read_wamit_out

__all__ = ["read_wamit_qtf", "read_wamit_mean_drift", "QTF_SUFFIXES", "MEAN_DRIFT_SUFFIXES"]

QTF_SUFFIXES = {".10d": DIFFERENCE, ".11d": DIFFERENCE, ".12d": DIFFERENCE,
                ".10s": SUM, ".11s": SUM, ".12s": SUM}
"""File suffix -> kind of QTF."""

MEAN_DRIFT_SUFFIXES = {".7": "control_surface", ".8": "momentum", ".9": "pressure"}
"""File suffix -> method of the mean drift."""

_ABSCISSAE = ("period", "frequency")


def _read_rows(path: Path, columns: tuple[int, ...], what: str) -> np.ndarray:
    """Numeric rows of a WAMIT file, each with one of the allowed numbers of ``columns``
    (header lines before the data skipped); a (rows, max(columns)) array, NaN-padded."""
    table = _read_table(path, min(columns), what, columns=columns)
    width = max(columns)
    if table.shape[1] < width:
        table = np.hstack([table, np.full((table.shape[0], width - table.shape[1]), np.nan)])
    return table


def _frequencies(column: np.ndarray, abscissa: str, path: Path) -> np.ndarray:
    if abscissa not in _ABSCISSAE:
        raise HydroDataError(f"WAMIT file {path}: abscissa must be one of {_ABSCISSAE}, got {abscissa!r}")
    if np.any(column <= 0) or not np.all(np.isfinite(column)):
        raise HydroDataError(f"WAMIT file {path}: {abscissa}s must be finite and positive (the "
                             f"zero- and infinite-period limits have no second-order loads)")
    return 2.0 * np.pi / column if abscissa == "period" else column.copy()


def _context(path: Path, gravity: float | None, ulen: float | None, reference_points):
    """g, ULEN and the body origins, from ``prefix.out`` when present, else the arguments."""
    out_path = path.with_suffix(".out")
    out = read_wamit_out(out_path) if out_path.is_file() else None
    g = gravity if gravity is not None else 9.81
    length = ulen if ulen is not None else 1.0
    points = None if reference_points is None else np.asarray(reference_points, dtype=float).reshape(-1, 3)
    if out is not None:
        if out.gravity is not None:
            if gravity is not None and not np.isclose(gravity, out.gravity):
                warnings.warn(f"WAMIT file {path}: gravity {gravity} replaced by the .out value "
                              f"{out.gravity}", HydroDataWarning, stacklevel=3)
            g = out.gravity
        if out.ulen is not None:
            if ulen is not None and not np.isclose(ulen, out.ulen):
                warnings.warn(f"WAMIT file {path}: ULEN {ulen} replaced by the .out value {out.ulen}", HydroDataWarning,
                              stacklevel=3)
            length = out.ulen
        if out.bodies and points is None:
            for number, body in enumerate(out.bodies, start=1):
                if abs(body.phibody) > 0.0:
                    raise HydroDataError(f"WAMIT output {out_path}: body {number} has PHIBODY = "
                                         f"{body.phibody} deg; rotated body axes are not supported")
            points = np.array([body.origin for body in out.bodies])
    elif gravity is None:
        warnings.warn(f"WAMIT file {path}: no {out_path.name} and no gravity given; using "
                      f"g = 9.81 m/s^2 to redimensionalise", HydroDataWarning, stacklevel=3)
    if g <= 0 or length <= 0:
        raise HydroDataError(f"WAMIT file {path}: gravity ({g}) and ULEN ({length}) must be positive")
    n_out = None if out is None or not out.bodies else len(out.bodies)
    return float(g), float(length), points, n_out


def _modes(table: np.ndarray, column: int, path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Rows kept (mode > 0) and their 0-based DOF index; warns about negative modes."""
    mode = table[:, column]
    if np.any(mode != np.round(mode)):
        raise HydroDataError(f"WAMIT file {path}: mode numbers (column {column + 1}) must be integers")
    negative = mode < 0
    if np.any(negative):
        warnings.warn(f"WAMIT file {path}: {int(negative.sum())} rows with negative mode numbers "
                      f"(e.g. {int(mode[negative][0])}) skipped", HydroDataWarning, stacklevel=3)
    if np.any(mode == 0):
        raise HydroDataError(f"WAMIT file {path}: mode number 0")
    keep = ~negative
    if not np.any(keep):
        raise HydroDataError(f"WAMIT file {path}: no row with a positive mode number")
    return keep, mode[keep].astype(int) - 1


def _bodies(dof: np.ndarray, n_out: int | None, points, path: Path) -> int:
    n_bodies = int(dof.max()) // 6 + 1
    if n_out is not None:
        if n_bodies > n_out:
            raise HydroDataError(f"WAMIT file {path}: mode {int(dof.max()) + 1} for {n_out} bodies")
        n_bodies = n_out
    if points is not None:
        if len(points) < n_bodies:
            raise HydroDataError(f"WAMIT file {path}: {n_bodies} bodies but {len(points)} reference points")
        n_bodies = len(points)
    return n_bodies


def _scale(dof: np.ndarray, rho: float, g: float, length: float) -> np.ndarray:
    """rho g L^k: k = 1 for forces, 2 for moments."""
    return rho * g * length ** (1 + (dof % 6 >= 3).astype(int))


def read_wamit_qtf(path: str | os.PathLike, *, water_density: float = 1025.0,
                   gravity: float | None = None, ulen: float | None = None,
                   abscissa: str = "period", reference_points=None,
                   kind: str | None = None) -> QuadraticTransferFunction:
    """Read a WAMIT difference- or sum-frequency QTF file (``.10d/.11d/.12d``, ``.10s/.11s/.12s``).

    Parameters
    ----------
    path : the file.
    water_density : rho [kg/m^3] (not in WAMIT's outputs).
    gravity, ulen : g [m/s^2] and ULEN [m]; the ``.out`` beside the file wins when present;
        else these, else 9.81 (with a warning) and 1.
    abscissa : ``"period"`` (WAMIT's default) or ``"frequency"`` (radian, ``IPEROUT = 2``).
    reference_points : (B, 3) body origins [m]; else those of the ``.out``, else the origin.
    kind : ``"difference"`` or ``"sum"``; by default from the suffix (``d``/``s``).

    Returns
    -------
    QuadraticTransferFunction in Flotilla's convention (``exp(-i w t)``, per product of
    amplitudes, N/m^2 and N/m), both triangles filled.
    """
    path = Path(path)
    if kind is None:
        if path.suffix.lower() not in QTF_SUFFIXES:
            raise HydroDataError(f"WAMIT QTF file {path}: suffix {path.suffix!r} is not one of "
                                 f"{sorted(QTF_SUFFIXES)}; give kind='difference' or 'sum'")
        kind = QTF_SUFFIXES[path.suffix.lower()]
    rho = float(water_density)
    if rho <= 0:
        raise HydroDataError(f"WAMIT QTF file {path}: water_density must be positive, got {rho}")
    table = _read_rows(path, (9,), f"{kind}-frequency QTF")
    g, length, points, n_out = _context(path, gravity, ulen, reference_points)
    keep, dof = _modes(table, 4, path)
    table = table[keep]
    omega_1 = _frequencies(table[:, 0], abscissa, path)
    omega_2 = _frequencies(table[:, 1], abscissa, path)
    value = np.conj(table[:, 7] + 1j * table[:, 8]) * _scale(dof, rho, g, length)
    n_bodies = _bodies(dof, n_out, points, path)
    return qtf_from_entries(
        kind, omega_1, omega_2, np.deg2rad(table[:, 2]), np.deg2rad(table[:, 3]), dof, value,
        n_bodies=n_bodies, reference_points=points, water_density=rho, gravity=g,
        source=str(path),
        metadata={"format": "WAMIT", "file": str(path), "ulen": length, "abscissa": abscissa,
                  "rows": int(len(table))})


def read_wamit_mean_drift(path: str | os.PathLike, *, water_density: float = 1025.0,
                          gravity: float | None = None, ulen: float | None = None,
                          abscissa: str = "period", reference_points=None) -> MeanDriftCoefficients:
    """Read a WAMIT mean drift file: ``.7`` (control surface), ``.8`` (momentum: surge, sway,
    yaw) or ``.9`` (pressure: six DOFs). Rows ``PER BETA_1 BETA_2 I Mod Pha Re Im`` (or, in
    older files, ``PER BETA I Mod Pha Re Im``). Parameters as :func:`read_wamit_qtf`.

    Returns
    -------
    MeanDriftCoefficients [N/m^2, N/m], Flotilla's convention; ``metadata["method"]`` is
    ``control_surface``, ``momentum`` or ``pressure`` after the suffix.
    """
    path = Path(path)
    method = MEAN_DRIFT_SUFFIXES.get(path.suffix.lower(), "unknown")
    rho = float(water_density)
    if rho <= 0:
        raise HydroDataError(f"WAMIT mean drift file {path}: water_density must be positive, got {rho}")
    table = _read_rows(path, (7, 8), "mean drift")
    if np.any(np.isnan(table[:, 7])) and not np.all(np.isnan(table[:, 7])):
        raise HydroDataError(f"WAMIT mean drift file {path}: rows with one and with two headings mixed")
    if np.all(np.isnan(table[:, 7])):                      # PER BETA I Mod Pha Re Im
        table = np.column_stack([table[:, 0], table[:, 1], table[:, 1:7]])
    g, length, points, n_out = _context(path, gravity, ulen, reference_points)
    keep, dof = _modes(table, 3, path)
    table = table[keep]
    omega = _frequencies(table[:, 0], abscissa, path)
    value = np.conj(table[:, 6] + 1j * table[:, 7]) * _scale(dof, rho, g, length)
    n_bodies = _bodies(dof, n_out, points, path)
    return mean_drift_from_entries(
        omega, np.deg2rad(table[:, 1]), np.deg2rad(table[:, 2]), dof, value, n_bodies=n_bodies,
        reference_points=points, water_density=rho, gravity=g, source=str(path),
        metadata={"format": "WAMIT", "file": str(path), "method": method, "ulen": length,
                  "abscissa": abscissa})
