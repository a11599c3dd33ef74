"""The tilt rule (``dynamics.tilt``), the same in both engines: a floating body tilted beyond
60 deg stops the run as capsized, a fixed structure (welded to the earth) never does."""

from dataclasses import replace

import numpy as np
import pytest

from flotilla.conventions import quaternion_from_euler, rotation_matrix_from_euler
from flotilla.dynamics.tilt import MAX_TILT, exceeds_tilt, watched_bodies
from flotilla.errors import SimulationError
from flotilla.simulate import simulate

from support.cases import build_model, cuboid_case

ROLL = np.radians(70.0)


def _cuboid(fixed: bool):
    data = cuboid_case(waves={"type": "none"})
    data["bodies"][0]["fixed"] = fixed
    data["simulation"].update(duration=2.0, output_interval=0.5)
    model = build_model(data)
    tilted = quaternion_from_euler(ROLL, 0.0, 0.0)[None, :]
    if fixed:   # the weld holds the body at 70 deg roll: the earth's joint frame turned with it
        model = replace(model, joints=replace(model.joints, frame_a=_weld_frames(model.joints)))
    return replace(model, initial_quaternion=tilted)


def _weld_frames(joints) -> np.ndarray:
    """The earth-side frames (rows e1, e2, e3 in global axes) of a weld that holds the body at
    the 70 deg roll: the body-side frame rows rotated by S = Rx(70 deg)."""
    S = rotation_matrix_from_euler(ROLL, 0.0, 0.0)
    return np.ascontiguousarray(np.einsum("ij,nkj->nki", S, joints.frame_b))


def test_the_rule():
    assert np.degrees(MAX_TILT) == pytest.approx(60.0)
    assert exceeds_tilt(rotation_matrix_from_euler(ROLL, 0.0, 0.0))
    assert exceeds_tilt(rotation_matrix_from_euler(0.0, -1.1, 2.0))
    assert not exceeds_tilt(rotation_matrix_from_euler(0.5, -0.5, 3.0))
    assert watched_bodies(_cuboid(False)).tolist() == [True]
    assert watched_bodies(_cuboid(True)).tolist() == [False]


@pytest.mark.parametrize("engine", ["reference", "compiled"])
def test_a_free_body_at_70_degrees_capsizes(engine):
    with pytest.raises(SimulationError, match="exceed 60 deg"):
        simulate(_cuboid(False), engine=engine)


@pytest.mark.parametrize("engine", ["reference", "compiled"])
def test_a_fixed_body_at_70_degrees_does_not_stop(engine):
    results = simulate(_cuboid(True), engine=engine)
    roll = results.motion.values[:, 0, 3]
    np.testing.assert_allclose(roll, ROLL, atol=1e-6)
