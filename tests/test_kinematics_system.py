"""Tests of drake_polish.systems.kinematics.ToolKinematics against the paper's DH model."""

import numpy as np
import pytest

from drake_polish.core.angles import paper_angles_from_rotation, wrap_angle
from drake_polish.core.dh import SAWYER_Q0, dh_forward_kinematics, paper_robot_jacobian
from drake_polish.cell import BASE_FRAME, TCP_FRAME, MakeArmPlant
from drake_polish.systems.kinematics import ToolKinematics

FLANGE = "right_hand"  # DH frame 7
LOWER = np.array([-3.0503, -3.8095, -3.0426, -3.0439, -2.9761, -2.9761, -4.7124])
UPPER = np.array([3.0503, 2.2736, 3.0426, 3.0439, 2.9761, 2.9761, 4.7124])


@pytest.fixture(scope="module")
def plant():
    return MakeArmPlant()


@pytest.fixture(scope="module")
def X_N_E(plant):
    """The flange-to-TCP transform, read from the plant."""
    context = plant.CreateDefaultContext()
    return plant.CalcRelativeTransform(context, plant.GetFrameByName(FLANGE),
                                       plant.GetFrameByName(TCP_FRAME)).GetAsMatrix4()


def random_configurations(seed, n):
    """n seeded joint configurations within the limits, away from β = ±π/2."""
    rng = np.random.default_rng(seed)
    qs = []
    while len(qs) < n:
        q = rng.uniform(LOWER, UPPER)
        beta = paper_angles_from_rotation(dh_forward_kinematics(q)[:3, :3])[1]
        if abs(np.cos(beta)) > 0.2:
            qs.append(q)
    return qs


CONFIGURATIONS = [SAWYER_Q0] + random_configurations(20240, 2)


def outputs(system, context, q, qdot=None):
    qdot = np.zeros(7) if qdot is None else qdot
    system.get_input_port().FixValue(context, np.concatenate([q, qdot]))
    p = system.GetOutputPort("pose").Eval(context).copy()
    J = system.GetOutputPort("J").Eval(context).reshape(6, 7).copy()
    Jn = system.GetOutputPort("Jn").Eval(context).reshape(6, 7).copy()
    return p, J, Jn


def assert_pose_close(p, p_expected, atol):
    d = np.asarray(p) - np.asarray(p_expected)
    d[3:] = wrap_angle(d[3:])
    np.testing.assert_allclose(d, np.zeros(6), rtol=0, atol=atol)


def test_tcp_is_31_6_mm_along_the_flange_z_axis(plant, X_N_E):
    """The plant's flange-to-TCP transform is a pure 31.6 mm (21.6 + 10 mm) shift along z."""
    context = plant.CreateDefaultContext()
    X_F_S = plant.CalcRelativeTransform(context, plant.GetFrameByName(FLANGE),
                                        plant.GetFrameByName("tool_side"))
    X_S_T = plant.CalcRelativeTransform(context, plant.GetFrameByName("tool_side"),
                                        plant.GetFrameByName(TCP_FRAME))
    np.testing.assert_allclose(X_F_S.translation(), [0, 0, 0.0216], atol=1e-15)
    np.testing.assert_allclose(X_S_T.translation(), [0, 0, 0.010], atol=1e-15)
    np.testing.assert_allclose(X_N_E[:3, :3], np.eye(3), atol=1e-15)
    np.testing.assert_allclose(X_N_E[:3, 3], [0, 0, 0.0316], atol=1e-15)


@pytest.mark.parametrize("q", CONFIGURATIONS, ids=["q0", "random1", "random2"])
def test_outputs_equal_paper_robot_jacobian(plant, X_N_E, q):
    """p, J, Jn equal the paper's GetRobotJacobian with X_N_E = flange-to-TCP (1e-9, 1e-8)."""
    system = ToolKinematics(plant, TCP_FRAME, BASE_FRAME)
    context = system.CreateDefaultContext()
    p, J, Jn = outputs(system, context, q)
    p_dh, J_dh, Jn_dh = paper_robot_jacobian(q, X_N_E=X_N_E)
    assert_pose_close(p, p_dh, 1e-9)
    np.testing.assert_allclose(J, J_dh, rtol=0, atol=1e-8)
    np.testing.assert_allclose(Jn, Jn_dh, rtol=0, atol=1e-8)


