"""The polishing station: MultibodyPlant + SceneGraph, wrist sensor, Sawyer's joint servo, plate support.

`MakePolishingStation(config)` returns a Diagram with one input and a few outputs:

    qdot_command (7)  ->  [ joint servo -> plant <- plate support ]  ->  wrench (6, noisy)
                                                                        wrench_true (6)
                                                                        arm_state (14)
                                                                        support_state (11)
                                                                        body_poses, contact_results,
                                                                        plant_state

Where the compliance lives (the chain the tool meets, in series):
    * the joint servo: PD on every joint (implicit in the SAP solver) at `pd_frequency_hz`
      per joint inertia; at q0 this is stiff at the tool compared to the rest (see
      `tool_stiffness_report`);
    * the contact: the plate's compliant hydroelastic box (20 mm deep, so that no press
      reaches its mid-plane) against the rigid tool, about 5e4 N/m over the 43x43 mm face
      (the sheet's local flexibility and a pad);
    * the plate's support (PlateSupport): 5e3 N/m while resting on the table, and the
      softer bending of a sheet held at one corner.
The effective normal stiffness at the tool resting on the plate is about 4e3 N/m (the
order of the real Sawyer's series-elastic chain, 1e3-1e4 N/m); `tool_stiffness_report`
computes it.

Contact: hydroelastic, the plate a compliant box and the tool a rigid box; discrete step
DEFAULT_PLANT_STEP (2.5 ms) with the "lagged" approximation (SAP-based). Measured (at the
earlier 2 ms step) on the station alone in a static
14 N press (53 contact polygons): lagged, similar and sap cost the same within the
machine's noise (475-500 µs per step) and read the same normal force (14.08 N), but sap
leaves a 1.2 N tangential force where lagged and similar leave 0.52 N (its regularized
friction creeps); lagged is Drake's default. Rejected: the plate as a compliant half-space
(16 contact polygons instead of 40-55, about 2.5x cheaper) crashes Drake's broad phase in
GeometryState::FinalizePoseUpdate once the half-space's body moves (segfaults seen 6-55 s
into runs).

Imperfections the controller must tolerate, with their magnitudes:
    * joint friction: viscous damping 5.0 N·m·s/rad on every joint (the published value);
    * servo lag: the commanded velocity passes a first-order lag and is integrated to the
      position target of a PD at `pd_frequency_hz` (70 Hz); the lag is found for the plant
      step so that a velocity step is followed with the time constant of the joint's
      `bandwidth_hz`: 30 Hz on the shoulder and elbow joints, 23 Hz on the last wrist joint
      (f_RC ≈ 30 Hz, Section 8.1), at any step;
    * sensor noise: seeded Gaussian, 0.03 N and 3e-4 N·m per axis per 2 ms sample, at the
      same spectral density at the plant step;
    * communication delay: none inside the station; the diagram can add k samples.
"""

import dataclasses
import functools
import math
from typing import List, Optional

import numpy as np
from pydrake.common import RandomDistribution
from pydrake.geometry import (CollisionFilterDeclaration, GeometrySet, MeshcatVisualizer,
                             MeshcatVisualizerParams, Role)
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import LoadModelDirectives, Parser, ProcessModelDirectives
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import PdControllerGains
from pydrake.systems.controllers import InverseDynamics
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (Adder, ConstantVectorSource, Gain, LinearSystem,
                                        RandomSource, Saturation, SharedPointerSystem)

from drake_polish.core.dh import SAWYER_Q0
from drake_polish.model_paths import ARM_DIRECTIVES, CELL_DIRECTIVES, ConfigureParser
from drake_polish.systems.ft_sensor import ForceTorqueSensor, ForceTorqueSensorConfig
from drake_polish.systems.plate_support import PlateSupport, PlateSupportConfig

