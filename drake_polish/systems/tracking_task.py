"""TrackingTask: Level 2, tracking of the reference pose (eqs. 29-30)."""

import dataclasses
import math
from typing import List

import numpy as np

from drake_polish.core.angles import wrap_angle
from drake_polish.core.levels import POSE_AXES, axes_to_rows, pose_error
from drake_polish.errors import require
from drake_polish.systems.caching import DeclareCachedValue
from drake_polish.systems.timing import ProfiledLeafSystem


@dataclasses.dataclass
class TrackingTaskConfig:
    """Level 2 (Sections 4.2, 8.1).

    Attributes:
        k_tv (1/s): K_T,v; 5 in the paper.
        k_tp (1/s²): K_T,p; 3 in the paper.
        tracked_axes: the components of p = [x y z alpha beta gamma] the task tracks. All six
            is eq. (29) as written (A2 = J); then Level 2 takes every degree of freedom Level
            1 leaves (rank 7 - 3 = 4) and Level 3 has none. The polishing scenarios track
            x, y and gamma, which leaves the seventh joint's self-motion to Level 3.
        relay (m/s² on position rows, rad/s² on angle rows): a switching term added to b2
            on the tracked rows, relay·sign(ė + (K_T,p/K_T,v)·e), as the authors' robot
            script has it (0.01 there); not in the paper. 0 leaves eq. (30) as written.
    """
    k_tv: float = 5.0
    k_tp: float = 3.0
    tracked_axes: List[str] = dataclasses.field(default_factory=lambda: list(POSE_AXES))
    relay: float = 0.0

    def validate(self):
        for name in ("k_tv", "k_tp"):
            require(getattr(self, name) > 0, name, getattr(self, name), "must be > 0")
        require(math.isfinite(self.relay) and self.relay >= 0, "relay", self.relay,
                "must be >= 0 and finite")
        axes = list(self.tracked_axes)
        require(len(axes) > 0 and all(a in POSE_AXES for a in axes), "tracked_axes", axes,
                f"must be a non-empty subset of {list(POSE_AXES)}")
        return self


@dataclasses.dataclass
class TrackingMemory:
    """The task's memory from one tick to the next: what the backward differences need.

    It is held as the system's discrete state, one vector [p_ref (6), ṗ_ref (6), J row-major
    (6·nv), have_prev (1: 1.0 or 0.0)]; ``from_vector`` reads it, ``to_vector`` writes it.

    Attributes:
        p_ref: the reference pose at the previous tick (6: m, rad).
        pdot_ref: its rate there (6: m/s, rad/s).
        J: the analytic Jacobian there (6 x nv).
        have_prev: whether there was a previous tick.
    """
    p_ref: np.ndarray
    pdot_ref: np.ndarray
    J: np.ndarray
    have_prev: bool = False

    @staticmethod
    def size(num_joints: int) -> int:
        """The length of the state vector for num_joints joints."""
        return 6 + 6 + 6 * num_joints + 1

    @classmethod
    def from_vector(cls, x, num_joints: int) -> "TrackingMemory":
        """The memory in the state vector x (its arrays are views of x, not copies)."""
        end = 12 + 6 * num_joints
        return cls(p_ref=x[:6], pdot_ref=x[6:12], J=x[12:end].reshape(6, num_joints),
                   have_prev=bool(x[end] > 0))

    def to_vector(self) -> np.ndarray:
        """The state vector holding this memory (a new array)."""
        return np.concatenate([self.p_ref, self.pdot_ref, np.reshape(self.J, -1),
                               [1.0 if self.have_prev else 0.0]])


