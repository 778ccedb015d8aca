"""The surface-treatment constraints, eqs. (22)-(25)."""

import numpy as np

# Indices into F = [Fx Fy Fz Fα Fβ Fγ] of the constrained components (eqs. 23-25).
CONSTRAINED_COMPONENTS = (2, 3, 4)


def constraint_sigma(F: np.ndarray, fz_ref: float) -> np.ndarray:
    """σ = [Fz - Fz,ref, Fα, Fβ]: eqs. (23)-(25).

    Args:
        F: the 6-vector [Fx Fy Fz Fα Fβ Fγ] in the tool frame (N, N·m).
        fz_ref: the desired normal force Fz,ref (N), in the same sign convention as F.
    """
    F = np.asarray(F, dtype=float)
    if F.shape != (6,):
        raise ValueError(f"F must be a 6-vector, got shape {F.shape}")
    return np.array([F[2] - fz_ref, F[3], F[4]])


def modified_constraint(sigma, sigma_prev, kc, ts: float) -> np.ndarray:
    """φ = σ + Kc·σ̇ with σ̇ by backward difference (σ - σ_prev)/Ts: eq. (22), Sec. 4.4.

    Args:
        sigma, sigma_prev: σ now and one control period earlier.
        kc: the approaching parameters K_c,i (s), scalar or one per constraint.
        ts: the control period Ts (s).
    """
    if ts <= 0:
        raise ValueError(f"the control period must be positive, got {ts}")
    sigma = np.asarray(sigma, dtype=float)
    sigma_prev = np.asarray(sigma_prev, dtype=float)
    kc = np.asarray(kc, dtype=float)
    if sigma_prev.shape != sigma.shape:
        raise ValueError(f"sigma_prev has shape {sigma_prev.shape}, sigma {sigma.shape}")
    if kc.ndim != 0 and kc.shape != sigma.shape:
        raise ValueError(f"kc must be a scalar or of sigma's shape {sigma.shape}, "
                         f"got {kc.shape}")
    return sigma + kc * (sigma - sigma_prev) / ts
