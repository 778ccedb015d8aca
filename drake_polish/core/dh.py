"""The paper's DH model of the Sawyer (Section 7): GetDHParameters and GetRobotJacobian.

Used as an independent check of the MultibodyPlant model, and by `drake-polish fk`. The
pseudo-code's Jn row 1 reads U[2,3]; Paul's method (and a finite-difference check) needs
U[2,4], which is what this implements.
"""

import numpy as np

from drake_polish.core.angles import angular_velocity_map, paper_angles_from_rotation

# (theta offset, d, a, alpha) for joints 1..7: GetDHParameters.
SAWYER_DH = np.array([
    [0.0, 0.3159, 0.081, -np.pi / 2],
    [np.pi / 2, 0.1925, 0.0, np.pi / 2],
    [np.pi, 0.4, 0.0, np.pi / 2],
    [0.0, -0.1685, 0.0, -np.pi / 2],
    [np.pi, 0.4, 0.0, -np.pi / 2],
    [0.0, 0.1363, 0.0, np.pi / 2],
    [-1.7449, 0.1337, 0.0, 0.0],
])

# Section 8.1 home configuration (rad).
SAWYER_Q0 = np.array([0.003, -0.577, 0.002, 2.044, -0.067, 0.104, 3.382])


def dh_matrix(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha) (the matrix of GetRobotJacobian, line 5)."""
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array([
        [ct, -st * ca, st * sa, a * ct],
        [st, ct * ca, -ct * sa, a * st],
        [0.0, sa, ca, d],
        [0.0, 0.0, 0.0, 1.0],
    ])


def dh_forward_kinematics(q, dh=SAWYER_DH, X_N_E=None) -> np.ndarray:
    """X_0E: the pose of the end frame E (default: DH frame N) in DH frame 0."""
    X = np.eye(4)
    for qi, (offset, d, a, alpha) in zip(q, dh):
        X = X @ dh_matrix(qi + offset, d, a, alpha)
    return X if X_N_E is None else X @ X_N_E


def paper_robot_jacobian(q, dh=SAWYER_DH, X_N_E=None):
    """GetRobotJacobian(q, p): returns (p, J, Jn) for frame E (default: DH frame N).

    Jn is the geometric Jacobian expressed in E, [linear; angular], by Paul's method;
    J = [I 0; 0 M^-1] [R 0; 0 R] Jn is the analytic Jacobian of p = [x y z alpha beta gamma]
    with R = Rx(alpha) Ry(beta) Rz(gamma). An end frame E rigidly attached to DH frame N is
    handled by starting the backward recursion at U = X_N_E.
    """
    q = np.asarray(q, dtype=float)
    n = len(q)
    U = np.eye(4) if X_N_E is None else np.array(X_N_E, dtype=float)
    Jn = np.zeros((6, n))
    for i in range(n - 1, -1, -1):
        offset, d, a, alpha = dh[i]
        U = dh_matrix(q[i] + offset, d, a, alpha) @ U
        # U = X_{i-1,E}; joint i+1 rotates about z of DH frame i.
        px, py = U[0, 3], U[1, 3]
        Jn[0, i] = -U[0, 0] * py + U[1, 0] * px
        Jn[1, i] = -U[0, 1] * py + U[1, 1] * px
        Jn[2, i] = -U[0, 2] * py + U[1, 2] * px
        Jn[3:, i] = U[2, :3]
    R = U[:3, :3]
    angles = paper_angles_from_rotation(R)
    p = np.concatenate([U[:3, 3], angles])
    T = np.zeros((6, 6))
    T[:3, :3] = R
    T[3:, 3:] = np.linalg.solve(angular_velocity_map(angles[0], angles[1]), R)
    return p, T @ Jn, Jn
