"""Hawsers and fenders in the equations of motion, and their events.

Both engines add the forces of :mod:`flotilla.forces.hawsers` and :mod:`flotilla.forces.fenders`
to the ``connections`` source. Their events are the sign changes of continuous functions of the
state, in one vector of ``m = n_fenders + 2 n_hawsers`` entries (:func:`event_values`):

==============================  ============================  ======================  ====================
entries                         function                      crossing down (+ to -)  crossing up (- to +)
==============================  ============================  ======================  ====================
0 .. n_f - 1 (fender i)         gap - height [m]              ``contact``             ``separation``
n_f .. n_f + n_h - 1 (line j)   elongation [m]                ``slack``               ``taut``
n_f + n_h .. m - 1 (line j)     tension - breaking load [N]   -                       ``break``
==============================  ============================  ======================  ====================

The *side* of each entry (value > 0) is part of the run's state with the lines' ``broken``
flags; an entry is watched while it is *active*: the line is not broken, and for the break
entry it has a breaking load. The integrators locate a change of side within an accepted step
on the step's continuous extension and cut the step there (``integrate.events``,
``dynamics.event_location``); :meth:`ContactEvents.fire` (compiled: ``fire_events``) then
records the event, flips the side and, for a break, sets ``broken``. The recorded value is the
rate of the event function [m/s] (negative: approaching or slackening) for contact,
separation, taut and slack, and the tension [N] for a break.

The compiled engine keeps this state in :data:`ContactArrays` (``ModelArrays.contacts``): the
model's arrays and, created fresh for each run by :func:`contact_arrays`, the mutable
``broken``, ``sides``, ``pending``, ``rates`` and the event log (time, kind, object, value).
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

from ..forces import fenders as _fenders
from ..forces import hawsers as _hawsers
from ..forces.fenders import accumulate_fenders, fender_event_values, fender_events, fender_forces
from ..forces.hawsers import accumulate_hawsers, hawser_event_values, hawser_events, hawser_force

EVENT_KINDS: tuple[str, ...] = ("contact", "separation", "taut", "slack", "break")
CONTACT, SEPARATION, TAUT, SLACK, BREAK = range(5)

EVENT_CAPACITY = 100_000
"""Events the compiled engine records at most (more are counted, not kept)."""

_HAWSER = ("h_body_a", "h_local_a", "h_body_b", "h_local_b", "h_length", "h_scale", "h_kind", "h_x", "h_y",
           "h_offset", "h_coefficients", "h_coefficient_offset", "h_damping")
_FENDER = ("f_body_a", "f_local_a", "f_body_b", "f_local_b", "f_normal", "f_length", "f_scale", "f_kind", "f_x",
           "f_y", "f_offset", "f_coefficients", "f_coefficient_offset", "f_damping", "f_friction",
           "f_friction_velocity")
ContactArrays = namedtuple("ContactArrays", _HAWSER + ("h_breaking_load",) + _FENDER + (
    "broken", "sides", "pending", "rates", "log", "count", "h_tensions", "f_forces", "f_deflections", "scratch"))
"""Hawser (``h_*``, :func:`~flotilla.forces.hawsers.kernel_arguments` order) and fender (``f_*``)
arrays, then the run's state: ``broken`` (n_h,) bool, ``sides`` (m,) bool, ``pending`` (m,)
bool (events located at the end of the current step), ``rates`` (m,) their recorded values,
``log`` (EVENT_CAPACITY, 4) rows (time [s], kind, object index, value), ``count`` (2,) int64
[events recorded, events dropped]; ``h_tensions`` (n_h,), ``f_forces``, ``f_deflections``
(n_f,) and ``scratch`` (5, 3) work arrays of :func:`accumulate_contacts` (which allocates nothing: the right-hand side is
compiled without reference counting, ``dynamics.compiled``)."""


def contact_arrays(model) -> ContactArrays:
    """The :data:`ContactArrays` of a model, with a fresh run state: nothing broken, the sides
    of the model's initial state (:func:`start_events` sets those of the run's actual start)."""
    f8 = lambda a: np.ascontiguousarray(a, dtype=np.float64)  # noqa: E731
    i8 = lambda a: np.ascontiguousarray(a, dtype=np.int64)  # noqa: E731
    cast = lambda a: i8(a) if np.asarray(a).dtype.kind in "iu" else f8(a)  # noqa: E731
    hawsers, fenders = model.hawsers, model.fenders
    values = dict(zip(_HAWSER, map(cast, _hawsers.kernel_arguments(hawsers))))
    values.update(zip(_FENDER, map(cast, _fenders.kernel_arguments(fenders))))
    m = fenders.count + 2 * hawsers.count
    from ..kinematics import StateLayout
    layout = StateLayout(model.n_bodies, model.radiation.n_states)
    contacts = ContactArrays(**values, h_breaking_load=f8(hawsers.breaking_load), broken=hawsers.no_breaks(),
                             sides=np.zeros(m, dtype=np.bool_), pending=np.zeros(m, dtype=np.bool_),
                             rates=np.zeros(m), log=np.zeros((EVENT_CAPACITY if m else 1, 4)),
                             count=np.zeros(2, dtype=np.int64), h_tensions=np.zeros(hawsers.count),
                             f_forces=np.zeros(fenders.count), f_deflections=np.zeros(fenders.count),
                             scratch=np.zeros((5, 3)))
    start_events(contacts, model, layout.kinematics(
        layout.pack(model.initial_position, model.initial_quaternion, model.initial_velocity)))
    return contacts


def start_events(contacts: ContactArrays, model, kinematics) -> None:
    """Set the sides of the compiled run state to those of the start state ``kinematics``."""
    contacts.sides[:] = event_values(model, kinematics, contacts.broken) > 0


# -- numpy reference ------------------------------------------------------------------------------
def contact_force(model, kinematics, broken: np.ndarray) -> np.ndarray:
    """(B, 6) [N, N m] force of the hawsers and fenders on the bodies."""
    return hawser_force(model.hawsers, kinematics, broken) + fender_forces(model.fenders, kinematics)[0]


def event_values(model, kinematics, broken: np.ndarray) -> np.ndarray:
    """(m,) event functions (module docstring)."""
    hawser = hawser_events(model.hawsers, kinematics, broken)
    return np.concatenate([fender_events(model.fenders, kinematics), hawser[:, 0], hawser[:, 1]])


def event_active(model, broken: np.ndarray) -> np.ndarray:
    """(m,) bool: the entries that are watched."""
    alive = ~broken
    return np.concatenate([np.ones(model.fenders.count, dtype=bool), alive, alive & (model.hawsers.breaking_load > 0)])


def event_kind(n_fenders: int, n_hawsers: int, index: int, side: bool) -> tuple[int, int]:
    """(kind, object index) of a change of entry ``index`` from ``side``."""
    if index < n_fenders:
        return (CONTACT if side else SEPARATION), index
    if index < n_fenders + n_hawsers:
        return (SLACK if side else TAUT), index - n_fenders
    return BREAK, index - n_fenders - n_hawsers


event_kind_kernel = njit(cache=True)(event_kind)


class ContactEvents:
    """Events of the reference engine for :func:`flotilla.integrate.integrate` (``events=``):
    owns ``broken`` (shared with the equations of motion), the sides and the log."""

    def __init__(self, model, layout, broken: np.ndarray, y0: np.ndarray):
        self.model, self.layout, self.broken = model, layout, broken
        self.sides = self.values(0.0, y0) > 0
        self.log: list[tuple[float, int, int, float]] = []

    def values(self, t: float, y: np.ndarray) -> np.ndarray:
        return event_values(self.model, self.layout.kinematics(y), self.broken)

    def crossings(self, g: np.ndarray) -> np.ndarray:
        """Indices of the active entries whose side differs from ``g``'s."""
        return np.flatnonzero(event_active(self.model, self.broken) & ((g > 0) != self.sides))

    def fire(self, t: float, y: np.ndarray, indices: np.ndarray, values: np.ndarray, rates: np.ndarray) -> bool:
        """Record and apply the events ``indices`` at (t, y) (``values``: the event functions
        there, ``rates``: their time derivatives); True when the right-hand side changed."""
        n_f, n_h = self.model.fenders.count, self.model.hawsers.count
        changed = False
        for i in indices:
            kind, obj = event_kind(n_f, n_h, int(i), bool(self.sides[i]))
            value = values[i] + self.model.hawsers.breaking_load[obj] if kind == BREAK else rates[i]
            self.log.append((float(t), kind, obj, float(value)))
            self.sides[i] = not self.sides[i]
            if kind == BREAK:
                self.broken[obj] = True
                changed = True
        return changed


