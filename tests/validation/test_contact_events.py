"""Validation of fenders, hawsers and the event location against closed-form answers.

Fender impact: a dry block (no hydrodynamics, so no added mass or radiation memory) of mass m
drifts at v onto a linear fender of stiffness k through its centre of gravity. While in
contact the motion along the normal is a half period of the mass-spring system: contact time
pi sqrt(m / k), peak force v sqrt(k m), rebound at -v. The contact and separation times come
from the located events (root tolerance 1e-10 s), so the contact time must hold far inside the
1 % of the issue at any rtol: asserted to 1e-6 relative for rtol 1e-3 and 1e-8 (measured
about 1e-9). The event times themselves are exact to the step's tolerance (the state at an
event comes from the continuous extension of the step that straddles it): 5e-8 s at
rtol 1e-3. The peak force is the largest output (every 0.01 s; sampling error
(omega dt)^2 / 8 = 1.3e-5 at omega = 1 rad/s): asserted to 1e-3.

Line failure: a dry block held horizontally by three hawsers along x (two to the same bollard
at -50 m, one, with a nonlinear table, to +50 m) and hung from a long vertical spring that
carries its weight, with linear surge damping. An initial surge velocity takes one line past
its breaking load; it fails, the event is recorded with the tension at the break, and the
block settles where the two remaining lines and the hanger balance, found here by solving
the static equilibrium of those three elements directly (scipy fsolve on the closed-form
forces). Asserted to 1 % of the offset from rest (measured about 1e-7).
"""

import numpy as np
import pytest
from scipy.optimize import fsolve

from flotilla.simulate import simulate

from support.cases import build_model

MASS, SPEED, STIFFNESS = 1.0e6, 1.0, 1.0e6


def impact_case(rtol: float) -> dict:
    return {
        "name": "impact",
        "bodies": [{"name": "block", "dry": True, "mass": MASS, "center_of_gravity": [0, 0, 0],
                    "radii_of_gyration": [5, 5, 5], "initial_conditions": {"velocity": [SPEED, 0, 0, 0, 0, 0]}}],
        "connections": [{"type": "fender", "name": "f1", "body": "block", "point": [0, 0, 0],
                         "plane_point": [7, 0, 0], "plane_normal": [-1, 0, 0], "height": 2.0,
                         "force_curve": {"polynomial": [STIFFNESS], "of": "deflection"}}],
        "simulation": {"duration": 12.0, "output_interval": 0.01, "rtol": rtol, "atol": 1e-3 * rtol},
    }


@pytest.mark.parametrize("rtol,engine", [(1e-3, "compiled"), (1e-8, "compiled"), (1e-6, "reference")])
def test_fender_impact_matches_the_mass_spring_half_period(rtol, engine):
    results = simulate(build_model(impact_case(rtol)), engine=engine)
    kinds = list(results.event_kind.values)
    assert kinds == ["contact", "separation"]
    t_contact, t_separation = results.event_time.values
    assert t_contact == pytest.approx(5.0, rel=1e-6)               # 5 m gap at 1 m/s
    contact_time = t_separation - t_contact
    assert contact_time == pytest.approx(np.pi * np.sqrt(MASS / STIFFNESS), rel=1e-6)
    peak = float(results.fender_force.max())
    assert peak == pytest.approx(SPEED * np.sqrt(STIFFNESS * MASS), rel=1e-3)
    assert float(results.fender_deflection.max()) == pytest.approx(SPEED * np.sqrt(MASS / STIFFNESS), rel=1e-3)
    np.testing.assert_allclose(results.event_value.values, [-SPEED, SPEED], rtol=1e-4)   # gap rates
    assert float(results.fender_force.min()) == 0.0                 # never pulls
    final = results.velocity.sel(body="block", dof="surge").values[-1]
    assert final == pytest.approx(-SPEED, rel=1e-5)                  # elastic rebound


@pytest.mark.parametrize("rtol", [1e-3, 1e-5, 1e-8])
def test_impact_with_steps_set_by_rtol_alone(rtol):
    """Outputs every 1 s let the step grow to 4 s, so rtol alone sets the steps (14 steps for the
    whole run at rtol 1e-3): the located contact still lasts the analytic half period within
    1e-3 (measured 5.4e-4 at rtol 1e-3, 9e-7 at 1e-5, 2e-10 at 1e-8) and the rebound speed is
    within 1 % (measured 0.25 % at rtol 1e-3)."""
    case = impact_case(rtol)
    case["simulation"]["output_interval"] = 1.0
    results = simulate(build_model(case))
    assert list(results.event_kind.values) == ["contact", "separation"]
    contact_time = float(np.diff(results.event_time.values)[0])
    assert contact_time == pytest.approx(np.pi * np.sqrt(MASS / STIFFNESS), rel=1e-3)
    assert float(results.velocity.sel(body="block", dof="surge")[-1]) == pytest.approx(-SPEED, rel=0.01)


