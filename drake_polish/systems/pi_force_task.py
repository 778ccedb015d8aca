"""PIForceTask: the PI force loop a velocity-commanded arm runs, as a Level 1 law."""

import dataclasses
from typing import List

import numpy as np

from drake_polish.core.force_laws import (NOMINAL_CONTACT_STIFFNESS, check_three_positive,
                                          design_pi_gains, pi_acceleration)
from drake_polish.errors import require
from drake_polish.systems.force_task import ForceTaskBase


@dataclasses.dataclass
class PIForceTaskConfig:
    """The PI baseline (core.force_laws.pi_acceleration): v = Kp·e + Ki·∫e on z, α, β.

    Attributes:
        contact_stiffness (N/m; N·m/rad): the estimate k_i the design rule uses: along z,
            about x and y (a press test on the part; default the nominal station's).
        kp ((m/s)/N; (rad/s)/(N·m)): Kp, three values, or empty for the design rule 2ω/k,
            ω = 1/Kc (core.force_laws.design_pi_gains).
        ki ((m/s²)/N; (rad/s²)/(N·m)): Ki, three values, or empty for ω²/k.
        derivative_time_constant (s): of the first-order filter on ė; 0 = none.
        max_speed (m/s; rad/s): anti-windup: no acceleration further from rest once the
            measured speed along a row reaches it (along z; about x and y).
    """
    contact_stiffness: List[float] = dataclasses.field(
        default_factory=lambda: list(NOMINAL_CONTACT_STIFFNESS))
    kp: List[float] = dataclasses.field(default_factory=list)
    ki: List[float] = dataclasses.field(default_factory=list)
    derivative_time_constant: float = 0.02
    max_speed: List[float] = dataclasses.field(default_factory=lambda: [0.01, 0.1, 0.1])

    def validate(self):
        check_three_positive("contact_stiffness", self.contact_stiffness)
        for name in ("kp", "ki"):
            value = getattr(self, name)
            if len(value):
                check_three_positive(name, value)
        require(self.derivative_time_constant >= 0, "derivative_time_constant",
                self.derivative_time_constant, "must be >= 0 s")
        check_three_positive("max_speed", self.max_speed)
        return self

    def gains(self, kc):
        """(Kp, Ki) as given, or by the design rule for this Kc."""
        kp, ki = design_pi_gains(kc, self.contact_stiffness)
        return (np.asarray(self.kp, float) if len(self.kp) else kp,
                np.asarray(self.ki, float) if len(self.ki) else ki)


class PIForceTask(ForceTaskBase):
    """Level 1 with a PI force law: b1 = Kc ⊙ (Ki·e + Kp·ė_f), e = -s·σ, anti-windup.

    The rows, σ, φ, the approach and the engagement are ForceTaskBase's (the sliding mode's).
    Once engaged, a = Ki·e + Kp·ė_f is the velocity form of v = Kp·e + Ki·∫e (the
    controller's integrator holds the integral, so the approach speed hands over without a
    bump), ė_f the backward difference of e through a first-order filter of time constant
    derivative_time_constant; a row whose measured speed reaches max_speed is not
    accelerated further from rest.

    A varying Fz,ref (fz_ref_input) needs no term of its own: e and ė hold it, and the
    loop, an integrator in the law's velocity form and one in the contact's force, follows
    a ramp of the reference without a steady error.

    Input ports: wrench, Jn, arm_state (as SlidingModeForceTask; no switching_gain), and
        fz_ref (2) with fz_ref_input.
    Output ports: A, b, phi, sigma, engaged, acceleration.
    State: ForceTaskState, then ė_f (3).
    """

    def __init__(self, level1, config: PIForceTaskConfig = PIForceTaskConfig(),
                 num_joints=7, period=0.02, fz_ref_input: bool = False):
        """level1: the SlidingModeForceTaskConfig (Kc, Fz,ref, s, approach, engagement)."""
        super().__init__(level1, num_joints, period, law_state=np.zeros(3),
                         fz_ref_input=fz_ref_input)
        self._pi_config = config.validate()
        self._kp, self._ki = config.gains(level1.kc)
        tau = config.derivative_time_constant
        self._filter_weight = period / (tau + period)
        self._max_speed = np.asarray(config.max_speed, dtype=float)

    @property
    def gains(self):
        """{"kp", "ki"} in use (three values each)."""
        return {"kp": self._kp.copy(), "ki": self._ki.copy()}

    def _filtered_rate(self, context, sigma):
        push, rate = self._push_and_rate(context, sigma)
        previous = self._law_state(context)
        return push, previous + self._filter_weight * (rate - previous)

    def _engaged_b(self, context, sigma, phi):
        push, rate = self._filtered_rate(context, sigma)
        return self._kc * pi_acceleration(push, rate, self._ki, self._kp, self._twist(context),
                                          self._max_speed)

    def _law_update(self, context, sigma, engaged):
        return self._filtered_rate(context, sigma)[1]
