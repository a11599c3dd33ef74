"""MoorDyn's C API called from compiled code: the compiled engine's MoorDyn coupling.

The coupling is the reference engine's (:mod:`flotilla.lines.moordyn_coupling`, whose module
docstring gives the scheme and MoorDyn's conventions), done inside the compiled stepping loop
(``dynamics.stepping.advance``) without a Python call per step:

- zero-order hold: the registered force kind ``moordyn`` (``dynamics.registry``) adds
  ``state.force`` (B, 6) [N, N m] (about the CoGs, global axes) to the connections at every
  stage of a step (:func:`accumulate_moordyn`);
- after each accepted step (after the step's end is normalised, projected, checked and cut at
  an event, before its outputs are interpolated, as ``EquationsOfMotion.accept_step`` in the
  reference integrator's ``on_step``) :func:`couple_step` advances MoorDyn from its time to the
  step's end with the coupled bodies moving along the straight line from their previous MoorDyn
  positions (reference point, MoorDyn's Euler angles ``Rx(a) Ry(b) Rz(c)`` unwrapped to the
  previous ones) to the new ones: ``MoorDyn_Step(x_previous, (x_new - x_previous) / dt, ...)``;
  the loads it returns at the step's end are moved to the CoGs with the lever arms of MoorDyn's
  orientation and become the held force of the next step;
- at each output :func:`line_tensions` reads each line's fairlead tension
  (``MoorDyn_GetLineFairTen``) and the magnitude of its first segment's tension
  (``MoorDyn_GetLineNodeTen``, node 0): MoorDyn's state at its latest coupling time.

MoorDyn itself is created, initialised and settled in Python by
:class:`~flotilla.lines.moordyn_coupling.MoorDynSystem` (its error handling and log capture are
shared by both engines); :func:`attach` hands its instance to the compiled run state and
:func:`detach` hands the state back.

Numba's cache: the compiled code holds no address. The C functions are called through
pointers read at run time from ``state.handles`` (int64: the MoorDyn instance and the
addresses of ``MoorDyn_Step``, ``MoorDyn_GetLineFairTen`` and ``MoorDyn_GetLineNodeTen``,
resolved in this process by :func:`native_functions`) and ``state.lines`` (the line
instances); :func:`_call_step` and its siblings are numba intrinsics that turn an integer into a
function pointer (``inttoptr``) and call it. A model without MoorDyn carries a zero instance
and empty arrays of the same types (one compiled signature for every case), and never calls.
Nothing here allocates: the right-hand side runs without numba's reference counting.
"""

from __future__ import annotations

import ctypes
import functools
from collections import namedtuple

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core.extending import intrinsic

from ..conventions import quaternion_matrix

SYSTEM, STEP, FAIRLEAD_TENSION, NODE_TENSION = range(4)
"""Entries of ``MoorDynState.handles``: the MoorDyn instance, then the C functions' addresses."""

NONE, STEP_FAILED, LOADS_NOT_FINITE, TENSION_FAILED = range(4)
"""``MoorDynState.error[0]``: what failed (``error[1]`` the C function's return code)."""

MoorDynArrays = namedtuple("MoorDynArrays", ["body", "offset"])
"""The MoorDyn coupling in the compiled model, one row per MoorDyn coupled body (empty without
MoorDyn): ``body`` (n,) int the Flotilla body it follows, ``offset`` (n, 3) [m] its reference
point in body axes relative to the CoG (zeros: Flotilla's bodies are coupled at the CoG)."""

MoorDynState = namedtuple("MoorDynState", ["handles", "lines", "clock", "x", "x_new", "rate", "loads", "force",
                                           "call", "tension", "rotation", "error"])
"""The MoorDyn coupling in the run state: ``handles`` (4,) int64 (:data:`SYSTEM`, ...; zeros
without MoorDyn), ``lines`` (L,) int64 the line instances in MoorDyn's order, ``clock`` (3,)
[s] = [MoorDyn's start time, its current time, the end of the interval that failed],
``x`` (n, 6) MoorDyn's positions of the coupled bodies at its current time (reference point
[m], MoorDyn's angles [rad]), ``x_new``, ``rate`` (n, 6) work arrays, ``loads`` (6n,) [N, N m]
MoorDyn's loads about the reference points, ``force`` (B, 6) [N, N m] the held force about the
CoGs, ``call`` (2,) [s] MoorDyn's time and time step of a call, ``tension`` (4,) [N] work
array of the tension getters (a fairlead tension, a segment's tension vector), ``rotation``
(3, 3) work array, ``error`` (2,) int64 [what failed (:data:`NONE`, ...), the return code]."""


