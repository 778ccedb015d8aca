"""Tests of drake_polish.systems.admittance_force_task.AdmittanceForceTask (admittance and
impedance) alone with a Context."""

import dataclasses

import numpy as np
import pytest

from drake_polish.core.force_laws import design_admittance_gains
from drake_polish.systems.admittance_force_task import (AdmittanceForceTask,
                                                        AdmittanceForceTaskConfig,
                                                        impedance_config)
from drake_polish.systems.sliding_mode_task import SlidingModeForceTaskConfig

N = 7
RNG = np.random.default_rng(6)
JN = RNG.normal(size=(6, N))
LEVEL1 = SlidingModeForceTaskConfig()


def make(config=AdmittanceForceTaskConfig()):
    system = AdmittanceForceTask(LEVEL1, config, N, 0.02)
    context = system.CreateDefaultContext()
    fix(system, context)
    return system, context


def fix(system, context, wrench=np.zeros(6), qdot=np.zeros(N)):
    system.GetInputPort("wrench").FixValue(context, np.asarray(wrench, float))
    system.GetInputPort("Jn").FixValue(context, JN.reshape(-1))
    system.GetInputPort("arm_state").FixValue(context, np.concatenate([np.zeros(N), qdot]))


def out(system, context, name):
    return system.GetOutputPort(name).Eval(context).copy()


def step(system, context):
    """One periodic update, every state group."""
    context.get_mutable_discrete_state().SetFrom(
        system.EvalUniquePeriodicDiscreteUpdate(context))


def engage(system, context):
    fix(system, context, wrench=[0, 0, -15.0, 0, 0, 0])
    step(system, context)


def qdot_for(twist):
    """q̇ whose rows z, ωx, ωy of Jn·q̇ are `twist` (the other three rows zero)."""
    full = np.zeros(6)
    full[2:5] = twist
    return np.linalg.lstsq(JN, full, rcond=None)[0]


def pose_from_engagement(context):
    """(p_ET, R_ET) of the impedance's state."""
    x = context.get_discrete_state(1).get_value()
    return x[3:6], x[6:].reshape(3, 3)


def test_light_press_at_rest_accelerates_into_the_part_by_p_over_m():
    system, context = make()
    engage(system, context)
    fix(system, context, wrench=[0, 0, -10.0, -0.05, 0, 0])
    p, damping, _ = design_admittance_gains(LEVEL1.kc, [4.5e3, 6.9, 6.9], [1, 1, 1])
    a = out(system, context, "acceleration")
    np.testing.assert_allclose(a, p * [5.0, -0.05, 0.0], rtol=1e-12)
    np.testing.assert_allclose(out(system, context, "b"), 0.15 * a, rtol=1e-12)


def test_motion_without_error_is_damped():
    """At the reference, moving at (v_z, ω_x, ω_y): a = -D·v/M (the virtual damper)."""
    system, context = make()
    engage(system, context)
    twist = np.array([0.004, -0.02, 0.01])
    fix(system, context, wrench=[0, 0, -15.0, 0, 0, 0], qdot=qdot_for(twist))
    damping = system.gains["damping"]
    np.testing.assert_allclose(out(system, context, "acceleration"), -damping * twist,
                               rtol=1e-9, atol=1e-15)


def test_admittance_has_no_spring_impedance_pulls_back_to_the_pose_at_engagement():
    """The impedance dead-reckons the tool's pose from engagement; at rest at the reference
    after a 2 mm descent it asks to come back: a_z = -P·K·Δz."""
    admittance, _ = make()
    assert np.all(admittance.gains["stiffness"] == 0)
    system, context = make(impedance_config())
    K = system.gains["stiffness"]
    np.testing.assert_allclose(K, 0.1 * np.array([4.5e3, 6.9, 6.9]))
    engage(system, context)
    fix(system, context, wrench=[0, 0, -15.0, 0, 0, 0], qdot=qdot_for([0.002, 0.0, 0.0]))
    for _ in range(50):  # 1 s at 2 mm/s
        step(system, context)
    p_ET, R_ET = pose_from_engagement(context)
    np.testing.assert_allclose(p_ET, [0, 0, 0.002], atol=1e-12)
    np.testing.assert_allclose(R_ET, np.eye(3), atol=1e-12)
    fix(system, context, wrench=[0, 0, -15.0, 0, 0, 0])
    a = out(system, context, "acceleration")
    assert a[0] == pytest.approx(-system.gains["p"][0] * K[0] * 0.002)


