"""Dynamic mooring lines through MoorDyn v2 (the ``moordyn`` Python wrapper of MoorDyn-C).

:class:`MoorDynSystem` owns one MoorDyn instance created from a MoorDyn v2 input file (the
user's own, or one written by :func:`~flotilla.lines.moordyn_input.write_moordyn_input`). Each
MoorDyn body of type ``Coupled`` (in file order) is driven by one Flotilla body; MoorDyn
integrates the line dynamics itself and returns the line loads on the coupled bodies.

Coupled-body kinematics convention of MoorDyn 2.7 (checked against the installed library by
``tests/lines/test_moordyn.py``; source: ``Misc.hpp`` ``Euler2Quat``/``XYZQuat::fromVec6`` and
``Body::setDependentStates``/``transformKinematics`` of FloatingArrayDesign/MoorDyn):

- a coupled body's 6 positions are ``[x, y, z, a, b, c]``: its reference point [m] in global
  axes and three Euler angles [rad] with rotation (body to global)
  ``R = Rx(a) @ Ry(b) @ Rz(c)`` (intrinsic x-y'-z''). This is *not* Flotilla's
  ``Rz(yaw) Ry(pitch) Rx(roll)``; the angles are recomputed from Flotilla's rotation matrix
  (:func:`moordyn_angles`), never copied from Flotilla's roll/pitch/yaw. No quaternion is
  exchanged.
- the 6 velocities are ``[u, v, w, p, q, r]``: the reference point's velocity and three
  rotation rates. MoorDyn uses them twice: within a coupling step it moves the body as
  ``x(t + tau) = x + xd tau`` (so the last three are the Euler-angle rates ``da/dt``), and it
  computes the velocity of body points as ``v + (p, q, r) x (R r_local)``, that is, as an
  angular velocity in global axes. The two readings agree when roll and pitch are small; this
  module passes Euler-angle rates, so that the fairlead *positions* are exact, and the
  velocity of the fairleads seen by MoorDyn (drag and internal damping of the end segments
  only) carries the difference ``(E(a) - I) da/dt`` (:func:`moordyn_angle_rate_matrix`).
- the returned loads are ``[Fx, Fy, Fz, Mx, My, Mz]``: force [N] and moment [N m] about the
  body's reference point, global axes. They are converted to moments about the CoG
  (``M_cog = M_ref + (R d) x F`` for a reference point at body-axes offset ``d`` from the CoG;
  ``d = 0`` for files written by Flotilla).
- ``moordyn.Step(x, xd, t, dt)`` takes the kinematics at the *start* of the interval and
  extrapolates them linearly over ``dt`` (``Body::initiateStep``/``updateFairlead``); it
  sub-steps with ``dtM`` (or the CFL limit) and returns the loads at ``t + dt``.

Coupling with Flotilla's (adaptive) Runge-Kutta integrator. MoorDyn is stateful: it cannot be
evaluated at the intermediate stages of a Runge-Kutta step, nor rewound after a rejected
step. The coupling is therefore explicit (loosely coupled, as in OpenFAST's glue code):

1. :meth:`MoorDynSystem.initialise` at ``t0`` computes MoorDyn's static initial condition
   with the bodies held at their initial positions and returns the loads at ``t0``;
2. the integrator uses :attr:`MoorDynSystem.force` (zero-order hold: constant at every stage)
   during a step ``[t_n, t_n+1]``;
3. after the step is *accepted*, :meth:`MoorDynSystem.step` ``(t_n+1, kinematics(t_n+1))``
   advances MoorDyn over the same interval: the coupled bodies move along the straight line
   (in position and in MoorDyn's Euler angles) from the previous kinematics to the new ones,
   so the fairlead path is continuous and ends exactly at the new position; the loads at
   ``t_n+1`` become the held force of the next step. Rejected steps never reach MoorDyn.

The compiled engine couples MoorDyn in the same way from its stepping loop, through MoorDyn's C
API (:mod:`flotilla.lines.moordyn_native`): this class starts MoorDyn (:func:`start_coupling`),
hands its instance over (:attr:`MoorDynSystem.pointer`, :meth:`MoorDynSystem.line_pointers`)
and takes its state back (:meth:`MoorDynSystem.resume`); a failure of a native call is worded
here (:meth:`MoorDynSystem.failed_natively`) as the same failure of this class's own.

Coupling error: the mooring force lags the motion by up to one step (half a step on average),
a first-order error O(dt) in the force whatever the order of the integrator. For a mooring
stiffness ``k`` acting on a mode of natural frequency ``omega`` the lag acts like a negative
damping of about ``k dt / 2``, i.e. a damping-ratio change of about ``-omega dt / 4``. Limit the
Flotilla step size to the coupling interval (``max_step = dt_c``) and choose
``dt_c << 4 zeta / omega`` for the stiffest mooring-dominated mode (``omega dt_c / 4`` well
below the mode's damping ratio; typically ``dt_c`` = 0.01-0.1 s for floating platforms, and
``dt_c`` <= T/100 for the shortest mooring-influenced period T). Halving ``dt_c`` halves the
coupling error. ``dtM`` (MoorDyn's own step, set in the input file) is independent of
``dt_c``; MoorDyn sub-steps each coupling interval.

Side effects of MoorDyn: it writes ``<stem>.out`` and ``<stem>_Body<k>.out`` next to the
input file (the folder must be writable), and prints to the process's stdout while reading the
file; that output is captured (``quiet=True``) and quoted in :class:`MoorDynError` messages.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import re
import shutil
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

from ..kinematics import Kinematics
from ..errors import MoorDynError, MoorDynInitialConditionWarning
from .moordyn_file import check_moordyn_input, line_count

__all__ = [
    "MoorDynError",
    "MoorDynSystem",
    "check_moordyn_input",
    "line_count",
    "moordyn_angle_rate_matrix",
    "moordyn_angles",
    "moordyn_rotation_matrix",
    "start_coupling",
]


# ---------------------------------------------------------------------------------------------
# MoorDyn's Euler angles: R = Rx(a) Ry(b) Rz(c).
# ---------------------------------------------------------------------------------------------

def moordyn_rotation_matrix(angles) -> np.ndarray:
    """Rotation matrix (body to global) of MoorDyn's Euler angles ``(a, b, c)`` [rad]:
    ``Rx(a) @ Ry(b) @ Rz(c)`` (MoorDyn's ``Euler2Quat``). Works on (..., 3)."""
    angles = np.asarray(angles, dtype=float)
    a, b, c = angles[..., 0], angles[..., 1], angles[..., 2]
    ca, sa, cb, sb, cc, sc = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(c), np.sin(c)
    R = np.empty(angles.shape[:-1] + (3, 3))
    R[..., 0, 0] = cb * cc
    R[..., 0, 1] = -cb * sc
    R[..., 0, 2] = sb
    R[..., 1, 0] = ca * sc + sa * sb * cc
    R[..., 1, 1] = ca * cc - sa * sb * sc
    R[..., 1, 2] = -sa * cb
    R[..., 2, 0] = sa * sc - ca * sb * cc
    R[..., 2, 1] = sa * cc + ca * sb * sc
    R[..., 2, 2] = ca * cb
    return R


def moordyn_angles(rotation, previous=None) -> np.ndarray:
    """MoorDyn's Euler angles (..., 3) [rad] of rotation matrices (..., 3, 3), inverse of
    :func:`moordyn_rotation_matrix`: ``b`` in [-pi/2, pi/2]; ``a`` and ``c`` in (-pi, pi], or,
    with ``previous`` angles, shifted by multiples of 2 pi to the values nearest to them (so
    that a rotation through +-180 deg gives a continuous angle history).

    At ``b = +-pi/2`` (gimbal lock; a body pitched 90 deg in MoorDyn's sequence) ``a`` is set
    to zero.
    """
    S = np.asarray(rotation, dtype=float)
    b = np.arcsin(np.clip(S[..., 0, 2], -1.0, 1.0))
    a = np.arctan2(-S[..., 1, 2], S[..., 2, 2])
    c = np.arctan2(-S[..., 0, 1], S[..., 0, 0])
    lock = np.abs(S[..., 0, 2]) > 1.0 - 1e-12
    if np.any(lock):
        a = np.where(lock, 0.0, a)
        c = np.where(lock, np.arctan2(S[..., 1, 0], S[..., 1, 1]), c)
    out = np.stack([a, b, c], axis=-1)
    if previous is not None:
        previous = np.asarray(previous, dtype=float)
        out = previous + (out - previous + np.pi) % (2.0 * np.pi) - np.pi
        out[..., 1] = b
    return out


def moordyn_angle_rate_matrix(angles) -> np.ndarray:
    """Matrix ``E`` (..., 3, 3) with ``omega_global = E @ d(a, b, c)/dt`` for MoorDyn's angles:
    ``E = [e_x, Rx(a) e_y, Rx(a) Ry(b) e_z]``; singular at ``b = +-pi/2``."""
    angles = np.asarray(angles, dtype=float)
    a, b = angles[..., 0], angles[..., 1]
    E = np.zeros(angles.shape[:-1] + (3, 3))
    E[..., 0, 0] = 1.0
    E[..., 1, 1] = np.cos(a)
    E[..., 2, 1] = np.sin(a)
    E[..., 0, 2] = np.sin(b)
    E[..., 1, 2] = -np.sin(a) * np.cos(b)
    E[..., 2, 2] = np.cos(a) * np.cos(b)
    return E


# ---------------------------------------------------------------------------------------------
# Capture of MoorDyn's console output (it prints to the process's file descriptors).
# ---------------------------------------------------------------------------------------------

@contextlib.contextmanager
def _captured_output(enabled: bool):
    """Redirect file descriptors 1 and 2 to a temporary file; yields a list that receives the
    captured text on exit."""
    box: list[str] = []
    if not enabled:
        yield box
        return
    try:
        libc = ctypes.CDLL(None)
    except OSError:  # pragma: no cover - non-POSIX
        libc = None
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    try:
        saved = (os.dup(1), os.dup(2))
    except OSError:  # pragma: no cover - no usable descriptors
        yield box
        return
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        try:
            os.dup2(tmp.fileno(), 1)
            os.dup2(tmp.fileno(), 2)
            yield box
        finally:
            if libc is not None:
                with contextlib.suppress(Exception):
                    libc.fflush(None)
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])
            tmp.seek(0)
            box.append(tmp.read().decode("utf-8", errors="replace"))


