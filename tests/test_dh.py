"""Unit tests of drake_polish.core.dh: GetDHParameters and GetRobotJacobian (Section 7)."""

import numpy as np

from drake_polish.core.angles import (
    paper_angles_from_rotation,
    rotation_from_paper_angles,
    wrap_angle,
)
from drake_polish.core.dh import (
    SAWYER_DH,
    SAWYER_Q0,
    dh_forward_kinematics,
    dh_matrix,
    paper_robot_jacobian,
)

# Joint limits from the facts file (rad), used to draw random configurations.
LOWER = np.array([-3.0503, -3.8095, -3.0426, -3.0439, -2.9761, -2.9761, -4.7124])
UPPER = np.array([3.0503, 2.2736, 3.0426, 3.0439, 2.9761, 2.9761, 4.7124])
H = 1e-6


def vee(S):
    return np.array([S[2, 1], S[0, 2], S[1, 0]])


def homogeneous(R=np.eye(3), p=np.zeros(3)):
    X = np.eye(4)
    X[:3, :3] = R
    X[:3, 3] = p
    return X


def random_configurations(seed, n):
    rng = np.random.default_rng(seed)
    qs = rng.uniform(LOWER, UPPER, size=(n, 7))
    # keep away from β = ±π/2, where M (and so J) is singular
    keep = [q for q in qs if abs(np.cos(paper_angles_from_rotation(
        dh_forward_kinematics(q)[:3, :3])[1])) > 0.2]
    return keep


def fd_tool_jacobian(q, X_N_E=None):
    """Jn by central differences of the pose, in the end frame: [Rᵀ dp/dq; (Rᵀ dR/dq)^∨]."""
    X = dh_forward_kinematics(q, X_N_E=X_N_E)
    R = X[:3, :3]
    J = np.zeros((6, len(q)))
    for i in range(len(q)):
        dq = np.zeros(len(q))
        dq[i] = H
        Xp = dh_forward_kinematics(q + dq, X_N_E=X_N_E)
        Xm = dh_forward_kinematics(q - dq, X_N_E=X_N_E)
        J[:3, i] = R.T @ (Xp[:3, 3] - Xm[:3, 3]) / (2 * H)
        J[3:, i] = vee(R.T @ (Xp[:3, :3] - Xm[:3, :3]) / (2 * H))
    return J


def pose(q, X_N_E=None):
    X = dh_forward_kinematics(q, X_N_E=X_N_E)
    return np.concatenate([X[:3, 3], paper_angles_from_rotation(X[:3, :3])])


def fd_analytic_jacobian(q, X_N_E=None):
    """J = ∂p/∂q by central differences of p = [position, paper angles] (angles wrapped)."""
    J = np.zeros((6, len(q)))
    for i in range(len(q)):
        dq = np.zeros(len(q))
        dq[i] = H
        d = pose(q + dq, X_N_E) - pose(q - dq, X_N_E)
        d[3:] = wrap_angle(d[3:])
        J[:, i] = d / (2 * H)
    return J


def paul_tool_jacobian(q, typo=False):
    """Paul's backward recursion written out here from the pseudo-code (1-based → 0-based).

    Row 1 is −U[1,1]U[2,4] + U[2,1]U[1,4]; with typo=True it is the printed
    −U[1,1]U[2,3] + U[2,1]U[1,4].
    """
    U = np.eye(4)
    Jn = np.zeros((6, 7))
    for i in range(6, -1, -1):
        offset, d, a, alpha = SAWYER_DH[i]
        U = dh_matrix(q[i] + offset, d, a, alpha) @ U
        py_or_typo = U[1, 2] if typo else U[1, 3]
        Jn[0, i] = -U[0, 0] * py_or_typo + U[1, 0] * U[0, 3]
        Jn[1, i] = -U[0, 1] * U[1, 3] + U[1, 1] * U[0, 3]
        Jn[2, i] = -U[0, 2] * U[1, 3] + U[1, 2] * U[0, 3]
        Jn[3:, i] = U[2, :3]
    return Jn


def test_dh_table_and_home_match_facts():
    """SAWYER_DH and SAWYER_Q0 hold the paper's GetDHParameters table and Section 8.1's q0."""
    expected = [
        [0.0, 0.3159, 0.081, -np.pi / 2],
        [np.pi / 2, 0.1925, 0.0, np.pi / 2],
        [np.pi, 0.4, 0.0, np.pi / 2],
        [0.0, -0.1685, 0.0, -np.pi / 2],
        [np.pi, 0.4, 0.0, -np.pi / 2],
        [0.0, 0.1363, 0.0, np.pi / 2],
        [-1.7449, 0.1337, 0.0, 0.0],
    ]
    np.testing.assert_array_equal(SAWYER_DH, expected)
    np.testing.assert_array_equal(SAWYER_Q0, [0.003, -0.577, 0.002, 2.044, -0.067, 0.104, 3.382])


def test_dh_matrix_is_rz_tz_tx_rx():
    """dh_matrix(θ, d, a, α) = Rz(θ)·Tz(d)·Tx(a)·Rx(α) from elementary transforms."""
    theta, d, a, alpha = 0.7, 0.3, -0.2, -1.1
    c, s = np.cos(theta), np.sin(theta)
    Rz = homogeneous(np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]]))
    ca, sa = np.cos(alpha), np.sin(alpha)
    Rx = homogeneous(np.array([[1.0, 0, 0], [0, ca, -sa], [0, sa, ca]]))
    Tz = homogeneous(p=[0, 0, d])
    Tx = homogeneous(p=[a, 0, 0])
    np.testing.assert_allclose(dh_matrix(theta, d, a, alpha), Rz @ Tz @ Tx @ Rx, atol=1e-15)


