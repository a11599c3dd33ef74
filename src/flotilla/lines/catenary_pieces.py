"""Compiled pieces of the elastic catenary: the span of one piece of line, and of a whole
(multi-segment) line for given fairlead tensions (:func:`_evaluate`), in the line's plane.

A line runs from its anchor (end A, arc length ``s = 0``) to its fairlead (end B, ``s = L``);
``x`` is horizontal from the anchor towards the fairlead, ``z`` up. ``(H, V_F)`` [N] are the
horizontal and vertical components of the tension at the fairlead.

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
"""

from __future__ import annotations

import math

from numba import njit

# Regimes (shapes) of a solved line.
SUSPENDED = 0        # no seabed contact (taut when V_A > 0)
TOUCHDOWN = 1        # lower part on the seabed, H > 0
SLACK_HANGING = 2    # lying slack on the seabed, hanging vertically to the fairlead, H = 0
ON_SEABED = 3        # fairlead on the seabed: the whole line grounded, V_F = 0
SLACK = 4            # weightless line shorter than the distance: no tension
REGIME_NAMES: tuple[str, ...] = ("suspended", "touchdown", "slack_hanging", "on_seabed", "slack")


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
