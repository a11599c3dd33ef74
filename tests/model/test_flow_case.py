"""The case's current, wind and hull-load tables (model.flow_case): reading (inline, CSV),
mirroring, dimensionless scaling, the profiles, and every bad input stopping with the field."""

import math

import numpy as np
import pytest

from flotilla.case.load import validate_case_data
from flotilla.errors import CaseFileError
from flotilla.model.flow_case import compile_flows, current_speed_factor, current_velocities
from support.cases import build_model


def _body(**loads):
    return {"name": "box", "mass": 1.0e6, "center_of_gravity": [0.0, 0.0, -2.0],
            "radii_of_gyration": [5.0, 5.0, 5.0], "dry": True, **loads}


def _case(environment=None, **loads):
    return {"name": "flows", "environment": environment or {}, "bodies": [_body(**loads)],
            "simulation": {"duration": 10.0}}


TABLE = [[0.0, 1.0, 0, 0, 0, 0, 0], [90.0, 0, 2.0, 0, 0, 0, 0.5], [180.0, -1.0, 0, 0, 0, 0, 0],
         [270.0, 0, -2.0, 0, 0, 0, -0.5], [360.0, 1.0, 0, 0, 0, 0, 0]]


def _refusal(data) -> CaseFileError:
    with pytest.raises(CaseFileError) as caught:
        build_model(data)
    return caught.value


def test_symmetric_table_is_mirrored_about_the_x_z_plane():
    half = [[0.0, 1.0, 0, 0.3, 0, 0.2, 0], [90.0, 0, 2.0, 0, 0.1, 0, 0.5], [180.0, -1.0, 0, 0, 0, 0, 0]]
    model = build_model(_case({"current": {"speed": 1.0}}, current_load={"table": half, "symmetric": True}))
    flow = model.current_loads
    n = int(flow.counts[0])
    np.testing.assert_allclose(np.degrees(flow.angles[0, :n]), [0, 90, 180, 270, 360])
    # at 270 deg (= -90): c_x, c_z, c_my as at 90 deg, c_y, c_mx, c_mz opposite
    np.testing.assert_allclose(flow.coefficients[0, 3], [0, -2.0, 0, -0.1, 0, -0.5])
    np.testing.assert_allclose(flow.coefficients[0, 4], flow.coefficients[0, 0])


def test_csv_table_with_a_header_reads_as_the_inline_one(tmp_path):
    path = tmp_path / "current.csv"
    path.write_text("angle,cx,cy,cz,cmx,cmy,cmz\n" + "\n".join(",".join(str(v) for v in row) for row in TABLE))
    case = validate_case_data(_case({"current": {"speed": 1.0}}, current_load={"table": "current.csv"}))
    from flotilla.case.load import LoadedCase
    loaded = LoadedCase(case, tmp_path, "", "<test>")
    current, _ = compile_flows(loaded, np.zeros((1, 3)))
    inline = build_model(_case({"current": {"speed": 1.0}}, current_load={"table": TABLE})).current_loads
    np.testing.assert_array_equal(current.coefficients, inline.coefficients)
    np.testing.assert_array_equal(current.angles, inline.angles)


def test_dimensionless_coefficients_are_scaled_by_half_rho_area_and_length():
    scaling = {"areas": [100.0, 400.0, 50.0], "length": 60.0}
    model = build_model(_case({"wind": {"speed": 10.0}}, wind_load={"table": TABLE, "dimensionless": scaling}))
    c = model.wind_loads.coefficients[0]
    q = 0.5 * 1.225
    np.testing.assert_allclose(c[0, 0], q * 100.0)                # c_x(0) = 1 on A_x
    np.testing.assert_allclose(c[1, 1], q * 2.0 * 400.0)          # c_y(90) = 2 on A_y
    np.testing.assert_allclose(c[1, 5], q * 0.5 * 400.0 * 60.0)   # c_mz(90) = 0.5 on A_y L


def test_current_profile_and_the_damping_velocity_at_the_cog():
    current = {"speed": 2.0, "direction": 90.0, "profile": [[0.0, 1.0], [-10.0, 0.5], [-50.0, 0.2]]}
    validated = validate_case_data(_case({"current": current}))
    np.testing.assert_allclose(current_speed_factor(validated.environment.current, [5.0, 0.0, -2.0, -30.0, -90.0]),
                               [1.0, 1.0, 0.9, 0.35, 0.2])
    u = current_velocities(validated, np.array([[0.0, 0.0, -2.0]]))
    np.testing.assert_allclose(u[0], [2.0 * 0.9 * math.cos(math.pi / 2), 2.0 * 0.9, 0, 0, 0, 0], atol=1e-15)


