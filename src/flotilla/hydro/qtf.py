"""Second-order wave loads in the frequency domain: quadratic transfer functions (QTFs) and
mean drift coefficients, in Flotilla's one convention (``docs/conventions.md``, section
"Second-order wave loads").

For a sea of components ``eta = Re(sum_i A_i exp(-i w_i t))`` at the global origin, with
``A_i = a_i exp(i p_i)`` (``exp(-i w t)`` phasors, as for first order), the second-order force
is the double sum over **all** ordered pairs ``(i, j)``::

    F(t) = Re sum_i sum_j [ A_i conj(A_j) Q-(w_i, w_j, b_i, b_j) exp(-i (w_i - w_j) t)
                          + A_i A_j       Q+(w_i, w_j, b_i, b_j) exp(-i (w_i + w_j) t) ]

so a regular wave of amplitude ``a`` has the mean ``a^2 Q-(w, w)`` and a sum-frequency
amplitude ``a^2 |Q+(w, w)|``, and a bichromatic sea has the difference-frequency amplitude
``2 a1 a2 |Q-(w1, w2)|``. ``Q-`` is Hermitian, ``Q-(w2, w1, b2, b1) = conj(Q-(w1, w2, b1, b2))``
(its frequency diagonal at equal headings is real: the mean drift coefficients); ``Q+`` is
symmetric. Values are per product of amplitudes: N/m^2 for forces, N/m for moments, moments
about each body's reference point, global axes, DOF order surge..yaw body by body.

Containers:

- :class:`QuadraticTransferFunction`: a difference- or sum-frequency QTF on a bi-frequency
  grid and a heading grid, both triangles filled, with multilinear interpolation and coverage
  checks.
- :class:`MeanDriftCoefficients`: mean drift ``Q-(w, w, b1, b2)`` alone (WAMIT ``.7``/``.8``/``.9``,
  or the diagonal of a difference QTF).

Readers: :mod:`flotilla.hydro.wamit_second_order`, :mod:`flotilla.hydro.nemoh`.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field, replace

import numpy as np

from ..conventions import rigid_transform_matrix
from ..errors import HydroDataError, HydroDataWarning

__all__ = ["QuadraticTransferFunction", "MeanDriftCoefficients", "DIFFERENCE", "SUM",
           "qtf_from_entries", "mean_drift_from_entries", "merge_grid"]

DIFFERENCE = "difference"
SUM = "sum"
_KINDS = (DIFFERENCE, SUM)
_GRID_RTOL = 1e-6
"""Relative tolerance under which two frequencies (or headings) of a file are the same node."""


def merge_grid(values: np.ndarray, rtol: float = _GRID_RTOL, atol: float = 1e-12) -> np.ndarray:
    """Ascending unique values, merging those closer than ``rtol`` (relative) or ``atol``."""
    ordered = np.sort(np.asarray(values, dtype=float).ravel())
    if ordered.size == 0:
        return ordered
    keep = [ordered[0]]
    for value in ordered[1:]:
        if abs(value - keep[-1]) > max(atol, rtol * max(abs(value), abs(keep[-1]))):
            keep.append(value)
    return np.array(keep)


def grid_index(values: np.ndarray, grid: np.ndarray, rtol: float = _GRID_RTOL,
               atol: float = 1e-12) -> np.ndarray:
    """Index in ascending ``grid`` of each value (-1 where no node is within tolerance)."""
    values = np.asarray(values, dtype=float)
    position = np.clip(np.searchsorted(grid, values), 0, len(grid) - 1)
    left = np.clip(position - 1, 0, len(grid) - 1)
    closer = np.abs(grid[left] - values) < np.abs(grid[position] - values)
    best = np.where(closer, left, position)
    ok = np.abs(grid[best] - values) <= np.maximum(atol, rtol * np.abs(values))
    return np.where(ok, best, -1)


def _wrap_headings(requested: np.ndarray, headings: np.ndarray) -> np.ndarray:
    """Requested headings [rad] shifted by multiples of 2 pi into the data's span when possible
    (the nearest equivalent angle otherwise, which the coverage check then reports)."""
    requested = np.asarray(requested, dtype=float)
    low, high = float(headings[0]), float(headings[-1])
    centre = 0.5 * (low + high)
    shifted = requested - 2.0 * np.pi * np.round((requested - centre) / (2.0 * np.pi))
    return shifted


def _axis_weights(x: np.ndarray, grid: np.ndarray, tolerance: float):
    """Lower node index, upper node index and weight of the upper node for linear interpolation
    of points ``x`` on ascending ``grid``; ``inside`` says whether each point is covered."""
    x = np.asarray(x, dtype=float)
    if len(grid) == 1:
        inside = np.abs(x - grid[0]) <= tolerance
        zero = np.zeros(x.shape, dtype=int)
        return zero, zero, np.zeros(x.shape), inside
    inside = (x >= grid[0] - tolerance) & (x <= grid[-1] + tolerance)
    clipped = np.clip(x, grid[0], grid[-1])
    upper = np.clip(np.searchsorted(grid, clipped, side="right"), 1, len(grid) - 1)
    lower = upper - 1
    weight = (clipped - grid[lower]) / (grid[upper] - grid[lower])
    return lower, upper, weight, inside


def _describe(omega_1: float, omega_2: float | None, heading_1: float, heading_2: float) -> str:
    pair = f"omega = ({omega_1:.6g}, {omega_2:.6g}) rad/s" if omega_2 is not None else \
        f"omega = {omega_1:.6g} rad/s"
    return (f"{pair}, headings = ({math.degrees(heading_1):.6g}, {math.degrees(heading_2):.6g}) "
            f"deg")


def _move_moments(values: np.ndarray, old_points: np.ndarray, new_points: np.ndarray) -> np.ndarray:
    """Generalised-force array (..., 6B) with its moments moved from ``old_points`` to
    ``new_points`` (B, 3): ``M_Q = M_P - (Q - P) x F`` per body."""
    out = np.array(values, copy=True)
    for body in range(len(old_points)):
        offset = np.asarray(new_points[body], dtype=float) - np.asarray(old_points[body], dtype=float)
        if np.allclose(offset, 0.0):
            continue
        block = slice(6 * body, 6 * body + 6)
        out[..., block] = np.einsum("ij,...j->...i", rigid_transform_matrix(offset), values[..., block])
    return out


@dataclass(frozen=True, eq=False)
class QuadraticTransferFunction:
    """Difference- or sum-frequency QTF of ``B`` bodies, both triangles filled.

    Attributes
    ----------
    kind : ``"difference"`` or ``"sum"``.
    omega : (n_omega,) float
        Ascending circular frequencies [rad/s] of both axes of the bi-frequency grid.
    headings : (n_heading,) float
        Ascending wave directions [rad] of both heading axes, where the waves travel to,
        counter-clockwise from +x.
    values : (n_omega, n_omega, n_heading, n_heading, 6B) complex
        ``values[i, j, h, l, k] = Q(omega[i], omega[j], headings[h], headings[l])`` for DOF
        ``k`` [N/m^2 forces, N/m moments], per product of amplitudes, ``exp(-i w t)`` convention
        of the module docstring, moments about ``reference_points``, global axes. Zero where
        ``available`` is false.
    available : (n_omega, n_omega, n_heading, n_heading, 6B) bool
        Entries given by the source (directly or through the symmetry of the other triangle).
    body_names : tuple of str, length B
    reference_points : (B, 3) float
        Point of each body about which moments are taken [m], global frame at rest.
    water_density, gravity : float [kg/m^3], [m/s^2]
        Those used to give the source's values dimensions.
    source : str
        File the values were read from (named in error messages).
    metadata : dict
    """

    kind: str
    omega: np.ndarray
    headings: np.ndarray
    values: np.ndarray
    available: np.ndarray
    body_names: tuple[str, ...]
    reference_points: np.ndarray
    water_density: float
    gravity: float
    source: str = ""
    metadata: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.kind not in _KINDS:
            raise HydroDataError(f"QTF ({self.source}): kind must be one of {_KINDS}, got {self.kind!r}")
        nw, nh, n = len(self.omega), len(self.headings), 6 * len(self.body_names)
        shape = (nw, nw, nh, nh, n)
        if np.shape(self.values) != shape or np.shape(self.available) != shape:
            raise HydroDataError(f"QTF ({self.source}): values {np.shape(self.values)} and available "
                                 f"{np.shape(self.available)} must have shape {shape}")
        if np.shape(self.reference_points) != (len(self.body_names), 3):
            raise HydroDataError(f"QTF ({self.source}): reference_points must be (B, 3)")
        if nw == 0 or nh == 0:
            raise HydroDataError(f"QTF ({self.source}) has no frequency or no heading")
        if np.any(np.diff(self.omega) <= 0) or self.omega[0] <= 0:
            raise HydroDataError(f"QTF ({self.source}): frequencies must be positive and ascending")
        if np.any(np.diff(self.headings) <= 0):
            raise HydroDataError(f"QTF ({self.source}): headings must be strictly ascending")
        mirrored = np.transpose(self.values, (1, 0, 3, 2, 4))
        if self.kind == DIFFERENCE:
            mirrored = np.conj(mirrored)
        scale = max(float(np.max(np.abs(self.values), initial=0.0)), 1e-300)
        if np.max(np.abs(mirrored - self.values), initial=0.0) > 1e-9 * scale:
            rule = "Hermitian" if self.kind == DIFFERENCE else "symmetric"
            raise HydroDataError(f"QTF ({self.source}): a {self.kind}-frequency QTF must be {rule} "
                                 f"in (omega_1, heading_1) <-> (omega_2, heading_2)")

    @property
    def n_bodies(self) -> int:
        return len(self.body_names)

    @property
    def n_dofs(self) -> int:
        return 6 * len(self.body_names)

    @property
    def dofs_present(self) -> np.ndarray:
        """(6B,) bool: DOFs for which the source gives any value (absent DOFs are zero)."""
        return np.any(self.available, axis=(0, 1, 2, 3))

    def mean_drift(self) -> "MeanDriftCoefficients":
        """Frequency diagonal ``Q-(w, w, b1, b2)`` of a difference QTF, as mean drift coefficients."""
        if self.kind != DIFFERENCE:
            raise HydroDataError(f"QTF ({self.source}): mean drift needs a difference-frequency QTF")
        index = np.arange(len(self.omega))
        return MeanDriftCoefficients(
            omega=self.omega.copy(), headings=self.headings.copy(),
            values=self.values[index, index].copy(), available=self.available[index, index].copy(),
            body_names=self.body_names, reference_points=self.reference_points.copy(),
            water_density=self.water_density, gravity=self.gravity, source=self.source,
            metadata={**self.metadata, "from": "difference QTF diagonal"})

    def interpolate(self, omega_1, omega_2, heading_1, heading_2) -> np.ndarray:
        """Q at arbitrary points, multilinear in (omega_1, omega_2, heading_1, heading_2).

        Real and imaginary parts are interpolated linearly along each axis between the grid's
        nodes (as OpenFAST HydroDyn does). Arguments broadcast together; headings [rad] are
        taken modulo 2 pi. A single-heading QTF serves only that heading (no extrapolation).

        Returns
        -------
        (..., 6B) complex [N/m^2, N/m].

        Raises
        ------
        HydroDataError
            naming the source file and the first pair (and headings) that the data do not cover:
            outside the frequency or heading range, or needing a node the source did not give
            (for the DOFs the source gives at all).
        """
        w1, w2, b1, b2 = np.broadcast_arrays(*(np.asarray(a, dtype=float)
                                              for a in (omega_1, omega_2, heading_1, heading_2)))
        b1 = _wrap_headings(b1, self.headings)
        b2 = _wrap_headings(b2, self.headings)
        tol_w = _GRID_RTOL * float(self.omega[-1])
        tol_b = 1e-6
        axes = [_axis_weights(w1, self.omega, tol_w), _axis_weights(w2, self.omega, tol_w),
                _axis_weights(b1, self.headings, tol_b), _axis_weights(b2, self.headings, tol_b)]
        inside = axes[0][3] & axes[1][3] & axes[2][3] & axes[3][3]
        if not np.all(inside):
            k = np.flatnonzero(~inside.ravel())[0]
            raise HydroDataError(
                f"{self.kind}-frequency QTF {self.source} does not cover "
                f"{_describe(w1.ravel()[k], w2.ravel()[k], b1.ravel()[k], b2.ravel()[k])}: it has "
                f"omega in [{self.omega[0]:.6g}, {self.omega[-1]:.6g}] rad/s and headings "
                f"{np.round(np.degrees(self.headings), 6).tolist()} deg")
        present = self.dofs_present
        result = np.zeros(w1.shape + (self.n_dofs,), dtype=complex)
        missing = np.zeros(w1.shape, dtype=bool)
        for corner in range(16):
            picks = [(corner >> axis) & 1 for axis in range(4)]
            index = []
            weight = np.ones(w1.shape)
            for axis, pick in enumerate(picks):
                lower, upper, fraction, _ = axes[axis]
                index.append(upper if pick else lower)
                weight = weight * (fraction if pick else 1.0 - fraction)
            used = weight > 0.0
            node_values = self.values[index[0], index[1], index[2], index[3]]
            node_available = self.available[index[0], index[1], index[2], index[3]]
            missing |= used & ~np.all(node_available | ~present, axis=-1)
            result += weight[..., None] * node_values
        if np.any(missing):
            k = np.flatnonzero(missing.ravel())[0]
            raise HydroDataError(
                f"{self.kind}-frequency QTF {self.source} is incomplete near "
                f"{_describe(w1.ravel()[k], w2.ravel()[k], b1.ravel()[k], b2.ravel()[k])}: a grid "
                f"node needed for the interpolation is missing from the file")
        return result

    def check_coverage(self, frequencies, directions) -> None:
        """Raise :class:`HydroDataError` unless every pair of the components is covered
        (frequencies [rad/s], directions [rad] of the sea's components)."""
        self.at_components(frequencies, directions)

    def at_components(self, frequencies, directions, dofs=None) -> np.ndarray:
        """Transfer matrix of a sea's components: ``Q(w_i, w_j, b_i, b_j)``, shape (n, n, 6B),
        or (n, n, len(dofs)) for the DOFs ``dofs`` only.

        ``frequencies`` (n,) [rad/s] and ``directions`` (n,) [rad] of the components (one
        direction per component; a scalar applies to all).
        """
        w = np.atleast_1d(np.asarray(frequencies, dtype=float))
        b = np.broadcast_to(np.asarray(directions, dtype=float), w.shape)
        dofs = np.arange(self.n_dofs) if dofs is None else np.atleast_1d(np.asarray(dofs, dtype=int))
        if w.size > 1 and np.all(b == b[0]):
            return self._unidirectional_at(w, float(b[0]), dofs)
        return self.interpolate(w[:, None], w[None, :], b[:, None], b[None, :])[:, :, dofs]

    def _unidirectional_at(self, w: np.ndarray, heading: float, dofs: np.ndarray) -> np.ndarray:
        """:meth:`at_components` for components of one direction: the same multilinear
        interpolation, as ``W Q_b W^T`` per DOF (``W`` (n, n_omega) the frequency weights,
        ``Q_b`` the QTF at the heading pair (b, b)): O(n^2) by matrix products instead of 16
        gathers of (n, n) points."""
        b = _wrap_headings(np.array([heading]), self.headings)
        lower, upper, fraction, inside = _axis_weights(w, self.omega, _GRID_RTOL * float(self.omega[-1]))
        h_lower, h_upper, h_fraction, h_inside = _axis_weights(b, self.headings, 1e-6)
        if not (np.all(inside) and h_inside[0]):
            k = int(np.flatnonzero(~inside)[0]) if not np.all(inside) else 0
            self.interpolate(w[k], w[k], heading, heading)      # raises, naming the pair
        rows = np.arange(len(w))
        weights = np.zeros((len(w), len(self.omega)))
        np.add.at(weights, (rows, lower), 1.0 - fraction)
        np.add.at(weights, (rows, upper), fraction)
        heading_weights = {}
        for pick_1 in (0, 1):
            for pick_2 in (0, 1):
                weight = ((h_fraction[0] if pick_1 else 1.0 - h_fraction[0])
                          * (h_fraction[0] if pick_2 else 1.0 - h_fraction[0]))
                if weight > 0.0:
                    key = (int(h_upper[0] if pick_1 else h_lower[0]), int(h_upper[0] if pick_2 else h_lower[0]))
                    heading_weights[key] = heading_weights.get(key, 0.0) + weight
        values = sum(weight * self.values[:, :, h, l, :][:, :, dofs] for (h, l), weight in heading_weights.items())
        absent = np.zeros(self.values.shape[:2], dtype=bool)
        present = self.dofs_present
        for (h, l) in heading_weights:
            absent |= ~np.all(self.available[:, :, h, l, :] | ~present, axis=-1)
        used = (weights > 0.0).astype(float)
        touches_hole = used @ absent.astype(float) @ used.T > 0.0
        if np.any(touches_hole):
            k_1, k_2 = np.argwhere(touches_hole)[0]
            self.interpolate(w[k_1], w[k_2], heading, heading)   # raises, naming the pair
        out = np.empty((len(w), len(w), len(dofs)), dtype=complex)
        for k in range(len(dofs)):
            out[:, :, k] = weights @ values[:, :, k] @ weights.T
        return out

    def moved_to(self, new_reference_points: np.ndarray) -> "QuadraticTransferFunction":
        """The QTF with moments about new reference points [m] (B, 3), global frame:
        ``M_Q = M_P - (Q - P) x F`` (the rigid-body transformation of the first order)."""
        new = np.asarray(new_reference_points, dtype=float).reshape(self.n_bodies, 3)
        values = _move_moments(self.values, self.reference_points, new)
        available = self.available.copy()
        for body in range(self.n_bodies):
            forces = available[..., 6 * body:6 * body + 3]
            if not np.allclose(new[body], self.reference_points[body]):
                moment = available[..., 6 * body + 3:6 * body + 6] & np.all(forces, axis=-1, keepdims=True)
                available[..., 6 * body + 3:6 * body + 6] = moment
        return replace(self, values=values, available=available, reference_points=new.copy())


@dataclass(frozen=True, eq=False)
class MeanDriftCoefficients:
    """Mean drift coefficients ``Q-(w, w, b1, b2)`` of ``B`` bodies.

    Attributes
    ----------
    omega : (n_omega,) float, ascending [rad/s].
    headings : (n_heading,) float, ascending [rad], where the waves travel to.
    values : (n_omega, n_heading, n_heading, 6B) complex
        ``values[i, h, l, k] = Q-(omega[i], omega[i], headings[h], headings[l])`` [N/m^2, N/m]:
        a regular wave of amplitude ``a`` and direction ``b`` has the mean force
        ``a^2 Re values[i, h, h, k]`` (real for equal headings); moments about
        ``reference_points``, global axes.
    available : (n_omega, n_heading, n_heading, 6B) bool, entries given by the source.
    body_names, reference_points, water_density, gravity, source, metadata :
        as :class:`QuadraticTransferFunction`.
    """

    omega: np.ndarray
    headings: np.ndarray
    values: np.ndarray
    available: np.ndarray
    body_names: tuple[str, ...]
    reference_points: np.ndarray
    water_density: float
    gravity: float
    source: str = ""
    metadata: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        nw, nh, n = len(self.omega), len(self.headings), 6 * len(self.body_names)
        shape = (nw, nh, nh, n)
        if np.shape(self.values) != shape or np.shape(self.available) != shape:
            raise HydroDataError(f"mean drift ({self.source}): values and available must have shape "
                                 f"{shape}, got {np.shape(self.values)}, {np.shape(self.available)}")
        if nw == 0 or nh == 0:
            raise HydroDataError(f"mean drift ({self.source}) has no frequency or no heading")
        if np.any(np.diff(self.omega) <= 0) or self.omega[0] <= 0:
            raise HydroDataError(f"mean drift ({self.source}): frequencies must be positive and ascending")
        if np.any(np.diff(self.headings) <= 0):
            raise HydroDataError(f"mean drift ({self.source}): headings must be strictly ascending")

    @property
    def n_dofs(self) -> int:
        return 6 * len(self.body_names)

    @property
    def dofs_present(self) -> np.ndarray:
        """(6B,) bool: DOFs for which the source gives any value (WAMIT ``.8``: 1, 2, 6 only)."""
        return np.any(self.available, axis=(0, 1, 2))

    def unidirectional(self) -> np.ndarray:
        """(n_omega, n_heading, 6B) float: ``Re Q-(w, w, b, b)``, the mean force per a^2."""
        index = np.arange(len(self.headings))
        return self.values[:, index, index, :].real.copy()

    def interpolate(self, omega, heading_1, heading_2=None) -> np.ndarray:
        """Coefficients at arbitrary (omega, heading_1, heading_2) [rad/s, rad], linear along
        each axis; ``heading_2`` defaults to ``heading_1``. Returns (..., 6B) complex.
        Raises :class:`HydroDataError` naming the source and the first point not covered."""
        if heading_2 is None:
            heading_2 = heading_1
        w, b1, b2 = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (omega, heading_1, heading_2)))
        b1 = _wrap_headings(b1, self.headings)
        b2 = _wrap_headings(b2, self.headings)
        axes = [_axis_weights(w, self.omega, _GRID_RTOL * float(self.omega[-1])),
                _axis_weights(b1, self.headings, 1e-6), _axis_weights(b2, self.headings, 1e-6)]
        inside = axes[0][3] & axes[1][3] & axes[2][3]
        if not np.all(inside):
            k = np.flatnonzero(~inside.ravel())[0]
            raise HydroDataError(
                f"mean drift coefficients {self.source} do not cover "
                f"{_describe(w.ravel()[k], None, b1.ravel()[k], b2.ravel()[k])}: they have omega in "
                f"[{self.omega[0]:.6g}, {self.omega[-1]:.6g}] rad/s and headings "
                f"{np.round(np.degrees(self.headings), 6).tolist()} deg")
        present = self.dofs_present
        result = np.zeros(w.shape + (self.n_dofs,), dtype=complex)
        missing = np.zeros(w.shape, dtype=bool)
        for corner in range(8):
            index = []
            weight = np.ones(w.shape)
            for axis in range(3):
                lower, upper, fraction, _ = axes[axis]
                pick = (corner >> axis) & 1
                index.append(upper if pick else lower)
                weight = weight * (fraction if pick else 1.0 - fraction)
            used = weight > 0.0
            missing |= used & ~np.all(self.available[index[0], index[1], index[2]] | ~present, axis=-1)
            result += weight[..., None] * self.values[index[0], index[1], index[2]]
        if np.any(missing):
            k = np.flatnonzero(missing.ravel())[0]
            raise HydroDataError(
                f"mean drift coefficients {self.source} are incomplete near "
                f"{_describe(w.ravel()[k], None, b1.ravel()[k], b2.ravel()[k])}")
        return result

    def moved_to(self, new_reference_points: np.ndarray) -> "MeanDriftCoefficients":
        """Coefficients with moments about new reference points [m] (B, 3). Needs the forces
        of each body (a momentum ``.8`` file has no heave force, so its roll and pitch moments
        cannot be moved vertically; those entries become unavailable)."""
        new = np.asarray(new_reference_points, dtype=float).reshape(len(self.body_names), 3)
        values = _move_moments(self.values, self.reference_points, new)
        available = self.available.copy()
        for body in range(len(self.body_names)):
            if not np.allclose(new[body], self.reference_points[body]):
                forces = np.all(available[..., 6 * body:6 * body + 3], axis=-1, keepdims=True)
                available[..., 6 * body + 3:6 * body + 6] &= forces
        return replace(self, values=values, available=available, reference_points=new.copy())


