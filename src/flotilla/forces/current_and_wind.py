"""Hull loads of the current and the wind, from load coefficients against the relative heading.

For a flow (the current, or the wind) of speed ``U(t)`` going in the global direction ``d``
(``environment.current`` / ``environment.wind``), body ``b`` with coefficients feels

    u_rel = U(t) s_b (cos d, sin d) - v_b            (horizontal, global axes [m/s])
    beta  = atan2(u_rel) - psi_b                      (where the relative flow goes, body axes)
    f     = c_b(beta) |u_rel|^2                       (6 components, heading axes, about P_b)

with ``s_b`` the flow's speed at the body's ``reference_z`` over ``U`` (current profile, wind
profile), ``v_b`` the horizontal velocity of the CoG (total motion: wave-frequency motion
included; zero with ``relative_velocity: false``), ``psi_b`` the heading of the body (the
direction of its x axis projected on the horizontal plane) and ``c_b`` the table interpolated
linearly and periodically in ``beta``. The heading axes are the body's x axis and the axis
normal to it, both horizontal, and z up: the coefficients are OCIMF's (defined for an upright
hull), so roll and pitch do not tilt the load. The load is rotated to global axes and its moment
moved from the load point ``P_b`` to the CoG (``M_G = M_P + r_P x F``); a yaw-rate term
``M_z = -c_r |r| r`` (r the yaw rate [rad/s]) adds the damping of the hull's yaw in still flow,
which the table does not see.

Shielding (off unless the case gives it): body ``b`` in the lee of body ``s`` has its load
multiplied by ``g(theta)``, a user's factor table against the angle ``theta`` of the horizontal
line from ``s``'s CoG to ``b``'s, counter-clockwise from the flow's direction (``theta = 0``:
``b`` directly downstream), interpolated periodically, and 1 beyond a given distance; several
shielding bodies multiply their factors. The positions are the current ones, so a body moving
out of the lee leaves its shadow.

``U(t) = U_mean + ramp(t) u'(t)``: the mean (and the whole current) is steady from t = 0, so
that a run starting from the static equilibrium (which includes them) starts at rest; the gusts
``u'`` (``flow.gusts``) rise with the waves' ramp. ``u'`` is synthesised once on a time grid
(``forces.excitation_grid``) and interpolated by both engines.
"""

from __future__ import annotations

import math
from collections import namedtuple
from dataclasses import dataclass, field, replace

import numpy as np
from numba import njit

from ..jit import inner_kernel
from ..kinematics import Kinematics
from ..waves.ramp import smooth_ramp
from .excitation_grid import ExcitationGrid, evaluate_grid, frozen, smooth_ramp_scalar
from .point_loads import add_point_force, point_position

