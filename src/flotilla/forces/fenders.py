"""Fenders: compression-only contact elements with a nonlinear reaction-deflection curve,
viscous hysteresis and regularised Coulomb friction.

Geometry. A fender is mounted on side ``b``: a fixed plane (a quay face, ``body_b = -1``) or a
plane fixed in body ``b``. The plane passes through ``x_b`` with unit normal ``n`` pointing
out of ``b`` towards ``a`` (global for a fixed plane, body-``b`` axes for a body). Its
uncompressed face lies at the distance ``L0`` (``uncompressed_length``, the fender's height)
from that plane. Side ``a`` is a point ``x_a`` of a body (the hull point that meets the
fender). With the gap ``g = (x_a - x_b) . n`` the deflection is ``d = max(0, L0 - g)`` [m]. The
relative velocity of the contact ``v_r = v_a(x_a) - v_b(x_a)`` (velocities of the material
points of ``a`` and of ``b`` at ``x_a``; zero for the earth) gives exactly the deflection rate
``d' = -v_r . n`` (the rotation of ``n`` with body ``b`` included) and the tangential velocity
``v_t = v_r - (v_r . n) n``.

Forces, while in contact (``d > 0``)::

    F_n = max(curve(s d) + c_n d', 0)                          (never pulls)
    F_t = -mu F_n v_t / sqrt(|v_t|^2 + v_eps^2)                (|F_t| < mu F_n)

on ``a``: ``F = F_n n + F_t`` at ``x_a``; on ``b``: ``-F`` at the same point (one line of action:
the pair conserves angular momentum). ``s`` is 1 for a curve of the deflection in m and
``100 / L0`` for a curve of the deflection in % of the fender's height (as fender makers'
catalogues give it). Outside contact everything is zero.

Hysteresis model: a viscous term ``c_n d'`` on the deflection rate (Kelvin-Voigt), only in
contact, with the total clipped at zero. Why: it is memoryless (a function of the state, so it
fits the force-kernel pattern and the integrator's event location, where a loading/unloading
curve pair would need the maximum deflection reached as an extra state); it dissipates energy
on every loading-unloading cycle, which is what the hysteresis of rubber and pneumatic fenders
does; and ``c_n`` is easy to set from a damping ratio ``zeta = c_n / (2 sqrt(k m))`` or a
coefficient of restitution (``exp(-zeta pi / sqrt(1 - zeta^2))`` for a linear fender, slightly
modified by the clip). The clip means the body leaves the fender when ``F_n`` returns to zero,
before ``d`` does, and the force never pulls. With ``c_n > 0`` ``F_n`` jumps by ``c_n d'`` at the
instant of contact, which the contact event locates.

Friction model: Coulomb friction regularised with ``v_eps`` [m/s] (default 0.01): exact
opposition to the sliding direction and ``|F_t| -> mu F_n`` for ``|v_t| >> v_eps``, while
remaining a smooth function of the state (no stick-slip switching, no extra state). The price is
a small creep: a tangential load below ``mu F_n`` is held at a sliding speed of order
``v_eps F / (mu F_n)`` instead of zero.

Limitations: the plane is infinite (no edge of the fender's face); the contact point is ``x_a``
only (use several fenders for an extended contact).

:func:`fender_events` is the contact event function ``g - L0`` (positive when separated,
crossing 0 at contact and separation), continuous in the state.
"""

from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..kinematics import Kinematics
from .point_loads import add_point_force, material_velocity, place_point
from .tables import CurveArrays, curve_record, curve_value, evaluate_record, pack_curves

DEFAULT_FRICTION_VELOCITY = 0.01
"""Default regularisation velocity v_eps [m/s] of the fender friction."""


