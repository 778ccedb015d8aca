"""Unit tests of drake_polish.core.constraints (eqs. 22-25) and core.levels (eqs. 27-31)."""

import numpy as np
import pytest

from drake_polish.core.angles import wrap_angle
from drake_polish.core.constraints import (
    CONSTRAINED_COMPONENTS,
    constraint_sigma,
    modified_constraint,
)
from drake_polish.core.levels import (
    LEVEL1_JN_ROWS,
    POSE_AXES,
    axes_to_rows,
    home_configuration_task,
    pose_error,
    sliding_mode_force_task,
    tracking_task,
)
from drake_polish.core.task_priority import prioritized_solve


# ============================================================================ constraints

def test_sigma_is_fz_minus_ref_and_two_torques():
    """σ = [Fz − Fz,ref, Fα, Fβ] (eqs. 23-25) picks components 2, 3, 4 of F."""
    F = np.array([1.0, 2.0, -20.0, 0.3, -0.4, 5.0])
    # Fz - Fz,ref = -20 - (-15) = -5 ; Fα = 0.3 ; Fβ = -0.4  (Fx, Fy, Fγ ignored)
    np.testing.assert_allclose(constraint_sigma(F, -15.0), [-5.0, 0.3, -0.4])
    assert CONSTRAINED_COMPONENTS == (2, 3, 4)


def test_phi_scalar_kc_hand_numbers():
    """φ = σ + Kc(σ − σ_prev)/Ts (eq. 22 with backward difference) for scalar Kc."""
    sigma = np.array([-5.0, 0.3, -0.4])
    sigma_prev = np.array([-4.0, 0.1, -0.4])
    # (σ − σ_prev)/Ts = [-1, 0.2, 0]/0.02 = [-50, 10, 0]; *0.15 = [-7.5, 1.5, 0]
    # φ = [-5 - 7.5, 0.3 + 1.5, -0.4 + 0] = [-12.5, 1.8, -0.4]
    np.testing.assert_allclose(modified_constraint(sigma, sigma_prev, 0.15, 0.02),
                               [-12.5, 1.8, -0.4])


def test_phi_per_constraint_kc_hand_numbers():
    """φ uses one K_c,i per constraint when Kc is a 3-vector."""
    sigma = np.array([-5.0, 0.3, -0.4])
    sigma_prev = np.array([-4.0, 0.1, -0.5])
    # rates [-50, 10, 5]; Kc∘rates = [0.1*-50, 0.2*10, 0.3*5] = [-5, 2, 1.5]
    # φ = [-10, 2.3, 1.1]
    np.testing.assert_allclose(
        modified_constraint(sigma, sigma_prev, [0.1, 0.2, 0.3], 0.02), [-10.0, 2.3, 1.1])


def test_phi_equals_sigma_when_unchanged():
    """φ = σ when σ did not change over the period."""
    s = np.array([1.5, -0.2, 0.0])
    np.testing.assert_allclose(modified_constraint(s, s.copy(), 0.15, 0.02), s)


@pytest.mark.parametrize("F", [np.zeros(5), np.zeros(7), np.zeros((6, 1)), np.zeros((2, 3))])
def test_sigma_rejects_bad_force_shape(F):
    """constraint_sigma raises ValueError unless F is a 6-vector."""
    with pytest.raises(ValueError, match="6-vector"):
        constraint_sigma(F, -15.0)


@pytest.mark.parametrize("ts", [0.0, -0.02])
def test_phi_rejects_non_positive_period(ts):
    """modified_constraint raises ValueError for Ts ≤ 0."""
    with pytest.raises(ValueError, match="period"):
        modified_constraint(np.zeros(3), np.zeros(3), 0.15, ts)


@pytest.mark.parametrize("sigma_prev, kc", [
    (np.zeros(2), 0.15),          # σ_prev shorter than σ
    (np.zeros(1), 0.15),          # would broadcast silently
    (np.zeros(3), [0.1, 0.2]),    # two Kc for three constraints
    (np.zeros(3), np.full((3, 1), 0.15)),  # would broadcast to 3x3
])
def test_phi_rejects_bad_shapes(sigma_prev, kc):
    """modified_constraint raises ValueError when σ_prev or Kc does not match σ's shape."""
    with pytest.raises(ValueError):
        modified_constraint(np.array([1.0, 2.0, 3.0]), sigma_prev, kc, 0.02)


# ============================================================================ Level 1