ARM_MODEL = "sawyer"
TOOL_MODEL = "polishing_tool"
PLATE_MODEL = "plate"
TCP_FRAME = "tcp"
BASE_FRAME = "base"
PLATE_THICKNESS = 0.003
PLATE_CONTACT_DEPTH = 0.02  # the plate's compliant collision box (models/scene/plate.sdf)
# The plant step (s), chosen by the convergence study in the README (Performance): the
# comparison's metrics at 2.5 ms (8 steps per control period) lie within the tolerances of
# a 1 ms reference; at 4 ms FSG's force error with the corner lifted does not (0.47-0.63 N
# RMS against 0.30 N), and at 5 ms the arm's tracking of the circle drifts by 2.4 mm.
DEFAULT_PLANT_STEP = 0.0025


# The servo's bandwidth per joint (Hz): what the servo of the earlier 2 ms model measured
# (a 70 Hz command lag and 70 Hz PD loops, one plant step late), f_RC ≈ 30 Hz of Section
# 8.1 on the shoulder and elbow; the wrist joints are slower, their friction dwarfing their
# inertia.
SERVO_BANDWIDTH_HZ = (30.1, 30.1, 30.1, 30.3, 29.0, 27.4, 22.8)


@dataclasses.dataclass
class JointServoConfig:
    """Sawyer's low-level joint velocity controller (as simulated).

    Each joint: the commanded velocity passes a first-order lag, is integrated to a position
    target, and a stiff PD loop (implicit in the plant's solver) follows it. The servo is
    defined by its response: each joint follows a step of commanded velocity with the time
    constant of a first-order lag at bandwidth_hz, whatever the plant step (the lag's corner
    is found for the step, see servo_lag_frequencies: the PD's implicit discretization slows
    it as the step grows, and the lag makes up for it).

    Attributes:
        bandwidth_hz: per joint, or one value for all (Hz); f_RC of Section 8.1.
        pd_frequency_hz: natural frequency of each joint's PD loop, per the joint's own
            inertia at the initial configuration (Hz): its stiffness against forces.
        pd_damping_ratio: damping ratio of each joint's PD loop (-).
        gravity_compensation: feed forward the arm's (with sensor and tool) gravity torques.
        joint_stiffness: a spring in series with each joint's servo (N·m/rad; one value or
            one per joint; empty = rigid): Sawyer's series-elastic actuators. The servo is
            calibrated rigid (its bandwidth is the motor loop's); the link then sees the
            PD's stiffness in series with the spring, damped at pd_damping_ratio. Sawyer's
            spring constants were not found published: an assumption, swept.
    """
    bandwidth_hz: List[float] = dataclasses.field(default_factory=lambda: list(SERVO_BANDWIDTH_HZ))
    pd_frequency_hz: float = 70.0
    pd_damping_ratio: float = 1.0
    gravity_compensation: bool = True
    joint_stiffness: List[float] = dataclasses.field(default_factory=list)

    def validate(self):
        for name in ("pd_frequency_hz", "pd_damping_ratio"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        if any(not k > 0 for k in self.joint_stiffness):
            raise ValueError(f"joint_stiffness must be positive (N·m/rad), got "
                             f"{list(self.joint_stiffness)}")
        if len(self.bandwidth_hz) == 0 or any(not f > 0 for f in self.bandwidth_hz):
            raise ValueError(f"bandwidth_hz must be positive (Hz), got {list(self.bandwidth_hz)}")
        return self

    def bandwidths(self, n: int) -> np.ndarray:
        """The bandwidth of each of n joints (Hz)."""
        f = np.asarray(self.bandwidth_hz, dtype=float)
        if f.size == 1:
            return np.full(n, f[0])
        if f.size != n:
            raise ValueError(f"bandwidth_hz has {f.size} values for {n} joints")
        return f


@dataclasses.dataclass
class StartConfig:
    """How the run starts (checked before every run).

    Attributes:
        clearance: if set, q_initial is computed: the tool perpendicular to the part's
            surface at t = 0, this far (m) above the surface point below the TCP at the given
            q_initial (Drake's InverseKinematics, the solution closest to q_initial). None:
            q_initial as given.
        max_clearance: the start check refuses a tool whose face starts farther than this
            above the part (m): at the approach's 5 mm/s, 0.05 m takes 10 s.
    """
    clearance: Optional[float] = None
    max_clearance: float = 0.05

    def validate(self):
        if self.clearance is not None and not 0 < self.clearance <= self.max_clearance:
            raise ValueError(f"station.start.clearance must lie in (0, max_clearance = "
                             f"{self.max_clearance:g}] m, got {self.clearance}")
        if not self.max_clearance > 0:
            raise ValueError(f"station.start.max_clearance must be > 0 m, got "
                             f"{self.max_clearance}")
        return self


@dataclasses.dataclass
class StationConfig:
    """The station: plant, initial configuration, servo, sensor, plate support.

    Attributes:
        plant: Drake's MultibodyPlantConfig (time_step in s; hydroelastic contact).
        q_initial: the arm's initial joint angles (rad); default the paper's q0.
        servo: the joint servo.
        sensor: the wrist F/T sensor.
        plate_support: what holds the plate.
        start: where the tool starts: checked before every run, or computed
            (StartConfig; drake_polish.start).
    """
    plant: MultibodyPlantConfig = dataclasses.field(default_factory=lambda: MultibodyPlantConfig(
        time_step=DEFAULT_PLANT_STEP, discrete_contact_approximation="lagged",
        use_sampled_output_ports=False,
        contact_model="hydroelastic_with_fallback"))
    q_initial: List[float] = dataclasses.field(default_factory=lambda: list(SAWYER_Q0))
    servo: JointServoConfig = dataclasses.field(default_factory=JointServoConfig)
    sensor: ForceTorqueSensorConfig = dataclasses.field(default_factory=ForceTorqueSensorConfig)
    plate_support: PlateSupportConfig = dataclasses.field(default_factory=PlateSupportConfig)
    start: StartConfig = dataclasses.field(default_factory=StartConfig)


def load_cell(plant: MultibodyPlant, directives: str = CELL_DIRECTIVES):
    """Adds the models of `directives` (a package:// URL) to `plant`."""
    parser = ConfigureParser(Parser(plant))
    path = parser.package_map().ResolveUrl(directives)
    return ProcessModelDirectives(LoadModelDirectives(path), parser)


def MakeArmPlant(time_step: float = 0.0) -> MultibodyPlant:
    """The arm with sensor and tool, its base welded to the world: the controller's model."""
    plant = MultibodyPlant(time_step)
    load_cell(plant, ARM_DIRECTIVES)
    plant.Finalize()
    return plant


def arm_joints(plant: MultibodyPlant):
    """The arm's actuated joints in actuator order (Sawyer: right_j0 ... right_j6): the one
    place that knows which joints the controller commands. `plant` must be finalized."""
    arm = plant.GetModelInstanceByName(ARM_MODEL)
    return [plant.get_joint_actuator(a).joint() for a in plant.GetJointActuatorIndices(arm)]


@functools.lru_cache(maxsize=1)
def arm_joint_count() -> int:
    """The number of joints the controller commands (7 for Sawyer), from the arm model."""
    return len(arm_joints(MakeArmPlant()))


def arm_limits(plant: MultibodyPlant):
    """(q_lower, q_upper, v_limit) of the arm's joints (rad, rad/s), from the model."""
    joints = arm_joints(plant)
    return (np.array([j.position_lower_limits()[0] for j in joints]),
            np.array([j.position_upper_limits()[0] for j in joints]),
            np.array([j.velocity_upper_limits()[0] for j in joints]))


def _joint_inertia_and_friction(arm_plant: MultibodyPlant, q):
    context = arm_plant.CreateDefaultContext()
    arm_plant.SetPositions(context, q)
    M = np.diag(arm_plant.CalcMassMatrix(context))
    b = np.array([j.default_damping() for j in arm_joints(arm_plant)])
    return M, b


def _pd_gains(M, b, w, zeta):
    """kp = M·ω² + b·ω, kd = 2ζ·M·ω. The b·ω term keeps the wrist joints, whose friction
    (5 N·m·s/rad) dwarfs their inertia, from lagging by b/kp."""
    return M * w * w + b * w, 2 * zeta * M * w


def servo_step_response(M, b, w, zeta, lag_hz, h, duration):
    """q̇/q̇c of one joint after a unit step of commanded velocity, at t = 0, h, 2h, ...

    The discrete servo as the station simulates it: the command lag and its integral to
    the position target (a feedthrough LinearSystem at step h), then the PD acting
    implicitly in the plant's step, M(v⁺ - v)/h = -kp(q + h·v⁺ - q_d) - kd(v⁺ - v_d) - b·v⁺,
    q⁺ = q + h·v⁺ (SAP's PD and joint damping). The joint alone: its inertia M (kg·m²),
    friction b (N·m·s/rad); w the PD's natural frequency (rad/s).
    """
    kp, kd = _pd_gains(M, b, w, zeta)
    a = math.exp(-2 * math.pi * lag_hz * h)
    D = M + h * (h * kp + kd + b)
    v_f = q_d = q = v = 0.0
    response = [0.0]
    for _ in range(int(round(duration / h))):
        v_f = a * v_f + (1 - a)       # the lag's output over this step (feedthrough)
        q_d = q_d + h * v_f
        v = (M * v - h * kp * (q - q_d) + h * kd * v_f) / D
        q = q + h * v
        response.append(v)
    return np.array(response)


def _time_constant(response, h):
    """The time at which a unit step response first reaches 1 - 1/e (interpolated)."""
    target = 1 - math.exp(-1)
    k = int(np.argmax(response >= target))
    if response[k] < target:
        return math.inf
    return h * (k - 1 + (target - response[k - 1]) / (response[k] - response[k - 1]))


def servo_lag_frequencies(arm_plant: MultibodyPlant, q, config: JointServoConfig,
                          h: float) -> np.ndarray:
    """The command lag's corner (Hz) of each joint so that the simulated servo at plant step
    h follows a velocity step with the time constant 1/(2π·bandwidth_hz) (bisection on the
    model of servo_step_response, each joint with its own inertia at q and friction)."""
    M, b = _joint_inertia_and_friction(arm_plant, q)
    bandwidths = config.bandwidths(len(M))
    w = 2 * np.pi * config.pd_frequency_hz
    lags = np.empty(len(M))
    for i in range(len(M)):
        target = 1.0 / (2 * np.pi * bandwidths[i])
        lo, hi = 0.1, 1e5
        for _ in range(60):
            mid = math.sqrt(lo * hi)
            tau = _time_constant(servo_step_response(
                M[i], b[i], w, config.pd_damping_ratio, mid, h, 10 * target + 10 * h), h)
            lo, hi = (mid, hi) if tau > target else (lo, mid)
        if hi > 0.99e5:
            raise ValueError(f"station.servo: joint {i} cannot follow a velocity step at "
                             f"{bandwidths[i]:g} Hz with a {config.pd_frequency_hz:g} Hz PD at "
                             f"a {h:g} s plant step (raise pd_frequency_hz)")
        lags[i] = math.sqrt(lo * hi)
    return lags


def joint_pd_gains(arm_plant: MultibodyPlant, q, config: JointServoConfig):
    """(kp, kd) per joint at configuration q: kp = M_ii·ω² + b_i·ω, kd = 2ζ·M_ii·ω; with
    joint_stiffness k_s, kp in series with k_s and kd = 2ζ·√(M_ii·kp) for that kp."""
    M, b = _joint_inertia_and_friction(arm_plant, q)
    kp, kd = _pd_gains(M, b, 2 * np.pi * config.pd_frequency_hz, config.pd_damping_ratio)
    if len(config.joint_stiffness):
        if len(config.joint_stiffness) not in (1, kp.size):
            raise ValueError(f"station.servo.joint_stiffness has {len(config.joint_stiffness)} "
                             f"values for {kp.size} joints (give one or {kp.size})")
        k_s = np.broadcast_to(np.asarray(config.joint_stiffness, dtype=float), kp.shape)
        kp = kp * k_s / (kp + k_s)
        kd = 2 * config.pd_damping_ratio * np.sqrt(M * kp)
    return kp, kd


def _servo_lag_integrator(n, time_step, lag_hz, q_initial):
    """Discrete [v_f; q_des]: v_f low-passes q̇c at lag_hz (per joint), q_des integrates v_f.

    The output is the state after this step's update (a feedthrough of q̇c): the plant's
    step that starts now already works toward it, instead of one step later.
    """
    a = np.diag(np.exp(-2 * np.pi * np.asarray(lag_hz) * time_step))
    I = np.eye(n)
    A = np.block([[a, 0 * I], [time_step * a, I]])
    B = np.vstack([I - a, time_step * (I - a)])
    C = np.block([[time_step * a, I], [a, 0 * I]])   # output [q_des⁺; v_des⁺]
    D = np.vstack([time_step * (I - a), I - a])
    system = LinearSystem(A, B, C, D, time_step)
    system.configure_default_state(np.concatenate([np.zeros(n), q_initial]))
    return system


def MakePolishingStation(config: StationConfig = StationConfig(), meshcat=None,
                         visualization_period: float = 1 / 32, seed: int = 0):
    """Builds the station Diagram (see the module docstring). Systems are named.

    With a `meshcat`, a MeshcatVisualizer publishes the illustration geometry every
    `visualization_period` seconds of simulated time. `seed` seeds what the station itself
    draws at random when it is built (the hand's drift; the sensor's noise is drawn from the
    Context's random generator).
    """
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(config.plant, builder)
    load_cell(plant)
    arm = plant.GetModelInstanceByName(ARM_MODEL)
    arm_plant = MakeArmPlant()
    joints = arm_joints(arm_plant)
    from drake_polish.start import initial_positions  # it builds on this module
    q_initial = np.asarray(initial_positions(config), dtype=float)
    if q_initial.shape != (len(joints),):
        raise ValueError(f"q_initial needs {len(joints)} joint angles, got {q_initial.size}")

    # The joint servo's PD acts as the plant's PD-controlled actuators: implicit in the
    # SAP solver, stable in stiff contact at the plant step (an explicit PD at 40 Hz and
    # 2 ms rings at the Nyquist frequency once the tool touches the plate).
    kp, kd = joint_pd_gains(arm_plant, q_initial, config.servo)
    for i, joint in enumerate(joints):
        # Before Finalize, look the actuators up by name (index lists are not built yet).
        index = plant.GetJointActuatorByName(joint.name(), arm).index()
        plant.get_mutable_joint_actuator(index).set_controller_gains(
            PdControllerGains(p=kp[i], d=kd[i]))
    plant.Finalize()
    plant.SetDefaultPositions(arm, q_initial)
    _filter_collisions(plant, scene_graph)

    if config.plant.time_step <= 0:
        raise ValueError("the station needs a discrete plant (plant.time_step > 0)")

    _AddJointServo(builder, plant, arm_plant, config.servo, q_initial,
                   servo_lag_frequencies(arm_plant, q_initial, config.servo,
                                         config.plant.time_step))
    _AddWristSensor(builder, plant, config.sensor)
    _AddPlateSupport(builder, plant, config.plate_support, seed)
    builder.ExportOutput(plant.get_state_output_port(arm), "arm_state")
    builder.ExportOutput(plant.get_state_output_port(), "plant_state")
    builder.ExportOutput(plant.get_body_poses_output_port(), "body_poses")
    builder.ExportOutput(plant.get_contact_results_output_port(), "contact_results")
    builder.ExportOutput(scene_graph.get_query_output_port(), "query_object")
    if meshcat is not None:
        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, MeshcatVisualizerParams(
            role=Role.kIllustration, publish_period=visualization_period))
    station = builder.Build()
    station.set_name("station")
    return station


