"""The latency test: from the force read to the velocity command, the controller of
MakePolishingDiagram adds no sample beyond the one of the paper's loop (Section 7).

Arrangement. The real controller diagram (MakePolishingController, the one
MakePolishingDiagram connects to the station) is driven through its two inputs: the wrench
by a step (a zero-order-hold TrajectorySource, sampled by the controller's ForceSensorFilter
at the sensor period h) and the arm state by a constant (the paper's q0 at rest). What is
read is its qdot_command output, the command the station receives.

Drake's event semantics: every periodic update at t_k runs at the start of the step from
t_k, all from the state before t_k; outputs are read after AdvanceTo(t). So a force step at
t is sampled by the filter at the first plant step t_j ≥ t and seen by the controller at
the first control tick t_k > t_j; the command computed there is output from t_k on.
"""

import dataclasses
import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, TrajectorySource, ZeroOrderHold
from pydrake.trajectories import PiecewisePolynomial

from drake_polish.controller import AddPolishingController
from drake_polish.diagram import MakePolishingDiagram
from drake_polish.scenario import PolishingScenario, prepare_polishing_scenario
from drake_polish.systems.supervisor import SupervisorStatus

H = 0.002   # plant step
TS = 0.02   # control period
NO_CONTACT = np.zeros(6)
PRESS = np.array([0.3, -0.2, -40.0, 0.02, -0.01, 0.0])  # one filter sample: |Fz| = 24 N > 15 N


def scenario(approach_speed=None, communication_delay_samples=0):
    s = PolishingScenario()
    s.station.plant.time_step = H
    s.controller.period = TS
    s.faults.communication_delay_samples = communication_delay_samples
    if approach_speed is not None:
        s.controller.level1 = dataclasses.replace(s.controller.level1,
                                                  approach_speed=approach_speed)
    return s


def make_controller_chain(scn, wrench_before, wrench_after, step_time, extra_hold=False):
    """MakePolishingDiagram's controller for `scn`, fed a wrench step and a constant arm state.

    Output ports: qdot_command, what the station's qdot_command receives (optionally through
    one extra ZeroOrderHold of period Ts, `extra_hold`), and the supervisor's status."""
    builder = DiagramBuilder()
    samples = np.column_stack([wrench_before, wrench_after, wrench_after])
    wrench = builder.AddNamedSystem("station_wrench", TrajectorySource(
        PiecewisePolynomial.ZeroOrderHold([0.0, step_time, step_time + 10.0], samples)))
    x0 = np.concatenate([scn.station.q_initial, np.zeros(7)])
    arm_state = builder.AddNamedSystem("station_arm_state", ConstantVectorSource(x0))
    controller = AddPolishingController(builder, prepare_polishing_scenario(scn).controller_config(),
                                        wrench.get_output_port(), arm_state.get_output_port())
    command = controller.GetOutputPort("qdot_command")
    if extra_hold:
        hold = builder.AddNamedSystem("extra_hold", ZeroOrderHold(TS, 7))
        builder.Connect(command, hold.get_input_port())
        command = hold.get_output_port()
    builder.ExportOutput(command, "qdot_command")
    builder.ExportOutput(controller.GetOutputPort("status"), "status")
    return builder.Build()


def command_history(diagram, times):
    """qdot_command read after AdvanceTo(t) for each t (increasing); the supervisor, which
    is in the path, must not have stopped the robot (it passes the command through)."""
    simulator = Simulator(diagram)
    simulator.Initialize()
    port = diagram.GetOutputPort("qdot_command")
    history = []
    for t in times:
        simulator.AdvanceTo(t)
        history.append(port.Eval(simulator.get_context()).copy())
        assert not SupervisorStatus(diagram.GetOutputPort("status").Eval(
            simulator.get_context())).aborted
    return np.array(history)


def changed(scn, step_time, times, before=NO_CONTACT, after=PRESS, extra_hold=False):
    """For each time, whether the command differs from the same chain without the step."""
    stepped = make_controller_chain(scn, before, after, step_time, extra_hold)
    baseline = make_controller_chain(scn, before, before, step_time, extra_hold)
    a, b = command_history(stepped, times), command_history(baseline, times)
    return np.any(a != b, axis=1)


