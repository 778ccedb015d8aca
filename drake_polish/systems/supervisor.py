"""Supervisor: watches the controller and the robot, and stops the robot safely.

Section 4.4: when Level 1's matrix loses full row rank the constraints can no longer be
guaranteed and the operation must be aborted. The supervisor also stops on excessive
force or torque, joints near their limits, contact lost for too long after engagement, and
a non-finite or stale sensor value. It never raises: it latches an abort, ramps the
commanded joint velocity to zero, and — when the robot pressed too hard — retracts the tool
along its own axis.
"""

import dataclasses
from typing import List

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_polish.systems.timing import timed

ABORT_REASONS = {
    0: "",
    1: "singular configuration: Level 1's Kc·Jn lost full row rank",
    2: "normal force beyond its limit",
    3: "torque beyond the sensor's range",
    4: "joint near its position limit",
    5: "joint near its velocity limit",
    6: "contact lost after engagement",
    7: "non-finite sensor value",
    8: "stale sensor value",
    9: "non-finite joint velocity command",
    10: "joints not following the command (a collision?)",
}
STATUS_SIZE = 4  # [aborted, reason code, t_abort, retracting]


@dataclasses.dataclass
class SupervisorConfig:
    """Thresholds of the supervisor (every one documented; defaults for the polishing cell).

    Attributes:
        enabled: off passes the command through untouched.
        min_singular_value: abort when the smallest singular value of Level 1's A1 = Kc·Jn
            rows falls below this (m·s for the force row; nominal about 0.04 near q0).
        force_limit_factor: abort when |Fz| exceeds this times |Fz,ref| ...
        force_range: ... or any force component its sensor range (N).
        torque_range: abort when |Fα|, |Fβ| or |Fγ| exceeds these (N·m): the sensor's range.
        joint_position_margin: abort within this distance of a position limit (rad).
        joint_velocity_fraction: abort when a joint exceeds this fraction of its velocity
            limit (-).
        contact_force: |Fz| below this counts as no contact (N) ...
        contact_lost_time: ... and lasting longer than this after engagement aborts (s).
        stale_periods: abort when the sensor value has not changed for this many control
            periods (a dropout holds the last value; real readings always carry noise).
        tracking_error_limit: a joint whose velocity differs from the command by more than
            this (rad/s) ...
        tracking_error_time: ... for longer than this (s) aborts: the arm is blocked (it hit
            something) or its servo saturates.
        stop_time: the commanded joint velocity is ramped linearly to zero over this (s).
        retract_speed: on excessive force, the tool backs off along its axis at this speed
            (m/s, reached and left over retract_ramp) ...
        retract_clearance: ... until this long after the press is released (the reading's
            |Fz| below contact_force) (s) ...
        retract_time: ... and for no longer than this after the abort (s).
        retract_ramp: the retraction's speed rises and falls over this (s).
    """
    enabled: bool = True
    min_singular_value: float = 0.005
    force_limit_factor: float = 3.0
    force_range: List[float] = dataclasses.field(default_factory=lambda: [25.0, 25.0, 100.0])
    torque_range: List[float] = dataclasses.field(default_factory=lambda: [0.25, 0.25, 0.25])
    joint_position_margin: float = 0.05
    joint_velocity_fraction: float = 0.95
    contact_force: float = 1.0
    contact_lost_time: float = 0.5
    stale_periods: int = 5
    tracking_error_limit: float = 0.3
    tracking_error_time: float = 0.3
    stop_time: float = 0.3
    retract_speed: float = 0.01
    retract_clearance: float = 0.3
    retract_time: float = 3.0
    retract_ramp: float = 0.1

    def validate(self):
        for name in ("min_singular_value", "force_limit_factor", "joint_position_margin",
                     "contact_force", "contact_lost_time", "tracking_error_limit",
                     "tracking_error_time", "stop_time", "retract_speed", "retract_clearance",
                     "retract_time", "retract_ramp"):
            if not getattr(self, name) > 0:
                raise ValueError(f"supervisor: {name} must be > 0, got {getattr(self, name)}")
        if not 0 < self.joint_velocity_fraction <= 1:
            raise ValueError("supervisor: joint_velocity_fraction must lie in (0, 1], got "
                             f"{self.joint_velocity_fraction}")
        if int(self.stale_periods) != self.stale_periods or self.stale_periods < 1:
            raise ValueError(f"supervisor: stale_periods must be a whole number >= 1, got "
                             f"{self.stale_periods}")
        if len(self.force_range) != 3 or len(self.torque_range) != 3:
            raise ValueError("supervisor: force_range and torque_range need three values")
        return self

    @property
    def stop_duration(self) -> float:
        """Longest time from an abort until the robot is commanded to rest (s)."""
        return max(self.stop_time, self.retract_time)