def _AddJointServo(builder, plant, arm_plant, servo: JointServoConfig, q_initial, lag_hz):
    """Sawyer's joint velocity servo: velocity limits, servo lag, integration to the
    position target of the plant's PD actuators, and gravity compensation."""
    arm = plant.GetModelInstanceByName(ARM_MODEL)
    n = plant.num_velocities(arm)
    _, _, v_limit = arm_limits(plant)
    saturation = builder.AddNamedSystem("velocity_limits", Saturation(-v_limit, v_limit))
    lag = builder.AddNamedSystem("joint_servo", _servo_lag_integrator(
        n, plant.time_step(), lag_hz, q_initial))
    builder.Connect(saturation.get_output_port(), lag.get_input_port())
    builder.ExportInput(saturation.get_input_port(), "qdot_command")
    builder.Connect(lag.get_output_port(), plant.get_desired_state_input_port(arm))
    # Gravity compensation feeds forward; the PD acts inside the plant's solver, and the
    # plant clips the sum to the effort limits.
    if servo.gravity_compensation:
        # InverseDynamics keeps only a pointer to arm_plant: the diagram owns it.
        SharedPointerSystem.AddToBuilder(builder, arm_plant)
        gravity = builder.AddNamedSystem("gravity_compensation", InverseDynamics(
            arm_plant, InverseDynamics.InverseDynamicsMode.kGravityCompensation))
        builder.Connect(plant.get_state_output_port(arm), gravity.get_input_port_estimated_state())
        builder.Connect(gravity.get_output_port_generalized_force(),
                        plant.get_actuation_input_port(arm))
    else:
        zero = builder.AddNamedSystem("no_gravity_compensation", ConstantVectorSource(np.zeros(n)))
        builder.Connect(zero.get_output_port(), plant.get_actuation_input_port(arm))


