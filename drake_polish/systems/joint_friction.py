"""Coulomb friction with stiction in each of the arm's joints, on the link side of the series
spring: implicit in the plant's step, as extra PD-controlled actuators, switched between
sticking and slipping by JointFriction.

The model of one joint (docs/model.md has it with its equations): the velocity command
passes the servo's lag and is integrated to the motor's position θ; the servo's PD in series
with the spring k_s pulls the link q toward θ; on the link act its inertia M, the viscous
damping b, the load τ_load (gravity, the contact through the arm's Jacobian) and the friction
τ_f of its bearings:

    M q̈ = k(θ - q) + d(θ̇ - q̇) - b q̇ + τ_load + τ_f,
    τ_f ∈ [-τ_s, τ_s]        while the link sticks (|q̇| ≤ v_c),
    τ_f = -τ_c sign(q̇)       while it slips,

with τ_c the running (Coulomb) friction and τ_s = stiction_ratio · τ_c the break-away.

How the plant steps it. Two actuators on every joint with friction, both PD-controlled with
kp = 0 and a large kd = L_A / v_c, so that SAP solves them implicitly within the step:
"friction" with effort limit L_A = (τ_s + τ_c)/2, its target velocity 0; "stiction" with
limit L_B = (τ_s - τ_c)/2, its target velocity 0 while the link sticks and ±V_ASSIST (beyond
any speed the link reaches) in the direction of motion while it slips. The plant clamps
each actuator's torque to its limit inside the solve, so:

* sticking: both act as dampers kd, "stiction" saturating first (L_B < L_A), together
  holding up to L_A + L_B = τ_s, which they reach at |q̇| = v_c: the link creeps at
  |q̇| ≤ v_c (the regularisation: v_c = friction_creep_speed, 1e-5 rad/s by default, 2 % of
  the 0.5 mrad dead band of 5 N·m on 9e3 N·m/rad per second of sticking);
* slipping: "friction" saturates against the motion at L_A, "stiction" with it at L_B:
  exactly τ_c = L_A - L_B, whatever the step.

JointFriction decides the mode from the joint's velocity at the step's start: slipping once
|q̇| > v_c (the applied torque has passed τ_s: no hold reaches that speed), sticking again
when it falls back to v_c or below (a reversal passes through it). The rule needs no memory,
so the system has no state: its output is a function of its inputs.

With stiction_ratio 1, only "friction" is added (L_B = 0). With no friction, nothing is.
"""

from typing import List, Sequence

import numpy as np
from pydrake.multibody.tree import PdControllerGains

from drake_polish.systems.timing import ProfiledLeafSystem

# The "stiction" actuator's target velocity while the link slips (rad/s): far beyond any
# joint speed (the arm's limits are about 2-4 rad/s), so that it stays saturated at L_B.
V_ASSIST = 1.0e3
FRICTION_ACTUATOR_SUFFIXES = ("_friction", "_stiction")


def friction_torques(joint_friction: Sequence[float], n: int) -> np.ndarray:
    """The running friction of each of n joints (N·m): one value for all or one per joint;
    zeros for an empty list."""
    values = np.asarray(list(joint_friction), dtype=float)
    if values.size == 0:
        return np.zeros(n)
    return np.broadcast_to(values, (n,)).astype(float) if values.size == 1 else values


def friction_limits(tau_c, stiction_ratio: float):
    """(L_A, L_B): the effort limits of the friction and the stiction actuators (N·m)."""
    tau_c = np.asarray(tau_c, dtype=float)
    tau_s = stiction_ratio * tau_c
    return (tau_s + tau_c) / 2, (tau_s - tau_c) / 2


def friction_damping(tau_c, stiction_ratio: float, creep_speed: float) -> np.ndarray:
    """kd of each friction actuator (N·m·s/rad): L_A / creep_speed, so that the two together
    hold τ_s at creep_speed and no more."""
    return friction_limits(tau_c, stiction_ratio)[0] / creep_speed


def AddFrictionActuators(plant, joints, tau_c, stiction_ratio: float,
                         creep_speed: float) -> List[int]:
    """Adds the friction (and, with stiction_ratio > 1, the stiction) actuator of every joint
    with friction to `plant` before Finalize; returns the indices (into `joints`) of the
    joints that have them, in the order their actuators were added."""
    tau_c = np.asarray(tau_c, dtype=float)
    with_friction = [i for i in range(len(joints)) if tau_c[i] > 0]
    limit_a, limit_b = friction_limits(tau_c, stiction_ratio)
    kd = friction_damping(tau_c, stiction_ratio, creep_speed)
    for suffix, limits in zip(FRICTION_ACTUATOR_SUFFIXES, (limit_a, limit_b)):
        if suffix == "_stiction" and stiction_ratio <= 1:
            continue
        for i in with_friction:
            actuator = plant.AddJointActuator(joints[i].name() + suffix, joints[i],
                                              float(limits[i]))
            actuator.set_controller_gains(PdControllerGains(p=0.0, d=float(kd[i])))
    return with_friction


class JointFriction(ProfiledLeafSystem):
    """The arm's desired-state vector for every PD-controlled actuator: the servo's own
    target, then the friction actuators' (target velocity 0), then the stiction actuators'
    (0 while the joint sticks, ±V_ASSIST along its motion while it slips).

    Input ports: servo_desired_state (2n: [q_d; v_d] of the servo), arm_state (2n: [q; v]).
    Output port: desired_state (2(n + m·k)), the order of the plant's desired-state input
    (by actuator index): k joints with friction, m = 1 or 2 actuators each.
    Output port: slipping (n): 1 where the joint slips, 0 where it sticks or has no friction.
    """

    def __init__(self, n: int, friction_joints: Sequence[int], stiction: bool,
                 creep_speed: float):
        super().__init__()
        self._n = n
        self._joints = list(friction_joints)
        self._stiction = bool(stiction)
        self._creep = float(creep_speed)
        k = len(self._joints)
        self._size = n + k * (2 if self._stiction else 1)
        self._servo = self.DeclareVectorInputPort("servo_desired_state", 2 * n)
        self._state = self.DeclareVectorInputPort("arm_state", 2 * n)
        self.DeclareVectorOutputPort("desired_state", 2 * self._size, self._calc_desired)
        self.DeclareVectorOutputPort("slipping", n, self._calc_slipping)

    def slipping(self, v) -> np.ndarray:
        """1.0 where |v| exceeds the creep speed on a joint with friction, else 0.0."""
        out = np.zeros(self._n)
        idx = self._joints
        out[idx] = np.abs(np.asarray(v)[idx]) > self._creep
        return out

    def _calc_desired(self, context, output):
        n, k = self._n, len(self._joints)
        servo = self._servo.Eval(context)
        v = self._state.Eval(context)[n:]
        x = np.zeros(2 * self._size)
        x[:n] = servo[:n]
        x[self._size:self._size + n] = servo[n:]
        if self._stiction:
            idx = self._joints
            assist = np.where(self.slipping(v)[idx] > 0, np.sign(v[idx]) * V_ASSIST, 0.0)
            x[self._size + n + k:] = assist
        output.SetFromVector(x)

    def _calc_slipping(self, context, output):
        output.SetFromVector(self.slipping(self._state.Eval(context)[self._n:]))


__all__ = ["AddFrictionActuators", "FRICTION_ACTUATOR_SUFFIXES", "JointFriction", "V_ASSIST",
           "friction_damping", "friction_limits", "friction_torques"]
