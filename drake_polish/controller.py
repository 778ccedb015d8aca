"""MakePolishingController: the paper's controller (Fig. 1) as one Drake Diagram.

    wrench ─► ForceSensorFilter ─► [SensorFaults] ─► force law ─(A1, b1)─┐
                                                       (Level 1 + gain)  │
    arm_state ─► ToolKinematics ─► Jn: force law; p, J: TrackingTask ◄─ ReferencePath
    arm_state ─► HomeConfigurationTask                                   │
    Levels 1-3 ─► TaskPrioritySolver ─► VelocityCommandIntegrator ─► [delay] ─► Supervisor
        ─► qdot_command, status

Two inputs, the raw wrench of the wrist sensor (ForceTorqueSensor's convention, at the
sensor's rate) and the measured arm state [q; q̇]; its outputs are the joint velocity
command for the robot's own joint controllers, the supervisor's status, and the signals a
runner logs (LOGGED_OUTPUTS). A simulated station or a hardware bridge connects to it the
same way.

Every control system updates on the one period Ts; everything between the force read and
the integrator is computed from its inputs, so the command sent at tick k uses the force
read at tick k (the paper's loop), with the one sample of zero-order hold to tick k+1.

The force law (Level 1 and, for the sliding mode, its switching-gain adapter) is one
sub-Diagram with fixed ports (FORCE_LAW_INPUTS, FORCE_LAW_OUTPUTS): MakeForceLaw builds
the one `controller.force_law` names (MakeSlidingModeForceLaw, the paper's; or a baseline:
MakeBaselineForceLaw); another law replaces it by building a Diagram with the same ports.
Along a path with a planned force (the dwell planner's ReferenceTrajectory.force) the
force law has one input more, fz_ref (Fz,ref and its rate), from the reference path;
without one it is built as it always was, on the constant controller.level1.fz_ref.
"""

import dataclasses
import math
from typing import List, Optional

import numpy as np
from pydrake.common import RandomDistribution
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import (ConstantVectorSource, DiscreteTimeDelay, PassThrough,
                                        RandomSource, ZeroOrderHold)

from drake_polish.cell import BASE_FRAME, TCP_FRAME, MakeArmPlant, arm_joints, arm_limits
from drake_polish.core.dh import SAWYER_Q0
from drake_polish.core.levels import LEVEL1_JN_ROWS
from drake_polish.core.switching_gains import SwitchingGainConfig, make_gain_law
from drake_polish.errors import prefixed, require
from drake_polish.systems.admittance_force_task import (AdmittanceForceTask,
                                                        AdmittanceForceTaskConfig,
                                                        impedance_config)
from drake_polish.systems.force_filter import ForceSensorFilter, ForceSensorFilterConfig
from drake_polish.systems.home_task import HomeConfigurationTask, HomeConfigurationTaskConfig
from drake_polish.systems.kinematics import ToolKinematics
from drake_polish.systems.pi_force_task import PIForceTask, PIForceTaskConfig
from drake_polish.systems.reference import (ReferencePath, ReferencePathConfig,
                                            ReferenceTrajectory)
from drake_polish.systems.sensor_faults import FaultsConfig, SensorFaults
from drake_polish.systems.sliding_mode_task import (SlidingModeForceTask,
                                                    SlidingModeForceTaskConfig)
from drake_polish.systems.supervisor import Supervisor, SupervisorConfig
from drake_polish.systems.switching_gain_adapter import SwitchingGainAdapter
from drake_polish.systems.task_priority_solver import TaskPrioritySolver
from drake_polish.systems.tracking_task import TrackingTask, TrackingTaskConfig
from drake_polish.systems.velocity_integrator import VelocityCommandIntegrator

# Level 1's laws (controller.force_law), and how reports name them (the sliding mode by its
# switching-gain law: FSG, M1-M5, EQ).
FORCE_LAWS = ("sliding_mode", "pi", "admittance", "impedance")
BASELINE_LABELS = {"pi": "PI", "admittance": "admittance", "impedance": "impedance"}


