"""The paper's orientation angles: R = Rx(alpha) · Ry(beta) · Rz(gamma).

This is the convention of the map M in the paper's GetRobotJacobian (Section 7), which its
ConvertQuaternionsToRPY inverts. It is not Drake's RollPitchYaw (Rz·Ry·Rx). With the tool
pointing down alpha sits near ±pi, so differences of angles must be wrapped.
"""

import numpy as np


def _rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def _ry(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1.0, 0], [-s, 0, c]])


def _rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def rotation_from_paper_angles(alpha: float, beta: float, gamma: float) -> np.ndarray:
    """R = Rx(alpha) Ry(beta) Rz(gamma)."""
    return _rx(alpha) @ _ry(beta) @ _rz(gamma)


def paper_angles_from_rotation(R: np.ndarray) -> np.ndarray:
    """[alpha, beta, gamma] with R = Rx(alpha) Ry(beta) Rz(gamma).

    Lines 3-12 of the paper's ConvertQuaternionsToRPY, applied to the rotation matrix.
    At the singularity (|R[2,2]| and |R[1,2]| both below 1e-6, beta = ±pi/2) alpha is
    set to zero as the paper does.
    """
    R = np.asarray(R, dtype=float)
    if abs(R[2, 2]) < 1e-6 and abs(R[1, 2]) < 1e-6:
        alpha = 0.0
        beta = np.arctan2(R[0, 2], R[2, 2])
        gamma = np.arctan2(R[1, 0], R[1, 1])
    else:
        alpha = np.arctan2(-R[1, 2], R[2, 2])
        beta = np.arctan2(R[0, 2], np.cos(alpha) * R[2, 2] - np.sin(alpha) * R[1, 2])
        gamma = np.arctan2(-R[0, 1], R[0, 0])
    return np.array([alpha, beta, gamma])


def angular_velocity_map(alpha: float, beta: float) -> np.ndarray:
    """M with omega = M [alpha_dot, beta_dot, gamma_dot] (GetRobotJacobian, line 8)."""
    return np.array([
        [1.0, 0.0, np.sin(beta)],
        [0.0, np.cos(alpha), -np.sin(alpha) * np.cos(beta)],
        [0.0, np.sin(alpha), np.cos(alpha) * np.cos(beta)],
    ])


def wrap_angle(angle):
    """Wraps angles (scalar or array) to [-pi, pi)."""
    return (np.asarray(angle) + np.pi) % (2.0 * np.pi) - np.pi
