"""Hull loads of current and wind (forces.current_and_wind): closed forms of the coefficient
law, the relative heading and velocity, the load point and the yaw-rate term; the compiled kernel
against the numpy reference on random states."""

import math

import numpy as np
import pytest

from flotilla.conventions import rotation_matrix_from_euler
from flotilla.forces.current_and_wind import FlowLoadModel, accumulate_flow_load, flow_load, new_state, pack
from flotilla.forces.excitation_grid import synthesise
from flotilla.kinematics import Kinematics


def _shield_arrays(pairs):
    """FlowLoadModel's shield_* arrays of pairs (body, by, angles_deg, factors, range)."""
    n_max = max([len(p[2]) for p in pairs], default=2)
    angles, factors = np.zeros((len(pairs), n_max)), np.zeros((len(pairs), n_max))
    for k, (_, _, a, f, _) in enumerate(pairs):
        angles[k, :len(a)], factors[k, :len(a)] = np.radians(a), f
        angles[k, len(a):] = np.radians(a[-1])
    return dict(shield_body=np.array([p[0] for p in pairs], dtype=np.int64),
                shield_by=np.array([p[1] for p in pairs], dtype=np.int64), shield_angles=angles,
                shield_counts=np.array([len(p[2]) for p in pairs], dtype=np.int64), shield_factors=factors,
                shield_range=np.array([p[4] for p in pairs], dtype=float))


def _model(tables, direction=0.0, speed=1.5, gust=None, load_point=None, yaw_rate=None, relative=None,
           factor=None, ramp=0.0, shields=()):
    """A FlowLoadModel over bodies with tables [(angles_deg, coefficients (n, 6))] (None: no load)."""
    n_bodies = len(tables)
    n_max = max(len(t[0]) for t in tables if t is not None)
    angles = np.zeros((n_bodies, n_max))
    coefficients = np.zeros((n_bodies, n_max, 6))
    counts = np.zeros(n_bodies, dtype=np.int64)
    for b, t in enumerate(tables):
        if t is None:
            continue
        n = len(t[0])
        angles[b, :n], coefficients[b, :n], counts[b] = np.radians(t[0]), t[1], n
        angles[b, n:] = angles[b, n - 1]
    return FlowLoadModel(
        name="current", direction=math.radians(direction), mean_speed=speed, gust=gust, ramp_duration=ramp,
        speed_factor=np.ones(n_bodies) if factor is None else np.asarray(factor, float),
        angles=angles, counts=counts, coefficients=coefficients,
        load_point=np.zeros((n_bodies, 3)) if load_point is None else np.asarray(load_point, float),
        yaw_rate=np.zeros(n_bodies) if yaw_rate is None else np.asarray(yaw_rate, float),
        relative=np.ones(n_bodies, bool) if relative is None else np.asarray(relative, bool),
        **_shield_arrays(list(shields)))


def _kinematics(euler=((0.0, 0.0, 0.0),), velocity=None):
    rotation = np.stack([rotation_matrix_from_euler(*e) for e in euler])
    n = len(euler)
    return Kinematics(np.zeros((n, 3)), rotation, np.zeros((n, 6)) if velocity is None else np.asarray(velocity, float))


def _cosine_table(step=10.0):
    """c_x = 1000 cos(beta), c_y = 2000 sin(beta), c_mz = 500 sin(2 beta) [N/(m/s)^2, N m/(m/s)^2]:
    OCIMF-like shapes, exactly periodic."""
    angles = np.arange(0.0, 360.0 + step / 2, step)
    b = np.radians(angles)
    c = np.zeros((len(angles), 6))
    c[:, 0], c[:, 1], c[:, 5] = 1000.0 * np.cos(b), 2000.0 * np.sin(b), 500.0 * np.sin(2 * b)
    return angles, c


def test_head_flow_gives_the_coefficient_times_the_speed_squared():
    model = _model([_cosine_table()], direction=0.0, speed=1.5)
    f = flow_load(model, 0.0, _kinematics())[0]
    np.testing.assert_allclose(f, [1000.0 * 1.5 ** 2, 0, 0, 0, 0, 0], atol=1e-9)


def test_beam_flow_on_a_turned_body_uses_the_relative_heading():
    # body yawed +90 deg, flow going +x: in body axes the flow goes at -90 deg (270 deg), so the
    # side force is c_y(270) = -2000 along the body's y axis, which points to global -x: +2000 along x
    model = _model([_cosine_table()], direction=0.0, speed=2.0)
    f = flow_load(model, 0.0, _kinematics([(0.0, 0.0, math.pi / 2)]))[0]
    np.testing.assert_allclose(f[:3], [2000.0 * 4.0, 0.0, 0.0], atol=1e-6)


def test_load_along_an_oblique_flow_interpolates_between_rows():
    # 45 deg flow on a 10 deg table: linear interpolation between the 40 and 50 deg rows
    model = _model([_cosine_table()], direction=45.0, speed=1.0)
    f = flow_load(model, 0.0, _kinematics())[0]
    b40, b50 = math.radians(40.0), math.radians(50.0)
    cx = 0.5 * 1000.0 * (math.cos(b40) + math.cos(b50))
    cy = 0.5 * 2000.0 * (math.sin(b40) + math.sin(b50))
    np.testing.assert_allclose(f[:2], [cx, cy], rtol=1e-12)