@dataclasses.dataclass
class ControllerConfig:
    """The paper's controller (Fig. 1) and how it talks to the robot (a scenario's
    `controller:`).

    Attributes:
        period (s): Ts, the period of every control system; a whole multiple of the plant
            step.
        sensor_filter: the 73 Hz first-order filter (it runs at the sensor's rate: the
            plant step in simulation).
        force_law: Level 1's law once engaged: "sliding_mode" (the paper's; FSG and every
            ASG law, by `switching_gain`), or a baseline: "pi", "admittance", "impedance".
        level1: what every force law shares: Kc, Fz,ref, the sign convention, the approach
            phase and engagement (and Kc is every law's bandwidth budget, 1/Kc).
        switching_gain: the switching-gain law (FSG, M1-M5) of the sliding mode.
        pi: the PI baseline's gains (force_law "pi").
        admittance: the admittance baseline's (force_law "admittance").
        impedance: the impedance baseline's, an admittance with a virtual spring
            (force_law "impedance").
        level2: reference tracking.
        level3: the pull toward the home configuration.
        rcond (-): relative tolerance of the pseudoinverses (Section 7: 0.01).
        allow_design_rule_violations: accept a configuration that breaks Section 6's
            frequency rules, with a warning, instead of refusing it.
    """
    period: float = 0.02
    sensor_filter: ForceSensorFilterConfig = dataclasses.field(
        default_factory=ForceSensorFilterConfig)
    force_law: str = "sliding_mode"
    level1: SlidingModeForceTaskConfig = dataclasses.field(
        default_factory=SlidingModeForceTaskConfig)
    switching_gain: SwitchingGainConfig = dataclasses.field(default_factory=SwitchingGainConfig)
    pi: PIForceTaskConfig = dataclasses.field(default_factory=PIForceTaskConfig)
    admittance: AdmittanceForceTaskConfig = dataclasses.field(
        default_factory=AdmittanceForceTaskConfig)
    impedance: AdmittanceForceTaskConfig = dataclasses.field(default_factory=impedance_config)
    level2: TrackingTaskConfig = dataclasses.field(default_factory=TrackingTaskConfig)
    level3: HomeConfigurationTaskConfig = dataclasses.field(
        default_factory=HomeConfigurationTaskConfig)
    rcond: float = 0.01
    allow_design_rule_violations: bool = False

    def validate(self, num_joints: Optional[int] = None):
        """ConfigError naming the field (relative to the controller) that cannot be used."""
        require(0 < self.period < math.inf, "period", self.period, "must be a finite number > 0 s")
        require(self.sensor_filter.cutoff_hz > 0, "sensor_filter.cutoff_hz",
                self.sensor_filter.cutoff_hz, "must be > 0 Hz")
        require(0 <= self.rcond < 1, "rcond", self.rcond, "must lie in [0, 1)")
        require(self.force_law in FORCE_LAWS, "force_law", self.force_law,
                f"is not a force law (choose one of {', '.join(FORCE_LAWS)})")
        with prefixed("switching_gain"):
            make_gain_law(self.switching_gain, len(LEVEL1_JN_ROWS))
        for key in ("level1", "pi", "admittance", "impedance", "level2", "level3"):
            with prefixed(key):
                getattr(self, key).validate()
        if num_joints is not None:
            require(len(self.level3.q0) == num_joints, "level3.q0", list(self.level3.q0),
                    f"needs {num_joints} joint angles")
        return self


def law_label(controller: ControllerConfig) -> str:
    """How reports name a controller's Level 1 law: FSG, M1-M5, PI, admittance, impedance."""
    return BASELINE_LABELS.get(controller.force_law, controller.switching_gain.law)


# The force law's ports (its sub-Diagram exports exactly these; and FORCE_REFERENCE_INPUT
# where the force follows a planned profile).
FORCE_LAW_INPUTS = ("wrench", "Jn", "arm_state")
FORCE_REFERENCE_INPUT = "fz_ref"
FORCE_LAW_OUTPUTS = ("A", "b", "phi", "sigma", "engaged", "acceleration", "switching_gain",
                     "adapted")
# The controller's outputs besides qdot_command and status, for the runner's logs.
LOGGED_OUTPUTS = ("wrench_filtered", "wrench_seen", "phi", "sigma", "engaged",
                  "switching_gain", "adapted", "level1_acceleration", "pose", "pose_ref",
                  "tracking_error", "qdot_integrated", "level1_min_singular_value")
# Level 1's outputs every force law's task system has (ForceTaskBase).
_TASK_OUTPUTS = ("A", "b", "phi", "sigma", "engaged", "acceleration")


