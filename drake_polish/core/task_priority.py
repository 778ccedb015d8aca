"""Recursive task-priority redundancy resolution, eqs. (6)-(7) of the paper."""

from typing import Sequence, Tuple

import numpy as np

# Section 7: singular values below a hundredth of the largest are set to zero.
DEFAULT_RCOND = 0.01


def pinv_svd(A: np.ndarray, rcond: float = DEFAULT_RCOND) -> np.ndarray:
    """Moore-Penrose pseudoinverse by SVD, zeroing singular values below rcond·max (Sec. 7).

    A matrix whose largest singular value is zero (or below 1e-12) has a zero pseudoinverse.
    """
    A = np.atleast_2d(np.asarray(A, dtype=float))
    if not 0.0 <= rcond < 1.0:
        raise ValueError(f"rcond must lie in [0, 1), got {rcond}")
    U, s, Vt = np.linalg.svd(A, full_matrices=False)
    if s.size == 0 or s[0] <= 1e-12:
        return np.zeros((A.shape[1], A.shape[0]))
    keep = s >= rcond * s[0]
    return (Vt[keep].T / s[keep]) @ U[:, keep].T


def prioritized_solve(
    tasks: Sequence[Tuple[np.ndarray, np.ndarray]],
    rcond: float = DEFAULT_RCOND,
    return_projectors: bool = False,
):
    """Solves A_i x = b_i, i = 1..M, in strict priority order: eqs. (6)-(7).

        x_i = x_{i-1} + (A_i N_{i-1})^+ (b_i - A_i x_{i-1})
        N_i = N_{i-1} (I - (A_i N_{i-1})^+ (A_i N_{i-1})),   x_0 = 0, N_0 = I.

    Args:
        tasks: (A_i, b_i) pairs, highest priority first; every A_i has the same columns.
        rcond: relative tolerance of the pseudoinverse (Section 7: 0.01).
        return_projectors: also return [N_1, ..., N_M].

    Returns:
        x (the commanded joint acceleration q̈c), or (x, projectors).
    """
    if len(tasks) == 0:
        raise ValueError("prioritized_solve needs at least one task")
    n = np.atleast_2d(tasks[0][0]).shape[1]
    x = np.zeros(n)
    N = np.eye(n)
    projectors = []
    for i, (A, b) in enumerate(tasks):
        A = np.atleast_2d(np.asarray(A, dtype=float))
        b = np.asarray(b, dtype=float).reshape(-1)
        if A.shape[1] != n or A.shape[0] != b.size:
            raise ValueError(
                f"task {i + 1}: A is {A.shape[0]}x{A.shape[1]} and b has {b.size} rows; "
                f"expected A with {n} columns and as many rows as b")
        AN = A @ N
        AN_pinv = pinv_svd(AN, rcond)
        x = x + AN_pinv @ (b - A @ x)
        N = N @ (np.eye(n) - AN_pinv @ AN)
        projectors.append(N)
    return (x, projectors) if return_projectors else x
