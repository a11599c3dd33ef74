"""Numbers are numbers: YAML booleans are refused where a number belongs, and a union reports
only the alternative the input evidently meant (one message per mistake)."""

from __future__ import annotations

import copy

import pytest
import yaml

from flotilla.case.load import validate_case_data
from flotilla.errors import CaseFileError
from flotilla.examples import example_path


@pytest.fixture(scope="module")
def tc1() -> dict:
    with open(example_path("tc1")) as stream:
        return yaml.safe_load(stream)


def _refusal(data: dict) -> str:
    with pytest.raises(CaseFileError) as caught:
        validate_case_data(data)
    return str(caught.value)


@pytest.mark.parametrize("path", [
    ("waves", "frequency"), ("waves", "amplitude"), ("bodies", 0, "mass"),
    ("bodies", 0, "center_of_gravity", 1), ("connections", 0, "point", 1), ("simulation", "duration"),
])
@pytest.mark.parametrize("value", [True, False])
def test_boolean_refused_where_a_number_belongs(tc1, path, value):
    data = copy.deepcopy(tc1)
    node = data
    for key in path[:-1]:
        node = node[key]
    assert not isinstance(node[path[-1]], bool)
    node[path[-1]] = value
    message = _refusal(data)
    field = "".join(f"[{k}]" if isinstance(k, int) else f".{k}" for k in path).lstrip(".")
    assert field in message
    assert "not the boolean" in message
    assert message.count("\n") == 0      # one line: one mistake, one message


def test_boolean_refused_for_an_integer(tc1):
    data = copy.deepcopy(tc1)
    data["waves"] = {"type": "jonswap", "hs": 2.0, "tp": 10.0, "direction": 180.0, "seed": True}
    message = _refusal(data)
    assert "waves.seed" in message and "not the boolean" in message


def test_boolean_depth_names_the_number_alternative_only(tc1):
    data = copy.deepcopy(tc1)
    data.setdefault("environment", {})["water_depth"] = True
    message = _refusal(data)
    assert "environment.water_depth" in message and "not the boolean" in message
    assert "'infinite'" not in message


def test_misspelt_depth_keeps_both_alternatives(tc1):
    """A string could have meant either the number or 'infinite': both stay."""
    data = copy.deepcopy(tc1)
    data.setdefault("environment", {})["water_depth"] = "infinit"
    message = _refusal(data)
    assert "valid number" in message and "'infinite'" in message


def test_five_damping_values_get_one_message(tc1):
    """A list of five numbers meant the 6-vector, not the 6 x 6 matrix."""
    data = copy.deepcopy(tc1)
    data["bodies"][0]["additional_damping"] = {"linear": [1.0, 2.0, 3.0, 4.0, 5.0]}
    message = _refusal(data)
    assert message.count("\n") == 0
    assert "bodies[0].additional_damping.linear" in message and "6 items" in message
    assert "valid list" not in message


def test_wrong_matrix_row_names_the_matrix(tc1):
    """Rows of lists meant the matrix: its error is kept, not the vector's."""
    data = copy.deepcopy(tc1)
    data["bodies"][0]["additional_damping"] = {"linear": [[0.0] * 6] * 5 + [[0.0] * 5]}
    message = _refusal(data)
    assert "additional_damping.linear[5]" in message
    assert "valid number" not in message


def test_integers_still_accepted_as_numbers(tc1):
    data = copy.deepcopy(tc1)
    data["waves"]["frequency"] = 1
    assert validate_case_data(data).waves.frequency == 1.0


def test_errors_inside_a_union_member_named_like_one_of_its_keys():
    """``waves: {type: components, components: [...]}``: the member label 'components' is not
    taken for the key of the same name, so each error names its own path."""
    base = {"bodies": [{"name": "a", "mass": 1.0, "center_of_gravity": [0, 0, 0],
                        "inertia": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}], "simulation": {"duration": 1.0}}
    with pytest.raises(CaseFileError, match=r"waves\.components\[0\]\.amplitude: .*greater than or equal to 0"):
        validate_case_data(dict(base, waves={"type": "components", "components": [{"amplitude": -1.0, "frequency": 1.0}]}))
    with pytest.raises(CaseFileError, match=r"waves\.direction: unknown key"):
        validate_case_data(dict(base, waves={"type": "components", "direction": 180.0,
                                             "components": [{"amplitude": 1.0, "frequency": 1.0}]}))