@dataclasses.dataclass
class PolishingControllerConfig:
    """What the controller diagram is built from (units in each config's docstring).

    Attributes:
        controller: the control law and its period (a scenario's `controller:`).
        reference: Level 2's reference path (`reference:`).
        supervisor: the safety thresholds (`supervisor:`).
        faults: faults injected between the sensor and the controller, and the
            communication delay to the robot (`faults:`).
        q_initial: the arm's joint angles at the start (rad): the reference path starts at
            the tool pose there.
        sensor_period: the period of the raw wrench samples (s): the plant step in
            simulation, the sensor stream's period on a robot. The 73 Hz filter runs at it.
        trajectory: a planned path's points and clock (reference shapes raster, spiral,
            boundary, waypoints; drake_polish.toolpath plans it), None for the others.
    """
    controller: ControllerConfig = dataclasses.field(default_factory=ControllerConfig)
    reference: ReferencePathConfig = dataclasses.field(default_factory=ReferencePathConfig)
    supervisor: SupervisorConfig = dataclasses.field(default_factory=SupervisorConfig)
    faults: FaultsConfig = dataclasses.field(default_factory=FaultsConfig)
    q_initial: List[float] = dataclasses.field(default_factory=lambda: list(SAWYER_Q0))
    sensor_period: float = 0.0025
    trajectory: Optional[ReferenceTrajectory] = None


def MakeSlidingModeForceLaw(ctrl: ControllerConfig, num_joints: int,
                            fz_ref_input: bool = False) -> Diagram:
    """The paper's force law: SlidingModeForceTask and its SwitchingGainAdapter (Level 1);
    with fz_ref_input, Fz,ref from its input fz_ref."""
    builder = DiagramBuilder()
    level1 = builder.AddNamedSystem("level1_sliding_mode", SlidingModeForceTask(
        ctrl.level1, num_joints, ctrl.period, fz_ref_input))
    adapter = builder.AddNamedSystem("switching_gain_adapter", SwitchingGainAdapter(
        ctrl.switching_gain, ctrl.period, len(LEVEL1_JN_ROWS)))
    builder.Connect(adapter.GetOutputPort("switching_gain"), level1.GetInputPort("switching_gain"))
    builder.Connect(level1.GetOutputPort("phi"), adapter.GetInputPort("phi"))
    builder.Connect(level1.GetOutputPort("engaged"), adapter.GetInputPort("enabled"))
    _ExportLawInputs(builder, level1, fz_ref_input)
    for name in _TASK_OUTPUTS:
        builder.ExportOutput(level1.GetOutputPort(name), name)
    for name in ("switching_gain", "adapted"):
        builder.ExportOutput(adapter.GetOutputPort(name), name)
    diagram = builder.Build()
    diagram.set_name("force_law")
    return diagram


def _ExportLawInputs(builder, level1, fz_ref_input: bool):
    names = FORCE_LAW_INPUTS + ((FORCE_REFERENCE_INPUT,) if fz_ref_input else ())
    for name in names:
        builder.ExportInput(level1.GetInputPort(name), name)


def MakeBaselineTask(ctrl: ControllerConfig, num_joints: int, fz_ref_input: bool = False):
    """The Level 1 task system of a baseline force law (ctrl.force_law: pi, admittance,
    impedance), on ctrl.level1's rows, approach and engagement."""
    if ctrl.force_law == "pi":
        return PIForceTask(ctrl.level1, ctrl.pi, num_joints, ctrl.period, fz_ref_input)
    if ctrl.force_law in ("admittance", "impedance"):
        return AdmittanceForceTask(ctrl.level1, getattr(ctrl, ctrl.force_law), num_joints,
                                   ctrl.period, fz_ref_input)
    raise ValueError(f"{ctrl.force_law!r} is not a baseline force law (pi, admittance, "
                     f"impedance)")


def MakeBaselineForceLaw(ctrl: ControllerConfig, num_joints: int,
                         fz_ref_input: bool = False) -> Diagram:
    """A baseline force law (no switching gain: its switching_gain and adapted outputs are
    constant zeros, so that the logs and the supervisor see the same ports)."""
    builder = DiagramBuilder()
    level1 = builder.AddNamedSystem(f"level1_{ctrl.force_law}",
                                    MakeBaselineTask(ctrl, num_joints, fz_ref_input))
    zeros = builder.AddNamedSystem("no_switching_gain", ConstantVectorSource(
        np.zeros(len(LEVEL1_JN_ROWS))))
    _ExportLawInputs(builder, level1, fz_ref_input)
    for name in _TASK_OUTPUTS:
        builder.ExportOutput(level1.GetOutputPort(name), name)
    for name in ("switching_gain", "adapted"):
        builder.ExportOutput(zeros.get_output_port(), name)
    diagram = builder.Build()
    diagram.set_name("force_law")
    return diagram


def MakeForceLaw(ctrl: ControllerConfig, num_joints: int,
                 fz_ref_input: bool = False) -> Diagram:
    """The force law `ctrl.force_law` names (fz_ref_input: with the input fz_ref)."""
    if ctrl.force_law == "sliding_mode":
        return MakeSlidingModeForceLaw(ctrl, num_joints, fz_ref_input)
    return MakeBaselineForceLaw(ctrl, num_joints, fz_ref_input)