@dataclass(frozen=True, eq=False)
class FlowLoadModel:
    """One flow and the hull loads of the bodies in it.

    Attributes
    ----------
    name : "current" or "wind".
    direction : where the flow goes [rad], counter-clockwise from +x.
    mean_speed : steady speed U_mean [m/s] (current: at the surface; wind: 1-hour mean at the
        reference height).
    gust : the un-ramped gust u'(t) [m/s] on a time grid (one column), or None (steady flow).
    ramp_duration : the gusts' start-up ramp [s].
    speed_factor : (B,) the flow's speed at each body's reference height over U.
    angles : (B, n_a) [rad] each body's table angles, increasing over one period from
        ``angles[b, 0]`` to ``angles[b, 0] + 2 pi`` (padded after ``counts[b]`` rows).
    counts : (B,) rows of each body's table (0: no load on that body).
    coefficients : (B, n_a, 6) [N/(m/s)^2, N m/(m/s)^2] c_x, c_y, c_z, c_mx, c_my, c_mz in
        heading axes about the load point.
    load_point : (B, 3) [m] load point in body axes relative to the CoG.
    yaw_rate : (B,) [N m s^2] yaw-rate coefficient c_r.
    relative : (B,) bool, the flow relative to the body's velocity.
    shield_body, shield_by : (n_s,) int, the shielded body and the shielding one of each pair.
    shield_angles : (n_s, n_g) [rad] the factor tables' angles (one period, padded as ``angles``).
    shield_counts : (n_s,) rows of each factor table.
    shield_factors : (n_s, n_g) the factors.
    shield_range : (n_s,) [m] horizontal distance beyond which a pair's factor is 1 (inf: none).
    """

    name: str
    direction: float
    mean_speed: float
    gust: ExcitationGrid | None
    ramp_duration: float
    speed_factor: np.ndarray
    angles: np.ndarray
    counts: np.ndarray
    coefficients: np.ndarray
    load_point: np.ndarray
    yaw_rate: np.ndarray
    relative: np.ndarray
    shield_body: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    shield_by: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    shield_angles: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    shield_counts: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    shield_factors: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    shield_range: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @classmethod
    def none(cls, name: str, n_bodies: int) -> "FlowLoadModel":
        """No flow and no load."""
        return cls(name=name, direction=0.0, mean_speed=0.0, gust=None, ramp_duration=0.0,
                   speed_factor=np.ones(n_bodies), angles=np.zeros((n_bodies, 2)),
                   counts=np.zeros(n_bodies, dtype=np.int64), coefficients=np.zeros((n_bodies, 2, 6)),
                   load_point=np.zeros((n_bodies, 3)), yaw_rate=np.zeros(n_bodies),
                   relative=np.ones(n_bodies, dtype=bool))

    @property
    def active(self) -> bool:
        """True if some body has a load: in still water (air) too, a body that moves feels its
        table against its own velocity."""
        return bool(np.any(self.counts > 0))

    @property
    def moving(self) -> bool:
        """True if the flow moves (a mean speed or gusts)."""
        return self.mean_speed > 0.0 or self.gust is not None

    def steady(self) -> "FlowLoadModel":
        """The same flow without its gusts (the static equilibrium's mean flow)."""
        return replace(self, gust=None)

    def speed(self, t) -> np.ndarray | float:
        """U(t) [m/s] at the reference height (wind) or surface (current), ramped gusts included;
        ``t`` [s] scalar or array."""
        times = np.asarray(t, dtype=float)
        if self.gust is None:
            return np.full(times.shape, self.mean_speed) if times.ndim else self.mean_speed
        gust = self.gust.evaluate_many(np.atleast_1d(times))[:, 0]
        value = self.mean_speed + smooth_ramp(np.atleast_1d(times), self.ramp_duration) * gust
        return value if times.ndim else float(value[0])


def shielding_factor(model: FlowLoadModel, body: int, position: np.ndarray) -> float:
    """The product of the shielding factors of ``body`` at the CoG positions (B, 3) [m]."""
    factor = 1.0
    for k in np.flatnonzero(model.shield_body == body):
        r = position[body, :2] - position[model.shield_by[k], :2]
        distance = math.hypot(r[0], r[1])
        if distance == 0.0 or distance > model.shield_range[k]:
            continue
        theta = math.atan2(r[1], r[0]) - model.direction
        n = model.shield_counts[k]
        factor *= float(np.interp(theta, model.shield_angles[k, :n], model.shield_factors[k, :n], period=2 * math.pi))
    return factor


def flow_load(model: FlowLoadModel, t: float, kinematics: Kinematics) -> np.ndarray:
    """(B, 6) hull load of the flow [N, N m] about the CoGs, global axes, at time ``t`` [s]."""
    n_bodies = kinematics.position.shape[0]
    out = np.zeros((n_bodies, 6))
    if not model.active:
        return out
    speed = model.speed(t)
    rotation, velocity = kinematics.rotation, kinematics.velocity
    for b in np.flatnonzero(model.counts > 0):
        flow = speed * model.speed_factor[b] * np.array([math.cos(model.direction), math.sin(model.direction)])
        relative = flow - velocity[b, :2] if model.relative[b] else flow
        psi = math.atan2(rotation[b, 1, 0], rotation[b, 0, 0])
        beta = math.atan2(relative[1], relative[0]) - psi
        n = model.counts[b]
        angles = model.angles[b, :n]
        c = np.array([np.interp(beta, angles, model.coefficients[b, :n, k], period=2 * math.pi) for k in range(6)])
        c *= (relative @ relative) * shielding_factor(model, b, kinematics.position)
        heading = np.array([[math.cos(psi), -math.sin(psi), 0.0], [math.sin(psi), math.cos(psi), 0.0],
                            [0.0, 0.0, 1.0]])
        force, moment = heading @ c[:3], heading @ c[3:]
        arm = rotation[b] @ model.load_point[b]
        moment = moment + np.cross(arm, force)
        r = velocity[b, 5]
        moment[2] -= model.yaw_rate[b] * abs(r) * r
        out[b, :3] += force
        out[b, 3:] += moment
    return out


