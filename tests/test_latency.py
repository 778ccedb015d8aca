"""The latency test: from the force read to the velocity command, the controller of
MakePolishingDiagram adds no sample beyond the one of the paper's loop (Section 7).

Arrangement. The controller part of MakePolishingDiagram is rebuilt here without the plant:
the same systems, built from the same ControllerConfig as diagram.py builds them, wired the
same way, with the station's two outputs the controller reads replaced by sources: the
wrench by a step (a zero-order-hold TrajectorySource, sampled by the ForceSensorFilter at
the plant step h) and the arm state by a constant (the paper's q0 at rest).
`test_chain_is_wired_as_make_polishing_diagram` checks this copy against the connection
map of the real diagram, so the latency shown here is the real diagram's.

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

from drake_polish.diagram import AddPolishingController, MakePolishingDiagram, _communication_delay
from drake_polish.scenario import PolishingScenario
from drake_polish.systems.force_filter import ForceSensorFilter

H = 0.002   # plant step
TS = 0.02   # control period
CONTROLLER_SYSTEMS = ("force_filter", "tool_kinematics", "level1_sliding_mode",
                      "switching_gain_adapter", "reference_path", "level2_tracking",
                      "level3_home", "task_priority_solver", "velocity_integrator",
                      "communication_delay")
# The sources that stand here for the station outputs the controller reads.
STATION_STANDINS = {("station_wrench", "y0"): ("station", "wrench"),
                    ("station_arm_state", "y0"): ("station", "arm_state")}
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
    """The controller of MakePolishingDiagram(scn), fed a wrench step and a constant arm state.

    Output port qdot_command: what MakePolishingDiagram sends to the station's qdot_command,
    optionally through one extra ZeroOrderHold of period Ts (`extra_hold`)."""
    ctrl = scn.controller
    h = scn.station.plant.time_step
    Ts = ctrl.period
    builder = DiagramBuilder()
    samples = np.column_stack([wrench_before, wrench_after, wrench_after])
    wrench = builder.AddNamedSystem("station_wrench", TrajectorySource(
        PiecewisePolynomial.ZeroOrderHold([0.0, step_time, step_time + 10.0], samples)))
    x0 = np.concatenate([scn.station.q_initial, np.zeros(7)])
    arm_state = builder.AddNamedSystem("station_arm_state", ConstantVectorSource(x0))
    arm_state = arm_state.get_output_port()

    force_filter = builder.AddNamedSystem("force_filter", ForceSensorFilter(
        dataclasses.replace(ctrl.sensor_filter, time_step=h)))
    builder.Connect(wrench.get_output_port(), force_filter.get_input_port())
    # The controller exactly as MakePolishingDiagram adds it.
    controller = AddPolishingController(builder, ctrl, scn.reference, scn.station.q_initial,
                                        force_filter.get_output_port(), arm_state)
    command = controller.command
    delay = _communication_delay(int(scn.faults.communication_delay_samples), Ts)  # diagram.py's
    if delay is not None:
        builder.AddSystem(delay)
        builder.Connect(command, delay.get_input_port())
        command = delay.get_output_port()
    if extra_hold:
        hold = builder.AddNamedSystem("extra_hold", ZeroOrderHold(Ts, 7))
        builder.Connect(command, hold.get_input_port())
        command = hold.get_output_port()
    builder.ExportOutput(command, "qdot_command")
    return builder.Build()


def command_history(diagram, times):
    """qdot_command read after AdvanceTo(t) for each t (increasing)."""
    simulator = Simulator(diagram)
    simulator.Initialize()
    port = diagram.GetOutputPort("qdot_command")
    history = []
    for t in times:
        simulator.AdvanceTo(t)
        history.append(port.Eval(simulator.get_context()).copy())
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


def _input_source(diagram, system_name, port_name):
    """(system, output port) feeding input `port_name` of subsystem `system_name`."""
    for (sys_in, i), (sys_out, o) in diagram.connection_map().items():
        if sys_in.get_name() == system_name and sys_in.get_input_port(i).get_name() == port_name:
            return sys_out.get_name(), sys_out.get_output_port(o).get_name()
    return None


def connections(diagram, rename):
    """(input system, input port, output system, output port) of the controller's inputs."""
    result = set()
    for (sys_in, i), (sys_out, o) in diagram.connection_map().items():
        if sys_in.get_name() not in CONTROLLER_SYSTEMS:
            continue
        source = (sys_out.get_name(), sys_out.get_output_port(o).get_name())
        result.add((sys_in.get_name(), sys_in.get_input_port(i).get_name(),
                    *rename.get(source, source)))
    return result


@pytest.mark.parametrize("delay_samples", [0, 1])
def test_chain_is_wired_as_make_polishing_diagram(delay_samples):
    """The chain built here has MakePolishingDiagram's controller connections, rates and delay."""
    scn = scenario(communication_delay_samples=delay_samples)
    real = MakePolishingDiagram(scn).diagram
    ours = make_controller_chain(scn, NO_CONTACT, PRESS, 0.0101)
    ours_connections = connections(ours, STATION_STANDINS)
    assert ours_connections == connections(real, {})
    # the command the station receives: the integrator's output, or the delay's
    expected_source = (("communication_delay", ours.GetSubsystemByName("communication_delay")
                        .get_output_port().get_name()) if delay_samples
                       else ("velocity_integrator", "qdot_command"))
    # ... through the supervisor, which passes it on at the ticks (tested in test_supervisor.py)
    assert _station_sources(real)["qdot_command"] == ("supervisor", "qdot_safe")
    assert _input_source(real, "supervisor", "qdot_command") == expected_source
    real_context = real.CreateDefaultContext()
    ours_context = ours.CreateDefaultContext()
    for name in CONTROLLER_SYSTEMS:
        if not real.HasSubsystemNamed(name):
            assert not ours.HasSubsystemNamed(name)
            continue
        a, b = real.GetSubsystemByName(name), ours.GetSubsystemByName(name)
        assert a.num_discrete_state_groups() == b.num_discrete_state_groups()
        if a.num_discrete_state_groups() == 0:
            continue
        # same rates (the filter at the plant step, the rest at Ts, all from t = 0) and sizes
        attribute = a.GetUniquePeriodicDiscreteUpdateAttribute()
        assert attribute.offset_sec() == 0.0
        assert attribute.period_sec() == (H if name == "force_filter" else TS)
        assert b.GetUniquePeriodicDiscreteUpdateAttribute().period_sec() == attribute.period_sec()
        np.testing.assert_array_equal(
            a.GetMyContextFromRoot(real_context).get_discrete_state_vector().CopyToVector(),
            b.GetMyContextFromRoot(ours_context).get_discrete_state_vector().CopyToVector())


def _station_sources(diagram):
    """{station input port name: (system, output port name)} of the real diagram."""
    return {sys_in.get_input_port(i).get_name():
            (sys_out.get_name(), sys_out.get_output_port(o).get_name())
            for (sys_in, i), (sys_out, o) in diagram.connection_map().items()
            if sys_in.get_name() == "station"}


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
