"""PlateSupport: the LeafSystem that holds the plate (see drake_polish.systems.plate_support)."""

import math

import numpy as np
from pydrake.common.containers import namedview
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import EventStatus

from drake_polish.core.vec3 import add, cross, dot, mat_t_vec, mat_vec, scale, sub
from drake_polish.errors import ConfigError
from drake_polish.systems.caching import DeclareCachedValue
from drake_polish.systems.plate_support.config import PlateSupportConfig
from drake_polish.systems.plate_support.hand import HandMotion, hand_draw_count
from drake_polish.systems.plate_support.schedule import Schedule, keyframe_table, support_in_rest
from drake_polish.systems.plate_support.sheet import hanging_sheet, sheet_force
from drake_polish.systems.timing import ProfiledLeafSystem

SupportState = namedview("SupportState", [
    "x", "y", "z", "roll", "pitch", "yaw", "stiffness", "lift", "deflection", "s_x", "s_y"])
SUPPORT_STATE_SIZE = len(SupportState._fields)


def _floating_joint(plant, body):
    for index in plant.GetJointIndices(body.model_instance()):
        joint = plant.get_joint(index)
        if joint.child_body().index() == body.index() and joint.num_velocities() == 6:
            return joint
    raise ValueError(f"{body.name()} is not a free body")


