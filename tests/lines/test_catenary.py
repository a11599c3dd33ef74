"""Elastic catenary of one line (Jonkman 2007): against MoorPy's ``catenary`` (issue 4's
tolerance 0.5 %, observed agreement ~1e-8), robustness over random lines, warm starts,
multi-segment lines, the profile, and the error messages."""

import contextlib
import io
import math

import numpy as np
import pytest
from numba import njit

from flotilla.errors import FlotillaError
from flotilla.lines import LineError, LineInputError, solve_catenary
from flotilla.lines.catenary import solve_line
from support.paths import optional_module

ISSUE_TOLERANCE = 5e-3        # issue 4: fairlead H and V within 0.5 % of MoorPy


@pytest.fixture
def moorpy_catenary(monkeypatch):
    """MoorPy's solver, with its stray ``breakpoint()`` calls disabled and its prints muted."""
    moorpy = optional_module("moorpy.Catenary")
    monkeypatch.setenv("PYTHONBREAKPOINT", "0")

    def solve(X, Z, L, w, EA, CB=0.0, depth=0.0):
        with contextlib.redirect_stdout(io.StringIO()):
            fa = moorpy.catenary(X, Z, L, EA, w, CB=CB, Tol=1e-8, MaxIter=200, depth=depth)
        # MoorPy: (FxA, FzA, FxB, FzB) = (H_A, V_A, -H, -V_F)
        return np.array([-fa[2], -fa[3], fa[0], fa[1]]), fa[4]["ProfileType"]
    return solve


def _forces(solution):
    return np.array([solution.horizontal_force, solution.vertical_force,
                     solution.anchor_horizontal_force, solution.anchor_vertical_force])


