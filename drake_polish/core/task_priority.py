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


def prioritized_solve_fast(As, bs, rcond: float = DEFAULT_RCOND):
    """prioritized_solve for the controller's tick: (x, singular values of A_1).

    The same recursion in fewer operations (it runs every control period), agreeing with
    prioritized_solve to rounding (tested):
    * no checks (shapes are fixed when the solver is built);
    * (A_i N)^+ r as V^T((U^T r)/s) from the SVD, without forming the pseudoinverse;
    * N_i = N_{i-1} - V_i^T V_i: (A_i N)^+ (A_i N) = V_i^T V_i projects onto the row space of
      A_i N_{i-1}, which lies in the range of the orthogonal projector N_{i-1};
    * a level whose A_i is the identity uses (I·N)^+ = N (N is an orthogonal projector);
    * the last level's projector is not formed.
    """
    n = As[0].shape[1]
    x = np.zeros(n)
    N = None
    s1 = None
    last = len(As) - 1
    for i, (A, b) in enumerate(zip(As, bs)):
        if N is not None and _is_identity(A):
            x = x + N @ (b - x)
            continue
        AN = A if N is None else A @ N
        U, s, Vt = _thin_svd(AN)
        if s1 is None:
            s1 = s
        if s[0] <= 1e-12:
            continue
        r = b - A @ x
        if s[-1] >= rcond * s[0]:  # all kept (the usual case): no masking
            V = Vt
            x = x + V.T @ ((U.T @ r) / s)
        else:
            keep = s >= rcond * s[0]
            V = Vt[keep]
            x = x + V.T @ ((U[:, keep].T @ r) / s[keep])
        if i < last:
            N = (_eye(n) if N is None else N) - V.T @ V
    return x, s1


_EYES = {}


def _eye(n):
    eye = _EYES.get(n)
    if eye is None:
        eye = _EYES[n] = np.eye(n)
        eye.flags.writeable = False
    return eye


def _is_identity(A) -> bool:
    return A.shape[0] == A.shape[1] and np.array_equal(A, _eye(A.shape[0]))


try:  # numpy's own gufunc behind np.linalg.svd(full_matrices=False), without its wrapper
    from numpy.linalg import _umath_linalg

    def _thin_svd(A):
        return _umath_linalg.svd_s(A, signature="d->ddd")
    _thin_svd(np.eye(2, 3))
except (ImportError, AttributeError, TypeError):  # another numpy: the public call
    def _thin_svd(A):
        return np.linalg.svd(A, full_matrices=False)
