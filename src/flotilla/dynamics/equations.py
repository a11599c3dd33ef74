"""The equations of motion: Cummins' equation for 6N DOFs with rigid-body kinematics.

For the generalised velocity ``nu`` (6B) about the centres of gravity, global axes::

    (M_rb(S) + A_inf) nu' = f_hydrostatic + f_excitation - mu + f_connections + f_damping
                            + f_user + f_gyroscopic
    mu(t) = int_0^Tc K(tau) nu(t - tau) d tau             (radiation memory)
          = C z + (convolution of the entries the realisation does not carry),
    z' = A_r z + B_r nu                                    (state-space radiation, extra states)
    f_gyroscopic = (0, -omega x (I_G omega)) per body,   I_G = S I S^T

and the kinematics ``r' = v``, ``q' = 1/2 (0, omega) (x) q`` (quaternion product, omega global).
``M_rb`` and ``I_G`` follow the bodies' rotations (valid for large rotations); ``A_inf`` and ``K``
stay in the global frame at rest (seed 000: not updated as the bodies move). The radiation force
reported in the results is ``-A_inf nu' - mu``.

Joints (``flotilla.constraints``, seed 001 eq. 13-15). With joints the accelerations and the
multipliers ``lambda`` solve the augmented system (``M = M_rb(S) + A_inf``, so the
infinite-frequency added-mass coupling between bodies is part of the constrained inertia)::

    [ M  -J^T ] [ nu'    ]   [ F                                 ]
    [ J   0   ] [ lambda ] = [ Q - 2 alpha J nu - beta^2 phi     ]

``F`` the right-hand side above (the joints' springs and dampers are in ``f_connections``),
``f_c = J^T lambda`` the constraint force, ``Q = -Jdot nu``, and Baumgarte's stabilisation with
the model's gains ``alpha``, ``beta`` [1/s] (``JointModel``; by default 2 / T_min). Without joints
the plain ``M nu' = F`` solve is used. After every accepted step :meth:`EquationsOfMotion.project`
puts the state back on the constraint manifold: a mass-weighted minimal-norm Gauss-Newton
correction of the positions, ``dx = -M^-1 J^T (J M^-1 J^T)^-1 phi`` (translations, and small
rotations applied exactly to the quaternions), repeated until ``|phi| <= 1e-12``, then of the
velocities, ``nu -= M^-1 J^T (J M^-1 J^T)^-1 J nu``. The initial state is projected the same way.
The constraint force is not one of ``FORCE_SOURCES``; ``force_breakdown(..., reactions=True)``
returns it per joint (``reaction_on_second_body``).
"""

from __future__ import annotations

import logging

import numpy as np

from ..forces.springs import spring_tensions
from ..forces.user import user_force
from ..lines.catenary_force import catenary_forces
from ..constraints.joints import constraint_terms, project_state, reaction_on_second_body, split_norms
from ..inertia import mass_matrix, mass_matrix_and_inertia
from ..forces import splash_zone
from ..radiation.convolution import ConvolutionMemory
from ..forces.thrusters import new_held_force
from .registry import FORCE_SOURCES, reference_forces
from ..kinematics import Kinematics, StateLayout

log = logging.getLogger(__name__)


def warn_initial_violation(violation: np.ndarray) -> None:
    """Log a warning if the initial state violated the joints by more than 1e-9 (m, rad) before
    it was projected onto them (both engines)."""
    if np.any(violation > 1e-9):
        log.warning("the initial conditions violate the joints by up to %.3g m, %.3g rad; they were "
                    "projected onto the joints (mass-weighted least change)", *violation)


def initial_state(model) -> tuple[np.ndarray, np.ndarray]:
    """The state vector a run of ``model`` starts from, for both engines: the model's initial
    positions, quaternions and velocities (``kinematics.StateLayout``) and, with joints, the
    quaternions normalised and the state projected onto the joints (as
    :meth:`EquationsOfMotion.project`), with a warning when it violated them
    (:func:`warn_initial_violation`). Returns (y0, violation (2,) [m, rad] before the
    projection)."""
    layout = StateLayout(model.n_bodies, model.radiation.n_states)
    y0 = layout.pack(model.initial_position, model.initial_quaternion, model.initial_velocity)
    violation = np.zeros(2)
    if model.joints.count:
        y0 = EquationsOfMotion.normalise(y0, layout)
        y0, phi = project_state(model.joints, layout, y0, model.mass_matrix(layout.kinematics(y0).rotation))
        violation = np.array(split_norms(model.joints, phi))
        warn_initial_violation(violation)
    return y0, violation


