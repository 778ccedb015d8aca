"""PlateSupport: what holds the plate — the table, a hand at one corner — as a force system.

The plate is a rigid free body in the MultibodyPlant; it carries the contact geometry and
the inertia of the sheet. What the tool feels of the sheet's flexibility comes from this
system: a reduced ("driving-point") model of a flexible sheet. At every plant step it finds
the point s of the sheet under the tool centre point and holds the plate there with:

* a normal spring-damper pulling point s to its unloaded height h(s), with the local
  stiffness k(s) a point load meets there;
* a rotational spring-damper pulling the plate normal at s toward the unloaded sheet's
  normal there, with stiffness k(s)·ℓ² (ℓ = rotational_length);
* in-plane springs holding the plate origin and yaw to the support frame (fixturing or
  friction with the table), and the plate's weight carried at its centre of mass.

The unloaded sheet, and so h(s) and k(s):

* Resting on the table: flat, k(s) = table_stiffness everywhere.
* Held at one corner, lifted by H (keyframe `lift`): the sheet leaves the table along a line
  perpendicular to the diagonal through the held corner, at distance free_span D from it
  (3 mm polycarbonate is stiff enough to lift nearly straight: its heavy-elastica lift-off
  length exceeds the 0.57 m diagonal). With ξ the distance from that line toward the
  corner, the unloaded height is h = H·ξ/D, and a point load at 0 < ξ < D meets the
  bending of a beam of span D (simply supported by the table line and the hand):

      1/k_hanging(ξ) = ξ²(D-ξ)²/(3·EI·D) + (ξ/D)²/k_hand + (1-ξ/D)²/k_table,

  in parallel, once pushed down through the gap h to the table, with the table itself:
  f(u) = u·k_hanging + k_table·max(0, u - h). This is where the compliance gradient comes
  from: a tool circling on a sheet held at one corner meets soft bending on the lifted side
  and the table's stiffness where it pushes the sheet down onto it.

A curved part (drake_polish.part) lies on a fixture of its own shape: s is the point of its
curved surface under the tool, held to where it rests with k(s) = table_stiffness; such a
part is never lifted at a corner.

Keyframes (piecewise linear in time) move and tilt the support frame, scale every stiffness,
and lift the held corner: a scenario changes what the tool feels only through the support,
never by touching a sensor reading.

Input ports: body_poses (the plant's), plate_state (the plate's 13 positions and velocities).
Output ports: spatial_forces (to the plant's applied_spatial_force input), support_state
    (SupportState): x y z of the support frame origin (m, world), roll pitch yaw of the
    support frame (rad, Drake's RollPitchYaw), k(s) at the tool (N/m), lift H (m), the
    deflection u (m), the sheet point s_x, s_y under the tool (m, plate frame).
"""

import bisect
import dataclasses
import math
from typing import List

import numpy as np
from pydrake.common.containers import namedview
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import LeafSystem

from drake_polish.systems.caching import DeclareCachedValue

SupportState = namedview("SupportState", [
    "x", "y", "z", "roll", "pitch", "yaw", "stiffness", "lift", "deflection", "s_x", "s_y"])
SUPPORT_STATE_SIZE = len(SupportState._fields)


