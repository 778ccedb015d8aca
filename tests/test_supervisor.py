"""The Supervisor alone: one test per rule, the safe stop, and the retraction."""

import numpy as np
import pytest

from drake_polish.core.dh import SAWYER_Q0
from drake_polish.cell import MakeArmPlant, arm_limits
from drake_polish.systems.supervisor import (AbortReason, Supervisor, SupervisorConfig,
                                             SupervisorStatus)

TS = 0.02
PRESS = np.array([0.1, -0.1, -15.0, 0.01, -0.01, 0.0])


@pytest.fixture(scope="module")
def arm_plant():
    return MakeArmPlant()


def make(arm_plant, **overrides):
    config = SupervisorConfig(**overrides)
    supervisor = Supervisor(config, -15.0, *arm_limits(arm_plant), TS)
    context = supervisor.CreateDefaultContext()
    Jn = np.zeros((6, 7))
    Jn[:, :6] = np.eye(6)
    inputs = {"qdot_command": np.full(7, 0.1), "wrench": PRESS,
              "arm_state": np.concatenate([SAWYER_Q0, np.full(7, 0.1)]),
              "Jn": Jn.reshape(-1), "level1_min_singular_value": [0.04], "engaged": [1.0]}
    for name, value in inputs.items():
        supervisor.GetInputPort(name).FixValue(context, value)
    return supervisor, context


def tick(supervisor, context, t, **inputs):
    """Set inputs, run the tick at time t; return what the robot gets until the next tick
    (qdot_safe) and the status, both after the tick's update."""
    for name, value in inputs.items():
        supervisor.GetInputPort(name).FixValue(context, value)
    context.SetTime(t)
    context.SetDiscreteState(supervisor.EvalUniquePeriodicDiscreteUpdate(context))
    qdot = supervisor.GetOutputPort("qdot_safe").Eval(context).copy()
    status = SupervisorStatus(supervisor.GetOutputPort("status").Eval(context).copy())
    return qdot, status


def test_passes_the_command_through_when_all_is_well(arm_plant):
    """With every value in range the command goes through unchanged, tick after tick."""
    supervisor, context = make(arm_plant)
    for k in range(10):
        qdot, status = tick(supervisor, context, k * TS, wrench=PRESS + 0.01 * k)
        np.testing.assert_array_equal(qdot, np.full(7, 0.1))
        assert status.aborted == 0


@pytest.mark.parametrize("rule, inputs", [
    (AbortReason.SINGULAR, {"level1_min_singular_value": [0.001]}),
    (AbortReason.FORCE, {"wrench": np.array([0, 0, -46.0, 0, 0, 0])}),
    (AbortReason.FORCE, {"wrench": np.array([26.0, 0, -15.0, 0, 0, 0])}),
    (AbortReason.TORQUE, {"wrench": np.array([0, 0, -15.0, 0.3, 0, 0])}),
    (AbortReason.JOINT_POSITION, {"arm_state": np.concatenate([[3.03], SAWYER_Q0[1:],
                                                               np.zeros(7)])}),
    (AbortReason.JOINT_VELOCITY, {"arm_state": np.concatenate([SAWYER_Q0, [1.7],
                                                               np.zeros(6)])}),
    (AbortReason.NONFINITE_SENSOR, {"wrench": np.array([0, 0, np.nan, 0, 0, 0])}),
    (AbortReason.NONFINITE_COMMAND, {"qdot_command": np.full(7, np.nan)}),
])
def test_each_rule_stops_the_robot(arm_plant, rule, inputs):
    """The rule trips on its first violating tick, and what the robot gets from that tick on
    is already the stop (the last finite command scaled down by 1 - Ts/stop_time)."""
    supervisor, context = make(arm_plant)
    tick(supervisor, context, 0.0)
    qdot, status = tick(supervisor, context, TS, **inputs)
    assert status.aborted == 1 and status.reason == rule, AbortReason(int(status.reason)).message
    assert status.t_abort == pytest.approx(TS)
    assert np.all(np.isfinite(qdot))
    if status.retracting == 0:
        np.testing.assert_allclose(qdot, 0.1 * (1 - TS / 0.3))


