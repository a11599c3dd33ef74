"""Small dense linear solves for the compiled right-hand side (numba, in place, no allocation).

The mass matrix ``M = M_rb(S) + A_inf`` (6B x 6B) is factored once per right-hand side by LU
*without pivoting* (Doolittle, right-looking, in place: the unit lower factor below the
diagonal, the upper factor on and above it). No pivoting is needed because ``M`` is positive
real: ``M_rb`` is symmetric positive definite and A_inf, as BEM gives it, has a positive
definite symmetric part but need not be exactly symmetric (so a Cholesky factor would not be
the solve of the same matrix). Every leading block of such a matrix is again positive real, so
every pivot is positive; a pivot that is not (an unphysical database) makes :func:`lu_factor`
return False and the caller falls back to ``numpy.linalg.solve``. The right-looking update
runs along contiguous rows (vectorised) and skips zero multipliers, so a block-diagonal ``M``
(bodies without hydrodynamic interaction) costs ``O(B 6^3)``, not ``O((6B)^3)``. The solves
use the factor's envelope (:func:`lu_envelope`: per row, the first non-zero column of ``L`` and
the last of ``U``; fill-in stays inside it; for the mass matrix it is found once per run from
its fixed pattern, :func:`structural_envelope`), so they skip exact zeros only and cost ``O(6B 6)``
for a block-diagonal ``M``, with the same result as the full loops.

With joints the augmented system ``[M -J^T; J 0] (a, lambda) = (r, c)`` is solved by the Schur
complement (:func:`schur_solve`): ``X = M^-1 J^T`` (all m columns at once, :func:`lu_solve_many`), ``S = J X`` (m x m, positive real for
independent constraints), ``S lambda = c - J M^-1 r``, ``a = M^-1 r + X lambda``; ``S = J X``
runs over the non-zero columns of each row of ``J`` (a joint touches at most 12 DOFs).

Tested against ``numpy.linalg.solve`` on random positive real and KKT systems
(tests/dynamics/test_dense_solve.py).
"""

from __future__ import annotations

from numba import njit


@njit(cache=True)
def lu_factor(a):
    """Factor the square ``a`` in place, ``a = L U`` without pivoting (``L`` unit lower, stored
    below the diagonal; ``U`` on and above it). Returns False (``a`` then partly overwritten)
    if a pivot is not positive."""
    n = a.shape[0]
    for k in range(n):
        pivot = a[k, k]
        if not pivot > 0.0:
            return False
        for i in range(k + 1, n):
            if a[i, k] == 0.0:
                continue
            factor = a[i, k] / pivot
            a[i, k] = factor
            for j in range(k + 1, n):
                a[i, j] -= factor * a[k, j]
    return True


def structural_envelope(pattern, bounds):
    """An envelope of the LU factor of every matrix with the non-zero ``pattern`` (n, n) bool,
    into ``bounds`` (2, n) int, found once instead of scanning each factor: without pivoting a
    row of ``L`` starts no earlier than that row of the matrix, and ``U[i, j]`` is zero above the
    first non-zero of column ``j`` (the eliminations never reach there), so ``bounds[0, i]`` is
    the first non-zero column of row i and ``bounds[1, i]`` the last column whose first non-zero
    row is at most i. A superset of :func:`lu_envelope` of any such factor."""
    import numpy as np
    n = pattern.shape[0]
    pattern = pattern | np.eye(n, dtype=bool)
    first_column = np.argmax(pattern, axis=1)            # first non-zero of each row
    first_row = np.argmax(pattern, axis=0)               # first non-zero of each column
    bounds[0] = np.minimum(first_column, np.arange(n))
    for i in range(n):
        bounds[1, i] = max(i, int(np.max(np.nonzero(first_row <= i)[0])))


@njit(cache=True)
def lu_envelope(lu, bounds):
    """Envelope of the factor ``lu`` into ``bounds`` (2, n) int: ``bounds[0, i]`` the first
    column k < i with ``lu[i, k] != 0`` (i if none), ``bounds[1, i]`` the last column j > i with
    ``lu[i, j] != 0`` (i if none)."""
    n = lu.shape[0]
    for i in range(n):
        first = i
        for k in range(i):
            if lu[i, k] != 0.0:
                first = k
                break
        last = i
        for j in range(n - 1, i, -1):
            if lu[i, j] != 0.0:
                last = j
                break
        bounds[0, i] = first
        bounds[1, i] = last