def MakePolishingController(config: PolishingControllerConfig = PolishingControllerConfig(),
                            arm_plant=None, force_law: Optional[Diagram] = None) -> Diagram:
    """Builds the controller Diagram (see the module docstring). Systems are named.

    Args:
        config: what to build.
        arm_plant: the arm model for the kinematics and the joint limits (default:
            MakeArmPlant()); the diagram keeps it alive.
        force_law: a Diagram with the ports FORCE_LAW_INPUTS / FORCE_LAW_OUTPUTS in place of
            the one the configuration names (default: MakeForceLaw(config.controller)).

    Input ports: wrench (6, raw, sensor convention), arm_state (2n).
    Output ports: qdot_command (n), status (SupervisorStatus), and LOGGED_OUTPUTS.
    """
    ctrl = config.controller
    Ts = ctrl.period
    arm_plant = MakeArmPlant() if arm_plant is None else arm_plant
    n = len(arm_joints(arm_plant))
    builder = DiagramBuilder()
    wrench_in, arm_in = _AddInputs(builder, n)
    arm_state = arm_in.get_output_port()

    # The reading: the sensor electronics' filter, then any injected faults.
    force_filter = builder.AddNamedSystem("force_filter", ForceSensorFilter(
        ctrl.sensor_filter, config.sensor_period))
    builder.Connect(wrench_in.get_output_port(), force_filter.get_input_port())
    wrench_seen = _AddSensorFaults(builder, config.faults, Ts, force_filter.get_output_port())

    kinematics = builder.AddNamedSystem("tool_kinematics", ToolKinematics(
        arm_plant, TCP_FRAME, BASE_FRAME))
    builder.Connect(arm_state, kinematics.get_input_port())
    varying = config.trajectory is not None and config.trajectory.force is not None
    law = builder.AddSystem(force_law if force_law is not None
                            else MakeForceLaw(ctrl, n, varying))
    for name, port in (("wrench", wrench_seen), ("Jn", kinematics.GetOutputPort("Jn")),
                       ("arm_state", arm_state)):
        builder.Connect(port, law.GetInputPort(name))

    reference, level2, solver, integrator = _AddLevels2And3(
        builder, config, n, kinematics, law, arm_state)
    if varying:  # the planned force along the path
        builder.Connect(reference.GetOutputPort(FORCE_REFERENCE_INPUT),
                        law.GetInputPort(FORCE_REFERENCE_INPUT))
    command = _AddCommunicationDelay(builder, int(config.faults.communication_delay_samples),
                                     Ts, n, integrator.get_output_port())

    supervisor = _AddSupervisor(builder, config, arm_plant, command, wrench_seen, arm_state,
                                kinematics, solver, law)
    builder.ExportOutput(supervisor.GetOutputPort("qdot_safe"), "qdot_command")
    builder.ExportOutput(supervisor.GetOutputPort("status"), "status")
    logged = {name: law.GetOutputPort(name)
              for name in ("phi", "sigma", "engaged", "switching_gain", "adapted")}
    logged["level1_acceleration"] = law.GetOutputPort("acceleration")
    logged.update(wrench_filtered=force_filter.get_output_port(), wrench_seen=wrench_seen,
                  pose=kinematics.GetOutputPort("pose"),
                  pose_ref=reference.GetOutputPort("pose_ref"),
                  tracking_error=level2.GetOutputPort("error"),
                  qdot_integrated=integrator.get_output_port(),
                  level1_min_singular_value=solver.GetOutputPort("level1_min_singular_value"))
    for name in LOGGED_OUTPUTS:
        builder.ExportOutput(logged[name], name)
    diagram = builder.Build()
    diagram.set_name("controller")
    return diagram


def _AddSupervisor(builder, config, arm_plant, command, wrench_seen, arm_state, kinematics,
                   solver, law):
    """The supervisor, on the robot's side of the link: last before the joint servo."""
    q_lower, q_upper, v_limit = arm_limits(arm_plant)
    supervisor = builder.AddNamedSystem("supervisor", Supervisor(
        config.supervisor, config.controller.level1.fz_ref, q_lower, q_upper, v_limit,
        config.controller.period))
    for name, port in (("qdot_command", command), ("wrench", wrench_seen),
                       ("arm_state", arm_state), ("Jn", kinematics.GetOutputPort("Jn")),
                       ("level1_min_singular_value",
                        solver.GetOutputPort("level1_min_singular_value")),
                       ("engaged", law.GetOutputPort("engaged"))):
        builder.Connect(port, supervisor.GetInputPort(name))
    return supervisor


