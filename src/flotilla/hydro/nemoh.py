"""NEMOH v3 results to :class:`HydroDatabase` (first order) and to QTF containers (second order).

A NEMOH case is the folder of its ``Nemoh.cal``. Files read:

``Nemoh.cal``
    environment (``RHO``, ``G``, ``DEPTH``: 0 means infinite, the wave measurement point
    ``XEFF YEFF``), the bodies and, per body, its degrees of freedom and generalised forces:
    ``1 nx ny nz 0 0 0`` a translation along (or force in) direction n, ``2 nx ny nz x y z`` a
    rotation about (or moment about) the axis n through the point (x, y, z). Only the six rigid
    modes along and about the global axes are read; all rotations (and moments) of a body must
    share one point, the body's reference point. The load-case and QTF lines are read for the
    frequency types (rad/s, Hz or s).
``results/CM.dat``, ``results/CA.dat``
    added mass and radiation damping: a count line, then per frequency a line with the
    frequency [rad/s] and ``n`` rows of ``n`` values (``n`` the total DOF count). Row ``r`` is
    the *motion* ``r`` and column ``c`` the *force* ``c`` (the same numbers as the zone
    "Motion of body b in DoF r" of ``RadiationCoefficients.tec``, whose columns are the forces),
    so Flotilla's matrix (row = force, column = motion) is the transpose. ``CM`` is the added
    mass [kg, kg m, kg m^2], ``CA`` the damping [N s/m, N s, N m s].
``results/ExcitationForce.tec`` (or ``results/Fe.dat``)
    excitation per unit amplitude, one zone per direction, columns ``w``, then ``|F|`` and
    ``angle(F)`` [rad] per force (``Fe.dat``: all moduli, then all angles [deg]).
``Mechanics/Kh.dat`` (or ``Mesh/KH.dat``), ``Mesh/Hydrostatics.dat``
    hydrostatic stiffness and the displaced volume, centres of buoyancy and gravity.
``results/QTF/OUT_QTFM_N*.dat``, ``OUT_QTFP_N*.dat``
    difference- and sum-frequency QTFs: ``w1 w2 beta1[deg] beta2[deg] DOF Mod/(rho g)
    Phase[deg] Re/(rho g) Im/(rho g)``, lower triangle ``w1 >= w2``, DOF the generalised-force
    index.

Conventions. NEMOH's first order uses ``exp(-i w t)`` (its manual: ``Phi = Re(Phi1 exp(-i w
t))``, incident potential ``-i a g / w ... exp(i k . x)``, so the elevation ``a`` is at the
measurement point with phase 0): its complex excitation ``|F| exp(i angle)`` is Flotilla's
without conversion, referred to the origin by ``exp(i k (xeff cos b + yeff sin b))`` when the
measurement point is not the origin. Its QTF solver forms the difference-frequency products of
first-order quantities as ``X(w1) conj(Y(w2))`` and the sum-frequency ones as ``X(w1) Y(w2)``,
halved into a transfer function: the coefficient of ``exp(-i (w1 -+ w2) t)`` in the same double
sum over ordered pairs as Flotilla's. The QTFs are therefore read **without conjugation**, times
``rho g`` (see ``docs/conventions.md``, second-order section).

Hydrostatics. ``hydrosCal`` gives the stiffness about the centre of gravity of
``Hydrostatics.dat`` with the body's mass equal to the displaced mass (``Mass = rho V``): about
G the gravity term ``-m g (zg - zp)`` vanishes, so the matrix is the pressure part about G,
which the reader moves to the body's reference point (:func:`move_pressure_stiffness`).
"""

from __future__ import annotations

import math
import os
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import HydroDataError, HydroDataWarning
from .database import HydroDatabase
from .hydrostatics import move_pressure_stiffness
from .qtf import DIFFERENCE, SUM, QuadraticTransferFunction, qtf_from_entries

__all__ = ["read_nemoh", "read_nemoh_qtf", "read_nemoh_calculation", "NemohCalculation",
           "NemohBody"]

_FREQUENCY_TYPES = {1: "rad/s", 2: "Hz", 3: "s"}