class Supervisor(LeafSystem):
    """Passes the joint velocity command through, or latches an abort and stops safely.

    Input ports: qdot_command (n), wrench (6, what the controller reads), arm_state (2n),
        Jn (6n, tool frame), level1_min_singular_value (1), engaged (1).
    Output ports: qdot_safe (n), status (4: aborted, reason code, t_abort, retracting).

    The rules are checked at each control tick, in the discrete update, on the inputs of that
    tick. qdot_safe is computed from the command and the state only, so it costs nothing
    between ticks: it passes the command through (a non-finite command is replaced by the
    last finite one), or after an abort sends the stop held over the period: the command of
    the abort tick scaled down linearly to zero within stop_time, plus, after excessive force,
    a retraction along the tool's -z axis until the press is released (plus a clearance),
    within retract_time. An abort found at tick k shapes
    what the robot receives from tick k on, like the command computed at tick k.
    State: [aborted, reason, t_abort, retracting, q̇ at abort (n), last finite q̇ (n),
            not following since (s, NaN: following), no contact since (s, NaN: in contact),
            stale count, previous wrench (6), stop factor, retraction q̇ (n),
            press released at (s, NaN: not yet)].
    """

    def __init__(self, config: SupervisorConfig, fz_ref: float, q_lower, q_upper, v_limit,
                 period: float = 0.02, timer=None):
        super().__init__()
        self._config = config.validate()
        self._fz_ref = fz_ref
        self._period = period
        self._timer = timer
        n = len(q_lower)
        self._n = n
        self._q_lower, self._q_upper = np.asarray(q_lower), np.asarray(q_upper)
        self._v_limit = np.asarray(v_limit)
        self._command = self.DeclareVectorInputPort("qdot_command", n)
        self._wrench = self.DeclareVectorInputPort("wrench", 6)
        self._state = self.DeclareVectorInputPort("arm_state", 2 * n)
        self._Jn = self.DeclareVectorInputPort("Jn", 6 * n)
        self._sigma_min = self.DeclareVectorInputPort("level1_min_singular_value", 1)
        self._engaged = self.DeclareVectorInputPort("engaged", 1)
        x0 = np.concatenate([np.zeros(4), np.zeros(n), np.zeros(n), [np.nan, np.nan, 0.0],
                             np.full(6, np.nan), [1.0], np.zeros(n), [np.nan]])
        self._x = self.DeclareDiscreteState(x0)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareVectorOutputPort(
            "qdot_safe", n, self._calc_qdot,
            {self.input_port_ticket(self._command.get_index()), self.xd_ticket()})
        self.DeclareVectorOutputPort("status", STATUS_SIZE, self._calc_status,
                                     {self.xd_ticket()})

    @property
    def config(self):
        return self._config

    def _slices(self):
        n = self._n
        return (slice(4, 4 + n), slice(4 + n, 4 + 2 * n), 4 + 2 * n, 5 + 2 * n, 6 + 2 * n,
                slice(7 + 2 * n, 13 + 2 * n), 13 + 2 * n, slice(14 + 2 * n, 14 + 3 * n),
                14 + 3 * n)

    def _check(self, context, x):
        """(reason code or 0, not-following since, no-contact since, stale count)."""
        cfg = self._config
        q_abort, q_last, i_follow, i_contact, i_stale, s_prev, _, _, _ = self._slices()
        F = self._wrench.Eval(context)
        arm = self._state.Eval(context)
        q, v = arm[:self._n], arm[self._n:]
        engaged = self._engaged.Eval(context)[0] > 0
        not_following, no_contact, stale = x[i_follow], x[i_contact], x[i_stale]
        counters = lambda: (not_following, no_contact, stale)  # noqa: E731
        if not np.all(np.isfinite(F)):
            return (7,) + counters()
        stale = stale + 1 if np.array_equal(F, x[s_prev]) else 0
        t = context.get_time()
        # Since when (NaN: not now) the contact is missing / the joints are not following.
        if engaged and abs(F[2]) < cfg.contact_force:
            no_contact = t if np.isnan(no_contact) else no_contact
        else:
            no_contact = np.nan
        command = self._command.Eval(context)
        if not np.all(np.isfinite(command)):
            return (9,) + counters()
        # At a tick the command input still shows what was sent over the last period (the
        # controller updates at the same tick): that is what the joints should be following.
        following_error = np.max(np.abs(v - command))
        if following_error > cfg.tracking_error_limit:
            not_following = t if np.isnan(not_following) else not_following
        else:
            not_following = np.nan
        if stale >= cfg.stale_periods:
            return (8,) + counters()
        if engaged and self._sigma_min.Eval(context)[0] < cfg.min_singular_value:
            return (1,) + counters()
        fz_limit = min(cfg.force_limit_factor * abs(self._fz_ref), cfg.force_range[2])
        if abs(F[2]) > fz_limit or np.any(np.abs(F[:2]) > np.asarray(cfg.force_range[:2])):
            return (2,) + counters()
        if np.any(np.abs(F[3:]) > np.asarray(cfg.torque_range)):
            return (3,) + counters()
        margin = cfg.joint_position_margin
        if np.any(q < self._q_lower + margin) or np.any(q > self._q_upper - margin):
            return (4,) + counters()
        if np.any(np.abs(v) > cfg.joint_velocity_fraction * self._v_limit):
            return (5,) + counters()
        if t - no_contact > cfg.contact_lost_time:
            return (6,) + counters()
        if t - not_following > cfg.tracking_error_time:
            return (10,) + counters()
        return (0,) + counters()

    @timed
    def _update(self, context, discrete_state):
        cfg = self._config
        (q_abort, q_last, i_follow, i_contact, i_stale, s_prev, i_factor, s_retract,
         i_release) = self._slices()
        x = context.get_discrete_state(self._x).get_value().copy()
        t = context.get_time()
        command = self._command.Eval(context)
        if cfg.enabled and x[0] == 0:
            reason, x[i_follow], x[i_contact], x[i_stale] = self._check(context, x)
            F = self._wrench.Eval(context)
            if np.all(np.isfinite(F)):
                x[s_prev] = F
            if np.all(np.isfinite(command)):
                x[q_last] = command
            if reason:
                # Latch the abort: stop from the last finite command.
                x[0], x[1], x[2] = 1.0, reason, t
                x[3] = 1.0 if reason == 2 else 0.0
                x[q_abort] = x[q_last]
        elif np.all(np.isfinite(command)):
            x[q_last] = command
        if x[0] > 0:
            # The stop held over [t, t + Ts): zero by stop_time after the abort.
            elapsed = t - x[2]
            x[i_factor] = max(0.0, 1.0 - (elapsed + self._period) / cfg.stop_time)
            x[s_retract] = 0.0
            if x[3] > 0:
                F = self._wrench.Eval(context)
                if np.isnan(x[i_release]) and np.isfinite(F[2]) and abs(F[2]) < cfg.contact_force:
                    x[i_release] = t
                end = x[2] + cfg.retract_time
                if not np.isnan(x[i_release]):
                    end = min(end, x[i_release] + cfg.retract_clearance)
                # Speed held over [t, t + Ts): up over retract_ramp, down before `end`.
                shape = float(np.clip(min((elapsed + self._period) / cfg.retract_ramp,
                                          (end - t - self._period) / cfg.retract_ramp), 0, 1))
                Jn = self._Jn.Eval(context).reshape(6, self._n)
                if shape > 0 and np.all(np.isfinite(Jn)):
                    twist = np.array([0, 0, -cfg.retract_speed * shape, 0, 0, 0])
                    x[s_retract] = np.linalg.pinv(Jn) @ twist
        discrete_state.set_value(self._x, x)

    def _calc_qdot(self, context, output):
        q_abort, q_last, *_, i_factor, s_retract, _ = self._slices()
        x = context.get_discrete_state(self._x).get_value()
        if x[0] > 0:
            output.SetFromVector(x[i_factor] * x[q_abort] + x[s_retract])
            return
        command = self._command.Eval(context)
        output.SetFromVector(command if np.all(np.isfinite(command)) else x[q_last])

    def _calc_status(self, context, output):
        output.SetFromVector(context.get_discrete_state(self._x).get_value()[:STATUS_SIZE])