BOLLARD, K_A, PRETENSION, BREAKING_LOAD = 50.0, 1.0e5, 1.0e5, 1.5e5
HANGER_LENGTH, HANGER_K, BLOCK_MASS, G = 1000.0, 1.0e4, 1.0e5, 9.81
TABLE = {"elongation": [0.0, 1.0, 3.0], "tension": [0.0, 2.0e5, 6.0e5]}


def failure_case() -> dict:
    line = lambda name, x, curve, pretension, **extra: {  # noqa: E731
        "type": "hawser", "name": name, "body": "block", "point": [0, 0, 0], "anchor": [x, 0, 0],
        "tension_curve": curve, "pretension": pretension, **extra}
    linear = {"polynomial": [K_A], "of": "elongation"}
    return {
        "name": "failure",
        "environment": {"gravity": G},
        "bodies": [{"name": "block", "dry": True, "mass": BLOCK_MASS, "center_of_gravity": [0, 0, 0],
                    "radii_of_gyration": [5, 5, 5], "additional_damping": {"linear": [1.0e5, 0, 1.0e5, 0, 0, 0]},
                    "initial_conditions": {"velocity": [2.0, 0, 0, 0, 0, 0]}}],
        "connections": [
            {"type": "spring", "name": "hanger", "body": "block", "point": [0, 0, 0],
             "anchor": [0, 0, HANGER_LENGTH], "stiffness": HANGER_K, "pretension": BLOCK_MASS * G},
            line("a1", -BOLLARD, linear, PRETENSION),
            line("a2", -BOLLARD, linear, PRETENSION, breaking_load=BREAKING_LOAD),
            line("b", BOLLARD, TABLE, 2 * PRETENSION),
        ],
        "simulation": {"duration": 40.0, "output_interval": 0.05},
    }


def equilibrium_without_a2() -> np.ndarray:
    """(x, z) [m] where a1, b and the hanger balance the weight (closed-form forces)."""
    length_a = BOLLARD - PRETENSION / K_A
    length_b = BOLLARD - np.interp(2 * PRETENSION, TABLE["tension"], TABLE["elongation"])
    relaxation = HANGER_LENGTH - BLOCK_MASS * G / HANGER_K

    def residual(p):
        x, z = p
        force = np.array([0.0, -BLOCK_MASS * G])
        for anchor, tension in (((-BOLLARD, 0.0), lambda e: K_A * e if e > 0 else 0.0),
                                ((BOLLARD, 0.0), lambda e: np.interp(e, TABLE["elongation"], TABLE["tension"]))):
            r = np.array([x - anchor[0], z - anchor[1]])
            length = np.linalg.norm(r)
            force -= tension(length - (length_a if anchor[0] < 0 else length_b)) * r / length
        r = np.array([x, z - HANGER_LENGTH])
        force -= HANGER_K * (np.linalg.norm(r) - relaxation) * r / np.linalg.norm(r)
        return force

    return fsolve(residual, [0.3, 0.0], xtol=1e-13)


@pytest.mark.parametrize("engine", ["compiled", "reference"])
def test_after_a_line_fails_the_others_hold_the_new_static_equilibrium(engine):
    results = simulate(build_model(failure_case()), engine=engine)
    assert list(results.event_kind.values) == ["break"]
    assert str(results.event_object.values[0]) == "a2"
    assert float(results.event_value[0]) == pytest.approx(BREAKING_LOAD, rel=1e-6)
    t_break = float(results.event_time[0])
    tension = results.line_tension.sel(end="fairlead")
    assert np.all(tension.sel(line="a2", time=slice(t_break + 1e-9, None)).values == 0.0)
    assert float(tension.sel(line="a2").max()) <= BREAKING_LOAD * (1 + 1e-6)
    late = results.sel(time=slice(30.0, 40.0))
    x = float(late.motion.sel(body="block", dof="surge").mean())
    z = float(late.motion.sel(body="block", dof="heave").mean())
    x_eq, z_eq = equilibrium_without_a2()
    assert x == pytest.approx(x_eq, rel=0.01)
    assert abs(z - z_eq) < 0.01 * abs(x_eq)
    # the remaining lines carry the load: a1 and b balance (the hanger's share is its tilt)
    a1, b = (float(late.line_tension.sel(line=n, end="fairlead").mean()) for n in ("a1", "b"))
    assert b - a1 == pytest.approx(BLOCK_MASS * G * x_eq / HANGER_LENGTH, rel=0.01)