def _AddWristSensor(builder, plant, sensor_config: ForceTorqueSensorConfig):
    """The wrist F/T sensor and its seeded noise: outputs wrench (noisy) and wrench_true."""
    sensor = builder.AddNamedSystem("ft_sensor", ForceTorqueSensor(
        plant, _sensor_weld(plant), plant.GetFrameByName(TCP_FRAME), sensor_config))
    builder.Connect(plant.get_reaction_forces_output_port(), sensor.GetInputPort("reaction_forces"))
    builder.Connect(plant.get_body_poses_output_port(), sensor.GetInputPort("body_poses"))
    noise = builder.AddNamedSystem(
        "sensor_noise", RandomSource(RandomDistribution.kGaussian, 6, plant.time_step()))
    noise_std = np.array(sensor_config.noise_std_at(plant.time_step()))
    noise_gain = builder.AddNamedSystem("sensor_noise_std", Gain(noise_std))
    noisy = builder.AddNamedSystem("sensor_adder", Adder(2, 6))
    builder.Connect(noise.get_output_port(), noise_gain.get_input_port())
    builder.Connect(noise_gain.get_output_port(), noisy.get_input_port(1))
    builder.Connect(sensor.get_output_port(), noisy.get_input_port(0))
    builder.ExportOutput(noisy.get_output_port(), "wrench")
    builder.ExportOutput(sensor.get_output_port(), "wrench_true")