def test_level1_rows_are_kc_times_jn_z_wx_wy():
    """A1 rows are Kc·Jn rows 2 (z linear), 3 and 4 (x, y angular) of Jn = [linear; angular]."""
    Jn = np.arange(42, dtype=float).reshape(6, 7)  # row r holds 7r .. 7r+6
    A1, _ = sliding_mode_force_task(Jn, 0.15, np.ones(3), np.ones(3))
    assert LEVEL1_JN_ROWS == (2, 3, 4)
    assert A1.shape == (3, 7)
    # row 2 = [14..20]*0.15, row 3 = [21..27]*0.15, row 4 = [28..34]*0.15
    np.testing.assert_allclose(A1[0], 0.15 * np.arange(14, 21))
    np.testing.assert_allclose(A1[1], 0.15 * np.arange(21, 28))
    np.testing.assert_allclose(A1[2], 0.15 * np.arange(28, 35))


def test_level1_per_constraint_kc():
    """A1 scales each selected Jn row by its own K_c,i."""
    Jn = np.ones((6, 2))
    A1, _ = sliding_mode_force_task(Jn, [0.1, 0.2, 0.3], np.ones(3), np.ones(3))
    np.testing.assert_allclose(A1, [[0.1, 0.1], [0.2, 0.2], [0.3, 0.3]])


def test_level1_b1_sign_plus_one_is_eq27_as_printed():
    """With constraint_gradient_sign = +1, b1 = −W̄·sign(φ)·u⁺ (eq. 27 as printed)."""
    phi = np.array([2.0, -0.5, 0.0])
    gain = np.array([0.0084, 0.84, 0.84])
    _, b1 = sliding_mode_force_task(np.eye(6), 0.15, phi, gain, constraint_gradient_sign=+1)
    # -[0.0084*1, 0.84*(-1), 0.84*0] = [-0.0084, 0.84, 0]
    np.testing.assert_allclose(b1, [-0.0084, 0.84, 0.0])


def test_level1_b1_sign_minus_one_flips():
    """With constraint_gradient_sign = −1 (the default), b1 = +W̄·sign(φ)·u⁺."""
    phi = np.array([2.0, -0.5, 0.0])
    gain = np.array([0.0084, 0.84, 0.84])
    _, b1 = sliding_mode_force_task(np.eye(6), 0.15, phi, gain, constraint_gradient_sign=-1)
    np.testing.assert_allclose(b1, [0.0084, -0.84, 0.0])
    _, b1_default = sliding_mode_force_task(np.eye(6), 0.15, phi, gain)
    np.testing.assert_allclose(b1_default, [0.0084, -0.84, 0.0])


@pytest.mark.parametrize("bad", [0.0, 2.0, -0.5])
def test_level1_rejects_other_signs(bad):
    """constraint_gradient_sign other than ±1 raises ValueError."""
    with pytest.raises(ValueError, match="constraint_gradient_sign"):
        sliding_mode_force_task(np.eye(6), 0.15, np.ones(3), np.ones(3), bad)


def simulate_spring_press(sign, fz_start, k=5000.0, steps=500):
    """1-DoF tool pressing a spring; returns the Fz history.

    The tool sits at z (along its own axis, into the work); the sensor reads
    Fz = −k·max(0, z − z_s) (pressing makes Fz more negative). One joint moves the tool
    along z: Jn = [0 0 1 0 0 0]ᵀ. Each period: σ, φ (eq. 22), Level 1 (eq. 27) solved by
    the task-priority solver, then the double integrator at Ts = 0.02.
    """
    ts, kc, fz_ref, z_s = 0.02, 0.15, -15.0, 0.0
    gain = np.array([0.01 * 0.84, 0.84, 0.84])  # W̄·u⁺, so W̄_z u⁺ = 0.0084
    Jn = np.array([[0.0], [0.0], [1.0], [0.0], [0.0], [0.0]])
    z, zdot = z_s - fz_start / k, 0.0
    sigma_prev, history = None, []
    for _ in range(steps):
        F = np.zeros(6)
        F[2] = -k * max(0.0, z - z_s)
        sigma = constraint_sigma(F, fz_ref)
        sigma_prev = sigma if sigma_prev is None else sigma_prev
        phi = modified_constraint(sigma, sigma_prev, kc, ts)
        sigma_prev = sigma
        A1, b1 = sliding_mode_force_task(Jn, kc, phi, gain, constraint_gradient_sign=sign)
        qddot = prioritized_solve([(A1, b1)])
        zdot += ts * qddot[0]
        z += ts * zdot
        history.append(F[2])
    return np.array(history)


