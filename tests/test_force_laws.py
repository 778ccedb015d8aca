"""Tests of drake_polish.core.force_laws: the shared approach and engagement, the baselines'
accelerations and their design rule."""

import numpy as np
import pytest

from drake_polish.core.force_laws import (
    NOMINAL_CONTACT_STIFFNESS, admittance_acceleration, admittance_closed_loop_poles,
    approach_acceleration, design_admittance_gains, design_pi_gains, pi_acceleration,
    pi_closed_loop_poles, press_reached, rotation_step, rotation_vector)
from drake_polish.station import tool_stiffness_report

KC = [0.15, 0.15, 0.15]


def test_approach_descends_at_the_approach_speed_and_damps_rotation():
    a = approach_acceleration([0.002, 0.1, -0.2], approach_speed=0.005, approach_gain=5.0)
    np.testing.assert_allclose(a, [5.0 * 0.003, -0.5, 1.0])
    np.testing.assert_allclose(approach_acceleration([0.005, 0, 0], 0.005, 5.0), 0.0)


@pytest.mark.parametrize("fz, expected", [(-15.0, True), (-14.9, False), (15.0, False),
                                          (-20.0, True)])
def test_a_press_engages_a_pull_does_not(fz, expected):
    assert press_reached(fz, -15.0, 1.0) is expected


def test_design_rule_places_a_critically_damped_double_pole_at_one_over_kc():
    """PI and admittance (and impedance) on the stiffness they were designed for: both poles
    at -1/Kc = -6.67 rad/s, on each of the three rows."""
    k = NOMINAL_CONTACT_STIFFNESS
    kp, ki = design_pi_gains(KC, k)
    np.testing.assert_allclose(pi_closed_loop_poles(kp, ki, k), -1 / 0.15, rtol=1e-6)
    for fraction in (0.0, 0.1):
        mass = [1.0, 1.0, 1.0]
        p, damping, K = design_admittance_gains(KC, k, mass, fraction)
        np.testing.assert_allclose(K, np.multiply(fraction, k))
        poles = admittance_closed_loop_poles(mass, damping, p, np.zeros(3), K, 1.0, k)
        np.testing.assert_allclose(poles, -1 / 0.15, rtol=1e-6)


def test_design_rule_numbers():
    """Kp = 2ω/k, Ki = ω²/k along z: 2.96e-3 (m/s)/N and 9.88e-3 (m/s²)/N."""
    kp, ki = design_pi_gains(KC, NOMINAL_CONTACT_STIFFNESS)
    assert kp[0] == pytest.approx(2 / 0.15 / 4.5e3)
    assert ki[0] == pytest.approx(1 / 0.15 ** 2 / 4.5e3)
    p, damping, _ = design_admittance_gains(KC, NOMINAL_CONTACT_STIFFNESS, [1, 1, 1])
    assert damping[0] == pytest.approx(2 / 0.15)
    assert p[1] == pytest.approx(1 / 0.15 ** 2 / 6.9)


def test_nominal_stiffness_is_the_stations_press_test():
    """The design's contact stiffness is the nominal station's, within 1 %: along z the
    series chain of tool_stiffness_report, about x and y the face's tilt stiffness in
    series with the support's rotational spring."""
    report = tool_stiffness_report()
    assert NOMINAL_CONTACT_STIFFNESS[0] == pytest.approx(report["series_N_per_m"], rel=0.01)
    assert NOMINAL_CONTACT_STIFFNESS[1] == pytest.approx(
        report["rotational_series_Nm_per_rad"], rel=0.01)


@pytest.mark.parametrize("bad", [[0.15, 0.15], [0.15, 0.0, 0.15], [0.15, -1, 0.15],
                                 [np.inf, 0.1, 0.1]])
def test_design_refuses_bad_kc(bad):
    with pytest.raises(ValueError, match="kc"):
        design_pi_gains(bad, NOMINAL_CONTACT_STIFFNESS)


def test_pi_signs_push_toward_the_reference():
    """A light press (e > 0) accelerates into the part; a rising push decelerates less."""
    kp, ki = design_pi_gains(KC, NOMINAL_CONTACT_STIFFNESS)
    a = pi_acceleration(np.array([5.0, -0.1, 0.1]), np.zeros(3), ki, kp, np.zeros(3),
                        np.array([0.01, 0.1, 0.1]))
    assert a[0] > 0 and a[1] < 0 and a[2] > 0
    np.testing.assert_allclose(a, ki * [5.0, -0.1, 0.1])


def test_pi_anti_windup_stops_accelerating_away_from_rest_at_max_speed():
    """At max_speed along a row, no further acceleration the same way; the other way is
    allowed (the loop can still brake)."""
    kp, ki = design_pi_gains(KC, NOMINAL_CONTACT_STIFFNESS)
    max_speed = np.array([0.01, 0.1, 0.1])
    twist = np.array([0.011, -0.1, 0.05])
    a = pi_acceleration(np.array([15.0, -1.0, -1.0]), np.zeros(3), ki, kp, twist, max_speed)
    assert a[0] == 0.0 and a[1] == 0.0 and a[2] < 0
    braking = pi_acceleration(np.array([-15.0, 1.0, 0.0]), np.zeros(3), ki, kp, twist,
                              max_speed)
    assert braking[0] < 0 and braking[1] > 0


def test_admittance_at_rest_with_no_error_asks_nothing_and_damps_motion():
    p, damping, K = design_admittance_gains(KC, NOMINAL_CONTACT_STIFFNESS, [1, 1, 1])
    zero = np.zeros(3)
    np.testing.assert_array_equal(admittance_acceleration(
        zero, zero, zero, zero, np.ones(3), damping, p, zero, K, 1.0), 0.0)
    a = admittance_acceleration(zero, zero, zero, np.array([0.01, 0, 0]), np.ones(3), damping,
                                p, zero, K, 1.0)
    assert a[0] == pytest.approx(-damping[0] * 0.01)