@dataclass(frozen=True)
class FenderModel:
    """Arrays over the n fenders.

    body_a : (n,) int, body of the contact point (>= 0); local_a : (n, 3) [m] in its axes
        relative to its CoG.
    body_b : (n,) int, body carrying the fender plane, -1 for a fixed plane; local_b : (n, 3)
        [m] a point of the plane (body axes relative to the CoG, or global when fixed);
        normal_b : (n, 3) unit outward normal (body-b axes, or global when fixed).
    uncompressed_length : (n,) [m] L0; argument_scale : (n,) [1/m] curve argument per metre
        of deflection (1, or 100 / L0 for a curve in %).
    curves : the n reaction curves [N], packed.
    damping : (n,) [N s/m] c_n; friction : (n,) [-] mu; friction_velocity : (n,) [m/s] v_eps.
    """

    names: tuple[str, ...]
    body_a: np.ndarray
    local_a: np.ndarray
    body_b: np.ndarray
    local_b: np.ndarray
    normal_b: np.ndarray
    uncompressed_length: np.ndarray
    argument_scale: np.ndarray
    curves: CurveArrays
    damping: np.ndarray
    friction: np.ndarray
    friction_velocity: np.ndarray

    @property
    def count(self) -> int:
        return len(self.names)


def fender_model(names, body_a, local_a, body_b, local_b, normal_b, curves, uncompressed_length, *,
                 percent=False, damping=0.0, friction=0.0,
                 friction_velocity=DEFAULT_FRICTION_VELOCITY) -> FenderModel:
    """Build and check a :class:`FenderModel` (normals are normalised).

    ``curves``: n :class:`~.tables.Curve` of the deflection in m, or in % of
    ``uncompressed_length`` where ``percent`` is true. Scalars or (n,) for ``percent``,
    ``damping`` [N s/m], ``friction`` [-], ``friction_velocity`` [m/s]. ValueError on an
    inconsistent input (names the fender).
    """
    names = tuple(names)
    n = len(names)
    curves = list(curves)
    per = lambda v, dtype=float: np.broadcast_to(np.asarray(v, dtype=dtype), (n,)).copy()  # noqa: E731
    body_a = np.asarray(body_a, dtype=np.int64).reshape(n)
    body_b = np.asarray(body_b, dtype=np.int64).reshape(n)
    local_a = np.asarray(local_a, dtype=float).reshape(n, 3)
    local_b = np.asarray(local_b, dtype=float).reshape(n, 3)
    normal = np.asarray(normal_b, dtype=float).reshape(n, 3)
    length = per(uncompressed_length)
    percent = per(percent, bool)
    damping, friction, v_eps = per(damping), per(friction), per(friction_velocity)
    if len(curves) != n:
        raise ValueError(f"fenders: {n} fenders but {len(curves)} curves")
    norm = np.linalg.norm(normal, axis=1)
    for i, name in enumerate(names):
        if body_a[i] < 0:
            raise ValueError(f"fender {name!r}: the contact point must be on a moving body")
        if body_a[i] == body_b[i]:
            raise ValueError(f"fender {name!r}: the contact point and the fender plane are on the same body")
        if not (norm[i] > 0 and np.isfinite(norm[i])):
            raise ValueError(f"fender {name!r}: the normal must be a non-zero vector (got {normal[i].tolist()})")
        checks = ((length[i] > 0, "the uncompressed length must be > 0", length[i]),
                  (damping[i] >= 0, "the damping must be >= 0", damping[i]),
                  (friction[i] >= 0, "the friction coefficient must be >= 0", friction[i]),
                  (v_eps[i] > 0, "the friction velocity must be > 0", v_eps[i]))
        for ok, message, value in checks:
            if not (ok and np.isfinite(value)):
                raise ValueError(f"fender {name!r}: {message} (got {value})")
    return FenderModel(names=names, body_a=body_a, local_a=local_a, body_b=body_b, local_b=local_b,
                       normal_b=normal / norm[:, None], uncompressed_length=length,
                       argument_scale=np.where(percent, 100.0 / length, 1.0), curves=pack_curves(curves),
                       damping=damping, friction=friction, friction_velocity=v_eps)


def _planes(model: FenderModel, kinematics: Kinematics):
    """Contact points x_a, plane points x_b and global normals, each (n, 3)."""
    xa = kinematics.points(model.body_a, model.local_a)
    xb = model.local_b.copy()
    normal = model.normal_b.copy()
    moving = model.body_b >= 0
    if moving.any():
        b = model.body_b[moving]
        xb[moving] = kinematics.points(b, model.local_b[moving])
        normal[moving] = np.einsum("nij,nj->ni", kinematics.rotation[b], model.normal_b[moving])
    return xa, xb, normal