def test_contact_lost_longer_than_the_limit_stops(arm_plant):
    """|Fz| < 1 N after engagement for more than 0.5 s stops; a shorter loss does not."""
    supervisor, context = make(arm_plant)
    loss = np.array([0, 0, -0.2, 0, 0, 0])
    for k in range(20):  # 0.4 s without contact, then back
        _, status = tick(supervisor, context, k * TS, wrench=loss + 1e-4 * k)
    _, status = tick(supervisor, context, 20 * TS, wrench=PRESS)
    assert status.aborted == 0
    supervisor, context = make(arm_plant)
    for k in range(40):
        _, status = tick(supervisor, context, k * TS, wrench=loss + 1e-4 * k)
        if status.aborted:
            break
    assert status.reason == AbortReason.CONTACT_LOST
    assert k * TS > 0.5


def test_contact_is_not_required_before_engagement(arm_plant):
    """During the approach (not engaged) no contact is expected: no abort."""
    supervisor, context = make(arm_plant)
    for k in range(60):
        _, status = tick(supervisor, context, k * TS, engaged=[0.0],
                         wrench=np.array([0, 0, 1e-4 * k, 0, 0, 0]))
    assert status.aborted == 0


def test_a_stale_reading_stops(arm_plant):
    """The same reading for 5 periods (a dropout holding the last value) stops the robot."""
    supervisor, context = make(arm_plant)
    for k in range(10):
        _, status = tick(supervisor, context, k * TS, wrench=PRESS)
        if status.aborted:
            break
    assert status.reason == AbortReason.STALE_SENSOR
    assert k == 5


def test_joints_not_following_the_command_stop(arm_plant):
    """q̇ far from the command for more than 0.3 s (a blocked arm) stops the robot."""
    supervisor, context = make(arm_plant)
    blocked = np.concatenate([SAWYER_Q0, np.zeros(7)])
    command = np.zeros(7)
    command[0] = 0.5
    for k in range(40):
        _, status = tick(supervisor, context, k * TS, arm_state=blocked, qdot_command=command,
                         wrench=PRESS + 1e-3 * k)
        if status.aborted:
            break
    assert status.reason == AbortReason.NOT_FOLLOWING
    assert 0.3 < k * TS <= 0.4


def test_joints_that_follow_a_changing_command_do_not_stop(arm_plant):
    """A command switching between 0 and 0.35 rad/s every tick, followed exactly (q̇ over a
    period equals the command sent over it), never trips the not-following rule."""
    supervisor, context = make(arm_plant)
    previous = np.zeros(7)
    for k in range(40):
        command = np.zeros(7)
        command[0] = 0.35 * (k % 2)
        # At tick k the command input still shows what was sent over the last period.
        state = np.concatenate([SAWYER_Q0, previous])
        _, status = tick(supervisor, context, k * TS, qdot_command=previous, arm_state=state,
                         wrench=PRESS + 1e-3 * k)
        previous = command
        assert status.aborted == 0, AbortReason(int(status.reason)).message


def test_safe_stop_ramps_the_command_to_zero_within_the_stop_time(arm_plant):
    """After an abort the command falls linearly, tick by tick, from its last value to zero
    within 0.3 s, and stays there."""
    supervisor, context = make(arm_plant)
    tick(supervisor, context, 0.0)
    _, status = tick(supervisor, context, TS, level1_min_singular_value=[0.0])
    assert status.reason == AbortReason.SINGULAR
    sent = []
    for k in range(2, 30):
        qdot, _ = tick(supervisor, context, k * TS, level1_min_singular_value=[0.04])
        sent.append(qdot[0])
    # tick at elapsed e sends 0.1·(1 - (e + Ts)/0.3): 0.0867, 0.08, ..., 0 from e = 0.28 s
    np.testing.assert_allclose(sent[:3], [0.1 * (1 - 0.04 / 0.3), 0.1 * (1 - 0.06 / 0.3),
                                          0.1 * (1 - 0.08 / 0.3)])
    assert np.all(np.diff(sent) <= 1e-15)
    np.testing.assert_allclose(sent[13:], 0.0, atol=1e-15)  # from e = 0.28 s on


