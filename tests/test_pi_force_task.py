"""Tests of drake_polish.systems.pi_force_task.PIForceTask alone with a Context."""

import dataclasses

import numpy as np
import pytest

from drake_polish.core.force_laws import design_pi_gains
from drake_polish.systems.pi_force_task import PIForceTask, PIForceTaskConfig
from drake_polish.systems.sliding_mode_task import (SlidingModeForceTask,
                                                    SlidingModeForceTaskConfig)

N = 7
RNG = np.random.default_rng(5)
JN = RNG.normal(size=(6, N))
LEVEL1 = SlidingModeForceTaskConfig()  # Kc 0.15 s, Fz,ref -15 N, s = -1


def make(config=PIForceTaskConfig(), level1=LEVEL1, period=0.02):
    system = PIForceTask(level1, config, N, period)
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


def test_ports_are_the_sliding_modes_without_the_switching_gain():
    pi, _ = make()
    sm = SlidingModeForceTask(LEVEL1, N)
    names = {pi.get_input_port(i).get_name() for i in range(pi.num_input_ports())}
    assert names == {"wrench", "Jn", "arm_state"}
    for i in range(sm.num_output_ports()):
        port = sm.get_output_port(i)
        assert pi.GetOutputPort(port.get_name()).size() == port.size()


def test_approach_is_the_sliding_modes():
    """Before the press, A and b are exactly SlidingModeForceTask's approach."""
    pi, context = make()
    sm = SlidingModeForceTask(LEVEL1, N)
    sm_context = sm.CreateDefaultContext()
    qdot = RNG.normal(size=N) * 0.01
    fix(pi, context, wrench=[0, 0, -3.0, 0, 0, 0], qdot=qdot)
    for name, value in (("wrench", [0, 0, -3.0, 0, 0, 0]), ("Jn", JN.reshape(-1)),
                        ("arm_state", np.concatenate([np.zeros(N), qdot])),
                        ("switching_gain", [1.0, 1.0, 1.0])):
        sm.GetInputPort(name).FixValue(sm_context, np.asarray(value, float))
    assert out(pi, context, "engaged")[0] == 0
    np.testing.assert_array_equal(out(pi, context, "b"), out(sm, sm_context, "b"))
    np.testing.assert_array_equal(out(pi, context, "A"), out(sm, sm_context, "A"))


def test_engaged_light_press_accelerates_into_the_part():
    """Engaged (after a full press) at 10 N of the 15 N reference, at rest: a_z = Ki·5 N > 0
    (into the part), b = Kc·a; torques of the wrong sign turn the tool back."""
    pi, context = make()
    fix(pi, context, wrench=[0, 0, -15.0, 0, 0, 0])
    step(pi, context)
    fix(pi, context, wrench=[0, 0, -10.0, 0.02, -0.01, 0])
    kp, ki = design_pi_gains(LEVEL1.kc, PIForceTaskConfig().contact_stiffness)
    a = out(pi, context, "acceleration")
    # e = -s·σ = σ = [5, 0.02, -0.01]; ė filtered: half of the 20 ms backward difference.
    rate = 0.5 * (np.array([5.0, 0.02, -0.01]) - 0.0) / 0.02
    np.testing.assert_allclose(a, ki * [5.0, 0.02, -0.01] + kp * rate, rtol=1e-12)
    assert a[0] > 0
    np.testing.assert_allclose(out(pi, context, "b"), 0.15 * a, rtol=1e-12)


def test_steady_state_at_the_reference_asks_nothing():
    """At Fz = Fz,ref with zero torques, at rest, after the filter has settled: a = 0."""
    pi, context = make()
    fix(pi, context, wrench=[0.3, -0.2, -15.0, 0, 0, 0.1])
    for _ in range(20):
        step(pi, context)
    np.testing.assert_allclose(out(pi, context, "acceleration"), 0.0, atol=1e-12)


def test_anti_windup_holds_the_speed_when_contact_is_lost():
    """Engaged, then no force (contact lost) while the tool already descends at max_speed:
    no further acceleration into the part."""
    pi, context = make()
    fix(pi, context, wrench=[0, 0, -15.0, 0, 0, 0])
    step(pi, context)
    # A joint velocity whose tool-axis speed is 0.02 m/s (twice max_speed) and no rotation.
    rows = JN[2:5]
    qdot = np.linalg.lstsq(rows, [0.02, 0.0, 0.0], rcond=None)[0]
    fix(pi, context, wrench=np.zeros(6), qdot=qdot)
    assert out(pi, context, "acceleration")[0] == 0.0
    fix(pi, context, wrench=np.zeros(6), qdot=np.zeros(N))
    assert out(pi, context, "acceleration")[0] > 0


def test_given_gains_override_the_design_rule():
    pi, _ = make(PIForceTaskConfig(kp=[1e-3, 0.1, 0.1], ki=[2e-3, 0.2, 0.2]))
    np.testing.assert_array_equal(pi.gains["kp"], [1e-3, 0.1, 0.1])
    np.testing.assert_array_equal(pi.gains["ki"], [2e-3, 0.2, 0.2])


@pytest.mark.parametrize("change, match", [
    ({"kp": [1e-3, 0.1]}, "kp"), ({"ki": [1e-3, -0.1, 0.1]}, "ki"),
    ({"contact_stiffness": [0, 1, 1]}, "contact_stiffness"),
    ({"max_speed": [0.01, 0.1, 0]}, "max_speed"),
    ({"derivative_time_constant": -0.01}, "derivative_time_constant")])
def test_bad_configs_are_refused(change, match):
    with pytest.raises(ValueError, match=match):
        dataclasses.replace(PIForceTaskConfig(), **change).validate()


# A varying Fz,ref (the dwell planner's force along the path), in a loop on a spring.

def _loop_system(fz_ref_input):
    from level1_loop import TS
    level1 = dataclasses.replace(LEVEL1, approach_speed=0.0)
    return PIForceTask(level1, PIForceTaskConfig(), 3, TS, fz_ref_input)


def test_a_constant_fz_ref_input_gives_the_very_same_loop():
    from level1_loop import run_loop
    alone, _ = run_loop(_loop_system(False), None)
    fed, _ = run_loop(_loop_system(True), lambda t: -15.0)
    np.testing.assert_array_equal(alone, fed)


def test_follows_a_ramp_of_fz_ref_without_a_steady_error():
    """-15 to -25 N over 2 s: within 0.1 N from 0.5 s into the ramp (the law's velocity
    form and the contact make two integrators: no steady error on a ramp), and within
    0.01 N of the end value 1.5 s after."""
    from level1_loop import TS, ramp, run_loop
    force, reference = run_loop(_loop_system(True), ramp)
    t = np.arange(len(force)) * TS
    error = force - reference
    assert np.abs(error[(t > 1.5) & (t < 3.0)]).max() < 0.1
    assert np.abs(error[t > 4.5]).max() < 0.01


def test_settles_after_a_step_of_fz_ref():
    """-15 to -20 N at 1 s: within 0.01 N 2 s later; the step's derivative kick (ė holds
    the reference's jump) overshoots, by less than 40 % of the step (the planner's
    profiles are rate-limited: it never asks a step)."""
    from level1_loop import TS, run_loop, step
    force, reference = run_loop(_loop_system(True), step)
    t = np.arange(len(force)) * TS
    assert np.abs((force - reference)[t > 3.0]).max() < 0.01
    assert force.min() > -22.0
