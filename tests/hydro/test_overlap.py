"""Hulls that intersect at rest are refused before any BEM run (their coefficients would be
meaningless: the side_by_side_quay example once had a barge 5 m inside the caisson, which gave
negative roll damping and an unstable run)."""

import copy

import pytest
import yaml

from flotilla.errors import CaseFileError
from flotilla.examples import example_path
from flotilla.hydro.bem import BodyGeometry
from flotilla.hydro.geometry import overlapping_bodies

from support.cases import build_model


def box(name, x, y, length=60.0, beam=20.0):
    return BodyGeometry(name, "box", {"length": length, "beam": beam, "draft": 5.0}, (x, y), (x, y, 0.0))


def test_overlap_of_boxes_and_cylinders():
    assert overlapping_bodies([box("a", 0, 0), box("b", 0, 25.0)]) is None          # 5 m gap
    assert overlapping_bodies([box("a", 0, 0), box("b", 0, 20.0)]) is None          # touching sides
    assert overlapping_bodies([box("a", 0, 0), box("b", 0, 15.0)]) == (1, 0, pytest.approx(5.0))
    cylinder = BodyGeometry("c", "cylinder", {"radius": 5.0, "draft": 10.0}, (34.0, 0.0), (34.0, 0.0, 0.0))
    assert overlapping_bodies([box("a", 0, 0), cylinder]) == (1, 0, pytest.approx(1.0))
    mesh = BodyGeometry("m", "mesh", {"path": "hull.stl"}, (0.0, 0.0), (0.0, 0.0, 0.0))
    assert overlapping_bodies([box("a", 0, 0), mesh]) is None                      # unknown extent


def test_overlapping_bem_bodies_are_a_case_error_naming_the_bodies():
    data = copy.deepcopy(yaml.safe_load(example_path("side_by_side_quay").read_text()))
    data["bodies"][2]["center_of_gravity"] = [0.0, 40.0, 0.5]      # barge2 5 m into barge1
    with pytest.raises(CaseFileError) as info:
        build_model(data)
    message = str(info.value)
    assert "bodies[2].center_of_gravity" in message and "'barge2'" in message and "'barge1'" in message
    assert "overlaps" in message and "5 m" in message
