"""AdmittanceForceTask: a virtual mass-damper(-spring) driven by the wrench error, as a
Level 1 law: the admittance force controller and, with a spring, the impedance one."""

import dataclasses
from typing import List

import numpy as np

from drake_polish.core.force_laws import (NOMINAL_CONTACT_STIFFNESS, admittance_acceleration,
                                          check_three_positive, design_admittance_gains,
                                          rotation_step, rotation_vector)
from drake_polish.errors import require
from drake_polish.systems.force_task import ForceTaskBase


@dataclasses.dataclass
class AdmittanceForceTaskConfig:
    """The admittance / impedance baseline (core.force_laws.admittance_acceleration):
    M·a + D·v = error_scale·(P·(e - K·Δx) + Dₑ·ė) on z, α, β.

    Attributes:
        contact_stiffness (N/m; N·m/rad): the estimate k_i the design rule uses.
        mass (kg; kg·m²): the virtual mass M_i (along z; about x, y): 1 and 1, the generic
            end-effector of FZI's forward-dynamics solver.
        stiffness_fraction (-): κ, the virtual spring K = κ·k_i toward the pose at
            engagement: 0 for the admittance controller, > 0 for an impedance controller.
        p (-): the P gain on the wrench error, three values, or empty for the design rule
            M·ω²/((1 + κ)·k), ω = 1/Kc (core.force_laws.design_admittance_gains).
        damping (N·s/m; N·m·s/rad): D, or empty for 2·M·ω.
        d (s): the D gain on the wrench error's rate, Dₑ, three values (FZI's default 0).
        error_scale (-): scales the PD on the error (FZI's solver/error_scale).
        derivative_time_constant (s): of the first-order filter on ė, used when d ≠ 0.
    """
    contact_stiffness: List[float] = dataclasses.field(
        default_factory=lambda: list(NOMINAL_CONTACT_STIFFNESS))
    mass: List[float] = dataclasses.field(default_factory=lambda: [1.0, 1.0, 1.0])
    stiffness_fraction: float = 0.0
    p: List[float] = dataclasses.field(default_factory=list)
    damping: List[float] = dataclasses.field(default_factory=list)
    d: List[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    error_scale: float = 1.0
    derivative_time_constant: float = 0.02

    def validate(self):
        check_three_positive("contact_stiffness", self.contact_stiffness)
        check_three_positive("mass", self.mass)
        for name in ("p", "damping"):
            value = getattr(self, name)
            if len(value):
                check_three_positive(name, value)
        d = list(self.d)
        require(len(d) == 3 and all(v >= 0 for v in d), "d", d, "needs three values >= 0 s")
        require(self.stiffness_fraction >= 0, "stiffness_fraction", self.stiffness_fraction,
                "must be >= 0")
        require(self.error_scale > 0, "error_scale", self.error_scale, "must be > 0")
        require(self.derivative_time_constant >= 0, "derivative_time_constant",
                self.derivative_time_constant, "must be >= 0 s")
        return self

    def gains(self, kc) -> dict:
        """{"mass", "p", "damping", "d", "stiffness", "error_scale"}: as given, or by the
        design rule for this Kc."""
        p, damping, K = design_admittance_gains(kc, self.contact_stiffness, self.mass,
                                                self.stiffness_fraction)
        return {"mass": np.asarray(self.mass, float),
                "p": np.asarray(self.p, float) if len(self.p) else p,
                "damping": (np.asarray(self.damping, float) if len(self.damping)
                            else damping),
                "d": np.asarray(self.d, float), "stiffness": K,
                "error_scale": float(self.error_scale)}


IMPEDANCE_STIFFNESS_FRACTION = 0.1


def impedance_config() -> AdmittanceForceTaskConfig:
    """The impedance baseline's default: a virtual spring a tenth of the contact's, so that
    a surface displaced by Δ changes the force by κ/(1 + κ)·k·Δ, not k·Δ."""
    return AdmittanceForceTaskConfig(stiffness_fraction=IMPEDANCE_STIFFNESS_FRACTION)


class AdmittanceForceTask(ForceTaskBase):
    """Level 1 with an admittance (or impedance) law: b1 = Kc ⊙ a,
    a = (error_scale·(P·(e - K·Δx) + Dₑ·ė_f) - D·v) / M, e = -s·σ.

    The rows, σ, φ, the approach and the engagement are ForceTaskBase's (the sliding mode's).
    The virtual body is the tool itself: v is its measured twist (v_z, ω_x, ω_y); ė_f the
    filtered backward difference of e. Δx, for the spring, is the tool's displacement from
    its pose at engagement E: the depth along E's z and the rotation vector's x, y, from the
    pose X_ET dead-reckoned from the measured twist Jn·q̇ (6 rows) every tick.

    A varying Fz,ref (fz_ref_input) needs a term: the damper holds the virtual body at rest
    where the force error vanishes, so a reference moving at Ḟz,ref would lag by
    D·Ḟz,ref/(P·k). The damper acts on v − v_ff instead, v_ff = s·Ḟz,ref/k along z (the speed
    into the part that moves the force with the reference on the stiffness estimate k),
    and the spring's rest point moves with the reference, by s·(Fz,ref − Fz,ref,0)/k along
    z (without it an impedance would hold a changed press only to κ/(1 + κ) of it).

    Input ports: wrench, Jn, arm_state (as SlidingModeForceTask; no switching_gain), and
        fz_ref (2) with fz_ref_input.
    Output ports: A, b, phi, sigma, engaged, acceleration.
    State: ForceTaskState, then [ė_f (3), p_ET (3), R_ET (9, row-major)].
    """

    def __init__(self, level1, config: AdmittanceForceTaskConfig = AdmittanceForceTaskConfig(),
                 num_joints=7, period=0.02, fz_ref_input: bool = False):
        """level1: the SlidingModeForceTaskConfig (Kc, Fz,ref, s, approach, engagement)."""
        super().__init__(level1, num_joints, period,
                         law_state=np.concatenate([np.zeros(6), np.eye(3).ravel()]),
                         fz_ref_input=fz_ref_input)
        self._admittance_config = config.validate()
        self._gains = config.gains(level1.kc)
        self._filter_weight = period / (config.derivative_time_constant + period)
        # s/k along z: the tool's travel into the part per newton of press.
        self._travel_per_newton = -self._minus_s / float(config.contact_stiffness[0])

    @property
    def gains(self) -> dict:
        """The gains in use (see AdmittanceForceTaskConfig.gains)."""
        return dict(self._gains)

    def _rate_and_displacement(self, context, sigma):
        push, rate = self._push_and_rate(context, sigma)
        x = self._law_state(context)
        R_ET = x[6:].reshape(3, 3)
        displacement = np.concatenate([x[5:6], rotation_vector(R_ET)[:2]])
        return push, x[:3] + self._filter_weight * (rate - x[:3]), displacement

    def _engaged_b(self, context, sigma, phi):
        push, rate, displacement = self._rate_and_displacement(context, sigma)
        g = self._gains
        twist = self._twist(context)
        if self._fz_port is not None:  # the reference's rate and change (class docstring)
            twist = twist - np.array([self._travel_per_newton * self._reference_rate(context),
                                      0.0, 0.0])
            displacement = displacement - np.array(
                [self._travel_per_newton * self._reference_change(context), 0.0, 0.0])
        return self._kc * admittance_acceleration(
            push, rate, displacement, twist, g["mass"], g["damping"], g["p"],
            g["d"], g["stiffness"], g["error_scale"])

    def _law_update(self, context, sigma, engaged):
        x = self._law_state(context)
        _, rate, _ = self._rate_and_displacement(context, sigma)
        p_ET, R_ET = x[3:6], x[6:].reshape(3, 3)
        if engaged:
            qdot = self._state_port.Eval(context)[self._n:]
            twist = self._Jn_port.Eval(context).reshape(6, self._n) @ qdot  # [v; ω] in T
            p_ET = p_ET + self._period * (R_ET @ twist[:3])
            R_ET = rotation_step(R_ET, twist[3:], self._period)
        else:
            # Off contact: the next engagement's pose is the surface as touched again.
            p_ET, R_ET = np.zeros(3), np.eye(3)
        return np.concatenate([rate, p_ET, R_ET.ravel()])