IC_RESIDUAL_WARNING = 0.1
"""[m/s^2] MoorDyn's remaining node acceleration after its initial-condition solve above which
:meth:`MoorDynSystem.initialise` warns (about 1 % of g)."""


def _ic_residual(text: str) -> float | None:
    """MoorDyn's 'Remaining error after ... s = X m/s2' of an initial-condition solve."""
    found = re.findall(r"Remaining error after [^=]*=\s*([-+0-9.eE]+)\s*m/s2", text)
    if not found:
        return None
    try:
        return float(found[-1])
    except ValueError:
        return None


def _error_excerpt(text: str, limit: int = 12) -> str:
    """MoorDyn's error lines (from the first 'ERR'/'Error') of a log, at most ``limit`` lines."""
    lines = [line.rstrip() for line in text.replace("\r", "\n").splitlines() if line.strip()]
    start = next((i for i, line in enumerate(lines)
                  if line.startswith("ERR") or "Error" in line or "error" in line), None)
    if start is None:
        return ""
    picked = lines[start:start + limit]
    return "\n  ".join(picked)


_STEP_ERROR = "MoorDyn reported an error integrating"
"""The ``moordyn`` wrapper's message when ``MoorDyn_Step`` returns an error code."""

_capsule_pointer = ctypes.PYFUNCTYPE(ctypes.c_void_p, ctypes.py_object, ctypes.c_char_p)(
    ("PyCapsule_GetPointer", ctypes.pythonapi))