def fender_state(model: FenderModel, kinematics: Kinematics):
    """Force on side a [N] (n, 3) acting at x_a, normal force [N] (n,), deflection [m] (n,),
    gap [m] (n,), and the contact points x_a (n, 3)."""
    xa, xb, normal = _planes(model, kinematics)
    gap = np.einsum("ni,ni->n", xa - xb, normal)
    deflection = np.maximum(model.uncompressed_length - gap, 0.0)
    va = kinematics.point_velocities(model.body_a, xa - kinematics.position[model.body_a])
    vb = np.zeros_like(va)
    moving = model.body_b >= 0
    if moving.any():
        b = model.body_b[moving]
        vb[moving] = kinematics.point_velocities(b, xa[moving] - kinematics.position[b])
    vr = va - vb
    vn = np.einsum("ni,ni->n", vr, normal)
    vt = vr - vn[:, None] * normal
    normal_force = np.zeros(model.count)
    for i in range(model.count):
        if deflection[i] > 0:
            value = curve_value(model.curves.curve(i), model.argument_scale[i] * deflection[i])[0]
            normal_force[i] = max(float(value) - model.damping[i] * vn[i], 0.0)
    speed = np.sqrt(np.einsum("ni,ni->n", vt, vt) + model.friction_velocity ** 2)
    tangential = -(model.friction * normal_force / speed)[:, None] * vt
    force = normal_force[:, None] * normal + tangential
    return force, normal_force, deflection, gap, xa


