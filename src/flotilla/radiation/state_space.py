"""State-space realisation of the radiation kernels: the memory force without convolution.

The memory term of the Cummins equation, ``mu(t) = int_0^Tc K(tau) nu(t - tau) dtau`` (see
:mod:`flotilla.radiation.convolution`), is replaced by a linear system::

    z' = A_r z + B_r nu,      mu = C_r z       (no feed-through: D_r = 0)

with ``nu`` the 6B generalised velocities and ``mu`` the 6B memory forces.

Conventions
-----------
Frequency response (Flotilla's ``exp(-i omega t)`` phasors, ``flotilla.conventions``): for
``nu = Re(V exp(-i w t))`` the steady memory force is ``mu = Re(K_hat(w) V exp(-i w t))`` with::

    K_hat(w) = int_0^inf K(t) exp(+i w t) dt = B(w) - i w (A(w) - A_inf)
             = C_r (-i w I - A_r)^{-1} B_r

(so ``Re K_hat = B`` and ``Im K_hat = int K sin(w t) dt = -w (A - A_inf)``, the sign that
follows from Ogilvie's relations in :mod:`flotilla.radiation.retardation`; it is the complex
conjugate of the Laplace-domain ``K(i w) = B + i w (A - A_inf)`` of Perez & Fossen). The
Hermitian part ``(K_hat + K_hat^H) / 2`` is the same in both conventions, so passivity does not
depend on the choice.

Structure (why)
---------------
One small SISO block per significant kernel entry ``(k, j)``: input ``nu_j``, output added to
``mu_k``; each block is in real modal form (1 x 1 blocks for real poles, 2 x 2 rotation blocks
``[[s, -w], [w, s]]`` for a complex pair, input into the first state of the pair). Then

- ``A_r`` is block diagonal and stored flat (diagonal, partner index, coupling), so one
  derivative costs O(n_states) whatever the number of bodies;
- every entry gets its own order, and an entry that cannot be fitted is simply left out
  (``fallback``: the caller convolves it) without touching the others;
- ``B_r`` is a 0/1 selection: the states have the units of the driving displacement
  (m or rad, ``z ~ nu x time constant``), which suits an integrator's absolute tolerances; the
  residues sit in ``C_r``.
- Reciprocity: the realised kernel is symmetric, ``K_fit_kj = K_fit_jk`` (one fit of the
  symmetric part ``(K_kj + K_jk) / 2`` is used for both entries). This is what makes the
  Hermitian part of ``K_hat`` equal to the real symmetric ``B_fit(w)``, so that passivity is
  the positive semi-definiteness of ``B_fit(w)`` for all ``w``; an asymmetric realisation has
  an imaginary antisymmetric Hermitian part ``~ (K_kj(0) - K_jk(0)) / w`` that makes it
  non-passive at high frequency. A pair whose two entries differ by more than the target (BEM
  data violating reciprocity, e.g. the WAMIT RM3 couplings) cannot be met by a passive model
  and is left to convolution (both entries).

Bodies without hydrodynamic interaction (a kernel with no entry between two bodies) are
fitted body by body, 6 x 6 blocks put together (:func:`_fit_bodies`): the result is the same
as the whole-matrix fit would be (every entry, its passivity and its fallback belong to one
body), identical bodies are fitted once, and a grid of 32 equal modules costs one 6-DOF fit
(the whole 96 x 96 matrix of 16 such modules took 348 s and 9.2 GB).

A common-denominator MIMO realisation (one set of poles per column, as in the SS_Fitting
files of OpenFAST) would save some states but couples the accuracy of unrelated entries and
makes the per-entry fallback impossible.

Fitting (per symmetric pair or diagonal entry)
----------------------------------------------
1. Poles: Kung's SVD / eigensystem realisation (ERA) of the Hankel matrix of the kernel
   sampled at ``dt_s = pi / (3 w_band)`` (the kernel of :func:`retardation_functions` is
   band-limited to the database's highest frequency ``w_band``; Nyquist at 3 ``w_band``), one
   SVD for all orders. Discrete poles ``z`` map exactly to ``p = log(z) / dt_s`` (impulse-
   response sampling, no hold); unstable poles are reflected (``Re p -> -|Re p|``), and every
   pole gets a decay of at least ``0.2 / Tc`` (time constant at most 5 Tc).
2. Residues: linear least squares on blocks of rows, each normalised by its own peak:
   the kernel on ``[0, Tc]`` (at ``dt_s``); ``B(w)`` and ``A(w) - A_inf`` at the reference
   frequencies and, up to ``3 w_band``, above them (where the kernel's transform is ~0:
   without these rows the fitted damping out of the band is a free extrapolation and is
   rarely passive); ``B(0) = int K dt``; ``K'(0)`` from the samples (0 for a cosine transform
   of B; it sets the sign of ``B_fit ~ -K'(0) / w^2`` at high frequency).
   The reference B and A are those *rebuilt from the kernel* by Ogilvie's relations on
   ``[0, Tc]`` (:func:`retardation.damping_from_kernel`, :func:`retardation.added_mass_from_kernel`),
   that is exactly what the convolution fallback reproduces. (When the database curves are
   passed, the errors against them are
   reported as well: they include the truncation of the kernel at ``w_max`` and at ``Tc``,
   which no fit of the kernel can remove.)
3. Order: raised from 2 to ``max_order`` until the three errors (max over the grid, relative to
   the peak) are all within half the ``tolerance`` (room for the passivity step), else the
   best fit within ``tolerance`` is taken. When the ERA poles do not reach it, the poles are
   refined by variable projection (Golub-Pereyra, Kaufman's Jacobian; Levenberg-Marquardt on
   the same normalised rows, stability kept by the parametrisation ``Re p = -(d0 + exp(theta))``)
   followed by a few Lawson (IRLS) reweightings towards the min-max error.
4. Higher orders (entries within one body only): when ERA's best fit is still outside the
   tolerance, the poles come from relaxed vector fitting (Gustavsen & Semlyen 1999, Gustavsen
   2006) of ``K_hat(w)`` (the kernel's transform on a grid 4 times denser than the reference
   frequencies, up to ``3 w_band``), 6 to 30 starting pairs plus 4 real poles, up to
   ``vector_fit_order`` states (stopping when two orders in a row gain less than 10 %); the
   residues by the same least squares; poles decay no faster than ``w_band`` (faster ones are
   not determined by the data and make the states stiff). An entry still outside the target
   is a fallback. (Couplings between bodies do not get these orders: the
   passivity step gives them up anyway, see below, and they would only cost fit time.)

Significance: entry (k, j) is dropped when its peak is below ``significance`` x
``sqrt(peak_kk peak_jj)`` (as :func:`retardation.significant_entries`), and every entry of a DOF
whose own kernel is below ``1e-6`` of the largest diagonal peak of the same kind (translation /
rotation) - BEM noise on a DOF without radiation, such as the yaw of an axisymmetric body.

Passivity enforcement
---------------------
``H(w) = S B_fit(w) S`` with ``S = diag(1 / sqrt(peak K_kk))`` (the unit-consistent scaling of
the significance test; congruence keeps the sign of the eigenvalues) is checked on a working
grid ``0 .. 100 w_band`` refined around every pole (``Im p +- 3 |Re p|``), and at ``w -> inf``,
where ``B_fit ~ -K_fit'(0) / w^2`` (so ``-K_fit'(0)`` must be PSD); once passive there, a grid
of ~58 000 frequencies up to ``1000 w_band`` is searched and the local minima still negative
join the working grid (repeated up to 6 times). Violations are removed by residue
perturbation (Gustavsen & Semlyen 2001): the eigenvalues below a small positive margin are
linearised in the coefficients of ``C_r`` (``d lambda = v^T dH v``), and the smallest change of
the fit, in the norm of the normalised least-squares rows (so that the accuracy degrades as
little as possible: every sample counts, so the 2-norm bounds the max error), that lifts them
above a small margin (``1e-7`` of the largest eigenvalue, decaying as ``1 / w^2`` above the
band) is the least-distance problem solved with NNLS (Lawson & Hanson); repeated until
passive. Poles are not moved, nothing is scaled and no feed-through is added (``D_r = 0``).
Where the data are not passive themselves (BEM irregular frequencies, asymmetric couplings
made symmetric) the fit has to leave them: the damping error counts only what exceeds the
reference's own negative part (``reference_passivity_gap``); entries whose errors then
exceed ``tolerance * (1 + passivity_slack)`` become fallbacks (default slack 0), and the
enforcement is redone, from the unconstrained fits, on the remaining entries. Of the entries
beyond the target only one class is given up per round, in this order: couplings between
bodies, couplings within a body, diagonal entries (so that a body's own block, passive on
its own as for a single body, is not lost to its couplings with the others).

Multi-body interaction: the scaled damping matrix of interacting bodies is nearly singular
(triple cuboid: smallest eigenvalue 1e-4 of the largest in the band), so entry-wise errors of
1 % of each entry's peak make it indefinite by up to 18 % of its largest eigenvalue, and the
residue perturbation that removes this moves most coupling fits beyond the target: those
couplings stay convolved (docs/theory.md).

Cache: a fit is pickled under ``state_space/`` of the cache root (``flotilla.cache``:
``$FLOTILLA_CACHE`` or ``~/.cache/flotilla``), named by a hash of this module's source and of all inputs and options.

References: Kung (1978); Juang & Pappa (1985) ERA; Kristiansen, Egeland & Perez (2005);
Perez & Fossen (2008); Golub & Pereyra (1973); Gustavsen & Semlyen (2001).
"""

