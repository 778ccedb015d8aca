"""Tests of drake_polish.systems.sliding_mode_task.SlidingModeForceTask (Level 1)."""

import dataclasses

import numpy as np
import pytest

from drake_polish.core.levels import sliding_mode_force_task
from drake_polish.systems.sliding_mode_task import (SlidingModeForceTask,
                                                    SlidingModeForceTaskConfig)

N = 7
RNG = np.random.default_rng(3)
JN = RNG.normal(size=(6, N))


def make(config=None, period=0.02, **changes):
    config = config if config is not None else SlidingModeForceTaskConfig()
    config = dataclasses.replace(config, **changes)
    system = SlidingModeForceTask(config, N, period)
    context = system.CreateDefaultContext()
    fix(system, context)
    return system, context


def fix(system, context, wrench=np.zeros(6), Jn=JN, qdot=np.zeros(N),
        gain=np.array([0.5, 2.0, 3.0])):
    system.GetInputPort("wrench").FixValue(context, np.asarray(wrench, float))
    system.GetInputPort("Jn").FixValue(context, np.asarray(Jn, float).reshape(-1))
    system.GetInputPort("arm_state").FixValue(context, np.concatenate([np.zeros(N), qdot]))
    system.GetInputPort("switching_gain").FixValue(context, np.asarray(gain, float))


def out(system, context, name):
    return system.GetOutputPort(name).Eval(context).copy()


def step(system, context):
    xd = system.EvalUniquePeriodicDiscreteUpdate(context).get_vector().CopyToVector()
    context.SetDiscreteState(xd)
    return xd


def test_phi_equals_sigma_at_the_first_tick():
    """At the first tick σ = [Fz - Fz,ref, Fα, Fβ] and φ = σ (σ_prev = σ)."""
    system, context = make()  # Fz,ref = -15 N, Kc = 0.15 s
    fix(system, context, wrench=[1.0, 2.0, -10.0, 0.3, -0.2, 0.5])
    np.testing.assert_allclose(out(system, context, "sigma"), [5.0, 0.3, -0.2], atol=1e-15)
    np.testing.assert_allclose(out(system, context, "phi"), [5.0, 0.3, -0.2], atol=1e-15)


def test_phi_uses_the_backward_difference_after_an_update():
    """After one update, φ = σ + Kc·(σ - σ_prev)/Ts with σ_prev from the previous tick."""
    system, context = make()  # Ts = 0.02 s, Kc = 0.15 s, Fz,ref = -15 N
    fix(system, context, wrench=[1.0, 2.0, -10.0, 0.3, -0.2, 0.5])
    x = step(system, context)
    np.testing.assert_allclose(x[:4], [5.0, 0.3, -0.2, 1.0], atol=1e-15)
    fix(system, context, wrench=[0.0, 0.0, -12.0, 0.1, -0.4, 0.0])
    # σ = [3, 0.1, -0.4]; σ̇ = ([3, 0.1, -0.4] - [5, 0.3, -0.2]) / 0.02 = [-100, -10, -10]
    np.testing.assert_allclose(out(system, context, "sigma"), [3.0, 0.1, -0.4], atol=1e-14)
    np.testing.assert_allclose(out(system, context, "phi"), [-12.0, -1.4, -1.9], atol=1e-12)


def test_phi_uses_each_constraints_own_kc():
    """φ_i = σ_i + Kc,i·σ̇_i with distinct Kc,i per constraint."""
    system, context = make(kc=[0.1, 0.2, 0.4], period=0.01)
    fix(system, context, wrench=[0, 0, -15.0, 0.0, 0.0, 0])
    step(system, context)
    fix(system, context, wrench=[0, 0, -14.0, 0.01, -0.02, 0])
    # σ̇ = [1, 0.01, -0.02]/0.01 = [100, 1, -2]
    np.testing.assert_allclose(out(system, context, "phi"),
                               [1.0 + 10.0, 0.01 + 0.2, -0.02 - 0.8], atol=1e-12)


def test_A_is_kc_times_rows_z_wx_wy_of_Jn():
    """A = Kc·Jn rows 2, 3, 4 (tool z, ωx, ωy), row-major 3 x 7."""
    system, context = make(kc=[0.1, 0.2, 0.3])
    A = out(system, context, "A").reshape(3, N)
    np.testing.assert_allclose(A, np.vstack([0.1 * JN[2], 0.2 * JN[3], 0.3 * JN[4]]),
                               rtol=1e-15, atol=0)


