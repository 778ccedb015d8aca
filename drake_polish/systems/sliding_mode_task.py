"""SlidingModeForceTask: Level 1, the sliding-mode control of the three force constraints."""

import dataclasses
from typing import List

import numpy as np
from pydrake.common.containers import namedview
from pydrake.systems.framework import LeafSystem

from drake_polish.systems.caching import DeclareCachedValue
from drake_polish.systems.timing import timed


# The state: σ of the previous tick, whether there is one, and the engagement latch.
SlidingModeState = namedview("SlidingModeState", [
    "sigma_prev_z", "sigma_prev_alpha", "sigma_prev_beta", "have_prev", "engaged"])


@dataclasses.dataclass
class SlidingModeForceTaskConfig:
    """Level 1 (Sections 4.1, 8.1) and the approach that precedes it.

    Attributes:
        kc: K_c,z, K_c,α, K_c,β (s); 0.15 each in the paper.
        fz_ref: Fz,ref (N) in the sensor's convention; -15 N = a 15 N press.
        constraint_gradient_sign: ∂σ/∂(motion along the tool's own axes) divided by the
            stiffness: -1 for drake_polish's ForceTorqueSensor (pressing makes Fz more
            negative), +1 for eq. (27) as printed. See core.levels.sliding_mode_force_task.
        approach_speed: speed (m/s) at which the tool is lowered along its axis before
            contact; 0 starts engaged (no approach phase).
        approach_gain: gain (1/s) of the approach's velocity servo along the tool axis and of
            its angular-velocity damping about the tool's x and y axes.
        engage_fraction: Level 1 engages, and stays engaged, once Fz reaches engage_fraction ·
            Fz,ref in the reference's direction (a press, not a pull) (-).
    """
    kc: List[float] = dataclasses.field(default_factory=lambda: [0.15, 0.15, 0.15])
    fz_ref: float = -15.0
    constraint_gradient_sign: float = -1.0
    approach_speed: float = 0.005
    approach_gain: float = 5.0
    engage_fraction: float = 1.0

    def validate(self):
        if len(self.kc) != 3 or any(not k > 0 for k in self.kc):
            raise ValueError(f"kc needs three positive values (s), got {list(self.kc)}")
        if self.constraint_gradient_sign not in (-1.0, 1.0):
            raise ValueError("constraint_gradient_sign must be +1 or -1, got "
                             f"{self.constraint_gradient_sign}")
        if not self.fz_ref != 0:
            raise ValueError("fz_ref must be a non-zero press (N), got 0")
        if not self.approach_speed >= 0:
            raise ValueError(f"approach_speed must be >= 0, got {self.approach_speed}")
        if not self.approach_gain > 0:
            raise ValueError(f"approach_gain must be > 0, got {self.approach_gain}")
        if not 0 < self.engage_fraction <= 2:
            raise ValueError(f"engage_fraction must lie in (0, 2], got {self.engage_fraction}")
        return self