def events_table(model, log) -> dict:
    """The results' events: arrays event_time [s], event_kind, event_object (names),
    event_value, from rows (time, kind, object, value)."""
    rows = np.asarray(log, dtype=float).reshape(-1, 4)
    names = {k: (model.fenders.names if k in (CONTACT, SEPARATION) else model.hawsers.names) for k in range(5)}
    kinds = rows[:, 1].astype(int)
    objects = rows[:, 2].astype(int)
    return dict(event_time=rows[:, 0], event_kind=np.array([EVENT_KINDS[k] for k in kinds], dtype=str),
                event_object=np.array([names[k][o] for k, o in zip(kinds, objects)], dtype=str),
                event_value=rows[:, 3])


def contact_outputs(model, layout, y_out: np.ndarray, times: np.ndarray, log) -> dict:
    """Hawser tensions (n_out, n_h) [N], fender normal forces and deflections (n_out, n_f) at the
    output states, a line counted broken from its break event on (the compiled kernels, one
    call for all outputs: the same for both engines)."""
    from ..conventions import quaternion_to_matrix
    rows = np.asarray(log, dtype=float).reshape(-1, 4)
    breaks = rows[rows[:, 1] == BREAK]
    n_out, b = len(times), model.n_bodies
    break_time = np.full(model.hawsers.count, np.inf)
    for t, _, line, _ in breaks:
        break_time[int(line)] = min(break_time[int(line)], t)
    c = contact_arrays(model)
    out = dict(hawser_tension=np.zeros((n_out, model.hawsers.count)),
               fender_force=np.zeros((n_out, model.fenders.count)),
               fender_deflection=np.zeros((n_out, model.fenders.count)))
    if model.hawsers.count + model.fenders.count:
        position = np.ascontiguousarray(y_out[:, layout.position].reshape(n_out, b, 3))
        rotation = np.ascontiguousarray(quaternion_to_matrix(y_out[:, layout.quaternion].reshape(n_out, b, 4)))
        velocity = np.ascontiguousarray(y_out[:, layout.velocity].reshape(n_out, b, 6))
        contact_output_kernel(c, np.asarray(times, dtype=float), break_time, position, rotation, velocity,
                              out["hawser_tension"], out["fender_force"], out["fender_deflection"])
    return out


