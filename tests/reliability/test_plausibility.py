"""Absurd magnitudes are named before the run (``flotilla.model.plausibility``): a centre of
gravity outside its body, a radius of gyration absurd against the body's size, a mass orders of
magnitude off rho V, outputs held in memory too large for it."""

from __future__ import annotations

import warnings

import numpy as np

import pytest

from flotilla.errors import CaseFileError, PlausibilityWarning
from flotilla.model import plausibility
from flotilla.model.compile import compile_case

from support.examples_data import example_data, loaded, quick


def _compile(data: dict, name: str = "tc1"):
    return compile_case(loaded(name, quick(data)), progress=False)


def _refusal(data: dict, name: str = "tc1") -> str:
    with pytest.raises(CaseFileError) as caught:
        _compile(data, name)
    return str(caught.value)


def _body(data: dict, **changes) -> dict:
    data["bodies"][0].update(changes)
    return data


@pytest.mark.parametrize("cog", [[0.0, 0.0, -1e30], [1e9, 0.0, 0.0], [0.0, 0.0, -500.0], [0.0, 0.0, 600.0]])
def test_centre_of_gravity_outside_the_body_is_refused(cog):
    message = _refusal(_body(example_data("tc1"), center_of_gravity=cog))
    assert message.startswith("bodies[0].center_of_gravity:")


def test_centre_of_gravity_somewhat_outside_the_body_is_warned():
    """tc1: a 45 m box of 8.96 m draft; a CoG 100 m down is more than one size from its
    centre of buoyancy, not ten."""
    with pytest.warns(PlausibilityWarning, match=r"bodies\[0\]\.center_of_gravity: .* from the body's centre"):
        _compile(_body(example_data("tc1"), center_of_gravity=[0.0, 0.0, -100.0]))


@pytest.mark.parametrize("radii, fragment", [([1e30, 15.96, 17.64], "beyond 1e+06 m"),
                                             ([14.91, 5000.0, 17.64], "more than 100 times")])
def test_absurd_radius_of_gyration_is_refused(radii, fragment):
    message = _refusal(_body(example_data("tc1"), radii_of_gyration=radii))
    assert message.startswith("bodies[0].radii_of_gyration:") and fragment in message


def test_large_radius_of_gyration_is_warned():
    with pytest.warns(PlausibilityWarning, match=r"bodies\[0\]\.radii_of_gyration: .* more than 5 times"):
        _compile(_body(example_data("tc1"), radii_of_gyration=[14.91, 300.0, 17.64]))


def test_absurd_inertia_matrix_names_the_inertia():
    data = example_data("tc1")
    del data["bodies"][0]["radii_of_gyration"]
    data["bodies"][0]["inertia"] = [[1e40, 0, 0], [0, 1e10, 0], [0, 0, 1e10]]
    assert _refusal(data).startswith("bodies[0].inertia:")


@pytest.mark.parametrize("factor", [1e-3, 1e3, 20.0])
def test_mass_orders_of_magnitude_off_the_displacement_is_refused(factor):
    data = example_data("tc1")
    data["bodies"][0]["mass"] *= factor
    message = _refusal(data)
    assert message.startswith("bodies[0].mass:") and "displaced mass" in message


def test_mass_a_few_times_off_is_only_warned():
    """Within a factor of ten: the mass balance warning of model.compile, not a refusal."""
    data = example_data("tc1")
    data["bodies"][0]["mass"] *= 3.0
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        _compile(data)
    assert any("displaced mass" in str(w.message) for w in caught)


def test_fixed_body_mass_is_not_checked_against_the_displacement():
    data = example_data("tc1")
    data["bodies"][0].update(mass=1.0, fixed=True, radii_of_gyration=[10.0, 10.0, 10.0])
    _compile(data)


def test_dry_body_without_geometry_is_checked_against_absolute_limits_only():
    body = {"name": "a", "dry": True, "mass": 1.0, "center_of_gravity": [0.0, 0.0, 0.0],
            "radii_of_gyration": [1e-6, 1.0, 1e5]}
    data = {"bodies": [body], "simulation": {"duration": 1.0}}
    with warnings.catch_warnings():
        warnings.simplefilter("error", PlausibilityWarning)
        _compile(data)
    body["radii_of_gyration"] = [1.0, 1.0, 1e7]
    assert _refusal(data).startswith("bodies[0].radii_of_gyration:")


def test_every_example_passes_without_a_plausibility_warning():
    from flotilla.examples import example_names
    from flotilla.case.load import validate_case_data
    from flotilla.model.plausibility import check_case
    for name in example_names():      # the checks that need no database; with it: the tests above
        with warnings.catch_warnings():
            warnings.simplefilter("error", PlausibilityWarning)
            check_case(validate_case_data(example_data(name)), None, [])


