"""Quasi-static elastic catenary of a mooring line in its own vertical plane.

A line runs from its anchor (end A, arc length ``s = 0``) to its fairlead (end B, ``s = L``).
In the line's plane, ``x`` is horizontal from the anchor towards the fairlead and ``z`` is up;
the fairlead lies at ``(X, Z)`` from the anchor, ``X >= 0``. The unknowns are the horizontal
and vertical components ``(H, V_F)`` [N] of the tension at the fairlead: the line pulls the
fairlead with ``H`` horizontally towards the anchor and ``V_F`` downwards. At the anchor the
line pulls with ``H_A`` horizontally towards the fairlead and ``V_A`` upwards (``V_A < 0``:
downwards, a line hanging below an anchor raised off the seabed).

Formulation (Jonkman 2007, *Dynamics modeling and loads analysis of an offshore floating wind
turbine*, NREL/TP-500-41958, section 2.4 and appendix; the same equations as FAST v7's and
MAP++'s single-line solvers and MoorPy's ``catenary``). A suspended piece of unstretched
length ``l``, weight in water ``w`` [N/m] and axial stiffness ``EA`` [N], with vertical tension
components ``V_b`` at its lower end and ``V_t = V_b + w l`` at its upper end, spans::

    dx = H / w (asinh(V_t / H) - asinh(V_b / H)) + H l / EA
    dz = H / w (sqrt(1 + (V_t / H)^2) - sqrt(1 + (V_b / H)^2)) + l (V_t + V_b) / (2 EA)

The line's pieces are summed from the anchor to the fairlead and Newton's method drives
``(x(H, V_F) - X, z(H, V_F) - Z)`` to zero with the analytic Jacobian. When the anchor lies on
the seabed (horizontal, at the anchor's height) and ``V_A = V_F - W`` (``W`` the total weight
in water) would be negative, the lower part rests on the seabed: the touchdown is where the
vertical tension reaches zero, the grounded part carries ``H`` at the touchdown decreasing
towards the anchor by the friction ``cb w`` per metre down to zero (Jonkman's eq. with
``x_B = L_B - H / (cb w)``), so ``H_A = max(H - cb w L_B, 0)`` and ``V_A = 0``.

The equations are evaluated in a form without cancellation (``asinh(a) - asinh(b)`` written
as ``asinh((a - b)(a + b) / (a sqrt(1 + b^2) + b sqrt(1 + a^2)))`` when ``a b >= 0``), which is
regular as ``w -> 0`` (an elastic straight bar) and for buoyant pieces (``w < 0``).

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
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..errors import FlotillaError

# Status codes returned by the compiled solver.
CONVERGED = 0
OVERSTRETCHED = 1
NOT_CONVERGED = 2
BELOW_SEABED = 3
NOT_FINITE = 4
NO_SHAPE = 5

# Regimes (shapes) of a solved line.
SUSPENDED = 0        # no seabed contact (taut when V_A > 0)
TOUCHDOWN = 1        # lower part on the seabed, H > 0
SLACK_HANGING = 2    # lying slack on the seabed, hanging vertically to the fairlead, H = 0
ON_SEABED = 3        # fairlead on the seabed: the whole line grounded, V_F = 0
SLACK = 4            # weightless line shorter than the distance: no tension
REGIME_NAMES: tuple[str, ...] = ("suspended", "touchdown", "slack_hanging", "on_seabed", "slack")

DEFAULT_TOLERANCE = 1e-10
"""Convergence tolerance on the fairlead position, relative to the line's unstretched length."""
DEFAULT_MAX_ITERATIONS = 100
DEFAULT_MAX_STRAIN = 0.5
"""A line is declared unable to reach when the anchor-fairlead distance exceeds
``L (1 + max_strain)``: a tension of ``max_strain EA``, far beyond any breaking load."""


class LineError(FlotillaError):
    """A mooring line that cannot be solved: it cannot reach its fairlead, the fairlead is
    below the seabed, or the catenary iteration did not converge. Names the line."""

    def __init__(self, message: str, *, line: str | None = None, status: int | None = None):
        self.line = line
        self.status = status
        super().__init__(f"mooring line '{line}': {message}" if line is not None else message)


