"""MakePolishingDiagram: the one place that wires a whole polishing experiment.

    station.wrench ─► ForceSensorFilter ─► SlidingModeForceTask ◄─► SwitchingGainAdapter
    station.arm_state ─► ToolKinematics ─► (Jn) Level 1, (p, J) TrackingTask ◄─ ReferencePath
    station.arm_state ─► HomeConfigurationTask
    Levels 1-3 ─► TaskPrioritySolver ─► VelocityCommandIntegrator ─► [delay] ─► Supervisor
        ─► station           (SensorFaults between the filter and the controller, if any)

Every control system updates on the one period Ts; everything between the force read and
the integrator is computed from its inputs, so the command sent at tick k uses the force
read at tick k (the paper's loop), with the one sample of zero-order hold to tick k+1.
"""

import dataclasses
from typing import Dict, Optional

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.common import RandomDistribution
from pydrake.systems.primitives import (DiscreteTimeDelay, LogVectorOutput, RandomSource,
                                        ZeroOrderHold)

from drake_polish.scenario import PolishingScenario
from drake_polish.station import (BASE_FRAME, PLATE_MODEL, TCP_FRAME, MakeArmPlant,
                                  MakePolishingStation)
from drake_polish.systems.force_filter import ForceSensorFilter
from drake_polish.systems.ground_truth import GroundTruth
from drake_polish.systems.home_task import HomeConfigurationTask
from drake_polish.systems.kinematics import ToolKinematics
from drake_polish.systems.reference import ReferencePath, path_xy
from drake_polish.systems.sensor_faults import SensorFaults
from drake_polish.systems.supervisor import Supervisor
from drake_polish.systems.sliding_mode_task import SlidingModeForceTask
from drake_polish.systems.switching_gain_adapter import SwitchingGainAdapter
from drake_polish.systems.task_priority_solver import TaskPrioritySolver
from drake_polish.systems.timing import TickTimer
from drake_polish.systems.tracking_task import TrackingTask
from drake_polish.systems.velocity_integrator import VelocityCommandIntegrator

# Signals logged at every control tick: name -> (system name, output port name).
LOGGED_SIGNALS = {
    "wrench": ("force_filter", "y0"),
    "phi": ("level1_sliding_mode", "phi"),
    "sigma": ("level1_sliding_mode", "sigma"),
    "engaged": ("level1_sliding_mode", "engaged"),
    "switching_gain": ("switching_gain_adapter", "switching_gain"),
    "adapted": ("switching_gain_adapter", "adapted"),
    "pose": ("tool_kinematics", "pose"),
    "pose_ref": ("reference_path", "pose_ref"),
    "tracking_error": ("level2_tracking", "error"),
    "qdot_command": ("velocity_integrator", "qdot_command"),
    "level1_min_singular_value": ("task_priority_solver", "level1_min_singular_value"),
    "truth": ("ground_truth", "truth"),
}
STATION_SIGNALS = {"arm_state": "arm_state", "support_state": "support_state",
                   "wrench_raw": "wrench"}


@dataclasses.dataclass
class PolishingDiagram:
    """The built diagram and handles to what a runner needs."""
    diagram: object
    station: object
    loggers: Dict[str, object]
    timer: TickTimer
    start_pose: np.ndarray
    X_W_base: object
    supervisor: object


def _with_period(config, period):
    return dataclasses.replace(config, period=period)


@dataclasses.dataclass
class PolishingController:
    """Handles to a controller added by AddPolishingController."""
    systems: Dict[str, object]
    command: object
    start_pose: np.ndarray
    arm_plant: object


