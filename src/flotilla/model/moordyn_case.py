"""The case file's ``moordyn`` section compiled into a :class:`~.model.MoorDynCoupling`.

Either the user's MoorDyn v2 input file (read as text; its coupled bodies are the case's
``moordyn.bodies``) or lines described in the case, which become a MoorDyn input written by
:func:`flotilla.lines.moordyn_input.moordyn_input_text`: one ``Coupled`` MoorDyn body per
Flotilla body that lines attach to (in case order, reference point at the CoG, so fairleads are
given in body axes relative to the CoG), one fixed point per anchor, one coupled point per
fairlead, lines numbered in case order; water density, gravity and depth from ``environment``.

A current (``environment.current``) reaches the lines through MoorDyn's own steady current
input (``Currents 1`` and a ``current_profile.txt`` beside the input, velocities at the profile's
depths from the surface to the seabed), so MoorDyn applies its Morison drag to the lines' motion
relative to it. A user's input file gets the option added to its OPTIONS section; one that sets
``Currents`` itself is refused.
"""

from __future__ import annotations

import math

import numpy as np

from ..case.load import LoadedCase, body_index
from ..errors import CaseFileError
from ..lines.moordyn_input import moordyn_input_text
from .flow_case import current_speed_factor
from .model import MoorDynCoupling

CURRENT_FILE = "current_profile.txt"
"""MoorDyn-C reads its steady current (``Currents 1``) from this file beside the input."""


def current_profile_text(current, depth: float) -> str:
    """MoorDyn's ``current_profile.txt`` for ``current`` (``case.schema.Current``): three header
    lines, then rows ``z ux uy uz`` [m, m/s] at the profile's depths, the surface and the seabed
    (MoorDyn interpolates linearly between rows and holds the end rows beyond them, as Flotilla's
    profile does)."""
    z = {0.0, -float(depth)}
    if current.profile:
        z.update(float(row[0]) for row in current.profile if row[0] >= -depth)
    zs = np.array(sorted(z))
    speed = current.speed * current_speed_factor(current, zs)
    d = math.radians(current.direction)
    rows = ["--------------------- MoorDyn steady currents File (written by Flotilla) ---------------------",
            "Tabulated file with the water currents components",
            "z (m), ux (m/s), uy (m/s), uz (m/s)"]
    rows += [f"{zi:.10g} {u * math.cos(d):.10g} {u * math.sin(d):.10g} 0" for zi, u in zip(zs, speed)]
    return "\n".join(rows) + "\n"


def _with_current(text: str, loaded: LoadedCase, field: str) -> tuple[str, tuple[tuple[str, str], ...]]:
    """The input text with ``Currents 1`` in its OPTIONS and the profile file, when the case has a
    current (else unchanged)."""
    env = loaded.case.environment
    current = env.current
    if current is None or current.speed == 0.0:
        return text, ()
    lines = text.splitlines()
    header = next((k for k, line in enumerate(lines) if "OPTIONS" in line.upper() and "---" in line), None)
    if header is None:
        raise CaseFileError(field, "the MoorDyn input has no OPTIONS section to switch its current on "
                            "(environment.current)", show_value=False)
    end = next((k for k in range(header + 1, len(lines)) if "---" in lines[k]), len(lines))
    for line in lines[header + 1:end]:
        words = line.split()
        if len(words) >= 2 and words[1].lower() == "currents":
            raise CaseFileError(field, "the MoorDyn input sets 'Currents' itself; with environment.current "
                                "Flotilla writes MoorDyn's current (remove one of them)", show_value=False)
    lines.insert(header + 1, "1  Currents")
    return "\n".join(lines) + "\n", ((CURRENT_FILE, current_profile_text(current, env.depth)),)


def compile_moordyn(loaded: LoadedCase, names: list[str]) -> MoorDynCoupling | None:
    """The MoorDyn coupling of a case, or None when it has no ``moordyn`` section."""
    settings = loaded.case.moordyn
    if settings is None:
        return None
    if settings.input_file is not None:
        return _from_file(loaded, names)
    return _from_lines(loaded, names)


def _from_file(loaded: LoadedCase, names: list[str]) -> MoorDynCoupling:
    settings = loaded.case.moordyn
    path = loaded.resolve(settings.input_file)
    if not path.is_file():
        raise CaseFileError("moordyn.input_file", f"MoorDyn input file {str(path)!r} does not exist",
                            show_value=False)
    bodies = settings.bodies if settings.bodies is not None else [b.name for b in loaded.case.bodies if not b.dry]
    indices = tuple(body_index(names, name, f"moordyn.bodies[{k}]") for k, name in enumerate(bodies))
    if loaded.case.environment.current is not None and loaded.case.environment.water_depth == "infinite":
        raise CaseFileError("environment.water_depth", "a current on MoorDyn lines needs a finite water depth [m]",
                            show_value=False)
    text, extra = _with_current(path.read_text(errors="replace"), loaded, "moordyn.input_file")
    return MoorDynCoupling(text, path.name, indices, float(settings.coupling_interval),
                           settle_time=float(settings.settle_time), extra_files=extra)


def _from_lines(loaded: LoadedCase, names: list[str]) -> MoorDynCoupling:
    case = loaded.case
    settings = case.moordyn
    env = case.environment
    if env.water_depth == "infinite":
        raise CaseFileError("environment.water_depth", "MoorDyn lines need a finite water depth [m]; got 'infinite'",
                            show_value=False)
    depth = float(env.water_depth)
    cog = {b.name: np.array(b.center_of_gravity, dtype=float) for b in case.bodies}
    for k, line in enumerate(settings.lines):
        body_index(names, line.body, f"moordyn.lines[{k}].body")
        if line.anchor[2] < -depth - 1e-9 * depth:
            raise CaseFileError(f"moordyn.lines[{k}].anchor", f"z = {line.anchor[2]:g} m is below the seabed "
                                f"(water depth {depth:g} m)", show_value=False)
        reach = math.dist(line.anchor, line.fairlead)
        if line.length < 0.5 * reach:
            raise CaseFileError(f"moordyn.lines[{k}].length", f"{line.length:g} m is less than half the "
                                f"anchor-fairlead distance ({reach:.1f} m): the line would be stretched by more "
                                "than 100 %", show_value=False)
    coupled = [n for n in names if any(line.body == n for line in settings.lines)]
    points, lines = [], []
    for k, line in enumerate(settings.lines):
        fairlead = np.array(line.fairlead, dtype=float) - cog[line.body]
        points.append({"id": 2 * k + 1, "type": "fixed", "position": tuple(line.anchor)})
        points.append({"id": 2 * k + 2, "type": "coupled", "position": tuple(fairlead),
                       "body": coupled.index(line.body) + 1})
        lines.append({"id": k + 1, "type": line.type, "point_a": 2 * k + 1, "point_b": 2 * k + 2,
                      "length": line.length, "segments": line.segments})
    options = {"rho": env.water_density, "g": env.gravity, **settings.options}
    try:
        text = moordyn_input_text(water_depth=depth, line_types=[t.model_dump() for t in settings.line_types],
                                  points=points, lines=lines, options=options, coupled_bodies=coupled,
                                  title=f"Written by Flotilla for case {case.name!r}"[:200].replace("---", "-"))
    except ValueError as exc:
        raise CaseFileError("moordyn", str(exc), show_value=False) from None
    text, extra = _with_current(text, loaded, "moordyn")
    return MoorDynCoupling(text, "mooring.dat", tuple(names.index(n) for n in coupled),
                           float(settings.coupling_interval), tuple(line.name for line in settings.lines),
                           float(settings.settle_time), extra_files=extra)
