"""SlidingModeForceTask: Level 1, the sliding-mode control of the three force constraints."""

import dataclasses
from typing import List

import numpy as np

from drake_polish.errors import require
from drake_polish.systems.force_task import ForceTaskBase, SlidingModeState  # noqa: F401


@dataclasses.dataclass
class SlidingModeForceTaskConfig:
    """Level 1 (Sections 4.1, 8.1) and the approach that precedes it.

    Attributes:
        kc (s): K_c,z, K_c,α, K_c,β; 0.15 each in the paper.
        fz_ref (N): Fz,ref, the normal force held in contact, in the sensor's convention
            (the force the part applies to the tool, along the tool's z): a press is
            negative, -15 N = a 15 N press. A pull (> 0) is refused, and so is a press at
            or beyond the sensor's z range (supervisor.force_range[2]).
        constraint_gradient_sign (-): ∂σ/∂(motion along the tool's own axes) divided by the
            stiffness: -1 for drake_polish's ForceTorqueSensor (pressing makes Fz more
            negative), +1 for eq. (27) as printed. See core.levels.sliding_mode_force_task.
        approach_speed (m/s): speed at which the tool is lowered along its axis before
            contact; 0 starts engaged (no approach phase).
        approach_gain (1/s): gain of the approach's velocity servo along the tool axis and
            of its angular-velocity damping about the tool's x and y axes.
        engage_fraction (-): Level 1 engages once Fz reaches engage_fraction · Fz,ref in
            the reference's direction (a press, not a pull) with the face flat.
        align_torque_tolerance (N·m): the face counts as flat while both tilting torques are
            within this. Beyond it, before engagement, the approach aligns the tool:
            it holds a light press and turns the face onto the surface (align_acceleration),
            and Level 1 engages only once the face is flat. 0 = no alignment (the approach
            holds its orientation, engagement on the press alone).
        align_force_fraction (-): the light press while aligning, a fraction of Fz,ref: on
            an edge the torque is the press times half the face, so 0.3 keeps it within a
            Nano25's 0.25 N·m.
        align_bandwidth (1/s): the light press's force loop on the nominal contact
            stiffness (core.force_laws.NOMINAL_CONTACT_STIFFNESS).
        align_tilt_gain ((rad/s)/m): turning rate per metre of the centre of pressure's
            offset from the TCP: half the 43 mm face gives 0.086 rad/s.
        align_max_rate (rad/s): bound of that rate.
        reengage: after engagement, if |Fz| stays below loss_force_fraction·|Fz,ref| for
            loss_samples ticks, Level 1 disengages and the approach (damped, bounded speed,
            orientation held or aligned) takes the rows again until it re-engages; the
            supervisor stops the robot only if that takes longer than its reengage_time.
            False: engaged for good at the first press (the paper's single engagement).
        loss_force_fraction (-): the press below which the contact counts as lost.
        loss_samples (ticks): for this many consecutive control ticks.
    """
    kc: List[float] = dataclasses.field(default_factory=lambda: [0.15, 0.15, 0.15])
    fz_ref: float = -15.0
    constraint_gradient_sign: float = -1.0
    approach_speed: float = 0.005
    approach_gain: float = 5.0
    engage_fraction: float = 1.0
    align_torque_tolerance: float = 0.05
    align_force_fraction: float = 0.3
    align_bandwidth: float = 2.0
    align_tilt_gain: float = 4.0
    align_max_rate: float = 0.15
    reengage: bool = True
    loss_force_fraction: float = 0.1
    loss_samples: int = 3

    def validate(self):
        kc = list(self.kc)
        require(len(kc) == 3 and all(k > 0 for k in kc), "kc", kc,
                "needs three positive values (s)")
        require(self.constraint_gradient_sign in (-1.0, 1.0), "constraint_gradient_sign",
                self.constraint_gradient_sign, "must be +1 or -1")
        require(self.fz_ref != 0, "fz_ref", self.fz_ref, "must be a non-zero press (N)")
        require(self.approach_speed >= 0, "approach_speed", self.approach_speed,
                "must be >= 0 m/s")
        require(self.approach_gain > 0, "approach_gain", self.approach_gain, "must be > 0")
        require(0 < self.engage_fraction <= 2, "engage_fraction", self.engage_fraction,
                "must lie in (0, 2]")
        require(self.align_torque_tolerance >= 0, "align_torque_tolerance",
                self.align_torque_tolerance, "must be >= 0 N·m (0 = no alignment)")
        require(0 < self.align_force_fraction < self.engage_fraction, "align_force_fraction",
                self.align_force_fraction, "must lie in (0, engage_fraction)")
        for name in ("align_bandwidth", "align_tilt_gain", "align_max_rate"):
            require(getattr(self, name) > 0, name, getattr(self, name), "must be > 0")
        require(0 < self.loss_force_fraction < self.engage_fraction, "loss_force_fraction",
                self.loss_force_fraction, "must lie in (0, engage_fraction)")
        require(self.loss_samples >= 1, "loss_samples", self.loss_samples, "must be >= 1")
        return self


class SlidingModeForceTask(ForceTaskBase):
    """Level 1: A1 = Kc·Jn[z, ωx, ωy], b1 = -s·W̄·sign(φ)·u⁺ (eqs. 22-28).

    φ = σ + Kc·(σ - σ_prev)/Ts with σ = [Fz - Fz,ref, Fα, Fβ] (eqs. 22-25). At the first tick
    σ_prev = σ. Before engagement the same rows carry the approach instead: the tool
    descends along its axis at approach_speed and holds its orientation,
    b1 = Kc·[k·(v_app - v_z), -k·ω_x, -k·ω_y] with (v, ω) = Jn·q̇ in the tool frame
    (ForceTaskBase, shared with the baselines).

    A varying Fz,ref (fz_ref_input: ForceTaskBase) needs no term of its own: σ holds it,
    and φ = σ + Kc·σ̇ its rate, so on the sliding surface the error itself decays as
    σ + Kc·σ̇ = 0 whatever the reference does.

    Input ports: wrench (6, filtered, sensor convention), Jn (6·nv), arm_state (2·nv),
        switching_gain (3: W̄_i·u⁺), and fz_ref (2) with fz_ref_input.
    Output ports: A (3·nv), b (3), phi (3), sigma (3), engaged (1), acceleration (3). All
        are computed from the inputs and the state of the previous tick (no added delay).
    State (updated every Ts, the `period`): SlidingModeState (σ_prev, have_prev, engaged,
        the ticks with the contact lost).
    """

    def __init__(self, config=SlidingModeForceTaskConfig(), num_joints=7, period=0.02,
                 fz_ref_input: bool = False):
        super().__init__(config, num_joints, period, law_inputs={"switching_gain": 3},
                         fz_ref_input=fz_ref_input)
        self._gain_port = self._law_ports["switching_gain"]

    def _engaged_b(self, context, sigma, phi):
        # core.levels.sliding_mode_force_task: b1 = -s·W̄·sign(φ)·u⁺ (eq. 27).
        return self._minus_s * self._gain_port.Eval(context) * np.sign(phi)
