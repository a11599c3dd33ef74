"""The case file's ``moordyn`` section compiled into a :class:`~.model.MoorDynCoupling`.

Either the user's MoorDyn v2 input file (read as text; its coupled bodies are the case's
``moordyn.bodies``) or lines described in the case, which become a MoorDyn input written by
:func:`flotilla.lines.moordyn_input.moordyn_input_text`: one ``Coupled`` MoorDyn body per
Flotilla body that lines attach to (in case order, reference point at the CoG, so fairleads are
given in body axes relative to the CoG), one fixed point per anchor, one coupled point per
fairlead, lines numbered in case order; water density, gravity and depth from ``environment``.
"""

from __future__ import annotations

import math

import numpy as np

from ..case.load import LoadedCase, body_index
from ..errors import CaseFileError
from ..lines.moordyn_input import moordyn_input_text
from .model import MoorDynCoupling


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
    return MoorDynCoupling(path.read_text(errors="replace"), path.name, indices,
                           float(settings.coupling_interval), settle_time=float(settings.settle_time))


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
    return MoorDynCoupling(text, "mooring.dat", tuple(names.index(n) for n in coupled),
                           float(settings.coupling_interval), tuple(line.name for line in settings.lines),
                           float(settings.settle_time))