def _AddLevels2And3(builder, config, n, kinematics, law, arm_state):
    """The reference path, Levels 2 and 3, the task-priority solver over the three levels,
    and the integrator of its q̈c."""
    ctrl = config.controller
    Ts = ctrl.period
    start_pose = kinematics.evaluate(config.q_initial)[0]
    reference = builder.AddNamedSystem("reference_path", ReferencePath(
        config.reference, start_pose, Ts, config.trajectory))
    builder.Connect(law.GetOutputPort("engaged"), reference.GetInputPort("engaged"))
    level2 = builder.AddNamedSystem("level2_tracking", TrackingTask(ctrl.level2, n, Ts))
    builder.Connect(kinematics.GetOutputPort("pose"), level2.GetInputPort("pose"))
    builder.Connect(kinematics.GetOutputPort("J"), level2.GetInputPort("J"))
    builder.Connect(arm_state, level2.GetInputPort("arm_state"))
    builder.Connect(reference.GetOutputPort("pose_ref"), level2.GetInputPort("pose_ref"))
    level3 = builder.AddNamedSystem("level3_home", HomeConfigurationTask(ctrl.level3))
    builder.Connect(arm_state, level3.GetInputPort("arm_state"))

    solver = builder.AddNamedSystem("task_priority_solver", TaskPrioritySolver(
        [len(LEVEL1_JN_ROWS), level2.num_rows, n], n, ctrl.rcond))
    for i, task in enumerate((law, level2, level3), start=1):
        builder.Connect(task.GetOutputPort("A"), solver.GetInputPort(f"A_{i}"))
        builder.Connect(task.GetOutputPort("b"), solver.GetInputPort(f"b_{i}"))
    integrator = builder.AddNamedSystem("velocity_integrator", VelocityCommandIntegrator(Ts, n))
    builder.Connect(solver.GetOutputPort("qddot_command"), integrator.get_input_port())
    return reference, level2, solver, integrator


def _AddInputs(builder, n):
    """Pass-through systems for the two inputs, so that several systems can read each."""
    wrench = builder.AddNamedSystem("wrench_input", PassThrough(6))
    arm = builder.AddNamedSystem("arm_state_input", PassThrough(2 * n))
    builder.ExportInput(wrench.get_input_port(), "wrench")
    builder.ExportInput(arm.get_input_port(), "arm_state")
    return wrench, arm


def _AddSensorFaults(builder, faults: FaultsConfig, period, wrench_port):
    """What the controller reads: `wrench_port` through any injected sensor faults."""
    if not faults.affects_reading:
        return wrench_port
    sensor_faults = builder.AddNamedSystem("sensor_faults", SensorFaults(faults, period))
    builder.Connect(wrench_port, sensor_faults.GetInputPort("wrench"))
    noise = builder.AddNamedSystem("fault_noise", RandomSource(
        RandomDistribution.kGaussian, 6, period))
    builder.Connect(noise.get_output_port(), sensor_faults.GetInputPort("noise"))
    return sensor_faults.GetOutputPort("wrench_seen")


def _AddCommunicationDelay(builder, samples: int, period: float, n: int, command_port):
    """`command_port` delayed by `samples` control periods (unchanged for 0).

    A sampler updating at the same ticks as the integrator reads its output before the
    integrator's own update, which is itself one period: a ZeroOrderHold delays by exactly
    one period, and DiscreteTimeDelay(d) by d + 1.
    """
    if samples <= 0:
        return command_port
    if samples == 1:
        system = ZeroOrderHold(period, n)
    else:
        system = DiscreteTimeDelay(period, samples - 1, n)
    builder.AddNamedSystem("communication_delay", system)
    builder.Connect(command_port, system.get_input_port())
    return system.get_output_port()


def controller_start_pose(controller: Diagram) -> np.ndarray:
    """The tool pose at q_initial that the controller's reference path starts from."""
    return controller.GetSubsystemByName("reference_path").start_pose


def AddPolishingController(builder: DiagramBuilder, config: PolishingControllerConfig,
                           wrench_port, arm_state_port, arm_plant=None,
                           force_law: Optional[Diagram] = None) -> Diagram:
    """Adds MakePolishingController(config) to `builder` and connects its two inputs.

    Returns the controller; its `qdot_command` output goes to the robot's joint velocity
    command input (the caller connects it).
    """
    controller = builder.AddSystem(MakePolishingController(config, arm_plant, force_law))
    builder.Connect(wrench_port, controller.GetInputPort("wrench"))
    builder.Connect(arm_state_port, controller.GetInputPort("arm_state"))
    return controller