def AddPolishingController(builder: DiagramBuilder, ctrl, reference_config, q_initial,
                           wrench_port, arm_state_port, arm_plant=None,
                           timer: Optional[TickTimer] = None) -> PolishingController:
    """Adds the paper's controller (Fig. 1) to `builder`, for use in any Drake diagram.

    Levels 1-3, the switching-gain adapter, the reference path, the task-priority solver
    and the velocity integrator, all on the period ctrl.period (ControllerConfig).

    Args:
        wrench_port: the wrench the controller reads (6, filtered, ForceTorqueSensor's
            convention: the environment's wrench on the tool, in the tool frame, at the TCP).
        arm_state_port: the measured arm state [q; q̇] (14).
        arm_plant: the arm model for the kinematics (default: MakeArmPlant()).
        q_initial: where the arm starts (the reference path starts at its tool pose).

    Returns:
        The systems by name and `command`, the joint velocity command q̇c (7).
    """
    Ts = ctrl.period
    arm_plant = MakeArmPlant() if arm_plant is None else arm_plant
    kinematics = builder.AddNamedSystem("tool_kinematics", ToolKinematics(
        arm_plant, TCP_FRAME, BASE_FRAME, timer))
    builder.Connect(arm_state_port, kinematics.get_input_port())

    level1 = builder.AddNamedSystem("level1_sliding_mode", SlidingModeForceTask(
        _with_period(ctrl.level1, Ts), timer=timer))
    adapter = builder.AddNamedSystem("switching_gain_adapter", SwitchingGainAdapter(
        ctrl.switching_gain, Ts, timer=timer))
    builder.Connect(wrench_port, level1.GetInputPort("wrench"))
    builder.Connect(kinematics.GetOutputPort("Jn"), level1.GetInputPort("Jn"))
    builder.Connect(arm_state_port, level1.GetInputPort("arm_state"))
    builder.Connect(adapter.GetOutputPort("switching_gain"), level1.GetInputPort("switching_gain"))
    builder.Connect(level1.GetOutputPort("phi"), adapter.GetInputPort("phi"))
    builder.Connect(level1.GetOutputPort("engaged"), adapter.GetInputPort("enabled"))

    start_pose = kinematics.evaluate(q_initial)[0]
    reference = builder.AddNamedSystem("reference_path", ReferencePath(
        reference_config, start_pose, Ts))
    builder.Connect(level1.GetOutputPort("engaged"), reference.GetInputPort("engaged"))
    level2 = builder.AddNamedSystem("level2_tracking", TrackingTask(
        _with_period(ctrl.level2, Ts), timer=timer))
    builder.Connect(kinematics.GetOutputPort("pose"), level2.GetInputPort("pose"))
    builder.Connect(kinematics.GetOutputPort("J"), level2.GetInputPort("J"))
    builder.Connect(arm_state_port, level2.GetInputPort("arm_state"))
    builder.Connect(reference.GetOutputPort("pose_ref"), level2.GetInputPort("pose_ref"))

    level3 = builder.AddNamedSystem("level3_home", HomeConfigurationTask(ctrl.level3, timer))
    builder.Connect(arm_state_port, level3.GetInputPort("arm_state"))

    solver = builder.AddNamedSystem("task_priority_solver", TaskPrioritySolver(
        [3, level2.num_rows, 7], 7, ctrl.rcond, timer))
    for i, task in enumerate((level1, level2, level3), start=1):
        builder.Connect(task.GetOutputPort("A"), solver.GetInputPort(f"A_{i}"))
        builder.Connect(task.GetOutputPort("b"), solver.GetInputPort(f"b_{i}"))
    integrator = builder.AddNamedSystem("velocity_integrator", VelocityCommandIntegrator(
        Ts, 7, timer=timer))
    builder.Connect(solver.GetOutputPort("qddot_command"), integrator.get_input_port())
    systems = {s.get_name(): s for s in (kinematics, level1, adapter, reference, level2,
                                         level3, solver, integrator)}
    return PolishingController(systems, integrator.get_output_port(), start_pose, arm_plant)


