"""Unit tests of drake_polish.core.task_priority: eqs. (6)-(7) and the SVD tolerance (Sec. 7).

Solutions are checked against a direct construction from an orthonormal null-space basis
(from numpy's SVD), never against the recursion under test.
"""

import numpy as np
import pytest

from drake_polish.core.task_priority import DEFAULT_RCOND, pinv_svd, prioritized_solve


def null_basis(A, tol=1e-10):
    """Orthonormal basis (columns) of the null space of A, from numpy's SVD."""
    A = np.atleast_2d(A)
    _, s, Vt = np.linalg.svd(A, full_matrices=True)
    rank = int(np.sum(s > tol * max(s.max(), 1.0)))
    return Vt[rank:].T


def direct_two_task(A1, b1, A2, b2):
    """x = x1 + Z y with x1 = lstsq(A1, b1) and y the min-norm lstsq of (A2 Z) y = b2 − A2 x1."""
    x1 = np.linalg.lstsq(A1, b1, rcond=None)[0]
    Z = null_basis(A1)
    if Z.shape[1] == 0:
        return x1
    y = np.linalg.lstsq(A2 @ Z, b2 - A2 @ x1, rcond=None)[0]
    return x1 + Z @ y


def test_default_rcond_is_one_hundredth():
    """The default tolerance is Section 7's: a hundredth of the largest singular value."""
    assert DEFAULT_RCOND == 0.01


@pytest.mark.parametrize("m, n", [(3, 7), (6, 7), (7, 7), (2, 3)])
def test_single_full_rank_task_is_pseudoinverse_solution(m, n):
    """One full-row-rank task gives x = A⁺ b (numpy's pseudoinverse), which solves A x = b."""
    rng = np.random.default_rng(10 + m + n)
    A = rng.normal(size=(m, n))
    b = rng.normal(size=m)
    x = prioritized_solve([(A, b)], rcond=1e-10)
    np.testing.assert_allclose(x, np.linalg.pinv(A) @ b, atol=1e-10)
    np.testing.assert_allclose(A @ x, b, atol=1e-10)


def test_single_overdetermined_task_is_least_squares():
    """One tall task gives the least-squares solution of A x = b."""
    A = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    b = np.array([1.0, 1.0, 0.0])
    # normal equations: [[2,1],[1,2]] x = [1,1] -> x = [1/3, 1/3]
    np.testing.assert_allclose(prioritized_solve([(A, b)]), [1 / 3, 1 / 3])


def test_square_invertible_task_hand_example():
    """A square invertible task is solved exactly: diag(2, 4) x = [1, 1] -> x = [0.5, 0.25]."""
    x = prioritized_solve([(np.diag([2.0, 4.0]), np.array([1.0, 1.0]))])
    np.testing.assert_allclose(x, [0.5, 0.25])


@pytest.mark.parametrize("m1, m2, n", [(2, 2, 5), (3, 3, 7), (3, 6, 7), (4, 5, 6), (1, 3, 3)])
def test_lower_task_never_changes_higher_residual(m1, m2, n):
    """Adding a lower task leaves the residual of the higher task unchanged (random sizes)."""
    rng = np.random.default_rng(100 * m1 + 10 * m2 + n)
    for _ in range(5):
        A1, b1 = rng.normal(size=(m1, n)), rng.normal(size=m1)
        A2, b2 = rng.normal(size=(m2, n)), rng.normal(size=m2)
        x1 = prioritized_solve([(A1, b1)])
        x2 = prioritized_solve([(A1, b1), (A2, b2)])
        np.testing.assert_allclose(A1 @ x2 - b1, A1 @ x1 - b1, atol=1e-9)
        # ... while the lower task really did move x when it can
        if m1 < n:
            assert np.linalg.norm(x2 - x1) > 1e-6


@pytest.mark.parametrize("m1, m2, n", [(2, 2, 5), (3, 3, 7), (3, 6, 7), (4, 5, 6)])
def test_two_tasks_match_null_space_basis_construction(m1, m2, n):
    """Two tasks give x1 + Z·y, Z an orthonormal null-space basis of A1, y the min-norm lstsq."""
    rng = np.random.default_rng(7 * m1 + 3 * m2 + n)
    A1, b1 = rng.normal(size=(m1, n)), rng.normal(size=m1)
    A2, b2 = rng.normal(size=(m2, n)), rng.normal(size=m2)
    x = prioritized_solve([(A1, b1), (A2, b2)], rcond=1e-10)
    np.testing.assert_allclose(x, direct_two_task(A1, b1, A2, b2), atol=1e-9)


