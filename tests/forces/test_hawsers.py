"""Characteristic curves (forces/tables.py) and hawsers (forces/hawsers.py): table and polynomial
evaluation and validation, pretension at rest, tension only, damping only while taut, the
break and slack events, mirror symmetry, action-reaction, and the compiled kernels against the
numpy references on random states."""

import math

import numpy as np
import pytest

from flotilla.conventions import quaternion_to_matrix, rotation_matrix_from_euler
from flotilla.kinematics import Kinematics
from flotilla.forces.hawsers import (accumulate_hawsers, hawser_event_values, hawser_events, hawser_force,
                                     hawser_model, hawser_tensions, pack)
from flotilla.forces.hawsers import HawserState
from flotilla.forces.tables import (Curve, check_polynomial, check_table, curve_value, evaluate_curve,
                                    evaluate_packed, invert_curve, pack_curves)

# ---------------------------------------------------------------------------------------------
# curves
# ---------------------------------------------------------------------------------------------


def _compiled(curve, x):
    return np.array([evaluate_curve(curve.kind, curve.x, curve.y, curve.coefficients, float(v)) for v in x]).T


def test_table_interpolates_and_extrapolates_with_the_last_slope():
    # values are exact binary fractions: tolerance 1e-14 (rounding of one multiply-add only)
    curve = Curve.table([0.0, 1.0, 2.0, 4.0], [0.0, 10.0, 40.0, 50.0])
    x = np.array([-1.0, 0.0, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0])
    y_expected = [0.0, 0.0, 5.0, 10.0, 25.0, 40.0, 45.0, 50.0, 60.0]
    slope_expected = [0.0, 10.0, 10.0, 30.0, 30.0, 5.0, 5.0, 5.0, 5.0]   # right-hand slope at breakpoints
    for y, slope in (curve_value(curve, x), _compiled(curve, x)):
        np.testing.assert_allclose(y, y_expected, rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose(slope, slope_expected, rtol=1e-14)


def test_polynomial_with_and_without_a_validity_limit():
    # T = a e + b e^2 + c e^3 (e in %); closed-form values, tolerance 1e-13 (Horner rounding)
    a, b, c = 2.0e5, 3.0e4, -1.0e3
    curve = Curve.polynomial([a, b, c], x_max=10.0)
    x = np.array([0.0, 2.0, 10.0, 12.0])
    poly = lambda e: a * e + b * e ** 2 + c * e ** 3  # noqa: E731
    dpoly = lambda e: a + 2 * b * e + 3 * c * e ** 2  # noqa: E731
    y_expected = [0.0, poly(2.0), poly(10.0), poly(10.0) + 2.0 * dpoly(10.0)]
    slope_expected = [a, dpoly(2.0), dpoly(10.0), dpoly(10.0)]
    for y, slope in (curve_value(curve, x), _compiled(curve, x)):
        np.testing.assert_allclose(y, y_expected, rtol=1e-13)
        np.testing.assert_allclose(slope, slope_expected, rtol=1e-13)
    unbounded = Curve.polynomial([1.0, 0.0, 2.0])
    np.testing.assert_allclose(_compiled(unbounded, [3.0]).ravel(), [57.0, 55.0], rtol=1e-14)
    # the inverse recovers the argument to machine precision (brentq with xtol ~ 1e-15)
    assert invert_curve(curve, poly(4.5)) == pytest.approx(4.5, rel=1e-13)
    assert invert_curve(Curve.table([0, 1, 2], [0, 10, 40]), 70.0) == pytest.approx(3.0, rel=1e-13)


def test_packed_curves_evaluate_like_single_curves():
    curves = [Curve.table([0, 1, 3], [0, 2, 3]), Curve.polynomial([1.0, 0.5], x_max=2.0), Curve.linear(7.0),
              Curve.table([0, 0.5], [0, 1])]
    packed = pack_curves(curves)
    for i, curve in enumerate(curves):
        for x in (0.0, 0.3, 1.7, 5.0):
            got = evaluate_packed(i, packed.kind, packed.x, packed.y, packed.offset, packed.coefficients,
                                  packed.coefficient_offset, x)
            np.testing.assert_allclose(got, [v.item() for v in curve_value(curve, x)], rtol=1e-15)   # same arithmetic
        back = packed.curve(i)
        assert back.kind == curve.kind and np.array_equal(back.coefficients, curve.coefficients)


@pytest.mark.parametrize("x, y, message", [
    ([0, 1, 0.5], [0, 1, 2], "strictly increasing"),
    ([0, 1, 1], [0, 1, 2], "strictly increasing"),
    ([0, 1, 2], [0, 2, 1], "must not decrease"),
    ([0.5, 1, 2], [0, 1, 2], r"start at \(0, 0\)"),
    ([0, 1, 2], [1, 2, 3], r"start at \(0, 0\)"),
    ([0, 1, 2], [0, -1, 2], "negative value y"),
    ([-1, 0, 1], [0, 0, 1], "negative value x"),
    ([0, np.nan, 2], [0, 1, 2], "finite"),
    ([0, 1, 2], [0, 1, np.inf], "finite"),
    ([0], [0], "at least 2 points"),
    ([0, 1, 2], [0, 1], "same length"),
])
def test_check_table_rejects_bad_tables(x, y, message):
    with pytest.raises(ValueError, match=message) as info:
        check_table(x, y, "hawser 'h1'")
    assert "hawser 'h1'" in str(info.value)


@pytest.mark.parametrize("coefficients, x_max, message", [
    ([], math.inf, "coefficients"),
    ([0.0, 0.0], math.inf, "all coefficients are zero"),
    ([1.0, np.nan], math.inf, "finite"),
    ([1.0, -1.0], math.inf, "highest term is negative"),
    ([1.0, -1.0], 2.0, "decreases"),
    ([-1.0], math.inf, "highest term"),
    ([3.0, -10.0, 1.0], math.inf, "decreases"),
    ([1.0], 0.0, "x_max must be positive"),
])
def test_check_polynomial_rejects_decreasing_fits(coefficients, x_max, message):
    with pytest.raises(ValueError, match=message):
        check_polynomial(coefficients, "rope", x_max)


def test_check_polynomial_accepts_a_fit_within_its_range():
    check_polynomial([1.0, -1.0], "rope", 0.5)             # y' = 1 - 2 x >= 0 up to 0.5
    check_polynomial([0.0, 1.0, 0.0, 1.0], "rope")          # y' = 2 x + 4 x^3, zero only at 0
    check_polynomial([3.0, -3.0, 1.0], "rope")              # y' = 3 (x - 1)^2: touches 0 at 1


# ---------------------------------------------------------------------------------------------
# hawsers
# ---------------------------------------------------------------------------------------------

TABLE = Curve.table([0.0, 0.5, 1.0, 2.0], [0.0, 1.0e5, 3.0e5, 8.0e5])        # elongation [m] -> N
ROPE = Curve.polynomial([2.0e5, 3.0e4, -1.0e3], x_max=15.0)                  # strain [%] -> N


def _kin(position=(0, 0, 0), euler=(0, 0, 0), velocity=(0, 0, 0, 0, 0, 0)):
    return Kinematics(np.array([position], float), rotation_matrix_from_euler(*euler)[None],
                      np.array([velocity], float))


def _single(curve=TABLE, strain=False, damping=0.0, breaking_load=0.0, pretension=2.0e5, mirror=1.0):
    return hawser_model(("h",), [0], [[1.0, mirror * 2.0, 0.5]], [-1], [[41.0, mirror * 2.0, 0.5]], [curve],
                        _kin(), pretension=pretension, strain=strain, damping=damping,
                        breaking_load=breaking_load)


@pytest.mark.parametrize("curve, strain", [(TABLE, False), (ROPE, True)])
def test_pretension_at_rest(curve, strain):
    # L0 is solved with brentq to ~1e-15 relative; the tension's error is that times the
    # stiffness-length ratio (~L/e ~ 100): tolerance 1e-10
    model = _single(curve, strain, pretension=2.0e5)
    kin = _kin()
    np.testing.assert_allclose(hawser_tensions(model, kin, model.no_breaks()), [2.0e5], rtol=1e-10)
    f = hawser_force(model, kin, model.no_breaks())[0]
    np.testing.assert_allclose(f[:3], [2.0e5, 0, 0], rtol=1e-10)                     # towards the bollard
    np.testing.assert_allclose(f[3:], np.cross([1.0, 2.0, 0.5], [2.0e5, 0, 0]), rtol=1e-10)
    if strain:   # strain = 100 e / L0 hits the polynomial's value 2e5 N
        e = 40.0 - model.unstretched_length[0]
        assert 100 * e / model.unstretched_length[0] == pytest.approx(invert_curve(ROPE, 2.0e5), rel=1e-12)
    else:        # 2e5 N is at 0.75 m on the table
        assert model.unstretched_length[0] == pytest.approx(40.0 - 0.75, rel=1e-14)


def test_given_unstretched_length_and_bad_pretension():
    model = hawser_model(("h",), [0], [[0.0, 0, 0]], [-1], [[10.0, 0, 0]], [TABLE], _kin(), unstretched_length=9.0)
    assert hawser_tensions(model, _kin(), model.no_breaks())[0] == pytest.approx(3.0e5, rel=1e-14)
    with pytest.raises(ValueError, match="breaking load"):
        _single(pretension=5e5, breaking_load=4e5)
    with pytest.raises(ValueError, match="longer than the line"):
        hawser_model(("h",), [0], [[0.0, 0, 0]], [-1], [[0.5, 0, 0]], [TABLE], _kin(), pretension=3e5)


def test_tension_only_line_goes_slack():
    model = _single()
    for dx in (0.75, 1.0, 5.0):                         # moved towards the bollard: e <= 0
        kin = _kin(position=(dx, 0, 0), velocity=(0.3, 0, 0, 0, 0, 0))
        assert hawser_tensions(model, kin, model.no_breaks())[0] == 0.0
        assert not hawser_force(model, kin, model.no_breaks()).any()
    stretched = _kin(position=(-0.25, 0, 0))             # e = 1.0 m: 3e5 N (a table point, exact)
    assert hawser_tensions(model, stretched, model.no_breaks())[0] == pytest.approx(3.0e5, rel=1e-12)


def test_damping_acts_only_while_taut():
    c = 1.0e6
    model = _single(damping=c)
    # taut, stretching at 0.1 m/s: T = T_static + c e'; tolerance 1e-12 (plain arithmetic)
    kin = _kin(velocity=(-0.1, 0, 0, 0, 0, 0))
    assert hawser_tensions(model, kin, model.no_breaks())[0] == pytest.approx(2.0e5 + c * 0.1, rel=1e-12)
    # taut, shortening fast: the damping would push, the tension is clipped at zero
    kin = _kin(velocity=(0.5, 0, 0, 0, 0, 0))
    assert hawser_tensions(model, kin, model.no_breaks())[0] == 0.0
    # slack and stretching: no damping force before the line is taut
    kin = _kin(position=(1.0, 0, 0), velocity=(-0.5, 0, 0, 0, 0, 0))
    assert hawser_tensions(model, kin, model.no_breaks())[0] == 0.0
    # a rotation rate alone stretches the line through the lever arm: e' = (r/l) . (omega x arm)
    kin = _kin(velocity=(0, 0, 0, 0, 0, 0.01))           # omega_z x (1, 2, 0.5) = (-0.02, 0.01, 0)
    assert hawser_tensions(model, kin, model.no_breaks())[0] == pytest.approx(2.0e5 + c * 0.02, rel=1e-12)


def test_break_and_slack_events_change_sign():
    model = _single(breaking_load=6.0e5)
    broken = model.no_breaks()
    positions = np.linspace(1.5, -2.0, 36)                # from slack to beyond the breaking load
    events = np.array([hawser_events(model, _kin(position=(x, 0, 0)), broken)[0] for x in positions])
    # column 0 is the elongation, column 1 tension minus breaking load: both continuous, increasing
    assert np.all(np.diff(events[:, 0]) > 0) and np.all(np.diff(events[:, 1]) >= 0)
    assert events[0, 0] < 0 < events[-1, 0] and events[0, 1] < 0 < events[-1, 1]
    np.testing.assert_allclose(events[:, 0], 0.75 - positions, rtol=1e-12, atol=1e-12)
    # continuity: the largest jump between neighbours is bounded by the steepest slope times the step
    assert np.max(np.abs(np.diff(events[:, 1]))) <= 5.0e5 * 0.1 + 1e-6
    # where the event crossed, the line breaks: the caller sets the state, the line is gone
    kin = _kin(position=(-2.0, 0, 0))
    broken[0] = True
    assert hawser_tensions(model, kin, broken)[0] == 0.0 and not hawser_force(model, kin, broken).any()
    assert hawser_events(model, kin, broken)[0, 1] == -6.0e5
    # no breaking load: the break event is a constant -1
    assert hawser_events(_single(), kin, np.zeros(1, bool))[0, 1] == -1.0


def test_mirrored_hawser_gives_mirrored_force():
    model, mirrored = _single(damping=1e5), _single(damping=1e5, mirror=-1.0)
    kin = _kin(position=(-0.3, 0.2, 0.1), euler=(0.05, 0.1, 0.2), velocity=(-0.1, 0.05, 0.02, 0.01, 0.02, 0.03))
    m = np.diag([1.0, -1.0, 1.0])
    mirror_kin = Kinematics(kin.position * [1, -1, 1], (m @ kin.rotation[0] @ m)[None],
                            kin.velocity * [1, -1, 1, -1, 1, -1])
    f = hawser_force(model, kin, model.no_breaks())[0]
    g = hawser_force(mirrored, mirror_kin, mirrored.no_breaks())[0]
    assert np.abs(f[:3]).max() > 1e5
    # mirror y -> -y: forces (fx, -fy, fz), moments (-mx, my, -mz); rounding only: 1e-12
    np.testing.assert_allclose(g, f * np.array([1, -1, 1, -1, 1, -1]), rtol=1e-12, atol=1e-12 * np.abs(f).max())


# ---------------------------------------------------------------------------------------------
# compiled kernels against the numpy reference
# ---------------------------------------------------------------------------------------------

def _two_body_lines():
    """Lines body 0 - earth, body 1 - earth, body 0 - body 1 and body 1 - body 0, with table,
    polynomial and strain curves, damping and breaking loads."""
    rest = Kinematics(np.array([[0.0, 0.0, 0.0], [30.0, 5.0, 0.0]]), np.stack([np.eye(3)] * 2), np.zeros((2, 6)))
    body_a = [0, 1, 0, 1, 0, 1]
    body_b = [-1, -1, 1, 0, -1, 0]
    local_a = [[10.0, 4.0, 2.0], [-8.0, -3.0, 1.5], [12.0, 2.0, 1.0], [-10.0, -4.0, 2.0], [-10.0, 5.0, 1.0],
               [5.0, 8.0, 0.0]]
    local_b = [[60.0, 40.0, 0.0], [80.0, -40.0, -5.0], [-11.0, 0.0, 1.0], [11.0, -3.0, 2.0], [-70.0, 30.0, -2.0],
               [3.0, 9.0, 0.5]]
    curves = [TABLE, ROPE, Curve.table([0, 0.2, 0.6, 1.5], [0, 2e4, 2e5, 9e5]), Curve.polynomial([3e5, 2e5]),
              Curve.linear(4e5), ROPE]
    return hawser_model([f"h{i}" for i in range(6)], body_a, local_a, body_b, local_b, curves, rest,
                        pretension=[2e5, 1.5e5, 1e5, 5e4, 3e5, 2e5], strain=[False, True, False, False, False, True],
                        damping=[1e5, 0.0, 2e5, 5e4, 0.0, 3e5], breaking_load=[1e6, 0.0, 8e5, 0.0, 2e6, 1.2e6])


def _random_kinematics(rng, base):
    q = rng.normal(size=(2, 4))
    q[:, 1:] *= 0.15                                     # moderate rotations, up to ~30 deg
    q /= np.linalg.norm(q, axis=1)[:, None]
    return Kinematics(base + rng.normal(scale=0.6, size=(2, 3)), quaternion_to_matrix(q),
                      rng.normal(scale=[0.5, 0.5, 0.5, 0.02, 0.02, 0.02], size=(2, 6)))


def test_kernel_matches_reference_on_random_states():
    # same formulas, different operation order: rounding only, 1e-12 of the largest force
    model = _two_body_lines()
    rng = np.random.default_rng(2024)
    base = np.array([[0.0, 0.0, 0.0], [30.0, 5.0, 0.0]])
    taut = slack = 0
    arrays = pack(model)
    for trial in range(40):
        kin = _random_kinematics(rng, base)
        broken = rng.random(model.count) < 0.15
        expected = hawser_force(model, kin, broken)
        expected_t = hawser_tensions(model, kin, broken)
        start = rng.normal(size=(2, 6))                  # the kernel ADDS to out
        out = start.copy()
        tensions = np.full(model.count, np.nan)
        accumulate_hawsers(arrays, HawserState(broken, tensions, np.zeros((4, 3))), 0.0, kin.position, kin.rotation,
                           kin.velocity, out)
        scale = max(np.abs(expected).max(), 1.0)
        np.testing.assert_allclose(out - start, expected, rtol=1e-12, atol=1e-12 * scale)
        np.testing.assert_allclose(tensions, expected_t, rtol=1e-12, atol=1e-12 * max(expected_t.max(), 1.0))
        events = np.full((model.count, 2), np.nan)
        hawser_event_values(arrays, kin.position, kin.rotation, kin.velocity, broken, events)
        np.testing.assert_allclose(events, hawser_events(model, kin, broken), rtol=1e-12, atol=1e-9)
        taut += int((expected_t > 0).sum())
        slack += int((expected_t == 0).sum())
    assert taut > 50 and slack > 20                      # both regimes were exercised


def test_lines_between_bodies_are_action_reaction():
    model = hawser_model(("c",), [0], [[12.0, 2.0, 1.0]], [1], [[-11.0, 0.0, 1.0]], [TABLE],
                         Kinematics(np.array([[0.0, 0, 0], [30.0, 5.0, 0]]), np.stack([np.eye(3)] * 2),
                                    np.zeros((2, 6))), pretension=3e5, damping=1e5)
    kin = _random_kinematics(np.random.default_rng(7), np.array([[0.0, 0, 0], [30.0, 5.0, 0]]))
    f = hawser_force(model, kin, model.no_breaks())
    assert np.abs(f[0, :3]).max() > 1e4
    np.testing.assert_allclose(f[0, :3], -f[1, :3], rtol=1e-12)
    total = sum(np.cross(kin.position[b], f[b, :3]) + f[b, 3:] for b in range(2))   # moment about the origin
    np.testing.assert_allclose(total, 0.0, atol=1e-12 * np.abs(f).max() * 50)