@dataclass
class NemohBody:
    """One body of ``Nemoh.cal``: its mesh file and the Flotilla DOF index (0-5) of each of its
    NEMOH DOFs and generalised forces, in the file's order, and its reference point [m]."""

    mesh: str
    dofs: list[int] = field(default_factory=list)
    forces: list[int] = field(default_factory=list)
    reference_point: np.ndarray = field(default_factory=lambda: np.zeros(3))


@dataclass
class NemohCalculation:
    """What ``Nemoh.cal`` says (SI units; depth ``inf`` for NEMOH's 0)."""

    path: Path
    water_density: float
    gravity: float
    water_depth: float
    measurement_point: np.ndarray
    bodies: list[NemohBody]
    frequency_type: int = 1
    frequency_count: int = 0
    frequency_range: tuple[float, float] = (0.0, 0.0)
    direction_count: int = 1
    direction_range: tuple[float, float] = (0.0, 0.0)     # deg
    qtf_frequency_type: int = 1


def _values(line: str) -> list[str]:
    return line.split("!")[0].split()


def _mode(tokens: list[str], where: str) -> tuple[int, np.ndarray]:
    """Flotilla DOF index (0-5) and point of a DOF/force line ``type nx ny nz x y z``."""
    try:
        kind = int(float(tokens[0]))
        numbers = [float(t) for t in tokens[1:7]]
    except (ValueError, IndexError):
        raise HydroDataError(f"{where}: expected 'type nx ny nz x y z', got {' '.join(tokens)!r}") from None
    direction = np.array(numbers[:3])
    point = np.array(numbers[3:6]) if len(numbers) >= 6 else np.zeros(3)
    axis = int(np.argmax(np.abs(direction)))
    if not (np.isclose(abs(direction[axis]), 1.0) and np.allclose(np.delete(direction, axis), 0.0)
            and direction[axis] > 0):
        raise HydroDataError(f"{where}: only modes along or about +x, +y, +z are supported, got "
                             f"direction {direction.tolist()}")
    if kind == 1:
        return axis, point
    if kind == 2:
        return 3 + axis, point
    raise HydroDataError(f"{where}: mode type {kind} is neither 1 (translation) nor 2 (rotation)")


def read_nemoh_calculation(path: str | os.PathLike) -> NemohCalculation:
    """Parse ``Nemoh.cal`` (the file or its folder)."""
    path = Path(path)
    if path.is_dir():
        path = path / "Nemoh.cal"
    try:
        lines = path.read_text(errors="replace").splitlines()
    except OSError as error:
        raise HydroDataError(f"cannot read NEMOH input file {path}: {error}") from None
    position = 0

    def take(what: str) -> list[str]:
        nonlocal position
        while position < len(lines):
            line = lines[position]
            position += 1
            if line.strip().startswith("---") or not line.strip():
                continue
            return _values(line)
        raise HydroDataError(f"NEMOH input file {path}: ended before {what}")

    try:
        rho = float(take("RHO")[0])
        g = float(take("G")[0])
        depth = float(take("DEPTH")[0])
        point = np.array([float(v) for v in take("XEFF YEFF")[:2]])
        n_bodies = int(take("number of bodies")[0])
        bodies = []
        for b in range(n_bodies):
            where = f"NEMOH input file {path}, body {b + 1}"
            body = NemohBody(mesh=take("mesh file")[0])
            take("points and panels")
            points = []
            for _ in range(int(take("number of DOFs")[0])):
                dof, p = _mode(take("DOF line"), where)
                body.dofs.append(dof)
                if dof >= 3:
                    points.append(p)
            for _ in range(int(take("number of forces")[0])):
                force, p = _mode(take("force line"), where)
                body.forces.append(force)
                if force >= 3:
                    points.append(p)
            for _ in range(int(take("lines of additional information")[0])):
                take("additional information")
            if points:
                if not all(np.allclose(p, points[0]) for p in points):
                    raise HydroDataError(f"{where}: rotations and moments about different points "
                                         f"{[p.tolist() for p in points]} are not supported")
                body.reference_point = points[0]
            bodies.append(body)
        frequencies = take("wave frequencies")
        if len(frequencies) >= 4:
            kind, count, low, high = int(float(frequencies[0])), int(float(frequencies[1])), \
                float(frequencies[2]), float(frequencies[3])
        else:                                          # NEMOH v2: count, min, max in rad/s
            kind, count, low, high = 1, int(float(frequencies[0])), float(frequencies[1]), float(frequencies[2])
        directions = take("wave directions")
    except (ValueError, IndexError) as error:
        raise HydroDataError(f"NEMOH input file {path}: unexpected content ({error})") from None
    calculation = NemohCalculation(
        path=path, water_density=rho, gravity=g, water_depth=math.inf if depth <= 0 else depth,
        measurement_point=point, bodies=bodies, frequency_type=kind, frequency_count=count,
        frequency_range=(low, high), direction_count=int(float(directions[0])),
        direction_range=(float(directions[1]), float(directions[2])))
    text = "\n".join(lines)
    if m := re.search(r"^\s*(\d)\s*!\s*For QTFposProc, output freq type", text, re.MULTILINE):
        calculation.qtf_frequency_type = int(m.group(1))
    return calculation