def test_flange_at_home_position_and_pointing_down():
    """At q0 the flange sits at about (0.448, 0.161, 0.002) m with its z axis pointing down."""
    X = dh_forward_kinematics(SAWYER_Q0)
    np.testing.assert_allclose(X[:3, 3], [0.448, 0.161, 0.002], atol=1e-3)
    assert X[:3, 2] @ np.array([0.0, 0.0, -1.0]) > 0.9999
    p, _, _ = paper_robot_jacobian(SAWYER_Q0)
    assert abs(abs(p[3]) - np.pi) < 0.01  # α near ±π with the tool pointing down


def test_forward_kinematics_end_frame_offset():
    """dh_forward_kinematics with X_N_E is X_0N·X_N_E."""
    X_N_E = homogeneous(rotation_from_paper_angles(0.1, 0.2, 0.3), [0.01, -0.02, 0.05])
    np.testing.assert_allclose(dh_forward_kinematics(SAWYER_Q0, X_N_E=X_N_E),
                               dh_forward_kinematics(SAWYER_Q0) @ X_N_E, atol=1e-15)


def test_zero_configuration_first_joint_geometry():
    """Rotating joint 1 alone rotates the flange position about the base z axis."""
    q = np.zeros(7)
    p0 = dh_forward_kinematics(q)[:3, 3]
    q[0] = 0.5
    p1 = dh_forward_kinematics(q)[:3, 3]
    c, s = np.cos(0.5), np.sin(0.5)
    np.testing.assert_allclose(p1, np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ p0,
                               atol=1e-12)


def test_tool_jacobian_matches_finite_differences_at_home():
    """Jn (tool frame, [linear; angular]) matches central differences of the FK at q0."""
    _, _, Jn = paper_robot_jacobian(SAWYER_Q0)
    np.testing.assert_allclose(Jn, fd_tool_jacobian(SAWYER_Q0), atol=1e-6)


def test_tool_jacobian_matches_finite_differences_random():
    """Jn matches central differences of the FK at random seeded configurations."""
    for q in random_configurations(1, 25):
        _, _, Jn = paper_robot_jacobian(q)
        np.testing.assert_allclose(Jn, fd_tool_jacobian(q), atol=1e-6)


def test_tool_jacobian_with_end_frame_offset():
    """Jn for an end frame E rigidly offset from the flange matches finite differences."""
    X_N_E = homogeneous(rotation_from_paper_angles(0.2, -0.1, 0.4), [0.02, 0.01, 0.06])
    for q in [SAWYER_Q0] + random_configurations(2, 5):
        _, _, Jn = paper_robot_jacobian(q, X_N_E=X_N_E)
        np.testing.assert_allclose(Jn, fd_tool_jacobian(q, X_N_E), atol=1e-6)


def test_analytic_jacobian_matches_pose_derivative_at_home():
    """J matches the numeric derivative of p = [position, paper angles] at q0 (α near ±π)."""
    _, J, _ = paper_robot_jacobian(SAWYER_Q0)
    np.testing.assert_allclose(J, fd_analytic_jacobian(SAWYER_Q0), atol=1e-6)


def test_analytic_jacobian_matches_pose_derivative_random():
    """J matches the numeric derivative of p at random seeded configurations."""
    for q in random_configurations(3, 25):
        _, J, _ = paper_robot_jacobian(q)
        np.testing.assert_allclose(J, fd_analytic_jacobian(q), atol=1e-6)


def test_analytic_jacobian_with_end_frame_offset():
    """J for an offset end frame matches the numeric derivative of that frame's pose."""
    X_N_E = homogeneous(rotation_from_paper_angles(0.2, -0.1, 0.4), [0.02, 0.01, 0.06])
    for q in [SAWYER_Q0] + random_configurations(4, 5):
        _, J, _ = paper_robot_jacobian(q, X_N_E=X_N_E)
        np.testing.assert_allclose(J, fd_analytic_jacobian(q, X_N_E), atol=1e-6)


def test_returned_pose_is_position_and_paper_angles():
    """paper_robot_jacobian's p is [FK position, paper angles of the FK rotation]."""
    for q in [SAWYER_Q0] + random_configurations(5, 5):
        p, _, _ = paper_robot_jacobian(q)
        np.testing.assert_allclose(p, pose(q), atol=1e-12)


def test_pseudo_code_typo_u23_fails_finite_differences():
    """Row 1 with the printed U[2,3] disagrees with finite differences; U[2,4] agrees."""
    for q in [SAWYER_Q0] + random_configurations(6, 5):
        fd = fd_tool_jacobian(q)
        correct = paul_tool_jacobian(q, typo=False)
        wrong = paul_tool_jacobian(q, typo=True)
        # the test's own recursion reproduces the core's (so only the typo differs)
        np.testing.assert_allclose(correct, paper_robot_jacobian(q)[2], atol=1e-12)
        np.testing.assert_allclose(correct, fd, atol=1e-6)
        assert np.max(np.abs(wrong[0] - fd[0])) > 1e-2
        np.testing.assert_allclose(wrong[1:], fd[1:], atol=1e-6)  # only row 1 is affected