class SlidingModeForceTask(LeafSystem):
    """Level 1: A1 = Kc·Jn[z, ωx, ωy], b1 = -s·W̄·sign(φ)·u⁺ (eqs. 22-28).

    φ = σ + Kc·(σ - σ_prev)/Ts with σ = [Fz - Fz,ref, Fα, Fβ] (eqs. 22-25). At the first tick
    σ_prev = σ. Before engagement the same rows carry the approach instead: the tool
    descends along its axis at approach_speed and holds its orientation,
    b1 = Kc·[k·(v_app - v_z), -k·ω_x, -k·ω_y] with (v, ω) = Jn·q̇ in the tool frame.

    Input ports: wrench (6, filtered, sensor convention), Jn (6·nv), arm_state (2·nv),
        switching_gain (3: W̄_i·u⁺).
    Output ports: A (3·nv), b (3), phi (3), sigma (3), engaged (1). All are computed from
        the inputs and the state of the previous tick (no added delay).
    State (updated every Ts, the `period`): SlidingModeState (σ_prev, have_prev, engaged).
    """

    def __init__(self, config=SlidingModeForceTaskConfig(), num_joints=7, period=0.02):
        super().__init__()
        if not period > 0:
            raise ValueError(f"the control period must be positive, got {period}")
        self._config = config.validate()
        self._period = period
        self._n = num_joints
        self._kc = np.asarray(config.kc, dtype=float)
        self._kc_column = self._kc[:, None]
        self._minus_s = -float(config.constraint_gradient_sign)
        self._wrench_port = self.DeclareVectorInputPort("wrench", 6)
        self._Jn_port = self.DeclareVectorInputPort("Jn", 6 * num_joints)
        self._state_port = self.DeclareVectorInputPort("arm_state", 2 * num_joints)
        self._gain_port = self.DeclareVectorInputPort("switching_gain", 3)
        x0 = SlidingModeState(np.zeros(len(SlidingModeState._fields)))
        x0.engaged = 1.0 if config.approach_speed == 0 else 0.0
        self._state_index = self.DeclareDiscreteState(np.asarray(x0))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        tickets_phi = {self.input_port_ticket(self._wrench_port.get_index()), self.xd_ticket()}
        self._constraints = DeclareCachedValue(self, "sigma, phi, engaged",
                                               self._compute_constraints, tickets_phi)
        self._level1_rows = DeclareCachedValue(
            self, "Jn[z, ωx, ωy]", self._compute_level1_rows,
            {self.input_port_ticket(self._Jn_port.get_index())})
        self.DeclareVectorOutputPort("A", 3 * num_joints, self._calc_A,
                                     {self._level1_rows.ticket()})
        self.DeclareVectorOutputPort("b", 3, self._calc_b, {self.all_input_ports_ticket(),
                                                            self.xd_ticket()})
        self.DeclareVectorOutputPort("phi", 3, self._calc_phi, tickets_phi)
        self.DeclareVectorOutputPort("sigma", 3, self._calc_sigma, tickets_phi)
        self.DeclareVectorOutputPort("engaged", 1, self._calc_engaged, tickets_phi)

    @property
    def config(self):
        return self._config

    def _sigma_phi_engaged(self, context):
        """(σ, φ, engaged) at this context (cached)."""
        return self._constraints(context)

    def _compute_constraints(self, context):
        # constraint_sigma and modified_constraint (eqs. 22-25), without their argument
        # checks: this runs every tick.
        cfg = self._config
        F = self._wrench_port.Eval(context)
        x = SlidingModeState(context.get_discrete_state(self._state_index).get_value())
        sigma = np.array([F[2] - cfg.fz_ref, F[3], F[4]])
        sigma_prev = (np.array([x.sigma_prev_z, x.sigma_prev_alpha, x.sigma_prev_beta])
                      if x.have_prev > 0 else sigma)
        phi = sigma + self._kc * (sigma - sigma_prev) / self._period
        # A press in the reference's direction engages, not a pull of the same size.
        engaged = (x.engaged > 0
                   or F[2] * np.sign(cfg.fz_ref) >= cfg.engage_fraction * abs(cfg.fz_ref))
        return sigma, phi, engaged

    def _compute_level1_rows(self, context):
        """(Jn[z, ωx, ωy], A1 = Kc·Jn[z, ωx, ωy]): core.levels.level1_matrix, inline."""
        rows = self._Jn_port.Eval(context).reshape(6, self._n)[2:5]
        return rows, (self._kc_column * rows).ravel()

    @timed
    def _calc_A(self, context, output):
        output.SetFromVector(self._level1_rows(context)[1])

    @timed
    def _calc_b(self, context, output):
        sigma, phi, engaged = self._sigma_phi_engaged(context)
        if engaged:
            # core.levels.sliding_mode_force_task: b1 = -s·W̄·sign(φ)·u⁺ (eq. 27).
            b1 = self._minus_s * self._gain_port.Eval(context) * np.sign(phi)
        else:
            qdot = self._state_port.Eval(context)[self._n:]
            twist = self._level1_rows(context)[0] @ qdot  # (v_z, ω_x, ω_y)
            k = self._config.approach_gain
            b1 = self._kc * np.array([k * (self._config.approach_speed - twist[0]),
                                      -k * twist[1], -k * twist[2]])
        output.SetFromVector(b1)

    @timed
    def _calc_phi(self, context, output):
        output.SetFromVector(self._sigma_phi_engaged(context)[1])

    @timed
    def _calc_sigma(self, context, output):
        output.SetFromVector(self._sigma_phi_engaged(context)[0])

    @timed
    def _calc_engaged(self, context, output):
        output.SetFromVector([1.0 if self._sigma_phi_engaged(context)[2] else 0.0])

    @timed
    def _update(self, context, discrete_state):
        sigma, _, engaged = self._sigma_phi_engaged(context)
        x = SlidingModeState(np.zeros(len(SlidingModeState._fields)))
        x.sigma_prev_z, x.sigma_prev_alpha, x.sigma_prev_beta = sigma
        x.have_prev, x.engaged = 1.0, 1.0 if engaged else 0.0
        discrete_state.set_value(self._state_index, np.asarray(x))