def _numbers(line: str) -> list[float] | None:
    try:
        return [float(t) for t in line.split()]
    except ValueError:
        return None


def _read_matrices(path: Path, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies and (n_omega, n, n) matrices of ``CM.dat``/``CA.dat`` as written (rows =
    motions, columns = forces)."""
    try:
        lines = [line for line in path.read_text(errors="replace").splitlines() if line.strip()]
    except OSError as error:
        raise HydroDataError(f"cannot read NEMOH file {path}: {error}") from None
    if not lines or not (m := re.search(r"(\d+)", lines[0])):
        raise HydroDataError(f"NEMOH file {path}: no frequency count on its first line")
    count = int(m.group(1))
    rows = [_numbers(line) for line in lines[1:]]
    if any(r is None for r in rows) or len(rows) != count * (n + 1):
        raise HydroDataError(f"NEMOH file {path}: expected {count} blocks of 1 + {n} numeric lines "
                             f"(for {n} DOFs), got {len(rows)} lines")
    omega = np.empty(count)
    matrices = np.empty((count, n, n))
    for k in range(count):
        block = rows[k * (n + 1):(k + 1) * (n + 1)]
        omega[k] = block[0][0]
        if any(len(r) != n for r in block[1:]):
            raise HydroDataError(f"NEMOH file {path}: frequency {omega[k]}: rows must have {n} values")
        matrices[k] = np.array(block[1:])
    return omega, matrices


def _zones(path: Path) -> list[tuple[str, np.ndarray]]:
    """(title, numeric table) of each zone of a Tecplot file."""
    try:
        lines = path.read_text(errors="replace").splitlines()
    except OSError as error:
        raise HydroDataError(f"cannot read NEMOH file {path}: {error}") from None
    zones: list[tuple[str, list[list[float]]]] = []
    for line in lines:
        if line.strip().lower().startswith("zone"):
            title = re.search(r't="([^"]*)"', line)
            zones.append((title.group(1) if title else line, []))
            continue
        values = _numbers(line)
        if values and zones:
            zones[-1][1].append(values)
    return [(title, np.array(rows)) for title, rows in zones if rows]


def _excitation(results: Path, n_forces: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, str]:
    """Frequencies, directions [rad] and (n_omega, n_dir, n_forces) complex excitation."""
    tec = results / "ExcitationForce.tec"
    fe = results / "Fe.dat"
    if tec.is_file():
        path, angle_scale = tec, 1.0
    elif fe.is_file():
        path, angle_scale = fe, math.pi / 180.0
    else:
        raise HydroDataError(f"NEMOH results {results}: neither ExcitationForce.tec nor Fe.dat")
    zones = [(t, table) for t, table in _zones(path) if "beta" in t.lower()]
    if not zones:
        raise HydroDataError(f"NEMOH file {path}: no excitation zone ('... beta = ... deg')")
    directions, tables = [], []
    for title, table in zones:
        m = re.search(r"beta\s*=\s*([-+0-9.eE]+)", title)
        directions.append(math.radians(float(m.group(1))))
        if table.shape[1] != 1 + 2 * n_forces:
            raise HydroDataError(f"NEMOH file {path}: zone {title!r} has {table.shape[1]} columns, "
                                 f"expected {1 + 2 * n_forces} for {n_forces} forces")
        tables.append(table)
    omega = tables[0][:, 0]
    excitation = np.empty((len(omega), len(tables), n_forces), dtype=complex)
    for d, table in enumerate(tables):
        if len(table) != len(omega) or not np.allclose(table[:, 0], omega):
            raise HydroDataError(f"NEMOH file {path}: zones with different frequencies")
        if path is tec:                                          # |F1| ang1 |F2| ang2 ...
            modulus, angle = table[:, 1::2], table[:, 2::2]
        else:                                                    # |F1| |F2| ... ang1 ang2 ...
            modulus, angle = table[:, 1:1 + n_forces], table[:, 1 + n_forces:]
        excitation[:, d] = modulus * np.exp(1j * angle * angle_scale)
    order = np.argsort(directions)
    return omega, np.array(directions)[order], excitation[:, order], str(path)


def _hydrostatics(case: Path, calculation: NemohCalculation, n: int):
    """Stiffness (n x n, pressure part about the reference points), volumes, centres of
    buoyancy; None where the files are missing."""
    n_bodies = len(calculation.bodies)
    volumes = np.full(n_bodies, np.nan)
    buoyancy = np.full((n_bodies, 3), np.nan)
    gravity_centres = np.full((n_bodies, 3), np.nan)
    for b in range(n_bodies):
        names = ["Hydrostatics.dat"] if n_bodies == 1 else [f"Hydrostatics_{b}.dat", f"Hydrostatics_{b + 1}.dat"]
        for name in names:
            path = case / "Mesh" / name
            if not path.is_file():
                path = case / "mesh" / name
            if path.is_file():
                text = path.read_text(errors="replace")
                number = r"([-+]?\d*\.?\d+(?:[eE][-+]?\d+)?)"
                for axis, letter in enumerate("XYZ"):
                    if m := re.search(rf"{letter}F\s*=\s*{number}\s*-\s*{letter}G\s*=\s*{number}", text):
                        buoyancy[b, axis], gravity_centres[b, axis] = float(m.group(1)), float(m.group(2))
                if m := re.search(rf"Displacement\s*=\s*{number}", text):
                    volumes[b] = float(m.group(1))
                break
    stiffness = None
    for candidate in (case / "Mechanics" / "Kh.dat", case / "Mesh" / "KH.dat", case / "mesh" / "KH.dat"):
        if candidate.is_file():
            table = np.loadtxt(candidate, ndmin=2)
            if table.shape == (n, n):
                stiffness = table
            elif table.shape == (6 * n_bodies, 6) and n_bodies > 1:
                stiffness = np.zeros((n, n))
                for b in range(n_bodies):
                    stiffness[6 * b:6 * b + 6, 6 * b:6 * b + 6] = table[6 * b:6 * b + 6]
            else:
                raise HydroDataError(f"NEMOH file {candidate}: shape {table.shape}, expected ({n}, {n})")
            break
    if stiffness is not None:
        for b, body in enumerate(calculation.bodies):
            block = slice(6 * b, 6 * b + 6)
            if np.any(np.isnan(gravity_centres[b])) or np.isnan(volumes[b]):
                warnings.warn(f"NEMOH case {case}: no Hydrostatics.dat for body {b + 1}; its "
                              f"stiffness is taken as about its reference point", HydroDataWarning, stacklevel=3)
                continue
            stiffness[block, block] = move_pressure_stiffness(
                stiffness[block, block], volumes[b], gravity_centres[b], body.reference_point,
                calculation.water_density, calculation.gravity)
    return (stiffness, None if np.any(np.isnan(volumes)) else volumes,
            None if np.any(np.isnan(buoyancy)) else buoyancy)


def _global_index(calculation: NemohCalculation, what: str) -> np.ndarray:
    """Flotilla DOF index (0..6B-1) of each NEMOH DOF (``what`` 'dofs') or force ('forces')."""
    return np.array([6 * b + k for b, body in enumerate(calculation.bodies) for k in getattr(body, what)],
                    dtype=int)


def read_nemoh(case: str | os.PathLike) -> HydroDatabase:
    """Read a NEMOH v3 case (the folder of ``Nemoh.cal``, or the file) into a HydroDatabase.

    Returns
    -------
    HydroDatabase
        Coefficients about each body's reference point (the point of its rotations in
        ``Nemoh.cal``), global axes, ``exp(-i omega t)``, excitation phases relative to the
        incident elevation at the global origin, hydrostatic stiffness of the pressure only.
        Bodies are named "1", "2", ...; the frequencies are those of the results files (a
        mismatch with ``Nemoh.cal`` is warned about).
    """
    case = Path(case)
    if case.is_file():
        case = case.parent
    calculation = read_nemoh_calculation(case / "Nemoh.cal")
    results = case / "results"
    n_bodies = len(calculation.bodies)
    n = 6 * n_bodies
    dofs = _global_index(calculation, "dofs")
    forces = _global_index(calculation, "forces")
    if len(set(dofs.tolist())) != len(dofs) or len(set(forces.tolist())) != len(forces):
        raise HydroDataError(f"NEMOH input file {calculation.path}: a DOF or force is listed twice")
    n_nemoh = len(dofs)
    if len(forces) != n_nemoh:
        raise HydroDataError(f"NEMOH input file {calculation.path}: {n_nemoh} DOFs but {len(forces)} forces")
    if n_nemoh < n:
        warnings.warn(f"NEMOH case {case}: only {n_nemoh} of {n} rigid modes computed; the others "
                      f"have zero coefficients", HydroDataWarning, stacklevel=2)
    omega_m, added = _read_matrices(results / "CM.dat", n_nemoh)
    omega_a, damping_raw = _read_matrices(results / "CA.dat", n_nemoh)
    if len(omega_m) != len(omega_a) or not np.allclose(omega_m, omega_a):
        raise HydroDataError(f"NEMOH results {results}: CM.dat and CA.dat have different frequencies")
    omega_x, directions, excitation_raw, excitation_file = _excitation(results, n_nemoh)
    if len(omega_x) != len(omega_m) or not np.allclose(omega_x, omega_m, rtol=1e-3):
        raise HydroDataError(f"NEMOH results {results}: {Path(excitation_file).name} and CM.dat have "
                             f"different frequencies")
    if calculation.frequency_count and calculation.frequency_count != len(omega_m):
        warnings.warn(f"NEMOH case {case}: Nemoh.cal asks for {calculation.frequency_count} "
                      f"frequencies but the results hold {len(omega_m)} "
                      f"({omega_m[0]:.4g}-{omega_m[-1]:.4g} rad/s); the results are used", HydroDataWarning, stacklevel=2)
    omega = omega_m
    added_mass = np.zeros((len(omega), n, n))
    damping = np.zeros((len(omega), n, n))
    # file rows are motions, columns forces; Flotilla's rows are forces
    added_mass[:, forces[:, None], dofs[None, :]] = np.transpose(added, (0, 2, 1))
    damping[:, forces[:, None], dofs[None, :]] = np.transpose(damping_raw, (0, 2, 1))
    excitation = np.zeros((len(omega), len(directions), n), dtype=complex)
    excitation[:, :, forces] = excitation_raw
    if np.any(calculation.measurement_point != 0.0):
        from ..waves.dispersion import wavenumber

        k = wavenumber(omega, calculation.water_depth, calculation.gravity)
        x, y = calculation.measurement_point
        excitation *= np.exp(1j * np.outer(k, x * np.cos(directions) + y * np.sin(directions)))[:, :, None]
    stiffness, volumes, buoyancy = _hydrostatics(case, calculation, n)
    return HydroDatabase(
        body_names=tuple(str(b + 1) for b in range(n_bodies)),
        omega=omega, directions=directions, added_mass=added_mass, radiation_damping=damping,
        excitation=excitation,
        reference_points=np.array([body.reference_point for body in calculation.bodies]),
        water_density=calculation.water_density, gravity=calculation.gravity,
        water_depth=calculation.water_depth, hydrostatic_stiffness=stiffness,
        displaced_volume=volumes, center_of_buoyancy=buoyancy, source=f"NEMOH {case}",
        metadata={"format": "NEMOH", "case": str(case), "excitation_file": excitation_file,
                  "measurement_point": calculation.measurement_point.tolist()})


def _qtf_file(case: Path, kind: str) -> Path:
    letter = "M" if kind == DIFFERENCE else "P"
    folder = case / "results" / "QTF"
    exact = folder / f"OUT_QTF{letter}_N.dat"
    if exact.is_file():
        return exact
    found = sorted(folder.glob(f"OUT_QTF{letter}_N*.dat"))
    if not found:
        raise HydroDataError(f"NEMOH case {case}: no {kind}-frequency QTF (results/QTF/"
                             f"OUT_QTF{letter}_N*.dat)")
    if len(found) > 1:
        raise HydroDataError(f"NEMOH case {case}: several {kind}-frequency QTF files "
                             f"{[p.name for p in found]}; give the file")
    return found[0]


def read_nemoh_qtf(source: str | os.PathLike, kind: str = DIFFERENCE) -> QuadraticTransferFunction:
    """Read a NEMOH v3 QTF: ``source`` the case folder (then ``kind`` picks
    ``OUT_QTFM_N*.dat`` or ``OUT_QTFP_N*.dat``) or the file itself (``QTFM``: difference,
    ``QTFP``: sum). ``Nemoh.cal`` (in the case folder, two levels above the file) gives rho, g,
    the bodies, the generalised forces and the reference points.

    Returns
    -------
    QuadraticTransferFunction, Flotilla's convention: ``(Re + i Im) rho g`` (no conjugation,
    see the module docstring) [N/m^2, N/m], moments about the bodies' reference points.
    """
    source = Path(source)
    if source.is_dir():
        case = source
        path = _qtf_file(case, kind)
    else:
        path = source
        case = source.parent.parent.parent
        name = source.name.upper()
        kind = DIFFERENCE if "QTFM" in name else SUM if "QTFP" in name else kind
    calculation = read_nemoh_calculation(case / "Nemoh.cal")
    forces = _global_index(calculation, "forces")
    try:
        table = np.loadtxt(path, skiprows=1, ndmin=2)
    except (OSError, ValueError) as error:
        raise HydroDataError(f"cannot read NEMOH QTF file {path}: {error}") from None
    if table.size == 0 or table.shape[1] != 9:
        raise HydroDataError(f"NEMOH QTF file {path}: expected 9 columns (w1 w2 beta1 beta2 DOF Mod "
                             f"Phase Re Im), got {table.shape}")
    index = table[:, 4].astype(int) - 1
    if np.any(index < 0) or np.any(index >= len(forces)):
        raise HydroDataError(f"NEMOH QTF file {path}: DOF numbers outside 1..{len(forces)}")
    frequency_type = calculation.qtf_frequency_type
    w1, w2 = table[:, 0], table[:, 1]
    if frequency_type == 2:
        w1, w2 = 2 * np.pi * w1, 2 * np.pi * w2
    elif frequency_type == 3:
        w1, w2 = 2 * np.pi / w1, 2 * np.pi / w2
    scale = calculation.water_density * calculation.gravity
    return qtf_from_entries(
        kind, w1, w2, np.deg2rad(table[:, 2]), np.deg2rad(table[:, 3]), forces[index],
        (table[:, 7] + 1j * table[:, 8]) * scale, n_bodies=len(calculation.bodies),
        reference_points=np.array([body.reference_point for body in calculation.bodies]),
        water_density=calculation.water_density, gravity=calculation.gravity, source=str(path),
        metadata={"format": "NEMOH", "file": str(path),
                  "frequency_type": _FREQUENCY_TYPES.get(frequency_type, str(frequency_type))})
