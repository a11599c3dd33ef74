"""Poles of one kernel entry: Kung's SVD / eigensystem realisation (ERA) of the sampled
kernel, and relaxed vector fitting of its transform for the higher orders."""

from __future__ import annotations

import numpy as np

NYQUIST_FACTOR = 3.0      # ERA sampling: Nyquist frequency = this x the band edge
VECTOR_FIT_PAIRS = (6, 10, 14, 18, 22, 26, 30)   # vector fitting: complex pole pairs tried, in order
VECTOR_FIT_REAL = 4                              # and real poles


def era_svd(h: np.ndarray, rows: int):
    """Kung's SVD of the Hankel matrix of the samples h (one SVD for every order)."""
    cols = len(h) - rows - 1
    H0 = np.lib.stride_tricks.sliding_window_view(h[:-1], cols)[:rows]
    H1 = np.lib.stride_tricks.sliding_window_view(h[1:], cols)[:rows]
    U, s, Vt = np.linalg.svd(H0, full_matrices=False)
    return U, s, Vt, H1


def era_poles(svd, order: int, dt: float, min_decay: float):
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


def vector_fit_poles(s: np.ndarray, h: np.ndarray, n_pairs: int, n_real: int, bandwidth: float,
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