# -- compiled ---------------------------------------------------------------------------------------
@njit(cache=True)
def accumulate_contacts(c, position, rotation, velocity, out):
    """Compiled :func:`contact_force`, added to ``out`` (B, 6)."""
    accumulate_hawsers(c.h_body_a, c.h_local_a, c.h_body_b, c.h_local_b, c.h_length, c.h_scale, c.h_kind, c.h_x,
                       c.h_y, c.h_offset, c.h_coefficients, c.h_coefficient_offset, c.h_damping, position,
                       rotation, velocity, c.broken, out, c.h_tensions, c.scratch)
    accumulate_fenders(c.f_body_a, c.f_local_a, c.f_body_b, c.f_local_b, c.f_normal, c.f_length, c.f_scale,
                       c.f_kind, c.f_x, c.f_y, c.f_offset, c.f_coefficients, c.f_coefficient_offset, c.f_damping,
                       c.f_friction, c.f_friction_velocity, position, rotation, velocity, out, c.f_forces,
                       c.f_deflections, c.scratch)


@njit(cache=True)
def contact_event_kernel(c, position, rotation, velocity, g):
    """Compiled :func:`event_values` into ``g`` (m,)."""
    n_f = c.f_length.shape[0]
    n_h = c.h_length.shape[0]
    fender_event_values(c.f_body_a, c.f_local_a, c.f_body_b, c.f_local_b, c.f_normal, c.f_length, position,
                        rotation, g[:n_f])
    lines = np.empty((n_h, 2))
    hawser_event_values(c.h_body_a, c.h_local_a, c.h_body_b, c.h_local_b, c.h_length, c.h_scale, c.h_kind, c.h_x,
                        c.h_y, c.h_offset, c.h_coefficients, c.h_coefficient_offset, c.h_damping,
                        c.h_breaking_load, position, rotation, velocity, c.broken, lines)
    for j in range(n_h):
        g[n_f + j] = lines[j, 0]
        g[n_f + n_h + j] = lines[j, 1]


@njit(cache=True)
def event_is_active(c, i):
    """Compiled :func:`event_active` of entry ``i``."""
    n_f = c.f_length.shape[0]
    n_h = c.h_length.shape[0]
    if i < n_f:
        return True
    j = (i - n_f) % n_h
    if c.broken[j]:
        return False
    return i < n_f + n_h or c.h_breaking_load[j] > 0.0


@njit(cache=True)
def contact_output_kernel(c, times, break_time, position, rotation, velocity, tension, force, deflection):
    """:func:`contact_outputs` over the outputs (position (n_out, B, 3), rotation (n_out, B, 3, 3),
    velocity (n_out, B, 6)); a line is broken from ``break_time`` [s] on."""
    out = np.zeros((position.shape[1], 6))
    for k in range(times.shape[0]):
        for j in range(c.broken.shape[0]):
            c.broken[j] = times[k] >= break_time[j]
        accumulate_hawsers(c.h_body_a, c.h_local_a, c.h_body_b, c.h_local_b, c.h_length, c.h_scale, c.h_kind,
                           c.h_x, c.h_y, c.h_offset, c.h_coefficients, c.h_coefficient_offset, c.h_damping,
                           position[k], rotation[k], velocity[k], c.broken, out, tension[k], c.scratch)
        accumulate_fenders(c.f_body_a, c.f_local_a, c.f_body_b, c.f_local_b, c.f_normal, c.f_length, c.f_scale,
                           c.f_kind, c.f_x, c.f_y, c.f_offset, c.f_coefficients, c.f_coefficient_offset,
                           c.f_damping, c.f_friction, c.f_friction_velocity, position[k], rotation[k], velocity[k],
                           out, force[k], deflection[k], c.scratch)
