"""``simulation.radiation: auto`` takes the faster method that meets the accuracy target
(issue 5): state space when the fit realises every significant entry (one body or a few
without interaction), convolution when bodies interact or when the fit leaves entries to the
convolution (its step limit then applies anyway and the extra states only add work: see
benchmarks/results.md)."""

import dataclasses

import numpy as np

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


def _leaving_surge_to_convolution(fit):
    """A fit that, besides what it gives, leaves the surge diagonal to the convolution."""
    def fit_with_fallback(*args, **kwargs):
        system = fit(*args, **kwargs)
        fallback = system.fallback.copy()
        fallback[0, 0] = True
        return dataclasses.replace(system, fallback=fallback)
    return fit_with_fallback


def test_fit_that_leaves_entries_to_convolution_is_not_used(monkeypatch):
    """A realisation that leaves an entry to the convolution: state_space keeps it convolved,
    auto convolves everything (the convolution's step limit would apply anyway)."""
    from flotilla.radiation import state_space
    monkeypatch.setattr(state_space, "fit_radiation", _leaving_surge_to_convolution(state_space.fit_radiation))
    data = cuboid_case()
    data["simulation"] = dict(data["simulation"], radiation="state_space")
    fitted = build_model(data)
    assert fitted.radiation.method == "state_space" and fitted.radiation.state_space.fallback[0, 0]
    assert np.any(fitted.radiation.convolution_kernel[:, 0, 0])
    assert not np.any(fitted.radiation.convolution_kernel[:, 1:, 1:])
    data["simulation"] = dict(data["simulation"], radiation="auto")
    model = build_model(data)
    assert model.radiation.method == "convolution" and model.radiation.state_space is None
    np.testing.assert_array_equal(model.radiation.convolution_kernel, fitted.radiation.kernel)


def test_auto_follows_the_fit_of_the_iea_semi():
    """On real WAMIT data, auto takes state space exactly when the fit realises every entry."""
    shared_data("wamit-iea15-semi", "IEA-15-240-RWT-UMaineSemi")
    fitted = build_model(_semi("state_space"))
    model = build_model(_semi("auto"))
    if fitted.radiation.state_space.fallback.any():
        assert model.radiation.method == "convolution" and model.radiation.state_space is None
    else:
        assert model.radiation.method == "state_space"
        assert not np.any(model.radiation.convolution_kernel)


def test_interacting_bodies_use_convolution():
    data = cuboid_case()
    body = data["bodies"][0]
    data["hydrodynamics"] = dict(data["hydrodynamics"], database="data/cuboid_double.nc")
    data["bodies"] = [dict(body, name="cuboid1", center_of_gravity=[0.0, 0.0, body["center_of_gravity"][2]]),
                      dict(body, name="cuboid2", center_of_gravity=[52.56, 0.0, body["center_of_gravity"][2]])]
    data["connections"] = []
    data["simulation"] = dict(data["simulation"], radiation="auto")
    assert build_model(data).radiation.method == "convolution"