# name: (X, Z, L, w, EA, seabed_contact, friction, MoorPy CB, MoorPy depth, expected regime)
CASES = {
    # anchor 100 m above the seabed, sagging 39 m below it: V_A < 0
    "suspended_slack": (300.0, 150.0, 400.0, 800.0, 5e8, False, 0.0, -100.0, 0.0, "suspended"),
    "touchdown": (800.0, 180.0, 850.0, 1100.0, 7.5e8, True, 0.0, 0.0, 0.0, "touchdown"),
    "touchdown_friction": (800.0, 180.0, 850.0, 1100.0, 7.5e8, True, 0.5, 0.5, 0.0, "touchdown"),
    # friction takes the whole tension before the anchor (H_A = 0, Jonkman's x_B > 0)
    "friction_zero_anchor_tension": (780.0, 180.0, 850.0, 1100.0, 7.5e8, True, 1.0, 1.0, 0.0, "touchdown"),
    "taut_raised_anchor": (300.0, 150.0, 330.0, 800.0, 5e8, False, 0.0, -50.0, 0.0, "suspended"),
    "taut_from_seabed": (835.0, 180.0, 850.0, 1100.0, 7.5e8, True, 0.0, 0.0, 0.0, "suspended"),
    "polyester_taut": (600.0, 200.0, 620.0, 60.0, 1.2e8, True, 0.0, 0.0, 0.0, "suspended"),
    "nearly_vertical": (2.0, 150.0, 149.5, 800.0, 5e8, True, 0.0, 0.0, 0.0, "suspended"),
    # MoorPy needs a sea surface far away, else it lays a buoyant line against a "ceiling"
    "buoyant": (300.0, 150.0, 400.0, -200.0, 5e7, True, 0.0, 0.0, 1e5, "suspended"),
    "slack_hanging": (100.0, 150.0, 400.0, 800.0, 5e8, True, 0.3, 0.3, 0.0, "slack_hanging"),
    "on_seabed_taut": (100.05, 0.0, 100.0, 1000.0, 1e8, True, 0.5, 0.5, 0.0, "on_seabed"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_against_moorpy(case, moorpy_catenary):
    X, Z, L, w, EA, contact, friction, CB, depth, regime = CASES[case]
    ours = solve_catenary(X, Z, L, w, EA, seabed_contact=contact, friction=friction, name=case)
    theirs, _ = moorpy_catenary(X, Z, L, w, EA, CB=CB, depth=depth)
    assert ours.regime == regime
    scale = ours.fairlead_tension
    error = np.abs(_forces(ours) - theirs) / scale
    assert error.max() <= ISSUE_TOLERANCE
    assert error.max() <= 1e-6, f"{case}: {error}"       # observed: <= 3e-9
    if case.startswith("taut"):
        assert ours.is_taut and ours.anchor_vertical_force > 0.0
    if case == "friction_zero_anchor_tension":
        assert ours.anchor_horizontal_force == 0.0
    if case == "touchdown_friction":
        # Jonkman: H_A = H - cb w L_B when positive
        expected = ours.horizontal_force - friction * w * ours.grounded_length
        assert ours.anchor_horizontal_force == pytest.approx(expected, rel=1e-12)


def test_vertical_line_matches_moorpy_vertical_approximation(moorpy_catenary):
    # X / Z < 1e-4: MoorPy takes the line as vertical (H = 0); ours keeps a tiny H
    X, Z, L, w, EA = 0.005, 150.0, 149.9, 800.0, 5e8
    ours = solve_catenary(X, Z, L, w, EA, seabed_contact=False)
    theirs, profile = moorpy_catenary(X, Z, L, w, EA, CB=-10.0)
    assert profile == 6
    scale = ours.fairlead_tension
    assert abs(ours.vertical_force - theirs[1]) <= 1e-5 * scale
    assert abs(ours.anchor_vertical_force - theirs[3]) <= 1e-5 * scale
    assert ours.horizontal_force < 1e-4 * ours.vertical_force


def _random_line(rng):
    Z = rng.uniform(5.0, 500.0)
    X = Z * 10 ** rng.uniform(-3.0, 1.0)
    L = math.hypot(X, Z) * rng.uniform(0.97, 2.0)
    w = rng.choice([1.0, 1.0, 1.0, -1.0]) * 10 ** rng.uniform(0.0, 3.5)
    EA = 10 ** rng.uniform(6.0, 9.5)
    contact = bool(rng.random() < 0.7)
    friction = float(rng.choice([0.0, 0.3, 1.0])) if contact else 0.0
    return X, Z, L, w, EA, contact, friction


def test_random_lines_against_moorpy(moorpy_catenary):
    rng = np.random.default_rng(2024)
    compared = 0
    worst = 0.0
    for _ in range(50):
        X, Z, L, w, EA, contact, friction = _random_line(rng)
        ours = solve_catenary(X, Z, L, w, EA, seabed_contact=contact, friction=friction)
        CB = friction if contact else -1e4
        theirs, profile = moorpy_catenary(X, Z, L, w, EA, CB=CB, depth=1e5 if w < 0 else 0.0)
        if contact and w > 0 and profile == 1 and theirs[3] < 0.0:
            # MoorPy's shortcut for steep lines forces a suspended shape that dips below the
            # seabed (V_A < 0) even though the anchor lies on it: not comparable
            continue
        compared += 1
        error = np.abs(_forces(ours) - theirs).max() / ours.fairlead_tension
        worst = max(worst, error)
    assert compared >= 45
    assert worst <= ISSUE_TOLERANCE
    assert worst <= 1e-6                                   # observed: 5e-8


def test_robustness_sweep_closes_and_balances():
    """2000 random lines (slack to taut, buoyant, stiff to soft, with friction): all converge,
    the profile ends at the fairlead, and the line is in equilibrium."""
    rng = np.random.default_rng(7)
    regimes = set()
    for _ in range(2000):
        X, Z, L, w, EA, contact, friction = _random_line(rng)
        s = solve_catenary(X, Z, L, w, EA, seabed_contact=contact, friction=friction)
        regimes.add(s.regime)
        W = w * L
        if s.regime == "suspended":
            assert s.anchor_horizontal_force == s.horizontal_force
            assert s.vertical_force - s.anchor_vertical_force == pytest.approx(W, rel=1e-12, abs=1e-9 * abs(W))
        elif s.regime == "touchdown":
            expected = max(s.horizontal_force - friction * w * s.grounded_length, 0.0)
            assert s.anchor_horizontal_force == pytest.approx(expected, rel=1e-9, abs=1e-9 * W)
            assert s.vertical_force == pytest.approx(w * (L - s.grounded_length), rel=1e-9)
        if s.regime != "slack_hanging":           # (its slack seabed part is drawn squeezed)
            p = s.profile(5)
            assert abs(p.x[-1] - X) <= 1e-7 * L and abs(p.z[-1] - Z) <= 1e-7 * L
    assert regimes == {"suspended", "touchdown", "slack_hanging"}


def test_warm_start_converges_in_few_iterations():
    cold = solve_catenary(800.0, 180.0, 850.0, 1100.0, 7.5e8, friction=0.5)
    moved = solve_catenary(800.2, 180.1, 850.0, 1100.0, 7.5e8, friction=0.5)
    warm = solve_catenary(800.2, 180.1, 850.0, 1100.0, 7.5e8, friction=0.5,
                          warm_start=(cold.horizontal_force, cold.vertical_force))
    assert warm.iterations <= 3 < moved.iterations
    np.testing.assert_allclose(_forces(warm), _forces(moved), rtol=1e-9)
    # a wild warm start falls back on the cold guess
    wild = solve_catenary(800.2, 180.1, 850.0, 1100.0, 7.5e8, friction=0.5, warm_start=(1e-20, 1e20))
    np.testing.assert_allclose(_forces(wild), _forces(moved), rtol=1e-9)


def test_limits_without_newton():
    L, w, EA = 100.0, 1000.0, 1e8
    hanging = (math.sqrt(1.0 + 2.0 * w * 50.0 / EA) - 1.0) * EA / w    # stretched to 50 m
    s = solve_catenary(10.0, 50.0, L, w, EA)
    assert s.regime == "slack_hanging" and s.horizontal_force == 0.0
    assert s.vertical_force == pytest.approx(w * hanging, rel=1e-9)
    # continuous through the slack-hanging boundary
    edge = solve_catenary(L - hanging + 1e-6, 50.0, L, w, EA)
    assert edge.regime == "touchdown" and edge.horizontal_force < 1e-3 * w
    assert edge.vertical_force == pytest.approx(s.vertical_force, rel=1e-6)
    # exactly vertical, no seabed: a V-shaped line hanging from both ends
    v = solve_catenary(0.0, 50.0, L, w, EA, seabed_contact=False)
    assert v.horizontal_force < 1e-9 * w * L
    assert v.vertical_force - v.anchor_vertical_force == pytest.approx(w * L, rel=1e-12)
    # weightless: slack (no tension) or an elastic bar
    assert solve_catenary(80.0, 50.0, L, 0.0, EA).fairlead_tension == 0.0
    bar = solve_catenary(80.0, 60.5, L, 0.0, EA)
    assert bar.fairlead_tension == pytest.approx(EA * (math.hypot(80.0, 60.5) / L - 1.0), rel=1e-9)


def test_segments_of_one_material_equal_a_single_segment():
    for X, Z, contact, friction in [(800.0, 180.0, True, 0.7), (830.0, 180.0, True, 0.0),
                                    (300.0, 180.0, True, 0.3), (700.0, 150.0, False, 0.0)]:
        one = solve_catenary(X, Z, 850.0, 1100.0, 7.5e8, seabed_contact=contact, friction=friction)
        three = solve_catenary(X, Z, [200.0, 400.0, 250.0], 1100.0, 7.5e8, seabed_contact=contact,
                               friction=friction, joint_loads=[0.0, 0.0])
        assert three.regime == one.regime
        np.testing.assert_allclose(_forces(three), _forces(one), rtol=1e-8, atol=1e-6)


@pytest.mark.parametrize("span, touchdown", [(780.0, "in the chain"), (760.0, "at the clump")])
def test_multi_segment_line_with_clump_against_moorpy(span, touchdown, moorpy_catenary):
    """Chain from the anchor, a clump weight, a polyester segment to the fairlead. Each segment
    is re-solved by MoorPy between the joint and the ends we found: the joint must be in
    equilibrium and the fairlead forces equal ours."""
    lengths, weights, stiffnesses = [300.0, 500.0], [1100.0, 80.0], [7.5e8, 1.5e8]
    clump = 40e3
    X, Z = span, 180.0
    ours = solve_catenary(X, Z, lengths, weights, stiffnesses, joint_loads=[clump], friction=0.4)
    assert ours.regime == "touchdown"
    if touchdown == "at the clump":
        assert ours.grounded_length == lengths[0]
    else:
        assert 0.0 < ours.grounded_length < lengths[0]
    profile = ours.profile(9)                                   # a point every 100 m
    joint_x, joint_z = profile.x[3], profile.z[3]
    lower, _ = moorpy_catenary(joint_x, joint_z, lengths[0], weights[0], stiffnesses[0], CB=0.4)
    upper, _ = moorpy_catenary(X - joint_x, Z - joint_z, lengths[1], weights[1], stiffnesses[1],
                               CB=-joint_z)
    scale = ours.fairlead_tension
    assert abs(upper[0] - ours.horizontal_force) <= 1e-6 * scale
    assert abs(upper[1] - ours.vertical_force) <= 1e-6 * scale
    assert abs(lower[2] - ours.anchor_horizontal_force) <= 1e-6 * scale
    # joint: the upper segment pulls it up by V_A(upper), the lower down by V_F(lower), the clump
    assert abs(upper[2] - lower[0]) <= 1e-6 * scale
    if touchdown == "at the clump":                  # the seabed carries part of the clump
        assert joint_z == 0.0 and lower[1] == 0.0 and 0.0 < upper[3] < clump
    else:
        assert abs(upper[3] - lower[1] - clump) <= 1e-6 * scale


def test_lazy_wave_with_buoyant_section():
    # chain on the seabed, a buoyant section arching up, then a riser segment to the fairlead
    s = solve_catenary(500.0, 150.0, [300.0, 150.0, 200.0], [900.0, -600.0, 400.0], [5e8, 3e8, 3e8],
                       friction=0.5)
    p = s.profile(131)
    assert s.regime == "touchdown"
    assert abs(p.x[-1] - 500.0) < 1e-6 and abs(p.z[-1] - 150.0) < 1e-6
    slope = np.diff(p.z) / np.diff(p.x)
    assert (slope < -1e-6).any()                            # a hog and a sag bend


def test_unreachable_fairlead_names_the_line():
    with pytest.raises(LineError, match="mooring line 'bow': cannot reach its fairlead") as info:
        solve_catenary(200.0, 100.0, 100.0, 1000.0, 1e8, name="bow")
    assert info.value.line == "bow"
    assert isinstance(info.value, FlotillaError)


def test_fairlead_below_seabed_and_no_convergence_are_line_errors():
    with pytest.raises(LineError, match="'stern': the fairlead is 5 m below the seabed"):
        solve_catenary(80.0, -5.0, 100.0, 1000.0, 1e8, name="stern")
    with pytest.raises(LineError, match="'stern': the catenary iteration did not converge"):
        solve_catenary(800.0, 180.0, 850.0, 1100.0, 7.5e8, name="stern", max_iterations=1)
    # a buoy that would have to lie on the seabed: no shape of this model
    with pytest.raises(LineError, match="no equilibrium shape"):
        solve_catenary(250.0, 50.0, [100.0, 200.0], 1000.0, 5e8, joint_loads=[-20e3])


@pytest.mark.parametrize("kwargs, message", [
    (dict(length=0.0), "unstretched length must be positive"),
    (dict(length=-5.0), "unstretched length must be positive"),
    (dict(stiffness=0.0), "axial stiffness EA must be positive"),
    (dict(stiffness=-1e8), "axial stiffness EA must be positive"),
    (dict(weight=float("nan")), "weight in water must be finite"),
    (dict(friction=-0.1), "friction coefficient must be >= 0"),
    (dict(length=[100.0, 0.0]), "segment 1: unstretched length must be positive"),
])
def test_invalid_properties_raise_value_error(kwargs, message):
    args = dict(length=100.0, weight=1000.0, stiffness=1e8) | kwargs
    friction = args.pop("friction", 0.0)
    with pytest.raises(ValueError, match=message) as info:
        solve_catenary(80.0, 50.0, args["length"], args["weight"], args["stiffness"], friction=friction,
                       name="spring_line")
    assert isinstance(info.value, LineInputError) and "spring_line" in str(info.value)


@njit
def _solve_many(count, lengths, weights, stiffnesses, loads, contact, friction, warm):
    h = 0.0
    v = 0.0
    iterations = 0
    for i in range(count):
        # a slow drift of the fairlead, as between two time steps
        X = 800.0 + 5.0 * math.sin(1e-3 * i)
        Z = 180.0 + 2.0 * math.cos(1.3e-3 * i)
        r = solve_line(X, Z, lengths, weights, stiffnesses, loads, contact, friction, 0.5,
                       (h if warm else 0.0, v), 1e-10, 100)
        h, v = r[0], r[1]
        iterations += r[7]
    return iterations


def test_warm_start_iterations_per_line():
    """Newton iterations per solve along a slow fairlead drift (as between time steps): the warm
    start needs under 2.5 on average and under half of the cold start's (measured 1.84 and 5.08;
    the solve time per line is in benchmarks/components.py)."""
    args = (np.array([850.0]), np.array([1100.0]), np.array([7.5e8]), np.zeros(1), True, 0.5)
    count = 20000
    warm = _solve_many(count, *args, True) / count
    cold = _solve_many(count, *args, False) / count
    assert warm < 2.5
    assert warm < 0.5 * cold


@pytest.mark.parametrize("state", [
    # (H, V_F, lengths, weights, stiffnesses, loads, contact, friction)
    (3e5, 5e5, [850.0], [1100.0], [7.5e8], [0.0], True, 0.5),               # touchdown, friction
    (3e5, 2e5, [850.0], [1100.0], [7.5e8], [0.0], True, 1.0),               # zero anchor tension
    (3e5, 1.2e6, [850.0], [1100.0], [7.5e8], [0.0], True, 0.0),             # suspended, taut
    (1e5, 2e5, [400.0], [800.0], [5e8], [0.0], False, 0.0),                 # V_A < 0
    (2e4, -2e4, [400.0], [-200.0], [5e7], [0.0], False, 0.0),               # buoyant
    (4e5, 2e5, [100.0], [1e-9], [1e8], [0.0], False, 0.0),                  # nearly weightless
    (2e5, 3e5, [300.0, 200.0, 250.0], [1100.0, -300.0, 400.0], [7.5e8, 2e8, 3e8],
     [4e4, 0.0, 0.0], True, 0.4),                                           # lazy wave + clump
])
def test_analytic_jacobian_matches_finite_differences(state):
    from flotilla.lines.catenary import _evaluate
    h, v, *rest = state
    arrays = [np.array(a, dtype=float) for a in rest[:4]]
    contact, friction = rest[4], rest[5]
    r = _evaluate(h, v, *arrays, contact, friction)
    step_h, step_v = 1e-6 * h, 1e-6 * max(abs(v), h)
    ph = _evaluate(h + step_h, v, *arrays, contact, friction)
    mh = _evaluate(h - step_h, v, *arrays, contact, friction)
    pv = _evaluate(h, v + step_v, *arrays, contact, friction)
    mv = _evaluate(h, v - step_v, *arrays, contact, friction)
    numeric = [(ph[0] - mh[0]) / (2 * step_h), (pv[0] - mv[0]) / (2 * step_v),
               (ph[1] - mh[1]) / (2 * step_h), (pv[1] - mv[1]) / (2 * step_v)]
    np.testing.assert_allclose(r[2:6], numeric, rtol=1e-5, atol=1e-7 * max(abs(x) for x in numeric))