def fender_forces(model: FenderModel, kinematics: Kinematics) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(B, 6) generalised force [N, N m] of all fenders on the moving bodies, normal forces [N]
    (n,) and deflections [m] (n,)."""
    n_bodies = kinematics.position.shape[0]
    out = np.zeros((n_bodies, 6))
    if model.count == 0:
        return out, np.zeros(0), np.zeros(0)
    force, normal_force, deflection, _, xa = fender_state(model, kinematics)
    for body, f in ((model.body_a, force), (model.body_b, -force)):
        moving = body >= 0
        if not moving.any():
            continue
        b = body[moving]
        arm = xa[moving] - kinematics.position[b]
        np.add.at(out, (b, slice(0, 3)), f[moving])
        np.add.at(out, (b, slice(3, 6)), np.cross(arm, f[moving]))
    return out, normal_force, deflection


def fender_events(model: FenderModel, kinematics: Kinematics) -> np.ndarray:
    """(n,) contact event functions ``gap - L0`` [m]: > 0 separated, < 0 in contact."""
    xa, xb, normal = _planes(model, kinematics)
    return np.einsum("ni,ni->n", xa - xb, normal) - model.uncompressed_length


# ---------------------------------------------------------------------------------------------
# Compiled kernels
# ---------------------------------------------------------------------------------------------

FenderArrays = namedtuple("FenderArrays", ["body_a", "local_a", "body_b", "local_b", "normal_b",
                                           "uncompressed_length", "argument_scale", "curves", "damping", "friction",
                                           "friction_velocity"])
"""The fenders in the compiled model (:func:`pack`): the arrays of :class:`FenderModel`
(``body_a``, ``body_b`` (n,) int, ``local_a``, ``local_b``, ``normal_b`` (n, 3), ``uncompressed_length``
(n,) [m], ``argument_scale`` (n,), ``damping`` (n,) [N s/m], ``friction`` (n,),
``friction_velocity`` (n,) [m/s]) and the reaction curves as a :data:`~.tables.CurveRecord`."""

FenderState = namedtuple("FenderState", ["normal_force", "deflection", "scratch"])
"""The fenders' run state (:func:`new_state`): ``normal_force`` (n,) [N] and ``deflection``
(n,) [m] of the last evaluation, ``scratch`` (5, 3) work array (nothing is allocated)."""


def pack(model: FenderModel) -> FenderArrays:
    """The :data:`FenderArrays` of ``model``."""
    f8 = lambda a: np.ascontiguousarray(a, dtype=np.float64)  # noqa: E731
    i8 = lambda a: np.ascontiguousarray(a, dtype=np.int64)  # noqa: E731
    return FenderArrays(body_a=i8(model.body_a), local_a=f8(np.reshape(model.local_a, (-1, 3))),
                        body_b=i8(model.body_b), local_b=f8(np.reshape(model.local_b, (-1, 3))),
                        normal_b=f8(np.reshape(model.normal_b, (-1, 3))),
                        uncompressed_length=f8(model.uncompressed_length), argument_scale=f8(model.argument_scale),
                        curves=curve_record(model.curves), damping=f8(model.damping), friction=f8(model.friction),
                        friction_velocity=f8(model.friction_velocity))


def new_state(model: FenderModel) -> FenderState:
    """A fresh :data:`FenderState`."""
    return FenderState(normal_force=np.zeros(model.count), deflection=np.zeros(model.count),
                       scratch=np.zeros((5, 3)))


@njit(cache=True)
def _gap(s, fenders, position, rotation, xa, xb, normal):
    """Gap [m] of fender ``s``; fills x_a, x_b and the global normal."""
    normal_b = fenders.normal_b
    place_point(fenders.body_a[s], fenders.local_a[s], position, rotation, xa)
    place_point(fenders.body_b[s], fenders.local_b[s], position, rotation, xb)
    b = fenders.body_b[s]
    if b >= 0:
        for i in range(3):
            normal[i] = rotation[b, i, 0] * normal_b[s, 0] + rotation[b, i, 1] * normal_b[s, 1] + \
                rotation[b, i, 2] * normal_b[s, 2]
    else:
        for i in range(3):
            normal[i] = normal_b[s, i]
    return (xa[0] - xb[0]) * normal[0] + (xa[1] - xb[1]) * normal[1] + (xa[2] - xb[2]) * normal[2]


@njit(cache=True)
def accumulate_fenders(fenders, state, t, position, rotation, velocity, out):
    """Compiled :func:`fender_forces` (the force kinds' signature, ``dynamics.registry``): adds to
    ``out`` (B, 6), writes ``state.normal_force`` (n,) [N] and ``state.deflection`` (n,) [m];
    position (B, 3) [m], rotation (B, 3, 3), velocity (B, 6); t not used."""
    body_a, body_b, uncompressed_length, argument_scale = fenders.body_a, fenders.body_b, \
        fenders.uncompressed_length, fenders.argument_scale
    curves, damping, friction, friction_velocity = fenders.curves, fenders.damping, fenders.friction, \
        fenders.friction_velocity
    normal_force, deflection, scratch = state.normal_force, state.deflection, state.scratch
    xa, xb, normal, va, vb = scratch[0], scratch[1], scratch[2], scratch[3], scratch[4]
    for s in range(uncompressed_length.shape[0]):
        gap = _gap(s, fenders, position, rotation, xa, xb, normal)
        d = uncompressed_length[s] - gap
        if d <= 0.0:
            normal_force[s] = 0.0
            deflection[s] = 0.0
            continue
        deflection[s] = d
        material_velocity(body_a[s], xa, position, velocity, va)
        material_velocity(body_b[s], xa, position, velocity, vb)
        r0, r1, r2 = va[0] - vb[0], va[1] - vb[1], va[2] - vb[2]
        vn = r0 * normal[0] + r1 * normal[1] + r2 * normal[2]
        value, _ = evaluate_record(s, curves, argument_scale[s] * d)
        fn = value - damping[s] * vn
        if fn < 0.0:
            fn = 0.0
        normal_force[s] = fn
        if fn == 0.0:
            continue
        t0, t1, t2 = r0 - vn * normal[0], r1 - vn * normal[1], r2 - vn * normal[2]
        ratio = friction[s] * fn / np.sqrt(t0 * t0 + t1 * t1 + t2 * t2 + friction_velocity[s] ** 2)
        f0 = fn * normal[0] - ratio * t0
        f1 = fn * normal[1] - ratio * t1
        f2 = fn * normal[2] - ratio * t2
        add_point_force(body_a[s], xa, f0, f1, f2, position, out)
        add_point_force(body_b[s], xa, -f0, -f1, -f2, position, out)


@njit(cache=True)
def fender_event_values(fenders, position, rotation, events):
    """Compiled :func:`fender_events` into ``events`` (n,)."""
    xa = np.zeros(3)
    xb = np.zeros(3)
    normal = np.zeros(3)
    uncompressed_length = fenders.uncompressed_length
    for s in range(uncompressed_length.shape[0]):
        events[s] = _gap(s, fenders, position, rotation, xa, xb, normal) - uncompressed_length[s]
