"""``simulation.radiation: auto`` takes the faster method that meets the accuracy target
(issue 5): state space when the fit realises every significant entry (one body or a few
without interaction), convolution when bodies interact or when the fit leaves entries to the
convolution (its step limit then applies anyway and the extra states only add work:
benchmarks/results.md, IEA 15 MW semi 2,600 against 3,800 times real time)."""

import numpy as np
import pytest

from support.cases import build_model, cuboid_case
from support.paths import find_shared, shared_data

SEMI = find_shared("wamit-iea15-semi", "IEA-15-240-RWT-UMaineSemi")


def test_single_cuboid_uses_state_space():
    data = cuboid_case()
    data["simulation"] = dict(data["simulation"], radiation="auto")
    model = build_model(data)
    assert model.radiation.method == "state_space"
    assert not model.radiation.state_space.fallback.any()
    assert not np.any(model.radiation.convolution_kernel)


def _semi(radiation):
    return {
        "name": "semi",
        "environment": {"water_depth": 200.0, "water_density": 1025.0, "gravity": 9.80665},
        "hydrodynamics": {"wamit": str(SEMI), "radiation_cutoff_time": 60.0},
        "bodies": [{"name": "semi", "hydrodynamics_name": 1, "mass": 1025.0 * 20206.35,
                    "center_of_gravity": [0.0, 0.0, -14.4],
                    "inertia": [[1.2507e10, 0, 0], [0, 1.2507e10, 0], [0, 0, 2.3667e10]]}],
        "waves": {"type": "none"},
        "simulation": {"duration": 10.0, "radiation": radiation},
    }


def test_fit_that_leaves_entries_to_convolution_is_not_used():
    """The IEA semi's fit leaves its surge/sway entries to the convolution: auto convolves all."""
    shared_data("wamit-iea15-semi", "IEA-15-240-RWT-UMaineSemi.1")
    fitted = build_model(_semi("state_space"))
    assert fitted.radiation.method == "state_space" and fitted.radiation.state_space.fallback.any()
    model = build_model(_semi("auto"))
    assert model.radiation.method == "convolution" and model.radiation.state_space is None
    np.testing.assert_array_equal(model.radiation.convolution_kernel, fitted.radiation.kernel)


def test_interacting_bodies_use_convolution():
    data = cuboid_case()
    body = data["bodies"][0]
    data["hydrodynamics"] = dict(data["hydrodynamics"], database="data/cuboid_double.nc")
    data["bodies"] = [dict(body, name="cuboid1", center_of_gravity=[0.0, 0.0, body["center_of_gravity"][2]]),
                      dict(body, name="cuboid2", center_of_gravity=[52.56, 0.0, body["center_of_gravity"][2]])]
    data["connections"] = []
    data["simulation"] = dict(data["simulation"], radiation="auto")
    assert build_model(data).radiation.method == "convolution"