def test_conflicting_lower_task_only_minimized():
    """A lower task in conflict with a higher one is only minimized in the higher's null space."""
    # Task 1: x0 = 1. Task 2: x0 = 3 and x1 = 2 (conflicts in x0).
    A1, b1 = np.array([[1.0, 0.0]]), np.array([1.0])
    A2, b2 = np.eye(2), np.array([3.0, 2.0])
    np.testing.assert_allclose(prioritized_solve([(A1, b1), (A2, b2)]), [1.0, 2.0])
    # reversed priority: task 2 alone is square and wins entirely
    np.testing.assert_allclose(prioritized_solve([(A2, b2), (A1, b1)]), [3.0, 2.0])


def test_three_levels_seven_columns_level3_acts_in_null_space():
    """With 7 columns and tasks of rows 3, 3, 7, Level 3 only moves x in the null space of 1-2."""
    rng = np.random.default_rng(3)
    A1, b1 = rng.normal(size=(3, 7)), rng.normal(size=3)
    A2, b2 = rng.normal(size=(3, 7)), rng.normal(size=3)
    A3, b3 = np.eye(7), rng.normal(size=7)
    x2 = prioritized_solve([(A1, b1), (A2, b2)])
    x3 = prioritized_solve([(A1, b1), (A2, b2), (A3, b3)])
    dx = x3 - x2
    np.testing.assert_allclose(A1 @ dx, 0.0, atol=1e-10)
    np.testing.assert_allclose(A2 @ dx, 0.0, atol=1e-10)
    # the null space of [A1; A2] is one-dimensional: dx = z zᵀ (b3 − x2)
    Z = null_basis(np.vstack([A1, A2]))
    assert Z.shape == (7, 1)
    np.testing.assert_allclose(dx, Z @ (Z.T @ (b3 - x2)), atol=1e-10)
    assert np.linalg.norm(dx) > 1e-3


def test_rcond_zeroes_near_singular_direction_diagonal():
    """With singular values 1 and 0.005, rcond 0.01 drops the small direction; 0.001 keeps it."""
    A = np.diag([1.0, 0.005])
    b = np.array([1.0, 1.0])
    # rcond = 0.01: 0.005 < 0.01*1 is zeroed -> x = [1/1, 0]
    np.testing.assert_allclose(prioritized_solve([(A, b)], rcond=0.01), [1.0, 0.0])
    np.testing.assert_allclose(prioritized_solve([(A, b)]), [1.0, 0.0])  # default 0.01
    # rcond = 0.001: 0.005 >= 0.001 is kept -> x = [1, 1/0.005] = [1, 200]
    np.testing.assert_allclose(prioritized_solve([(A, b)], rcond=0.001), [1.0, 200.0])