from __future__ import annotations

import ctypes
import hashlib
import logging
import os
import pathlib
import pickle
import time as _time
from contextlib import contextmanager
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np
from scipy import optimize

log = logging.getLogger(__name__)

_NYQUIST_FACTOR = 3.0      # ERA sampling: Nyquist frequency = this x the band edge
_VF_PAIRS = (6, 10, 14, 18, 22, 26, 30)   # vector fitting: complex pole pairs tried, in order
_VF_REAL = 4                              # and real poles


@contextmanager
def _single_threaded_blas():
    """Run the fit with one BLAS thread (restored afterwards).

    Every matrix here is small (at most a few hundred rows); with OpenBLAS' default of one
    thread per core, such calls are slower, and on a loaded machine the spinning threads make
    them 10 to 100 times slower (measured: 1 s against 30 s for the cuboid). Best effort:
    the OpenBLAS libraries loaded by numpy and scipy are found in ``/proc/self/maps`` (Linux);
    elsewhere nothing is changed.
    """
    changed = []
    try:
        try:
            with open("/proc/self/maps") as maps:
                paths = {line.split()[-1] for line in maps if "openblas" in line.lower()}
        except OSError:
            paths = set()
        for path in sorted(paths):
            try:
                lib = ctypes.CDLL(path)
            except OSError:
                continue
            for prefix in ("scipy_openblas", "openblas"):
                for suffix in ("64_", ""):
                    get = getattr(lib, f"{prefix}_get_num_threads{suffix}", None)
                    put = getattr(lib, f"{prefix}_set_num_threads{suffix}", None)
                    if get is None or put is None:
                        continue
                    get.restype = ctypes.c_int
                    previous = int(get())
                    put(ctypes.c_int(1))
                    changed.append((put, previous))
                    break
                else:
                    continue
                break
    except Exception:                                   # never let this break a fit
        pass
    try:
        yield
    finally:
        for put, previous in changed:
            put(ctypes.c_int(previous))

__all__ = ["RadiationStateSpace", "fit_radiation", "frequency_response", "impulse_response",
           "derivative", "output", "passivity_violation"]


# ---------------------------------------------------------------------------------------------
# The realisation
# ---------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class RadiationStateSpace:
    """A block-diagonal realisation of the n x n radiation kernels (``n = 6 B``).

    Attributes
    ----------
    A : (n_states, n_states) block-diagonal state matrix (1 x 1 and 2 x 2 real blocks) [1/s].
    B : (n_states, n) input matrix (0/1: each state is driven by one velocity).
    C : (n, n_states) output matrix [SI kernel units, e.g. N/m/s for surge-surge].
    orders : (n, n) int, states used for entry (k, j) (0 if dropped or fallback).
    errors : (n, n) max |K_fit - K| / max |K| over [0, Tc] per entry (NaN if dropped; for a
        fallback, the best error reached).
    damping_errors, added_mass_errors : (n, n) max |B_fit - B_ref| / max |B_ref| and
        max |A_fit - A_ref| / max |A_ref - A_inf| over the reference frequencies, with the
        references rebuilt from the kernel by Ogilvie's relations. The damping error counts
        only what exceeds, frequency by frequency, the reference's own distance from
        passivity (``reference_passivity_gap``): the raw error is at most the sum.
    reference_passivity_gap : (n, n) max over w of the entry of the negative part of the
        (scaled, symmetric) damping matrix rebuilt from the kernel, relative to max |B_ref|:
        how far the data themselves are from passive (BEM irregular frequencies, noise).
    database_damping_errors, database_added_mass_errors : (n, n) the same against the database
        curves when they were given (NaN otherwise).
    fallback : (n, n) bool, significant entries left to convolution.
    dropped : (n, n) bool, insignificant entries (not realised, not convolved).
    asymmetry : (n, n) ``max |K_kj - K_jk| / 2 / max |K_kj|``: the realised kernel is the
        symmetric part, so the error against the original entry is at most
        ``errors + asymmetry`` (time domain).
    scale : (n,) peak of each diagonal kernel entry (scaling of the passivity test).
    passivity : relative passivity violation of the final system (see
        :func:`passivity_violation`; >= 0 means passive on the enforcement grid).
    passivity_enforced : whether the residues had to be perturbed.
    omega : (n_w,) reference frequencies [rad/s]; bandwidth : ``w_band`` [rad/s];
    cutoff_time : Tc of the fitted kernel [s].

    Flat form of ``A`` (used by :func:`derivative`, O(n_states)): ``state_diagonal``,
    ``state_partner`` (the other state of a 2 x 2 block, itself for a 1 x 1 block),
    ``state_coupling`` (``A[s, partner]``), ``state_input`` (j of the driving velocity),
    ``state_gain`` (``B[s, j]``), ``state_output`` (k of the force), ``state_c`` (``C[k, s]``),
    ``state_pole`` (complex pole, upper half plane for a pair) and ``state_kind``
    (0 real pole, 1 cosine state, 2 sine state of a pair).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    orders: np.ndarray
    errors: np.ndarray
    fallback: np.ndarray
    dropped: np.ndarray
    damping_errors: np.ndarray
    added_mass_errors: np.ndarray
    database_damping_errors: np.ndarray
    database_added_mass_errors: np.ndarray
    asymmetry: np.ndarray
    reference_passivity_gap: np.ndarray
    scale: np.ndarray
    passivity: float
    passivity_enforced: bool
    omega: np.ndarray
    bandwidth: float
    cutoff_time: float
    state_diagonal: np.ndarray
    state_partner: np.ndarray
    state_coupling: np.ndarray
    state_input: np.ndarray
    state_gain: np.ndarray
    state_output: np.ndarray
    state_c: np.ndarray
    state_pole: np.ndarray
    state_kind: np.ndarray

    @property
    def n_states(self) -> int:
        return int(self.A.shape[0])

    @property
    def n(self) -> int:
        return int(self.B.shape[1])

    @property
    def fallback_entries(self) -> list[tuple[int, int]]:
        """Entries (k, j) to be handled by convolution."""
        return [(int(k), int(j)) for k, j in zip(*np.nonzero(self.fallback))]

    @property
    def realised(self) -> np.ndarray:
        """(n, n) bool, entries carried by the state-space system."""
        return self.orders > 0

    def derivative(self, z: np.ndarray, nu: np.ndarray) -> np.ndarray:
        """``z' = A z + B nu`` in O(n_states)."""
        return (self.state_diagonal * z + self.state_coupling * z[self.state_partner]
                + self.state_gain * nu[self.state_input])

    def output(self, z: np.ndarray) -> np.ndarray:
        """``mu = C z`` (n,)."""
        return np.bincount(self.state_output, weights=self.state_c * z, minlength=self.n)