class TrackingTask(ProfiledLeafSystem):
    """Level 2: A2 = S·J, b2 = S·(p̈ref + K_T,v·ė + K_T,p·e - J̇·q̇ + r·sign(s)), e = p_ref - p.

    S selects the tracked axes; r is the config's relay (0 by default: eq. 30) and
    s = ė + (K_T,p/K_T,v)·e. ṗref, p̈ref and J̇ are backward differences over one period
    (pseudo-code lines 4-6; zero at the first tick). Follows eq. (30), not line 9's signs.

    Input ports: pose (6), J (6·nv), arm_state (2·nv), pose_ref (6).
    Output ports: A (rows·nv), b (rows), error (6: e = p_ref - p, angles wrapped).
    State: TrackingMemory as one vector: p_ref and ṗ_ref at the previous tick, J there,
    have_prev.
    """

    def __init__(self, config=TrackingTaskConfig(), num_joints=7, period=0.02):
        super().__init__()
        if not period > 0:
            raise ValueError(f"the control period must be positive, got {period}")
        self._config = config.validate()
        self._period = period
        self._n = num_joints
        self._rows = axes_to_rows(config.tracked_axes)
        self._pose_port = self.DeclareVectorInputPort("pose", 6)
        self._J_port = self.DeclareVectorInputPort("J", 6 * num_joints)
        self._state_port = self.DeclareVectorInputPort("arm_state", 2 * num_joints)
        self._ref_port = self.DeclareVectorInputPort("pose_ref", 6)
        self._state_index = self.DeclareDiscreteState(np.zeros(TrackingMemory.size(num_joints)))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self._cached_derivatives = DeclareCachedValue(
            self, "p_ref, derivatives, J, Jdot", self._compute_derivatives,
            {self.input_port_ticket(self._ref_port.get_index()),
             self.input_port_ticket(self._J_port.get_index()), self.xd_ticket()})
        m = len(self._rows)
        self._rows_slice = (slice(self._rows[0], self._rows[-1] + 1)
                            if self._rows == list(range(self._rows[0], self._rows[-1] + 1))
                            else self._rows)
        # Outputs depend on their inputs (and state) only, not on time: nothing is
        # invalidated between control ticks.
        self.DeclareVectorOutputPort("A", m * num_joints, self._calc_A,
                                     {self.input_port_ticket(self._J_port.get_index())})
        self.DeclareVectorOutputPort("b", m, self._calc_b,
                                     {self.all_input_ports_ticket(), self.xd_ticket()})
        self.DeclareVectorOutputPort("error", 6, self._calc_error, {
            self.input_port_ticket(self._ref_port.get_index()),
            self.input_port_ticket(self._pose_port.get_index())})

    @property
    def num_rows(self):
        return len(self._rows)

    def _derivatives(self, context):
        """(p_ref, ṗ_ref, p̈_ref, J, J̇) at this tick (cached)."""
        return self._cached_derivatives(context)

    def _compute_derivatives(self, context):
        Ts = self._period
        previous = TrackingMemory.from_vector(
            context.get_discrete_state(self._state_index).get_value(), self._n)
        p_ref = self._ref_port.Eval(context)
        J = self._J_port.Eval(context).reshape(6, self._n)
        if previous.have_prev:
            d = p_ref - previous.p_ref
            d[3:] = wrap_angle(d[3:])
            pdot_ref = d / Ts
            pddot_ref = (pdot_ref - previous.pdot_ref) / Ts
            Jdot = (J - previous.J) / Ts
        else:
            pdot_ref, pddot_ref, Jdot = np.zeros(6), np.zeros(6), np.zeros_like(J)
        return p_ref, pdot_ref, pddot_ref, J, Jdot

    def _calc_A(self, context, output):
        J = self._J_port.Eval(context).reshape(6, self._n)
        output.SetFromVector(J[self._rows_slice].ravel())

    def _calc_b(self, context, output):
        # core.levels.tracking_task, inline (it runs every tick): b2 = p̈ref + K_T,v·ė +
        # K_T,p·e - J̇·q̇ with e = p_ref - p (angles wrapped) and ė = ṗref - J·q̇.
        p_ref, pdot_ref, pddot_ref, J, Jdot = self._derivatives(context)
        qdot = self._state_port.Eval(context)[self._n:]
        e = p_ref - self._pose_port.Eval(context)
        e[3:] = (e[3:] + np.pi) % (2.0 * np.pi) - np.pi
        edot = pdot_ref - J @ qdot
        b2 = pddot_ref + self._config.k_tv * edot + self._config.k_tp * e - Jdot @ qdot
        if self._config.relay > 0:
            # The sign of the sliding variable ė + (K_T,p/K_T,v)·e of each row; skipped at 0
            # so that the plain task's arithmetic is untouched.
            b2 = b2 + self._config.relay * np.sign(
                edot + (self._config.k_tp / self._config.k_tv) * e)
        output.SetFromVector(b2[self._rows_slice])

    def _calc_error(self, context, output):
        output.SetFromVector(pose_error(self._ref_port.Eval(context),
                                        self._pose_port.Eval(context)))

    def _update(self, context, discrete_state):
        p_ref, pdot_ref, _, J, _ = self._derivatives(context)
        memory = TrackingMemory(p_ref=p_ref, pdot_ref=pdot_ref, J=J, have_prev=True)
        discrete_state.set_value(self._state_index, memory.to_vector())
