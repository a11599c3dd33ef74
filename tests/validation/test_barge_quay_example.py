"""The ``barge_quay`` example (8 polyester lines, 4 pneumatic fenders, beam waves towards the
quay) runs in a few seconds and its contact results are physically sound: fenders only push and
only while compressed, lines only pull (equal at both ends: massless), the pretensions hold at
t = 0, the events alternate per object (contact/separation, taut/slack) in time order, and the
fender forces follow the catalogue curve within the viscous part."""

import numpy as np
import pytest

from flotilla.case import load_case
from flotilla.examples import example_path
from flotilla.model.compile import compile_case
from flotilla.simulate import simulate


@pytest.fixture(scope="module")
def results():
    return simulate(compile_case(load_case(example_path("barge_quay")), progress=False))


def test_fenders_only_push_and_only_in_contact(results):
    force, deflection = results.fender_force.values, results.fender_deflection.values
    assert results.fender.size == 4 and results.fender_force.attrs["units"] == "N"
    assert np.all(force >= 0.0) and np.all(deflection >= 0.0)
    assert np.all(force[deflection == 0.0] == 0.0)
    assert force.max() > 5e5                                           # the waves push it on hard
    assert deflection.max() < 0.7 * 3.3                                # inside the catalogue table
    # the static part of the reaction is the catalogue curve; the viscous part 5e4 N s/m x rate
    rate = np.gradient(deflection, results.time.values, axis=0)
    curve = np.interp(100 * deflection / 3.3, [0, 5, 10, 20, 30, 40, 50, 60, 65, 70],
                      [0, 1.24e5, 3.41e5, 8.37e5, 1.33e6, 1.83e6, 2.36e6, 3.10e6, 3.66e6, 4.53e6])
    inside = deflection > 0.05
    assert np.all(np.abs(force - np.maximum(curve + 5e4 * rate, 0))[inside] < 0.05 * force.max())


def test_lines_only_pull_and_hold_their_pretension_at_rest(results):
    tension = results.line_tension
    assert list(tension.line.values[:2]) == ["bow1", "bow2"] and tension.line.size == 8
    assert np.all(tension.values >= 0.0)
    np.testing.assert_array_equal(tension.sel(end="fairlead").values, tension.sel(end="anchor").values)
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
