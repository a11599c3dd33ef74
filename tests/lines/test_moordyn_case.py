"""MoorDyn lines described in the case file (``moordyn: {line_types, lines}``): the MoorDyn
input Flotilla writes, its static line tensions against the elastic catenary of the same line,
and clear errors for bad descriptions."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from support.paths import optional_module
import yaml

optional_module("moordyn")

from flotilla.dynamics.equations import EquationsOfMotion  # noqa: E402
from flotilla.errors import CaseFileError  # noqa: E402
from flotilla.examples import example_path  # noqa: E402
from flotilla.lines.catenary import solve_catenary  # noqa: E402

from support.cases import build_model  # noqa: E402

EXAMPLE = yaml.safe_load(example_path("barge_spread_moordyn").read_text())


def barge(**moordyn_changes) -> dict:
    data = copy.deepcopy(EXAMPLE)
    data["moordyn"].update(moordyn_changes)
    return data


def test_case_lines_become_a_moordyn_input_with_fairleads_relative_to_the_cog():
    model = build_model(barge())
    coupling = model.moordyn
    assert coupling.line_names == ("chain1", "chain2", "chain3", "chain4")
    assert coupling.body_indices == (0,)
    text = coupling.input_text
    assert "Coupled" in text and "WtrDpth" in text
    rows = [line.split() for line in text.splitlines()]
    points = {int(r[0]): r for r in rows if len(r) == 9 and r[1] in ("Fixed", "Body1")}
    assert len(points) == 8
    cog = np.array(EXAMPLE["bodies"][0]["center_of_gravity"])
    for k, line in enumerate(EXAMPLE["moordyn"]["lines"]):
        anchor, fairlead = points[2 * k + 1], points[2 * k + 2]
        assert anchor[1] == "Fixed" and fairlead[1] == "Body1"
        np.testing.assert_allclose([float(v) for v in anchor[2:5]], line["anchor"], atol=1e-9)
        np.testing.assert_allclose([float(v) for v in fairlead[2:5]], np.array(line["fairlead"]) - cog, atol=1e-9)
    options = {r[1]: float(r[0]) for r in rows if len(r) == 2 and r[1] in ("rho", "g", "WtrDpth", "dtM")}
    assert options == {"rho": 1025.0, "g": 9.81, "WtrDpth": 30.0, "dtM": 0.002}


def test_static_tensions_match_the_elastic_catenary_of_the_same_line():
    """MoorDyn's lines after the example's 60 s settling (bodies held) against Flotilla's
    catenary (itself checked against MoorPy to 5e-8, tests/lines/test_catenary.py). MoorDyn
    reports the fairlead tension of its last segment, so the catenary is read half a segment
    below the fairlead. 2 %: the lumped-mass discretisation (20 segments) and the residual motion
    after settling (measured: 0.3 %)."""
    model = build_model(barge())
    equations = EquationsOfMotion(model)
    y0 = equations.initial_state()
    equations.start_mooring(y0)
    try:
        tensions = equations.line_tensions(y0)
        names = equations.line_names()
    finally:
        equations.close()
    assert names == ("chain1", "chain2", "chain3", "chain4")
    chain = EXAMPLE["moordyn"]["line_types"][0]
    rho, g = 1025.0, 9.81
    weight = (chain["mass_per_length"] - rho * math.pi / 4 * chain["diameter"] ** 2) * g
    for k, line in enumerate(EXAMPLE["moordyn"]["lines"]):
        anchor, fairlead = np.array(line["anchor"]), np.array(line["fairlead"])
        span = math.hypot(*(fairlead - anchor)[:2])
        solution = solve_catenary(span, fairlead[2] - anchor[2], line["length"], weight, chain["ea"])
        h, v = solution.horizontal_force, solution.vertical_force
        dl = line["length"] / line["segments"]
        assert tensions[k, 0] == pytest.approx(math.hypot(h, v - weight * dl / 2), rel=0.02)
        assert tensions[k, 1] == pytest.approx(h, rel=0.02)      # grounded anchor end, no friction


@pytest.mark.parametrize("change, field, message", [
    ({"lines": [dict(EXAMPLE["moordyn"]["lines"][0], body="ship")]}, "moordyn.lines[0].body", "unknown body"),
    ({"lines": [dict(EXAMPLE["moordyn"]["lines"][0], anchor=[0.0, 300.0, -40.0])]}, "moordyn.lines[0].anchor",
     "below the seabed"),
    ({"lines": [dict(EXAMPLE["moordyn"]["lines"][0], length=100.0)]}, "moordyn.lines[0].length",
     "less than half"),
    ({"options": {"dtM": 0.002, "nonsense": 1.0}}, "moordyn", "unknown MoorDyn option"),
])
def test_bad_case_lines_name_the_field(change, field, message):
    with pytest.raises(CaseFileError) as info:
        build_model(barge(**change))
    assert field in str(info.value) and message in str(info.value)


@pytest.mark.parametrize("change, message", [
    ({"input_file": "data/cuboid_moordyn.dat"}, "either 'input_file'"),
    ({"line_types": None}, "'lines' need 'line_types'"),
    ({"lines": [dict(EXAMPLE["moordyn"]["lines"][0], type="wire")]}, "unknown line type 'wire'"),
    ({"bodies": ["barge"]}, "'bodies' is for 'input_file' only"),
])
def test_inconsistent_moordyn_sections_are_schema_errors(change, message):
    with pytest.raises(CaseFileError) as info:
        build_model(barge(**change))
    assert message in str(info.value)


def test_infinite_depth_is_refused_for_case_lines():
    """(A database check would also refuse this case; the MoorDyn section is checked alone.)"""
    from pathlib import Path
    from flotilla.case.load import LoadedCase, validate_case_data
    from flotilla.model.moordyn_case import compile_moordyn
    data = barge()
    data["environment"]["water_depth"] = "infinite"
    loaded = LoadedCase(validate_case_data(data, "<test>"), Path("."), "", "<test>")
    with pytest.raises(CaseFileError, match="environment.water_depth.*finite water depth"):
        compile_moordyn(loaded, ["barge"])
