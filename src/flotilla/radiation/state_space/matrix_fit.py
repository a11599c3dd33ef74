"""The fit of one kernel matrix: which entries, the fit of each (:mod:`.entry_fit`), then the
passivity of the realised matrix (:mod:`.passivity`), giving up entries class by class.

The frequency-domain references are rebuilt from the kernel by Ogilvie's relations
(:mod:`flotilla.radiation.retardation`), so a realised entry reproduces what the convolution
of its kernel would (docs/theory.md, "State-space radiation").
"""

from __future__ import annotations

import logging
import time as _time
from dataclasses import replace

import numpy as np

from ..retardation import KernelTransform, damping_from_kernel
from .entry_fit import fit_entry
from .passivity import passivity_grid, passivity_violation, perturb_residues, update_allowance
from .poles import NYQUIST_FACTOR, era_svd
from .realisation import RadiationStateSpace, assemble, frequency_response
from .target import EntryTarget

log = logging.getLogger(__name__)


def fit_matrix(time, kernel, omega, added_mass, damping, added_mass_infinite, tolerance,
               max_order, vector_fit_order, significance, inactive, reciprocity_tolerance,
               enforce_passivity, passivity_slack) -> RadiationStateSpace:
    """Realise the (n_lag, n, n) ``kernel`` as one matrix (the arguments of
    :func:`flotilla.radiation.state_space.fit_radiation`, in its order)."""
    started = _time.perf_counter()
    time = np.asarray(time, dtype=float)
    kernel = np.asarray(kernel, dtype=float)
    n = kernel.shape[1]
    if kernel.shape != (len(time), n, n):
        raise ValueError(f"kernel shape {kernel.shape} does not match time {time.shape}")
    dt = float(time[1] - time[0])
    Tc = float(time[-1])
    peak = np.abs(kernel).max(axis=0)
    scale, significant = _significant_entries(peak, significance, inactive)
    dropped = ~significant

    # -- frequency grid and shared transforms ---------------------------------------------
    if omega is None:
        w_band = bandwidth(time, kernel, scale)
        omega = np.linspace(w_band / 200.0, w_band, 200)
    else:
        # a kernel from retardation_functions is band-limited to the database's last frequency
        omega = np.asarray(omega, dtype=float)
        w_band = float(omega.max())
    # vector fitting's data: K_hat on a grid 4 times denser than the reference frequencies in
    # the band (the kernel's transform between them is part of what the convolution reproduces)
    # and up to 3 w_band above it
    omega_vf = np.concatenate([np.linspace(omega.min(), w_band, 4 * len(omega)),
                               np.linspace(w_band, 3.0 * w_band, 51)[1:]])
    transform_vf = KernelTransform(time, omega_vf).fourier_matrix()
    # the fit also sees the kernel's transform above the band (where it is ~0): without it the
    # fitted B is an unconstrained extrapolation there, and passivity fails out of band
    omega_fit = np.concatenate([omega, np.linspace(omega.max(), 3.0 * w_band, 101)[1:]])
    transform = KernelTransform(time, omega_fit)              # Ogilvie's transforms

    headroom = 0.5            # fits aim at half the tolerance: room for the passivity step
    q = max(1, int(np.floor(np.pi / (NYQUIST_FACTOR * w_band) / dt)))
    dt_s = q * dt
    min_decay = 0.2 / max(Tc, 10 * dt)

    gap, reference_gap = _reference_gap(time, kernel, omega, significant, scale)

    def reference(kk, k, j):
        Bk = transform.cosine_transform(kk, len(omega))
        Sk = transform.sine_transform(kk, len(omega))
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
            target = EntryTarget(members, sym, time, q, omega_fit, len(omega), transform,
                                 min_decay, w_band)
            h = sym[::q]
            rows = int(min(150, (len(h) - 2) // 2))
            if rows < 2:
                raise ValueError("kernel too short for a state-space fit")
            rec, ok = fit_entry(target, refs, era_svd(h, rows), dt_s, tolerance, max_order,
                                headroom * tolerance, (-1j * omega_vf, transform_vf @ sym),
                                vector_fit_order if coupling_rank(k, j) < 2 else 0)
            for (a, b) in members:
                errors[a, b], damping_errors[a, b], added_mass_errors[a, b] = rec["errors"][0]
            if not ok:
                for (a, b) in members:
                    fallback[a, b] = True
                continue
            rec.update(members=members, refs=refs, target=target, Q=target.metric(rec["pr"], rec["pc"]),
                       c0=rec["c"].copy())
            blocks.append(rec)

    blocks = _prune(blocks, fallback)

    # -- passivity ------------------------------------------------------------------------
    passivity_enforced = False
    if enforce_passivity and blocks:
        blocks, passivity_enforced = _passivity_rounds(
            blocks, n, scale, w_band, tolerance * (1.0 + passivity_slack), fallback,
            (errors, damping_errors, added_mass_errors))

    system = assemble(blocks, n, errors, damping_errors, added_mass_errors, fallback, dropped,
                      asymmetry, scale, omega, w_band, Tc)

    db_b, db_a = _database_errors(system, omega, added_mass, damping, added_mass_infinite)
    system = replace(system, database_damping_errors=db_b, database_added_mass_errors=db_a,
                     reference_passivity_gap=reference_gap)
    check = passivity_grid([dict(pc=np.unique(system.state_pole[system.state_kind == 1]))], w_band) \
        if system.n_states else np.zeros(1)
    system = replace(system, passivity=passivity_violation(system, check),
                     passivity_enforced=passivity_enforced)
    report(system, _time.perf_counter() - started)
    return system


def _significant_entries(peak: np.ndarray, significance: float, inactive: float):
    """(scale, significant): the diagonal peak of each active DOF (0 for an inactive one) and
    the (n, n) mask of the entries to realise, symmetric (pairs are handled together)."""
    n = len(peak)
    diag_peak = np.diag(peak).copy()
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
    return scale, significant


def _reference_gap(time, kernel, omega, significant, scale):
    """The reference's own distance from passivity: the negative part of the (scaled) symmetric
    damping matrix rebuilt from the kernel, (n_w, n, n) in the kernel's units and its maximum
    relative to each entry's damping peak (n, n). A passive fit cannot be closer to the
    reference than that, so the damping target counts only the error beyond it."""
    symmetric = 0.5 * (kernel + np.swapaxes(kernel, 1, 2)) * significant[None]
    B_symmetric = damping_from_kernel(time, symmetric, omega)
    s_inv = np.where(scale > 0, 1.0 / np.sqrt(np.where(scale > 0, scale, 1.0)), 0.0)
    lam, V = np.linalg.eigh(B_symmetric * s_inv[None, :, None] * s_inv[None, None, :])
    negative = np.einsum("wkm,wm,wjm->wkj", V, np.minimum(lam, 0.0), V)
    s_dim = np.sqrt(scale)
    gap = np.abs(negative) * s_dim[None, :, None] * s_dim[None, None, :]
    pB_all = np.abs(B_symmetric).max(axis=0)
    reference_gap = np.where(significant, gap.max(axis=0) / np.where(pB_all > 0, pB_all, 1.0), np.nan)
    return gap, reference_gap


def _prune(blocks, fallback):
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


def _passivity_rounds(blocks, n, scale, w_band, limit, fallback, reports):
    """Enforce the passivity of ``blocks`` (rounds of residue perturbation, each from the
    unconstrained fits; after each, one class of the entries beyond ``limit`` is given up to the
    convolution: couplings between bodies, then within a body, then diagonal entries).
    Updates ``fallback`` and the (time, damping, added-mass) error matrices ``reports`` in
    place; returns (the blocks kept, whether the residues were perturbed)."""
    errors, damping_errors, added_mass_errors = reports
    enforced = False
    # each round starts again from the unconstrained fits of the remaining entries
    for _ in range(2 * n + 2):
        for b in blocks:
            b["c"] = b["c0"].copy()
        before, after, changed = perturb_residues(blocks, n, scale, w_band)
        if not changed:
            break
        enforced = True
        update_allowance(blocks, scale)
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
        rank = lambda b: coupling_rank(*b["members"][0])  # noqa: E731
        worst = max((rank(b) for b in beyond), default=-1)
        dropped_now = {id(b) for b in beyond if rank(b) == worst}
        keep = [b for b in blocks if id(b) not in dropped_now]
        for b in blocks:
            if id(b) in dropped_now:
                for (a, c_) in b["members"]:
                    fallback[a, c_] = True
        keep = _prune(keep, fallback)
        log.info("passivity enforced: violation %.2e -> %.2e; %d fit(s) beyond %.3g left to "
                 "convolution", before, after, len(blocks) - len(keep), limit)
        if len(keep) == len(blocks):
            break
        blocks = keep
    else:
        log.warning("passivity enforcement did not settle")
    return blocks, enforced


def _database_errors(system, omega, added_mass, damping, added_mass_infinite):
    """(damping, added-mass) errors (n, n) of the realised entries against the database curves,
    relative to each entry's peak (NaN where not realised or not given)."""
    n = system.n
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
    return db_b, db_a


def coupling_rank(k: int, j: int) -> int:
    """2 for an entry between two bodies, 1 within a body off the diagonal, 0 on the diagonal."""
    return 2 if k // 6 != j // 6 else int(k != j)


def bandwidth(time, kernel, diag_peak):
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


def report(system: RadiationStateSpace, seconds: float) -> None:
    """Log a summary of the realisation (info level)."""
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
