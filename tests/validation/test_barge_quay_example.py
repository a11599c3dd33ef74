"""The ``barge_quay`` example (8 polyester lines, 4 pneumatic fenders, beam waves towards the
quay) runs in a few seconds and its contact results agree with the motions: the fender
deflections and the line tensions recomputed here from the recorded motions and the case's
geometry and curves (independently of flotilla's kernels) equal the recorded ones, the fenders
carry nothing while the recomputed gap is open, the pretensions hold at t = 0, the events
alternate per object (contact/separation, taut/slack) in time order, and the fender forces
follow the catalogue curve within the viscous part."""

import numpy as np
import pytest
import yaml

from flotilla.case import load_case
from flotilla.conventions import rotation_matrix_from_euler
from flotilla.examples import example_path
from flotilla.model.compile import compile_case
from flotilla.simulate import simulate


CASE = yaml.safe_load(example_path("barge_quay").read_text())
"""The example as written (YAML 1.1 reads some numbers such as 2.0e5 as text: float() them)."""


@pytest.fixture(scope="module")
def results():
    return simulate(compile_case(load_case(example_path("barge_quay")), progress=False))


def _connections(kind: str) -> list[dict]:
    return [c for c in CASE["connections"] if c["type"] == kind]


def _point_motion(results, point) -> tuple[np.ndarray, np.ndarray]:
    """Global position and velocity of the barge's material point ``point`` (global at rest)
    at the output times, from the recorded motion and velocity of its centre of gravity."""
    cog = np.array(CASE["bodies"][0]["center_of_gravity"])
    motion, velocity = results.motion.values[:, 0], results.velocity.values[:, 0]
    arm = np.einsum("tij,j->ti", np.stack([rotation_matrix_from_euler(*e) for e in motion[:, 3:]]),
                    np.asarray(point) - cog)
    return motion[:, :3] + arm, velocity[:, :3] + np.cross(velocity[:, 3:], arm)


def test_fenders_deflect_as_the_motion_says_and_push_only_in_contact(results):
    force, deflection = results.fender_force.values, results.fender_deflection.values
    assert results.fender.size == 4 and results.fender_force.attrs["units"] == "N"
    assert list(results.fender.values) == [f["name"] for f in _connections("fender")]
    for i, fender in enumerate(_connections("fender")):
        position, _ = _point_motion(results, fender["point"])
        gap = (position - np.array(fender["plane_point"])) @ np.array(fender["plane_normal"], float)
        expected = np.maximum(fender["height"] - gap, 0.0)
        np.testing.assert_allclose(deflection[:, i], expected, rtol=0, atol=1e-9, err_msg=fender["name"])
        assert np.all(force[gap > fender["height"] + 1e-9, i] == 0.0), fender["name"]
        assert np.any(gap > fender["height"]) and np.any(gap < fender["height"]), fender["name"]
    assert force.max() > 5e5                                           # the waves push it on hard
    assert deflection.max() < 0.7 * 3.3                                # inside the catalogue table
    # the static part of the reaction is the catalogue curve; the viscous part 5e4 N s/m x rate
    rate = np.gradient(deflection, results.time.values, axis=0)
    curve = np.interp(100 * deflection / 3.3, [0, 5, 10, 20, 30, 40, 50, 60, 65, 70],
                      [0, 1.24e5, 3.41e5, 8.37e5, 1.33e6, 1.83e6, 2.36e6, 3.10e6, 3.66e6, 4.53e6])
    inside = deflection > 0.05
    assert np.all(np.abs(force - np.maximum(curve + 5e4 * rate, 0))[inside] < 0.05 * force.max())


def _polyester(strain_percent: np.ndarray) -> np.ndarray:
    """The case's tension curve [N]: polynomial without constant term in the strain [%]."""
    c1, c2, c3 = (float(c) for c in CASE["connections"][0]["tension_curve"]["polynomial"])
    return strain_percent * (c1 + strain_percent * (c2 + strain_percent * c3))


def test_line_tensions_follow_the_motion_and_hold_their_pretension_at_rest(results):
    """T = max(curve(100 e / L0) + c e', 0) while taut, 0 when slack (forces/hawsers.py), with
    the elongation e and its rate recomputed from the recorded motion, and L0 from the
    pretension at the rest geometry."""
    tension = results.line_tension
    lines = _connections("hawser")
    assert list(tension.line.values) == [line["name"] for line in lines] and tension.line.size == 8
    for i, line in enumerate(lines):
        anchor = np.array(line["anchor"])
        rest = np.linalg.norm(np.array(line["point"]) - anchor)
        c1, c2, c3 = (float(c) for c in line["tension_curve"]["polynomial"])
        pretension, damping = float(line["pretension"]), float(line["damping"])
        roots = np.roots([c3, c2, c1, -pretension])
        strain_at_rest = float(roots[np.isreal(roots) & (roots.real > 0)].real[0])
        unstretched = rest / (1.0 + strain_at_rest / 100.0)
        position, velocity = _point_motion(results, line["point"])
        r = position - anchor
        length = np.linalg.norm(r, axis=1)
        elongation = length - unstretched
        rate = np.einsum("ti,ti->t", r / length[:, None], velocity)
        expected = np.where(elongation > 0.0,
                            np.maximum(_polyester(100.0 * elongation / unstretched) + damping * rate, 0.0),
                            0.0)
        recorded = tension.sel(line=line["name"], end="fairlead").values
        np.testing.assert_allclose(recorded, expected, rtol=0, atol=1e-6 * pretension,
                                   err_msg=line["name"])
    np.testing.assert_allclose(tension.isel(time=0).values, 2.0e5, rtol=1e-9)
    assert float(tension.max()) < 6.0e6                                # below the breaking load


def test_events_are_recorded_in_order_and_alternate(results):
    kinds = results.event_kind.values
    times = results.event_time.values
    assert np.all(np.diff(times) >= 0.0)
    assert {"contact", "separation", "taut", "slack"} <= set(kinds) and "break" not in kinds
    for name in np.unique(results.event_object.values):
        own = kinds[results.event_object.values == name]
        pairs = ("contact", "separation") if own[0] in ("contact", "separation") else ("slack", "taut")
        assert own[0] == pairs[0] and all(k == pairs[i % 2] for i, k in enumerate(own)), name
    contact = results.event_value.values[kinds == "contact"]
    assert np.all(contact < 0.0)                                       # the gap closes
    assert results.attrs["real_time_factor"] > 10.0