def test_impedance_spring_balances_the_force_error_at_rest():
    """At rest, the impedance asks nothing when the force error equals K·Δx: its steady
    force error on a displaced surface."""
    p, damping, K = design_admittance_gains(KC, NOMINAL_CONTACT_STIFFNESS, [1, 1, 1], 0.1)
    displacement = np.array([0.002, 0.0, 0.0])
    push = K * displacement
    a = admittance_acceleration(push, np.zeros(3), displacement, np.zeros(3), np.ones(3),
                                damping, p, np.zeros(3), K, 1.0)
    np.testing.assert_allclose(a, 0.0, atol=1e-15)
    assert push[0] == pytest.approx(0.1 * 4.5e3 * 0.002)


def _press_from_touch(law, k, steps=200, Ts=0.02):
    """One row's sampled loop on a spring k, from touching it (no force: push e = 15 N).

    x is the depth into the spring, the force k·max(x, 0), e = 15 - k·x the push; the law's
    a integrates into the velocity once per tick (the controller's integrator), the tool
    follows the velocity exactly. Returns e at every tick."""
    x, v, e_prev = 0.0, 0.0, None
    pushes = []
    for _ in range(steps):
        e = 15.0 - k * max(x, 0.0)
        rate = 0.0 if e_prev is None else (e - e_prev) / Ts
        a = law(e, rate, v)
        e_prev = e
        x += v * Ts
        v += a * Ts
        pushes.append(e)
    return np.array(pushes)


@pytest.mark.parametrize("law_name", ["pi", "admittance"])
def test_sampled_loop_on_the_design_stiffness_settles_without_overshoot(law_name):
    """At Ts = 20 ms on a spring of the design stiffness, from a 15 N deficit: the push
    settles below 0.3 N within 2 s and overshoots (presses too hard) by at most 5 % of the
    reference (critically damped double pole; the sampling adds a little)."""
    k = NOMINAL_CONTACT_STIFFNESS[0]
    kp, ki = design_pi_gains(KC, NOMINAL_CONTACT_STIFFNESS)
    p, damping, _ = design_admittance_gains(KC, NOMINAL_CONTACT_STIFFNESS, [1, 1, 1])
    if law_name == "pi":
        def law(e, rate, v):
            return pi_acceleration(np.array([e]), np.array([rate]), ki[:1], kp[:1],
                                   np.array([v]), np.array([1.0]))[0]
    else:
        def law(e, rate, v):
            return admittance_acceleration(e, rate, 0.0, v, 1.0, damping[0], p[0], 0.0, 0.0,
                                           1.0)
    pushes = _press_from_touch(law, k)
    assert np.all(np.abs(pushes[100:]) < 0.3)
    assert pushes.min() > -0.05 * 15.0


def test_rotation_step_and_vector_round_trip():
    """A body rate ω held for 1 s in 50 steps is the rotation exp(ω): its rotation vector."""
    R = np.eye(3)
    omega = np.array([0.3, -0.2, 0.1])
    for _ in range(50):
        R = rotation_step(R, omega, 0.02)
    np.testing.assert_allclose(rotation_vector(R), omega, atol=1e-12)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    np.testing.assert_array_equal(rotation_vector(np.eye(3)), 0.0)


def test_align_presses_lightly_and_turns_the_face_toward_the_torque():
    """align_acceleration with s = -1 (minus_s = +1): no press yet moves the tool in (+z) at
    g_F·e bounded by max_speed; an over-press backs off; ω_des follows +Fα, +Fβ over |Fz|
    (the centre of pressure's offset), bounded by max_rate; damped by the approach gain."""
    from drake_polish.core.force_laws import align_acceleration
    twist = np.zeros(3)
    # Fz = -1 N against the light press -4.5 N: e = 3.5 N, v = 1e-3·3.5 = 3.5 mm/s;
    # Fα = 0.02 N m: offset 20 mm, ω = 4·0.02 = 0.08 rad/s; Fβ = -0.05: clipped to -0.15.
    a = align_acceleration(twist, np.array([0, 0, -1.0, 0.02, -0.05, 0]), -4.5, 1.0, 1e-3,
                           4.0, 0.005, 0.15, 5.0)
    np.testing.assert_allclose(a, [5 * 0.0035, 5 * 0.08, 5 * -0.15], rtol=1e-12)
    # An over-press (Fz = -20 N) backs off at the speed bound.
    a = align_acceleration(twist, np.array([0, 0, -20.0, 0, 0, 0]), -4.5, 1.0, 1e-3,
                           4.0, 0.005, 0.15, 5.0)
    np.testing.assert_allclose(a, [-5 * 0.005, 0, 0], atol=1e-15)
    # The measured twist is damped toward the desired one.
    a = align_acceleration(np.array([0.001, 0.1, 0.0]), np.array([0, 0, -4.5, 0, 0, 0]),
                           -4.5, 1.0, 1e-3, 4.0, 0.005, 0.15, 5.0)
    np.testing.assert_allclose(a, [-0.005, -0.5, 0.0], atol=1e-15)


def test_aligned_is_within_the_torque_tolerance_and_always_with_zero():
    from drake_polish.core.force_laws import aligned
    assert aligned(np.array([0, 0, -15, 0.05, -0.05, 0.3]), 0.05)
    assert not aligned(np.array([0, 0, -15, 0.051, 0, 0]), 0.05)
    assert aligned(np.array([0, 0, -15, 1.0, 1.0, 0]), 0.0)
