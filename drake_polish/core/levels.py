"""The three acceleration tasks A_i q̈c = b_i of the controller: eqs. (27)-(31)."""

from typing import Sequence

import numpy as np

from drake_polish.core.angles import wrap_angle

# The components of the paper's pose p = [x y z α β γ], in order.
POSE_AXES = ("x", "y", "z", "alpha", "beta", "gamma")
# Rows of Jn = [linear; angular] (tool frame) the three constraints act on: z, ωx, ωy.
LEVEL1_JN_ROWS = (2, 3, 4)


def level1_matrix(Jn, kc) -> np.ndarray:
    """A1 = Kc·Jn[z, ωx, ωy] (eq. 27): the three constrained rows of Jn = [linear; angular]."""
    kc = np.broadcast_to(np.asarray(kc, dtype=float), (3,))
    return kc[:, None] * np.asarray(Jn, dtype=float)[list(LEVEL1_JN_ROWS), :]


def sliding_mode_force_task(Jn, kc, phi, switching_gain, constraint_gradient_sign=-1.0):
    """Level 1: A1 = Kc·Jn[z, ωx, ωy], b1 = -s·W̄·sign(φ)·u⁺: eqs. (27)-(28).

    Eq. (27) as printed assumes each σ_i grows when the tool moves along (or turns about)
    its own axis, i.e. s = ∂σ/∂(motion) / K_s = +1. With drake_polish's sensor convention
    (F is the wrench the environment applies to the tool, z out of the tool face into the
    work) pressing deeper makes Fz more negative and tilting about +x makes Fα more
    negative, so s = -1 and b1 = +W̄·sign(φ)·u⁺. Derivation: L_g φ = s·Kc·K_s·Jn rows, and
    eq. (10) L_g φ u = -W sign(φ) u⁺ with W̄ = W/K_s gives Kc Jn q̈c = -s W̄ sign(φ) u⁺.

    Args:
        Jn: 6xN geometric Jacobian in the tool frame, [linear; angular].
        kc: K_c,i (s), scalar or three values.
        phi: the three modified constraints φ.
        switching_gain: the effective gain of each constraint, W̄_i·u⁺ (3 values, ≥ 0).
        constraint_gradient_sign: s above, +1 (paper as printed) or -1 (drake_polish).

    Returns:
        (A1, b1) with A1 3xN.
    """
    if constraint_gradient_sign not in (1.0, -1.0, 1, -1):
        raise ValueError(
            f"constraint_gradient_sign must be +1 or -1, got {constraint_gradient_sign}")
    b1 = -constraint_gradient_sign * np.asarray(switching_gain) * np.sign(phi)
    return level1_matrix(Jn, kc), b1


def axes_to_rows(axes: Sequence[str]) -> list:
    """Row indices of POSE_AXES named in ``axes`` (in pose order)."""
    unknown = [a for a in axes if a not in POSE_AXES]
    if unknown or len(axes) == 0:
        raise ValueError(
            f"tracked axes must be a non-empty subset of {list(POSE_AXES)}, got {list(axes)}")
    return [i for i, a in enumerate(POSE_AXES) if a in axes]


def pose_error(p_ref, p) -> np.ndarray:
    """e = p_ref - p with the three angle differences wrapped to [-pi, pi)."""
    e = np.asarray(p_ref, dtype=float) - np.asarray(p, dtype=float)
    e[3:] = wrap_angle(e[3:])
    return e


def tracking_task(J, Jdot, qdot, p, p_ref, pdot_ref, pddot_ref, k_tv, k_tp,
                  rows=range(6)):
    """Level 2: A2 = J, b2 = p̈ref + K_T,v·ė + K_T,p·e - J̇·q̇, e = p_ref - p: eqs. (29)-(30).

    The pseudo-code's line 9 writes (ṗ - ṗref) and (p - pref), the opposite sign of eq.
    (30), which makes the tracking loop unstable; this follows eq. (30).

    Args:
        J, Jdot: 6xN analytic Jacobian of p and its time derivative.
        qdot: joint velocities (rad/s).
        p, p_ref, pdot_ref, pddot_ref: pose [x y z α β γ] (m, rad), reference and its
            first two derivatives.
        k_tv, k_tp: K_T,v (1/s) and K_T,p (1/s²).
        rows: which components of p the task tracks (default: all six, as eq. 29).

    Returns:
        (A2, b2).
    """
    rows = list(rows)
    J = np.asarray(J, dtype=float)
    e = pose_error(p_ref, p)
    edot = np.asarray(pdot_ref, dtype=float) - J @ qdot
    b2 = np.asarray(pddot_ref, dtype=float) + k_tv * edot + k_tp * e - np.asarray(Jdot) @ qdot
    return J[rows, :], b2[rows]


def home_configuration_task(q, qdot, q0, k3v, k3p):
    """Level 3: A3 = I, b3 = -K3,v·q̇ + K3,p·(q0 - q): eq. (31).

    Args: q, qdot, q0 in rad and rad/s; k3v (1/s) and k3p (1/s²).
    """
    q = np.asarray(q, dtype=float)
    return np.eye(q.size), -k3v * np.asarray(qdot) + k3p * (np.asarray(q0) - q)