def test_b_is_plus_gain_times_sign_phi_for_gradient_sign_minus_one():
    """Engaged, with constraint_gradient_sign = -1, b = +W̄u⁺·sign(φ)."""
    system, context = make(approach_speed=0.0, constraint_gradient_sign=-1.0)
    fix(system, context, wrench=[0, 0, -10.0, 0.3, -0.2, 0], gain=[0.5, 2.0, 3.0])
    # φ = [5, 0.3, -0.2] → sign = [+, +, -]
    np.testing.assert_allclose(out(system, context, "b"), [0.5, 2.0, -3.0], atol=0)


def test_b_is_minus_gain_times_sign_phi_for_gradient_sign_plus_one():
    """Engaged, with constraint_gradient_sign = +1 (eq. 27 as printed), b = -W̄u⁺·sign(φ)."""
    system, context = make(approach_speed=0.0, constraint_gradient_sign=1.0)
    fix(system, context, wrench=[0, 0, -10.0, 0.3, -0.2, 0], gain=[0.5, 2.0, 3.0])
    np.testing.assert_allclose(out(system, context, "b"), [-0.5, -2.0, 3.0], atol=0)


def test_b_matches_the_core_law_after_an_update():
    """Engaged, b equals core.sliding_mode_force_task on the system's φ, Jn and gains."""
    system, context = make(approach_speed=0.0)
    fix(system, context, wrench=[0, 0, -14.0, 0.02, 0.01, 0])
    step(system, context)
    gain = np.array([0.0084, 0.84, 0.84])
    fix(system, context, wrench=[0, 0, -15.5, 0.03, -0.01, 0], gain=gain)
    phi = out(system, context, "phi")
    assert np.all(phi != 0)
    A1, b1 = sliding_mode_force_task(JN, [0.15] * 3, phi, gain, -1.0)
    np.testing.assert_array_equal(out(system, context, "b"), b1)
    np.testing.assert_array_equal(out(system, context, "A").reshape(3, N), A1)


def test_b_is_zero_on_a_constraint_where_phi_is_zero():
    """A constraint exactly on its surface (φ_i = 0) gets b_i = 0 (sign(0) = 0)."""
    system, context = make(approach_speed=0.0)
    fix(system, context, wrench=[0, 0, -15.0, 0.0, 0.2, 0], gain=[0.5, 2.0, 3.0])
    np.testing.assert_allclose(out(system, context, "b"), [0.0, 0.0, 3.0], atol=0)


def test_b_before_engagement_is_the_approach_law():
    """Before engagement b = Kc·[k(v_app - v_z), -k ωx, -k ωy] with (v, ω) = Jn q̇."""
    system, context = make()  # approach_speed 0.005 m/s, approach_gain 5/s, Kc 0.15 s
    Jn = np.eye(6, N)  # the twist is then q̇[:6]
    qdot = np.array([0.1, 0.2, 0.003, 0.04, -0.05, 0.6, 0.7])
    fix(system, context, wrench=[0, 0, -2.0, 0, 0, 0], Jn=Jn, qdot=qdot, gain=[9, 9, 9])
    assert out(system, context, "engaged")[0] == 0.0
    # 0.15·[5·(0.005 - 0.003), -5·0.04, -5·(-0.05)] = [0.0015, -0.03, 0.0375]
    np.testing.assert_allclose(out(system, context, "b"), [0.0015, -0.03, 0.0375],
                               rtol=1e-12, atol=1e-15)


def test_engaged_latches_at_the_reference_force_and_stays_latched():
    """engaged becomes 1 once |Fz| ≥ |Fz,ref| and stays 1 after the force drops."""
    system, context = make()
    fix(system, context, wrench=[0, 0, -14.9, 0, 0, 0])
    assert out(system, context, "engaged")[0] == 0.0
    step(system, context)
    assert out(system, context, "engaged")[0] == 0.0
    fix(system, context, wrench=[0, 0, -15.0, 0, 0, 0])  # |Fz| = |Fz,ref|: engages now
    assert out(system, context, "engaged")[0] == 1.0
    step(system, context)
    fix(system, context, wrench=[0, 0, -1.0, 0, 0, 0])   # the force drops
    assert out(system, context, "engaged")[0] == 1.0
    step(system, context)
    fix(system, context, wrench=np.zeros(6))
    assert out(system, context, "engaged")[0] == 1.0
    # and b is the sliding-mode law, not the approach: φ = σ + Kc σ̇ > 0 in z
    np.testing.assert_allclose(out(system, context, "b"), [0.5, 0.0, 0.0], atol=0)


