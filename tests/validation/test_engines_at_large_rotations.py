"""The compiled and the reference engine at large rotations with adaptive steps.

Case: the tc1 cuboid in still water, state-space radiation (the same equations in both
engines: no convolution history cache, no excitation grid), started at roll 25 deg, pitch
-15 deg, yaw 130 deg with an angular velocity of a few deg/s, and held by

- ``springs_and_hawser``: tc1's four pretensioned springs (their attachment points rotated far
  from rest, so the geometrically exact lines pull hard and unevenly) and a tension-only hawser
  with a tabulated curve, slack or taut along the way;
- ``ball_joint``: a ball joint to the earth at the centre of gravity and the same springs.

Both engines integrate with rkv65 at ``RTOL`` (tolerance-driven step sizes, rejected steps
included); a compiled run at ``RTOL / 1000`` stands in for the exact solution. What is asserted
follows from the integrator's error control: each engine's motions are within
``GROWTH x RTOL`` of the largest motion of the tight run, and so within twice that of each
other. ``GROWTH = 100`` allows the accumulation of local errors of at most ``RTOL`` per step
over the run (the measured errors, printed, are below it); Euler angles are compared through
their rotation matrices, so that the yaw may wrap past 180 deg.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from flotilla.conventions import rotation_matrix_from_euler
from flotilla.simulate import simulate

from support.cases import build_model, cuboid_case

RTOL = 1e-8
GROWTH = 100.0
START = {"displacement": [1.0, -2.0, 0.5, 25.0, -15.0, 130.0],
         "velocity": [0.2, -0.1, 0.05, 2.0, -3.0, 4.0]}
HAWSER = {"type": "hawser", "name": "hawser", "body": "cuboid", "point": [0.0, 22.5, 2.0],
          "anchor": [0.0, 150.0, 2.0], "unstretched_length": 140.0,
          "tension_curve": {"elongation": [0.0, 10.0, 50.0, 200.0],
                            "tension": [0.0, 2.0e5, 2.0e6, 1.0e7]},
          "damping": 1.0e4}


def _case(variant: str, rtol: float) -> dict:
    data = cuboid_case(waves={"type": "none"})
    body = data["bodies"][0]
    body["initial_conditions"] = copy.deepcopy(START)
    if variant == "springs_and_hawser":
        data["connections"].append(copy.deepcopy(HAWSER))
    else:
        data["joints"] = [{"type": "ball", "name": "pivot", "bodies": ["cuboid"],
                           "point": body["center_of_gravity"]}]
        body["initial_conditions"]["displacement"][:3] = [0.0, 0.0, 0.0]
        body["initial_conditions"]["velocity"][:3] = [0.0, 0.0, 0.0]
    data["simulation"] = {"duration": 20.0, "output_interval": 0.5, "ramp_duration": 0.0,
                          "integrator": "rkv65", "rtol": rtol, "atol": rtol * 1e-2,
                          "radiation": "state_space"}
    return data


def _pose(ds) -> np.ndarray:
    """(time, 12): CoG position and the rotation matrix's entries of the one body."""
    motion = ds.motion.values[:, 0]
    rotation = np.stack([rotation_matrix_from_euler(*e) for e in motion[:, 3:]]).reshape(-1, 9)
    return np.concatenate([motion[:, :3], rotation], axis=1)


def _deviation(a, b, scale) -> float:
    """Largest difference of position (m, over ``scale``) and of rotation (rad-like)."""
    pa, pb = _pose(a), _pose(b)
    return max(np.abs(pa[:, :3] - pb[:, :3]).max() / scale, np.abs(pa[:, 3:] - pb[:, 3:]).max())


@pytest.mark.parametrize("variant", ["springs_and_hawser", "ball_joint"])
def test_engines_agree_at_large_rotations_with_adaptive_steps(variant):
    compiled = simulate(build_model(_case(variant, RTOL)), engine="compiled")
    reference = simulate(build_model(_case(variant, RTOL)), engine="reference")
    tight = simulate(build_model(_case(variant, RTOL / 1000)), engine="compiled")
    assert compiled.attrs["engine"] == "compiled" and reference.attrs["engine"] == "reference"
    # the run is what it is meant to be: large rotations, adaptive steps
    euler = np.degrees(tight.motion.values[:, 0, 3:])
    assert np.abs(euler[:, 0]).max() > 20.0 and np.abs(euler[:, 1]).max() > 10.0
    for ds in (compiled, reference):
        assert ds.attrs["integrator"] == "rkv65" and ds.attrs["integrator_rejected_steps"] >= 0
        assert ds.attrs["integrator_steps"] > 20.0 / 0.5          # more steps than outputs
    scale = max(np.abs(tight.motion.values[:, 0, :3]).max(), 1.0)
    errors = {name: _deviation(ds, tight, scale) for name, ds in (("compiled", compiled), ("reference", reference))}
    between = _deviation(compiled, reference, scale)
    print(f"\n{variant}: deviation from the tight run / RTOL: compiled {errors['compiled'] / RTOL:.3g}, "
          f"reference {errors['reference'] / RTOL:.3g}; between engines {between / RTOL:.3g}")
    for name, error in errors.items():
        assert error < GROWTH * RTOL, (name, error)
    assert between < 2 * GROWTH * RTOL
    if variant == "springs_and_hawser":
        hawser = reference.line_tension.sel(line="hawser", end="fairlead").values
        assert hawser.max() > 0.0 and hawser.min() == 0.0            # taut and slack in turn
        for output in ("connection_force", "line_tension"):
            peak = np.abs(tight[output].values).max()
            np.testing.assert_allclose(compiled[output].values, reference[output].values, rtol=0,
                                       atol=2 * GROWTH * RTOL * peak, err_msg=output)