class PlateSupport(ProfiledLeafSystem):
    """Holds the plate: the table and a hand at one corner (see the module docstring)."""

    def __init__(self, plant, plate_body, tcp_frame, X_W_rest: RigidTransform,
                 config=PlateSupportConfig(), surface=None):
        """surface: a curved part's working surface (drake_polish.part.Surface; None = the
        flat sheet); such a part lies on a fixture of its own shape, k(s) = table_stiffness
        everywhere, and is never lifted at a corner.

        A drifting hand (config.hand.drift_amplitude > 0) adds an input port hand_random
        (hand_draw_count values, uniform in [0, 1)): connect a RandomSource to it. Its
        value at initialization (drawn from the Context's random generator by
        SetRandomContext) is latched into this system's state and fixes the drift's
        frequencies and phases for the run.
        """
        super().__init__()
        self._config = config.validate()
        self._surface = surface
        if surface is not None and config.corner_held():
            raise ConfigError("a curved part cannot be lifted at a corner nor held by a "
                              "hand (the hanging-sheet model is a flat sheet's)")
        self._declare_hand(config)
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
        self._schedule = Schedule(self._keyframes)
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
            {self.time_ticket(), self.all_input_ports_ticket(), self.xd_ticket()})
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

    def _declare_hand(self, config: PlateSupportConfig):
        """The hand's motion: fixed at construction, or (a drift) from latched draws."""
        count = hand_draw_count(config.hand)
        if not count:
            hand = HandMotion(config.hand)
            self._hand = lambda context: hand
            self._hand_active = hand.active
            return
        self._hand_active = True
        self._hand_random_port = self.DeclareVectorInputPort("hand_random", count)
        self._hand_draws = self.DeclareDiscreteState(np.zeros(count))
        self.DeclareInitializationDiscreteUpdateEvent(self._latch_hand_draws)
        self._hand = DeclareCachedValue(
            self, "hand motion", lambda context: HandMotion(
                config.hand, context.get_discrete_state(self._hand_draws).get_value()),
            {self.xd_ticket()})

    def _latch_hand_draws(self, context, discrete_state):
        discrete_state.set_value(self._hand_draws, self._hand_random_port.Eval(context))
        return EventStatus.Succeeded()

    def _support_at(self, context):
        """(p_WS, R_WS, z, x, y axes of S: the unloaded sheet's frame, stiffness scale,
        lift) now."""
        t = context.get_time()
        row, still = self._schedule.at(t)
        if self._push is not None and t > self._push.t0:
            offset = np.array(row[:3]) + self._push.offset(t)
            pose = self._compute_support_pose(offset, np.array(row[3:6]))
        else:
            pose = (self._keyframe_poses[still] if still is not None else
                    self._compute_support_pose(np.array(row[:3]), np.array(row[3:6])))
        lift = row[7]
        if self._hand_active and lift > 0:
            # The hand moves the corner it holds; faded in over the first 20 mm of the lift
            # so that picking the sheet up does not start with a jump.
            lift = max(0.0, lift + min(1.0, lift / 0.02) * self._hand(context)(t))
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
        (p_WS, R_WS, z_S, x_S, y_S), k_scale, lift = self._support_at(context)
        poses = self._poses_port.Eval(context)
        X_WP = poses[self._plate_index].GetAsMatrix34().tolist()
        R_WP = [X_WP[0][:3], X_WP[1][:3], X_WP[2][:3]]
        p_WP = (X_WP[0][3], X_WP[1][3], X_WP[2][3])
        # The plate's floating joint is relative to its (fixed) parent frame F.
        v = self._plate_state_port.Eval(context)[7:].tolist()
        w_WP = mat_vec(self._R_WF, v[:3])
        v_WP = mat_vec(self._R_WF, v[3:])

        # The sheet point under the tool, in the plate frame (clamped to the plate).
        X_WT = poses[self._tool_index].GetAsMatrix34().tolist()
        p = self._p_ToolTcp
        p_WTcp = (X_WT[0][0] * p[0] + X_WT[0][1] * p[1] + X_WT[0][2] * p[2] + X_WT[0][3],
                  X_WT[1][0] * p[0] + X_WT[1][1] * p[1] + X_WT[1][2] * p[2] + X_WT[1][3],
                  X_WT[2][0] * p[0] + X_WT[2][1] * p[1] + X_WT[2][2] * p[2] + X_WT[2][3])
        s_P = mat_t_vec(R_WP, sub(p_WTcp, p_WP))
        if self._surface is None:
            half = cfg.half_size
            s_P = (min(max(s_P[0], -half), half), min(max(s_P[1], -half), half), 0.0)
        else:  # the point of the curved surface under the tool
            x, y = self._surface.clamp(s_P[0], s_P[1])
            s_P = (x, y, self._surface.height(x, y))
        r_W = mat_vec(R_WP, s_P)
        p_Ws = add(p_WP, r_W)
        v_Ws = add(v_WP, cross(w_WP, r_W))

        # The unloaded sheet at s (in rest coordinates, which s_P approximates).
        dx, dy = self._diagonal
        xi = s_P[0] * dx + s_P[1] * dy - (self._corner_distance - cfg.free_span)
        h, dh_dxi, k_hang = hanging_sheet(xi, lift, cfg, k_scale)
        k_table = cfg.table_stiffness * k_scale
        # Its rest position is p_WS + R_WS·s_P; z_S·(R_WS·s_P) = s_P[2] (z_S is R_WS's z).
        u = h - dot(z_S, sub(p_Ws, p_WS)) + s_P[2]
        u_dot = -dot(z_S, v_Ws)
        if k_hang > 0:
            f, k_local = sheet_force(u, h, k_hang, k_table)
        else:
            f, k_local = k_table * u, k_table
        c = min(2.0 * cfg.damping_ratio * math.sqrt(k_local * self._mass),
                self._c_max_translation)
        f_W = scale(f + c * u_dot, z_S)

        tau_W = self._tilt_torque(dh_dxi, (z_S, x_S, y_S), R_WP, w_WP, k_local)
        f_fix, tau_yaw = self._fixturing(p_WP, v_WP, R_WP, w_WP, (p_WS, z_S, x_S, y_S), k_scale)

        # Weight carried at the centre of mass.
        f_weight = self._weight_support
        r_com = mat_vec(R_WP, self._p_PCom)

        force = add(add(f_W, f_fix), f_weight)
        torque = add(add(cross(r_W, f_W), tau_W), add(tau_yaw, cross(r_com, f_weight)))
        # The support frame's angles only when the state port asks (see _calc_state).
        state = (tuple(p_WS), R_WS, (k_local, lift, u, s_P[0], s_P[1]))
        return torque, force, state

    def _tilt_torque(self, dh_dxi, axes_S, R_WP, w_WP, k_local):
        """The torque tilting the plate normal toward the unloaded sheet's normal at s."""
        cfg = self._config
        z_S, x_S, y_S = axes_S
        dx, dy = self._diagonal
        g = dh_dxi
        n_des = sub(z_S, add(scale(g * dx, x_S), scale(g * dy, y_S)))
        n_des = scale(1.0 / math.sqrt(dot(n_des, n_des)), n_des)
        n_P = (R_WP[0][2], R_WP[1][2], R_WP[2][2])
        theta = cross(n_P, n_des)
        theta = sub(theta, scale(dot(theta, n_des), n_des))
        w_inplane = sub(w_WP, scale(dot(w_WP, n_des), n_des))
        k_theta = k_local * cfg.rotational_length ** 2
        c_theta = min(2.0 * cfg.damping_ratio * math.sqrt(k_theta * self._inplane_inertia),
                      self._c_max_rotation)
        return sub(scale(k_theta, theta), scale(c_theta, w_inplane))

    def _fixturing(self, p_WP, v_WP, R_WP, w_WP, frame_S, k_scale):
        """(force, torque) of the in-plane fixturing of the plate origin and yaw."""
        cfg = self._config
        p_WS, z_S, x_S, y_S = frame_S
        d = sub(p_WP, p_WS)
        d_inplane = sub(d, scale(dot(d, z_S), z_S))
        v_inplane = sub(v_WP, scale(dot(v_WP, z_S), z_S))
        k_ip = cfg.inplane_stiffness * k_scale
        c_ip = min(2.0 * math.sqrt(k_ip * self._mass), self._c_max_translation)
        f_fix = add(scale(-k_ip, d_inplane), scale(-c_ip, v_inplane))
        x_P = (R_WP[0][0], R_WP[1][0], R_WP[2][0])
        yaw = math.atan2(dot(x_P, y_S), dot(x_P, x_S))
        k_yaw = cfg.yaw_stiffness * k_scale
        c_yaw = min(2.0 * math.sqrt(k_yaw * 2.0 * self._inplane_inertia),
                    2.0 * self._c_max_rotation)
        return f_fix, scale(-k_yaw * yaw - c_yaw * dot(w_WP, z_S), z_S)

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
        tau[i:i + 3] = mat_t_vec(R, torque)
        tau[i + 3:i + 6] = mat_t_vec(R, force)
        output.SetFromVector(tau)

    def _calc_state(self, context, output):
        p_WS, R_WS, rest = self._evaluation(context)[2]
        rpy = RollPitchYaw(RotationMatrix(R_WS)).vector()
        output.SetFromVector(tuple(p_WS) + tuple(rpy) + rest)
