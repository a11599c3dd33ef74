"""The case-file schema: the documented examples validate, and every error names its YAML path
(``waves.frequency``, ``connections[0].stiffness``, ``bodies[1].geometry.box.draft``)."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import pytest
import yaml

from flotilla.case import Case, load_case
from flotilla.case.load import validate_case_data
from flotilla.case.schema import (BEMSettings, RegularWave, SpectrumWave, SpringConnection, StillWater)
from flotilla.errors import CaseFileError, FlotillaError

MINIMAL = """\
name: tc1
environment: {water_depth: 175.0, water_density: 1000.0, gravity: 9.81}
hydrodynamics:
  database: hydro.nc
bodies:
  - name: body1
    hydrodynamics_name: body1
    geometry: {box: {length: 45.0, beam: 45.0, draft: 8.96}}
    mass: 18.19e6
    center_of_gravity: [0.0, 0.0, 2.87]
    radii_of_gyration: [14.91, 15.96, 17.64]
    additional_damping: {linear: [0, 0, 0, 0, 0, 0]}
connections:
  - {type: spring, name: spring1, body: body1, point: [22.5, 22.5, 1.4], anchor: [155.8, 147.7, 1.4],
     stiffness: 13115.0, pretension: 3750.0}
waves: {type: regular, amplitude: 0.9443, frequency: 0.415, direction: 180.0}
simulation: {duration: 600.0, output_interval: 0.25, ramp_duration: 60.0, integrator: rkv65,
             rtol: 1.0e-6, atol: 1.0e-8}