def test_output_size_estimate_counts_every_record():
    one = plausibility.output_bytes(1, 1, 10, 0, 0, 0, 0)
    assert one == 8 * (13 + 12 + 60 + 2)
    assert plausibility.output_bytes(1000, 1, 10, 0, 0, 0, 0) == 1000 * one
    assert plausibility.output_bytes(1, 2, 10, 0, 0, 0, 0) - one == 8 * (13 + 12 + 60)
    assert plausibility.output_bytes(1, 1, 10, 3, 0, 0, 0) - one == 8 * 3


def _lasting(model, duration: float, output_interval: float):
    import dataclasses
    return dataclasses.replace(model, settings=dataclasses.replace(model.settings, duration=duration,
                                                                   output_interval=output_interval))


def test_outputs_held_in_memory_are_warned_about_and_refused_unless_they_stream():
    """tc1 (one body, 103 numbers an output) for 29 days at 0.1 s: 25 million outputs, about 21 GB
    held in memory, refused at the start of a run that keeps them, not when they stream (the
    window of 1,000 outputs: 0.8 MB); at 1 s, 2.1 GB: warned."""
    from flotilla.engines import compiled, reference
    model = _compile(example_data("tc1"))
    huge = _lasting(model, 2.5e6, 0.1)
    message = r"^simulation\.output_interval: 0\.1 s: 25000001 outputs of 1 bodies held in memory .* GB .*output=path"
    with pytest.raises(CaseFileError, match=message):
        plausibility.check_held_outputs(huge, None)
    with warnings.catch_warnings():
        warnings.simplefilter("error", PlausibilityWarning)
        plausibility.check_held_outputs(huge, 1000)                 # a streamed run's window
    with pytest.warns(PlausibilityWarning, match=r"simulation\.output_interval: 1\.0 s: 2500001 outputs"):
        plausibility.check_held_outputs(_lasting(model, 2.5e6, 1.0), None)
    with pytest.raises(CaseFileError, match=r"the window of 25000001 outputs of 1 bodies a streamed run holds"):
        plausibility.check_held_outputs(huge, 10 ** 9)
    for engine in (compiled, reference):                            # before the run, without a stream
        with pytest.raises(CaseFileError, match=message):
            engine.run(huge)


def test_compiling_a_long_record_warns_of_nothing():
    """The compiler does not know whether the outputs will stream: 24 hours at 0.1 s compile
    without a warning (the run checks, above)."""
    data = example_data("tc1")
    data["simulation"].update(duration=86400.0, output_interval=0.1, ramp_duration=0.0)
    from flotilla.case.load import validate_case_data
    with warnings.catch_warnings():
        warnings.simplefilter("error", PlausibilityWarning)
        plausibility.check_case(validate_case_data(data), None, [])


@pytest.mark.parametrize("key, value, field", [("kernel_time_step", 1e-7, "hydrodynamics.kernel_time_step"),
                                               ("radiation_cutoff_time", 1e7, "hydrodynamics.radiation_cutoff_time")])
def test_radiation_kernels_too_fine_or_too_long_are_refused(key, value, field):
    """Found by the fuzzing: a step of 1e-7 s hung the compiler for minutes, a cut-off of
    1e7 s asked numpy for 79 GiB."""
    data = example_data("tc1")
    data["hydrodynamics"][key] = value
    message = _refusal(data)
    assert message.startswith(f"{field}:") and "more than 200,000" in message


@pytest.fixture(scope="module")
def cuboid_database():
    from flotilla.hydro import load_database
    from flotilla.examples import example_path
    return load_database(example_path("tc1").parent / "data" / "cuboid_single.nc")


@pytest.mark.parametrize("name", ["added_mass", "radiation_damping", "excitation", "hydrostatic_stiffness",
                                  "displaced_volume"])
@pytest.mark.parametrize("bad", [float("nan"), float("inf")])
def test_database_with_non_finite_values_is_refused(cuboid_database, name, bad):
    from dataclasses import replace
    from flotilla.errors import HydroDataError
    values = np.array(getattr(cuboid_database, name), copy=True)
    values.reshape(-1)[values.size // 2] = bad
    with pytest.raises(HydroDataError, match=rf"hydrodynamic database .*: {name} has 1 non-finite values"):
        plausibility.check_database(replace(cuboid_database, **{name: values}))


@pytest.mark.parametrize("name", ["added_mass", "radiation_damping"])
def test_asymmetric_database_is_warned(cuboid_database, name):
    from dataclasses import replace
    from flotilla.errors import HydroDataWarning
    with warnings.catch_warnings():
        warnings.simplefilter("error", HydroDataWarning)
        plausibility.check_database(cuboid_database)          # a BEM database: below 0.05 %
    values = np.array(getattr(cuboid_database, name), copy=True)
    values[:, 0, 4] += 0.2 * np.abs(values).max()
    with pytest.warns(HydroDataWarning, match=rf"{name} is not symmetric: .* reaches 20 %"):
        plausibility.check_database(replace(cuboid_database, **{name: values}))