def _AddPlateSupport(builder, plant, support_config: PlateSupportConfig, seed: int = 0):
    """The plate's support (PlateSupport) applying its forces to the plate."""
    plate_body = plant.GetBodyByName(PLATE_MODEL)
    support = builder.AddNamedSystem("plate_support", PlateSupport(
        plant, plate_body, plant.GetFrameByName(TCP_FRAME), plate_rest_pose(plant),
        support_config, seed))
    builder.Connect(plant.get_body_poses_output_port(), support.GetInputPort("body_poses"))
    builder.Connect(plant.get_state_output_port(plate_body.model_instance()),
                    support.GetInputPort("plate_state"))
    builder.Connect(support.GetOutputPort("generalized_forces"),
                    plant.get_applied_generalized_force_input_port())
    builder.ExportOutput(support.GetOutputPort("support_state"), "support_state")


def plate_rest_pose(plant: MultibodyPlant) -> RigidTransform:
    """X_W_rest: the plate's top surface lying on the table (the plate body frame at rest)."""
    context = plant.CreateDefaultContext()
    X_W_seat = plant.GetFrameByName("plate_seat").CalcPoseInWorld(context)
    return X_W_seat @ RigidTransform([0, 0, PLATE_THICKNESS])


def _sensor_weld(plant: MultibodyPlant):
    tool_body = plant.GetBodyByName("tool", plant.GetModelInstanceByName(TOOL_MODEL))
    for joint_index in plant.GetJointIndices(tool_body.model_instance()):
        joint = plant.get_joint(joint_index)
        if joint.child_body().index() == tool_body.index():
            return joint
    raise RuntimeError("no weld joint carries the tool: check the model directives")