@njit(cache=True)
def lu_solve(lu, bounds, b):
    """Overwrite ``b`` (n,) with the solution of ``L U x = b`` (``lu`` from :func:`lu_factor`,
    ``bounds`` its :func:`lu_envelope`)."""
    n = b.shape[0]
    for i in range(1, n):
        acc = b[i]
        for k in range(bounds[0, i], i):
            acc -= lu[i, k] * b[k]
        b[i] = acc
    for i in range(n - 1, -1, -1):
        acc = b[i]
        for k in range(i + 1, bounds[1, i] + 1):
            acc -= lu[i, k] * b[k]
        b[i] = acc / lu[i, i]


@njit(cache=True)
def lu_solve_many(lu, bounds, X):
    """Overwrite ``X`` (n, r) with the solution of ``L U X = X`` for its r columns at once (as
    :func:`lu_solve` column by column): each step updates a whole row of ``X``, contiguous, so
    the updates vectorise across the right-hand sides."""
    n, r = X.shape
    for i in range(1, n):
        for k in range(bounds[0, i], i):
            factor = lu[i, k]
            if factor != 0.0:
                for c in range(r):
                    X[i, c] -= factor * X[k, c]
    for i in range(n - 1, -1, -1):
        for k in range(i + 1, bounds[1, i] + 1):
            factor = lu[i, k]
            if factor != 0.0:
                for c in range(r):
                    X[i, c] -= factor * X[k, c]
        inverse = 1.0 / lu[i, i]
        for c in range(r):
            X[i, c] *= inverse


@njit(cache=True)
def schur_solve(lu, bounds, J, right, X, S, s_bounds, columns, counts, solution):
    """Solve ``[M -J^T; J 0] (a, lambda) = right`` with ``M = lu`` factored (:func:`lu_factor`,
    envelope ``bounds``), J (m, n), right (n + m,); X (n, m), S (m, m), s_bounds (2, m),
    columns (m, n) int and counts (m,) int are work arrays (on return ``X = M^-1 J^T``
    (:func:`lu_solve_many`), S the factored Schur complement ``J M^-1 J^T``,
    ``columns[r, :counts[r]]`` the non-zero columns of ``J[r]``). ``solution`` (n + m,)
    receives (a, lambda). Returns False, with ``solution`` undefined, if S has a pivot that is
    not positive (dependent constraints)."""
    rows, n = J.shape
    for k in range(n):
        for r in range(rows):
            X[k, r] = J[r, k]
    for r in range(rows):
        count = 0
        for k in range(n):
            if J[r, k] != 0.0:
                columns[r, count] = k
                count += 1
        counts[r] = count
    lu_solve_many(lu, bounds, X)
    for i in range(rows):
        for j in range(rows):
            S[i, j] = 0.0
        for c in range(counts[i]):
            k = columns[i, c]
            factor = J[i, k]
            for j in range(rows):
                S[i, j] += factor * X[k, j]
    a = solution[:n]
    lam = solution[n:]
    for k in range(n):
        a[k] = right[k]
    lu_solve(lu, bounds, a)
    for i in range(rows):
        acc = right[n + i]
        for c in range(counts[i]):
            k = columns[i, c]
            acc -= J[i, k] * a[k]
        lam[i] = acc
    if not lu_factor(S):
        return False
    lu_envelope(S, s_bounds)
    lu_solve(S, s_bounds, lam)
    for k in range(n):
        acc = a[k]
        for r in range(rows):
            acc += X[k, r] * lam[r]
        a[k] = acc
    return True


@njit(cache=True)
def pivoted_solve(a, b):
    """Overwrite ``b`` (n,) with the solution of ``a x = b`` by Gaussian elimination with
    partial (row) pivoting, in place (``a`` (n, n) destroyed): the fallback for matrices
    without positive pivots, with no allocation. Returns False if ``a`` is singular (a zero
    pivot column), ``b`` then undefined."""
    n = a.shape[0]
    for k in range(n):
        p = k
        big = abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > big:
                big = abs(a[i, k])
                p = i
        if big == 0.0:
            return False
        if p != k:
            for j in range(k, n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
            b[k], b[p] = b[p], b[k]
        pivot = a[k, k]
        for i in range(k + 1, n):
            factor = a[i, k] / pivot
            if factor != 0.0:
                for j in range(k + 1, n):
                    a[i, j] -= factor * a[k, j]
                b[i] -= factor * b[k]
    for i in range(n - 1, -1, -1):
        acc = b[i]
        for j in range(i + 1, n):
            acc -= a[i, j] * b[j]
        b[i] = acc / a[i, i]
    return True
