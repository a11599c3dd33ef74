"""The compiled dense solves (dynamics.dense_solve) against numpy.linalg.solve, 1e-12 relative:
LU without pivoting of positive real matrices (symmetric positive definite, and with a small
skew part as BEM's A_inf has), its refusal of a matrix with a non-positive pivot, and the
Schur-complement solve of the joints' augmented (KKT) system, with dense, block-diagonal (bodies
without interaction) and sparse-row (joint) structure."""

import numpy as np
import pytest

from flotilla.dynamics.dense_solve import lu_envelope, lu_factor, lu_solve, schur_solve, structural_envelope


def _positive_real(rng, n, skew=0.0):
    """Scaled like a mass matrix (kg and kg m^2 rows) with a positive definite symmetric part."""
    a = rng.normal(size=(n, n))
    spd = a @ a.T + n * np.eye(n)
    scale = np.where(np.arange(n) % 6 < 3, 1.0, 30.0) * 1e3
    skew_part = skew * rng.normal(size=(n, n))
    return scale[:, None] * (spd + skew_part - skew_part.T) * scale[None, :]


@pytest.mark.parametrize("n, skew", [(6, 0.0), (18, 0.0), (18, 0.3), (96, 0.1)])
def test_lu_solve_matches_numpy(n, skew):
    rng = np.random.default_rng(n)
    for _ in range(5):
        matrix = _positive_real(rng, n, skew)
        right = rng.normal(size=n) * 1e6
        lu = matrix.copy()
        assert lu_factor(lu)
        x = right.copy()
        lu_solve(lu, _envelope(lu), x)
        expected = np.linalg.solve(matrix, right)
        assert np.max(np.abs(x - expected)) <= 1e-12 * np.max(np.abs(expected))


def _envelope(lu):
    bounds = np.zeros((2, lu.shape[0]), dtype=np.int64)
    lu_envelope(lu, bounds)
    return bounds


def _schur(lu, J, right, solution):
    rows, n = J.shape
    return schur_solve(lu, _envelope(lu), J, right, np.empty((n, rows)), np.empty((rows, rows)),
                       np.zeros((2, rows), dtype=np.int64), np.zeros((rows, n), dtype=np.int64),
                       np.zeros(rows, dtype=np.int64), solution)


def _assert_solves_augmented_system(matrix, J, right):
    """schur_solve on (matrix, J) against numpy on the whole augmented system, 1e-12 relative."""
    rows, n = J.shape
    expected = np.linalg.solve(np.block([[matrix, -J.T], [J, np.zeros((rows, rows))]]), right)
    lu = matrix.copy()
    assert lu_factor(lu)
    solution = np.empty(n + rows)
    assert _schur(lu, J, right, solution)
    for part in (slice(0, n), slice(n, None)):
        assert np.max(np.abs(solution[part] - expected[part])) <= 1e-12 * np.max(np.abs(expected[part]))


def _block_diagonal(rng, bodies):
    matrix = np.zeros((6 * bodies, 6 * bodies))
    for b in range(bodies):
        matrix[6 * b:6 * b + 6, 6 * b:6 * b + 6] = _positive_real(rng, 6, 0.1)
    return matrix