class LineInputError(LineError, ValueError):
    """Invalid line properties (non-positive length or stiffness, non-finite weight...)."""


# ---------------------------------------------------------------------------------------------
# Compiled pieces.
# ---------------------------------------------------------------------------------------------

@njit(cache=True)
def _asinhc(y):
    """asinh(y) / y, 1 at y = 0."""
    if abs(y) < 1e-4:
        y2 = y * y
        return 1.0 - y2 / 6.0 + 0.075 * y2 * y2
    return math.asinh(y) / y


@njit(cache=True)
def _suspended_piece(horizontal, v_top, length, weight, stiffness):
    """Span of a suspended piece of fixed length whose upper end carries ``v_top``.

    Returns dx, dz [m] and the partial derivatives dx/dH, dx/dV, dz/dH, dz/dV [m/N], where
    V shifts the vertical tension uniformly along the piece (``V_b = V_t - w l``).
    """
    v_bottom = v_top - weight * length
    a = v_top / horizontal
    b = v_bottom / horizontal
    sa = math.sqrt(1.0 + a * a)
    sb = math.sqrt(1.0 + b * b)
    l_h = length / horizontal
    if a * b >= 0.0:
        den = a * sb + b * sa
        q = 1.0 if den == 0.0 else (a + b) / den
        dx_cat = length * q * _asinhc(weight * length / horizontal * q)
        g = l_h * q / (sa * sb)                       # (a / sa - b / sb) / w
    else:
        dx_cat = horizontal * (math.asinh(a) - math.asinh(b)) / weight
        g = (a / sa - b / sb) / weight
    dx = dx_cat + horizontal * length / stiffness
    dz = length * (a + b) / (sa + sb) + length * (v_top + v_bottom) / (2.0 * stiffness)
    dx_dh = dx_cat / horizontal - g + length / stiffness
    cross = -l_h * (a + b) / ((sa + sb) * sa * sb)    # dx/dV = dz/dH
    dz_dv = g + length / stiffness
    return dx, dz, dx_dh, cross, cross, dz_dv


@njit(cache=True)
def _touchdown_piece(horizontal, v_top, weight, stiffness):
    """Span of the suspended piece that leaves the seabed (V = 0 at its lower end, w > 0).

    Its length ``v_top / w`` changes with V; returns dx, dz and dx/dH, dx/dV, dz/dH, dz/dV.
    """
    a = v_top / horizontal
    sa = math.sqrt(1.0 + a * a)
    length = v_top / weight
    dx = length * _asinhc(a) + horizontal * length / stiffness
    dz = length * a / (sa + 1.0) + v_top * length / (2.0 * stiffness)
    if abs(a) < 1e-3:
        k = a * a * a / 3.0 - 0.3 * a * a * a * a * a   # asinh(a) - a / sa
    else:
        k = math.asinh(a) - a / sa
    dx_dh = k / weight + length / stiffness
    dx_dv = 1.0 / (weight * sa) + horizontal / (weight * stiffness)
    dz_dh = -(a * a / (sa * (sa + 1.0))) / weight
    dz_dv = a / (weight * sa) + v_top / (weight * stiffness)
    return dx, dz, dx_dh, dx_dv, dz_dh, dz_dv


@njit(cache=True)
def _grounded_piece(tension, tension_h, tension_v, length, length_v, weight, stiffness, friction):
    """One grounded piece walked from its upper end (tension ``tension`` and its derivatives
    with respect to H and V_F) towards the anchor. Returns the piece's dx, d(dx)/dH,
    d(dx)/dV and the tension at its lower end with its derivatives."""
    rate = friction * weight if weight > 0.0 else 0.0
    if tension <= 0.0:
        return length, 0.0, length_v, 0.0, 0.0, 0.0
    if rate * length <= tension:
        integral_h = length * tension_h
        integral_v = length_v * (tension - rate * length) + length * tension_v
        integral = length * (tension - 0.5 * rate * length)
        new_tension = tension - rate * length
        new_h = tension_h
        new_v = tension_v - rate * length_v
    else:
        integral = tension * tension / (2.0 * rate)
        integral_h = tension * tension_h / rate
        integral_v = tension * tension_v / rate
        new_tension = 0.0
        new_h = 0.0
        new_v = 0.0
    return (length + integral / stiffness, integral_h / stiffness, length_v + integral_v / stiffness,
            new_tension, new_h, new_v)