def test_overforce_retracts_along_the_tool_axis_until_the_press_is_released(arm_plant):
    """Pressing too hard adds a retraction: Jn·q̇ points along -z of the tool at 10 mm/s
    while the press lasts, and slows to a stop within 0.3 s after it is released."""
    supervisor, context = make(arm_plant)
    tick(supervisor, context, 0.0)
    _, status = tick(supervisor, context, TS, wrench=np.array([0, 0, -60.0, 0, 0, 0]))
    assert status.reason == AbortReason.FORCE and status.retracting == 1
    Jn = supervisor.GetInputPort("Jn").Eval(context).reshape(6, 7)
    twists = {}
    for k in range(2, 100):
        pressing = k < 50  # released at tick 50 (t = 1.0 s)
        wrench = np.array([0, 0, -60.0 if pressing else -0.2, 0, 0, 0]) + 1e-4 * k
        qdot, _ = tick(supervisor, context, k * TS, wrench=wrench)
        twists[k] = Jn @ qdot
    peak = twists[30]  # elapsed 0.58 s: the command ramp is over, full retraction speed
    np.testing.assert_allclose(peak[[0, 1, 3, 4, 5]], 0, atol=1e-12)
    assert peak[2] == pytest.approx(-0.01)
    assert twists[57][2] == pytest.approx(-0.01)  # still backing off: clearance not over
    assert -0.01 < twists[60][2] < 0  # slowing down before 1.3 s
    np.testing.assert_allclose(twists[70], 0, atol=1e-12)  # released 1.0 s + 0.3 s: stopped


def test_retraction_is_bounded_in_time(arm_plant):
    """If the press is never released the retraction stops retract_time (3 s) after the abort."""
    supervisor, context = make(arm_plant)
    tick(supervisor, context, 0.0)
    tick(supervisor, context, TS, wrench=np.array([0, 0, -60.0, 0, 0, 0]))
    for k in range(2, 170):
        qdot, _ = tick(supervisor, context, k * TS,
                       wrench=np.array([0, 0, -60.0, 0, 0, 0]) + 1e-4 * k)
        if k == 140:
            assert np.abs(qdot).max() > 1e-3
    np.testing.assert_allclose(qdot, 0, atol=1e-12)


def test_abort_is_latched(arm_plant):
    """Once aborted the supervisor stays aborted when the values come back in range."""
    supervisor, context = make(arm_plant)
    tick(supervisor, context, 0.0, level1_min_singular_value=[0.0])
    for k in range(1, 5):
        qdot, status = tick(supervisor, context, k * TS, level1_min_singular_value=[0.04],
                            wrench=PRESS + 0.01 * k)
        assert status.aborted == 1 and status.reason == AbortReason.SINGULAR


def test_disabled_supervisor_passes_everything(arm_plant):
    """enabled: false never aborts, even on a non-finite reading."""
    supervisor, context = make(arm_plant, enabled=False)
    qdot, status = tick(supervisor, context, 0.0, wrench=np.full(6, np.nan))
    assert status.aborted == 0
    np.testing.assert_array_equal(qdot, np.full(7, 0.1))


def test_invalid_thresholds_are_refused():
    """Non-positive thresholds raise ValueError naming the field."""
    with pytest.raises(ValueError, match="stop_time"):
        SupervisorConfig(stop_time=0).validate()
    with pytest.raises(ValueError, match="stale_periods"):
        SupervisorConfig(stale_periods=0).validate()


def test_a_lost_contact_not_regained_within_the_reengage_time_stops(arm_plant):
    """After a first engagement, the force law re-approaching (engaged = 0) for longer than
    reengage_time (3 s) stops; one that engages again within it does not."""
    supervisor, context = make(arm_plant)
    tick(supervisor, context, 0.0)  # engaged once
    for k in range(1, 140):  # 2.78 s re-approaching, then engaged again
        _, status = tick(supervisor, context, k * TS, engaged=[0.0],
                         wrench=np.array([0, 0, -0.2 - 1e-4 * k, 0, 0, 0]))
    _, status = tick(supervisor, context, 140 * TS, engaged=[1.0], wrench=PRESS)
    assert status.aborted == 0
    supervisor, context = make(arm_plant)
    tick(supervisor, context, 0.0)
    for k in range(1, 200):
        _, status = tick(supervisor, context, k * TS, engaged=[0.0],
                         wrench=np.array([0, 0, -0.2 - 1e-4 * k, 0, 0, 0]))
        if status.aborted:
            break
    assert status.reason == AbortReason.NOT_REENGAGED
    assert 3.0 < k * TS <= 3.0 + 2 * TS
