"""Event location of the reference integrator (``integrate(..., events=...)``): the root on the
continuous extension to 1e-10 s, the step cut there (outputs before the event from the uncut
step, the right-hand side switched by ``fire`` from the event on), for adaptive and fixed
steps."""

import numpy as np
import pytest

from flotilla.integrate import IntegrationOptions, integrate
from flotilla.integrate.events import illinois


class Switch:
    """y = (x, v): x' = v, v' = -x (a unit oscillator) until x first reaches 0.5, then v' = 0."""

    def __init__(self):
        self.sides = np.array([False])
        self.fired = []
        self.on = True

    def __call__(self, t, y):
        return np.array([y[1], -y[0] if self.on else 0.0])

    def values(self, t, y):
        return np.array([y[0] - 0.5])

    def crossings(self, g):
        return np.flatnonzero((g > 0) != self.sides) if self.on else np.zeros(0, dtype=int)

    def fire(self, t, y, indices, values, rates):
        self.fired.append((t, float(values[0]), float(rates[0])))
        self.sides[indices] = ~self.sides[indices]
        self.on = False
        return True


@pytest.mark.parametrize("options", [IntegrationOptions(rtol=1e-6, atol=1e-9, max_step=1.0),
                                     IntegrationOptions(method="rk4", fixed_step=0.1)])
def test_event_is_located_and_the_right_hand_side_switches_there(options):
    system = Switch()
    times = np.linspace(0.0, 3.0, 31)
    result = integrate(system, (0.0, 3.0), np.array([0.0, 1.0]), times, options, events=system)
    (t_event, value, rate), = system.fired
    exact = np.arcsin(0.5)                                   # x = sin t
    tolerance = 1e-6 if options.fixed_step is None else 1e-5  # the steps' own accuracy
    assert t_event == pytest.approx(exact, abs=tolerance)
    assert abs(value) < 1e-9 and rate == pytest.approx(np.cos(exact), rel=1e-4)
    before = times <= t_event
    np.testing.assert_allclose(result.y[before, 0], np.sin(times[before]), atol=tolerance)
    after = ~before
    np.testing.assert_allclose(result.y[after, 0], 0.5 + np.cos(exact) * (times[after] - exact), atol=10 * tolerance)


def test_illinois_converges_to_the_tolerance_on_the_new_side():
    root = illinois(lambda x: x ** 3 - 0.2, 0.0, -0.2, 1.0, 0.8, 1e-12)
    assert root == pytest.approx(0.2 ** (1 / 3), abs=1e-12) and root ** 3 - 0.2 > 0
