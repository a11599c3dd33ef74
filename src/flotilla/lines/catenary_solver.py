"""Compiled solver of one line's catenary: Newton's method on the fairlead tensions, the
special cases solved without it, and the entry point :func:`solve_line` (status codes below).

Special cases solved without Newton's method (as in MoorPy): a line lying slack on the
seabed and hanging vertically to the fairlead (``H = 0``); a fairlead on the seabed (the whole
line grounded). The initial guess is Peyrot and Goulois' (1979), as in FAST and MAP++, raised
by the elastic tension of a stretched line; a previous solution is used as a warm start when
given, with a retry from the cold guess if Newton's method fails from it.

Multi-segment lines: segments in series from anchor to fairlead, each with its own ``l``,
``w``, ``EA``; an optional point load ``P`` [N] (clump weight ``P > 0``, buoy ``P < 0``) at
each joint adds to the vertical tension. The same Newton iteration on ``(H, V_F)`` applies
(``H`` is constant along the suspended line, ``V`` jumps by ``P`` at a joint): a shooting
from the fairlead whose two unknowns are matched to the anchor. Only heavy parts rest on the
seabed: the leading run of segments with ``w > 0`` joined by clump weights; the touchdown is
the first point, walking up from the anchor, where ``V_A + (weight from the anchor)`` reaches
zero (inside a segment, or at a clump partly carried by the seabed), or the end of that run.
A shape that would need a buoy or buoyant segment to lie on the seabed (it would lift a local
arch of line: two touchdowns) is reported as :data:`NO_SHAPE`. Limitations: one touchdown
only (a lazy wave whose sag bend reaches the seabed again is not detected, nor is a line from
a raised anchor sagging through the seabed); friction of clump weights lying on the seabed is
ignored.
"""

from __future__ import annotations

import math

from numba import njit

from .catenary_pieces import (ON_SEABED, SLACK, SLACK_HANGING, SUSPENDED, _evaluate,
                              _grounded_piece, _total_weight, _vertical_limit)

# Status codes returned by the compiled solver.
CONVERGED = 0
OVERSTRETCHED = 1
NOT_CONVERGED = 2
BELOW_SEABED = 3
NOT_FINITE = 4
NO_SHAPE = 5


@njit(cache=True)
def _slack_hanging(X, Z, lengths, weights, stiffnesses, loads, tol):
    """(found, V_F, grounded length) of a line lying slack on the seabed (H = 0) and hanging
    vertically to its fairlead: the case when, with the touchdown at the span X (the most
    line that can hang), the vertical limit of the line already rises at least to Z."""
    m = lengths.shape[0]
    # V_F that puts the touchdown at arc length X: the weight of the line above it
    v_span = 0.0
    bound = 1.0
    start = 0.0
    for k in range(m):
        end = start + lengths[k]
        if end > X:
            v_span += weights[k] * (end - max(start, X))
            if k < m - 1:
                v_span += loads[k]
        bound += abs(weights[k]) * lengths[k] + (abs(loads[k]) if k < m - 1 else 0.0)
        start = end
    if X >= start:
        return False, 0.0, 0.0
    z, z_v, grounded = _vertical_limit(v_span, lengths, weights, stiffnesses, loads)
    if grounded <= X * (1.0 + 1e-12):
        # z rises and the grounded length falls with V_F: the root V_F <= v_span, or none
        if z < Z:
            return False, 0.0, 0.0
        high = v_span
    else:
        # buoyancy lifts more line than the span: search the whole range of V_F
        high = bound
        z, z_v, grounded = _vertical_limit(high, lengths, weights, stiffnesses, loads)
        if z < Z:
            return False, 0.0, 0.0
    low = -bound
    v = high - (z - Z) / z_v if z_v > 0.0 else 0.5 * (low + high)
    if not (low < v < high):
        v = 0.5 * (low + high)
    for _ in range(200):
        z, z_v, grounded = _vertical_limit(v, lengths, weights, stiffnesses, loads)
        error = z - Z
        if abs(error) <= tol or high - low <= 1e-15 * bound:
            break
        if error > 0.0:
            high = v
        else:
            low = v
        step = v - error / z_v if z_v > 0.0 else low - 1.0
        v = step if low < step < high else 0.5 * (low + high)
    if grounded < X * (1.0 - 1e-12):
        return False, 0.0, 0.0
    return True, v, grounded