"""The pointer a ``moordyn`` wrapper's capsule holds (its name: b"MoorDyn", b"MoorDynLine")."""


def _non_finite_loads(shape: tuple, expected: int) -> str:
    """The reason of a failure to read MoorDyn's loads: ``shape`` of what it returned."""
    return (f"MoorDyn returned {shape} values" + ("" if shape != (expected,) else " with non-finite entries")
            + f", expected {expected} finite ones")


# ---------------------------------------------------------------------------------------------
# The coupling.
# ---------------------------------------------------------------------------------------------

class MoorDynSystem:
    """A MoorDyn instance whose coupled bodies follow Flotilla bodies (mutable state).

    Parameters
    ----------
    input_file : MoorDyn v2 input file.
    body_indices : Flotilla body index (0-based) of each MoorDyn coupled body, in file order;
        default ``0, 1, ..., n - 1``. Several MoorDyn bodies may drive the same Flotilla body.
    reference_offsets : (n, 3) [m] position of each MoorDyn coupled body's reference point in
        body axes relative to the Flotilla body's CoG; default zeros (reference point = CoG,
        as written by :func:`~flotilla.lines.moordyn_input.write_moordyn_input`). Points of a
        coupled body in the MoorDyn file are relative to this reference point.
    quiet : capture MoorDyn's console output (it is quoted in error messages).

    Usage (see the module docstring for the coupling scheme)::

        with MoorDynSystem("mooring.dat") as mooring:
            f0 = mooring.initialise(t0, kinematics0)        # (B, 6), loads at t0
            ...                                              # integrator uses mooring.force
            f1 = mooring.step(t1, kinematics1)               # after each accepted step
    """

    def __init__(self, input_file, *, body_indices=None, reference_offsets=None,
                 quiet: bool = True, folder=None):
        self._input_folder = folder    # a TemporaryDirectory removed by close()
        self.path = check_moordyn_input(input_file)
        try:
            import moordyn  # deferred: an optional dependency
        except ImportError as exc:
            raise MoorDynError(f"cannot use the MoorDyn input file {self.path}: the 'moordyn' "
                               f"package (MoorDyn v2 Python wrapper) is not installed "
                               f"({exc})") from None
        self._md = moordyn
        self.quiet = bool(quiet)
        self._system = None
        self._failed: str | None = None
        self._initialised = False
        self.initial_condition_residual: float | None = None
        """[m/s^2] MoorDyn's remaining node acceleration after :meth:`initialise` (None if
        MoorDyn did not report it, e.g. with quiet=False)."""
        self._log_dir = tempfile.mkdtemp(prefix="flotilla-moordyn-")
        self._log_path = os.path.join(self._log_dir, "moordyn.log")

        with _captured_output(self.quiet) as out:
            try:
                system = moordyn.Create(str(self.path))
            except Exception as exc:  # MoorDyn raises RuntimeError("MoorDyn_Create() failed")
                system = None
                reason = str(exc)
            else:
                reason = ""
        console = out[0] if out else ""
        if system is None:
            self._cleanup_logs()
            excerpt = _error_excerpt(console)
            raise MoorDynError(
                f"MoorDyn could not read the input file {self.path}"
                + (f":\n  {excerpt}" if excerpt else f" ({reason or 'no message'})"))
        self._system = system
        self._console = console
        try:
            moordyn.SetVerbosity(system, moordyn.LEVEL_NONE)
            moordyn.SetLogFile(system, self._log_path)
            moordyn.SetLogLevel(system, moordyn.LEVEL_WRN)
            self._inspect(body_indices, reference_offsets)
        except BaseException:
            self.close()
            raise

    # -- set-up --------------------------------------------------------------------------------
    def _inspect(self, body_indices, reference_offsets) -> None:
        md, s = self._md, self._system
        self.n_lines = int(md.GetNumberLines(s))
        if self.n_lines == 0:
            raise MoorDynError(f"MoorDyn found no mooring lines in {self.path}; is it a MoorDyn "
                               f"v2 input file (sections 'LINE TYPES', 'POINTS', 'LINES', each "
                               f"introduced by a dashed header line)?")
        coupled = []
        for k in range(1, int(md.GetNumberBodies(s)) + 1):
            if md.GetBodyType(md.GetBody(s, k)) == md.BODY_TYPE_COUPLED:
                coupled.append(k)
        self.moordyn_body_ids = tuple(coupled)
        n = len(coupled)
        n_dof = int(md.NCoupledDOF(s))
        if n_dof != 6 * n:
            raise MoorDynError(
                f"{self.path}: MoorDyn expects {n_dof} coupled degrees of freedom, but only "
                f"{n} coupled bodies (6 each) are supported by Flotilla's coupling; coupled "
                f"points, coupled or pinned rods and pinned bodies are not")
        if n == 0:
            raise MoorDynError(f"{self.path}: no body of type 'Coupled'; nothing for Flotilla to "
                               f"drive (declare one coupled body per Flotilla body in BODIES)")
        if body_indices is None:
            body_indices = range(n)
        idx = np.asarray(list(body_indices), dtype=int)
        if idx.shape != (n,) or np.any(idx < 0):
            raise MoorDynError(f"{self.path}: body_indices must give one non-negative Flotilla "
                               f"body index per coupled MoorDyn body ({n}), got {list(idx)}")
        self.body_indices = idx
        if reference_offsets is None:
            offsets = np.zeros((n, 3))
        else:
            offsets = np.asarray(reference_offsets, dtype=float)
            if offsets.shape == (3,) and n == 1:
                offsets = offsets[None, :]
            if offsets.shape != (n, 3) or not np.all(np.isfinite(offsets)):
                raise MoorDynError(f"{self.path}: reference_offsets must be finite, shape "
                                   f"({n}, 3), got {offsets.shape}")
        self.reference_offsets = offsets
        self.n_coupled_bodies = n

    # -- state ---------------------------------------------------------------------------------
    @property
    def initialised(self) -> bool:
        return self._initialised

    @property
    def closed(self) -> bool:
        return self._system is None

    @property
    def time(self) -> float:
        """Flotilla time [s] of MoorDyn's current state."""
        self._require_initialised("time")
        return self._time

    @property
    def force(self) -> np.ndarray:
        """(B, 6) [N, N m] loads at :attr:`time` (the zero-order-hold value for the next
        step): force and moment about each CoG, global axes."""
        self._require_initialised("force")
        return self._force.copy()

    @property
    def start_time(self) -> float:
        """Flotilla time [s] of MoorDyn's time zero (:meth:`initialise`'s ``t0``)."""
        self._require_initialised("start_time")
        return self._t0

    @property
    def positions(self) -> np.ndarray:
        """(n, 6) MoorDyn's positions of the coupled bodies at :attr:`time`: reference point
        [m] and MoorDyn's angles [rad] (the start of the next step)."""
        self._require_initialised("positions")
        return self._x.copy()

    # -- the compiled engine's view (lines.moordyn_native) --------------------------------------
    @property
    def pointer(self) -> int:
        """Address of the MoorDyn instance (the C API's ``MoorDyn``), for compiled code."""
        self._require_open("pointer")
        return _capsule_pointer(self._system, b"MoorDyn")

    def line_pointers(self) -> tuple[int, ...]:
        """Addresses of the line instances (``MoorDynLine``), MoorDyn line 1 first."""
        self._require_open("line_pointers")
        return tuple(_capsule_pointer(self._md.GetLine(self._system, k), b"MoorDynLine")
                     for k in range(1, self.n_lines + 1))

    def resume(self, time: float, positions: np.ndarray, force: np.ndarray) -> None:
        """Take back MoorDyn's state after compiled code advanced it to ``time`` [s]: the
        coupled bodies' MoorDyn ``positions`` (n, 6) there and the held ``force`` (B, 6)."""
        if not self._initialised:     # no other check: a failed system takes its state back too
            raise MoorDynError(f"{self.path}: resume: call initialise(t0, kinematics) first")
        self._time = float(time)
        self._x = np.array(positions, dtype=float).reshape(self.n_coupled_bodies, 6)
        self._force = np.array(force, dtype=float).reshape(self._n_bodies, 6)

    def failed_natively(self, what: str, t_from: float, t_to: float, code: int = 0):
        """Raise the :class:`MoorDynError` of a failure of compiled code's call to MoorDyn,
        worded as this class's own: ``what`` "step" (MoorDyn_Step returned ``code`` advancing
        from ``t_from`` to ``t_to``), "loads" (it returned non-finite loads at ``t_to``) or
        "tension" (a tension getter returned ``code``)."""
        if what == "step":
            self._fail(f"advance from t = {t_from:.9g} s to {t_to:.9g} s", t_from, _STEP_ERROR)
        if what == "loads":
            self._time = t_to
            n = 6 * self.n_coupled_bodies
            self._fail("loads", t_to, _non_finite_loads((n,), n))
        self._fail("read the line tensions", t_from, f"MoorDyn returned the error code {code}")

    def log_text(self) -> str:
        """MoorDyn's warnings and errors so far (its log file), and its console output while
        reading the input file."""
        text = self._console
        with contextlib.suppress(OSError):
            text += Path(self._log_path).read_text(errors="replace")
        return text

    # -- coupling ------------------------------------------------------------------------------
    def initialise(self, t0: float, kinematics: Kinematics) -> np.ndarray:
        """Static initial condition of the lines with the bodies held at ``kinematics`` (their
        velocities are ignored: MoorDyn would move the bodies during its initial-condition
        solve otherwise); returns the loads at ``t0``, (B, 6)."""
        self._require_open("initialise")
        if self._initialised:
            raise MoorDynError(f"{self.path}: MoorDyn is already initialised (at t = "
                               f"{self._t0:g} s); create a new MoorDynSystem to restart")
        t0 = float(t0)
        if not np.isfinite(t0):
            raise MoorDynError(f"{self.path}: initial time must be finite, got {t0}")
        self._n_bodies = self._check_kinematics(kinematics, "initialise")
        x = self._positions(kinematics, previous=None)
        zeros = np.zeros_like(x)
        md = self._md
        if self.quiet:
            md.SetVerbosity(self._system, md.LEVEL_MSG)  # for the initial-condition report
        try:
            with _captured_output(self.quiet) as out:
                code = self._call("initialise (static initial condition)", t0, md.Init,
                                  self._system, x.ravel().tolist(), zeros.ravel().tolist())
        finally:
            if self.quiet:
                md.SetVerbosity(self._system, md.LEVEL_NONE)
        report = out[0] if out else ""
        self._console += report
        if code != 0:
            self._fail("initialise (static initial condition)", t0,
                       f"return code {code}" + (f"\n  {_error_excerpt(report)}"
                                                if _error_excerpt(report) else ""))
        self.initial_condition_residual = _ic_residual(report)
        residual = self.initial_condition_residual
        if (residual is not None and residual > IC_RESIDUAL_WARNING) or \
                "did not converge" in report:
            detail = (f"remaining node acceleration {residual:.3g} m/s^2" if residual is not None
                      else "MoorDyn: 'did not converge'")
            warnings.warn(
                f"{self.path}: MoorDyn's static initial condition did not converge ({detail}); "
                f"the initial line loads are unreliable. Use more segments, or the dynamic-relaxation "
                f"initial condition (option '1 ICgenDynamic'), or let the lines settle before "
                f"the simulation starts", MoorDynInitialConditionWarning, stacklevel=2)
        self._t0 = t0
        self._time = t0
        self._x = x
        raw = self._call("initialise (loads)", t0, self._md.Step, self._system,
                         x.ravel().tolist(), zeros.ravel().tolist(), 0.0, 0.0)
        self._initialised = True
        self._force = self._convert(raw, x, t0)
        return self._force.copy()

    def step(self, t_new: float, kinematics: Kinematics) -> np.ndarray:
        """Advance MoorDyn from :attr:`time` to ``t_new`` with the coupled bodies moving along
        the straight line from their previous kinematics to ``kinematics`` (the state at
        ``t_new``, typically at the end of an accepted integrator step); returns the loads at
        ``t_new``, (B, 6), which become :attr:`force`.

        ``t_new`` equal to :attr:`time` (within 1e-12 relative) returns :attr:`force` without
        advancing; an earlier time raises :class:`MoorDynError` (MoorDyn cannot rewind).
        """
        t_new = float(t_new)
        dt = self._interval(t_new, "step")
        self._check_kinematics(kinematics, "step")
        if dt == 0.0:
            return self._force.copy()
        x_new = self._positions(kinematics, previous=self._x)
        xd = (x_new - self._x) / dt
        return self._advance(self._x, xd, dt, x_new, t_new)

    def forces(self, t: float, dt: float, kinematics: Kinematics) -> np.ndarray:
        """MoorDyn's native (extrapolating) coupling: the bodies are at ``kinematics`` at time
        ``t`` (which must be :attr:`time`) and move with their current velocities for ``dt``
        (translation of the reference point, and the MoorDyn Euler-angle rates equivalent to
        the angular velocity); returns the loads at ``t + dt``, (B, 6).

        The position reached at ``t + dt`` is a first-order extrapolation, not the integrator's
        state; prefer :meth:`step`, which ends exactly at the integrated state.
        """
        t, dt = float(t), float(dt)
        self._require_initialised("forces")
        if abs(t - self._time) > 1e-9 * max(1.0, abs(t)):
            raise MoorDynError(f"{self.path}: forces(t = {t:.9g} s) must start at MoorDyn's "
                               f"current time {self._time:.9g} s (MoorDyn is stateful and "
                               f"cannot skip or rewind)")
        if not (dt > 0.0 and np.isfinite(dt)):
            raise MoorDynError(f"{self.path}: forces() needs a positive finite dt, got {dt}")
        self._check_kinematics(kinematics, "forces")
        x = self._positions(kinematics, previous=self._x)
        xd = self._velocities(kinematics, x)
        return self._advance(x, xd, dt, x + xd * dt, self._time + dt)

    # -- line results --------------------------------------------------------------------------
    def fairlead_tensions(self) -> np.ndarray:
        """(n_lines,) [N] MoorDyn's fairlead tension of each line (``FAIRTEN``: tension of the
        last segment, end B); index ``i`` is MoorDyn line ``i + 1``. It differs from the
        tension at the very end of a continuous line by up to half a segment's weight."""
        self._require_open("fairlead_tensions")
        md = self._md
        return np.array([md.GetLineFairTen(md.GetLine(self._system, k))
                         for k in range(1, self.n_lines + 1)], dtype=float)

    def anchor_tensions(self) -> np.ndarray:
        """(n_lines,) [N] MoorDyn's anchor tension of each line (``ANCHTEN``: tension of the
        first segment, end A)."""
        self._require_open("anchor_tensions")
        md = self._md
        return np.array([np.linalg.norm(md.GetLineNodeTen(md.GetLine(self._system, k), 0))
                         for k in range(1, self.n_lines + 1)], dtype=float)

    def line_node_positions(self, line: int) -> np.ndarray:
        """(N + 1, 3) [m] global positions of the nodes of MoorDyn line ``line`` (its 1-based
        id in the input file), from end A (node 0) to end B."""
        self._require_open("line_node_positions")
        if isinstance(line, bool) or not isinstance(line, (int, np.integer)) \
                or not 1 <= int(line) <= self.n_lines:
            raise MoorDynError(f"{self.path}: line must be a MoorDyn line id 1..{self.n_lines}, "
                               f"got {line!r}")
        md = self._md
        handle = md.GetLine(self._system, int(line))
        n = int(md.GetLineN(handle))
        return np.array([md.GetLineNodePos(handle, i) for i in range(n + 1)], dtype=float)

    def line_segments(self) -> np.ndarray:
        """(n_lines,) number of segments of each line."""
        self._require_open("line_segments")
        md = self._md
        return np.array([md.GetLineN(md.GetLine(self._system, k))
                         for k in range(1, self.n_lines + 1)], dtype=int)

    # -- life cycle ----------------------------------------------------------------------------
    def close(self) -> None:
        """Release the MoorDyn instance (idempotent)."""
        system, self._system = self._system, None
        if system is not None:
            with contextlib.suppress(Exception):
                self._md.Close(system)
        self._cleanup_logs()
        folder, self._input_folder = getattr(self, "_input_folder", None), None
        if folder is not None:
            folder.cleanup()

    def __enter__(self) -> "MoorDynSystem":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "closed" if self.closed else (
            f"t = {self._time:g} s" if self._initialised else "not initialised")
        return (f"MoorDynSystem({str(self.path)!r}, {getattr(self, 'n_lines', '?')} lines, "
                f"{getattr(self, 'n_coupled_bodies', '?')} coupled bodies, {state})")

    # -- internals -----------------------------------------------------------------------------
    def _cleanup_logs(self) -> None:
        if getattr(self, "_log_dir", None):
            with contextlib.suppress(OSError):
                self._console = getattr(self, "_console", "") + Path(self._log_path).read_text(
                    errors="replace")
            shutil.rmtree(self._log_dir, ignore_errors=True)
            self._log_dir = None

    def _require_open(self, what: str) -> None:
        if self._system is None:
            raise MoorDynError(f"{self.path}: {what}: the MoorDyn system is closed")
        if self._failed is not None:
            raise MoorDynError(f"{self.path}: {what}: MoorDyn failed earlier ({self._failed}); "
                               f"create a new MoorDynSystem")

    def _require_initialised(self, what: str) -> None:
        self._require_open(what)
        if not self._initialised:
            raise MoorDynError(f"{self.path}: {what}: call initialise(t0, kinematics) first")

    def _interval(self, t_new: float, what: str) -> float:
        self._require_initialised(what)
        if not np.isfinite(t_new):
            raise MoorDynError(f"{self.path}: {what}: time must be finite, got {t_new}")
        dt = t_new - self._time
        if abs(dt) <= 1e-12 * max(1.0, abs(t_new)):
            return 0.0
        if dt < 0.0:
            raise MoorDynError(f"{self.path}: {what}: cannot go back from t = {self._time:.9g} s "
                               f"to {t_new:.9g} s (MoorDyn integrates its own state and cannot "
                               f"rewind; advance it only after accepted steps)")
        return dt

    def _check_kinematics(self, kinematics: Kinematics, what: str) -> int:
        pos = np.asarray(kinematics.position, dtype=float)
        rot = np.asarray(kinematics.rotation, dtype=float)
        vel = np.asarray(kinematics.velocity, dtype=float)
        b = pos.shape[0] if pos.ndim == 2 else -1
        if pos.shape != (b, 3) or rot.shape != (b, 3, 3) or vel.shape != (b, 6):
            raise MoorDynError(f"{self.path}: {what}: kinematics must have shapes (B, 3), "
                               f"(B, 3, 3), (B, 6); got {pos.shape}, {rot.shape}, {vel.shape}")
        if b <= int(self.body_indices.max()):
            raise MoorDynError(f"{self.path}: {what}: the coupling drives Flotilla body "
                               f"{int(self.body_indices.max())}, but the kinematics have {b} "
                               f"bodies")
        if self._initialised and b != self._n_bodies:
            raise MoorDynError(f"{self.path}: {what}: {b} bodies given, {self._n_bodies} at "
                               f"initialisation")
        if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(rot)) and np.all(np.isfinite(vel))):
            raise MoorDynError(f"{self.path}: {what}: non-finite body kinematics")
        return b

    def _positions(self, kinematics: Kinematics, previous) -> np.ndarray:
        """(n, 6) MoorDyn positions of the coupled bodies: reference point, MoorDyn angles."""
        idx = self.body_indices
        rot = np.asarray(kinematics.rotation, dtype=float)[idx]
        ref = np.asarray(kinematics.position, dtype=float)[idx] + np.einsum(
            "nij,nj->ni", rot, self.reference_offsets)
        angles = moordyn_angles(rot, None if previous is None else previous[:, 3:])
        return np.concatenate([ref, angles], axis=1)

    def _velocities(self, kinematics: Kinematics, x: np.ndarray) -> np.ndarray:
        """(n, 6) MoorDyn velocities: reference-point velocity and MoorDyn angle rates."""
        idx = self.body_indices
        rot = np.asarray(kinematics.rotation, dtype=float)[idx]
        vel = np.asarray(kinematics.velocity, dtype=float)[idx]
        omega = vel[:, 3:]
        arm = np.einsum("nij,nj->ni", rot, self.reference_offsets)
        v_ref = vel[:, :3] + np.cross(omega, arm)
        E = moordyn_angle_rate_matrix(x[:, 3:])
        try:
            rates = np.linalg.solve(E, omega[..., None])[..., 0]
        except np.linalg.LinAlgError:
            raise MoorDynError(f"{self.path}: a coupled body is at MoorDyn's gimbal lock "
                               f"(90 deg about its y axis); its angle rates are undefined") from None
        return np.concatenate([v_ref, rates], axis=1)

    def _advance(self, x, xd, dt, x_end, t_end) -> np.ndarray:
        md_time = self._time - self._t0
        raw = self._call(f"advance from t = {self._time:.9g} s to {t_end:.9g} s", self._time,
                         self._md.Step, self._system, x.ravel().tolist(), xd.ravel().tolist(),
                         md_time, dt)
        self._time = t_end
        self._x = x_end
        self._force = self._convert(raw, x_end, t_end)
        return self._force.copy()

    def _convert(self, raw, x: np.ndarray, t: float) -> np.ndarray:
        """MoorDyn's loads about the reference points -> (B, 6) about the CoGs, with the lever
        arms of the orientation MoorDyn used (its angles ``x[:, 3:]``)."""
        n = self.n_coupled_bodies
        f = np.asarray(raw, dtype=float)
        if f.shape != (6 * n,) or not np.all(np.isfinite(f)):
            self._fail("loads", t, _non_finite_loads(f.shape, 6 * n))
        f = f.reshape(n, 6)
        rot = moordyn_rotation_matrix(x[:, 3:])
        arm = np.einsum("nij,nj->ni", rot, self.reference_offsets)
        out = np.zeros((self._n_bodies, 6))
        np.add.at(out, (self.body_indices, slice(0, 3)), f[:, :3])
        np.add.at(out, (self.body_indices, slice(3, 6)), f[:, 3:] + np.cross(arm, f[:, :3]))
        return out

    def _call(self, what: str, t: float, function, *args):
        """Call a MoorDyn function; exceptions become :class:`MoorDynError`."""
        try:
            return function(*args)
        except Exception as exc:
            self._fail(what, t, str(exc))

    def _fail(self, what: str, t: float, reason: str):
        self._failed = f"{what} at t = {t:.9g} s"
        log = ""
        with contextlib.suppress(OSError, TypeError):
            log = _error_excerpt(Path(self._log_path).read_text(errors="replace"))
        raise MoorDynError(f"MoorDyn failed to {what} (input file {self.path}): {reason}"
                           + (f"\n  {log}" if log else ""))


