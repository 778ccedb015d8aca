"""The station's configuration: StationConfig (plant, start, servo, sensor, support, part)
and JointServoConfig, their defaults and their validation.

drake_polish.station builds the station from it (MakePolishingStation); its module
docstring says what each value stands for physically.
"""

import dataclasses
import math
from typing import List, Optional

import numpy as np
from pydrake.multibody.plant import MultibodyPlantConfig

from drake_polish.cell import arm_joint_count
from drake_polish.core.dh import SAWYER_Q0
from drake_polish.errors import ConfigError, prefixed, require
from drake_polish.part import FACETS_PER_RADIUS, PartConfig, part_surface, rest_height
from drake_polish.start import StartConfig
from drake_polish.station_tool import ToolConfig
from drake_polish.systems.ft_sensor import ForceTorqueSensorConfig
from drake_polish.systems.plate_support import PlateSupportConfig

# The plant step (s), chosen by the convergence study (docs/performance.md): the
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
        bandwidth_hz (Hz): per joint, or one value for all; f_RC of Section 8.1.
        pd_frequency_hz (Hz): natural frequency of each joint's PD loop, per the joint's own
            inertia at the initial configuration: its stiffness against forces.
        pd_damping_ratio (-): damping ratio of each joint's PD loop.
        gravity_compensation: feed forward the arm's (with sensor and tool) gravity torques.
        joint_stiffness (N·m/rad): a spring in series with each joint's servo (one value or
            one per joint; empty = rigid): Sawyer's series-elastic actuators. The servo is
            calibrated rigid (its bandwidth is the motor loop's); the link then sees the
            PD's stiffness in series with the spring, damped at pd_damping_ratio. Sawyer's
            spring constants were not found published: an assumption, swept.
        joint_friction (N·m): Coulomb (running) friction of each joint's bearings, on the
            link side of the spring (one value or one per joint; empty or 0 = none). Rethink's
            robot description gives every arm joint friction="5.0"; Drake's parser drops it.
            drake_polish.systems.joint_friction has the model.
        stiction_ratio (-): break-away over running friction, >= 1 (1: no stiction).
        friction_creep_speed (rad/s): the regularisation of sticking: a sticking joint
            creeps at this speed or less, and slips above it.
    """
    bandwidth_hz: List[float] = dataclasses.field(default_factory=lambda: list(SERVO_BANDWIDTH_HZ))
    pd_frequency_hz: float = 70.0
    pd_damping_ratio: float = 1.0
    gravity_compensation: bool = True
    joint_stiffness: List[float] = dataclasses.field(default_factory=list)
    joint_friction: List[float] = dataclasses.field(default_factory=list)
    stiction_ratio: float = 1.0
    friction_creep_speed: float = 1.0e-5

    def validate(self, num_joints: Optional[int] = None):
        for name in ("pd_frequency_hz", "pd_damping_ratio", "friction_creep_speed"):
            require(getattr(self, name) > 0, name, getattr(self, name), "must be > 0")
        counts = (1,) if num_joints is None else (1, num_joints)
        friction = list(self.joint_friction)
        require(all(math.isfinite(f) and f >= 0 for f in friction), "joint_friction",
                friction, "must be >= 0 (N·m)")
        require(not friction or num_joints is None or len(friction) in counts,
                "joint_friction", friction, f"needs one value or {num_joints} (one per joint)")
        require(math.isfinite(self.stiction_ratio) and self.stiction_ratio >= 1,
                "stiction_ratio", self.stiction_ratio,
                "must be >= 1 (break-away over running friction)")
        stiffness = list(self.joint_stiffness)
        require(all(k > 0 for k in stiffness), "joint_stiffness", stiffness,
                "must be positive (N·m/rad)")
        if stiffness:
            require(num_joints is None or len(stiffness) in counts, "joint_stiffness",
                    stiffness, f"needs one value or {num_joints} (one per joint)")
        bandwidth = list(self.bandwidth_hz)
        require(len(bandwidth) > 0 and all(f > 0 for f in bandwidth), "bandwidth_hz",
                bandwidth, "must be positive (Hz)")
        require(num_joints is None or len(bandwidth) in counts, "bandwidth_hz", bandwidth,
                f"needs one value or {num_joints} (one per joint)")
        return self

    def has_friction(self) -> bool:
        """Whether any joint has Coulomb friction."""
        return any(f > 0 for f in self.joint_friction)

    def bandwidths(self, n: int) -> np.ndarray:
        """The bandwidth of each of n joints (Hz)."""
        f = np.asarray(self.bandwidth_hz, dtype=float)
        if f.size == 1:
            return np.full(n, f[0])
        require(f.size == n, "bandwidth_hz", list(self.bandwidth_hz),
                f"needs one value or {n} (one per joint)")
        return f


CONTACT_APPROXIMATIONS = ("lagged", "similar", "sap")
CONTACT_MODELS = ("hydroelastic_with_fallback", "point")


@dataclasses.dataclass
class StationConfig:
    """The station: plant, initial configuration, servo, sensor, plate support.

    Attributes:
        plant: Drake's MultibodyPlantConfig (hydroelastic contact).
        plant.time_step (s): the plant's discrete step h; in simulation also the sensor's sample
            period (the 73 Hz filter runs at it).
        plant.use_sampled_output_ports: Drake's MultibodyPlant::SetUseSampledOutputPorts.
        plant.penetration_allowance (m): Drake's point-contact penetration allowance.
        plant.stiction_tolerance (m/s): the slip speed below which friction is stiction.
        plant.contact_model: "hydroelastic_with_fallback" (the tool's face on the part) or
            "point".
        plant.discrete_contact_approximation: Drake's contact solver: "lagged", "similar" or
            "sap" (the joint servo's PD needs a SAP-based one).
        plant.sap_near_rigid_threshold (-): SAP's near-rigid regime β (Castro et al. 2021).
        plant.contact_surface_representation: Drake's hydroelastic contact surface, "polygon"
            or "triangle".
        plant.adjacent_bodies_collision_filters: no collision between bodies a joint joins.
        q_initial (rad): the arm's initial joint angles; default the paper's q0.
        servo: the joint servo.
        sensor: the wrist F/T sensor.
        plate_support: what holds the plate (or the curved part).
        start: where the tool starts: checked before every run, or computed
            (StartConfig; drake_polish.start).
        part: the part: the flat plate, or a curved shell (PartConfig; drake_polish.part).
        tool: the tool's face: rigid, or a compliant pad (ToolConfig;
            drake_polish.station_tool).
        profile: the station profile the values start from, a shipped name
            (diagrams/stations/<name>.yaml) or a .yaml file; empty: the defaults here. It is
            applied when scenario data is loaded (drake_polish.station_profiles: the
            profile's values under the file's own station keys); in a StationConfig built
            in code it is only a record.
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
    part: PartConfig = dataclasses.field(default_factory=PartConfig)
    tool: ToolConfig = dataclasses.field(default_factory=ToolConfig)
    profile: str = ""

    def surface(self):
        """The part's working surface (drake_polish.part.Surface; None: the flat plate).
        Reads a user's mesh; writes nothing."""
        return part_surface(self.part, self.plate_support.half_size)

    def part_rest_height(self) -> float:
        """The part frame's height above the table at rest (m)."""
        return rest_height(self.part, self.plate_support.half_size)

    def validate(self):
        """Types, ranges and the rules between keys (ConfigError, keys relative to the
        station); reads a user's mesh file, and writes nothing (prepare_station makes the
        part and checks the start)."""
        plant = self.plant
        require(plant.discrete_contact_approximation in CONTACT_APPROXIMATIONS,
                "plant.discrete_contact_approximation", plant.discrete_contact_approximation,
                f"is not one of {', '.join(CONTACT_APPROXIMATIONS)} (the joint servo's PD "
                f"needs a SAP-based approximation)")
        require(plant.contact_model in CONTACT_MODELS, "plant.contact_model",
                plant.contact_model, f"is not one of {', '.join(CONTACT_MODELS)}")
        require(0 < plant.time_step < math.inf, "plant.time_step", plant.time_step,
                "must be a finite number > 0 s (a discrete plant)")
        if self.tool.pad_modulus is not None and plant.contact_model == "point":
            raise ConfigError("a compliant pad needs hydroelastic contact (plant.contact_model: "
                              "hydroelastic_with_fallback); under point contact it is no pad",
                              key="tool.pad_modulus", value=self.tool.pad_modulus)
        n = arm_joint_count()
        require(len(self.q_initial) == n, "q_initial", list(self.q_initial),
                f"needs {n} joint angles")
        for key, config in (("servo", self.servo), ("sensor", self.sensor),
                            ("plate_support", self.plate_support), ("start", self.start),
                            ("tool", self.tool)):
            with prefixed(key):
                config.validate(n) if key == "servo" else config.validate()
        with prefixed("part"):
            self.part.validate(self.plate_support.half_size)
            try:
                self.surface()
            except (ValueError, OSError, IndexError) as error:  # the user's file, read
                if isinstance(error, ConfigError):
                    raise
                raise ConfigError(str(error), key="file", value=self.part.file) from error
        if self.part.curved and self.plate_support.corner_held():
            lifted = [k.time for k in self.plate_support.keyframes if k.lift > 0]
            raise ConfigError(
                "a curved part cannot be lifted at a corner nor held by a hand: the hanging-"
                "sheet model is a flat sheet's (drop the keyframes' lift and "
                "plate_support.hand, or use station.part.shape: flat)", key="plate_support",
                value={"lift_at": lifted})
        return self

    def warnings(self) -> List[str]:
        """What runs but breaks a guideline: a grid coarser than the part_resolution sweep
        supports (key relative to the station, then the words)."""
        part = self.part
        if part.curved and part.shape != "mesh" and part.fixed_resolution() is not None \
                and part.fixed_resolution() > part.smallest_radius() / FACETS_PER_RADIUS:
            return [f"part.resolution {part.resolution:g} m is coarser than the radius / "
                    f"{FACETS_PER_RADIUS:g} = {part.smallest_radius() / FACETS_PER_RADIUS:.4f}"
                    f" m the part_resolution sweep supports: the facets may show in the force"]
        return []


__all__ = [
    "CONTACT_APPROXIMATIONS",
    "CONTACT_MODELS",
    "DEFAULT_PLANT_STEP",
    "JointServoConfig",
    "SERVO_BANDWIDTH_HZ",
    "StationConfig",
]