class EquationsOfMotion:
    """Right-hand side ``y' = f(t, y)`` of a compiled model, with its radiation memory.

    The memory (history of velocities) is the only mutable part; it is advanced by
    :meth:`accept_step` after each accepted integrator step.
    """

    def __init__(self, model, max_step: float | None = None):
        self.model = model
        self.layout = StateLayout(model.n_bodies, model.radiation.n_states)
        self.line_warm_start = model.catenaries.new_warm_start()
        self.mooring = None
        self.state_space = model.radiation.state_space
        self.has_radiation = bool(np.any(model.radiation.convolution_kernel))
        self.memory = ConvolutionMemory(model.radiation.convolution_kernel, model.radiation.time_step, max_step)
        self.added_mass = model.radiation.added_mass_infinite
        self._velocity = self.layout.velocity
        self.joints = model.joints
        self.has_joints = model.joints.count > 0
        self.multipliers = np.zeros(model.joints.n_rows)
        """Constraint multipliers lambda of the latest right-hand-side evaluation."""
        self.step_violation = np.zeros(2)
        """Largest violation [m, rad] a state had before :meth:`project` corrected it."""
        self.broken = model.hawsers.no_breaks()
        self.thruster_force = new_held_force(model.thrusters)   # (T, 3) [N] held by the sampled controllers
        self.held_user_load = np.zeros((model.n_bodies, 6))     # (B, 6) [N, N m] held by a discrete-time hook
        """(n_hawsers,) bool: the lines that have failed (set by the break events, ``dynamics.contacts``)."""
        self.has_contacts = model.hawsers.count + model.fenders.count > 0

    # -- state --------------------------------------------------------------------------------
    def start_mooring(self, y0: np.ndarray) -> None:
        """Start MoorDyn (if the model uses it) at the initial state
        (``lines.moordyn_coupling.start_coupling``: static lines at t = 0, or lines settled with
        the bodies held)."""
        if self.model.moordyn is None:
            return
        from ..lines.moordyn_coupling import start_coupling
        self.mooring = start_coupling(self.model.moordyn, self.layout.kinematics(y0))

    def close(self) -> None:
        """Release MoorDyn, if any."""
        if self.mooring is not None:
            self.mooring.close()
            self.mooring = None

    def initial_state(self) -> np.ndarray:
        """The run's first state (:func:`initial_state`), which also starts the radiation memory."""
        y0, _ = initial_state(self.model)
        self.memory.start(y0[self._velocity])
        return y0

    def accept_step(self, t0: float, y0: np.ndarray, f0: np.ndarray,
                    t1: float, y1: np.ndarray, f1: np.ndarray) -> None:
        """Append the accepted step to the radiation history; advance MoorDyn to its end (its
        force is then held over the next step: zero-order hold, see lines.moordyn_coupling)."""
        v = self._velocity
        if self.has_radiation:
            self.memory.append_step(t0, y0[v], f0[v], t1, y1[v], f1[v])
        if self.mooring is not None:
            self.mooring.step(t1, self.layout.kinematics(y1))

    @staticmethod
    def normalise(y: np.ndarray, layout: StateLayout) -> np.ndarray:
        q = y[layout.quaternion].reshape(-1, 4)
        q /= np.linalg.norm(q, axis=1, keepdims=True)
        return y

    # -- forces -------------------------------------------------------------------------------
    def applied_forces(self, t: float, kinematics: Kinematics) -> dict[str, np.ndarray]:
        """Every force except the radiation terms, each (B, 6) [N, N m]: the registered kinds
        (``dynamics.registry``, MoorDyn's held force among them) by source, the user force."""
        m = self.model
        b = m.n_bodies
        forces = reference_forces(m, t, kinematics, self)     # MoorDyn's held force among the connections
        forces["user"] = (user_force(m.user_force, m.body_names, t, kinematics)
                          if m.user_force is not None else np.zeros((b, 6))) + self.held_user_load
        return forces

    def _solve(self, t: float, y: np.ndarray, kinematics: Kinematics, applied: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Accelerations nu' (6B,), memory mu (6B,), gyroscopic force (B, 6)."""
        m = self.model
        nu = y[self._velocity]
        mu = self.memory.integral(t, nu) if self.has_radiation else np.zeros_like(nu)
        if self.state_space is not None:
            mu = mu + self.state_space.output(y[self.layout.extra])
        omega = kinematics.velocity[:, 3:]
        matrix, inertia_global = mass_matrix_and_inertia(m.mass, m.inertia, kinematics.rotation, self.added_mass)
        if m.splash_zone.count:                   # the splash-zone loads' A33 (forces.splash_zone)
            matrix = matrix + splash_zone.added_mass_matrix(m.splash_zone, t, kinematics)
        gyroscopic = np.zeros((m.n_bodies, 6))
        gyroscopic[:, 3:] = -np.cross(omega, np.einsum("bij,bj->bi", inertia_global, omega))
        rhs = applied.ravel() + gyroscopic.ravel() - mu
        if self.has_joints:
            return self._constrained(kinematics, nu, matrix, rhs), mu, gyroscopic
        return np.linalg.solve(matrix, rhs), mu, gyroscopic

    def _constrained(self, kinematics: Kinematics, nu: np.ndarray, mass_matrix: np.ndarray,
                     rhs: np.ndarray) -> np.ndarray:
        """nu' of the augmented system (module docstring); stores lambda in ``multipliers``."""
        joints = self.joints
        J, Q, phi = constraint_terms(joints, kinematics)
        n, m = len(nu), len(Q)
        system = np.zeros((n + m, n + m))
        system[:n, :n] = mass_matrix
        system[:n, n:] = -J.T
        system[n:, :n] = J
        right = np.concatenate([rhs, Q - 2.0 * joints.baumgarte_alpha * (J @ nu)
                                - joints.baumgarte_beta ** 2 * phi])
        solution = np.linalg.solve(system, right)
        self.multipliers = solution[n:]
        return solution[:n]

    def mass_matrix(self, kinematics: Kinematics) -> np.ndarray:
        """``M_rb(S) + A_inf`` (6B, 6B) at the current orientations (``flotilla.inertia``)."""
        m = self.model
        return mass_matrix(m.mass, m.inertia, kinematics.rotation, self.added_mass)

    def project(self, y: np.ndarray) -> np.ndarray:
        """Normalised quaternions and, with joints, the state moved onto the constraint manifold
        (positions, then velocities; module docstring). Returns the projected state."""
        layout = self.layout
        y = self.normalise(y, layout)
        if not self.has_joints:
            return y
        y, phi = project_state(self.joints, layout, y, self.mass_matrix(layout.kinematics(y)))
        np.maximum(self.step_violation, split_norms(self.joints, phi), out=self.step_violation)
        return y

    def __call__(self, t: float, y: np.ndarray) -> np.ndarray:
        layout = self.layout
        kinematics = layout.kinematics(y)
        applied = sum(self.applied_forces(t, kinematics).values())
        acceleration, _, _ = self._solve(t, y, kinematics, applied)
        dy = np.empty_like(y)
        dy[layout.position] = kinematics.velocity[:, :3].ravel()
        q = y[layout.quaternion].reshape(-1, 4)
        omega = kinematics.velocity[:, 3:]
        dq = np.empty_like(q)
        dq[:, 0] = -0.5 * np.einsum("bi,bi->b", omega, q[:, 1:])
        dq[:, 1:] = 0.5 * (q[:, :1] * omega + np.cross(omega, q[:, 1:]))
        dy[layout.quaternion] = dq.ravel()
        dy[layout.velocity] = acceleration
        if self.state_space is not None:
            dy[layout.extra] = self.state_space.derivative(y[layout.extra], y[self._velocity])
        return dy

    # -- outputs ------------------------------------------------------------------------------
    def line_forces(self, kinematics: Kinematics) -> tuple[np.ndarray, np.ndarray]:
        """Catenary lines: forces (B, 6) [N, N m] and tensions (n_lines, 2) [N] at the fairlead
        and the anchor; the last solutions are the next warm start (lines.catenary_force)."""
        forces, fairlead, anchor = catenary_forces(self.model.catenaries, kinematics, self.line_warm_start)
        return forces, np.stack([fairlead, anchor], axis=-1)

    def line_tensions(self, y: np.ndarray) -> np.ndarray:
        """(n_lines, 2) fairlead and anchor tensions [N] in state y: the catenary lines, then the
        MoorDyn lines (theirs at the last coupling time)."""
        parts = [np.zeros((0, 2))]
        if self.model.catenaries.count:
            parts.append(self.line_forces(self.layout.kinematics(y))[1])
        if self.mooring is not None:
            parts.append(np.stack([self.mooring.fairlead_tensions(), self.mooring.anchor_tensions()], axis=-1))
        return np.concatenate(parts, axis=0)

    def line_names(self) -> tuple[str, ...]:
        names = tuple(self.model.catenaries.names)
        if self.mooring is not None:
            names += self.model.moordyn.line_names or tuple(
                f"moordyn_line{k + 1}" for k in range(len(self.mooring.fairlead_tensions())))
        return names

    def force_breakdown(self, t: float, y: np.ndarray, reactions: bool = False):
        """Forces by source (B, 6, n_sources) [N, N m] and spring tensions (n_springs,) [N];
        with ``reactions=True`` also the joint reactions (n_joints, 6) [N, N m]
        (``flotilla.constraints.joints.reaction_on_second_body``)."""
        kinematics = self.layout.kinematics(y)
        forces = self.applied_forces(t, kinematics)
        applied = sum(forces.values())
        acceleration, mu, _ = self._solve(t, y, kinematics, applied)
        forces["radiation"] = (-(self.added_mass @ acceleration) - mu).reshape(-1, 6)
        if self.model.splash_zone.count:
            forces["splash_zone"] = forces["splash_zone"] - (splash_zone.added_mass_matrix(
                self.model.splash_zone, t, kinematics) @ acceleration).reshape(-1, 6)
        tensions = spring_tensions(self.model.springs, kinematics)[0] if self.model.springs.count else np.zeros(0)
        breakdown = np.stack([forces[s] for s in FORCE_SOURCES], axis=-1)
        if not reactions:
            return breakdown, tensions
        if not self.has_joints:
            return breakdown, tensions, np.zeros((0, 6))
        return breakdown, tensions, reaction_on_second_body(self.joints, kinematics, self.multipliers)