def test_impedance_rotation_and_translation_compose():
    """Turning about x at 0.5 rad/s for 1 s, then descending along the turned axis: the
    rotation is 0.5 rad about x and the descent lands along the turned z in E."""
    system, context = make(impedance_config())
    engage(system, context)
    fix(system, context, wrench=[0, 0, -15.0, 0, 0, 0], qdot=qdot_for([0.0, 0.5, 0.0]))
    for _ in range(50):
        step(system, context)
    fix(system, context, wrench=[0, 0, -15.0, 0, 0, 0], qdot=qdot_for([0.001, 0.0, 0.0]))
    for _ in range(50):
        step(system, context)
    p_ET, R_ET = pose_from_engagement(context)
    np.testing.assert_allclose(R_ET[:, 2], [0, -np.sin(0.5), np.cos(0.5)], atol=1e-9)
    np.testing.assert_allclose(p_ET, 0.001 * R_ET[:, 2], atol=1e-9)
    fix(system, context, wrench=[0, 0, -15.0, 0, 0, 0])
    a = out(system, context, "acceleration")
    g = system.gains
    assert a[1] == pytest.approx(-g["p"][1] * g["stiffness"][1] * 0.5, rel=1e-6)


def test_no_displacement_before_engagement():
    system, context = make(impedance_config())
    fix(system, context, wrench=np.zeros(6), qdot=qdot_for([0.005, 0, 0]))
    for _ in range(10):
        step(system, context)
    assert out(system, context, "engaged")[0] == 0
    p_ET, R_ET = pose_from_engagement(context)
    np.testing.assert_array_equal(p_ET, 0.0)
    np.testing.assert_array_equal(R_ET, np.eye(3))


def test_error_scale_scales_the_pd_not_the_damper():
    base, context = make()
    scaled, scaled_context = make(AdmittanceForceTaskConfig(error_scale=0.5))
    for system, ctx in ((base, context), (scaled, scaled_context)):
        engage(system, ctx)
        fix(system, ctx, wrench=[0, 0, -12.0, 0, 0, 0])
    np.testing.assert_allclose(out(scaled, scaled_context, "acceleration"),
                               0.5 * out(base, context, "acceleration"), rtol=1e-12)


@pytest.mark.parametrize("change, match", [
    ({"mass": [1, 0, 1]}, "mass"), ({"p": [1, 1]}, "p"), ({"damping": [1, -1, 1]}, "damping"),
    ({"d": [0, -1, 0]}, r"d: \[0, -1, 0\] needs"), ({"stiffness_fraction": -0.1}, "stiffness_fraction"),
    ({"error_scale": 0}, "error_scale")])
def test_bad_configs_are_refused(change, match):
    with pytest.raises(ValueError, match=match):
        dataclasses.replace(AdmittanceForceTaskConfig(), **change).validate()


# A varying Fz,ref (the dwell planner's force along the path), in a loop on a spring.

def _loop_system(fz_ref_input, config=None):
    from level1_loop import TS
    level1 = dataclasses.replace(LEVEL1, approach_speed=0.0)
    return AdmittanceForceTask(level1, config or AdmittanceForceTaskConfig(), 3, TS,
                               fz_ref_input)


@pytest.mark.parametrize("config", [AdmittanceForceTaskConfig(), impedance_config()])
def test_a_constant_fz_ref_input_gives_the_very_same_loop(config):
    from level1_loop import run_loop
    alone, _ = run_loop(_loop_system(False, config), None)
    fed, _ = run_loop(_loop_system(True, config), lambda t: -15.0)
    np.testing.assert_array_equal(alone, fed)


@pytest.mark.parametrize("config", [AdmittanceForceTaskConfig(), impedance_config()])
def test_follows_a_ramp_of_fz_ref_with_the_rate_term(config):
    """-15 to -25 N over 2 s: within 0.15 N from 0.5 s into the ramp. Without the damper
    on v − v_ff the lag would be D·Ḟ/(P·k) = 2·Kc·Ḟ = 1.5 N; without the spring's moving
    rest point the impedance would hold 1/1.1 of the change. Within 0.01 N 1.5 s after."""
    from level1_loop import TS, ramp, run_loop
    force, reference = run_loop(_loop_system(True, config), ramp)
    t = np.arange(len(force)) * TS
    error = force - reference
    assert np.abs(error[(t > 1.5) & (t < 3.0)]).max() < 0.15
    assert np.abs(error[t > 4.5]).max() < 0.01


@pytest.mark.parametrize("config", [AdmittanceForceTaskConfig(), impedance_config()])
def test_settles_after_a_step_of_fz_ref(config):
    """-15 to -20 N at 1 s: within 0.01 N 2 s later, overshooting by less than 30 % of the
    step (the rate term sees the step's backward difference for one tick)."""
    from level1_loop import TS, run_loop, step
    force, reference = run_loop(_loop_system(True, config), step)
    t = np.arange(len(force)) * TS
    assert np.abs((force - reference)[t > 3.0]).max() < 0.01
    assert force.min() > -21.5