# -- compiled ------------------------------------------------------------------------------------
FlowLoadArrays = namedtuple("FlowLoadArrays", [
    "active", "direction", "mean_speed", "gusty", "gust_values", "gust_derivatives", "gust_time_step",
    "ramp_duration", "speed_factor", "angles", "counts", "coefficients", "load_point", "yaw_rate", "relative",
    "shield_body", "shield_by", "shield_angles", "shield_counts", "shield_factors", "shield_range"])
"""A flow's hull loads in the compiled model (:func:`pack`): ``active`` (bool, any load),
``direction`` (2,) the flow's unit vector (cos d, sin d), ``mean_speed`` [m/s], ``gusty`` (bool)
with the gust grid ``gust_values`` / ``gust_derivatives`` (N + 1, 1) [m/s, m/s^2] on
``j gust_time_step`` [s] (zeros (2, 1) when steady) and its ``ramp_duration`` [s]; the
per-body arrays and the shielding pairs of :class:`FlowLoadModel` (``counts``, ``shield_body``,
``shield_by``, ``shield_counts`` int64, ``relative`` bool)."""

FlowLoadState = namedtuple("FlowLoadState", ["gust"])
"""A flow's run state: ``gust`` (1,) [m/s] work array (the un-ramped gust of the last call)."""


def pack(model: FlowLoadModel) -> FlowLoadArrays:
    """The :data:`FlowLoadArrays` of ``model``."""
    f8 = lambda a: np.ascontiguousarray(a, dtype=np.float64)  # noqa: E731
    i8 = lambda a: np.ascontiguousarray(a, dtype=np.int64)  # noqa: E731
    if model.gust is not None:
        values, derivatives, step = model.gust.values, model.gust.derivatives, model.gust.time_step
    else:
        values, derivatives, step = np.zeros((2, 1)), np.zeros((2, 1)), 1.0
    return FlowLoadArrays(
        active=model.active, direction=f8([math.cos(model.direction), math.sin(model.direction)]),
        mean_speed=float(model.mean_speed), gusty=model.gust is not None, gust_values=frozen(values),
        gust_derivatives=frozen(derivatives), gust_time_step=float(step), ramp_duration=float(model.ramp_duration),
        speed_factor=f8(model.speed_factor), angles=f8(model.angles),
        counts=i8(model.counts), coefficients=f8(model.coefficients),
        load_point=f8(model.load_point), yaw_rate=f8(model.yaw_rate),
        relative=np.ascontiguousarray(model.relative, dtype=np.bool_),
        shield_body=i8(model.shield_body), shield_by=i8(model.shield_by), shield_angles=f8(model.shield_angles),
        shield_counts=i8(model.shield_counts), shield_factors=f8(model.shield_factors),
        shield_range=f8(model.shield_range))


def new_state(model: FlowLoadModel) -> FlowLoadState:
    """A fresh :data:`FlowLoadState`."""
    return FlowLoadState(gust=np.zeros(1))