def start_coupling(coupling, kinematics: Kinematics) -> MoorDynSystem:
    """The MoorDyn system of a model's ``moordyn`` (``model.MoorDynCoupling``) started at the
    run's initial ``kinematics`` (both engines): its input (and the files beside it) written to
    a temporary folder that the system removes when closed (MoorDyn writes its logs beside the
    input), static lines at t = 0, or, with a settling time, lines released at ``-settle_time``
    with the bodies held, reaching t = 0 in equal steps of at most the coupling interval."""
    folder = tempfile.TemporaryDirectory(prefix="flotilla-moordyn-")
    try:
        copy = Path(folder.name) / coupling.file_name
        copy.write_text(coupling.input_text)
        for name, text in coupling.extra_files:
            (Path(folder.name) / name).write_text(text)
        system = MoorDynSystem(copy, body_indices=list(coupling.body_indices), folder=folder)
    except BaseException:
        folder.cleanup()
        raise
    try:
        settle = coupling.settle_time
        with warnings.catch_warnings():
            if settle > 0.0:   # the settling replaces MoorDyn's static solve: no warning about it
                warnings.simplefilter("ignore", RuntimeWarning)
            system.initialise(-settle, kinematics)
        steps = int(np.ceil(settle / coupling.coupling_interval - 1e-9))
        for k in range(steps):    # bodies held at their initial position, lines settle
            system.step(-settle + settle * (k + 1) / steps, kinematics)
    except BaseException:
        system.close()
        raise
    return system