@pytest.mark.parametrize("fz_start", [-10.0, -20.0, 0.0])
def test_level1_gradient_sign_minus_one_converges_on_spring(fz_start):
    """With sign −1 and Fz = −k·max(0, z − z_s), the closed loop settles within a band of −15 N."""
    F = simulate_spring_press(-1, fz_start)
    tail = F[-100:]  # last 2 s of 10 s
    assert np.all(np.abs(tail + 15.0) < 0.5), (tail.min(), tail.max())


def test_level1_gradient_sign_plus_one_diverges_on_spring():
    """With sign +1 (eq. 27 as printed) on the same sensor convention, Fz runs away from −15 N."""
    # from -10 N: the tool backs off and loses contact (Fz -> 0)
    F = simulate_spring_press(+1, -10.0)
    assert np.all(np.abs(F[-100:] + 15.0) > 10.0)
    np.testing.assert_allclose(F[-1], 0.0, atol=1e-12)
    # from -20 N: the tool presses ever deeper (Fz -> -inf)
    F = simulate_spring_press(+1, -20.0)
    assert F[-1] < -100.0
    assert np.all(np.diff(F[10:]) <= 0.0)


# ============================================================================ Level 2

def test_pose_error_wraps_angles_across_pi():
    """e_α = wrap((π − 0.01) − (−π + 0.01)) = −0.02, not 2π − 0.02; positions are not wrapped."""
    p_ref = np.array([4.0, 0.0, 0.0, np.pi - 0.01, 0.0, -np.pi + 0.1])
    p = np.array([-3.0, 0.0, 0.0, -np.pi + 0.01, 0.0, np.pi - 0.1])
    e = pose_error(p_ref, p)
    # x: 4 - (-3) = 7 (no wrap, > π); α: 2π - 0.02 -> -0.02; γ: -2π + 0.2 -> 0.2
    np.testing.assert_allclose(e, [7.0, 0.0, 0.0, -0.02, 0.0, 0.2], atol=1e-12)


def test_pose_error_does_not_mutate_inputs():
    """pose_error leaves p_ref and p unchanged."""
    p_ref = np.array([0.0, 0.0, 0.0, 3.0, 0.0, 0.0])
    p = np.array([0.0, 0.0, 0.0, -3.0, 0.0, 0.0])
    pose_error(p_ref, p)
    assert p_ref[3] == 3.0 and p[3] == -3.0


def test_tracking_b2_follows_eq30_hand_numbers():
    """b2 = p̈ref + K_T,v(ṗref − Jq̇) + K_T,p(p_ref − p) − J̇q̇ (eq. 30, not line 9's sign)."""
    J = np.eye(6)
    Jdot = 2.0 * np.eye(6)
    qdot = np.array([0.1, 0.0, 0.0, 0.0, 0.0, -0.2])
    p = np.array([0.5, 0.0, 0.0, 0.0, 0.0, 0.0])
    p_ref = np.array([0.6, 0.0, 0.0, 0.0, 0.0, 0.1])
    pdot_ref = np.array([0.0, 0.3, 0.0, 0.0, 0.0, 0.0])
    pddot_ref = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
    A2, b2 = tracking_task(J, Jdot, qdot, p, p_ref, pdot_ref, pddot_ref, k_tv=5.0, k_tp=3.0)
    np.testing.assert_allclose(A2, J)
    # x: 0 + 5*(0 - 0.1) + 3*(0.1) - 2*0.1 = -0.5 + 0.3 - 0.2 = -0.4
    # y: 0 + 5*(0.3 - 0) + 0 - 0 = 1.5
    # z: 1.0
    # γ: 0 + 5*(0 + 0.2) + 3*0.1 - 2*(-0.2) = 1.0 + 0.3 + 0.4 = 1.7
    np.testing.assert_allclose(b2, [-0.4, 1.5, 1.0, 0.0, 0.0, 1.7], atol=1e-12)


def test_tracking_closed_loop_converges_to_reference():
    """With J = I, J̇ = 0, the loop q̈ = b2 (double integrator, Ts = 0.02) converges to p_ref."""
    ts, k_tv, k_tp = 0.02, 5.0, 3.0
    p_ref = np.array([0.3, -0.2, 0.1, np.pi - 0.01, 0.2, -0.5])
    q = np.array([0.0, 0.0, 0.0, -np.pi + 0.01, 0.0, 0.0])  # α across the ±π seam
    qdot = np.zeros(6)
    zeros = np.zeros(6)
    for _ in range(1000):  # 20 s; slowest pole of s² + 5s + 3 is -0.697 /s
        _, b2 = tracking_task(np.eye(6), np.zeros((6, 6)), qdot, q, p_ref, zeros, zeros,
                              k_tv, k_tp)
        qdot = qdot + ts * b2
        q = q + ts * qdot
    np.testing.assert_allclose(q[:3], p_ref[:3], atol=1e-4)
    np.testing.assert_allclose(wrap_angle(q[3:] - p_ref[3:]), 0.0, atol=1e-4)
    # α took the short way through the seam (−0.02), not the long way (+2π − 0.02)
    assert abs(q[3] - (-np.pi - 0.01)) < 1e-4


