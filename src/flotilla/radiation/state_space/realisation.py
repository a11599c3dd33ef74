"""The realisation: a block-diagonal state-space system of the radiation kernels and its
responses.

``z' = A_r z + B_r nu``, ``mu = C_r z`` (no feed-through), ``nu`` the 6B generalised velocities
and ``mu`` the 6B memory forces; one real-modal SISO block per realised kernel entry
(docs/theory.md, "State-space radiation"). :func:`assemble` builds it from the fitted blocks,
:func:`block_diagonal` puts the realisations of bodies without interaction together.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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



def assemble(blocks, n, errors, damping_errors, added_mass_errors, fallback, dropped, asymmetry,
              scale, omega, w_band, Tc) -> RadiationStateSpace:
    """The realisation of the fitted ``blocks`` (dicts with members, real poles ``pr``,
    complex poles ``pc`` of the upper half plane and coefficients ``c``) of an n x n kernel,
    with the fit's per-entry reports; the database errors and the passivity are filled later."""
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



def block_diagonal(systems: list[RadiationStateSpace]) -> RadiationStateSpace:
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