def test_block_diagonal_envelope_and_solve():
    """Bodies without interaction: the envelope stays inside each 6 x 6 block and the solve
    (which then skips the zero blocks) still matches numpy."""
    rng = np.random.default_rng(11)
    matrix = _block_diagonal(rng, 8)
    lu = matrix.copy()
    assert lu_factor(lu)
    bounds = _envelope(lu)
    start = (np.arange(48) // 6) * 6
    assert np.all(bounds[0] >= start) and np.all(bounds[1] <= start + 5)
    right = rng.normal(size=48) * 1e6
    x = right.copy()
    lu_solve(lu, bounds, x)
    expected = np.linalg.solve(matrix, right)
    assert np.max(np.abs(x - expected)) <= 1e-12 * np.max(np.abs(expected))


def test_schur_solve_with_joint_rows_on_block_diagonal_mass():
    """A chain of 8 bodies, 7 joints of 5 rows, each row touching only the 12 DOFs of its two
    bodies (the structure of a hinged module grid without interaction)."""
    rng = np.random.default_rng(12)
    bodies = 8
    n, rows = 6 * bodies, 5 * (bodies - 1)
    matrix = _block_diagonal(rng, bodies)
    J = np.zeros((rows, n))
    for j in range(bodies - 1):
        J[5 * j:5 * j + 5, 6 * j:6 * j + 12] = rng.normal(size=(5, 12))
    right = np.concatenate([rng.normal(size=n) * 1e6, rng.normal(size=rows)])
    _assert_solves_augmented_system(matrix, J, right)


def test_block_diagonal_factor_stays_block_diagonal():
    rng = np.random.default_rng(3)
    matrix = np.zeros((12, 12))
    matrix[:6, :6] = _positive_real(rng, 6)
    matrix[6:, 6:] = _positive_real(rng, 6)
    lu = matrix.copy()
    assert lu_factor(lu)
    assert not np.any(lu[:6, 6:]) and not np.any(lu[6:, :6])


def test_non_positive_pivot_is_refused():
    matrix = np.array([[0.0, 1.0], [1.0, 2.0]])
    assert not lu_factor(matrix.copy())
    assert not lu_factor(-np.eye(3))


@pytest.mark.parametrize("n, rows, skew", [(12, 5, 0.0), (18, 10, 0.2), (96, 70, 0.0)])
def test_schur_solve_matches_augmented_numpy_solve(n, rows, skew):
    rng = np.random.default_rng(n + rows)
    for _ in range(3):
        matrix = _positive_real(rng, n, skew)
        J = rng.normal(size=(rows, n)) * np.where(np.arange(n) % 6 < 3, 1.0, 20.0)[None, :]
        right = np.concatenate([rng.normal(size=n) * 1e6, rng.normal(size=rows)])
        _assert_solves_augmented_system(matrix, J, right)


def test_dependent_constraints_are_refused():
    rng = np.random.default_rng(5)
    n = 12
    lu = _positive_real(rng, n)
    assert lu_factor(lu)
    J = rng.normal(size=(2, n))
    J = np.vstack([J, J[0]])           # a repeated constraint row: singular Schur complement
    ok = _schur(lu, J, np.ones(n + 3), np.empty(n + 3))
    assert not ok


@pytest.mark.parametrize("seed", range(4))
def test_structural_envelope_contains_every_factor_of_its_pattern(seed):
    """The envelope found once from the pattern (block-diagonal bodies plus random couplings,
    as A_inf with partial interaction) contains the non-zeros of the actual factor, so the
    solves with it match numpy."""
    rng = np.random.default_rng(seed)
    bodies = 5
    n = 6 * bodies
    matrix = _block_diagonal(rng, bodies)
    coupling = rng.random((n, n)) < 0.03
    matrix = matrix + np.where(coupling | coupling.T, rng.normal(size=(n, n)), 0.0) * 1e2
    bounds = np.zeros((2, n), dtype=np.int64)
    structural_envelope(matrix != 0.0, bounds)
    lu = matrix.copy()
    assert lu_factor(lu)
    actual = _envelope(lu)
    assert np.all(bounds[0] <= actual[0]) and np.all(bounds[1] >= actual[1])
    right = rng.normal(size=n)
    x = right.copy()
    lu_solve(lu, bounds, x)
    expected = np.linalg.solve(matrix, right)
    assert np.max(np.abs(x - expected)) <= 1e-12 * np.max(np.abs(expected))


def test_pivoted_solve_matches_numpy_on_matrices_without_positive_pivots():
    """The fallback of the compiled solve (row pivoting, no allocation) on indefinite and
    KKT-like systems, whose unpivoted factor meets zero or negative pivots: 1e-12 relative."""
    from flotilla.dynamics.dense_solve import pivoted_solve
    rng = np.random.default_rng(7)
    for n in (2, 5, 30):
        a = rng.normal(size=(n, n))
        a[0, 0] = 0.0                                # a zero leading pivot
        b = rng.normal(size=n)
        x = b.copy()
        assert pivoted_solve(a.copy(), x)
        np.testing.assert_allclose(x, np.linalg.solve(a, b), rtol=1e-10, atol=1e-12 * np.abs(x).max())
    assert not pivoted_solve(np.zeros((3, 3)), np.ones(3))