def pack(coupling) -> MoorDynArrays:
    """The :data:`MoorDynArrays` of a model's ``moordyn`` (a ``model.MoorDynCoupling`` or None)."""
    n = 0 if coupling is None else len(coupling.body_indices)
    body = np.zeros(0, dtype=np.int64) if coupling is None else np.asarray(coupling.body_indices, dtype=np.int64)
    return MoorDynArrays(body=np.ascontiguousarray(body), offset=np.zeros((n, 3)))


def new_state(coupling, n_bodies: int) -> MoorDynState:
    """A fresh :data:`MoorDynState` (not attached: zero handles) for ``n_bodies`` Flotilla
    bodies and a model's ``moordyn`` (None: empty arrays)."""
    from .moordyn_coupling import line_count
    n = 0 if coupling is None else len(coupling.body_indices)
    lines = 0 if coupling is None else line_count(coupling)
    return MoorDynState(handles=np.zeros(4, dtype=np.int64), lines=np.zeros(lines, dtype=np.int64),
                        clock=np.zeros(3), x=np.zeros((n, 6)), x_new=np.zeros((n, 6)), rate=np.zeros((n, 6)),
                        loads=np.zeros(6 * n), force=np.zeros((n_bodies, 6)), call=np.zeros(2), tension=np.zeros(4),
                        rotation=np.zeros((3, 3)), error=np.zeros(2, dtype=np.int64))


def held_force(n_bodies: int, run) -> np.ndarray:
    """The reference engine's held MoorDyn force (B, 6) [N, N m]: that of ``run.mooring`` (the
    ``EquationsOfMotion``'s :class:`~flotilla.lines.moordyn_coupling.MoorDynSystem`), zeros
    without one."""
    mooring = getattr(run, "mooring", None)
    return np.zeros((n_bodies, 6)) if mooring is None else mooring.force


@functools.lru_cache(maxsize=1)
def native_functions() -> tuple[int, int, int]:
    """Addresses in this process of ``MoorDyn_Step``, ``MoorDyn_GetLineFairTen`` and
    ``MoorDyn_GetLineNodeTen``: the library the ``moordyn`` wrapper's extension (``cmoordyn``)
    is linked with (looked up through that extension, so both engines call the same code)."""
    import cmoordyn
    library = ctypes.CDLL(cmoordyn.__file__)
    return tuple(ctypes.cast(getattr(library, name), ctypes.c_void_p).value
                 for name in ("MoorDyn_Step", "MoorDyn_GetLineFairTen", "MoorDyn_GetLineNodeTen"))


def attach(state: MoorDynState, system) -> None:
    """Hand the initialised :class:`~flotilla.lines.moordyn_coupling.MoorDynSystem` ``system``
    to the compiled run state: its instance and lines, MoorDyn's clock, positions and held force."""
    if len(state.lines) != system.n_lines or state.x.shape[0] != system.n_coupled_bodies:
        from ..errors import MoorDynError
        raise MoorDynError(f"{system.path}: MoorDyn reads {system.n_lines} lines and {system.n_coupled_bodies} "
                           f"coupled bodies, the model expected {len(state.lines)} and {state.x.shape[0]}")
    state.lines[:] = system.line_pointers()
    state.clock[:] = (system.start_time, system.time, np.nan)
    state.x[:] = system.positions
    state.force[:] = system.force
    state.error[:] = NONE
    state.handles[:] = (system.pointer, *native_functions())


def detach(state: MoorDynState, system) -> None:
    """Give MoorDyn's clock, positions and held force back to ``system`` (it is again the only
    owner of its instance); the state's handles become zero."""
    if state.handles[SYSTEM] == 0:
        return
    state.handles[:] = 0
    system.resume(float(state.clock[1]), state.x, state.force)


def line_names(coupling, state: MoorDynState) -> tuple[str, ...]:
    """The names of MoorDyn's lines in the results: the case's, or ``moordyn_line1``, ...
    (``EquationsOfMotion.line_names``); none without MoorDyn."""
    if coupling is None:
        return ()
    return tuple(coupling.line_names or (f"moordyn_line{k + 1}" for k in range(len(state.lines))))


def raise_failure(state: MoorDynState, system) -> None:
    """Raise the :class:`~flotilla.errors.MoorDynError` the reference engine raises for the
    failure recorded in ``state.error`` (:meth:`MoorDynSystem.failed_natively`)."""
    what, code = int(state.error[0]), int(state.error[1])
    system.failed_natively({STEP_FAILED: "step", LOADS_NOT_FINITE: "loads", TENSION_FAILED: "tension"}[what],
                           float(state.clock[1]), float(state.clock[2]), code)