@dataclasses.dataclass
class SupportKeyframe:
    """The support at one instant; values in between are interpolated linearly.

    Attributes:
        time: s.
        offset: translation of the support frame from its rest pose (m), in the rest frame.
        rpy_deg: roll, pitch, yaw of the support frame about the pivot (degrees).
        stiffness_scale: factor on every stiffness of the support (1 = nominal).
        lift: height the held corner is lifted above the table (m); 0 = resting.
    """
    time: float = 0.0
    offset: List[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    rpy_deg: List[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    stiffness_scale: float = 1.0
    lift: float = 0.0


@dataclasses.dataclass
class HandMotionConfig:
    """How the hand holding the corner moves while it holds it (added to the lift, m).

    A person holding a half-kilogram sheet at arm's length does not hold still: the slow
    drift of a held hand is where nearly all the power of its motion lies (98.9 % below
    2 Hz, Riviere et al. 1997); physiological tremor (6-12 Hz, 0.05-0.2 mm) is two orders
    smaller. No figure for tens of seconds of holding such a sheet was found
    (../shared/facts/human_hand.md): the drift's size is an assumption, to be swept.

    Attributes:
        drift_amplitude: the seeded, band-limited random vertical motion of the held corner,
            scaled like a sinusoid of this amplitude (RMS = amplitude/√2) (m). It is a sum of
            `components` sinusoids of random phase at frequencies spread over
            (0, drift_bandwidth_hz]; its peaks reach about 1.5-2 amplitudes.
        drift_bandwidth_hz: the drift's band (Hz).
        sinusoid_amplitude: a plain sinusoidal vertical motion of the held corner (m).
        sinusoid_frequency_hz: its frequency (Hz).
        components: how many sinusoids make the random drift (-).
    """
    drift_amplitude: float = 0.0
    drift_bandwidth_hz: float = 0.5
    sinusoid_amplitude: float = 0.0
    sinusoid_frequency_hz: float = 0.2
    components: int = 16

    def validate(self):
        for name in ("drift_amplitude", "sinusoid_amplitude"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"plate support: hand.{name} must be >= 0 m, got "
                                 f"{getattr(self, name)}")
        for name in ("drift_bandwidth_hz", "sinusoid_frequency_hz"):
            if not getattr(self, name) > 0:
                raise ValueError(f"plate support: hand.{name} must be > 0 Hz, got "
                                 f"{getattr(self, name)}")
        if not self.components >= 1:
            raise ValueError(f"plate support: hand.components must be >= 1, got "
                             f"{self.components}")
        return self


class HandMotion:
    """The held corner's vertical motion d(t) (m) of a HandMotionConfig and a seed."""

    def __init__(self, config: HandMotionConfig, seed: int = 0):
        rng = np.random.default_rng([int(seed), 0x4A4E44])  # its own stream per seed
        n = int(config.components)
        # Frequencies spread over the band (one per sub-band, placed at random in it).
        frequencies = (np.arange(n) + rng.uniform(0.0, 1.0, n)) * config.drift_bandwidth_hz / n
        phases = rng.uniform(0.0, 2 * np.pi, n)
        a = config.drift_amplitude / math.sqrt(n)  # RMS of the sum = amplitude/√2
        self._terms = [(a, 2 * math.pi * float(f), float(ph))
                       for f, ph in zip(frequencies, phases)] if a > 0 else []
        if config.sinusoid_amplitude > 0:
            self._terms.append((config.sinusoid_amplitude,
                                2 * math.pi * config.sinusoid_frequency_hz, 0.0))
        self.active = bool(self._terms)

    def __call__(self, t: float) -> float:
        return sum(a * math.sin(w * t + ph) for a, w, ph in self._terms)


@dataclasses.dataclass
class PushConfig:
    """An operator pushing the plate in its plane at a constant speed from t0 to t1: the
    support frame (and so the fixtured plate) slides by speed·(t - t0) meanwhile.

    Attributes:
        speed: m/s (0 = no push). A hand slides an object at up to hundreds of mm/s
            (self-selected peak speeds moving a glass: 660-720 mm/s); no figure was found
            for pushing a sheet under a tool: swept.
        direction_deg: in the table plane, from the rest frame's x axis (deg).
        t0, t1: when the push starts and stops (s).
    """
    speed: float = 0.0
    direction_deg: float = 0.0
    t0: float = 0.0
    t1: float = 0.0

    def validate(self):
        if not self.speed >= 0:
            raise ValueError(f"plate support: push.speed must be >= 0 m/s, got {self.speed}")
        if self.speed > 0 and not self.t1 > self.t0:
            raise ValueError(f"plate support: push.t1 must come after push.t0, got "
                             f"{self.t0} and {self.t1}")
        return self

    def offset(self, t: float):
        """The push's displacement (m) in the rest frame at time t."""
        travel = self.speed * min(max(t - self.t0, 0.0), self.t1 - self.t0)
        a = math.radians(self.direction_deg)
        return (travel * math.cos(a), travel * math.sin(a), 0.0)


@dataclasses.dataclass
class PlateSupportConfig:
    """Parameters of the plate's support. Defaults: a 400x400x3 mm polycarbonate sheet.

    Attributes:
        table_stiffness: normal stiffness under the tool of the sheet lying on the table
            (N/m): the compliant mount the trial set-up needed (5e3 N/m).
        damping_ratio: of the normal and rotational springs, per the plate's mass (-).
        rotational_length: ℓ, rotational stiffness = k(s)·ℓ² (m); 0.1155 m = 0.4/√12 is
            that of a rigid 0.4 m plate on a uniform table.
        inplane_stiffness: translational fixturing in the plate plane (N/m).
        yaw_stiffness: fixturing about the normal (N·m/rad).
        sheet_bending_stiffness: EI of the held sheet along the diagonal (N·m²):
            2.3 GPa · (3 mm)³/12 · 0.2 m effective width = 1.035.
        free_span: D, from the line where the held sheet leaves the table to the held
            corner (m).
        hand_stiffness: the hand's grip at the held corner (N/m).
        held_corner: the held corner in the plate frame (m).
        half_size: half the side of the plate (m); the tool point is clamped to the plate.
        pivot: the point the support rotates about, in its rest frame (m).
        keyframes: the support over time (at least one).
        hand: the held corner's own motion while it is lifted (HandMotionConfig).
        push: an operator pushing the plate in its plane (PushConfig).
    """
    table_stiffness: float = 5.0e3
    damping_ratio: float = 0.3
    rotational_length: float = 0.1155
    inplane_stiffness: float = 2.0e4
    yaw_stiffness: float = 100.0
    sheet_bending_stiffness: float = 1.035
    free_span: float = 0.5
    hand_stiffness: float = 2.0e3
    held_corner: List[float] = dataclasses.field(default_factory=lambda: [0.2, 0.2])
    half_size: float = 0.2
    pivot: List[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    keyframes: List[SupportKeyframe] = dataclasses.field(
        default_factory=lambda: [SupportKeyframe()])
    hand: HandMotionConfig = dataclasses.field(default_factory=HandMotionConfig)
    push: PushConfig = dataclasses.field(default_factory=PushConfig)

    def corner_held(self) -> bool:
        """Whether a corner is ever lifted or moved by the hand (the hanging-sheet model)."""
        return (any(k.lift > 0 for k in self.keyframes) or self.hand.drift_amplitude > 0
                or self.hand.sinusoid_amplitude > 0)

    def validate(self):
        self.hand.validate()
        self.push.validate()
        for name in ("table_stiffness", "rotational_length", "inplane_stiffness",
                     "yaw_stiffness", "sheet_bending_stiffness", "free_span",
                     "hand_stiffness", "half_size"):
            if not getattr(self, name) > 0:
                raise ValueError(f"plate support: {name} must be > 0, got "
                                 f"{getattr(self, name)}")
        if not self.damping_ratio >= 0:
            raise ValueError(f"plate support: damping_ratio must be >= 0, got "
                             f"{self.damping_ratio}")
        if not self.keyframes:
            raise ValueError("plate support: keyframes needs at least one entry")
        if len(self.held_corner) != 2 or not np.hypot(*self.held_corner) > 0:
            raise ValueError(f"plate support: held_corner needs x, y (m) away from the centre, "
                             f"got {list(self.held_corner)}")
        if len(self.pivot) != 3:
            raise ValueError(f"plate support: pivot needs x, y, z (m), got {list(self.pivot)}")
        times = [k.time for k in self.keyframes]
        if any(b < a for a, b in zip(times, times[1:])):
            raise ValueError(f"plate support: keyframe times must not decrease, got {times}")
        for k in self.keyframes:
            if len(k.offset) != 3 or len(k.rpy_deg) != 3:
                raise ValueError(f"plate support: a keyframe needs offset [x, y, z] and rpy_deg "
                                 f"[roll, pitch, yaw], got {list(k.offset)} and "
                                 f"{list(k.rpy_deg)} at t = {k.time}")
            if not k.stiffness_scale > 0:
                raise ValueError(f"plate support: stiffness_scale must be > 0, got "
                                 f"{k.stiffness_scale} at t = {k.time}")
            if not k.lift >= 0:
                raise ValueError(f"plate support: lift must be >= 0, got {k.lift} at "
                                 f"t = {k.time}")
        return self


def support_in_rest(offset, rpy, pivot) -> RigidTransform:
    """X_rest_S: the support frame moved by `offset` (m) and turned by roll-pitch-yaw `rpy`
    (rad) about `pivot` (m), all in the rest frame."""
    pivot = np.asarray(pivot, dtype=float)
    return (RigidTransform(np.asarray(offset, dtype=float) + pivot)
            @ RigidTransform(RotationMatrix(RollPitchYaw(np.asarray(rpy, dtype=float))))
            @ RigidTransform(-pivot))


def keyframe_table(keyframes: List[SupportKeyframe]):
    """(times, rows): rows = [offset(3), rpy (rad, 3), stiffness_scale, lift] per keyframe."""
    times = np.array([k.time for k in keyframes], dtype=float)
    rows = np.array([list(k.offset) + list(np.radians(k.rpy_deg))
                     + [k.stiffness_scale, k.lift] for k in keyframes], dtype=float)
    return times, rows


class _Schedule:
    """The keyframe table as plain floats, for the per-step lookup (numpy's per-call cost
    dominates on 8-vectors): values at t, and whether the support frame is still there."""

    def __init__(self, table):
        times, rows = table
        self.times = [float(x) for x in times]
        self.rows = [[float(x) for x in row] for row in rows]
        # Segment i runs from keyframe i-1 to i; the frame does not move over it when the
        # offset and angles of its two ends are equal.
        self.still = [True] + [self.rows[i - 1][:6] == self.rows[i][:6]
                               for i in range(1, len(self.rows))] + [True]

    def at(self, t: float):
        """(row of values at t, index of the keyframe whose frame holds there or None)."""
        times, rows = self.times, self.rows
        if t <= times[0] or len(times) == 1:
            return rows[0], 0
        if t >= times[-1]:
            return rows[-1], len(rows) - 1
        i = bisect.bisect_right(times, t)
        w = (t - times[i - 1]) / (times[i] - times[i - 1])
        a, b = rows[i - 1], rows[i]
        return [(1 - w) * x + w * y for x, y in zip(a, b)], (i if self.still[i] else None)


def interpolate_keyframes(table, t: float):
    """(offset, rpy_rad, stiffness_scale, lift) at time t, held beyond the ends."""
    times, rows = table
    if t <= times[0] or len(times) == 1:
        values = rows[0]
    elif t >= times[-1]:
        values = rows[-1]
    else:
        i = int(np.searchsorted(times, t, side="right"))
        w = (t - times[i - 1]) / (times[i] - times[i - 1])
        values = (1 - w) * rows[i - 1] + w * rows[i]
    return values[:3], values[3:6], float(values[6]), float(values[7])


# 3-vector helpers on tuples of floats (numpy's per-call cost is ~1-15 µs on 3-vectors).
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _scale(k, a):
    return (k * a[0], k * a[1], k * a[2])


def _mat_vec(R, v):
    return (_dot(R[0], v), _dot(R[1], v), _dot(R[2], v))


def _mat_t_vec(R, v):
    return (R[0][0] * v[0] + R[1][0] * v[1] + R[2][0] * v[2],
            R[0][1] * v[0] + R[1][1] * v[1] + R[2][1] * v[2],
            R[0][2] * v[0] + R[1][2] * v[1] + R[2][2] * v[2])


def hanging_sheet(xi, lift, config: PlateSupportConfig, scale: float):
    """(h, dh/dξ, k_hanging) of the corner-held sheet at ξ; k_hanging = 0 off the free span."""
    D = config.free_span
    if lift <= 0 or xi <= 0:
        return 0.0, 0.0, 0.0
    x = min(xi, D)
    compliance = (x * x * (D - x) ** 2 / (3.0 * config.sheet_bending_stiffness * D)
                  + (x / D) ** 2 / config.hand_stiffness
                  + (1.0 - x / D) ** 2 / config.table_stiffness) / scale
    return lift * x / D, (lift / D if xi < D else 0.0), 1.0 / compliance


def _floating_joint(plant, body):
    for index in plant.GetJointIndices(body.model_instance()):
        joint = plant.get_joint(index)
        if joint.child_body().index() == body.index() and joint.num_velocities() == 6:
            return joint
    raise ValueError(f"{body.name()} is not a free body")


class PlateSupport(LeafSystem):
    """Holds the plate: the table and a hand at one corner (see the module docstring)."""

    def __init__(self, plant, plate_body, tcp_frame, X_W_rest: RigidTransform,
                 config=PlateSupportConfig(), seed: int = 0, surface=None):
        """seed: of the hand's random drift (the scenario's seed). surface: a curved
        part's working surface (drake_polish.part.Surface; None = the flat sheet); such a
        part lies on a fixture of its own shape, k(s) = table_stiffness everywhere, and is
        never lifted at a corner."""
        super().__init__()
        self._config = config.validate()
        self._surface = surface
        if surface is not None and config.corner_held():
            raise ValueError("plate support: a curved part cannot be lifted at a corner "
                             "(the hanging-sheet model is a flat sheet's)")
        self._hand = HandMotion(config.hand, seed)
        self._push = config.push if config.push.speed > 0 else None
        self._plate_index = plate_body.index()
        self._tool_index = tcp_frame.body().index()
        self._p_ToolTcp = tcp_frame.GetFixedPoseInBodyFrame().translation()
        self._X_W_rest = X_W_rest
        self._mass = plate_body.default_mass()
        self._p_PCom = tuple(plate_body.default_com())
        self._weight_support = tuple(-self._mass * plant.gravity_field().gravity_vector())
        I = plate_body.default_rotational_inertia().CopyToFullMatrix3()
        self._inplane_inertia = float(I[0, 0])
        # The support's forces are explicit in the plant's step h (computed from the state at
        # its start): a damper c on an inertia m is stable there only for c·h/m < 2, and
        # rings beyond 1. Each damping coefficient is capped at m/h (at a 4 ms step that
        # lowers only the in-plane fixturing's, from a damping ratio of 1 to 0.67).
        h = plant.time_step()
        self._c_max_translation = self._mass / h if h > 0 else math.inf
        self._c_max_rotation = self._inplane_inertia / h if h > 0 else math.inf
        corner = np.asarray(config.held_corner, dtype=float)
        self._corner_distance = float(np.linalg.norm(corner))
        self._diagonal = tuple(corner / self._corner_distance)
        self._keyframes = keyframe_table(config.keyframes)
        self._schedule = _Schedule(self._keyframes)
        # The support's pose at each keyframe, computed once: between two keyframes that do
        # not move it (most of a run) the pose is one of these.
        self._keyframe_poses = [self._compute_support_pose(np.array(row[:3]), np.array(row[3:6]))
                                for row in self._schedule.rows]
        self._p_ToolTcp = tuple(float(x) for x in self._p_ToolTcp)
        floating = _floating_joint(plant, plate_body)
        self._R_WF = plant.CalcRelativeTransform(
            plant.CreateDefaultContext(), plant.world_frame(),
            floating.frame_on_parent()).rotation().matrix().tolist()
        # Where the plate's six generalized forces go in the plant's (torque about the
        # plate origin, then force, both in the floating joint's parent frame F).
        self._num_velocities = plant.num_velocities()
        self._plate_velocity_start = floating.velocity_start()
        self._poses_port = self.DeclareAbstractInputPort(
            "body_poses", AbstractValue.Make([RigidTransform()]))
        self._plate_state_port = self.DeclareVectorInputPort("plate_state", 13)
        # Both outputs come from one evaluation per change of time or inputs.
        self._evaluation = DeclareCachedValue(
            self, "support forces and state", self._evaluate,
            {self.time_ticket(), self.all_input_ports_ticket()})
        self._forces_port = self.DeclareAbstractOutputPort(
            "spatial_forces",
            lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc_forces, {self._evaluation.ticket()})
        # The same forces as generalized forces of the whole plant (zero but for the
        # plate's floating joint): a vector input of the plant, cheaper per step.
        self.DeclareVectorOutputPort("generalized_forces", self._num_velocities,
                                     self._calc_generalized_forces,
                                     {self._evaluation.ticket()})
        self.DeclareVectorOutputPort("support_state", SUPPORT_STATE_SIZE, self._calc_state,
                                     {self._evaluation.ticket()})

    def support_pose(self, t: float):
        """(p_WS, R_WS, z, x, y axes of S): the unloaded sheet's frame at time t."""
        return self._support_at(t)[0]

    def _support_at(self, t: float):
        """(pose of S as support_pose gives it, stiffness scale, lift) at time t."""
        row, still = self._schedule.at(t)
        if self._push is not None and t > self._push.t0:
            offset = np.array(row[:3]) + self._push.offset(t)
            pose = self._compute_support_pose(offset, np.array(row[3:6]))
        else:
            pose = (self._keyframe_poses[still] if still is not None else
                    self._compute_support_pose(np.array(row[:3]), np.array(row[3:6])))
        lift = row[7]
        if self._hand.active and lift > 0:
            # The hand moves the corner it holds; faded in over the first 20 mm of the lift
            # so that picking the sheet up does not start with a jump.
            lift = max(0.0, lift + min(1.0, lift / 0.02) * self._hand(t))
        return pose, row[6], lift

    def _compute_support_pose(self, offset, rpy):
        X_WS = self._X_W_rest @ support_in_rest(offset, rpy, self._config.pivot)
        R = X_WS.rotation().matrix()
        return (tuple(X_WS.translation().tolist()), R, tuple(R[:, 2].tolist()),
                tuple(R[:, 0].tolist()), tuple(R[:, 1].tolist()))

    def _evaluate(self, context):
        """(torque, force, state) at the current context: everything both ports need.

        Plain float arithmetic on 3-tuples: this runs at every plant step, and numpy's
        per-call overhead on 3-vectors would dominate the simulation's cost.
        """
        cfg = self._config
        (p_WS, R_WS, z_S, x_S, y_S), scale, lift = self._support_at(context.get_time())
        poses = self._poses_port.Eval(context)
        X_WP = poses[self._plate_index].GetAsMatrix34().tolist()
        R_WP = [X_WP[0][:3], X_WP[1][:3], X_WP[2][:3]]
        p_WP = (X_WP[0][3], X_WP[1][3], X_WP[2][3])
        # The plate's floating joint is relative to its (fixed) parent frame F.
        v = self._plate_state_port.Eval(context)[7:].tolist()
        w_WP = _mat_vec(self._R_WF, v[:3])
        v_WP = _mat_vec(self._R_WF, v[3:])

        # The sheet point under the tool, in the plate frame (clamped to the plate).
        X_WT = poses[self._tool_index].GetAsMatrix34().tolist()
        p = self._p_ToolTcp
        p_WTcp = (X_WT[0][0] * p[0] + X_WT[0][1] * p[1] + X_WT[0][2] * p[2] + X_WT[0][3],
                  X_WT[1][0] * p[0] + X_WT[1][1] * p[1] + X_WT[1][2] * p[2] + X_WT[1][3],
                  X_WT[2][0] * p[0] + X_WT[2][1] * p[1] + X_WT[2][2] * p[2] + X_WT[2][3])
        s_P = _mat_t_vec(R_WP, _sub(p_WTcp, p_WP))
        if self._surface is None:
            half = cfg.half_size
            s_P = (min(max(s_P[0], -half), half), min(max(s_P[1], -half), half), 0.0)
        else:  # the point of the curved surface under the tool
            x, y = self._surface.clamp(s_P[0], s_P[1])
            s_P = (x, y, self._surface.height(x, y))
        r_W = _mat_vec(R_WP, s_P)
        p_Ws = _add(p_WP, r_W)
        v_Ws = _add(v_WP, _cross(w_WP, r_W))

        # The unloaded sheet at s (in rest coordinates, which s_P approximates).
        dx, dy = self._diagonal
        xi = s_P[0] * dx + s_P[1] * dy - (self._corner_distance - cfg.free_span)
        h, dh_dxi, k_hang = hanging_sheet(xi, lift, cfg, scale)
        k_table = cfg.table_stiffness * scale
        # Its rest position is p_WS + R_WS·s_P; z_S·(R_WS·s_P) = s_P[2] (z_S is R_WS's z).
        u = h - _dot(z_S, _sub(p_Ws, p_WS)) + s_P[2]
        u_dot = -_dot(z_S, v_Ws)
        if k_hang > 0:
            bottomed = u > h
            f = k_hang * u + (k_table * (u - h) if bottomed else 0.0)
            k_local = k_hang + (k_table if bottomed else 0.0)
        else:
            f, k_local = k_table * u, k_table
        c = min(2.0 * cfg.damping_ratio * math.sqrt(k_local * self._mass),
                self._c_max_translation)
        f_W = _scale(f + c * u_dot, z_S)

        tau_W = self._tilt_torque(dh_dxi, (z_S, x_S, y_S), R_WP, w_WP, k_local)
        f_fix, tau_yaw = self._fixturing(p_WP, v_WP, R_WP, w_WP, (p_WS, z_S, x_S, y_S), scale)

        # Weight carried at the centre of mass.
        f_weight = self._weight_support
        r_com = _mat_vec(R_WP, self._p_PCom)

        force = _add(_add(f_W, f_fix), f_weight)
        torque = _add(_add(_cross(r_W, f_W), tau_W), _add(tau_yaw, _cross(r_com, f_weight)))
        # The support frame's angles only when the state port asks (see _calc_state).
        state = (tuple(p_WS), R_WS, (k_local, lift, u, s_P[0], s_P[1]))
        return torque, force, state

    def _tilt_torque(self, dh_dxi, axes_S, R_WP, w_WP, k_local):
        """The torque tilting the plate normal toward the unloaded sheet's normal at s."""
        cfg = self._config
        z_S, x_S, y_S = axes_S
        dx, dy = self._diagonal
        g = dh_dxi
        n_des = _sub(z_S, _add(_scale(g * dx, x_S), _scale(g * dy, y_S)))
        n_des = _scale(1.0 / math.sqrt(_dot(n_des, n_des)), n_des)
        n_P = (R_WP[0][2], R_WP[1][2], R_WP[2][2])
        theta = _cross(n_P, n_des)
        theta = _sub(theta, _scale(_dot(theta, n_des), n_des))
        w_inplane = _sub(w_WP, _scale(_dot(w_WP, n_des), n_des))
        k_theta = k_local * cfg.rotational_length ** 2
        c_theta = min(2.0 * cfg.damping_ratio * math.sqrt(k_theta * self._inplane_inertia),
                      self._c_max_rotation)
        return _sub(_scale(k_theta, theta), _scale(c_theta, w_inplane))

    def _fixturing(self, p_WP, v_WP, R_WP, w_WP, frame_S, scale):
        """(force, torque) of the in-plane fixturing of the plate origin and yaw."""
        cfg = self._config
        p_WS, z_S, x_S, y_S = frame_S
        d = _sub(p_WP, p_WS)
        d_inplane = _sub(d, _scale(_dot(d, z_S), z_S))
        v_inplane = _sub(v_WP, _scale(_dot(v_WP, z_S), z_S))
        k_ip = cfg.inplane_stiffness * scale
        c_ip = min(2.0 * math.sqrt(k_ip * self._mass), self._c_max_translation)
        f_fix = _add(_scale(-k_ip, d_inplane), _scale(-c_ip, v_inplane))
        x_P = (R_WP[0][0], R_WP[1][0], R_WP[2][0])
        yaw = math.atan2(_dot(x_P, y_S), _dot(x_P, x_S))
        k_yaw = cfg.yaw_stiffness * scale
        c_yaw = min(2.0 * math.sqrt(k_yaw * 2.0 * self._inplane_inertia),
                    2.0 * self._c_max_rotation)
        return f_fix, _scale(-k_yaw * yaw - c_yaw * _dot(w_WP, z_S), z_S)

    def _calc_forces(self, context, output):
        torque, force, _ = self._evaluation(context)
        applied = ExternallyAppliedSpatialForce()
        applied.body_index = self._plate_index
        applied.p_BoBq_B = np.zeros(3)
        applied.F_Bq_W = SpatialForce(np.array(torque), np.array(force))
        output.set_value([applied])

    def _calc_generalized_forces(self, context, output):
        torque, force, _ = self._evaluation(context)
        R = self._R_WF  # re-expressed in F (R_FW = R_WF^T)
        tau = [0.0] * self._num_velocities
        i = self._plate_velocity_start
        tau[i:i + 3] = _mat_t_vec(R, torque)
        tau[i + 3:i + 6] = _mat_t_vec(R, force)
        output.SetFromVector(tau)

    def _calc_state(self, context, output):
        p_WS, R_WS, rest = self._evaluation(context)[2]
        rpy = RollPitchYaw(RotationMatrix(R_WS)).vector()
        output.SetFromVector(tuple(p_WS) + tuple(rpy) + rest)