def MakePolishingDiagram(scenario: PolishingScenario, meshcat=None,
                         timer: Optional[TickTimer] = None) -> PolishingDiagram:
    """Builds the experiment of `scenario` (see the module docstring). Systems are named."""
    ctrl = scenario.controller
    h = scenario.station.plant.time_step
    Ts = ctrl.period
    timer = timer if timer is not None else TickTimer(Ts)
    builder = DiagramBuilder()
    station = builder.AddSystem(MakePolishingStation(
        scenario.station, meshcat, 1.0 / scenario.recording_fps))
    plant = station.GetSubsystemByName("plant")

    force_filter = builder.AddNamedSystem("force_filter", ForceSensorFilter(
        dataclasses.replace(ctrl.sensor_filter, time_step=h)))
    builder.Connect(station.GetOutputPort("wrench"), force_filter.get_input_port())
    # What the controller reads: the filtered wrench, through any injected sensor faults.
    wrench_seen = force_filter.get_output_port()
    faults = scenario.faults
    if faults.affects_reading:
        sensor_faults = builder.AddNamedSystem("sensor_faults", SensorFaults(faults, Ts))
        builder.Connect(wrench_seen, sensor_faults.GetInputPort("wrench"))
        noise = builder.AddNamedSystem("fault_noise", RandomSource(
            RandomDistribution.kGaussian, 6, Ts))
        builder.Connect(noise.get_output_port(), sensor_faults.GetInputPort("noise"))
        wrench_seen = sensor_faults.GetOutputPort("wrench_seen")

    arm_state = station.GetOutputPort("arm_state")
    controller = AddPolishingController(builder, ctrl, scenario.reference,
                                        scenario.station.q_initial, wrench_seen, arm_state,
                                        timer=timer)
    arm_plant = controller.arm_plant
    kinematics = controller.systems["tool_kinematics"]
    level1 = controller.systems["level1_sliding_mode"]
    solver = controller.systems["task_priority_solver"]
    start_pose = controller.start_pose

    command = controller.command
    delay = _communication_delay(int(faults.communication_delay_samples), Ts)
    if delay is not None:
        builder.AddSystem(delay)
        builder.Connect(command, delay.get_input_port())
        command = delay.get_output_port()
    # The supervisor sits on the robot's side of the link, last before the joint servo.
    supervisor = builder.AddNamedSystem("supervisor", _make_supervisor(scenario, arm_plant, timer))
    builder.Connect(command, supervisor.GetInputPort("qdot_command"))
    builder.Connect(wrench_seen, supervisor.GetInputPort("wrench"))
    builder.Connect(arm_state, supervisor.GetInputPort("arm_state"))
    builder.Connect(kinematics.GetOutputPort("Jn"), supervisor.GetInputPort("Jn"))
    builder.Connect(solver.GetOutputPort("level1_min_singular_value"),
                    supervisor.GetInputPort("level1_min_singular_value"))
    builder.Connect(level1.GetOutputPort("engaged"), supervisor.GetInputPort("engaged"))
    builder.Connect(supervisor.GetOutputPort("qdot_safe"), station.GetInputPort("qdot_command"))

    truth = builder.AddNamedSystem("ground_truth", GroundTruth(
        plant, plant.GetFrameByName(TCP_FRAME), plant.GetBodyByName(PLATE_MODEL)))
    builder.Connect(station.GetOutputPort("body_poses"), truth.GetInputPort("body_poses"))
    builder.Connect(station.GetOutputPort("wrench_true"), truth.GetInputPort("wrench_true"))

    loggers = {}
    systems = dict(controller.systems, force_filter=force_filter, ground_truth=truth)
    for name, (system_name, port_name) in LOGGED_SIGNALS.items():
        loggers[name] = LogVectorOutput(systems[system_name].GetOutputPort(port_name),
                                        builder, Ts)
    for name, port_name in STATION_SIGNALS.items():
        loggers[name] = LogVectorOutput(station.GetOutputPort(port_name), builder, Ts)
    loggers["qdot_sent"] = LogVectorOutput(supervisor.GetOutputPort("qdot_safe"), builder, Ts)
    loggers["supervisor_status"] = LogVectorOutput(supervisor.GetOutputPort("status"), builder, Ts)
    loggers["wrench_seen"] = LogVectorOutput(wrench_seen, builder, Ts)
    for name, logger in loggers.items():
        logger.set_name(f"log_{name}")

    diagram = builder.Build()
    diagram.set_name("polishing")
    X_W_base = plant.GetFrameByName(BASE_FRAME).CalcPoseInWorld(plant.CreateDefaultContext())
    if meshcat is not None:
        _draw_reference(meshcat, scenario, controller.systems["reference_path"].center,
                        start_pose, X_W_base)
    return PolishingDiagram(diagram, station, loggers, timer, start_pose, X_W_base, supervisor)


def _make_supervisor(scenario, arm_plant, timer):
    """The Supervisor with the arm's limits (from the model) and the scenario's thresholds."""
    joints = [arm_plant.GetJointByName(f"right_j{i}") for i in range(7)]
    q_lower = [j.position_lower_limits()[0] for j in joints]
    q_upper = [j.position_upper_limits()[0] for j in joints]
    v_limit = [j.velocity_upper_limits()[0] for j in joints]
    return Supervisor(scenario.supervisor, scenario.controller.level1.fz_ref, q_lower, q_upper,
                      v_limit, scenario.controller.period, timer)


def _communication_delay(samples: int, period: float):
    """A system that delays the command by `samples` control periods (None for 0).

    A sampler updating at the same ticks as the integrator reads its output before the
    integrator's own update, which is itself one period: a ZeroOrderHold delays by exactly
    one period, and DiscreteTimeDelay(d) by d + 1.
    """
    if samples <= 0:
        return None
    if samples == 1:
        system = ZeroOrderHold(period, 7)
    else:
        system = DiscreteTimeDelay(period, samples - 1, 7)
    system.set_name("communication_delay")
    return system


def _draw_reference(meshcat, scenario, center, start_pose, X_W_base):
    """The reference path as a line in the recording (base-frame path, world coordinates)."""
    from pydrake.geometry import Rgba
    cfg = scenario.reference
    if cfg.shape == "circle":
        taus = np.linspace(cfg.lead_in, cfg.lead_in + cfg.period, 200)
    else:
        taus = np.zeros(2)
    points = np.array([list(path_xy(cfg, center, tau)) + [start_pose[2]] for tau in taus])
    points_W = np.array([X_W_base @ p for p in points]).T
    if cfg.shape == "point":
        points_W[2, 1] -= 0.02  # a short vertical tick at the point
    meshcat.SetLine("/drake/reference_path", points_W, 3.0, Rgba(0.1, 0.8, 0.1, 1.0))