@njit(cache=True, inline="always")
def _locate(angles, n, angle):
    """(i, w): the interval [angles[i], angles[i + 1]] of a periodic table over its first n
    angles [rad] (one period, increasing) holding ``angle`` [rad] once brought into that period,
    and the weight ``w`` of row i + 1 for linear interpolation."""
    start = angles[0]
    x = angle - start
    x = start + (x - 2.0 * np.pi * math.floor(x / (2.0 * np.pi)))
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if angles[mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo, (x - angles[lo]) / (angles[lo + 1] - angles[lo])


@inner_kernel
def _shielding(flow, body, position):
    """Compiled :func:`shielding_factor`."""
    shield_body, shield_by, shield_angles = flow.shield_body, flow.shield_by, flow.shield_angles
    shield_counts, shield_factors, shield_range, direction = flow.shield_counts, flow.shield_factors, \
        flow.shield_range, flow.direction
    factor = 1.0
    d = math.atan2(direction[1], direction[0])
    for k in range(shield_body.shape[0]):
        if shield_body[k] != body:
            continue
        s = shield_by[k]
        rx, ry = position[body, 0] - position[s, 0], position[body, 1] - position[s, 1]
        distance = math.sqrt(rx * rx + ry * ry)
        if distance == 0.0 or distance > shield_range[k]:
            continue
        i, w = _locate(shield_angles[k], shield_counts[k], math.atan2(ry, rx) - d)
        factor *= shield_factors[k, i] + w * (shield_factors[k, i + 1] - shield_factors[k, i])
    return factor


@njit(cache=True)
def accumulate_flow_load(flow, state, t, position, rotation, velocity, out):
    """Compiled :func:`flow_load` (the force kinds' signature, ``dynamics.registry``): adds the
    flow's hull loads at t [s] to ``out`` (B, 6) [N, N m]; rotation (B, 3, 3), velocity (B, 6)
    [m/s, rad/s]; position (B, 3) [m] (the load points, the shielding)."""
    active, direction, mean_speed, gusty = flow.active, flow.direction, flow.mean_speed, flow.gusty
    gust_values, gust_derivatives, gust_time_step = flow.gust_values, flow.gust_derivatives, flow.gust_time_step
    ramp_duration, speed_factor, angles, counts = flow.ramp_duration, flow.speed_factor, flow.angles, flow.counts
    coefficients, load_point, yaw_rate, relative = flow.coefficients, flow.load_point, flow.yaw_rate, flow.relative
    shield_body, gust = flow.shield_body, state.gust
    if not active:
        return
    speed = mean_speed
    if gusty:
        evaluate_grid(gust_values, gust_derivatives, gust_time_step, t, gust)
        speed += smooth_ramp_scalar(t, ramp_duration) * gust[0]
    has_shields = shield_body.shape[0] > 0
    for b in range(out.shape[0]):
        n = counts[b]
        if n == 0:
            continue
        ux = speed * speed_factor[b] * direction[0]
        uy = speed * speed_factor[b] * direction[1]
        if relative[b]:
            ux -= velocity[b, 0]
            uy -= velocity[b, 1]
        speed2 = ux * ux + uy * uy
        if speed2 == 0.0 and yaw_rate[b] == 0.0:
            continue
        if has_shields:
            speed2 *= _shielding(flow, b, position)
        S = rotation[b]
        # heading axes: the body's x axis projected on the horizontal plane (cos psi, sin psi)
        h = math.sqrt(S[0, 0] * S[0, 0] + S[1, 0] * S[1, 0])
        cp, sp = (S[0, 0] / h, S[1, 0] / h) if h > 0.0 else (1.0, 0.0)
        i, w = _locate(angles[b], n, math.atan2(cp * uy - sp * ux, cp * ux + sp * uy))
        c0 = (coefficients[b, i, 0] + w * (coefficients[b, i + 1, 0] - coefficients[b, i, 0])) * speed2
        c1 = (coefficients[b, i, 1] + w * (coefficients[b, i + 1, 1] - coefficients[b, i, 1])) * speed2
        c2 = (coefficients[b, i, 2] + w * (coefficients[b, i + 1, 2] - coefficients[b, i, 2])) * speed2
        c3 = (coefficients[b, i, 3] + w * (coefficients[b, i + 1, 3] - coefficients[b, i, 3])) * speed2
        c4 = (coefficients[b, i, 4] + w * (coefficients[b, i + 1, 4] - coefficients[b, i, 4])) * speed2
        c5 = (coefficients[b, i, 5] + w * (coefficients[b, i + 1, 5] - coefficients[b, i, 5])) * speed2
        # the force acts at the load point (its moment about the CoG), the table's moments beside it
        point = point_position(b, load_point[b], position, rotation)
        add_point_force(b, point, cp * c0 - sp * c1, sp * c0 + cp * c1, c2, position, out)
        r = velocity[b, 5]
        out[b, 3] += cp * c3 - sp * c4
        out[b, 4] += sp * c3 + cp * c4
        out[b, 5] += c5 - yaw_rate[b] * abs(r) * r