def first_change_time(scn, step_time, extra_hold=False, **wrenches):
    """The first of the times 0.5 ms, 1.5 ms, ... at which the step has changed the command."""
    times = np.arange(0.0005, 0.1, 0.001)
    flags = changed(scn, step_time, times, extra_hold=extra_hold, **wrenches)
    assert flags.any(), "the force step never changed the command"
    first = int(np.argmax(flags))
    assert flags[first:].all(), "the change did not persist"
    return times[first]


def expected_first_tick(step_time, h=H, Ts=TS):
    """The first control tick after the filter's first sample at or after the step."""
    t_sample = math.ceil(step_time / h - 1e-9) * h
    return (math.floor(t_sample / Ts + 1e-9) + 1) * Ts


def test_make_polishing_diagram_connects_the_station_to_this_controller():
    """MakePolishingDiagram joins station and controller with three connections: wrench and
    arm_state in, qdot_command out; the controller holds every control system."""
    built = MakePolishingDiagram(scenario())
    station, controller = built.station, built.controller
    links = {(sys_in.get_name(), sys_in.get_input_port(i).get_name()):
             (sys_out.get_name(), sys_out.get_output_port(o).get_name())
             for (sys_in, i), (sys_out, o) in built.diagram.connection_map().items()}
    assert links[(controller.get_name(), "wrench")] == (station.get_name(), "wrench")
    assert links[(controller.get_name(), "arm_state")] == (station.get_name(), "arm_state")
    assert links[(station.get_name(), "qdot_command")] == (controller.get_name(), "qdot_command")
    for name in ("force_filter", "tool_kinematics", "force_law", "reference_path",
                 "level2_tracking", "level3_home", "task_priority_solver",
                 "velocity_integrator", "supervisor"):
        assert controller.HasSubsystemNamed(name), name


def test_force_step_between_ticks_changes_the_command_right_after_the_next_tick():
    """A force step at 0.0101 s leaves q̇c unchanged at 0.019 s and changes it by 0.0201 s."""
    times = [0.005, 0.0101, 0.012, 0.019, 0.0201, 0.03, 0.0401]
    flags = changed(scenario(), 0.0101, times)
    np.testing.assert_array_equal(flags, [False, False, False, False, True, True, True])


@pytest.mark.parametrize("step_time", [0.0101, 0.0179, 0.0181, 0.0301])
def test_first_change_is_at_the_first_tick_after_the_filter_sample(step_time):
    """The step first changes q̇c within 1 ms after the first tick following its filter sample."""
    # 0.0101 s and 0.0179 s: sampled at 0.012 / 0.018 s, seen at the 0.02 s tick; 0.0181 s:
    # sampled at 0.02 s, with the tick, so seen at 0.04 s (the filter's single plant step);
    # 0.0301 s: seen at 0.04 s.
    expected = {0.0101: 0.02, 0.0179: 0.02, 0.0181: 0.04, 0.0301: 0.04}[step_time]
    t_k = expected_first_tick(step_time)
    assert t_k == pytest.approx(expected)
    t_first = first_change_time(scenario(), step_time)
    assert t_k < t_first <= t_k + 0.001


def test_first_change_with_level1_already_engaged():
    """Engaged from the start, Fz stepping from -16 N to -14 N at 0.0501 s flips φz at 0.06 s."""
    before = np.array([0, 0, -16.0, 0, 0, 0])
    after = np.array([0, 0, -14.0, 0, 0, 0])
    t_first = first_change_time(scenario(approach_speed=0.0), 0.0501, before=before, after=after)
    assert 0.06 < t_first <= 0.061


def test_one_extra_sample_of_hold_moves_the_change_one_tick_later():
    """With one extra Ts zero-order hold on the command, the 0.0101 s step shows only after 0.04 s."""
    times = [0.019, 0.0201, 0.039, 0.0401, 0.05]
    flags = changed(scenario(), 0.0101, times, extra_hold=True)
    np.testing.assert_array_equal(flags, [False, False, False, True, True])
    assert 0.04 < first_change_time(scenario(), 0.0101, extra_hold=True) <= 0.041


@pytest.mark.parametrize("samples", [1, 2, 3])
def test_communication_delay_of_k_samples_is_k_control_periods(samples):
    """communication_delay_samples = k makes the 0.0101 s step reach the command k ticks
    after the paper's loop (just after 0.02 + 0.02·k s)."""
    t_first = first_change_time(scenario(communication_delay_samples=samples), 0.0101)
    assert 0.02 + 0.02 * samples < t_first <= 0.021 + 0.02 * samples