def test_rcond_zeroes_near_singular_direction_rotated():
    """The tolerance acts on singular directions, not coordinates: A = U diag(1, 0.005) Vᵀ."""
    c1, s1 = np.cos(0.5), np.sin(0.5)
    c2, s2 = np.cos(1.1), np.sin(1.1)
    U = np.array([[c1, -s1], [s1, c1]])
    V3 = np.array([[c2, -s2, 0.0], [s2, c2, 0.0], [0.0, 0.0, 1.0]])[:, :2]  # 3x2, orthonormal
    A = U @ np.diag([1.0, 0.005]) @ V3.T   # 2x3
    b = U @ np.array([1.0, 1.0])
    x_coarse = prioritized_solve([(A, b)], rcond=0.01)
    x_fine = prioritized_solve([(A, b)], rcond=0.001)
    # x = V [1/1, 0] and V [1/1, 1/0.005] = V [1, 200]
    np.testing.assert_allclose(V3.T @ x_coarse, [1.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(V3.T @ x_fine, [1.0, 200.0], atol=1e-9)
    np.testing.assert_allclose(x_coarse, V3[:, 0], atol=1e-9)


def test_pinv_svd_matches_numpy_and_zero_matrix():
    """pinv_svd equals numpy's pinv on a well-conditioned matrix and is zero for A = 0."""
    rng = np.random.default_rng(5)
    A = rng.normal(size=(4, 6))
    np.testing.assert_allclose(pinv_svd(A, rcond=1e-12), np.linalg.pinv(A), atol=1e-10)
    np.testing.assert_array_equal(pinv_svd(np.zeros((3, 5))), np.zeros((5, 3)))


def test_pinv_svd_rejects_bad_rcond():
    """rcond outside [0, 1) raises ValueError."""
    for bad in (-0.1, 1.0, 2.0):
        with pytest.raises(ValueError, match="rcond"):
            pinv_svd(np.eye(2), rcond=bad)


def test_zero_task_contributes_nothing():
    """A task with A = 0 leaves x and the projector unchanged."""
    A1, b1 = np.array([[1.0, 0.0, 0.0]]), np.array([2.0])
    x, (N1, N2) = prioritized_solve([(A1, b1), (np.zeros((2, 3)), np.ones(2))],
                                    return_projectors=True)
    np.testing.assert_allclose(x, [2.0, 0.0, 0.0])
    np.testing.assert_allclose(N2, N1)
    np.testing.assert_allclose(N1, np.diag([0.0, 1.0, 1.0]))


def test_shape_mismatch_raises():
    """Tasks whose A has the wrong column count, or b the wrong length, raise ValueError."""
    A1, b1 = np.ones((3, 7)), np.ones(3)
    with pytest.raises(ValueError, match="task 2"):
        prioritized_solve([(A1, b1), (np.ones((3, 6)), np.ones(3))])
    with pytest.raises(ValueError, match="task 1"):
        prioritized_solve([(A1, np.ones(4))])
    with pytest.raises(ValueError, match="task 3"):
        prioritized_solve([(A1, b1), (np.eye(7), np.ones(7)), (np.eye(7), np.ones(6))])
    with pytest.raises(ValueError):
        prioritized_solve([])


def test_projectors_idempotent_symmetric_and_annihilate_higher_tasks():
    """return_projectors gives N_i with N_i² = N_i, N_iᵀ = N_i, A_j N_i = 0 (j ≤ i), rank n − Σ."""
    rng = np.random.default_rng(11)
    A1, A2, A3 = rng.normal(size=(3, 7)), rng.normal(size=(2, 7)), np.eye(7)
    tasks = [(A1, rng.normal(size=3)), (A2, rng.normal(size=2)), (A3, rng.normal(size=7))]
    x, projectors = prioritized_solve(tasks, return_projectors=True)
    assert len(projectors) == 3
    np.testing.assert_allclose(x, prioritized_solve(tasks))
    expected_rank = [4, 2, 0]  # 7-3, 7-3-2, 0
    for i, N in enumerate(projectors):
        np.testing.assert_allclose(N @ N, N, atol=1e-10)
        np.testing.assert_allclose(N, N.T, atol=1e-10)
        np.testing.assert_allclose(np.trace(N), expected_rank[i], atol=1e-9)
        for A, _ in tasks[: i + 1]:
            np.testing.assert_allclose(A @ N, 0.0, atol=1e-10)
    # N_1 is the orthogonal projector onto null(A1): Z Zᵀ
    Z = null_basis(A1)
    np.testing.assert_allclose(projectors[0], Z @ Z.T, atol=1e-10)


@pytest.mark.parametrize("seed", range(6))
def test_fast_solve_agrees_with_the_recursion(seed):
    """prioritized_solve_fast (the solver system's path) gives prioritized_solve's x to
    rounding, and A_1's singular values, on controller-shaped tasks: full rank, a level 2
    nearly dependent on level 1 (a truncated singular value), a zero task, and A_3 = I."""
    from drake_polish.core.task_priority import prioritized_solve_fast
    rng = np.random.default_rng(seed)
    A1, A2 = rng.normal(size=(3, 7)), rng.normal(size=(3, 7))
    if seed % 3 == 1:
        A2[2] = 0.5 * A1[0] + 1e-4 * A2[1]
    if seed % 3 == 2:
        A2[:] = 0.0
    tasks = [(A1, rng.normal(size=3)), (A2, rng.normal(size=3)), (np.eye(7), rng.normal(size=7))]
    expected = prioritized_solve(tasks)
    x, s1 = prioritized_solve_fast([A for A, _ in tasks], [b for _, b in tasks])
    np.testing.assert_allclose(x, expected, rtol=0, atol=1e-12 * max(1.0, np.abs(expected).max()))
    np.testing.assert_allclose(s1, np.linalg.svd(A1, compute_uv=False), rtol=1e-14)
