"""Physically absurd magnitudes in a valid case, refused or warned before any run.

The schema checks each number on its own (a mass > 0, a finite position); this module checks
them against each other and against the size of the body they belong to, so that a centre of
gravity 1e30 m away or a radius of gyration of 1e30 m is named as the field it is, not found
later as "the joints over-constrain the bodies" or "the state is no longer finite" at t = 0.

The size of a body, ``L`` [m], is the largest of what is known about it: the extent of its
``geometry`` (box: largest of length, beam, draft; cylinder: largest of diameter, draft) and,
for a body of the hydrodynamic database, the cube root of its displaced volume and the square
root of its waterplane area ``C33 / (rho g)``. A body with none of these (a dry body without
geometry) is checked against the absolute limits only. The thresholds are module constants,
documented in ``docs/case_file.md`` ("Plausibility checks"); an error is a
:class:`~flotilla.errors.CaseFileError` naming the field, a warning a
:class:`~flotilla.errors.PlausibilityWarning`.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from ..errors import CaseFileError, HydroDataError, HydroDataWarning, PlausibilityWarning

POSITION_LIMIT = 1.0e8
"""Largest coordinate [m] of a centre of gravity (beyond the Earth's circumference)."""

RADIUS_LIMIT = 1.0e6
"""Largest radius of gyration [m] of any body, whatever its size."""

OFFSET_WARNING = 1.0
OFFSET_ERROR = 10.0
"""Distance of the centre of gravity from the body's centre (the centre of buoyancy of the
database, else the middle of the geometry's wet part), in body sizes L, warned about / refused."""

RADIUS_WARNING = 5.0
RADIUS_ERROR = 100.0
"""Radius of gyration in body sizes L warned about / refused (a box's is at most 0.41 L)."""

RADIUS_SMALL_WARNING = 1.0e-3
"""Radius of gyration in body sizes L below which a warning is given (a stiff rotation)."""

MASS_RATIO_ERROR = 10.0
"""Ratio of a floating body's mass to its displaced mass rho V (or its inverse) that is refused:
an order of magnitude, as a mass in tonnes given as kilograms (the warning above 2 % is
``model.compile.MASS_MISMATCH_WARNING``)."""

OUTPUT_SIZE_WARNING = 1.0e9
OUTPUT_SIZE_ERROR = 16.0e9
"""Estimated size [bytes] of a run's outputs held in memory, warned about / refused: every
output for a run that keeps them in memory, the window of outputs of a run whose results
stream to a file (:func:`check_held_outputs`)."""


def _geometry_size(body) -> tuple[float | None, np.ndarray | None]:
    """(size [m], centre of the wet part, global at rest [m]) of the body's geometry, or Nones."""
    geometry = body.geometry
    if geometry is None or geometry.kind == "mesh":
        return None, None
    p = geometry.parameters
    if geometry.kind == "box":
        size = max(p.length, p.beam, p.draft)
    else:
        size = max(2.0 * p.radius, p.draft)
    x, y = p.center if p.center is not None else body.center_of_gravity[:2]
    return float(size), np.array([x, y, -0.5 * p.draft])


def body_sizes(case, db, wet: list[int]) -> list[tuple[float | None, np.ndarray | None]]:
    """Per body of ``case``: (size L [m], centre [m] global at rest) or None where unknown.

    ``db``: the database of the wet bodies ``wet`` (case indices), moved to their centres of
    gravity (``model.compile``), or None."""
    rho, g = case.environment.water_density, case.environment.gravity
    sizes = []
    for i, body in enumerate(case.bodies):
        size, centre = _geometry_size(body)
        candidates = [] if size is None else [size]
        if db is not None and i in wet:
            k = wet.index(i)
            if db.displaced_volume is not None and db.displaced_volume[k] > 0:
                candidates.append(float(db.displaced_volume[k]) ** (1.0 / 3.0))
            if db.hydrostatic_stiffness is not None:
                area = float(db.hydrostatic_stiffness[6 * k + 2, 6 * k + 2]) / (rho * g)
                if area > 0:
                    candidates.append(math.sqrt(area))
            if db.center_of_buoyancy is not None and np.all(np.isfinite(db.center_of_buoyancy[k])):
                centre = np.asarray(db.center_of_buoyancy[k], dtype=float)
        sizes.append((max(candidates) if candidates else None, centre))
    return sizes


def _radii(body) -> tuple[np.ndarray, str]:
    """The radii of gyration [m] about the body's axes and the field they come from."""
    if body.radii_of_gyration is not None:
        return np.asarray(body.radii_of_gyration, dtype=float), "radii_of_gyration"
    diagonal = np.diag(np.asarray(body.inertia, dtype=float))
    return np.sqrt(np.clip(diagonal, 0.0, None) / body.mass), "inertia"


def check_bodies(case, db, wet: list[int]) -> None:
    """Refuse (CaseFileError) or warn (PlausibilityWarning) about absurd centres of gravity,
    radii of gyration and masses, naming the field (``bodies[i].center_of_gravity``...)."""
    rho = case.environment.water_density
    for i, (body, (size, centre)) in enumerate(zip(case.bodies, body_sizes(case, db, wet))):
        field = f"bodies[{i}]"
        cog = np.asarray(body.center_of_gravity, dtype=float)
        if np.max(np.abs(cog)) > POSITION_LIMIT:
            raise CaseFileError(f"{field}.center_of_gravity", f"a coordinate beyond {POSITION_LIMIT:.0e} m is "
                                "not a position on the Earth", body.center_of_gravity)
        radii, key = _radii(body)
        if np.max(radii) > RADIUS_LIMIT:
            raise CaseFileError(f"{field}.{key}", f"a radius of gyration of {np.max(radii):.3g} m is beyond "
                                f"{RADIUS_LIMIT:.0e} m, larger than any structure", show_value=False)
        if size is not None:
            _check_against_size(field, key, body, cog, radii, size, centre)
        if db is not None and i in wet and not body.fixed and db.displaced_volume is not None:
            displaced = rho * float(db.displaced_volume[wet.index(i)])
            ratio = body.mass / displaced if displaced > 0 else math.inf
            if not 1.0 / MASS_RATIO_ERROR <= ratio <= MASS_RATIO_ERROR:
                raise CaseFileError(f"{field}.mass", f"{body.mass:.6g} kg is {ratio:.3g} times the displaced mass "
                                    f"rho V = {displaced:.6g} kg of the database's body (more than "
                                    f"{MASS_RATIO_ERROR:g} times off: the unit?)", show_value=False)


def _check_against_size(field: str, key: str, body, cog: np.ndarray, radii: np.ndarray, size: float,
                        centre: np.ndarray | None) -> None:
    """The checks of :func:`check_bodies` that need the body's size ``size`` [m]."""
    if centre is not None:
        offset = float(np.linalg.norm(cog - centre))
        where = (f"{offset:.3g} m from the body's centre at {np.round(centre, 3).tolist()} "
                 f"(its size is {size:.3g} m)")
        if offset > OFFSET_ERROR * size:
            raise CaseFileError(f"{field}.center_of_gravity", f"is {where}: more than {OFFSET_ERROR:g} sizes away, "
                                "outside the body", body.center_of_gravity)
        if offset > OFFSET_WARNING * size:
            warnings.warn(f"{field}.center_of_gravity: {body.center_of_gravity} is {where}, more than "
                          f"{OFFSET_WARNING:g} size away", PlausibilityWarning, stacklevel=3)
    largest, smallest = float(np.max(radii)), float(np.min(radii))
    if largest > RADIUS_ERROR * size:
        raise CaseFileError(f"{field}.{key}", f"a radius of gyration of {largest:.3g} m is more than "
                            f"{RADIUS_ERROR:g} times the body's size {size:.3g} m", show_value=False)
    if largest > RADIUS_WARNING * size:
        warnings.warn(f"{field}.{key}: a radius of gyration of {largest:.3g} m is more than {RADIUS_WARNING:g} "
                      f"times the body's size {size:.3g} m", PlausibilityWarning, stacklevel=3)
    if smallest < RADIUS_SMALL_WARNING * size:
        warnings.warn(f"{field}.{key}: a radius of gyration of {smallest:.3g} m is less than "
                      f"{RADIUS_SMALL_WARNING:g} times the body's size {size:.3g} m (a stiff rotation: "
                      "tiny steps)", PlausibilityWarning, stacklevel=3)


def output_bytes(n_outputs: int, n_bodies: int, n_sources: int, n_connections: int, n_lines: int,
                 n_joints: int, n_fenders: int, n_radiation_states: int = 0) -> int:
    """Bytes of the arrays a run holds for its outputs (float64): the state (13 per body and the
    radiation states), motion and velocity (12 per body), the force breakdown
    (6 per body and source), connection, line, joint and fender records."""
    per_output = (13 * n_bodies + n_radiation_states + 12 * n_bodies + 6 * n_bodies * n_sources
                  + n_connections + 2 * n_lines + 8 * n_joints + 2 * n_fenders + 2)
    return 8 * int(n_outputs) * int(per_output)


def check_held_outputs(model, rows: int | None) -> None:
    """Warn about / refuse a run of ``model`` (a :class:`~flotilla.model.model.Model`) whose
    outputs held in memory would not fit, naming ``simulation.output_interval``: every output
    when ``rows`` is None (the results kept in memory, ``simulate`` without ``output``), else
    the ``rows`` outputs of the window a streamed run holds (``flotilla run``, ``simulate(...,
    output=path)``), whatever the duration. The engines call it before the run."""
    from ..dynamics.registry import N_SOURCES
    sim = model.settings
    n_outputs = int(math.floor(sim.duration / sim.output_interval + 1e-9)) + 1
    n_lines = model.catenaries.count + model.hawsers.count
    if model.moordyn is not None:
        n_lines += len(model.moordyn.line_names or ())
    held = n_outputs if rows is None else min(n_outputs, int(rows))
    size = output_bytes(held, model.n_bodies, N_SOURCES, model.springs.count, n_lines, model.joints.count,
                        model.fenders.count, int(model.radiation.n_states))
    if rows is None:
        what = (f"{n_outputs} outputs of {model.n_bodies} bodies held in memory until the run ends take about "
                f"{size / 1e9:.3g} GB")
        advice = ("write them to a file while the run goes (simulate(model, output=path), as 'flotilla run' "
                  "does), lengthen the interval or split the run")
    else:
        what = (f"the window of {held} outputs of {model.n_bodies} bodies a streamed run holds takes about "
                f"{size / 1e9:.3g} GB")
        advice = "lengthen the interval"
    if size > OUTPUT_SIZE_ERROR:
        raise CaseFileError("simulation.output_interval", f"{sim.output_interval} s: {what} (more than "
                            f"{OUTPUT_SIZE_ERROR / 1e9:g} GB); {advice}", show_value=False)
    if size > OUTPUT_SIZE_WARNING:
        warnings.warn(f"simulation.output_interval: {sim.output_interval} s: {what} (more than "
                      f"{OUTPUT_SIZE_WARNING / 1e9:g} GB); {advice}", PlausibilityWarning, stacklevel=3)


KERNEL_SAMPLES_LIMIT = 200_000
"""Most samples of the radiation kernels (the longer of the cut-off time and the automatic
search's 300 s, over ``kernel_time_step``; 6,000 by default): beyond, their tables take minutes
and gigabytes to compute."""


def check_kernel_samples(case) -> None:
    """Refuse a radiation-kernel grid too fine or too long to compute, naming the field."""
    from .compile import MAX_CUTOFF_TIME
    hydro = case.hydrodynamics
    if hydro is None or all(b.dry for b in case.bodies):
        return
    cutoff = max(MAX_CUTOFF_TIME, hydro.radiation_cutoff_time or 0.0)
    samples = cutoff / hydro.kernel_time_step
    if samples <= KERNEL_SAMPLES_LIMIT:
        return
    long_cutoff = hydro.radiation_cutoff_time is not None and hydro.radiation_cutoff_time > MAX_CUTOFF_TIME
    field = "hydrodynamics.radiation_cutoff_time" if long_cutoff else "hydrodynamics.kernel_time_step"
    raise CaseFileError(field, f"{cutoff:.6g} s of radiation kernels at {hydro.kernel_time_step:.6g} s are "
                        f"{samples:.3g} samples, more than {KERNEL_SAMPLES_LIMIT:,}", show_value=False)


ASYMMETRY_WARNING = 0.05
ASYMMETRY_ERROR = 0.5
"""Largest ``|A_ij - A_ji|`` of the added mass or radiation damping over all frequencies, as a
share of the largest ``|A_ij|``, that is warned about / refused (BEM databases: below 0.5 %;
beyond half the largest value the matrix is not a radiation result: a transposed or misread
file, or the coupling of the wrong modes)."""

DATABASE_ARRAYS = ("added_mass", "radiation_damping", "excitation", "added_mass_infinite", "added_mass_zero",
                   "hydrostatic_stiffness", "displaced_volume", "center_of_buoyancy", "reference_points")


def _dof_name(db, index: int) -> str:
    """``body.dof`` of row ``index`` of the database's 6B matrices."""
    from ..conventions import DOF_NAMES
    return f"{db.body_names[index // 6]}.{DOF_NAMES[index % 6]}"


def check_database(db, file: str | None = None) -> None:
    """Refuse a database with non-finite values (HydroDataError naming the file, the variable
    and where) or an added mass or damping far from symmetric (above :data:`ASYMMETRY_ERROR`);
    warn about a smaller asymmetry (HydroDataWarning naming the file, the variable, the entry
    and the frequency). ``file``: the database's path as the case gives it, named in the
    messages with the database's own description. (A negative diagonal damping is warned about
    by the compiler, ``model.compile``.)"""
    if db is None:
        return
    label = f"{file} ({db.source})" if file else db.source
    for name in DATABASE_ARRAYS:
        values = getattr(db, name)
        if values is None:
            continue
        bad = ~np.isfinite(np.asarray(values))
        if bad.any():
            where = tuple(int(k) for k in np.argwhere(bad)[0])
            at = f" at omega = {db.omega[where[0]]:.6g} rad/s" if name in DATABASE_ARRAYS[:3] else ""
            raise HydroDataError(f"hydrodynamic database {label}: {name} has {int(bad.sum())} non-finite "
                                 f"values (the first at index {list(where)}{at})")
    for name in ("added_mass", "radiation_damping"):
        values = np.asarray(getattr(db, name))
        scale = float(np.max(np.abs(values)))
        difference = np.abs(values - np.swapaxes(values, -1, -2))
        asymmetry = float(np.max(difference)) / scale if scale > 0 else 0.0
        if asymmetry <= ASYMMETRY_WARNING:
            continue
        k, i, j = (int(n) for n in np.unravel_index(np.argmax(difference), difference.shape))
        text = (f"hydrodynamic database {label}: {name} is not symmetric: |A_ij - A_ji| reaches "
                f"{100 * asymmetry:.3g} % of its largest value at omega = {db.omega[k]:.6g} rad/s between "
                f"{_dof_name(db, i)} and {_dof_name(db, j)} ({values[k, i, j]:.6g} and {values[k, j, i]:.6g})")
        if asymmetry > ASYMMETRY_ERROR:
            raise HydroDataError(f"{text}; expected a symmetric matrix (within {100 * ASYMMETRY_ERROR:g} %)")
        warnings.warn(f"{text} (> {100 * ASYMMETRY_WARNING:g} %)", HydroDataWarning, stacklevel=3)


def check_case(case, db, wet: list[int]) -> None:
    """The plausibility checks of this module made when a case is compiled (:func:`check_database`,
    :func:`check_bodies`, :func:`check_kernel_samples`); the outputs' memory is checked when the
    run starts, which knows whether they stream (:func:`check_held_outputs`)."""
    hydro = case.hydrodynamics
    check_database(db, next((getattr(hydro, key) for key in ("database", "wamit", "nemoh")
                             if hydro is not None and getattr(hydro, key, None) is not None), None))
    check_bodies(case, db, wet)
    check_kernel_samples(case)