# ---------------------------------------------------------------------------------------------
# Calls through a function address (numba intrinsics).
# ---------------------------------------------------------------------------------------------

_POINTER = ir.IntType(8).as_pointer()
_INT = ir.IntType(32)


def _data(context, builder, array_type, value):
    """An array's data pointer as ``i8*``."""
    return builder.bitcast(context.make_array(array_type)(context, builder, value).data, _POINTER)


@intrinsic
def _call_step(typingctx, function, system, x, xd, f, t, dt):
    """``int MoorDyn_Step(MoorDyn system, const double* x, const double* xd, double* f,
    double* t, double* dt)`` at address ``function`` (int64), ``system`` (int64) the instance,
    the others float64 arrays."""
    def codegen(context, builder, signature, args):
        callee = builder.inttoptr(args[0], ir.FunctionType(_INT, [_POINTER] * 6).as_pointer())
        pointers = [builder.inttoptr(args[1], _POINTER)]
        pointers += [_data(context, builder, signature.args[k], args[k]) for k in range(2, 7)]
        return builder.call(callee, pointers)
    return types.int32(function, system, x, xd, f, t, dt), codegen


@intrinsic
def _call_line_value(typingctx, function, line, out):
    """``int MoorDyn_GetLineFairTen(MoorDynLine line, double* t)`` at address ``function``."""
    def codegen(context, builder, signature, args):
        callee = builder.inttoptr(args[0], ir.FunctionType(_INT, [_POINTER, _POINTER]).as_pointer())
        return builder.call(callee, [builder.inttoptr(args[1], _POINTER),
                                     _data(context, builder, signature.args[2], args[2])])
    return types.int32(function, line, out), codegen


@intrinsic
def _call_line_node(typingctx, function, line, node, out):
    """``int MoorDyn_GetLineNodeTen(MoorDynLine line, unsigned int node, double t[3])`` at
    address ``function``; ``node`` an integer."""
    def codegen(context, builder, signature, args):
        callee = builder.inttoptr(args[0], ir.FunctionType(_INT, [_POINTER, _INT, _POINTER]).as_pointer())
        index = builder.trunc(args[2], _INT) if args[2].type.width > 32 else args[2]
        return builder.call(callee, [builder.inttoptr(args[1], _POINTER), index,
                                     _data(context, builder, signature.args[3], args[3])])
    return types.int32(function, line, node, out), codegen


# ---------------------------------------------------------------------------------------------
# The compiled coupling.
# ---------------------------------------------------------------------------------------------

@njit(cache=True)
def accumulate_moordyn(arrays, state, t, position, rotation, velocity, out):
    """The held MoorDyn force ``state.force`` (B, 6) [N, N m] added to ``out`` (B, 6) (the force
    kinds' signature, ``dynamics.registry``; the kinematics are not used: zero-order hold)."""
    force = state.force
    for b in range(force.shape[0]):
        for i in range(6):
            out[b, i] += force[b, i]


@njit(cache=True)
def _unwrapped(angle, previous):
    """``angle`` [rad] shifted by a multiple of 2 pi to the value nearest ``previous``
    (``moordyn_coupling.moordyn_angles``)."""
    return previous + (angle - previous + np.pi) % (2.0 * np.pi) - np.pi


@njit(cache=True)
def _moordyn_position(position, rotation, offset, previous, out):
    """MoorDyn's position ``out`` (6,) of a coupled body: its reference point (CoG ``position``
    (3,) [m] plus ``rotation @ offset``) and MoorDyn's angles of ``rotation`` (3, 3), a and c
    unwrapped to ``previous`` (6,) (``MoorDynSystem._positions``, ``moordyn_angles``)."""
    for i in range(3):
        out[i] = position[i] + (rotation[i, 0] * offset[0] + rotation[i, 1] * offset[1]
                                + rotation[i, 2] * offset[2])
    b = np.arcsin(min(max(rotation[0, 2], -1.0), 1.0))
    a = np.arctan2(-rotation[1, 2], rotation[2, 2])
    c = np.arctan2(-rotation[0, 1], rotation[0, 0])
    if abs(rotation[0, 2]) > 1.0 - 1e-12:     # gimbal lock
        a = 0.0
        c = np.arctan2(rotation[1, 0], rotation[1, 1])
    out[3] = _unwrapped(a, previous[3])
    out[4] = b
    out[5] = _unwrapped(c, previous[5])


