"""Unit tests of drake_polish.core.angles: R = Rx(α)·Ry(β)·Rz(γ) and its rate map M."""

import numpy as np
import pytest

from drake_polish.core.angles import (
    angular_velocity_map,
    paper_angles_from_rotation,
    rotation_from_paper_angles,
    wrap_angle,
)


def axis_rotation(axis, angle):
    """Rodrigues' formula: rotation by angle about a unit axis (independent of the core)."""
    k = np.asarray(axis, dtype=float)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * K @ K


X, Y, Z = np.eye(3)


def vee(S):
    """The vector of a skew-symmetric matrix."""
    return np.array([S[2, 1], S[0, 2], S[1, 0]])


def random_angles(rng, n):
    alpha = rng.uniform(-np.pi, np.pi, n)
    beta = rng.uniform(-np.pi / 2 + 0.05, np.pi / 2 - 0.05, n)
    gamma = rng.uniform(-np.pi, np.pi, n)
    return np.stack([alpha, beta, gamma], axis=1)


def test_explicit_matrix_is_rx_rz_not_rz_rx():
    """α = γ = π/2, β = 0 gives Rx(90°)·Rz(90°) = [[0,−1,0],[0,0,−1],[1,0,0]], not Rz·Rx."""
    R = rotation_from_paper_angles(np.pi / 2, 0.0, np.pi / 2)
    # Rx(90) = [[1,0,0],[0,0,-1],[0,1,0]], Rz(90) = [[0,-1,0],[1,0,0],[0,0,1]]
    # Rx·Rz = [[0,-1,0],[0,0,-1],[1,0,0]]
    np.testing.assert_allclose(R, [[0, -1, 0], [0, 0, -1], [1, 0, 0]], atol=1e-15)
    # Drake's RollPitchYaw order Rz(γ)·Ry(β)·Rx(α) = [[0,0,1],[1,0,0],[0,1,0]]
    assert not np.allclose(R, [[0, 0, 1], [1, 0, 0], [0, 1, 0]])


def test_rotation_matches_rodrigues_product_x_y_z():
    """rotation_from_paper_angles equals Rx(α)Ry(β)Rz(γ) built by Rodrigues' formula."""
    rng = np.random.default_rng(0)
    for alpha, beta, gamma in random_angles(rng, 20):
        expected = axis_rotation(X, alpha) @ axis_rotation(Y, beta) @ axis_rotation(Z, gamma)
        drake_order = (axis_rotation(Z, gamma) @ axis_rotation(Y, beta)
                       @ axis_rotation(X, alpha))
        R = rotation_from_paper_angles(alpha, beta, gamma)
        np.testing.assert_allclose(R, expected, atol=1e-12)
        assert not np.allclose(R, drake_order, atol=1e-6)


def test_round_trip_random_angles():
    """paper_angles_from_rotation inverts rotation_from_paper_angles for β in (−π/2, π/2)."""
    rng = np.random.default_rng(42)
    for angles in random_angles(rng, 200):
        R = rotation_from_paper_angles(*angles)
        back = paper_angles_from_rotation(R)
        np.testing.assert_allclose(wrap_angle(back - angles), 0.0, atol=1e-10)
        np.testing.assert_allclose(rotation_from_paper_angles(*back), R, atol=1e-12)


def test_round_trip_random_rotations():
    """rotation_from_paper_angles(paper_angles_from_rotation(R)) = R for random R."""
    rng = np.random.default_rng(7)
    for _ in range(100):
        Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        R = Q * np.sign(np.linalg.det(Q))  # proper rotation
        back = paper_angles_from_rotation(R)
        assert abs(back[1]) <= np.pi / 2 + 1e-12
        np.testing.assert_allclose(rotation_from_paper_angles(*back), R, atol=1e-12)


def test_tool_pointing_down_alpha_near_pi():
    """A tool z axis pointing down (R = Rx(π)) gives α = ±π, β = γ = 0."""
    R = np.diag([1.0, -1.0, -1.0])  # Rx(π)
    alpha, beta, gamma = paper_angles_from_rotation(R)
    assert abs(abs(alpha) - np.pi) < 1e-12
    assert abs(beta) < 1e-12 and abs(gamma) < 1e-12


