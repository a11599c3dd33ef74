"""Event location on the continuous extension of an accepted step (reference integrator).

An *event handler* (``events=`` of :func:`flotilla.integrate.integrate`, for example
:class:`flotilla.dynamics.contacts.ContactEvents`) provides:

- ``values(t, y) -> g`` (m,): event functions, continuous in the state;
- ``crossings(g) -> indices``: the watched entries whose side (``g > 0``) differs from the
  side the handler holds;
- ``fire(t, y, indices, values, rates) -> bool``: record and apply the events at (t, y)
  (``values`` the functions there, ``rates`` their time derivatives); True when the right-hand
  side changes (then ``f`` is evaluated again after it).

After an accepted step ``[t, t + h]`` the functions are evaluated at its end. For each entry
that changed side, its root is located on the step's continuous extension
``y(t + theta h)`` by the Illinois variant of regula falsi to ``ROOT_TOLERANCE`` in time; the
earliest root (and every root within the tolerance of it) is the event. The state there, just
past the root, is the new end of the step. An entry whose side at the step's start already is
the new one (a grazing contact shorter than the tolerance) fires at the step end without a
root search, and so does a root within the tolerance of the step's start (no step of zero
length is taken).
"""

from __future__ import annotations

import numpy as np

from .dense_output import evaluate_dense

ROOT_TOLERANCE = 1e-10
"""Tolerance of the event time [s], relative to max(1, |t|)."""

RATE_STEP = 1e-6
"""Fraction of the step used for the central difference of the event rates."""

MAX_ITERATIONS = 200


def illinois(g, lo: float, g_lo: float, hi: float, g_hi: float, tolerance: float) -> float:
    """A root of ``g`` in the bracket [lo, hi] (``g_lo``, ``g_hi`` of opposite signs) by the
    Illinois method; returns the end of the final bracket on ``hi``'s side (within
    ``tolerance`` of the root)."""
    side = 0
    for _ in range(MAX_ITERATIONS):
        if hi - lo <= tolerance:
            break
        x = hi - g_hi * (hi - lo) / (g_hi - g_lo) if g_hi != g_lo else 0.5 * (lo + hi)
        if not lo < x < hi:
            x = 0.5 * (lo + hi)
        g_x = g(x)
        if (g_x > 0) == (g_hi > 0):
            hi, g_hi = x, g_x
            if side == 1:
                g_lo *= 0.5
            side = 1
        else:
            lo, g_lo = x, g_x
            if side == -1:
                g_hi *= 0.5
            side = -1
    return hi


def locate(events, t: float, y: np.ndarray, h: float, k: np.ndarray, beta: np.ndarray,
           delta: np.ndarray | None, y_new: np.ndarray):
    """The earliest event of the accepted step [t, t + h] whose continuous extension is
    ``y + h sum b_i(theta) k_i + blend(theta) delta`` (``k`` with its last row f(t + h, y_new)).

    Returns None, or ``(theta, y_event, indices, values, rates)``.
    """
    g_end = events.values(t + h, y_new)
    crossed = events.crossings(g_end)
    if crossed.size == 0:
        return None

    def state(theta: float) -> np.ndarray:
        out = np.empty((1, y.size))
        evaluate_dense(y, h, k, beta, np.array([theta]), out, delta)
        return out[0]

    def values(theta: float) -> np.ndarray:
        return g_end if theta >= 1.0 else events.values(t + theta * h, state(theta))

    g_start = events.values(t, y)
    tolerance = ROOT_TOLERANCE * max(1.0, abs(t)) / h
    roots = np.ones(crossed.size)
    for n, i in enumerate(crossed):
        if (g_start[i] > 0) != (g_end[i] > 0):
            roots[n] = illinois(lambda x: values(x)[i], 0.0, g_start[i], 1.0, g_end[i], tolerance)
    theta = float(roots.min())
    indices = crossed[roots <= theta + tolerance]
    d = min(RATE_STEP, theta, 1.0 - theta) or RATE_STEP
    lo, hi = max(theta - d, 0.0), min(theta + d, 1.0)
    rates = (values(hi) - values(lo)) / ((hi - lo) * h)
    g_event = values(theta)
    if theta <= tolerance:
        theta = 1.0      # at the step's very start (a grazing contact): no zero-length step
    y_event = y_new.copy() if theta >= 1.0 else state(theta)
    return theta, y_event, indices, g_event, rates