@njit(cache=True)
def _find_touchdown(v_anchor, lengths, weights, loads):
    """Touchdown of a line whose anchor lies on the seabed, given the vertical tension
    ``v_anchor`` the anchor would carry if the line were suspended (< 0: part rests).

    Only heavy parts rest on the seabed: the leading run of segments with ``w > 0`` joined by
    clump weights (``P >= 0``). Walking up from the anchor, the touchdown is the first point
    where the vertical tension reaches zero, or the end of that run. Returns the segment
    index (-1: no contact) and whether the touchdown lies inside it (else at its top).
    """
    m = lengths.shape[0]
    if v_anchor >= 0.0 or weights[0] <= 0.0:
        return -1, False
    v = v_anchor
    for k in range(m):
        if weights[k] <= 0.0:
            return k - 1, False
        if v + weights[k] * lengths[k] >= 0.0:
            return k, True
        v += weights[k] * lengths[k]
        if k < m - 1:
            if loads[k] < 0.0:
                return k, False
            v += loads[k]
            if v >= 0.0:
                return k, False
    return m - 1, False


@njit(cache=True)
def _total_weight(lengths, weights, loads):
    """Weight in water of a whole line [N]: the segments' plus the point loads at their upper
    joints (the load of the last segment, at the fairlead, is ignored)."""
    m = lengths.shape[0]
    total = 0.0
    for k in range(m):
        total += weights[k] * lengths[k]
        if k < m - 1:
            total += loads[k]
    return total


@njit(cache=True)
def _evaluate(horizontal, v_fairlead, lengths, weights, stiffnesses, loads, contact, friction):
    """Fairlead position (x, z) [m] relative to the anchor for given (H, V_F).

    Returns x, z, dx/dH, dx/dV, dz/dH, dz/dV, H_A, V_A, regime, grounded length and the
    vertical tension where the line leaves the seabed (negative: an inconsistent shape, the
    suspended part heading into the seabed). ``loads[k]`` is the point load at the top of
    segment k (ignored for the last segment).
    """
    m = lengths.shape[0]
    total_weight = _total_weight(lengths, weights, loads)
    x = 0.0
    z = 0.0
    x_h = 0.0
    x_v = 0.0
    z_h = 0.0
    z_v = 0.0
    v_anchor = v_fairlead - total_weight
    touchdown = -1
    inside = False
    if contact:
        touchdown, inside = _find_touchdown(v_anchor, lengths, weights, loads)
    lowest = 0 if touchdown < 0 else touchdown + 1
    # suspended segments, walked down from the fairlead so that V_F is exact at the top
    v_top = v_fairlead
    v_bottom = v_fairlead
    for j in range(m - 1, lowest - 1, -1):
        dx, dz, a, b, c, d = _suspended_piece(horizontal, v_top, lengths[j], weights[j], stiffnesses[j])
        x += dx
        z += dz
        x_h += a
        x_v += b
        z_h += c
        z_v += d
        v_bottom = v_top - weights[j] * lengths[j]
        v_top = v_bottom
        if j > 0:
            v_top -= loads[j - 1]
    if touchdown < 0:
        return x, z, x_h, x_v, z_h, z_v, horizontal, v_bottom, SUSPENDED, 0.0, 0.0
    lift_off = 0.0 if inside else v_bottom
    # v_top is now the vertical tension at the top of the touchdown segment (inside) or just
    # above the touchdown joint (loads included, so it may be <= 0 there)
    grounded = 0.0
    tension = horizontal
    tension_h = 1.0
    tension_v = 0.0
    first = touchdown
    if inside:
        k = touchdown
        w = weights[k]
        v_k = v_top if v_top > 0.0 else 0.0
        suspended_length = v_k / w
        ground_v = -1.0 / w
        if suspended_length > lengths[k]:
            suspended_length = lengths[k]
            ground_v = 0.0
        if v_k > 0.0:
            dx, dz, a, b, c, d = _touchdown_piece(horizontal, v_k, w, stiffnesses[k])
            x += dx
            z += dz
            x_h += a
            x_v += b
            z_h += c
            z_v += d
        length_ground = lengths[k] - suspended_length
        dx, ah, av, tension, tension_h, tension_v = _grounded_piece(
            tension, tension_h, tension_v, length_ground, ground_v, w, stiffnesses[k], friction)
        x += dx
        x_h += ah
        x_v += av
        grounded += length_ground
        first = touchdown - 1
    for k in range(first, -1, -1):
        dx, ah, av, tension, tension_h, tension_v = _grounded_piece(
            tension, tension_h, tension_v, lengths[k], 0.0, weights[k], stiffnesses[k], friction)
        x += dx
        x_h += ah
        x_v += av
        grounded += lengths[k]
    return x, z, x_h, x_v, z_h, z_v, tension, 0.0, TOUCHDOWN, grounded, lift_off