def test_tracking_line9_sign_would_diverge():
    """The same loop with line 9's sign (ṗ − ṗref, p − pref) runs away: eq. (30) is needed."""
    ts, k_tv, k_tp = 0.02, 5.0, 3.0
    p_ref, q, qdot = np.array([0.1]), np.array([0.0]), np.array([0.0])
    for _ in range(500):
        b2_line9 = k_tv * (qdot - 0.0) + k_tp * (q - p_ref)
        qdot = qdot + ts * b2_line9
        q = q + ts * qdot
    assert abs(q[0] - p_ref[0]) > 10.0


def test_tracking_row_selection():
    """rows picks the same rows of J and b2 as the full task."""
    rng = np.random.default_rng(2)
    J, Jdot = rng.normal(size=(6, 7)), rng.normal(size=(6, 7))
    qdot, p, p_ref = rng.normal(size=7), rng.normal(size=6), rng.normal(size=6)
    pd, pdd = rng.normal(size=6), rng.normal(size=6)
    A_full, b_full = tracking_task(J, Jdot, qdot, p, p_ref, pd, pdd, 5.0, 3.0)
    A, b = tracking_task(J, Jdot, qdot, p, p_ref, pd, pdd, 5.0, 3.0, rows=[0, 1, 5])
    np.testing.assert_allclose(A, J[[0, 1, 5]])
    np.testing.assert_allclose(b, b_full[[0, 1, 5]])
    assert A.shape == (3, 7) and b.shape == (3,)


def test_axes_to_rows_in_pose_order():
    """axes_to_rows maps axis names to rows of p = [x y z α β γ], in pose order."""
    assert POSE_AXES == ("x", "y", "z", "alpha", "beta", "gamma")
    assert axes_to_rows(["x", "y"]) == [0, 1]
    assert axes_to_rows(["gamma", "x"]) == [0, 5]
    assert axes_to_rows(list(POSE_AXES)) == [0, 1, 2, 3, 4, 5]


@pytest.mark.parametrize("axes", [[], ["x", "roll"], ["X"]])
def test_axes_to_rows_rejects_unknown_or_empty(axes):
    """axes_to_rows raises ValueError for an empty list or an unknown axis name."""
    with pytest.raises(ValueError, match="tracked axes"):
        axes_to_rows(axes)


# ============================================================================ Level 3

def test_home_task_hand_numbers():
    """A3 = I, b3 = −K3,v·q̇ + K3,p·(q0 − q) (eq. 31)."""
    q = np.array([0.1, 0.2, 0.0, 2.0, 0.0, 0.0, 3.0])
    qdot = np.array([0.5, 0.0, -0.1, 0.0, 0.0, 0.0, 0.0])
    q0 = np.array([0.003, -0.577, 0.002, 2.044, -0.067, 0.104, 3.382])
    A3, b3 = home_configuration_task(q, qdot, q0, k3v=3.0, k3p=1.0)
    np.testing.assert_array_equal(A3, np.eye(7))
    # j1: -3*0.5 + (0.003 - 0.1) = -1.5 - 0.097 = -1.597
    # j2: 0 + (-0.577 - 0.2) = -0.777
    # j3: -3*(-0.1) + 0.002 = 0.302
    # j4: 0.044 ; j5: -0.067 ; j6: 0.104 ; j7: 0.382
    np.testing.assert_allclose(b3, [-1.597, -0.777, 0.302, 0.044, -0.067, 0.104, 0.382],
                               atol=1e-12)


def test_home_task_closed_loop_converges_to_q0():
    """The loop q̈ = b3 (Ts = 0.02, K3,v = 3, K3,p = 1) converges to q0."""
    q0 = np.array([0.003, -0.577, 0.002, 2.044, -0.067, 0.104, 3.382])
    q, qdot = np.zeros(7), np.zeros(7)
    for _ in range(2000):  # 40 s; slowest pole of s² + 3s + 1 is -0.38 /s
        _, b3 = home_configuration_task(q, qdot, q0, 3.0, 1.0)
        qdot = qdot + 0.02 * b3
        q = q + 0.02 * qdot
    np.testing.assert_allclose(q, q0, atol=1e-4)