def test_engaged_before_a_tick_does_not_latch_without_an_update():
    """A force that reaches Fz,ref and drops again between ticks leaves engaged at 0."""
    system, context = make()
    fix(system, context, wrench=[0, 0, -20.0, 0, 0, 0])
    assert out(system, context, "engaged")[0] == 1.0
    fix(system, context, wrench=[0, 0, -3.0, 0, 0, 0])
    assert out(system, context, "engaged")[0] == 0.0


def test_engage_fraction_scales_the_threshold():
    """With engage_fraction = 0.5, engaged becomes 1 at |Fz| ≥ 7.5 N for Fz,ref = -15 N."""
    system, context = make(engage_fraction=0.5)
    fix(system, context, wrench=[0, 0, -7.4, 0, 0, 0])
    assert out(system, context, "engaged")[0] == 0.0
    fix(system, context, wrench=[0, 0, -7.5, 0, 0, 0])
    assert out(system, context, "engaged")[0] == 1.0


def test_zero_approach_speed_starts_engaged():
    """approach_speed = 0 starts engaged with no force, and b is the sliding-mode law."""
    system, context = make(approach_speed=0.0)
    fix(system, context, wrench=np.zeros(6), gain=[0.5, 2.0, 3.0])
    assert out(system, context, "engaged")[0] == 1.0
    # σ = [15, 0, 0] → b = [0.5, 0, 0]
    np.testing.assert_allclose(out(system, context, "b"), [0.5, 0.0, 0.0], atol=0)


def test_update_period_is_ts():
    """The state updates every Ts from t = 0."""
    system, _ = make(period=0.01)
    attribute = system.GetUniquePeriodicDiscreteUpdateAttribute()
    assert attribute.period_sec() == 0.01
    assert attribute.offset_sec() == 0.0


@pytest.mark.parametrize("period", [0.0, -0.02])
def test_nonpositive_period_raises(period):
    """A control period that is not positive raises ValueError when the system is built."""
    with pytest.raises(ValueError, match="period"):
        SlidingModeForceTask(SlidingModeForceTaskConfig(), N, period)


@pytest.mark.parametrize("changes", [
    dict(kc=[0.15, 0.15]), dict(kc=[0.15, 0.0, 0.15]),
    dict(kc=[0.15, -0.1, 0.15]), dict(constraint_gradient_sign=0.5),
    dict(constraint_gradient_sign=0.0), dict(approach_speed=-0.001), dict(approach_gain=0.0),
    dict(engage_fraction=0.0), dict(engage_fraction=2.5)])
def test_invalid_config_raises(changes):
    """An invalid configuration raises ValueError when the system is built."""
    config = dataclasses.replace(SlidingModeForceTaskConfig(), **changes)
    with pytest.raises(ValueError):
        SlidingModeForceTask(config, N)


def test_a_tilted_touch_aligns_instead_of_engaging():
    """A press with a tilting torque beyond align_torque_tolerance does not engage: the rows
    carry align_acceleration (a light press, the face turned toward the torque) instead."""
    from drake_polish.core.force_laws import align_acceleration
    system, context = make()  # tolerance 0.05 N m, light press 0.3·Fz,ref = -4.5 N
    Jn = np.eye(6, N)
    qdot = np.array([0.0, 0.0, 0.001, 0.01, 0.0, 0.0, 0.0])
    wrench = [0, 0, -15.0, 0.12, -0.02, 0]
    fix(system, context, wrench=wrench, Jn=Jn, qdot=qdot)
    assert out(system, context, "engaged")[0] == 0.0
    cfg = system.config
    expected = np.array(cfg.kc) * align_acceleration(
        [0.001, 0.01, 0.0], np.array(wrench, float), -4.5, 1.0, 2.0 / 4.5e3,
        cfg.align_tilt_gain, cfg.approach_speed, cfg.align_max_rate, cfg.approach_gain)
    np.testing.assert_allclose(out(system, context, "b"), expected, rtol=1e-12)
    # Flat again (torques within the tolerance): it engages on the press.
    fix(system, context, wrench=[0, 0, -15.0, 0.04, -0.02, 0], Jn=Jn, qdot=qdot)
    assert out(system, context, "engaged")[0] == 1.0


def test_no_alignment_with_a_zero_tolerance_engages_on_the_press_alone():
    system, context = make(align_torque_tolerance=0.0)
    fix(system, context, wrench=[0, 0, -15.0, 0.2, 0.2, 0])
    assert out(system, context, "engaged")[0] == 1.0