@njit(cache=True)
def _vertical_piece(v_top, v_bottom, length, weight, stiffness):
    """Rise of a piece hanging vertically (H -> 0), folding where V changes sign; returns
    dz and dz/dV (V shifting uniformly along the piece)."""
    if v_top >= 0.0 and v_bottom >= 0.0:
        return length * (1.0 + (v_top + v_bottom) / (2.0 * stiffness)), length / stiffness
    if v_top <= 0.0 and v_bottom <= 0.0:
        return -length * (1.0 - (v_top + v_bottom) / (2.0 * stiffness)), length / stiffness
    v_pos = v_top if v_top > 0.0 else v_bottom
    v_neg = -(v_bottom if v_top > 0.0 else v_top)
    rate = abs(weight)
    l_pos = v_pos / rate
    l_neg = length - l_pos
    dz = l_pos * (1.0 + v_pos / (2.0 * stiffness)) - l_neg * (1.0 + v_neg / (2.0 * stiffness))
    dz_dv = (2.0 + (v_pos + v_neg) / (2.0 * stiffness)) / rate + length / (2.0 * stiffness)
    return dz, dz_dv


@njit(cache=True)
def _vertical_limit(v_fairlead, lengths, weights, stiffnesses, loads):
    """Limit H -> 0+ of a line whose anchor lies on the seabed: the suspended part hangs
    vertically above the touchdown. Returns z [m], dz/dV_F, grounded length [m]."""
    m = lengths.shape[0]
    total_weight = _total_weight(lengths, weights, loads)
    touchdown, inside = _find_touchdown(v_fairlead - total_weight, lengths, weights, loads)
    lowest = 0 if touchdown < 0 else touchdown + 1
    z = 0.0
    z_v = 0.0
    v_top = v_fairlead
    for j in range(m - 1, lowest - 1, -1):
        v_bottom = v_top - weights[j] * lengths[j]
        dz, dz_dv = _vertical_piece(v_top, v_bottom, lengths[j], weights[j], stiffnesses[j])
        z += dz
        z_v += dz_dv
        v_top = v_bottom
        if j > 0:
            v_top -= loads[j - 1]
    grounded = 0.0
    if touchdown >= 0:
        for k in range(touchdown):
            grounded += lengths[k]
        if inside:
            v_k = v_top if v_top > 0.0 else 0.0
            hanging = min(v_k / weights[touchdown], lengths[touchdown])
            z += hanging * (1.0 + v_k / (2.0 * stiffnesses[touchdown]))
            z_v += (1.0 + v_k / stiffnesses[touchdown]) / weights[touchdown]
            grounded += lengths[touchdown] - hanging
        else:
            grounded += lengths[touchdown]
    return z, z_v, grounded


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
def _newton(X, Z, lengths, weights, stiffnesses, loads, contact, friction, horizontal, vertical,
            tol, max_iterations, keep_positive):
    """Damped Newton iteration on (H, V_F); returns H, V_F, converged, iterations."""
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
def solve_line(X, Z, lengths, weights, stiffnesses, loads, contact, friction, max_strain,
               horizontal_guess, vertical_guess, tolerance, max_iterations):
    """Compiled solver of one line (see the module docstring).

    X [m] horizontal span (>= 0), Z [m] rise of the fairlead above the anchor; lengths,
    weights [N/m], stiffnesses [N], loads [N] per segment from the anchor (``loads[k]`` at the
    top joint of segment k, the last ignored); contact: the anchor is on the seabed and the
    line may rest on it; friction: seabed friction coefficient; max_strain: reach limit;
    (horizontal_guess, vertical_guess): warm start, ignored unless ``horizontal_guess > 0``;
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
    h = horizontal_guess
    v = vertical_guess
    if h > 0.0 and math.isfinite(h) and math.isfinite(v):
        if keep_positive and v <= 0.0:
            v = 1e-3 * abs(total_weight)
        h, v, converged, iterations = _newton(X, Z, lengths, weights, stiffnesses, loads, contact,
                                              friction, h, v, tol, max_iterations, keep_positive)
    if not converged:
        h, v = _initial_guess(X, Z, total_length, total_weight, total_length / compliance, contact)
        h, v, converged, more = _newton(X, Z, lengths, weights, stiffnesses, loads, contact,
                                        friction, h, v, tol, max_iterations, keep_positive)
        iterations += more
    if not converged:
        return h, v, 0.0, 0.0, NOT_CONVERGED, SUSPENDED, 0.0, iterations
    r = _evaluate(h, v, lengths, weights, stiffnesses, loads, contact, friction)
    if r[10] < -1e-9 * (abs(total_weight) + h):
        return h, v, r[6], r[7], NO_SHAPE, r[8], r[9], iterations
    return h, v, r[6], r[7], CONVERGED, r[8], r[9], iterations


# ---------------------------------------------------------------------------------------------
# Python entry point.
# ---------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class LineSegment:
    """One segment of a line: unstretched length [m] (> 0), weight in water per length [N/m]
    (positive sinks, negative buoyant), axial stiffness EA [N] (> 0), and the point load [N] at
    its upper joint (clump weight > 0, buoy < 0; ignored on the segment at the fairlead)."""

    length: float
    weight: float
    stiffness: float
    load_at_top: float = 0.0


@dataclass(frozen=True)
class LineProfile:
    """Shape of a solved line at ``n`` points along the unstretched arc length.

    arc_length, x, z [m] (x horizontal from the anchor towards the fairlead, z up from the
    anchor), tension [N] (effective tension magnitude).
    """

    arc_length: np.ndarray
    x: np.ndarray
    z: np.ndarray
    tension: np.ndarray


@dataclass(frozen=True)
class CatenarySolution:
    """A solved line. Forces in the line's vertical plane [N].

    horizontal_force: H, the line pulls the fairlead horizontally towards the anchor.
    vertical_force: V_F, the line pulls the fairlead downwards (negative: upwards).
    anchor_horizontal_force: H_A, the line pulls the anchor horizontally towards the fairlead.
    anchor_vertical_force: V_A, the line pulls the anchor upwards (negative: downwards).
    regime: one of :data:`REGIME_NAMES`; grounded_length [m] unstretched length on the seabed.
    """

    name: str
    horizontal_span: float
    vertical_rise: float
    segments: tuple[LineSegment, ...]
    seabed_contact: bool
    friction: float
    horizontal_force: float
    vertical_force: float
    anchor_horizontal_force: float
    anchor_vertical_force: float
    regime: str
    grounded_length: float
    iterations: int

    @property
    def fairlead_tension(self) -> float:
        return math.hypot(self.horizontal_force, self.vertical_force)

    @property
    def anchor_tension(self) -> float:
        return math.hypot(self.anchor_horizontal_force, self.anchor_vertical_force)

    @property
    def is_taut(self) -> bool:
        """True when the line pulls its anchor upwards (V_A > 0)."""
        return self.anchor_vertical_force > 0.0

    def profile(self, n: int = 50) -> LineProfile:
        return catenary_profile(self, n)


def _segments(length, weight, stiffness, joint_loads, name) -> tuple[LineSegment, ...]:
    lengths = np.atleast_1d(np.asarray(length, dtype=float))
    weights = np.broadcast_to(np.asarray(weight, dtype=float), lengths.shape)
    stiffnesses = np.broadcast_to(np.asarray(stiffness, dtype=float), lengths.shape)
    if lengths.ndim != 1 or lengths.size == 0:
        raise LineInputError(f"length must be a number or a 1-D sequence of segment lengths (got {length!r})",
                             line=name)
    loads = np.zeros(lengths.size)
    if joint_loads is not None:
        given = np.atleast_1d(np.asarray(joint_loads, dtype=float))
        if given.size != lengths.size - 1:
            raise LineInputError(f"joint_loads needs one value per joint ({lengths.size - 1} for "
                                 f"{lengths.size} segments), got {given.size}", line=name)
        loads[:-1] = given
    segments = tuple(LineSegment(float(a), float(b), float(c), float(d))
                     for a, b, c, d in zip(lengths, weights, stiffnesses, loads))
    check_segments(segments, name)
    return segments


def check_segments(segments, name: str) -> None:
    """Raise :class:`LineInputError` (a ValueError) for invalid segment properties."""
    if len(segments) == 0:
        raise LineInputError("a line needs at least one segment", line=name)
    for i, seg in enumerate(segments):
        where = f"segment {i}: " if len(segments) > 1 else ""
        if not (math.isfinite(seg.length) and seg.length > 0.0):
            raise LineInputError(f"{where}unstretched length must be positive [m] (got {seg.length!r})",
                                 line=name)
        if not (math.isfinite(seg.stiffness) and seg.stiffness > 0.0):
            raise LineInputError(f"{where}axial stiffness EA must be positive [N] (got {seg.stiffness!r})",
                                 line=name)
        if not math.isfinite(seg.weight):
            raise LineInputError(f"{where}weight in water must be finite [N/m] (got {seg.weight!r})",
                                 line=name)
        if not math.isfinite(seg.load_at_top):
            raise LineInputError(f"{where}joint load must be finite [N] (got {seg.load_at_top!r})",
                                 line=name)


def status_message(status: int, horizontal_span: float, vertical_rise: float, total_length: float,
                   max_strain: float) -> str:
    """Explanation of a failure status of :func:`solve_line`."""
    distance = math.hypot(horizontal_span, vertical_rise)
    if status == OVERSTRETCHED:
        return (f"cannot reach its fairlead: the anchor-fairlead distance {distance:.6g} m exceeds "
                f"the unstretched length {total_length:.6g} m by more than the strain limit "
                f"{max_strain:g} (span {horizontal_span:.6g} m, rise {vertical_rise:.6g} m)")
    if status == BELOW_SEABED:
        return (f"the fairlead is {-vertical_rise:.6g} m below the seabed at its anchor "
                f"(span {horizontal_span:.6g} m)")
    if status == NOT_FINITE:
        return f"non-finite end positions (span {horizontal_span!r} m, rise {vertical_rise!r} m)"
    if status == NO_SHAPE:
        return (f"no equilibrium shape with only its heavy part on the seabed: a buoyant part "
                f"would have to lie on it (span {horizontal_span:.6g} m, rise {vertical_rise:.6g} m)")
    if status == NOT_CONVERGED:
        return (f"the catenary iteration did not converge (span {horizontal_span:.6g} m, "
                f"rise {vertical_rise:.6g} m, length {total_length:.6g} m)")
    return f"failed with status {status}"


def solve_catenary(horizontal_span: float, vertical_rise: float, length, weight, stiffness, *,
                   seabed_contact: bool = True, friction: float = 0.0, joint_loads=None,
                   warm_start: tuple[float, float] | None = None, name: str = "line",
                   tolerance: float = DEFAULT_TOLERANCE, max_iterations: int = DEFAULT_MAX_ITERATIONS,
                   max_strain: float = DEFAULT_MAX_STRAIN) -> CatenarySolution:
    """Solve one line from its anchor to its fairlead.

    horizontal_span [m] (>= 0) and vertical_rise [m] (positive up) of the fairlead from the
    anchor; length [m], weight [N/m] (weight in water per unstretched length, negative for a
    buoyant line) and stiffness [N] (EA): numbers, or sequences over the segments from the
    anchor to the fairlead (weight and stiffness may stay scalars); joint_loads [N]: point
    loads at the joints (one fewer than segments; clump weight > 0, buoy < 0).
    seabed_contact: the anchor lies on a horizontal seabed at its height and the line may rest
    on it (with no effect on a line of negative total weight); otherwise the line is suspended
    and the seabed ignored. friction: seabed friction coefficient (>= 0). warm_start: a previous
    solution's (H, V_F). tolerance: on the fairlead position relative to the length.

    Raises :class:`LineInputError` (a ValueError) for invalid properties and
    :class:`LineError` when the line cannot reach, or the iteration does not converge.
    """
    segments = _segments(length, weight, stiffness, joint_loads, name)
    if not (math.isfinite(friction) and friction >= 0.0):
        raise LineInputError(f"seabed friction coefficient must be >= 0 (got {friction!r})", line=name)
    if not (math.isfinite(max_strain) and max_strain > 0.0):
        raise LineInputError(f"max_strain must be positive (got {max_strain!r})", line=name)
    if not (math.isfinite(tolerance) and tolerance > 0.0):
        raise LineInputError(f"tolerance must be positive (got {tolerance!r})", line=name)
    if horizontal_span < 0.0:
        raise LineInputError(f"horizontal span must be >= 0 [m] (got {horizontal_span!r})", line=name)
    lengths, weights, stiffnesses, loads = _arrays(segments)
    h0, v0 = (0.0, 0.0) if warm_start is None else (float(warm_start[0]), float(warm_start[1]))
    h, v, h_anchor, v_anchor, status, regime, grounded, iterations = solve_line(
        float(horizontal_span), float(vertical_rise), lengths, weights, stiffnesses, loads,
        bool(seabed_contact), float(friction), float(max_strain), h0, v0, float(tolerance),
        int(max_iterations))
    if status != CONVERGED:
        raise LineError(status_message(status, horizontal_span, vertical_rise, float(lengths.sum()),
                                       max_strain), line=name, status=status)
    return CatenarySolution(name=name, horizontal_span=float(horizontal_span),
                            vertical_rise=float(vertical_rise), segments=segments,
                            seabed_contact=bool(seabed_contact), friction=float(friction),
                            horizontal_force=h, vertical_force=v, anchor_horizontal_force=h_anchor,
                            anchor_vertical_force=v_anchor, regime=REGIME_NAMES[regime],
                            grounded_length=grounded, iterations=iterations)


def _arrays(segments):
    lengths = np.array([s.length for s in segments])
    weights = np.array([s.weight for s in segments])
    stiffnesses = np.array([s.stiffness for s in segments])
    loads = np.array([s.load_at_top for s in segments])
    loads[-1] = 0.0
    return lengths, weights, stiffnesses, loads


# ---------------------------------------------------------------------------------------------
# Profile (plain Python: for output and plots).
# ---------------------------------------------------------------------------------------------

def catenary_profile(solution: CatenarySolution, n: int = 50) -> LineProfile:
    """Shape and tension of a solved line at ``n`` points uniformly spaced in arc length."""
    if n < 2:
        raise ValueError(f"a profile needs at least 2 points (got n = {n})")
    lengths, weights, stiffnesses, loads = _arrays(solution.segments)
    m = lengths.size
    H = solution.horizontal_force
    V_F = solution.vertical_force
    friction = solution.friction
    regime = solution.regime
    squeeze = 1.0
    # pieces from the anchor: ("ground", s0, length, w, EA, tension at top) or
    # ("hang", s0, length, w, EA, V at bottom)
    pieces = []
    starts = np.concatenate([[0.0], np.cumsum(lengths)])
    if regime in ("suspended", "slack"):
        v = V_F - float(np.sum(weights * lengths) + np.sum(loads[:-1]))
        for k in range(m):
            pieces.append(("hang", starts[k], lengths[k], weights[k], stiffnesses[k], v))
            v += weights[k] * lengths[k] + (loads[k] if k < m - 1 else 0.0)
    elif regime == "on_seabed":
        tension = H
        tops = []
        for k in range(m - 1, -1, -1):
            tops.append(tension)
            tension = max(tension - friction * max(weights[k], 0.0) * lengths[k], 0.0)
        for k in range(m):
            pieces.append(("ground", starts[k], lengths[k], weights[k], stiffnesses[k], tops[m - 1 - k]))
    else:
        grounded = solution.grounded_length
        # split at the touchdown (arc length = grounded length)
        ground_pieces = []
        hang_pieces = []
        for k in range(m):
            s0, s1 = starts[k], starts[k + 1]
            if s1 <= grounded + 1e-12 * starts[-1]:
                ground_pieces.append([s0, lengths[k], weights[k], stiffnesses[k], 0.0])
            elif s0 >= grounded - 1e-12 * starts[-1]:
                hang_pieces.append([s0, lengths[k], weights[k], stiffnesses[k], k])
            else:
                ground_pieces.append([s0, grounded - s0, weights[k], stiffnesses[k], 0.0])
                hang_pieces.append([grounded, s1 - grounded, weights[k], stiffnesses[k], k])
        tension = H
        for piece in reversed(ground_pieces):
            piece[4] = tension
            tension = max(tension - friction * max(piece[2], 0.0) * piece[1], 0.0)
        for s0, ell, w, ea, top in ground_pieces:
            pieces.append(("ground", s0, ell, w, ea, top if regime == "touchdown" else 0.0))
        if regime == "slack_hanging" and grounded > 0.0:
            # the slack grounded part is longer than the span: drawn compressed onto it
            squeeze = min(solution.horizontal_span / grounded, 1.0)
        # vertical tension at the bottom of each hanging piece, from the fairlead down
        v = V_F
        bottoms = []
        for s0, ell, w, ea, k in reversed(hang_pieces):
            v -= w * ell
            bottoms.append(v)
            if s0 == starts[k] and k > 0:
                v -= loads[k - 1]
        bottoms.reverse()
        if bottoms:
            bottoms[0] = max(bottoms[0], 0.0)
        for (s0, ell, w, ea, _), v_bottom in zip(hang_pieces, bottoms):
            pieces.append(("hang", s0, ell, w, ea, v_bottom))
    s = np.linspace(0.0, starts[-1], n)
    x = np.zeros(n)
    z = np.zeros(n)
    tension_out = np.zeros(n)
    x0 = 0.0
    z0 = 0.0
    index = 0
    for p, (kind, s0, ell, w, ea, value) in enumerate(pieces):
        last = p == len(pieces) - 1
        while index < n and (s[index] <= s0 + ell or last):
            u = min(max(s[index] - s0, 0.0), ell)
            x[index], z[index], tension_out[index] = _point(kind, H, u, ell, w, ea, value, friction)
            if kind == "ground":
                x[index] *= squeeze
            x[index] += x0
            z[index] += z0
            index += 1
        dx, dz, _ = _point(kind, H, ell, ell, w, ea, value, friction)
        if kind == "ground":
            dx *= squeeze
        x0 += dx
        z0 += dz
    return LineProfile(arc_length=s, x=x, z=z, tension=tension_out)


def _point(kind, H, u, ell, w, ea, value, friction):
    """(dx, dz, tension) at distance u above the lower end of a piece."""
    if kind == "ground":
        rate = friction * max(w, 0.0)
        t0 = value - rate * ell                     # tension at the lower end, before clipping
        if t0 >= 0.0:
            integral = t0 * u + 0.5 * rate * u * u
        else:
            zero = -t0 / rate
            integral = 0.5 * rate * (u - zero) ** 2 if u > zero else 0.0
        return u + integral / ea, 0.0, max(t0 + rate * u, 0.0)
    v_bottom = value
    v_top = v_bottom + w * u
    if u == 0.0:
        return 0.0, 0.0, math.hypot(H, v_bottom)
    if H > 0.0:
        dx, dz = _suspended_piece(H, v_top, u, w, ea)[:2]
    else:
        dx, dz = 0.0, math.copysign(u * (1.0 + (abs(v_top) + abs(v_bottom)) / (2.0 * ea)), v_top + v_bottom)
    return dx, dz, math.hypot(H, v_top)
