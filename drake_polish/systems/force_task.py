"""ForceTaskBase: what every Level 1 force law shares, the frame a law fills in.

The rows (A1 = Kc·Jn[z, ωx, ωy]), the constraints σ and φ (eqs. 22-25), the approach
before contact and the engagement latch are the same for the sliding mode and for the
baselines; a law says only what it asks for once engaged (`_engaged_b`) and, if it has
state of its own, how that state moves (`_law_update`). So the comparison between laws is
of the law alone.
"""

from typing import Dict

import numpy as np
from pydrake.common.containers import namedview

from drake_polish.core.force_laws import (NOMINAL_CONTACT_STIFFNESS, align_acceleration,
                                          aligned, approach_acceleration, press_reached)
from drake_polish.systems.caching import DeclareCachedValue
from drake_polish.systems.timing import ProfiledLeafSystem

# The state every law has: σ of the previous tick, whether there is one, whether engaged,
# and for how many ticks in a row the engaged contact has been lost.
SlidingModeState = namedview("SlidingModeState", [
    "sigma_prev_z", "sigma_prev_alpha", "sigma_prev_beta", "have_prev", "engaged",
    "lost_ticks"])
ForceTaskState = SlidingModeState


class ForceTaskBase(ProfiledLeafSystem):
    """Level 1's rows, constraints, approach and engagement; the law's b1 once engaged.

    φ = σ + Kc·(σ - σ_prev)/Ts with σ = [Fz - Fz,ref, Fα, Fβ] (eqs. 22-25; σ_prev = σ at the
    first tick) for every law: the sliding variable of the paper, logged whatever the law.
    Before engagement the rows carry the approach: the tool descends along its axis at
    approach_speed and holds its orientation, b1 = Kc·[k·(v_app - v_z), -k·ω_x, -k·ω_y],
    (v, ω) = Jn·q̇ in the tool frame; where the surface is tilted under the tool (a tilting
    torque beyond align_torque_tolerance), the approach aligns instead: a light press and
    the face turned onto the surface (core.force_laws.align_acceleration). Engaged at the
    first press of engage_fraction·Fz,ref with the face flat; with `reengage`, disengaged
    again after loss_samples ticks below loss_force_fraction·|Fz,ref| (the approach then
    takes the rows back, damping every velocity it finds), and engaged again at the next
    press.

    Fz,ref is the config's constant, or, built with `fz_ref_input`, the input fz_ref
    (2: Fz,ref and its rate, N and N/s; the dwell planner's force along the path): σ and φ
    then follow it (φ's backward difference holds the reference's rate, as eqs. 22-25 have
    it), while the approach, the engagement and the loss of contact keep the constant
    (the profile starts there).

    Input ports: wrench (6, filtered, sensor convention), Jn (6·nv), arm_state (2·nv), a
        law's own (`law_inputs`), and fz_ref (2) if built with fz_ref_input.
    Output ports: A (3·nv), b (3), phi (3), sigma (3), engaged (1), acceleration (3: b1/Kc,
        the tool-frame acceleration asked along z, ωx, ωy; m/s², rad/s²). All computed from
        the inputs and the state of the previous tick (no added delay).
    State (updated every Ts): ForceTaskState, then the law's own group (if any).
    """

    def __init__(self, config, num_joints: int, period: float,
                 law_inputs: Dict[str, int] = None, law_state=None,
                 fz_ref_input: bool = False):
        """config: a SlidingModeForceTaskConfig (Kc, Fz,ref, s, approach, engagement);
        fz_ref_input: Fz,ref from the input port fz_ref instead of config.fz_ref."""
        super().__init__()
        if not period > 0:
            raise ValueError(f"the control period must be positive, got {period}")
        self._config = config.validate()
        self._period = period
        self._n = num_joints
        self._kc = np.asarray(config.kc, dtype=float)
        self._kc_column = self._kc[:, None]
        self._minus_s = -float(config.constraint_gradient_sign)
        self._fz_touch = config.align_force_fraction * config.fz_ref
        self._align_force_gain = config.align_bandwidth / NOMINAL_CONTACT_STIFFNESS[0]
        self._loss_force = config.loss_force_fraction * abs(config.fz_ref)
        self._wrench_port = self.DeclareVectorInputPort("wrench", 6)
        self._Jn_port = self.DeclareVectorInputPort("Jn", 6 * num_joints)
        self._state_port = self.DeclareVectorInputPort("arm_state", 2 * num_joints)
        self._law_ports = {name: self.DeclareVectorInputPort(name, size)
                           for name, size in (law_inputs or {}).items()}
        self._fz_port = self.DeclareVectorInputPort("fz_ref", 2) if fz_ref_input else None
        x0 = ForceTaskState(np.zeros(len(ForceTaskState._fields)))
        x0.engaged = 1.0 if config.approach_speed == 0 else 0.0
        self._state_index = self.DeclareDiscreteState(np.asarray(x0))
        self._law_state_index = (None if law_state is None else
                                 self.DeclareDiscreteState(np.asarray(law_state, dtype=float)))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        tickets_phi = {self.input_port_ticket(self._wrench_port.get_index()), self.xd_ticket()}
        if self._fz_port is not None:
            tickets_phi.add(self.input_port_ticket(self._fz_port.get_index()))
        self._constraints = DeclareCachedValue(self, "sigma, phi, engaged",
                                               self._compute_constraints, tickets_phi)
        self._level1_rows = DeclareCachedValue(
            self, "Jn[z, ωx, ωy]", self._compute_level1_rows,
            {self.input_port_ticket(self._Jn_port.get_index())})
        self._b = DeclareCachedValue(self, "b1", self._compute_b,
                                     {self.all_input_ports_ticket(), self.xd_ticket()})
        self.DeclareVectorOutputPort("A", 3 * num_joints, self._calc_A,
                                     {self._level1_rows.ticket()})
        self.DeclareVectorOutputPort("b", 3, self._calc_b, {self._b.ticket()})
        self.DeclareVectorOutputPort("phi", 3, self._calc_phi, tickets_phi)
        self.DeclareVectorOutputPort("sigma", 3, self._calc_sigma, tickets_phi)
        self.DeclareVectorOutputPort("engaged", 1, self._calc_engaged, tickets_phi)
        self.DeclareVectorOutputPort("acceleration", 3, self._calc_acceleration,
                                     {self._b.ticket()})

    @property
    def config(self):
        return self._config

    # What a law provides. -------------------------------------------------------------

    def _engaged_b(self, context, sigma, phi) -> np.ndarray:
        """b1 once engaged (three values)."""
        raise NotImplementedError

    def _law_update(self, context, sigma, engaged) -> np.ndarray:
        """The law's own state after this tick (only if it declared one)."""
        raise NotImplementedError

    # Helpers for laws. ----------------------------------------------------------------

    def _twist(self, context) -> np.ndarray:
        """(v_z, ω_x, ω_y) = Jn[z, ωx, ωy]·q̇ measured, in the tool frame."""
        qdot = self._state_port.Eval(context)[self._n:]
        return self._level1_rows(context)[0] @ qdot

    def _reference_rate(self, context) -> float:
        """dFz,ref/dt (N/s): the input's, 0 with the config's constant."""
        return 0.0 if self._fz_port is None else float(self._fz_port.Eval(context)[1])

    def _reference_change(self, context) -> float:
        """Fz,ref − the config's Fz,ref (N): how far the profile has moved the press."""
        if self._fz_port is None:
            return 0.0
        return float(self._fz_port.Eval(context)[0]) - self._config.fz_ref

    def _law_state(self, context) -> np.ndarray:
        return context.get_discrete_state(self._law_state_index).get_value()

    def _push_and_rate(self, context, sigma):
        """e = -s·σ and its backward difference ė = -s·(σ - σ_prev)/Ts (0 at the first tick)."""
        x = ForceTaskState(context.get_discrete_state(self._state_index).get_value())
        push = self._minus_s * sigma
        if x.have_prev > 0:
            sigma_prev = np.array([x.sigma_prev_z, x.sigma_prev_alpha, x.sigma_prev_beta])
            rate = self._minus_s * (sigma - sigma_prev) / self._period
        else:
            rate = np.zeros(3)
        return push, rate

    # The frame. -----------------------------------------------------------------------

    def _compute_constraints(self, context):
        # constraint_sigma and modified_constraint (eqs. 22-25), without their argument
        # checks: this runs every tick.
        cfg = self._config
        F = self._wrench_port.Eval(context)
        x = ForceTaskState(context.get_discrete_state(self._state_index).get_value())
        fz_ref = cfg.fz_ref if self._fz_port is None else self._fz_port.Eval(context)[0]
        sigma = np.array([F[2] - fz_ref, F[3], F[4]])
        sigma_prev = (np.array([x.sigma_prev_z, x.sigma_prev_alpha, x.sigma_prev_beta])
                      if x.have_prev > 0 else sigma)
        phi = sigma + self._kc * (sigma - sigma_prev) / self._period
        if x.engaged > 0:
            # Lost at this tick if it has been lost for loss_samples ticks, this one included.
            engaged = not (cfg.reengage and cfg.approach_speed > 0
                           and abs(F[2]) < self._loss_force
                           and x.lost_ticks + 1 >= cfg.loss_samples)
        else:
            engaged = (press_reached(F[2], cfg.fz_ref, cfg.engage_fraction)
                       and aligned(F, cfg.align_torque_tolerance))
        return sigma, phi, engaged

    def _compute_level1_rows(self, context):
        """(Jn[z, ωx, ωy], A1 = Kc·Jn[z, ωx, ωy]): core.levels.level1_matrix, inline."""
        rows = self._Jn_port.Eval(context).reshape(6, self._n)[2:5]
        return rows, (self._kc_column * rows).ravel()

    def _compute_b(self, context):
        sigma, phi, engaged = self._constraints(context)
        if engaged:
            return self._engaged_b(context, sigma, phi)
        cfg = self._config
        F = self._wrench_port.Eval(context)
        if not aligned(F, cfg.align_torque_tolerance):
            return self._kc * align_acceleration(
                self._twist(context), F, self._fz_touch, self._minus_s,
                self._align_force_gain, cfg.align_tilt_gain, cfg.approach_speed,
                cfg.align_max_rate, cfg.approach_gain)
        return self._kc * approach_acceleration(self._twist(context), cfg.approach_speed,
                                                cfg.approach_gain)

    def _calc_A(self, context, output):
        output.SetFromVector(self._level1_rows(context)[1])

    def _calc_b(self, context, output):
        output.SetFromVector(self._b(context))

    def _calc_acceleration(self, context, output):
        output.SetFromVector(self._b(context) / self._kc)

    def _calc_phi(self, context, output):
        output.SetFromVector(self._constraints(context)[1])

    def _calc_sigma(self, context, output):
        output.SetFromVector(self._constraints(context)[0])

    def _calc_engaged(self, context, output):
        output.SetFromVector([1.0 if self._constraints(context)[2] else 0.0])

    def _update(self, context, discrete_state):
        sigma, _, engaged = self._constraints(context)
        if self._law_state_index is not None:
            discrete_state.set_value(self._law_state_index,
                                     self._law_update(context, sigma, engaged))
        previous = ForceTaskState(context.get_discrete_state(self._state_index).get_value())
        F = self._wrench_port.Eval(context)
        x = ForceTaskState(np.zeros(len(ForceTaskState._fields)))
        x.sigma_prev_z, x.sigma_prev_alpha, x.sigma_prev_beta = sigma
        x.have_prev, x.engaged = 1.0, 1.0 if engaged else 0.0
        x.lost_ticks = (previous.lost_ticks + 1 if engaged and abs(F[2]) < self._loss_force
                        else 0.0)
        discrete_state.set_value(self._state_index, np.asarray(x))