@njit(cache=True)
def _moordyn_rotation(angles, out):
    """``Rx(a) Ry(b) Rz(c)`` of MoorDyn's angles (3,) into out (3, 3) (``moordyn_rotation_matrix``)."""
    a, b, c = angles[0], angles[1], angles[2]
    ca, sa, cb, sb, cc, sc = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(c), np.sin(c)
    out[0, 0] = cb * cc
    out[0, 1] = -cb * sc
    out[0, 2] = sb
    out[1, 0] = ca * sc + sa * sb * cc
    out[1, 1] = ca * cc - sa * sb * sc
    out[1, 2] = -sa * cb
    out[2, 0] = sa * sc - ca * sb * cc
    out[2, 1] = sa * cc + ca * sb * sc
    out[2, 2] = ca * cb


@njit(cache=True)
def couple_step(arrays, state, t_new, y, b_count):
    """Advance MoorDyn to ``t_new`` [s] with the coupled bodies moving from their previous
    positions to those of the state ``y`` (positions, unit quaternions, ... of ``b_count``
    bodies), and set the held force to MoorDyn's loads at ``t_new``
    (``MoorDynSystem.step``); nothing if MoorDyn is not attached or ``t_new`` is its time
    (within 1e-12 relative). Returns 0, or 1 on failure with ``state.error`` set and
    ``state.clock[2] = t_new`` (MoorDyn's clock is left at the interval's start)."""
    handles, lines, clock, x, x_new, rate = state.handles, state.lines, state.clock, state.x, state.x_new, state.rate
    loads, force, call, rotation, error = state.loads, state.force, state.call, state.rotation, state.error
    body, offset = arrays.body, arrays.offset
    if handles[SYSTEM] == 0:
        return 0
    dt = t_new - clock[1]
    if abs(dt) <= 1e-12 * max(1.0, abs(t_new)):
        return 0
    n = x.shape[0]
    for j in range(n):
        k = body[j]
        quaternion_matrix(y[3 * b_count + 4 * k:3 * b_count + 4 * k + 4], rotation)
        _moordyn_position(y[3 * k:3 * k + 3], rotation, offset[j], x[j], x_new[j])
        for i in range(6):
            rate[j, i] = (x_new[j, i] - x[j, i]) / dt
    call[0] = clock[1] - clock[0]
    call[1] = dt
    code = _call_step(handles[STEP], handles[SYSTEM], x, rate, loads, call[0:1], call[1:2])
    clock[2] = t_new
    if code != 0:
        error[0] = STEP_FAILED
        error[1] = code
        return 1
    clock[1] = t_new
    for j in range(n):
        for i in range(6):
            x[j, i] = x_new[j, i]
    for i in range(6 * n):
        if not np.isfinite(loads[i]):
            error[0] = LOADS_NOT_FINITE
            error[1] = 0
            return 1
    force[:, :] = 0.0
    for j in range(n):
        k = body[j]
        _moordyn_rotation(x[j, 3:6], rotation)
        arm0 = rotation[0, 0] * offset[j, 0] + rotation[0, 1] * offset[j, 1] + rotation[0, 2] * offset[j, 2]
        arm1 = rotation[1, 0] * offset[j, 0] + rotation[1, 1] * offset[j, 1] + rotation[1, 2] * offset[j, 2]
        arm2 = rotation[2, 0] * offset[j, 0] + rotation[2, 1] * offset[j, 1] + rotation[2, 2] * offset[j, 2]
        fx, fy, fz = loads[6 * j], loads[6 * j + 1], loads[6 * j + 2]
        force[k, 0] += fx
        force[k, 1] += fy
        force[k, 2] += fz
        force[k, 3] += loads[6 * j + 3] + (arm1 * fz - arm2 * fy)
        force[k, 4] += loads[6 * j + 4] + (arm2 * fx - arm0 * fz)
        force[k, 5] += loads[6 * j + 5] + (arm0 * fy - arm1 * fx)
    return 0


@njit(cache=True)
def line_tensions(state, out):
    """MoorDyn's fairlead and anchor tensions [N] of each line into out (L, 2) (its state at its
    latest coupling time; ``MoorDynSystem.fairlead_tensions``, ``anchor_tensions``). Returns 0,
    or 1 with ``state.error`` set if a getter fails; nothing without MoorDyn."""
    handles, lines, tension, error = state.handles, state.lines, state.tension, state.error
    if handles[SYSTEM] == 0:
        return 0
    for k in range(lines.shape[0]):
        code = _call_line_value(handles[FAIRLEAD_TENSION], lines[k], tension[0:1])
        if code == 0:
            code = _call_line_node(handles[NODE_TENSION], lines[k], np.int64(0), tension[1:4])
        if code != 0:
            error[0] = TENSION_FAILED
            error[1] = code
            return 1
        out[k, 0] = tension[0]
        out[k, 1] = np.sqrt(tension[1] ** 2 + tension[2] ** 2 + tension[3] ** 2)
    return 0