def qtf_from_entries(kind: str, omega_1, omega_2, heading_1, heading_2, dof, value, *,
                     n_bodies: int, reference_points=None, water_density: float, gravity: float,
                     source: str, metadata: dict | None = None) -> QuadraticTransferFunction:
    """Build a :class:`QuadraticTransferFunction` from a list of entries (one per file row).

    ``omega_1, omega_2`` [rad/s], ``heading_1, heading_2`` [rad], ``dof`` (0-based, < 6B) and
    dimensional ``value`` (complex, Flotilla's convention) are 1-D arrays of equal length. The
    grid is the union of both frequency columns (and of both heading columns). Entries the
    rows do not give are filled from the other triangle (``Q(w2, w1, b2, b1) = conj(Q(w1, w2,
    b1, b2))`` for the difference QTF, equal for the sum QTF). Where both triangles are given
    and disagree by more than 1e-4 of the largest value of that DOF, a warning names the file;
    the entry of the row whose ``omega_1 >= omega_2`` is kept.
    """
    if kind not in _KINDS:
        raise HydroDataError(f"{source}: QTF kind must be one of {_KINDS}, got {kind!r}")
    omega_1, omega_2, heading_1, heading_2 = (np.asarray(a, dtype=float).ravel()
                                              for a in (omega_1, omega_2, heading_1, heading_2))
    dof = np.asarray(dof, dtype=int).ravel()
    value = np.asarray(value, dtype=complex).ravel()
    if len(value) == 0:
        raise HydroDataError(f"QTF file {source} contains no entry")
    omega = merge_grid(np.concatenate([omega_1, omega_2]))
    headings = merge_grid(np.concatenate([heading_1, heading_2]), atol=1e-9)
    i1, i2 = grid_index(omega_1, omega), grid_index(omega_2, omega)
    h1, h2 = grid_index(heading_1, headings, atol=1e-9), grid_index(heading_2, headings, atol=1e-9)
    n = 6 * n_bodies
    if np.any(dof < 0) or np.any(dof >= n):
        raise HydroDataError(f"QTF file {source}: DOF index outside 1..{n}")
    shape = (len(omega), len(omega), len(headings), len(headings), n)
    values = np.zeros(shape, dtype=complex)
    given = np.zeros(shape, dtype=bool)
    # rows with omega_1 >= omega_2 written last so that they win where both triangles are given
    order = np.argsort(omega_1 >= omega_2, kind="stable")
    values[i1[order], i2[order], h1[order], h2[order], dof[order]] = value[order]
    given[i1, i2, h1, h2, dof] = True
    mirrored = np.transpose(values, (1, 0, 3, 2, 4))
    mirrored_given = np.transpose(given, (1, 0, 3, 2, 4))
    if kind == DIFFERENCE:
        mirrored = np.conj(mirrored)
    both = given & mirrored_given
    self_mirror = np.zeros(shape[:4], dtype=bool)      # (w, w, b, b) is its own mirror
    self_mirror[np.arange(len(omega))[:, None], np.arange(len(omega))[:, None],
                np.arange(len(headings))[None, :], np.arange(len(headings))[None, :]] = True
    both &= ~self_mirror[..., None]
    if np.any(both):
        scale = np.max(np.abs(values), axis=(0, 1, 2, 3))
        mismatch = np.abs(values - mirrored) > 1e-4 * np.maximum(scale, 1e-300)
        if np.any(both & mismatch):
            warnings.warn(f"QTF file {source}: both triangles are given and disagree "
                          f"(Q(w2, w1) != {'conj(Q(w1, w2))' if kind == DIFFERENCE else 'Q(w1, w2)'}); "
                          f"the rows with omega_1 >= omega_2 are kept", HydroDataWarning, stacklevel=3)
    fill = mirrored_given & ~given
    values[fill] = mirrored[fill]
    available = given | mirrored_given
    values, imaginary = _symmetrize(values, kind)
    metadata = dict(metadata or {})
    if kind == DIFFERENCE:
        metadata["diagonal_imaginary_fraction"] = imaginary
    points = np.zeros((n_bodies, 3)) if reference_points is None else \
        np.asarray(reference_points, dtype=float).reshape(n_bodies, 3)
    return QuadraticTransferFunction(
        kind=kind, omega=omega, headings=headings, values=values, available=available,
        body_names=tuple(str(b + 1) for b in range(n_bodies)), reference_points=points,
        water_density=float(water_density), gravity=float(gravity), source=str(source),
        metadata=metadata)


