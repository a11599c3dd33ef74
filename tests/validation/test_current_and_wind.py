"""Current and wind hull loads through whole runs (docs/validation.md, "Current and wind").

- A moored cuboid (four horizontal springs at the CoG's height, so no pitch coupling) in a
  steady current or wind: the time-domain mean offset and ``find_equilibrium`` against the root
  of the springs' own force balance under ``F = c U^2`` written out here (1-D, brentq).
  Tolerances: equilibrium 1e-5 of the offset (its residual force tolerance is 1e-6 of the weight,
  then one more Newton step); time domain 1e-3 (the surge transient, damped at 80 % of critical,
  has decayed to below 1e-6 after 400 s; the radiation memory's slow tail is the rest).
- A body sliding on a prismatic joint (dry: no radiation, no hydrostatics) released at rest in a
  uniform current: ``m dv/dt = c (U - v)^2`` has the closed form ``v = U - U / (1 + c U t / m)``;
  both engines to 1e-5 of U (integrator tolerance 1e-8).
- A fixed body in a gusty wind (relative velocity off): the recorded wind load equals
  ``c wind_speed(t)^2`` at every output (1e-9: the same grid value, two evaluations).
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from flotilla.simulate import simulate
from flotilla.statics.equilibrium import find_equilibrium
from support.cases import build_model, cuboid_case

K, T0 = 64263.5, 1.28625e6          # the springs of tc1 [N/m], [N]
ARM, ANCHOR = 22.5, 100.0           # fairlead and anchor distances from the centre [m]
Z = 2.87                            # the CoG height of tc1 [m]
C_X = 2.0e5                         # current coefficient at 0 deg [N/(m/s)^2]


def _springs():
    springs = []
    for name, (ux, uy) in {"east": (1, 0), "north": (0, 1), "west": (-1, 0), "south": (0, -1)}.items():
        springs.append({"type": "spring", "name": name, "body": "cuboid", "point": [ARM * ux, ARM * uy, Z],
                        "anchor": [ANCHOR * ux, ANCHOR * uy, Z], "stiffness": K, "pretension": T0})
    return springs


def _table(cx):
    """c_x = cx cos(beta), c_y = cx sin(beta) over 0-360 deg in 15 deg rows."""
    angles = np.arange(0.0, 361.0, 15.0)
    b = np.radians(angles)
    return [[float(a), float(cx * math.cos(x)), float(cx * math.sin(x)), 0.0, 0.0, 0.0, 0.0]
            for a, x in zip(angles, b)]


def _spring_balance_offset(force):
    """Surge offset x [m] where the four springs (written out here) balance ``force`` [N]."""
    length0 = ANCHOR - ARM
    rest = length0 - T0 / K                          # unstretched length

    def net(x):
        east = K * (length0 - x - rest)              # tension of the spring ahead (pulls +x)
        west = K * (length0 + x - rest)              # the one behind (pulls -x)
        side = math.hypot(length0, x)
        sides = 2.0 * K * (side - rest) * x / side   # both side springs pull back
        return force + east - west - sides

    return brentq(net, 0.0, 20.0, xtol=1e-12)


def _moored(flow, duration=400.0):
    body = cuboid_case()["bodies"][0]
    body = {**body, "additional_damping": {"linear": [3.0e6, 3.0e6, 0, 0, 0, 3.0e9]}}
    environment = dict(cuboid_case()["environment"])
    if flow == "current":
        environment["current"] = {"speed": 1.0, "direction": 0.0}
        body["current_load"] = {"table": _table(C_X)}
    else:
        environment["wind"] = {"speed": 20.0, "direction": 0.0, "reference_height": 10.0}
        body["wind_load"] = {"table": _table(C_X / 400.0)}
    return cuboid_case(environment=environment, bodies=[body], connections=_springs(),
                       waves={"type": "none"},
                       simulation={"duration": duration, "output_interval": 1.0, "radiation": "convolution"})


@pytest.mark.parametrize("flow", ["current", "wind"])
def test_steady_flow_offset_of_a_moored_body_is_the_static_offset(flow):
    expected = _spring_balance_offset(C_X * 1.0)
    model = build_model(_moored(flow))
    equilibrium = find_equilibrium(model)
    offset = equilibrium.position[0] - np.array([0.0, 0.0, Z])
    assert abs(offset[0] - expected) < 1e-5 * expected, (offset, expected)
    assert abs(offset[1]) < 1e-6 * expected
    results = simulate(model)
    surge = results["motion"].sel(body="cuboid", dof="surge")
    late = float(surge.sel(time=slice(300.0, None)).mean())
    assert abs(late - expected) < 1e-3 * expected, (late, expected)
    # at rest in the steady flow the load is the coefficient times the speed squared
    load = float(results["force"].sel(body="cuboid", dof="surge", source=flow).isel(time=-1))
    assert abs(load - C_X) < 1e-3 * C_X


def _sliding(engine_speed, c, mass):
    return {
        "name": "slider",
        "environment": {"current": {"speed": engine_speed, "direction": 0.0}},
        "bodies": [{"name": "box", "mass": mass, "center_of_gravity": [0.0, 0.0, 0.0],
                    "radii_of_gyration": [5.0, 5.0, 5.0], "dry": True,
                    "current_load": {"table": [[0.0, c, 0, 0, 0, 0, 0], [180.0, -c, 0, 0, 0, 0, 0],
                                               [360.0, c, 0, 0, 0, 0, 0]]}}],
        "joints": [{"type": "prismatic", "name": "rail", "bodies": ["box"], "point": [0.0, 0.0, 0.0],
                    "axis": [1.0, 0.0, 0.0]}],
        "simulation": {"duration": 200.0, "output_interval": 1.0, "rtol": 1e-9, "atol": 1e-10},
    }


@pytest.mark.parametrize("engine", ["reference", "compiled"])
def test_a_body_released_in_a_current_tends_to_the_current_speed(engine):
    U, c, m = 1.5, 1.0e5, 2.0e6
    results = simulate(build_model(_sliding(U, c, m)), engine=engine)
    t = results["time"].values
    v = results["velocity"].sel(body="box", dof="surge").values
    expected = U - U / (1.0 + c * U * t / m)
    np.testing.assert_allclose(v, expected, atol=1e-5 * U)
    drag = results["force"].sel(body="box", dof="surge", source="current").values
    np.testing.assert_allclose(drag, c * (U - expected) ** 2, atol=1e-4 * c * U ** 2)
    assert drag[-1] < 0.01 * drag[0]


def test_gusty_wind_load_on_a_fixed_body_follows_the_recorded_wind_speed():
    c = 800.0
    data = {
        "name": "gusts",
        "environment": {"wind": {"speed": 25.0, "direction": 30.0, "spectrum": "npd", "seed": 4}},
        "bodies": [{"name": "platform", "mass": 1.0e6, "center_of_gravity": [0.0, 0.0, 0.0],
                    "radii_of_gyration": [5.0, 5.0, 5.0], "dry": True, "fixed": True,
                    "wind_load": {"table": _table(c), "relative_velocity": False}}],
        "simulation": {"duration": 300.0, "output_interval": 0.5, "ramp_duration": 20.0},
    }
    results = simulate(build_model(data))
    speed = results["wind_speed"].values
    assert speed.std() > 1.0                                      # there are gusts
    np.testing.assert_allclose(speed[0], 25.0)                    # ramped from the mean
    load = results["force"].sel(body="platform", source="wind")
    d = math.radians(30.0)
    np.testing.assert_allclose(load.sel(dof="surge").values, c * speed ** 2 * math.cos(d), rtol=1e-9)
    np.testing.assert_allclose(load.sel(dof="sway").values, c * speed ** 2 * math.sin(d), rtol=1e-9)


def test_frequency_domain_linearises_the_drag_about_the_current():
    # d/dv of c (U - v)^2 at v = 0 is -2 c U; of -B_q |v - U| (v - U) it is -2 B_q U
    from flotilla.frequency.linear import damping_matrix
    U, c, m, bq = 1.5, 1.0e5, 2.0e6, 3.0e4
    data = _sliding(U, c, m)
    data["bodies"][0]["additional_damping"] = {"linear": [7.0, 0, 0, 0, 0, 0], "quadratic": [bq, bq, 0, 0, 0, 0]}
    model = build_model(data)
    B = damping_matrix(model)
    np.testing.assert_allclose(B[0, 0], 7.0 + 2.0 * c * U + 2.0 * bq * U, rtol=1e-9)
    # the side force of the table is zero at every angle: no sway damping from the hull load, only
    # the quadratic damping's 2 B_q |u_y| = 0 (the current goes along x)
    np.testing.assert_allclose(B[1, 1], 0.0, atol=1e-6 * c)


def test_moordyn_line_across_a_current_passes_half_its_drag_to_each_end():
    # a taut line between a fixed body and an anchor at the same depth, the current across it:
    # by symmetry each end takes half of the drag 1/2 rho C_dn d U^2 L (MoorDyn's own Morison drag
    # on the nodes); the sag and the deflection (< 1 m over 100 m) change the normal velocity by
    # less than 1e-3, MoorDyn's lumped ends and the settling residual by about 1 %: tolerance 3 %
    pytest.importorskip("moordyn")
    rho, U, d, cdn, span = 1025.0, 1.0, 0.1, 1.2, 100.0
    data = {
        "name": "line_in_current",
        "environment": {"water_depth": 50.0, "water_density": rho, "gravity": 9.81,
                        "current": {"speed": U, "direction": 90.0}},
        "bodies": [{"name": "post", "mass": 1.0e6, "center_of_gravity": [0.0, 0.0, -10.0],
                    "radii_of_gyration": [5.0, 5.0, 5.0], "dry": True, "fixed": True}],
        "moordyn": {"line_types": [{"name": "wire", "diameter": d, "mass_per_length": 9.0, "ea": 1.0e7,
                                    "cdn": cdn, "cdt": 0.0}],
                    "lines": [{"name": "across", "type": "wire", "body": "post", "fairlead": [0.0, 0.0, -10.0],
                               "anchor": [span, 0.0, -10.0], "length": 0.99 * span, "segments": 10}],
                    "options": {"dtM": 0.0005}, "coupling_interval": 0.05, "settle_time": 20.0},
        "simulation": {"duration": 10.0, "output_interval": 0.5},
    }
    results = simulate(build_model(data))
    sway = results["force"].sel(body="post", dof="sway", source="connections").values
    drag = 0.5 * rho * cdn * d * U ** 2 * span
    np.testing.assert_allclose(sway[-5:].mean(), drag / 2, rtol=0.03)


def test_frequency_domain_holds_the_weathervane_stiffness_of_the_current_load():
    # c_mz(beta) tabulated every 5 deg from a sin(2 beta) [N m/(m/s)^2]; a flow along +x on a body
    # yawed by psi goes at beta = -psi in body axes: M_z = c_mz(-psi) U^2, so K_66 = -dM_z/dpsi =
    # c_mz'(0) U^2, the slope of the table's first interval, a sin(10 deg) / 5 deg (0.5 % below the
    # 2 a of the smooth curve); central differences of a piecewise-linear load: 1e-6
    from flotilla.frequency.linear import stiffness_matrix
    U, a = 1.5, 4.0e6
    data = _sliding(U, 1.0e5, 2.0e6)
    data["bodies"][0]["current_load"] = {"table": [[float(x), 0, 0, 0, 0, 0, a * math.sin(2 * math.radians(x))]
                                                   for x in range(0, 361, 5)]}
    K = stiffness_matrix(build_model(data))
    slope = a * math.sin(math.radians(10.0)) / math.radians(5.0)
    np.testing.assert_allclose(K[5, 5], slope * U ** 2, rtol=1e-6)