def derivative(system: RadiationStateSpace, z: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """State derivative ``z' = A_r z + B_r nu`` (n_states,), O(n_states)."""
    return system.derivative(z, nu)


def output(system: RadiationStateSpace, z: np.ndarray) -> np.ndarray:
    """Memory force ``mu = C_r z`` (n,)."""
    return system.output(z)


def _state_transfer(pole: np.ndarray, kind: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """(n_w, n_states) frequency response of every state to its unit input (Flotilla sign)."""
    E = -1.0 / (pole[None, :] + 1j * omega[:, None])
    Ec = -1.0 / (np.conj(pole)[None, :] + 1j * omega[:, None])
    return np.where(kind == 0, E, np.where(kind == 1, 0.5 * (E + Ec), (E - Ec) / 2j))


def _state_impulse(pole: np.ndarray, kind: np.ndarray, t: np.ndarray) -> np.ndarray:
    e = np.exp(np.outer(t, pole))
    return np.where(kind == 2, e.imag, e.real)


def _accumulate(system: RadiationStateSpace, per_state: np.ndarray) -> np.ndarray:
    n = system.n
    out = np.zeros((per_state.shape[0], n * n), dtype=per_state.dtype)
    index = system.state_output * n + system.state_input
    weighted = per_state * system.state_c[None, :]
    for col in np.unique(index):
        out[:, col] = weighted[:, index == col].sum(axis=1)
    return out.reshape(per_state.shape[0], n, n)


def frequency_response(system: RadiationStateSpace, omega: np.ndarray) -> np.ndarray:
    """(n_w, n, n) complex ``K_hat(w) = C_r (-i w I - A_r)^{-1} B_r = B_fit - i w (A_fit - A_inf)``."""
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    if system.n_states == 0:
        return np.zeros((len(omega), system.n, system.n), dtype=complex)
    return _accumulate(system, _state_transfer(system.state_pole, system.state_kind, omega))


def impulse_response(system: RadiationStateSpace, t: np.ndarray) -> np.ndarray:
    """(n_t, n, n) fitted kernel ``K_fit(t) = C_r exp(A_r t) B_r``."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    if system.n_states == 0:
        return np.zeros((len(t), system.n, system.n))
    return _accumulate(system, _state_impulse(system.state_pole, system.state_kind, t))


def _hermitian_scaled(K_hat: np.ndarray, scale: np.ndarray) -> np.ndarray:
    s = np.where(scale > 0, 1.0 / np.sqrt(np.where(scale > 0, scale, 1.0)), 0.0)
    H = 0.5 * (K_hat + np.conj(np.swapaxes(K_hat, -1, -2)))
    return H * s[None, :, None] * s[None, None, :]


def passivity_violation(system: RadiationStateSpace, omega: np.ndarray,
                        scale: np.ndarray | None = None) -> float:
    """Relative passivity violation on the grid ``omega``.

    ``min_w lambda_min(H(w)) / max_w lambda_max(H(w))`` with ``H = S (K_hat + K_hat^H) / 2 S``,
    ``S = diag(1 / sqrt(scale))`` (default: the system's diagonal kernel peaks, so translations
    and rotations weigh alike; without the scaling the rotational entries, 1e4 times larger in
    SI, would hide every translational violation). A value >= 0 means passive on the grid;
    -1e-3 means the most negative eigenvalue is 0.1 % of the largest.
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    scale = system.scale if scale is None else np.asarray(scale, dtype=float)
    H = _hermitian_scaled(frequency_response(system, omega), scale)
    active = scale > 0
    H = H[:, active][:, :, active]
    if H.shape[-1] == 0:
        return 0.0
    ev = np.linalg.eigvalsh(H)
    top = ev.max()
    if top <= 0:
        return float(ev.min()) if ev.min() < 0 else 0.0
    return float(ev.min() / top)


# ---------------------------------------------------------------------------------------------
# Fitting of one (symmetric) entry
# ---------------------------------------------------------------------------------------------

class _Target:
    """One fit: a diagonal entry or a symmetric pair, with its normalised least-squares rows."""

    def __init__(self, members, kernel, t, q, omega, n_ref, cos_w, sin_w, trap, min_decay,
                 bandwidth):
        self.members = members                       # [(k, j)] or [(k, j), (j, k)]
        self.k_full = kernel                         # (n_t,) target kernel (symmetric part)
        self.t_full = t
        self.q = q
        self.tt = t[::q]
        self.omega = omega
        self.min_decay = min_decay
        self.peak = max(np.abs(kernel).max(), 1e-300)
        self.B_ref = cos_w @ (trap * kernel)         # int K cos
        self.S_ref = sin_w @ (trap * kernel)         # int K sin = -w (A - A_inf)
        self.B0 = float(trap @ kernel)               # B(0) = int K dt
        self.n_ref = n_ref = int(n_ref)             # omega[:n_ref]: the reference frequencies
        self.pB = max(np.abs(self.B_ref[:n_ref]).max(), 1e-300)
        self.pA = max(np.abs(self.S_ref[:n_ref] / omega[:n_ref]).max(), 1e-300)
        nt, nw = len(self.tt), len(omega)
        self.wt = 1.0 / (self.peak * np.sqrt(nt))
        self.wb = 1.0 / (self.pB * np.sqrt(nw))
        self.wa = 1.0 / (self.pA * np.sqrt(nw))
        self.w0 = 1.0 / self.pB
        # K'(0) from the samples (0 for the cosine transform of B, to O(dt^2)): without this
        # row the fit's damping at high frequency, B_fit ~ -K_fit'(0) / w^2, has any sign
        self.ws = 3.0 / (self.peak * bandwidth)
        self.bandwidth = bandwidth
        dt = t[1] - t[0]
        slope0 = (-3.0 * kernel[0] + 4.0 * kernel[1] - kernel[2]) / (2.0 * dt)
        self.y = np.concatenate([kernel[::q] * self.wt, self.B_ref * self.wb,
                                 self.S_ref / omega * self.wa, [self.B0 * self.w0],
                                 [slope0 * self.ws]])

    # basis ---------------------------------------------------------------------------------
    def design(self, pr, pc, t=None, omega=None, weighted=True):
        """Rows [K(t); B(w); A(w) - A_inf; B(0); K'(0)] of the real basis of the poles."""
        t = self.tt if t is None else t
        omega = self.omega if omega is None else omega
        cols_t = [np.exp(np.outer(t, pr))]
        w_all = np.concatenate([omega, [0.0]])
        E = -1.0 / (pr[None, :] + 1j * w_all[:, None])
        cols_f = [E]
        if len(pc):
            e = np.exp(np.outer(t, pc))
            cols_t += [e.real, e.imag]
            E = -1.0 / (pc[None, :] + 1j * w_all[:, None])
            Ec = -1.0 / (np.conj(pc)[None, :] + 1j * w_all[:, None])
            cols_f += [0.5 * (E + Ec), (E - Ec) / 2j]
        Mt = np.concatenate(cols_t, axis=1)
        Mf = np.concatenate(cols_f, axis=1)
        if not weighted:
            return Mt, Mf[:-1]
        nw = len(omega)
        slope = np.concatenate([pr, pc.real, pc.imag])[None, :]
        return np.concatenate([Mt * self.wt, Mf[:nw].real * self.wb,
                               Mf[:nw].imag / omega[:, None] * self.wa,
                               Mf[nw:].real * self.w0, slope * self.ws])

    def metric(self, pr, pc):
        """Gram matrix of the accuracy rows for a change of the coefficients (passivity step).

        Every sample counts fully (no 1/sqrt(n) averaging): the 2-norm of the normalised
        changes bounds their maximum, the error measure of the target. Rows: the kernel at full
        resolution (the decimated rows do not see changes above their Nyquist frequency), B
        and A on the fitting grid, B(0) and K'(0).
        """
        Mt, _ = self.design(pr, pc, t=self.t_full, weighted=False)
        _, Mf = self.design(pr, pc, t=self.tt[:1], weighted=False)
        M = self.design(pr, pc)
        rows = [Mt / self.peak, Mf.real / self.pB, Mf.imag / self.omega[:, None] / self.pA,
                M[-2:] / np.array([self.w0 * self.pB, 1.0])[:, None]]
        G = np.concatenate(rows)
        return G.T @ G

    def jacobian_columns(self, pr, pc, c):
        """d(rows)/d(theta) . c for every pole parameter (Kaufman's variable projection)."""
        t, omega = self.tt, self.omega
        nr, nc = len(pr), len(pc)
        w_all = np.concatenate([omega, [0.0]])
        nw = len(omega)
        cols, cols_w = [], []
        # real poles: p = -(d0 + exp(theta)), dp/dtheta = p + d0
        for i, p in enumerate(pr):
            dp = p + self.min_decay
            ft = c[i] * t * np.exp(p * t) * dp
            ff = c[i] / (p + 1j * w_all) ** 2 * dp
            cols.append(self._rows(ft, ff, c[i] * dp, nw))
        # pairs: decay parameters first, then the frequencies (the order of x)
        for i, p in enumerate(pc):
            a, b = c[nr + i], c[nr + nc + i]
            g = a - 1j * b
            tp = t * np.exp(p * t)
            Ep = 1.0 / (p + 1j * w_all) ** 2
            Epc = 1.0 / (np.conj(p) + 1j * w_all) ** 2
            ds = p.real + self.min_decay            # d sigma / d theta
            ft = (g * tp).real * ds
            ff = 0.5 * (g * Ep + np.conj(g) * Epc) * ds
            cols.append(self._rows(ft, ff, a * ds, nw))
            ft = -(g * tp).imag
            ff = 0.5 * (1j * g * Ep - 1j * np.conj(g) * Epc)
            cols_w.append(self._rows(ft, ff, b, nw))
        return np.stack(cols + cols_w, axis=1)

    def _rows(self, ft, ff, fs, nw):
        return np.concatenate([ft * self.wt, ff[:nw].real * self.wb,
                               ff[:nw].imag / self.omega * self.wa, ff[nw:].real * self.w0,
                               [fs * self.ws]])

    # solving -------------------------------------------------------------------------------
    def solve(self, pr, pc, row_weights=None):
        M = self.design(pr, pc)
        y = self.y
        if row_weights is not None:
            M = M * row_weights[:, None]
            y = y * row_weights
        norms = np.linalg.norm(M, axis=0)
        norms[norms == 0] = 1.0
        c, *_ = np.linalg.lstsq(M / norms, y, rcond=None)
        return c / norms

    def errors(self, pr, pc, c, refs, full=False):
        """Per member: (time, damping, added-mass) max errors relative to each member's peaks."""
        t = self.t_full if full else self.tt
        Mt, Mf = self.design(pr, pc, t=t, weighted=False)
        kt, F = Mt @ c, (Mf @ c)[:self.n_ref]
        out = []
        for ref in refs:
            kref = ref["kernel"] if full else ref["kernel"][::self.q]
            et = np.abs(kt - kref).max() / ref["peak"]
            eb = np.max(np.abs(F.real - ref["B"]) - ref["allow"]) / ref["pB"]
            ea = np.abs((F.imag - ref["S"]) / self.omega[:self.n_ref]).max() / ref["pA"]
            out.append((et, eb, ea))
        return np.array(out)

    def irls(self, pr, pc, c, refs, iterations=6):
        """Lawson's reweighting towards the min-max error; keeps the best of the iterates."""
        M = self.design(pr, pc)
        best_c, best_e = c, self.errors(pr, pc, c, refs).max()
        weights = np.ones(len(self.y))
        for _ in range(iterations):
            r = np.abs(M @ c - self.y)
            weights = weights * (r / max(r.max(), 1e-300) + 1e-3)
            weights /= weights.max()
            c = self.solve(pr, pc, np.sqrt(weights))
            e = self.errors(pr, pc, c, refs).max()
            if e < best_e:
                best_c, best_e = c, e
        return best_c

    def varpro(self, pr, pc, max_iterations=40):
        """Variable-projection refinement of the poles (stable by parametrisation)."""
        d0 = self.min_decay
        nr, nc = len(pr), len(pc)
        x0 = np.concatenate([np.log(np.maximum(-pr - d0, 1e-12)),
                             np.log(np.maximum(-pc.real - d0, 1e-12)), pc.imag])

        def unpack(x):
            a = -(d0 + np.exp(np.clip(x[:nr], -60, 30)))
            b = -(d0 + np.exp(np.clip(x[nr:nr + nc], -60, 30))) + 1j * x[nr + nc:]
            return a, b

        cache = {}

        def solve_at(x):
            key = x.tobytes()
            if key not in cache:
                a, b = unpack(x)
                M = self.design(a, b)
                Q, R = np.linalg.qr(M)
                c = np.linalg.lstsq(R, Q.T @ self.y, rcond=None)[0]
                cache.clear()
                cache[key] = (a, b, M, Q, c)
            return cache[key]

        def fun(x):
            a, b, M, Q, c = solve_at(x)
            return M @ c - self.y

        def jac(x):
            a, b, M, Q, c = solve_at(x)
            D = self.jacobian_columns(a, b, c)
            return D - Q @ (Q.T @ D)

        try:
            sol = optimize.least_squares(fun, x0, jac=jac, method="lm",
                                         max_nfev=max_iterations * 2, xtol=1e-10, ftol=1e-10)
            x = sol.x
        except (np.linalg.LinAlgError, ValueError):
            x = x0
        a, b = unpack(x)
        b = np.where(b.imag < 0, np.conj(b), b)
        return a, b


def _era(h: np.ndarray, rows: int):
    """Kung's SVD of the Hankel matrix of the samples h (one SVD for every order)."""
    cols = len(h) - rows - 1
    H0 = np.lib.stride_tricks.sliding_window_view(h[:-1], cols)[:rows]
    H1 = np.lib.stride_tricks.sliding_window_view(h[1:], cols)[:rows]
    U, s, Vt = np.linalg.svd(H0, full_matrices=False)
    return U, s, Vt, H1


def _era_poles(svd, order: int, dt: float, min_decay: float):
    """Continuous stable poles of the order-``order`` ERA model: (real, complex upper half)."""
    U, s, Vt, H1 = svd
    order = min(order, int(np.sum(s > s[0] * 1e-13)))
    if order < 1:
        return np.zeros(0), np.zeros(0, complex)
    sq = 1.0 / np.sqrt(s[:order])
    Ad = (sq[:, None] * (U[:, :order].T @ H1 @ Vt[:order].T)) * sq[None, :]
    z = np.linalg.eigvals(Ad)
    z = z[np.abs(z) > 1e-12]
    # a real negative z is a pole at the Nyquist frequency without its conjugate: drop it
    z = z[~((np.abs(z.imag) <= 1e-12 * np.abs(z)) & (z.real < 0))]
    p = np.log(z.astype(complex)) / dt
    p = np.minimum(-np.abs(p.real), -min_decay) + 1j * p.imag
    is_real = np.abs(p.imag) <= 1e-9 * np.maximum(np.abs(p), 1e-30)
    return p[is_real].real.copy(), p[~is_real & (p.imag > 0)].copy()


def _vector_fit_poles(s: np.ndarray, h: np.ndarray, n_pairs: int, n_real: int, bandwidth: float,
                      min_decay: float, iterations: int = 8):
    """Poles of a strictly proper rational fit of ``h(s)`` by relaxed vector fitting
    (Gustavsen & Semlyen 1999, Gustavsen 2006), ``s = -i w``.

    Starting poles: ``n_pairs`` lightly damped pairs spread over ``(0, 3 w_band]`` and
    ``n_real`` real poles log-spaced over ``[1e-3, 1] w_band`` (the slow non-oscillating part
    of a kernel whose damping starts linearly from zero). Unstable poles are reflected and every
    pole decays at a rate between ``min_decay`` and ``w_band``. Returns (real poles, complex
    poles in the upper half).
    """
    beta = np.linspace(3.0 * bandwidth / n_pairs, 3.0 * bandwidth, n_pairs)
    pc = -beta / 50.0 + 1j * beta
    pr = -np.geomspace(1e-3, 1.0, n_real) * bandwidth if n_real else np.zeros(0)
    weight = 1.0 / max(np.abs(h).max(), 1e-300)
    hw = h * weight
    n_w = len(s)
    for _ in range(iterations):
        nr, nc = len(pr), len(pc)
        E = 1.0 / (s[:, None] - pc[None, :])
        Ec = 1.0 / (s[:, None] - np.conj(pc)[None, :])
        Phi = np.concatenate([1.0 / (s[:, None] - pr[None, :]), E + Ec, 1j * (E - Ec)], axis=1)
        N = Phi.shape[1]
        M = np.concatenate([Phi, -hw[:, None] * Phi, -hw[:, None]], axis=1)
        M = np.concatenate([M.real, M.imag])
        # relaxation (Gustavsen 2006): sigma = d + sum c_n phi_n with the sum of Re sigma fixed
        relax = np.concatenate([np.zeros(N), Phi.real.sum(axis=0), [n_w]])
        scale = np.linalg.norm(hw) / n_w
        M = np.concatenate([M, scale * relax[None, :]])
        rhs = np.zeros(len(M))
        rhs[-1] = scale * n_w
        norms = np.linalg.norm(M, axis=0)
        norms[norms == 0] = 1.0
        x = np.linalg.lstsq(M / norms, rhs, rcond=None)[0] / norms
        sigma, d = x[N:2 * N], x[2 * N]
        if abs(d) < 1e-8:
            d = 1e-8 if d >= 0 else -1e-8
        # zeros of sigma: eigenvalues of A - b sigma^T / d for the real realisation of the basis
        A = np.zeros((N, N))
        b = np.zeros(N)
        A[np.arange(nr), np.arange(nr)] = pr
        b[:nr] = 1.0
        for i, p in enumerate(pc):
            i1, i2 = nr + i, nr + nc + i
            A[i1, i1] = A[i2, i2] = p.real
            A[i1, i2], A[i2, i1] = p.imag, -p.imag
            b[i1] = 2.0
        z = np.linalg.eigvals(A - np.outer(b, sigma) / d)
        # stable, and no faster than the band: a decay rate far above the data's frequencies is
        # not determined by them and makes the states stiff for the explicit integrators
        z = np.clip(-np.abs(z.real), -bandwidth, -min_decay) + 1j * z.imag
        is_real = np.abs(z.imag) <= 1e-9 * np.maximum(np.abs(z), 1e-30)
        pr, pc = z[is_real].real.copy(), z[~is_real & (z.imag > 0)].copy()
    return pr, pc


def _fit_target(target: _Target, refs, svd, dt_s, tolerance, max_order, goal, vf=None,
                vf_order=0):
    """Lowest order whose errors are within ``goal`` (< tolerance, headroom for the passivity
    enforcement); else the best fit if it is within ``tolerance``. Returns (fit, ok).

    Orders 2 to ``max_order`` take ERA's poles; then, with ``vf = (s, K_hat(s))``, orders up to
    ``vf_order`` take vector fitting's."""
    tried = []

    def finish(rec, limit):
        rec["errors"] = target.errors(rec["pr"], rec["pc"], rec["c"], refs, full=True)
        return rec["errors"].max() <= limit

    for order in range(2, max_order + 1):
        pr, pc = _era_poles(svd, order, dt_s, target.min_decay)
        if len(pr) + 2 * len(pc) == 0:
            continue
        c = target.solve(pr, pc)
        rec = dict(pr=pr, pc=pc, c=c, score=target.errors(pr, pc, c, refs).max())
        tried.append(rec)
        if rec["score"] <= goal and finish(rec, goal):
            return rec, True
    if not tried:
        raise ValueError("no pole found for a radiation kernel entry")
    # refinement (variable projection + IRLS) of the most promising ERA orders: the lowest ones
    # within 4x the goal, then the best one and the largest one
    near = [r for r in tried if r["score"] <= 4 * goal][:3]
    candidates = near + sorted(tried, key=lambda r: r["score"])[:1] + tried[-1:]
    seen = set()
    for rec in candidates:
        n_states = len(rec["pr"]) + 2 * len(rec["pc"])
        if n_states in seen:
            continue
        seen.add(n_states)
        pr, pc = target.varpro(rec["pr"], rec["pc"])
        c = target.irls(pr, pc, target.solve(pr, pc), refs)
        refined = dict(pr=pr, pc=pc, c=c, score=target.errors(pr, pc, c, refs).max())
        tried.append(refined)
        if refined["score"] <= goal and finish(refined, goal):
            return refined, True
    # last, higher orders with the poles of vector fitting of K_hat(w) (frequency domain), which
    # follow the sharp, delayed resonances of coupling kernels where ERA's poles of K(t) do not
    # (only for entries ERA's best fit leaves outside the tolerance: where ERA's poles suffice
    # their fits are the easier ones to keep passive)
    best = min(tried, key=lambda r: r["score"])
    if finish(best, tolerance):
        return best, True
    if vf is not None and vf_order > max_order:
        s, h = vf
        best_score, stalled = np.inf, 0                   # among vector fitting's orders
        for n_pairs in _VF_PAIRS:
            # stop at the order limit, or when two orders in a row gained less than 10 %
            if 2 * n_pairs + _VF_REAL > vf_order or stalled >= 2:
                break
            pr, pc = _vector_fit_poles(s, h, n_pairs, _VF_REAL, target.bandwidth, target.min_decay)
            c = target.solve(pr, pc)
            rec = dict(pr=pr, pc=pc, c=c, score=target.errors(pr, pc, c, refs).max())
            if goal < rec["score"] <= 2.5 * goal:
                c = target.irls(pr, pc, c, refs, iterations=4)
                rec.update(c=c, score=target.errors(pr, pc, c, refs).max())
            tried.append(rec)
            if rec["score"] <= goal and finish(rec, goal):
                return rec, True
            stalled = stalled + 1 if rec["score"] > 0.9 * best_score else 0
            best_score = min(best_score, rec["score"])
    best = min(tried, key=lambda r: r["score"])
    return best, finish(best, tolerance)


# ---------------------------------------------------------------------------------------------
# Passivity enforcement (residue perturbation)
# ---------------------------------------------------------------------------------------------

def _block_transfer(rec, omega):
    """(n_w, n_b) complex transfer of the block's real basis (the C coefficients)."""
    pr, pc = rec["pr"], rec["pc"]
    E = -1.0 / (pr[None, :] + 1j * omega[:, None])
    cols = [E]
    if len(pc):
        E = -1.0 / (pc[None, :] + 1j * omega[:, None])
        Ec = -1.0 / (np.conj(pc)[None, :] + 1j * omega[:, None])
        cols += [0.5 * (E + Ec), (E - Ec) / 2j]
    return np.concatenate(cols, axis=1)


def _block_slope(rec):
    """(n_b,) d/dt of the real basis at t = 0: K_fit'(0) = slope . c."""
    pr, pc = rec["pr"], rec["pc"]
    return np.concatenate([pr, pc.real, pc.imag])


def _update_allowance(blocks, scale):
    """Set each block's damping allowance to the negative part of the reference damping matrix
    restricted to the realised entries (the part no passive fit of them can follow)."""
    n = len(scale)
    n_w = len(blocks[0]["refs"][0]["B"])
    Bm = np.zeros((n_w, n, n))
    for b in blocks:
        for (k, j) in b["members"]:
            Bm[:, k, j] = b["refs"][0]["B"]
    active = np.array(sorted({b["members"][0][0] for b in blocks if len(b["members"]) == 1}))
    s = 1.0 / np.sqrt(scale[active])
    lam, V = np.linalg.eigh(Bm[:, active][:, :, active] * s[None, :, None] * s[None, None, :])
    neg = np.abs(np.einsum("wkm,wm,wjm->wkj", V, np.minimum(lam, 0.0), V)) / s[None, :, None] / s[None, None, :]
    where = {k: i for i, k in enumerate(active)}
    for b in blocks:
        k, j = b["members"][0]
        if k in where and j in where:
            b["refs"][0]["allow"] = neg[:, where[k], where[j]]


def _passivity_grid(blocks, bandwidth):
    w = [np.linspace(0.0, 2.0 * bandwidth, 2001), np.linspace(2.0 * bandwidth, 10.0 * bandwidth, 801),
         np.geomspace(10.0 * bandwidth, 100.0 * bandwidth, 200)]
    offsets = np.array([-3, -2, -1, -0.5, -0.25, 0, 0.25, 0.5, 1, 2, 3])
    for rec in blocks:
        for p in rec["pc"]:
            w.append(p.imag + offsets * abs(p.real))
    w = np.unique(np.concatenate(w))
    return w[w >= 0]


def _enforce_passivity(blocks, n, scale, bandwidth, margin=1e-7, max_iterations=30):
    """Perturb the C coefficients of ``blocks`` (in place) until ``S B_fit(w) S`` is PSD.

    ``blocks``: list of dicts with members, pr, pc, c and Q (the Gram matrix of its normalised
    rows). Returns (violation before, violation after, whether anything changed).
    """
    if not blocks:
        return 0.0, 0.0, False
    s = np.where(scale > 0, 1.0 / np.sqrt(np.where(scale > 0, scale, 1.0)), 0.0)
    active = np.array(sorted({b["members"][0][0] for b in blocks if len(b["members"]) == 1}))
    omega = _passivity_grid(blocks, bandwidth)
    sizes = [len(b["c"]) for b in blocks]
    offsets = np.concatenate([[0], np.cumsum(sizes)])
    T = [_block_transfer(b, omega) for b in blocks]
    slopes = [_block_slope(b) for b in blocks]

    def assemble(cs):
        Hw = np.zeros((len(omega), n, n))
        H_inf = np.zeros((n, n))
        for b, Tb, sl, c in zip(blocks, T, slopes, cs):
            re = (Tb @ c).real
            d = -(sl @ c)
            for (k, j) in b["members"]:
                Hw[:, k, j] += re * s[k] * s[j]
                H_inf[k, j] += d * s[k] * s[j]
        Hw = 0.5 * (Hw + np.swapaxes(Hw, 1, 2))
        H_inf = 0.5 * (H_inf + H_inf.T)
        return Hw[:, active][:, :, active], H_inf[np.ix_(active, active)]

    cs = [b["c"].copy() for b in blocks]
    Hw, H_inf = assemble(cs)
    ev = np.linalg.eigvalsh(Hw)
    top = ev.max()
    if top <= 0:
        return 0.0, 0.0, False
    before = ev.min() / top
    # Cholesky factors of the accuracy metric (block diagonal)
    R = []
    for b in blocks:
        Q = b["Q"]
        Q = Q + 1e-10 * np.trace(Q) / len(Q) * np.eye(len(Q))
        R.append(np.linalg.cholesky(Q).T)          # Q = R^T R
    changed = False
    # target margin: a fraction of the largest eigenvalue in the band, decaying like the
    # damping itself (~ 1 / w^2) above it
    lam_floor = margin * top
    floor_w = lam_floor * np.minimum(1.0, (bandwidth / np.maximum(omega, 1e-30)) ** 2)
    def smallest_on(grid, cs):
        """Smallest eigenvalue of the scaled Hermitian part on an arbitrary grid (chunked)."""
        out = np.empty(len(grid))
        for start in range(0, len(grid), 4000):
            w = grid[start:start + 4000]
            H = np.zeros((len(w), n, n))
            for b, c in zip(blocks, cs):
                re = (_block_transfer(b, w) @ c).real
                for (k, j) in b["members"]:
                    H[:, k, j] += re * s[k] * s[j]
            H = 0.5 * (H + np.swapaxes(H, 1, 2))
            out[start:start + 4000] = np.linalg.eigvalsh(H[:, active][:, :, active])[:, 0]
        return out

    fine = np.unique(np.concatenate([np.linspace(0.0, 2.0 * bandwidth, 40001),
                                     np.linspace(2.0 * bandwidth, 10.0 * bandwidth, 16001),
                                     np.geomspace(10.0 * bandwidth, 1000.0 * bandwidth, 2000)]))
    refinements = 0
    for _ in range(max_iterations):
        ev_w, V_w = np.linalg.eigh(Hw)
        ev_i, V_i = np.linalg.eigh(H_inf)
        rows, rhs = [], []
        bad_w = np.nonzero(ev_w[:, 0] < 0.0)[0]
        bad_i = ev_i < 0.0
        if len(bad_w) == 0 and not bad_i.any():
            # passive on the working grid: look between its points; violations found there
            # join the grid (local minima of the smallest eigenvalue)
            if refinements >= 6:
                break
            lam = smallest_on(fine, cs)
            neg = lam < 0.0
            if not neg.any():
                break
            lm = np.r_[True, lam[1:] <= lam[:-1]] & np.r_[lam[:-1] <= lam[1:], True] & neg
            new = fine[lm]
            if len(new) > 400:
                new = new[np.argsort(lam[lm])[:400]]
            omega = np.unique(np.concatenate([omega, new]))
            T = [_block_transfer(b, omega) for b in blocks]
            floor_w = lam_floor * np.minimum(1.0, (bandwidth / np.maximum(omega, 1e-30)) ** 2)
            Hw, H_inf = assemble(cs)
            refinements += 1
            continue
        # one constraint per eigenvalue below the margin at each violating frequency
        for iw in bad_w:
            for m in np.nonzero(ev_w[iw] < floor_w[iw])[0]:
                v = np.zeros(n)
                v[active] = V_w[iw, :, m]
                g = np.concatenate([
                    sum(v[k] * v[j] * s[k] * s[j] for (k, j) in b["members"]) * T[ib][iw].real
                    for ib, b in enumerate(blocks)])
                rows.append(g)
                rhs.append(2.0 * floor_w[iw] - ev_w[iw, m])
        for m in np.nonzero(ev_i < lam_floor * bandwidth**2)[0] if bad_i.any() else []:
            v = np.zeros(n)
            v[active] = V_i[:, m]
            g = np.concatenate([
                -sum(v[k] * v[j] * s[k] * s[j] for (k, j) in b["members"]) * slopes[ib]
                for ib, b in enumerate(blocks)])
            rows.append(g)
            rhs.append(2.0 * lam_floor * bandwidth**2 - ev_i[m])
        G = np.array(rows)
        h = np.array(rhs)
        # least-distance problem in y = R dx: min |y| s.t. G R^{-1} y >= h
        E = np.concatenate([np.linalg.solve(R[ib].T, G[:, offsets[ib]:offsets[ib + 1]].T).T
                            for ib in range(len(blocks))], axis=1)
        norms = np.linalg.norm(E, axis=1)
        norms[norms == 0] = 1.0
        E, h = E / norms[:, None], h / norms
        Mat = np.concatenate([E.T, h[None, :]], axis=0)
        target = np.zeros(Mat.shape[0])
        target[-1] = 1.0
        u, _ = optimize.nnls(Mat, target, maxiter=50 * Mat.shape[1])
        r = Mat @ u - target
        if abs(r[-1]) < 1e-14:
            log.warning("passivity enforcement: constraints are inconsistent")
            break
        y = -r[:-1] / r[-1]
        for ib in range(len(blocks)):
            dx = np.linalg.solve(R[ib], y[offsets[ib]:offsets[ib + 1]])
            cs[ib] = cs[ib] + dx
        changed = True
        Hw, H_inf = assemble(cs)
    for b, c in zip(blocks, cs):
        b["c"] = c
    ev = np.linalg.eigvalsh(Hw)
    return before, ev.min() / max(ev.max(), 1e-300), changed


# ---------------------------------------------------------------------------------------------
# Public entry point
# ---------------------------------------------------------------------------------------------

def _bandwidth(time, kernel, diag_peak):
    """Frequency below which the diagonal kernels hold all but 1e-6 of their spectral energy."""
    dt = time[1] - time[0]
    n_fft = int(2 ** np.ceil(np.log2(4 * len(time))))
    energy = 0.0
    for k in np.nonzero(diag_peak > 0)[0]:
        spectrum = np.abs(np.fft.rfft(kernel[:, k, k], n_fft)) ** 2
        energy = energy + spectrum / spectrum.sum()
    w = 2 * np.pi * np.fft.rfftfreq(n_fft, dt)
    cumulative = np.cumsum(energy) / np.sum(energy)
    return float(w[np.searchsorted(cumulative, 1.0 - 1e-6)])


def fit_radiation(time: np.ndarray, kernel: np.ndarray, omega: np.ndarray | None = None,
                  added_mass: np.ndarray | None = None, damping: np.ndarray | None = None,
                  added_mass_infinite: np.ndarray | None = None, *, tolerance: float = 0.01,
                  max_order: int = 20, vector_fit_order: int = 64, significance: float = 1e-3,
                  inactive: float = 1e-6, reciprocity_tolerance: float = 0.05,
                  enforce_passivity: bool = True, passivity_slack: float = 0.0
                  ) -> RadiationStateSpace:
    """Realise the radiation kernels as a stable, passive, block-diagonal state-space system.

    Parameters
    ----------
    time : (n_lag,) uniform grid ``m dt`` [s] (as :class:`flotilla.model.RadiationKernel`).
    kernel : (n_lag, n, n) ``K(m dt)`` [SI]; zero after the last sample (cut-off ``Tc``).
    omega : (n_w,) reference frequencies [rad/s] for the frequency-domain targets (the
        database's); default: 200 frequencies up to the kernel's bandwidth.
    added_mass, damping : (n_w, n, n) database curves at ``omega``; optional, only used to
        report the errors against the database (``database_*_errors``).
    added_mass_infinite : (n, n) ``A_inf``, needed with ``added_mass`` for that report.
    tolerance : relative accuracy target (time domain, B and A), 1 % by default.
    max_order : largest number of states per entry with ERA's poles.
    vector_fit_order : largest number of states per entry with vector fitting's poles (tried
        when ERA's do not meet the target; 0: ERA only).
    significance : entries below ``significance * sqrt(peak_kk peak_jj)`` are dropped.
    inactive : DOFs whose diagonal peak is below ``inactive`` x the largest diagonal peak of the
        same kind (translation / rotation) are dropped entirely.
    reciprocity_tolerance : a pair (k, j), (j, k) is realised by its symmetric part
        ``(K_kj + K_jk) / 2`` when ``max |K_kj - K_jk| / 2`` is within this fraction of the
        entry's peak (``asymmetry``), and left to convolution otherwise.
    enforce_passivity : perturb the residues until the realisation is passive (default).
    passivity_slack : where the data are not passive themselves, the passivity step moves the
        fit away from them; an entry is kept when its errors after that step are within
        ``tolerance * (1 + passivity_slack)`` and left to convolution otherwise. Default 0:
        every realised entry meets ``tolerance``.
    """
    arguments = (time, kernel, omega, added_mass, damping, added_mass_infinite, tolerance,
                 max_order, vector_fit_order, significance, inactive, reciprocity_tolerance,
                 enforce_passivity, passivity_slack)
    bodies = _uncoupled_bodies(np.asarray(kernel))
    if bodies is not None:
        return _fit_bodies(bodies, arguments)
    path = _cache_path(arguments)
    if path is not None and path.exists():
        try:
            with open(path, "rb") as handle:
                system = pickle.load(handle)
            log.info("radiation state space: %d states, read from the cache %s", system.n_states, path)
            return system
        except Exception:                               # a damaged or stale entry: refit
            pass
    with _single_threaded_blas():
        system = _fit_radiation(*arguments)
    if path is not None:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            partial = path.with_suffix(f".{os.getpid()}.tmp")
            with open(partial, "wb") as handle:
                pickle.dump(system, handle)
            os.replace(partial, path)
            # keep the newest entries only (every change of this module makes new names)
            entries = sorted(path.parent.glob("*.pkl"), key=lambda f: f.stat().st_mtime)
            for stale in entries[:-_CACHE_ENTRIES]:
                stale.unlink(missing_ok=True)
        except OSError:
            pass
    return system


_CACHE_ENTRIES = 64         # fits kept in the cache folder


def _uncoupled_bodies(kernel: np.ndarray) -> list[slice] | None:
    """The 6-DOF blocks of the bodies when ``kernel`` (n_lag, n, n) has no entry between two
    bodies (no hydrodynamic interaction) and more than one body; else None."""
    n = kernel.shape[1]
    if n <= 6 or n % 6:
        return None
    body = np.arange(n) // 6
    between = body[:, None] != body[None, :]
    peak = np.abs(kernel).max(axis=0)
    if np.any(peak[between] != 0.0):
        return None
    return [slice(6 * b, 6 * b + 6) for b in range(n // 6)]


_OPTION_NAMES = ("tolerance", "max_order", "vector_fit_order", "significance", "inactive",
                 "reciprocity_tolerance", "enforce_passivity", "passivity_slack")


def _fit_bodies(bodies: list[slice], arguments) -> RadiationStateSpace:
    """Fit each body's 6 x 6 block on its own (the fit of a block-diagonal kernel is
    block-diagonal: every entry, its passivity and its fallback belong to one body) and put the
    blocks together. Identical bodies are fitted once (in this call, and across runs through
    the cache): a grid of 32 equal modules costs one 6-DOF fit, not a 192 x 192 one."""
    time, kernel, omega, added_mass, damping, added_mass_infinite, *options = arguments
    started = _time.perf_counter()

    def part(a, s, lead):
        return None if a is None else np.ascontiguousarray(np.asarray(a)[(slice(None),) * lead + (s, s)])

    fitted: dict[str, RadiationStateSpace] = {}
    systems = []
    for s in bodies:
        block = (time, part(kernel, s, 1), omega, part(added_mass, s, 1),
                 part(damping, s, 1), part(added_mass_infinite, s, 0))
        key = _digest(block + tuple(options)).hexdigest()
        if key not in fitted:
            fitted[key] = fit_radiation(*block, **dict(zip(_OPTION_NAMES, options)))
        systems.append(fitted[key])
    system = _block_diagonal(systems)
    log.info("radiation state space: %d bodies without interaction, fitted as %d distinct 6-DOF blocks",
             len(bodies), len(fitted))
    _report(system, _time.perf_counter() - started)
    return system


def _block_diagonal(systems: list[RadiationStateSpace]) -> RadiationStateSpace:
    """One realisation of the bodies' own realisations, body b on DOFs 6b .. 6b + 5."""
    n = 6 * len(systems)
    ns = sum(system.n_states for system in systems)

    def square(field, fill, dtype=float):
        out = np.full((n, n), fill, dtype=dtype)
        for b, system in enumerate(systems):
            out[6 * b:6 * b + 6, 6 * b:6 * b + 6] = getattr(system, field)
        return out

    A, B, C = np.zeros((ns, ns)), np.zeros((ns, n)), np.zeros((n, ns))
    names = ("state_diagonal", "state_partner", "state_coupling", "state_input", "state_gain", "state_output",
             "state_c", "state_pole", "state_kind")
    flat = {name: [] for name in names}
    offset = 0
    for b, system in enumerate(systems):
        states = slice(offset, offset + system.n_states)
        A[states, states] = system.A
        B[states, 6 * b:6 * b + 6] = system.B
        C[6 * b:6 * b + 6, states] = system.C
        shift = {"state_partner": offset, "state_input": 6 * b, "state_output": 6 * b}
        for name in names:
            flat[name].append(getattr(system, name) + shift.get(name, 0))
        offset += system.n_states
    return RadiationStateSpace(
        A=A, B=B, C=C, orders=square("orders", 0, int), errors=square("errors", np.nan),
        fallback=square("fallback", False, bool), dropped=square("dropped", True, bool),
        damping_errors=square("damping_errors", np.nan), added_mass_errors=square("added_mass_errors", np.nan),
        database_damping_errors=square("database_damping_errors", np.nan),
        database_added_mass_errors=square("database_added_mass_errors", np.nan),
        asymmetry=square("asymmetry", np.nan), reference_passivity_gap=square("reference_passivity_gap", np.nan),
        scale=np.concatenate([system.scale for system in systems]),
        passivity=min(system.passivity for system in systems),
        passivity_enforced=any(system.passivity_enforced for system in systems),
        omega=systems[0].omega, bandwidth=max(system.bandwidth for system in systems),
        cutoff_time=systems[0].cutoff_time, **{name: np.concatenate(flat[name]) for name in names})


@lru_cache(maxsize=1)
def _source_digest():
    """sha256 of this module's source (read once per process)."""
    return hashlib.sha256(pathlib.Path(__file__).read_bytes())


def _digest(arguments):
    """sha256 of this module's source and of every input and option."""
    digest = _source_digest().copy()
    for value in arguments:
        if isinstance(value, np.ndarray) or (value is not None and not np.isscalar(value)):
            array = np.ascontiguousarray(value, dtype=float)
            digest.update(str(array.shape).encode())
            digest.update(array.tobytes())
        else:
            digest.update(repr(value).encode())
    return digest


def _cache_path(arguments):
    """File of a cached fit in ``state_space/`` of the cache root (``flotilla.cache``), named
    by a hash of this module's source and of every input and option (so any change of the
    code or the data refits); None when caching is turned off (``FLOTILLA_CACHE=``)."""
    from ..cache import cache_folder
    folder = cache_folder("state_space")
    if folder is None:
        return None
    try:
        digest = _digest(arguments)
    except OSError:
        return None
    return folder / f"{digest.hexdigest()[:32]}.pkl"


def _fit_radiation(time, kernel, omega, added_mass, damping, added_mass_infinite, tolerance,
                   max_order, vector_fit_order, significance, inactive, reciprocity_tolerance,
                   enforce_passivity, passivity_slack) -> RadiationStateSpace:
    started = _time.perf_counter()
    time = np.asarray(time, dtype=float)
    kernel = np.asarray(kernel, dtype=float)
    n_t, n = kernel.shape[0], kernel.shape[1]
    if kernel.shape != (len(time), n, n):
        raise ValueError(f"kernel shape {kernel.shape} does not match time {time.shape}")
    dt = float(time[1] - time[0])
    Tc = float(time[-1])
    peak = np.abs(kernel).max(axis=0)
    diag_peak = np.diag(peak).copy()

    # -- which DOFs and entries -----------------------------------------------------------
    kind = np.arange(n) % 6 >= 3
    active = np.zeros(n, bool)
    for rotational in (False, True):
        same = kind == rotational
        top = diag_peak[same].max() if same.any() else 0.0
        active[same] = diag_peak[same] > inactive * top
    scale = np.where(active, diag_peak, 0.0)
    diag_scale = np.sqrt(np.outer(scale, scale))
    significant = (peak > significance * diag_scale) & (diag_scale > 0)
    significant = significant | significant.T               # pairs are handled together
    dropped = ~significant

    # -- frequency grid and shared transforms ---------------------------------------------
    if omega is None:
        w_band = _bandwidth(time, kernel, scale)
        omega = np.linspace(w_band / 200.0, w_band, 200)
    else:
        # a kernel from retardation_functions is band-limited to the database's last frequency
        omega = np.asarray(omega, dtype=float)
        w_band = float(omega.max())
    trap = np.full(n_t, dt)
    trap[0] *= 0.5
    trap[-1] *= 0.5
    # vector fitting's data: K_hat on a grid 4 times denser than the reference frequencies in
    # the band (the kernel's transform between them is part of what the convolution reproduces)
    # and up to 3 w_band above it
    omega_vf = np.concatenate([np.linspace(omega.min(), w_band, 4 * len(omega)),
                               np.linspace(w_band, 3.0 * w_band, 51)[1:]])
    transform_vf = np.exp(1j * np.outer(omega_vf, time)) * trap[None, :]
    # the fit also sees the kernel's transform above the band (where it is ~0): without it the
    # fitted B is an unconstrained extrapolation there, and passivity fails out of band
    omega_fit = np.concatenate([omega, np.linspace(omega.max(), 3.0 * w_band, 101)[1:]])
    wt = np.outer(omega_fit, time)
    cos_w, sin_w = np.cos(wt), np.sin(wt)

    headroom = 0.5            # fits aim at half the tolerance: room for the passivity step
    q = max(1, int(np.floor(np.pi / (_NYQUIST_FACTOR * w_band) / dt)))
    dt_s = q * dt
    min_decay = 0.2 / max(Tc, 10 * dt)

    # the reference's own distance from passivity: the negative part of the (scaled) symmetric
    # damping matrix rebuilt from the kernel; a passive fit cannot be closer to the reference
    # than that, so the damping target counts only the error beyond it
    symmetric = 0.5 * (kernel + np.swapaxes(kernel, 1, 2)) * significant[None]
    B_symmetric = np.einsum("wt,t,tkj->wkj", cos_w[:len(omega)], trap, symmetric)
    s_inv = np.where(scale > 0, 1.0 / np.sqrt(np.where(scale > 0, scale, 1.0)), 0.0)
    lam, V = np.linalg.eigh(B_symmetric * s_inv[None, :, None] * s_inv[None, None, :])
    negative = np.einsum("wkm,wm,wjm->wkj", V, np.minimum(lam, 0.0), V)
    s_dim = np.sqrt(scale)
    gap = np.abs(negative) * s_dim[None, :, None] * s_dim[None, None, :]
    pB_all = np.abs(B_symmetric).max(axis=0)
    reference_gap = np.where(significant, gap.max(axis=0) / np.where(pB_all > 0, pB_all, 1.0), np.nan)

    def reference(kk, k, j):
        Bk, Sk = cos_w[:len(omega)] @ (trap * kk), sin_w[:len(omega)] @ (trap * kk)
        return dict(kernel=kk, peak=max(np.abs(kk).max(), 1e-300), B=Bk, S=Sk, allow=gap[:, k, j],
                    pB=max(np.abs(Bk).max(), 1e-300), pA=max(np.abs(Sk / omega).max(), 1e-300))

    # -- fit every diagonal entry and symmetric pair -------------------------------------
    errors = np.full((n, n), np.nan)
    damping_errors = np.full((n, n), np.nan)
    added_mass_errors = np.full((n, n), np.nan)
    fallback = np.zeros((n, n), bool)
    asymmetry = np.full((n, n), np.nan)
    blocks = []
    for k in range(n):
        for j in range(k, n):
            if not significant[k, j]:
                continue
            members = [(k, j)] if k == j else [(k, j), (j, k)]
            sym = 0.5 * (kernel[:, k, j] + kernel[:, j, k])
            if k != j:
                half = max(np.abs(sym - kernel[:, a, b]).max() / max(peak[a, b], 1e-300)
                           for a, b in members)
                asymmetry[k, j] = asymmetry[j, k] = half
                # beyond this a reciprocal (hence passive) model cannot represent the pair
                if half > reciprocity_tolerance:
                    fallback[k, j] = fallback[j, k] = True
                    continue
            else:
                asymmetry[k, k] = 0.0
            refs = [reference(sym, k, j)]
            target = _Target(members, sym, time, q, omega_fit, len(omega), cos_w, sin_w, trap,
                             min_decay, w_band)
            h = sym[::q]
            rows = int(min(150, (len(h) - 2) // 2))
            if rows < 2:
                raise ValueError("kernel too short for a state-space fit")
            rec, ok = _fit_target(target, refs, _era(h, rows), dt_s, tolerance, max_order,
                                  headroom * tolerance, (-1j * omega_vf, transform_vf @ sym),
                                  vector_fit_order if _coupling_rank(k, j) < 2 else 0)
            for (a, b) in members:
                errors[a, b], damping_errors[a, b], added_mass_errors[a, b] = rec["errors"][0]
            if not ok:
                for (a, b) in members:
                    fallback[a, b] = True
                continue
            rec.update(members=members, refs=refs, target=target, Q=target.metric(rec["pr"], rec["pc"]),
                       c0=rec["c"].copy())
            blocks.append(rec)

    def prune(blocks):
        """A realised coupling needs both diagonal entries (a PSD matrix with a zero diagonal
        entry has a zero row)."""
        while True:
            diagonal = {b["members"][0][0] for b in blocks if len(b["members"]) == 1}
            keep = [b for b in blocks if len(b["members"]) == 1
                    or (b["members"][0][0] in diagonal and b["members"][0][1] in diagonal)]
            kept = {id(b) for b in keep}
            for b in blocks:
                if id(b) not in kept:
                    for (a, c_) in b["members"]:
                        fallback[a, c_] = True
            if len(keep) == len(blocks):
                return keep
            blocks = keep

    blocks = prune(blocks)

    # -- passivity ------------------------------------------------------------------------
    passivity_enforced = False
    limit = tolerance * (1.0 + passivity_slack)
    if enforce_passivity and blocks:
        # each round starts again from the unconstrained fits of the remaining entries
        for _ in range(2 * n + 2):
            for b in blocks:
                b["c"] = b["c0"].copy()
            before, after, changed = _enforce_passivity(blocks, n, scale, w_band)
            if not changed:
                break
            passivity_enforced = True
            _update_allowance(blocks, scale)
            beyond = []
            for b in blocks:
                e = b["target"].errors(b["pr"], b["pc"], b["c"], b["refs"], full=True)[0]
                log.debug("after passivity enforcement %s: errors %s (before %s)",
                          b["members"][0], np.round(e, 4), np.round(b["errors"][0], 4))
                for (a, c_) in b["members"]:
                    errors[a, c_], damping_errors[a, c_], added_mass_errors[a, c_] = e
                if e.max() > limit:
                    beyond.append(b)
            # the couplings between bodies go first, then those within a body, then the
            # diagonal entries: the enforcement is redone without the first class that fails
            # (a body's own block is the one most likely to be passive on its own)
            rank = lambda b: _coupling_rank(*b["members"][0])  # noqa: E731
            worst = max((rank(b) for b in beyond), default=-1)
            dropped_now = {id(b) for b in beyond if rank(b) == worst}
            keep = [b for b in blocks if id(b) not in dropped_now]
            for b in blocks:
                if id(b) in dropped_now:
                    for (a, c_) in b["members"]:
                        fallback[a, c_] = True
            keep = prune(keep)
            log.info("passivity enforced: violation %.2e -> %.2e; %d fit(s) beyond %.3g left to "
                     "convolution", before, after, len(blocks) - len(keep), limit)
            if len(keep) == len(blocks):
                break
            blocks = keep
        else:
            log.warning("passivity enforcement did not settle")

    system = _assemble(blocks, n, errors, damping_errors, added_mass_errors, fallback, dropped,
                       asymmetry, scale, omega, w_band, Tc)

    # -- report against the database --------------------------------------------------------
    db_b = np.full((n, n), np.nan)
    db_a = np.full((n, n), np.nan)
    if damping is not None or added_mass is not None:
        fr = frequency_response(system, omega)
        realised = system.orders > 0
        if damping is not None:
            damping = np.asarray(damping, dtype=float)
            pB = np.abs(damping).max(axis=0)
            e = np.abs(fr.real - damping).max(axis=0) / np.where(pB > 0, pB, 1.0)
            db_b = np.where(realised, e, np.nan)
        if added_mass is not None and added_mass_infinite is not None:
            dA = np.asarray(added_mass, dtype=float) - np.asarray(added_mass_infinite)[None]
            pA = np.abs(dA).max(axis=0)
            e = np.abs(-fr.imag / omega[:, None, None] - dA).max(axis=0) / np.where(pA > 0, pA, 1.0)
            db_a = np.where(realised, e, np.nan)
    system = replace(system, database_damping_errors=db_b, database_added_mass_errors=db_a,
                     reference_passivity_gap=reference_gap)
    check = _passivity_grid([dict(pc=np.unique(system.state_pole[system.state_kind == 1]))], w_band) \
        if system.n_states else np.zeros(1)
    system = replace(system, passivity=passivity_violation(system, check),
                     passivity_enforced=passivity_enforced)
    _report(system, _time.perf_counter() - started)
    return system


def _coupling_rank(k: int, j: int) -> int:
    """2 for an entry between two bodies, 1 within a body off the diagonal, 0 on the diagonal."""
    return 2 if k // 6 != j // 6 else int(k != j)


def _assemble(blocks, n, errors, damping_errors, added_mass_errors, fallback, dropped, asymmetry,
              scale, omega, w_band, Tc) -> RadiationStateSpace:
    diag, partner, coupling, inp, gain, out, cvec, pole, kind = ([] for _ in range(9))
    orders = np.zeros((n, n), int)
    for b in blocks:
        pr, pc, c = b["pr"], b["pc"], b["c"]
        nr, nc = len(pr), len(pc)
        for (k, j) in b["members"]:
            orders[k, j] = nr + 2 * nc
            for i, p in enumerate(pr):
                s = len(diag)
                diag.append(p); partner.append(s); coupling.append(0.0)
                inp.append(j); gain.append(1.0); out.append(k); cvec.append(c[i])
                pole.append(complex(p)); kind.append(0)
            for i, p in enumerate(pc):
                s = len(diag)
                # x1' = sigma x1 - w x2 + u ; x2' = w x1 + sigma x2 ; mu = a x1 + b x2
                diag += [p.real, p.real]; partner += [s + 1, s]; coupling += [-p.imag, p.imag]
                inp += [j, j]; gain += [1.0, 0.0]; out += [k, k]
                cvec += [c[nr + i], c[nr + nc + i]]
                pole += [p, p]; kind += [1, 2]
    ns = len(diag)
    diag = np.array(diag, float)
    partner = np.array(partner, int)
    coupling = np.array(coupling, float)
    inp = np.array(inp, int)
    gain = np.array(gain, float)
    out = np.array(out, int)
    cvec = np.array(cvec, float)
    A = np.zeros((ns, ns))
    idx = np.arange(ns)
    A[idx, idx] = diag
    pair = partner != idx
    A[idx[pair], partner[pair]] = coupling[pair]
    B = np.zeros((ns, n))
    B[idx, inp] = gain
    C = np.zeros((n, ns))
    C[out, idx] = cvec
    nan = np.full((n, n), np.nan)
    return RadiationStateSpace(
        A=A, B=B, C=C, orders=orders, errors=errors, fallback=fallback, dropped=dropped,
        damping_errors=damping_errors, added_mass_errors=added_mass_errors,
        database_damping_errors=nan, database_added_mass_errors=nan, asymmetry=asymmetry,
        reference_passivity_gap=nan,
        scale=scale,
        passivity=0.0, passivity_enforced=False, omega=omega, bandwidth=float(w_band),
        cutoff_time=Tc, state_diagonal=diag, state_partner=partner, state_coupling=coupling,
        state_input=inp, state_gain=gain, state_output=out, state_c=cvec,
        state_pole=np.array(pole, complex), state_kind=np.array(kind, int))


def _report(system: RadiationStateSpace, seconds: float) -> None:
    realised = system.orders > 0
    n_sig = int((~system.dropped).sum())
    orders = system.orders[realised]
    err = np.nanmax(np.where(realised, np.fmax(np.fmax(system.errors, system.damping_errors),
                                               system.added_mass_errors), np.nan)) \
        if realised.any() else float("nan")
    log.info("radiation state space: %d states for %d of %d significant entries "
             "(orders %s, median %s); max error %.3g (time/B/A); %d entries dropped, "
             "%d left to convolution %s; passivity %.2e%s; %.2f s",
             system.n_states, int(realised.sum()), n_sig,
             f"{orders.min()}-{orders.max()}" if len(orders) else "-",
             f"{np.median(orders):.0f}" if len(orders) else "-", err,
             int(system.dropped.sum()), int(system.fallback.sum()), system.fallback_entries,
             system.passivity, " (enforced)" if system.passivity_enforced else "", seconds)