@njit(cache=True)
def _on_seabed(X, lengths, weights, stiffnesses, friction, tol):
    """(H at the fairlead, H_A, converged) of a line lying entirely on the seabed."""
    total = 0.0
    for k in range(lengths.shape[0]):
        total += lengths[k]
    if X <= total:
        return 0.0, 0.0, True
    compliance = 0.0
    for k in range(lengths.shape[0]):
        compliance += lengths[k] / stiffnesses[k]
    low = 0.0
    high = (X - total) / compliance
    for _ in range(200):
        x, x_h, anchor = _ground_span(high, lengths, weights, stiffnesses, friction)
        if x >= X:
            break
        low = high
        high *= 2.0
    h = high
    for _ in range(200):
        x, x_h, anchor = _ground_span(h, lengths, weights, stiffnesses, friction)
        error = x - X
        if abs(error) <= tol:
            return h, anchor, True
        if error > 0.0:
            high = h
        else:
            low = h
        step = h - error / x_h if x_h > 0.0 else -1.0
        h = step if low < step < high else 0.5 * (low + high)
    return h, anchor, False


@njit(cache=True)
def _ground_span(horizontal, lengths, weights, stiffnesses, friction):
    x = 0.0
    x_h = 0.0
    tension = horizontal
    tension_h = 1.0
    tension_v = 0.0
    for k in range(lengths.shape[0] - 1, -1, -1):
        dx, ah, av, tension, tension_h, tension_v = _grounded_piece(
            tension, tension_h, tension_v, lengths[k], 0.0, weights[k], stiffnesses[k], friction)
        x += dx
        x_h += ah
    return x, x_h, tension


@njit(cache=True)
def _initial_guess(X, Z, total_length, total_weight, stiffness, contact):
    """Peyrot and Goulois' guess (as in FAST v7 and MAP++), raised by the elastic tension."""
    distance = math.sqrt(X * X + Z * Z)
    w = total_weight / total_length
    if X <= 1e-12 * total_length:
        lam = 1e6
    elif total_length <= distance:
        lam = 0.2
    else:
        lam = math.sqrt(3.0 * ((total_length * total_length - Z * Z) / (X * X) - 1.0))
        if lam > 1e6:
            lam = 1e6
    horizontal = abs(w) * X / (2.0 * lam)
    vertical = 0.5 * total_weight + abs(w) * Z / (2.0 * math.tanh(lam))
    strain = distance / total_length - 1.0
    if strain > 0.0:
        tension = stiffness * strain
        horizontal += tension * X / distance
        vertical += tension * Z / distance
    floor = 1e-9 * (abs(total_weight) + 1e-6 * stiffness)
    if horizontal < floor:
        horizontal = floor
    if contact and vertical <= 0.0:
        vertical = max(1e-3 * abs(total_weight), floor)
    return horizontal, vertical


@njit(cache=True)
def _newton(X, Z, segments, contact, friction, horizontal, vertical, tol, max_iterations, keep_positive):
    """Damped Newton iteration on (H, V_F) from (horizontal, vertical) [N]; ``segments`` the
    tuple (lengths, weights, stiffnesses, loads) of :func:`solve_line`; returns H, V_F,
    converged, iterations."""
    lengths, weights, stiffnesses, loads = segments
    r = _evaluate(horizontal, vertical, lengths, weights, stiffnesses, loads, contact, friction)
    ex = r[0] - X
    ez = r[1] - Z
    for iteration in range(max_iterations):
        if abs(ex) <= tol and abs(ez) <= tol:
            return horizontal, vertical, True, iteration
        x_h, x_v, z_h, z_v = r[2], r[3], r[4], r[5]
        det = x_h * z_v - x_v * z_h
        if not (det != 0.0 and math.isfinite(det)):
            return horizontal, vertical, False, iteration
        dh = -(z_v * ex - x_v * ez) / det
        dv = -(-z_h * ex + x_h * ez) / det
        alpha = 1.0
        f0 = ex * ex + ez * ez
        accepted = False
        for _ in range(40):
            # bounds applied per component: H stays within [0.1, 10] times its value, and
            # V_F above 0.1 times its value when it must stay positive
            h_new = horizontal + alpha * dh
            if h_new < 0.1 * horizontal:
                h_new = 0.1 * horizontal
            elif h_new > 10.0 * horizontal:
                h_new = 10.0 * horizontal
            v_new = vertical + alpha * dv
            if keep_positive and vertical > 0.0 and v_new < 0.1 * vertical:
                v_new = 0.1 * vertical
            r_new = _evaluate(h_new, v_new, lengths, weights, stiffnesses, loads, contact, friction)
            ex_new = r_new[0] - X
            ez_new = r_new[1] - Z
            f = ex_new * ex_new + ez_new * ez_new
            if f <= (1.0 - 1e-4 * alpha) * f0:
                accepted = True
                break
            alpha *= 0.5
        if not accepted:
            # no decrease: converged to round-off if the residual is already small
            converged = math.sqrt(f0) <= 1e3 * tol
            return horizontal, vertical, converged, iteration
        horizontal = h_new
        vertical = v_new
        r = r_new
        ex = ex_new
        ez = ez_new
    return horizontal, vertical, abs(ex) <= tol and abs(ez) <= tol, max_iterations