def test_a_body_moving_with_the_flow_feels_no_load_and_one_against_it_feels_more():
    model = _model([_cosine_table()], direction=0.0, speed=1.0)
    with_flow = flow_load(model, 0.0, _kinematics(velocity=[[1.0, 0, 0, 0, 0, 0]]))[0]
    np.testing.assert_allclose(with_flow, 0.0, atol=1e-12)
    against = flow_load(model, 0.0, _kinematics(velocity=[[-1.0, 0, 0, 0, 0, 0]]))[0]
    np.testing.assert_allclose(against[0], 1000.0 * 4.0)
    earth = _model([_cosine_table()], direction=0.0, speed=1.0, relative=[False])
    np.testing.assert_allclose(flow_load(earth, 0.0, _kinematics(velocity=[[1.0, 0, 0, 0, 0, 0]]))[0, 0], 1000.0)


def test_load_point_moves_the_moment_to_the_cog_and_yaw_rate_damps():
    point = np.array([[10.0, 0.0, -2.0]])
    model = _model([_cosine_table()], direction=90.0, speed=1.0, load_point=point, yaw_rate=[3.0e5])
    kin = _kinematics(velocity=[[0, 0, 0, 0, 0, 0.02]])
    f = flow_load(model, 0.0, kin)[0]
    force = np.array([0.0, 2000.0, 0.0])            # c_y(90) = 2000, c_x(90) = 0
    moment = np.array([0.0, 0.0, 0.0]) + np.cross(point[0], force)
    moment[2] -= 3.0e5 * 0.02 * 0.02
    np.testing.assert_allclose(f[:3], force, atol=1e-9)
    np.testing.assert_allclose(f[3:], moment, atol=1e-9)


def _random_case(rng, n_bodies=3, gusty=True):
    tables = []
    for b in range(n_bodies):
        if b == 1:
            tables.append(None)                      # a body without a load
            continue
        n = rng.integers(5, 20)
        start = rng.uniform(-180.0, 0.0)
        inner = np.sort(rng.uniform(start, start + 360.0, n - 2))
        angles = np.concatenate([[start], inner, [start + 360.0]])
        c = rng.normal(size=(n, 6)) * 1e3
        c[-1] = c[0]
        tables.append((angles, c))
    gust = None
    if gusty:
        omega = np.linspace(0.05, 2.0, 40)
        amplitude = rng.normal(size=40) + 1j * rng.normal(size=40)
        gust = synthesise(omega, 0.1 * amplitude[:, None], 30.0)
    factors = rng.uniform(0.2, 1.0, 7)
    factors[-1] = factors[0]
    shields = [(0, 1, np.linspace(-90.0, 270.0, 7), factors, 1e3), (0, 2, [0.0, 180.0, 360.0], [0.3, 1.0, 0.3], 50.0),
               (2, 0, [0.0, 90.0, 360.0], [0.5, 0.9, 0.5], np.inf)]
    return _model(tables, direction=rng.uniform(0, 360), speed=3.0, gust=gust,
                  load_point=rng.normal(size=(n_bodies, 3)) * 5, yaw_rate=rng.uniform(0, 1e4, n_bodies),
                  relative=rng.uniform(size=n_bodies) < 0.7, factor=rng.uniform(0.5, 1.5, n_bodies), ramp=10.0,
                  shields=shields)


@pytest.mark.parametrize("gusty", [False, True])
def test_compiled_kernel_matches_the_reference_on_random_states(gusty):
    rng = np.random.default_rng(5)
    model = _random_case(rng, gusty=gusty)
    arrays, state = pack(model), new_state(model)
    for _ in range(20):
        euler = rng.uniform(-1.0, 1.0, (3, 3)) * np.array([0.5, 0.5, 3.0])
        kin = _kinematics(euler, velocity=rng.normal(size=(3, 6)))
        kin = Kinematics(rng.normal(size=(3, 3)) * 40.0, kin.rotation, kin.velocity)
        t = rng.uniform(0.0, 30.0)
        expected = flow_load(model, t, kin)
        out = np.zeros((3, 6))
        accumulate_flow_load(arrays, state, t, kin.position, kin.rotation, kin.velocity, out)
        np.testing.assert_allclose(out, expected, rtol=1e-10, atol=1e-8 * np.abs(expected).max())
        np.testing.assert_array_equal(out[1], 0.0)


def test_gusts_are_ramped_and_the_mean_is_steady():
    omega = np.array([0.3])
    gust = synthesise(omega, np.array([[2.0 + 0j]]), 40.0)
    model = _model([_cosine_table()], speed=10.0, gust=gust, ramp=20.0)
    np.testing.assert_allclose(model.speed(0.0), 10.0)               # the ramp is zero at t = 0
    t = np.array([25.0, 31.0])
    np.testing.assert_allclose(model.speed(t), 10.0 + 2.0 * np.cos(0.3 * t), rtol=1e-6)
    assert model.steady().speed(31.0) == 10.0


def test_shielding_reduces_the_load_of_a_body_in_the_lee():
    # body 1 shielded by body 0: factor 0.4 directly downstream, 1 abeam, interpolated between;
    # beyond 100 m no shielding
    table = [0.0, 90.0, 270.0, 360.0], [0.4, 1.0, 1.0, 0.4]
    shields = [(1, 0, table[0], table[1], 100.0)]
    model = _model([_cosine_table(), _cosine_table()], direction=0.0, speed=1.0, shields=shields)

    def load(position):
        kin = _kinematics([(0, 0, 0), (0, 0, 0)])
        return flow_load(model, 0.0, Kinematics(np.asarray(position, float), kin.rotation, kin.velocity))

    downstream = load([[0, 0, 0], [60.0, 0, 0]])
    np.testing.assert_allclose(downstream[:, 0], [1000.0, 400.0])          # the upstream body is not shielded
    oblique = load([[0, 0, 0], [30.0, 30.0, 0]])                           # 45 deg: halfway to abeam
    np.testing.assert_allclose(oblique[1, 0], 1000.0 * 0.7)
    far = load([[0, 0, 0], [150.0, 0, 0]])
    np.testing.assert_allclose(far[1, 0], 1000.0)