def _filter_collisions(plant: MultibodyPlant, scene_graph):
    """Arm, sensor and tool never collide among themselves nor with the pedestal they
    stand on; the plate, the sensor and the tool do not touch the table in the contact
    model (PlateSupport carries the plate, and the tool meets the table only through it)."""
    def geometries(model_names):
        ids = []
        for name in model_names:
            for body_index in plant.GetBodyIndices(plant.GetModelInstanceByName(name)):
                ids += plant.GetCollisionGeometriesForBody(plant.get_body(body_index))
        return GeometrySet(ids)
    manager = scene_graph.collision_filter_manager()
    manager.Apply(CollisionFilterDeclaration().ExcludeWithin(
        geometries([ARM_MODEL, "ft_sensor", TOOL_MODEL])))
    pedestal = plant.GetBodyByName("pedestal")
    manager.Apply(CollisionFilterDeclaration().ExcludeBetween(
        GeometrySet(plant.GetCollisionGeometriesForBody(pedestal)),
        geometries([ARM_MODEL, "ft_sensor", TOOL_MODEL])))
    manager.Apply(CollisionFilterDeclaration().ExcludeBetween(
        geometries([PLATE_MODEL, "ft_sensor", TOOL_MODEL]), geometries(["workcell"])))


def tool_stiffness_report(config: StationConfig = StationConfig()):
    """The normal stiffness (N/m) at the tool of each element of the chain and in series."""
    arm_plant = MakeArmPlant()
    q = np.asarray(config.q_initial, dtype=float)
    kp, _ = joint_pd_gains(arm_plant, q, config.servo)
    context = arm_plant.CreateDefaultContext()
    arm_plant.SetPositions(context, q)
    tcp = arm_plant.GetFrameByName(TCP_FRAME)
    from pydrake.multibody.tree import JacobianWrtVariable
    J = arm_plant.CalcJacobianSpatialVelocity(
        context, JacobianWrtVariable.kV, tcp, np.zeros(3), arm_plant.world_frame(), tcp)
    Jz = J[5, :]
    k_servo = 1.0 / float(Jz @ (Jz / kp))
    contact = contact_stiffness()
    k_support = config.plate_support.table_stiffness
    k_total = 1.0 / (1 / k_servo + 1 / contact + 1 / k_support)
    # About the tool's x (and y): the face tilting on the compliant box (k per area over the
    # face, k·a²/12) in series with the support's rotational spring k_table·ℓ².
    rotational_contact = contact * TOOL_FACE_SIDE ** 2 / 12.0
    rotational_support = k_support * config.plate_support.rotational_length ** 2
    return {"servo_N_per_m": k_servo, "contact_N_per_m": contact,
            "support_N_per_m": k_support, "series_N_per_m": k_total,
            "rotational_contact_Nm_per_rad": rotational_contact,
            "rotational_support_Nm_per_rad": rotational_support,
            "rotational_series_Nm_per_rad": 1.0 / (1 / rotational_contact
                                                    + 1 / rotational_support)}


TOOL_FACE_SIDE = 0.043  # the tool's square face (m), models/end_effector/polishing_tool.sdf


def contact_stiffness(modulus=2.7e5, face_side=TOOL_FACE_SIDE,
                      half_depth=PLATE_CONTACT_DEPTH / 2):
    """Hydroelastic normal stiffness of the tool face on the plate: E·A / (d/2) (N/m), d the
    depth of the plate's compliant collision box (see models/scene/plate.sdf)."""
    return modulus * face_side ** 2 / half_depth