@pytest.mark.parametrize("q", CONFIGURATIONS, ids=["q0", "random1", "random2"])
def test_J_qdot_is_the_finite_difference_of_the_pose_output(plant, q):
    """J·q̇ equals the central difference of the pose output along q̇ (ṗ = J q̇, eq. 2)."""
    system = ToolKinematics(plant, TCP_FRAME, BASE_FRAME)
    context = system.CreateDefaultContext()
    qdot = np.random.default_rng(7).uniform(-1, 1, 7)
    _, J, _ = outputs(system, context, q)
    eps = 1e-6
    p_plus, _, _ = outputs(system, context, q + eps * qdot)
    p_minus, _, _ = outputs(system, context, q - eps * qdot)
    d = p_plus - p_minus
    d[3:] = wrap_angle(d[3:])
    np.testing.assert_allclose(J @ qdot, d / (2 * eps), rtol=0, atol=1e-7)


def test_Jn_qdot_is_the_tool_frame_twist_by_finite_differences(plant, X_N_E):
    """Jn·q̇ = [Rᵀ ṗ_xyz; (Rᵀ Ṙ)^∨], the twist in the tool frame, by central differences."""
    system = ToolKinematics(plant, TCP_FRAME, BASE_FRAME)
    context = system.CreateDefaultContext()
    q = CONFIGURATIONS[1]
    qdot = np.random.default_rng(8).uniform(-1, 1, 7)
    _, _, Jn = outputs(system, context, q)
    eps = 1e-6
    X = dh_forward_kinematics(q, X_N_E=X_N_E)
    Xp = dh_forward_kinematics(q + eps * qdot, X_N_E=X_N_E)
    Xm = dh_forward_kinematics(q - eps * qdot, X_N_E=X_N_E)
    R = X[:3, :3]
    v = R.T @ (Xp[:3, 3] - Xm[:3, 3]) / (2 * eps)
    S = R.T @ (Xp[:3, :3] - Xm[:3, :3]) / (2 * eps)
    w = np.array([S[2, 1], S[0, 2], S[1, 0]])
    np.testing.assert_allclose(Jn @ qdot, np.concatenate([v, w]), rtol=0, atol=1e-6)


def test_outputs_follow_a_new_q_in_the_same_context(plant, X_N_E):
    """After the arm state changes, the outputs are those of the new q (no stale cache)."""
    system = ToolKinematics(plant, TCP_FRAME, BASE_FRAME)
    context = system.CreateDefaultContext()
    outputs(system, context, CONFIGURATIONS[0])
    p, J, Jn = outputs(system, context, CONFIGURATIONS[2])
    p_dh, J_dh, Jn_dh = paper_robot_jacobian(CONFIGURATIONS[2], X_N_E=X_N_E)
    assert_pose_close(p, p_dh, 1e-9)
    np.testing.assert_allclose(J, J_dh, rtol=0, atol=1e-8)
    np.testing.assert_allclose(Jn, Jn_dh, rtol=0, atol=1e-8)


def test_outputs_ignore_the_joint_velocities(plant):
    """The outputs depend on q only, not on the q̇ half of arm_state."""
    system = ToolKinematics(plant, TCP_FRAME, BASE_FRAME)
    context = system.CreateDefaultContext()
    still = outputs(system, context, SAWYER_Q0, np.zeros(7))
    moving = outputs(system, context, SAWYER_Q0, np.linspace(-1, 1, 7))
    for a, b in zip(still, moving):
        np.testing.assert_array_equal(a, b)