def _symmetrize(values: np.ndarray, kind: str) -> tuple[np.ndarray, float]:
    """Values made exactly Hermitian (difference) or symmetric (sum) under the exchange
    (omega_1, heading_1) <-> (omega_2, heading_2), keeping the triangle omega_1 > omega_2 (and,
    on the frequency diagonal, heading_1 >= heading_2). The difference QTF's diagonal at equal
    headings is a mean drift, real: its imaginary part (numerical noise of the source) is
    dropped and its largest size relative to the DOF's largest value returned."""
    n_omega, n_heading = values.shape[0], values.shape[2]
    mirror = np.transpose(values, (1, 0, 3, 2, 4))
    if kind == DIFFERENCE:
        mirror = np.conj(mirror)
    keep = np.zeros((n_omega, n_omega, n_heading, n_heading), dtype=bool)
    keep[np.tril_indices(n_omega, k=-1)] = True
    diagonal = np.arange(n_omega)
    keep[diagonal, diagonal] = np.tril(np.ones((n_heading, n_heading), dtype=bool))
    out = np.where(keep[..., None], values, mirror)
    imaginary = 0.0
    if kind == DIFFERENCE:
        heading = np.arange(n_heading)
        block = out[diagonal[:, None], diagonal[:, None], heading[None, :], heading[None, :]]
        scale = np.maximum(np.max(np.abs(values), axis=(0, 1, 2, 3)), 1e-300)
        imaginary = float(np.max(np.abs(block.imag) / scale, initial=0.0))
        out[diagonal[:, None], diagonal[:, None], heading[None, :], heading[None, :]] = block.real
    return out, imaginary