def test_wind_load_at_another_height_follows_the_power_law():
    model = build_model(_case({"wind": {"speed": 10.0, "reference_height": 10.0}},
                              wind_load={"table": TABLE, "reference_z": 40.0}))
    np.testing.assert_allclose(model.wind_loads.speed_factor[0], 4.0 ** 0.12, rtol=1e-12)


@pytest.mark.parametrize("change, field", [
    ({"table": [[0.0, 1, 0, 0, 0, 0, 0], [180.0, -1, 0, 0, 0, 0, 0]]}, "bodies[0].current_load.table"),
    ({"table": [[0.0, 1, 0, 0, 0, 0, 0], [200.0, -1, 0, 0, 0, 0, 0], [100.0, 1, 0, 0, 0, 0, 0]]},
     "bodies[0].current_load.table"),
    ({"table": [[0.0, 1, 0, 0, 0, 0, 0], [360.0, 2, 0, 0, 0, 0, 0]]}, "bodies[0].current_load.table"),
    ({"table": [[0.0, 1, 0, 0, 0, 0, 0], [90.0, 1, 0, 0, 0, 0, 0]], "symmetric": True},
     "bodies[0].current_load.table"),
    ({"table": [[0.0, float("nan"), 0, 0, 0, 0, 0], [360.0, 1, 0, 0, 0, 0, 0]]}, "bodies[0].current_load.table"),
    ({"table": [[0.0, 1, 0, 0, 0, 0], [360.0, 1, 0, 0, 0, 0]]}, "bodies[0].current_load.table"),
    ({"table": "missing.csv"}, "bodies[0].current_load.table"),
    ({"table": TABLE, "reference_z": 3.0}, "bodies[0].current_load.reference_z"),
])
def test_bad_current_tables_name_the_field(change, field):
    error = _refusal(_case({"current": {"speed": 1.0}}, current_load=change))
    assert field in str(error), str(error)


@pytest.mark.parametrize("environment, field", [
    ({"current": {"speed": -1.0}}, "environment.current.speed"),
    ({"current": {"speed": 1.0, "profile": [[0.0, 1.0], [-20.0, 0.5], [-10.0, 0.7]]}}, "environment.current.profile"),
    ({"current": {"speed": 1.0, "profile": [[5.0, 1.0], [-20.0, 0.5]]}}, "environment.current.profile"),
    ({"wind": {"speed": 10.0, "spectrum": "frisch"}}, "environment.wind.spectrum"),
    ({"wind": {"speed": -3.0}}, "environment.wind.speed"),
    ({"wind": {"speed": 10.0, "reference_height": 0.0}}, "environment.wind.reference_height"),
])
def test_bad_environment_names_the_field(environment, field):
    error = _refusal(_case(environment))
    assert field in str(error), str(error)


def test_a_load_without_its_flow_is_refused():
    error = _refusal(_case({}, wind_load={"table": TABLE}))
    assert str(error).startswith("bodies[0].wind_load") and "environment.wind" in str(error)


def _two_bodies(shielding):
    data = _case({"wind": {"speed": 10.0}}, wind_load={"table": TABLE})
    data["bodies"].append({**_body(wind_load={"table": TABLE}), "name": "lee", "center_of_gravity": [80.0, 0, -2.0],
                           "shielding": shielding})
    return data


def test_shielding_pairs_are_compiled_for_their_flows_only():
    model = build_model(_two_bodies([{"by": "box", "flows": ["wind"], "factors": [[0, 0.5], [180, 1.0], [360, 0.5]],
                                      "max_distance": 150.0}]))
    wind = model.wind_loads
    assert wind.shield_body.tolist() == [1] and wind.shield_by.tolist() == [0]
    np.testing.assert_allclose(wind.shield_range, [150.0])
    assert model.current_loads.shield_body.size == 0


@pytest.mark.parametrize("shielding, field", [
    ([{"by": "nobody", "factors": [[0, 0.5], [360, 0.5]]}], "bodies[1].shielding[0].by"),
    ([{"by": "lee", "factors": [[0, 0.5], [360, 0.5]]}], "bodies[1].shielding[0].by"),
    ([{"by": "box", "factors": [[0, 0.5], [180, 0.5]]}], "bodies[1].shielding[0].factors"),
    ([{"by": "box", "factors": [[0, 0.5], [360, 0.7]]}], "bodies[1].shielding[0].factors"),
    ([{"by": "box", "factors": [[0, -0.5], [360, -0.5]]}], "bodies[1].shielding[0].factors"),
])
def test_bad_shielding_names_the_field(shielding, field):
    error = _refusal(_two_bodies(shielding))
    assert field in str(error), str(error)


def test_a_gust_parameter_the_spectrum_needs_is_named():
    error = _refusal(_case({"wind": {"speed": 20.0, "spectrum": "kaimal"}}, wind_load={"table": TABLE}))
    assert str(error).startswith("environment.wind.turbulence_intensity") and "kaimal" in str(error)
