"""Fenders (forces/fenders.py): compression only, zero force out of contact, viscous hysteresis
clipped at zero, regularised Coulomb friction, the exact deflection rate with a rotating fender
plane, mirror symmetry, action-reaction between bodies, the compiled kernels against the numpy
reference, and the analytic impact of a free mass on a linear fender located with the contact
event (issue 4: contact duration pi sqrt(m/k) and peak force v0 sqrt(k m) within 1 %)."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from flotilla.conventions import quaternion_to_matrix, rotation_matrix_from_euler
from flotilla.kinematics import Kinematics
from flotilla.forces.fenders import (accumulate_fenders, fender_event_values, fender_events, fender_forces,
                                     fender_model, pack)
from flotilla.forces.fenders import FenderState
from flotilla.forces.tables import Curve, curve_value

CONE = Curve.table([0.0, 10.0, 30.0, 50.0, 60.0, 70.0], [0.0, 4e5, 9e5, 1.0e6, 1.3e6, 2.5e6])   # % -> N
PNEUMATIC = Curve.polynomial([2e5, 0.0, 5e6])                                                   # m -> N


def _kin(position=(0, 0, 0), euler=(0, 0, 0), velocity=(0, 0, 0, 0, 0, 0)):
    return Kinematics(np.array([position], float), rotation_matrix_from_euler(*euler)[None],
                      np.array([velocity], float))


def _quay(curve=PNEUMATIC, percent=False, damping=0.0, friction=0.0, mirror=1.0, v_eps=0.01):
    """A hull point (2, 1, -1) of body 0 against a quay face x = 10 (normal -x), fender 1.5 m."""
    return fender_model(("f",), [0], [[2.0, mirror * 1.0, -1.0]], [-1], [[10.0, mirror * 3.0, 0.0]],
                        [[-1.0, 0.0, 0.0]], [curve], 1.5, percent=percent, damping=damping, friction=friction,
                        friction_velocity=v_eps)


def test_no_force_out_of_contact_and_compression_only():
    model = _quay(damping=1e6, friction=0.3)
    # hull point at x = 2 + 6 = 8: gap 2 m > 1.5 m, moving towards the quay fast: nothing
    kin = _kin(position=(6.0, 0, 0), velocity=(2.0, 1.0, 0, 0, 0, 0.1))
    forces, fn, d = fender_forces(model, kin)
    assert not forces.any() and fn[0] == 0.0 and d[0] == 0.0
    assert fender_events(model, kin)[0] == pytest.approx(0.5, rel=1e-14)
    # compressed by 0.4 m, at rest: the force pushes the body away from the quay (-x), curve(0.4)
    kin = _kin(position=(6.9, 0, 0))
    forces, fn, d = fender_forces(model, kin)
    expected = 2e5 * 0.4 + 5e6 * 0.4 ** 3        # tolerance 1e-12: one polynomial and a subtraction
    np.testing.assert_allclose([fn[0], d[0]], [expected, 0.4], rtol=1e-12)
    np.testing.assert_allclose(forces[0, :3], [-expected, 0, 0], rtol=1e-12)
    np.testing.assert_allclose(forces[0, 3:], np.cross([2.0, 1.0, -1.0], [-expected, 0, 0]), rtol=1e-12)
    assert fender_events(model, kin)[0] == pytest.approx(-0.4, rel=1e-12)


def test_hysteresis_damping_only_in_contact_and_never_pulling():
    c = 2e6
    model = _quay(damping=c)
    static = 2e5 * 0.4 + 5e6 * 0.4 ** 3
    loading = fender_forces(model, _kin(position=(6.9, 0, 0), velocity=(0.05, 0, 0, 0, 0, 0)))[1][0]
    unloading = fender_forces(model, _kin(position=(6.9, 0, 0), velocity=(-0.05, 0, 0, 0, 0, 0)))[1][0]
    # loading above, unloading below the static curve by c d' (plain arithmetic: 1e-12)
    np.testing.assert_allclose([loading, unloading], [static + c * 0.05, static - c * 0.05], rtol=1e-12)
    # leaving fast: c d' exceeds the elastic force; the fender does not pull
    forces, fn, d = fender_forces(model, _kin(position=(6.9, 0, 0), velocity=(-1.0, 0, 0, 0, 0, 0)))
    assert fn[0] == 0.0 and d[0] == pytest.approx(0.4) and not forces.any()


def test_deflection_in_percent_of_the_fender_height():
    model = _quay(curve=CONE, percent=True)
    # 0.6 m of a 1.5 m fender = 40 %: between the table points 30 % and 50 %
    fn = fender_forces(model, _kin(position=(7.1, 0, 0)))[1][0]
    assert fn == pytest.approx(9.5e5, rel=1e-12)


@pytest.mark.parametrize("vt", [(0.0, 0.003, 0.0), (0.0, 0.2, -0.1), (0.0, -5.0, 2.0)])
def test_friction_opposes_sliding_and_is_bounded(vt):
    mu, v_eps = 0.3, 0.01
    model = _quay(friction=mu, v_eps=v_eps)
    kin = _kin(position=(6.9, 0, 0), velocity=(0.0, *vt[1:], 0, 0, 0))
    forces, fn, _ = fender_forces(model, kin)
    tangential = forces[0, :3] - fn[0] * np.array([-1.0, 0, 0])
    assert tangential[0] == pytest.approx(0.0, abs=1e-9 * fn[0])
    v = np.array(vt)
    speed = np.linalg.norm(v)
    # anti-parallel to the sliding velocity (rounding only: 1e-12)
    np.testing.assert_allclose(np.cross(tangential, v), 0.0, atol=1e-12 * fn[0])
    assert np.dot(tangential, v) < 0
    magnitude = np.linalg.norm(tangential)
    assert magnitude < mu * fn[0]
    # the regularised law exactly: mu F_n |v_t| / sqrt(|v_t|^2 + v_eps^2)
    assert magnitude == pytest.approx(mu * fn[0] * speed / np.hypot(speed, v_eps), rel=1e-12)
    if speed > 100 * v_eps:    # far above v_eps it is Coulomb's mu F_n to within (v_eps / v)^2 / 2
        assert magnitude == pytest.approx(mu * fn[0], rel=0.5 * (v_eps / speed) ** 2 * 1.01)


def test_no_friction_without_sliding():
    model = _quay(friction=0.5)
    # a pure normal approach velocity: no tangential force
    forces = fender_forces(model, _kin(position=(6.9, 0, 0), velocity=(0.1, 0, 0, 0, 0, 0)))[0]
    np.testing.assert_allclose(forces[0, 1:3], 0.0, atol=1e-9)


def test_mirrored_geometry_gives_mirrored_forces():
    model, mirrored = _quay(damping=5e5, friction=0.3), _quay(damping=5e5, friction=0.3, mirror=-1.0)
    kin = _kin(position=(7.1, 0.2, 0.1), euler=(0.05, 0.1, 0.2), velocity=(0.05, 0.1, 0.02, 0.01, 0.02, 0.03))
    m = np.diag([1.0, -1.0, 1.0])
    mirror_kin = Kinematics(kin.position * [1, -1, 1], (m @ kin.rotation[0] @ m)[None],
                            kin.velocity * [1, -1, 1, -1, 1, -1])
    f = fender_forces(model, kin)[0][0]
    g = fender_forces(mirrored, mirror_kin)[0][0]
    assert np.abs(f[:3]).max() > 1e4 and abs(f[1]) > 1e3          # in contact, with friction
    # mirror y -> -y: forces (fx, -fy, fz), moments (-mx, my, -mz); rounding only: 1e-12
    np.testing.assert_allclose(g, f * np.array([1, -1, 1, -1, 1, -1]), rtol=1e-12, atol=1e-12 * np.abs(f).max())


# ---------------------------------------------------------------------------------------------
# two bodies
# ---------------------------------------------------------------------------------------------

def _ship_to_ship():
    """Body 0's side point against fenders hung from body 1 (normal -y in body 1's axes) and from
    the quay; body 1's point against a quay fender; a second contact from body 1 to body 0."""
    return fender_model(
        ("s1", "s2", "q0", "q1"), [0, 0, 0, 1], [[5.0, 10.0, 0.0], [-5.0, 10.0, -1.0], [0.0, -10.0, 0.0],
                                                [8.0, 10.0, 0.5]],
        [1, 1, -1, 0], [[5.0, -10.0, 0.0], [-5.0, -10.0, 0.0], [0.0, -12.5, 0.0], [8.0, -12.0, 0.0]],
        [[0.0, -1.0, 0.0], [0.1, -1.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
        [PNEUMATIC, CONE, Curve.linear(1e6), PNEUMATIC], [2.0, 2.0, 2.0, 1.0],
        percent=[False, True, False, False], damping=[1e5, 5e5, 0.0, 2e5], friction=[0.2, 0.3, 0.5, 0.0],
        friction_velocity=[0.01, 0.05, 0.01, 0.02])


BASE = np.array([[0.0, 0.0, 0.0], [0.0, 21.5, 0.0]])


def _random_kinematics(rng):
    q = rng.normal(size=(2, 4))
    q[:, 1:] *= 0.05
    q /= np.linalg.norm(q, axis=1)[:, None]
    return Kinematics(BASE + rng.normal(scale=0.5, size=(2, 3)), quaternion_to_matrix(q),
                      rng.normal(scale=[0.3, 0.3, 0.3, 0.02, 0.02, 0.02], size=(2, 6)))


def test_kernel_matches_reference_on_random_states():
    # same formulas, different operation order: rounding only, 1e-12 of the largest force
    model = _ship_to_ship()
    rng = np.random.default_rng(11)
    arrays = pack(model)
    contacts = 0
    for trial in range(40):
        kin = _random_kinematics(rng)
        expected, expected_fn, expected_d = fender_forces(model, kin)
        start = rng.normal(size=(2, 6))                  # the kernel ADDS to out
        out = start.copy()
        fn = np.full(model.count, np.nan)
        d = np.full(model.count, np.nan)
        accumulate_fenders(arrays, FenderState(fn, d, np.zeros((5, 3))), 0.0, kin.position, kin.rotation,
                           kin.velocity, out)
        scale = max(np.abs(expected).max(), 1.0)
        np.testing.assert_allclose(out - start, expected, rtol=1e-12, atol=1e-12 * scale)
        np.testing.assert_allclose(fn, expected_fn, rtol=1e-12, atol=1e-12 * max(expected_fn.max(), 1.0))
        np.testing.assert_allclose(d, expected_d, rtol=1e-12, atol=1e-14)
        events = np.full(model.count, np.nan)
        fender_event_values(arrays, kin.position, kin.rotation, events)
        np.testing.assert_allclose(events, fender_events(model, kin), rtol=1e-12, atol=1e-13)
        contacts += int((expected_fn > 0).sum())
    assert 20 < contacts < 150                           # contact and separation both exercised


def test_contact_between_bodies_is_action_reaction():
    model = _ship_to_ship()
    kin = Kinematics(BASE + [[0, 0.8, 0], [0, -0.3, 0]],
                     Rotation.from_euler("xyz", [[0.02, 0.03, 0.05], [-0.03, 0.02, 0.04]]).as_matrix(),
                     np.array([[0.1, 0.2, 0.0, 0.0, 0.01, 0.02], [-0.2, 0.0, 0.1, 0.01, 0.0, -0.01]]))
    pair = fender_model(("s1",), [0], [model.local_a[0]], [1], [model.local_b[0]], [model.normal_b[0]],
                        [PNEUMATIC], 2.0, damping=1e5, friction=0.2)
    f, fn, _ = fender_forces(pair, kin)
    assert fn[0] > 1e4
    np.testing.assert_allclose(f[0, :3], -f[1, :3], rtol=1e-12)
    # both forces act at the contact point: no net moment about the origin (rounding: 1e-12)
    total = sum(np.cross(kin.position[b], f[b, :3]) + f[b, 3:] for b in range(2))
    np.testing.assert_allclose(total, 0.0, atol=1e-12 * np.abs(f).max() * 30)


def test_deflection_rate_is_exact_with_a_rotating_fender_plane():
    # F_n - curve(d) = c d': compare with a central difference of d along the rigid motion of both
    # bodies (h = 1e-5 s: truncation ~ h^2 d''' ~ 1e-10, rounding ~ 1e-16 / h: tolerance 1e-7)
    c = 1e6
    pair = fender_model(("s1",), [0], [[5.0, 10.0, 0.0]], [1], [[5.0, -10.0, 0.0]], [[0.0, -1.0, 0.0]],
                        [PNEUMATIC], 2.0, damping=c)
    position = BASE + [[0.0, 0.8, 0.0], [0.0, -0.3, 0.0]]
    rotation = Rotation.from_euler("xyz", [[0.02, 0.03, 0.05], [-0.03, 0.02, 0.04]]).as_matrix()
    velocity = np.array([[0.05, 0.02, 0.01, 0.01, -0.02, 0.03], [-0.03, -0.04, 0.02, 0.02, 0.01, -0.05]])

    def at(t):
        turn = Rotation.from_rotvec(velocity[:, 3:] * t).as_matrix()   # constant global angular velocity
        return Kinematics(position + velocity[:, :3] * t, turn @ rotation, velocity)

    fn, d = fender_forces(pair, at(0.0))[1:]
    h = 1e-5
    rate = (fender_forces(pair, at(h))[2][0] - fender_forces(pair, at(-h))[2][0]) / (2 * h)
    elastic = curve_value(PNEUMATIC, d[0])[0].item()
    assert abs(rate) > 0.01
    assert (fn[0] - elastic) / c == pytest.approx(rate, rel=1e-7)


# ---------------------------------------------------------------------------------------------
# analytic impact, contact located with the event function
# ---------------------------------------------------------------------------------------------

def _impact(k, m, v0, damping=0.0):
    """A free mass (one body, no water) from x = 0 at v0 towards a quay fender: surge only.

    Phases between events, as an event-locating integrator does: free flight until contact
    (fender_events falls through 0), contact until separation (rises through 0), free flight.
    """
    model = fender_model(("f",), [0], [[0.0, 0.0, 0.0]], [-1], [[10.0, 0.0, 0.0]], [[-1.0, 0.0, 0.0]],
                         [Curve.linear(k)], 1.0, damping=damping)

    def kin(y):
        return Kinematics(np.array([[y[0], 0.0, 0.0]]), np.eye(3)[None], np.array([[y[1], 0, 0, 0, 0, 0]]))

    def rhs(t, y):
        return [y[1], fender_forces(model, kin(y))[0][0, 0] / m]

    def event(t, y):
        return fender_events(model, kin(y))[0]

    event.terminal = True
    options = dict(method="DOP853", rtol=1e-11, atol=1e-12, dense_output=True)
    event.direction = -1.0
    approach = solve_ivp(rhs, (0.0, 100.0), [0.0, v0], events=event, **options)
    t_contact, y_contact = approach.t_events[0][0], approach.y_events[0][0]
    event.direction = 1.0
    contact = solve_ivp(rhs, (t_contact, t_contact + 100.0), y_contact, events=event, **options)
    t_separation, y_separation = contact.t_events[0][0], contact.y_events[0][0]
    samples = np.linspace(t_contact, t_separation, 4001)
    peak = max(fender_forces(model, kin(contact.sol(t)))[1][0] for t in samples)
    return t_contact, t_separation, y_separation[1], peak


def test_impact_on_a_linear_fender_matches_the_analytic_half_period():
    k, m, v0 = 1.0e6, 1.0e5, 0.5
    t_contact, t_separation, v_exit, peak = _impact(k, m, v0)
    assert t_contact == pytest.approx(9.0 / v0, rel=1e-9)        # free flight of 9 m at v0
    duration = t_separation - t_contact
    # issue 4's criterion: within 1 % (achieved ~1e-11 with rtol 1e-11; the peak is sampled on
    # 4001 points, a sampling error below 1e-7)
    assert duration == pytest.approx(np.pi * np.sqrt(m / k), rel=0.01)
    assert peak == pytest.approx(v0 * np.sqrt(k * m), rel=0.01)
    # and much tighter than the criterion (integration error and event location, ~1e-11:
    # tolerance 1e-8); energy is conserved by the undamped fender
    assert duration == pytest.approx(np.pi * np.sqrt(m / k), rel=1e-8)
    assert peak == pytest.approx(v0 * np.sqrt(k * m), rel=1e-6)
    assert v_exit == pytest.approx(-v0, rel=1e-8)


def test_damped_impact_releases_when_the_force_returns_to_zero():
    # Kelvin-Voigt with the clip: x = v0/wd exp(-z w t) sin(wd t) until F = k x + c x' = 0 at
    # tan(wd t*) = -2 z sqrt(1 - z^2) / (1 - 2 z^2); then free flight out to d = 0.
    # Tolerance 1e-7: integration error (rtol 1e-11) and the kink of the clipped force (achieved
    # ~2e-10).
    k, m, v0, zeta = 1.0e6, 1.0e5, 0.5, 0.1
    c = 2 * zeta * np.sqrt(k * m)
    w = np.sqrt(k / m)
    wd = w * np.sqrt(1 - zeta ** 2)
    t_star = (np.pi - np.arctan(2 * zeta * np.sqrt(1 - zeta ** 2) / (1 - 2 * zeta ** 2))) / wd
    x_star = v0 / wd * np.exp(-zeta * w * t_star) * np.sin(wd * t_star)
    v_star = v0 * np.exp(-zeta * w * t_star) * (np.cos(wd * t_star) - zeta * w / wd * np.sin(wd * t_star))
    t_contact, t_separation, v_exit, _ = _impact(k, m, v0, damping=c)
    assert v_star < 0 < x_star                                  # still compressed when released
    assert v_exit == pytest.approx(v_star, rel=1e-7)
    assert t_separation - t_contact == pytest.approx(t_star + x_star / -v_star, rel=1e-7)
    assert -v_exit / v0 < np.exp(-zeta * np.pi / np.sqrt(1 - zeta ** 2)) + 0.05   # restitution near the linear value