def test_a_contact_lost_for_loss_samples_ticks_disengages_and_the_approach_returns():
    """Engaged, then |Fz| < 0.1·|Fz,ref| = 1.5 N: still engaged for 2 ticks, disengaged at
    the 3rd (loss_samples = 3) with b the approach law; a new press engages again."""
    system, context = make()
    Jn = np.eye(6, N)
    fix(system, context, wrench=[0, 0, -15.0, 0, 0, 0], Jn=Jn)
    step(system, context)
    engaged = []
    for _ in range(4):
        fix(system, context, wrench=[0, 0, -1.0, 0, 0, 0], Jn=Jn)
        engaged.append(out(system, context, "engaged")[0])
        step(system, context)
    assert engaged == [1.0, 1.0, 0.0, 0.0]
    np.testing.assert_allclose(out(system, context, "b"), [0.15 * 5 * 0.005, 0, 0],
                               rtol=1e-12)
    fix(system, context, wrench=[0, 0, -15.2, 0, 0, 0], Jn=Jn)
    assert out(system, context, "engaged")[0] == 1.0


def test_a_short_dip_does_not_disengage():
    """Two ticks below the loss force, then a press again: engaged throughout."""
    system, context = make()
    fix(system, context, wrench=[0, 0, -15.0, 0, 0, 0])
    step(system, context)
    for fz in (-1.0, -1.0, -10.0, -1.0, -1.0, -10.0):
        fix(system, context, wrench=[0, 0, fz, 0, 0, 0])
        assert out(system, context, "engaged")[0] == 1.0, fz
        step(system, context)


@pytest.mark.parametrize("changes", [dict(reengage=False), dict(approach_speed=0.0)])
def test_without_reengagement_a_lost_contact_stays_engaged(changes):
    """reengage = False (the paper's single engagement), or no approach to return to."""
    system, context = make(**changes)
    fix(system, context, wrench=[0, 0, -15.0, 0, 0, 0])
    step(system, context)
    for _ in range(10):
        fix(system, context, wrench=np.zeros(6))
        assert out(system, context, "engaged")[0] == 1.0
        step(system, context)


@pytest.mark.parametrize("changes", [
    dict(align_torque_tolerance=-0.01), dict(align_force_fraction=0.0),
    dict(align_force_fraction=1.0), dict(align_bandwidth=0.0), dict(align_tilt_gain=0.0),
    dict(align_max_rate=0.0), dict(loss_force_fraction=0.0), dict(loss_force_fraction=1.0),
    dict(loss_samples=0)])
def test_invalid_alignment_or_reengagement_config_raises(changes):
    config = dataclasses.replace(SlidingModeForceTaskConfig(), **changes)
    with pytest.raises(ValueError):
        SlidingModeForceTask(config, N, 0.02)


# A varying Fz,ref (the dwell planner's force along the path), in a loop on a spring.

def _loop_system(fz_ref_input):
    from level1_loop import TS
    config = dataclasses.replace(SlidingModeForceTaskConfig(), approach_speed=0.0)
    return SlidingModeForceTask(config, 3, TS, fz_ref_input)


LOOP_GAIN = [0.004, 0.05, 0.05]  # W̄·u⁺, about what ASG adapts to on the plate


def test_a_constant_fz_ref_input_gives_the_very_same_loop():
    """The input fed the config's constant: every tick's force equal, bit for bit."""
    from level1_loop import run_loop
    alone, _ = run_loop(_loop_system(False), None, gain=LOOP_GAIN)
    fed, _ = run_loop(_loop_system(True), lambda t: -15.0, gain=LOOP_GAIN)
    np.testing.assert_array_equal(alone, fed)


def test_follows_a_ramp_of_fz_ref():
    """-15 to -25 N over 2 s (5 N/s): within 0.25 N of it from 0.5 s into the ramp (the
    switching's chatter), and within 0.15 N of the end value 1.5 s after."""
    from level1_loop import TS, ramp, run_loop
    force, reference = run_loop(_loop_system(True), ramp, gain=LOOP_GAIN)
    t = np.arange(len(force)) * TS
    error = force - reference
    assert np.abs(error[(t > 1.5) & (t < 3.0)]).max() < 0.25
    assert np.abs(error[t > 4.5]).max() < 0.15


def test_settles_after_a_step_of_fz_ref():
    """-15 to -20 N at 1 s: within 0.15 N 2 s later, overshooting by less than 0.2 N."""
    from level1_loop import TS, run_loop, step
    force, reference = run_loop(_loop_system(True), step, gain=LOOP_GAIN)
    t = np.arange(len(force)) * TS
    assert np.abs((force - reference)[t > 3.0]).max() < 0.15
    assert force.min() > -20.2