def mean_drift_from_entries(omega, heading_1, heading_2, dof, value, *, n_bodies: int,
                            reference_points=None, water_density: float, gravity: float,
                            source: str, metadata: dict | None = None) -> MeanDriftCoefficients:
    """Build :class:`MeanDriftCoefficients` from entries (one per file row): ``omega`` [rad/s],
    headings [rad], 0-based ``dof`` and dimensional complex ``value`` (Flotilla's convention).
    A heading pair given in one order only is completed by ``Q(b2, b1) = conj(Q(b1, b2))``."""
    omega_in, heading_1, heading_2 = (np.asarray(a, dtype=float).ravel() for a in (omega, heading_1, heading_2))
    dof = np.asarray(dof, dtype=int).ravel()
    value = np.asarray(value, dtype=complex).ravel()
    if len(value) == 0:
        raise HydroDataError(f"mean drift file {source} contains no entry")
    grid = merge_grid(omega_in)
    headings = merge_grid(np.concatenate([heading_1, heading_2]), atol=1e-9)
    i = grid_index(omega_in, grid)
    h1, h2 = grid_index(heading_1, headings, atol=1e-9), grid_index(heading_2, headings, atol=1e-9)
    n = 6 * n_bodies
    if np.any(dof < 0) or np.any(dof >= n):
        raise HydroDataError(f"mean drift file {source}: DOF index outside 1..{n}")
    shape = (len(grid), len(headings), len(headings), n)
    values = np.zeros(shape, dtype=complex)
    given = np.zeros(shape, dtype=bool)
    values[i, h1, h2, dof] = value
    given[i, h1, h2, dof] = True
    fill = np.transpose(given, (0, 2, 1, 3)) & ~given
    values[fill] = np.conj(np.transpose(values, (0, 2, 1, 3)))[fill]
    available = given | np.transpose(given, (0, 2, 1, 3))
    points = np.zeros((n_bodies, 3)) if reference_points is None else \
        np.asarray(reference_points, dtype=float).reshape(n_bodies, 3)
    return MeanDriftCoefficients(
        omega=grid, headings=headings, values=values, available=available,
        body_names=tuple(str(b + 1) for b in range(n_bodies)), reference_points=points,
        water_density=float(water_density), gravity=float(gravity), source=str(source),
        metadata=dict(metadata or {}))