@njit(cache=True)
def solve_line(X, Z, lengths, weights, stiffnesses, loads, contact, friction, max_strain, guess, tolerance,
               max_iterations):
    """Compiled solver of one line (see the module docstring).

    X [m] horizontal span (>= 0), Z [m] rise of the fairlead above the anchor; lengths,
    weights [N/m], stiffnesses [N], loads [N] per segment from the anchor (``loads[k]`` at the
    top joint of segment k, the last ignored); contact: the anchor is on the seabed and the
    line may rest on it; friction: seabed friction coefficient; max_strain: reach limit;
    guess: the warm start (H, V_F) [N], a tuple, ignored unless its H > 0;
    tolerance: on the position, relative to the unstretched length.

    Returns H, V_F, H_A, V_A [N], status, regime, grounded length [m], iterations.
    """
    m = lengths.shape[0]
    total_length = 0.0
    compliance = 0.0
    for k in range(m):
        total_length += lengths[k]
        compliance += lengths[k] / stiffnesses[k]
    total_weight = _total_weight(lengths, weights, loads)
    if not (math.isfinite(X) and math.isfinite(Z)):
        return 0.0, 0.0, 0.0, 0.0, NOT_FINITE, SUSPENDED, 0.0, 0
    X = abs(X)
    distance = math.sqrt(X * X + Z * Z)
    if distance > total_length * (1.0 + max_strain):
        return 0.0, 0.0, 0.0, 0.0, OVERSTRETCHED, SUSPENDED, 0.0, 0
    tol = tolerance * total_length
    contact = contact and total_weight > 0.0
    if contact:
        if Z < -tol:
            return 0.0, 0.0, 0.0, 0.0, BELOW_SEABED, SUSPENDED, 0.0, 0
        if Z <= tol:
            h, h_anchor, ok = _on_seabed(X, lengths, weights, stiffnesses, friction, tol)
            status = CONVERGED if ok else NOT_CONVERGED
            return h, 0.0, h_anchor, 0.0, status, ON_SEABED, total_length, 0
        found, v, grounded = _slack_hanging(X, Z, lengths, weights, stiffnesses, loads, tol)
        if found:
            return 0.0, v, 0.0, 0.0, CONVERGED, SLACK_HANGING, grounded, 0
    weightless = True
    for k in range(m):
        if weights[k] != 0.0 or (k < m - 1 and loads[k] != 0.0):
            weightless = False
    if weightless and distance <= total_length:
        return 0.0, 0.0, 0.0, 0.0, CONVERGED, SLACK, 0.0, 0
    keep_positive = contact
    for k in range(m):
        if weights[k] < 0.0 or (k < m - 1 and loads[k] < 0.0):
            keep_positive = False       # a buoyant part may pull the fairlead upwards
    iterations = 0
    converged = False
    h, v = guess
    segments = (lengths, weights, stiffnesses, loads)
    if h > 0.0 and math.isfinite(h) and math.isfinite(v):
        if keep_positive and v <= 0.0:
            v = 1e-3 * abs(total_weight)
        h, v, converged, iterations = _newton(X, Z, segments, contact, friction, h, v, tol, max_iterations,
                                              keep_positive)
    if not converged:
        h, v = _initial_guess(X, Z, total_length, total_weight, total_length / compliance, contact)
        h, v, converged, more = _newton(X, Z, segments, contact, friction, h, v, tol, max_iterations,
                                        keep_positive)
        iterations += more
    if not converged:
        return h, v, 0.0, 0.0, NOT_CONVERGED, SUSPENDED, 0.0, iterations
    r = _evaluate(h, v, lengths, weights, stiffnesses, loads, contact, friction)
    if r[10] < -1e-9 * (abs(total_weight) + h):
        return h, v, r[6], r[7], NO_SHAPE, r[8], r[9], iterations
    return h, v, r[6], r[7], CONVERGED, r[8], r[9], iterations