"""


def load_text(text: str, tmp_path: Path | None = None):
    return load_case(text, base_directory=tmp_path or Path("."))


def minimal_data() -> dict:
    return yaml.safe_load(MINIMAL)


def error_of(data: dict) -> CaseFileError:
    with pytest.raises(CaseFileError) as info:
        validate_case_data(data, "case.yaml")
    assert isinstance(info.value, FlotillaError)
    return info.value


# -- valid cases ------------------------------------------------------------------------------------
def test_minimal_case_validates_as_written(tmp_path):
    loaded = load_text(MINIMAL, tmp_path)
    case = loaded.case
    assert loaded.text == MINIMAL
    assert case.name == "tc1"
    assert case.environment.depth == 175.0
    assert case.environment.water_density == 1000.0 and case.environment.gravity == 9.81
    assert case.hydrodynamics.database == "hydro.nc"
    assert loaded.resolve(case.hydrodynamics.database) == tmp_path / "hydro.nc"
    body = case.bodies[0]
    assert body.name == "body1" and body.hydrodynamics_name == "body1"
    assert body.mass == 18.19e6
    assert body.geometry.kind == "box"
    assert (body.geometry.parameters.length, body.geometry.parameters.draft) == (45.0, 8.96)
    assert body.center_of_gravity == [0.0, 0.0, 2.87]
    assert body.radii_of_gyration == [14.91, 15.96, 17.64]
    assert body.additional_damping.linear == [0.0] * 6
    assert body.dry is False and body.inertia is None
    spring = case.connections[0]
    assert isinstance(spring, SpringConnection)
    assert (spring.stiffness, spring.pretension, spring.anchor) == (13115.0, 3750.0, [155.8, 147.7, 1.4])
    assert isinstance(case.waves, RegularWave)
    assert case.waves.omega == 0.415 and case.waves.direction == 180.0
    sim = case.simulation
    assert (sim.duration, sim.output_interval, sim.ramp_duration, sim.integrator, sim.rtol, sim.atol) == \
        (600.0, 0.25, 60.0, "rkv65", 1e-6, 1e-8)


def test_minimal_case_validates_with_plain_pyyaml_too():
    """PyYAML reads ``18.19e6`` as a string; the schema still takes it as the number."""
    data = minimal_data()
    assert Case.model_validate(data).bodies[0].mass == 18.19e6


def test_exponent_without_dot_or_sign_is_read_as_a_number(tmp_path):
    text = MINIMAL.replace("mass: 18.19e6", "mass: -1e6")
    with pytest.raises(CaseFileError) as info:
        load_text(text, tmp_path)
    assert "bodies[0].mass" in str(info.value)
    assert "(got -1000000.0)" in str(info.value)          # a number, not the string '-1e6'


def test_infinite_water_depth(tmp_path):
    case = load_text(MINIMAL.replace("water_depth: 175.0", "water_depth: infinite"), tmp_path).case
    assert case.environment.water_depth == "infinite"
    assert math.isinf(case.environment.depth)


def test_wamit_source(tmp_path):
    case = load_text(MINIMAL.replace("database: hydro.nc", "wamit: path/prefix"), tmp_path).case
    assert case.hydrodynamics.wamit == "path/prefix" and case.hydrodynamics.database is None


def test_bem_source(tmp_path):
    text = MINIMAL.replace("database: hydro.nc", "bem: {frequencies: {start: 0.05, stop: 2.0, count: 40}, "
                                                 "directions: [180, 155, 135], panel_size: 2.0}")
    hydro = load_text(text, tmp_path).case.hydrodynamics
    assert isinstance(hydro.bem, BEMSettings) and hydro.database is None
    assert (hydro.bem.frequencies.start, hydro.bem.frequencies.stop, hydro.bem.frequencies.count) == (0.05, 2.0, 40)
    assert hydro.bem.directions == [180.0, 155.0, 135.0]
    assert hydro.bem.panel_size == 2.0


def test_jonswap_waves(tmp_path):
    text = MINIMAL.replace("waves: {type: regular, amplitude: 0.9443, frequency: 0.415, direction: 180.0}",
                           "waves: {type: jonswap, hs: 2.5, tp: 10.0, gamma: 3.3, direction: 180.0, seed: 1}")
    waves = load_text(text, tmp_path).case.waves
    assert isinstance(waves, SpectrumWave)
    assert (waves.type, waves.hs, waves.tp, waves.gamma, waves.direction, waves.seed) == \
        ("jonswap", 2.5, 10.0, 3.3, 180.0, 1)


def test_regular_wave_given_by_period():
    data = minimal_data()
    data["waves"] = {"type": "regular", "amplitude": 1.0, "period": 10.0}
    waves = Case.model_validate(data).waves
    assert waves.omega == pytest.approx(2 * math.pi / 10.0)


def test_defaults():
    data = minimal_data()
    for key in ("environment", "waves", "connections", "name"):
        del data[key]
    case = Case.model_validate(data)
    assert isinstance(case.waves, StillWater)
    assert case.connections == []
    assert math.isinf(case.environment.depth) and case.environment.water_density == 1025.0
    assert case.hydrodynamics.interaction is True


def test_the_tc_examples_validate():
    """The tc1..tc6 examples are valid cases (every example: tests/cli/test_cli.py)."""
    from flotilla.examples import example_path
    for k in range(1, 7):
        assert load_case(example_path(f"tc{k}")).case.name == f"tc{k}"


# -- errors name their YAML path ------------------------------------------------------------------
def test_error_path_waves_frequency():
    data = minimal_data()
    data["waves"]["frequency"] = -0.415
    error = error_of(data)
    assert error.path == "waves.frequency"
    assert "waves.frequency: " in str(error) and "-0.415" in str(error) and "greater than 0" in str(error)
    assert "regular" not in error.path


def test_error_path_connection_stiffness():
    data = minimal_data()
    data["connections"][0]["stiffness"] = -13115.0
    error = error_of(data)
    assert error.path == "connections[0].stiffness"
    assert "connections[0].stiffness: " in str(error) and "-13115.0" in str(error)
    assert "spring" not in error.path


def test_error_path_second_body_box_draft():
    data = minimal_data()
    second = copy.deepcopy(data["bodies"][0])
    second["name"] = "body2"
    second["geometry"]["box"]["draft"] = -8.96
    data["bodies"].append(second)
    error = error_of(data)
    assert error.path == "bodies[1].geometry.box.draft"
    assert "bodies[1].geometry.box.draft: " in str(error) and "-8.96" in str(error)


@pytest.mark.parametrize("location, expected_path", [
    (("bodies", 0, "mass"), "bodies[0].mass"),
    (("connections", 0, "stiffness"), "connections[0].stiffness"),
    (("bodies", 0, "geometry", "box", "draft"), "bodies[0].geometry.box.draft"),
    (("simulation", "duration"), "simulation.duration"),
    (("bodies",), "bodies"),
    (("waves", "amplitude"), "waves.amplitude"),
])
def test_missing_key_is_named(location, expected_path):
    data = minimal_data()
    node = data
    for key in location[:-1]:
        node = node[key]
    del node[location[-1]]
    error = error_of(data)
    assert error.path == expected_path
    assert f"{expected_path}: required key is missing" in str(error)


def test_unknown_key_suggests_the_right_one():
    data = minimal_data()
    data["bodies"][0]["mas"] = data["bodies"][0].pop("mass")
    message = str(error_of(data))
    assert "bodies[0].mas: unknown key" in message
    assert "did you mean 'mass'" in message
    assert "bodies[0].mass: required key is missing" in message


def test_unknown_top_level_section():
    data = minimal_data()
    data["simulaton"] = data.pop("simulation")
    message = str(error_of(data))
    assert "simulaton: unknown key" in message and "did you mean 'simulation'" in message


def test_union_member_labels_are_not_part_of_the_path():
    data = minimal_data()
    data["environment"]["water_depth"] = -5.0
    error = error_of(data)
    assert error.path == "environment.water_depth"
    message = str(error)
    assert "constrained-float" not in message and "literal" not in message
    # a negative number evidently meant a number: the 'infinite' alternative is not listed
    assert "greater than 0" in message and "'infinite'" not in message and "(got -5.0)" in message
    assert message.count("environment.water_depth") == 1


def test_damping_with_wrong_length_names_the_field():
    data = minimal_data()
    data["bodies"][0]["additional_damping"]["linear"] = [1.0, 2.0, 3.0]
    error = error_of(data)
    assert error.path == "bodies[0].additional_damping.linear"
    assert "list[" not in str(error)
    assert "6 items" in str(error)


@pytest.mark.parametrize("section, index, bad, fragments", [
    ("waves", None, "regulr", ["waves.type", "'regulr'", "'regular'", "'jonswap'"]),
    ("connections", 0, "rod", ["connections[0].type", "'rod'", "'spring'"]),
])
def test_unknown_type_tag(section, index, bad, fragments):
    data = minimal_data()
    node = data[section] if index is None else data[section][index]
    node["type"] = bad
    message = str(error_of(data))
    for fragment in fragments:
        assert fragment in message


def test_missing_wave_type():
    data = minimal_data()
    del data["waves"]["type"]
    error = error_of(data)
    assert error.path == "waves.type" and "missing" in str(error)


@pytest.mark.parametrize("edit, path, fragments", [
    (lambda d: d["waves"].update(period=15.0), "waves", ["'frequency'", "'period'", "0.415", "15.0"]),
    (lambda d: d["simulation"].update(integrator="rk4"), "simulation", ["'rk4'", "'time_step'"]),
    (lambda d: d["simulation"].update(integrator="euler"), "simulation.integrator", ["'euler'", "'rkv65'", "'rk4'"]),
    (lambda d: d["simulation"].update(output_interval=700.0), "simulation", ["output_interval", "700", "600"]),
    (lambda d: d["simulation"].update(duration=-1.0), "simulation.duration", ["-1.0", "greater than 0"]),
    (lambda d: d["hydrodynamics"].update(wamit="x"), "hydrodynamics", ["'database'", "'wamit'"]),
    (lambda d: d["hydrodynamics"].pop("database"), "hydrodynamics", ["exactly one", "none"]),
    (lambda d: d.update(hydrodynamics={"bem": {"frequencies": {"start": 2.0, "stop": 1.0, "count": 40}}}),
     "hydrodynamics.bem.frequencies", ["stop (1.0)", "start (2.0)"]),
    (lambda d: d["bodies"][0]["geometry"].update(cylinder={"radius": 1.0, "draft": 1.0}),
     "bodies[0].geometry", ["'box'", "'cylinder'"]),
    (lambda d: d["bodies"][0].update(radii_of_gyration=[14.91, -1.0, 17.64]), "bodies[0].radii_of_gyration",
     ["positive", "-1.0"]),
    (lambda d: d["bodies"][0].update(inertia=[[1, 0, 0], [0, 1, 0], [0, 0, 1]]), "bodies[0]",
     ["'radii_of_gyration'", "'inertia'"]),
    (lambda d: d["bodies"][0].update(center_of_gravity=[0.0, 0.0]), "bodies[0].center_of_gravity",
     ["3 items", "[0.0, 0.0]"]),
    (lambda d: d["bodies"][0].update(mass=float("nan")), "bodies[0].mass", ["finite"]),
    (lambda d: d["bodies"][0].update(mass="heavy"), "bodies[0].mass", ["number", "'heavy'"]),
    (lambda d: d["connections"][0].update(relaxation_length=180.0), "connections[0]",
     ["'pretension'", "'relaxation_length'"]),
    (lambda d: d["connections"][0].pop("anchor"), "connections[0]", ["'anchor'", "'to_body'"]),
    (lambda d: d["connections"][0].update(pretension=-1.0), "connections[0].pretension",
     ["-1.0", "greater than or equal to 0"]),
    (lambda d: d["waves"].update(amplitude=-0.9), "waves.amplitude", ["-0.9"]),
    (lambda d: d["environment"].update(water_density=0.0), "environment.water_density", ["greater than 0"]),
])
def test_error_messages_name_path_value_and_expectation(edit, path, fragments):
    data = minimal_data()
    edit(data)
    error = error_of(data)
    assert error.path == path
    message = str(error)
    assert f"{path}: " in message
    for fragment in fragments:
        assert fragment in message, f"{fragment!r} not in {message!r}"


def test_duplicate_body_names():
    data = minimal_data()
    data["bodies"].append(copy.deepcopy(data["bodies"][0]))
    message = str(error_of(data))
    assert "unique" in message and "'body1'" in message


def test_several_errors_are_listed_one_per_line():
    data = minimal_data()
    data["bodies"][0]["mass"] = -1.0
    data["simulation"]["duration"] = -1.0
    message = str(error_of(data))
    assert "bodies[0].mass: " in message and "simulation.duration: " in message
    assert len(message.splitlines()) == 3           # the heading and one line per error


def test_case_file_must_be_a_mapping(tmp_path):
    with pytest.raises(CaseFileError, match="mapping"):
        load_text("- a\n- b\n", tmp_path)


def test_yaml_syntax_error_has_line_and_column(tmp_path):
    text = MINIMAL.replace("mass: 18.19e6", "mass: [18.19e6")
    with pytest.raises(CaseFileError, match=r"YAML syntax error in <text> at line 1[01], column \d+"):
        load_text(text, tmp_path)


def test_missing_case_file(tmp_path):
    with pytest.raises(CaseFileError, match="does not exist"):
        load_case(tmp_path / "nothere.yaml")