@pytest.mark.parametrize("beta", [np.pi / 2, -np.pi / 2])
def test_gimbal_lock_sets_alpha_zero_and_reproduces_rotation(beta):
    """At β = ±π/2 the inverse sets α = 0 and still reproduces R."""
    R = rotation_from_paper_angles(0.3, beta, 0.5)
    back = paper_angles_from_rotation(R)
    assert back[0] == 0.0
    np.testing.assert_allclose(back[1], beta, atol=1e-9)
    np.testing.assert_allclose(rotation_from_paper_angles(*back), R, atol=1e-12)


def test_angular_velocity_map_hand_values():
    """M(α, β) = [[1,0,sβ],[0,cα,−sα·cβ],[0,sα,cα·cβ]] at α = π/2, β = 0."""
    # sin(π/2) = 1, cos(π/2) = 0, sin 0 = 0, cos 0 = 1
    np.testing.assert_allclose(angular_velocity_map(np.pi / 2, 0.0),
                               [[1, 0, 0], [0, 0, -1], [0, 1, 0]], atol=1e-15)
    np.testing.assert_allclose(angular_velocity_map(0.0, 0.0), np.eye(3), atol=1e-15)


def test_angular_velocity_map_against_finite_difference():
    """ω = M·[α̇ β̇ γ̇] where ω^ = Ṙ Rᵀ, Ṙ by central differences."""
    rng = np.random.default_rng(3)
    h = 1e-6
    for angles in random_angles(rng, 50):
        rates = rng.normal(size=3)
        R = rotation_from_paper_angles(*angles)
        Rdot = (rotation_from_paper_angles(*(angles + h * rates))
                - rotation_from_paper_angles(*(angles - h * rates))) / (2 * h)
        omega = vee(Rdot @ R.T)
        np.testing.assert_allclose(angular_velocity_map(angles[0], angles[1]) @ rates, omega,
                                   atol=1e-8)


def test_angular_velocity_map_is_spatial_not_body():
    """M gives ω in the base frame (Ṙ Rᵀ), not in the rotated frame (Rᵀ Ṙ)."""
    angles = np.array([0.4, -0.7, 1.2])
    rates = np.array([0.3, 0.5, -0.2])
    h = 1e-6
    R = rotation_from_paper_angles(*angles)
    Rdot = (rotation_from_paper_angles(*(angles + h * rates))
            - rotation_from_paper_angles(*(angles - h * rates))) / (2 * h)
    omega_body = vee(R.T @ Rdot)
    assert not np.allclose(angular_velocity_map(*angles[:2]) @ rates, omega_body, atol=1e-3)


def test_wrap_angle_hand_values():
    """wrap_angle maps to [−π, π): 3π/2 → −π/2, −3π/2 → π/2, π → −π, 2π + 0.1 → 0.1."""
    np.testing.assert_allclose(wrap_angle(1.5 * np.pi), -0.5 * np.pi)
    np.testing.assert_allclose(wrap_angle(-1.5 * np.pi), 0.5 * np.pi)
    np.testing.assert_allclose(wrap_angle(np.pi), -np.pi)
    np.testing.assert_allclose(wrap_angle(-np.pi), -np.pi)
    np.testing.assert_allclose(wrap_angle(2 * np.pi + 0.1), 0.1)
    np.testing.assert_allclose(wrap_angle(0.5), 0.5)
    np.testing.assert_allclose(wrap_angle(-7 * np.pi + 0.2), -np.pi + 0.2)


def test_wrap_angle_arrays_stay_in_range_and_congruent():
    """wrap_angle on arrays returns values in [−π, π) differing by whole turns."""
    rng = np.random.default_rng(9)
    a = rng.uniform(-50, 50, size=(4, 25))
    w = wrap_angle(a)
    assert w.shape == a.shape
    assert np.all(w >= -np.pi) and np.all(w < np.pi)
    turns = (a - w) / (2 * np.pi)
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-9)
    # values already in range are unchanged
    inside = rng.uniform(-3.1, 3.1, 30)
    np.testing.assert_allclose(wrap_angle(inside), inside, atol=1e-15)
