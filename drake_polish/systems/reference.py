"""ReferencePath: the reference pose p_ref of Level 2 (a circle on the plate, or a point)."""

import dataclasses
from typing import List, Optional

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_polish.errors import require

REFERENCE_SHAPES = ("circle", "point")


@dataclasses.dataclass
class ReferencePathConfig:
    """The reference of Level 2, in the arm's base frame.

    Attributes:
        shape: "circle" (Section 8.2: radius 80 mm, period 10 s) or "point" (the
            reorientation experiment: one fixed 2D point).
        center: x, y of the circle's centre or of the point (m); None = where the tool
            is at the start.
        radius: m.
        period: s per revolution.
        lead_in: s over which the reference blends (smoothstep) from the tool's start point
            onto the path, so that it starts where the tool is: with the default centre this
            is a spiral out to the circle.
        clockwise: the direction seen from above.
    The path's clock starts when Level 1 engages; before that, p_ref is the start pose.
    z, α, β, γ of p_ref stay at the start pose's values.
    """
    shape: str = "circle"
    center: Optional[List[float]] = None
    radius: float = 0.08
    period: float = 10.0
    lead_in: float = 2.0
    clockwise: bool = False

    def validate(self):
        require(self.shape in REFERENCE_SHAPES, "shape", self.shape,
                f"is not a reference shape (choose one of {', '.join(REFERENCE_SHAPES)})")
        if self.center is not None:
            require(len(self.center) == 2, "center", list(self.center), "needs x and y (m)")
        if self.shape == "circle":
            require(self.radius > 0, "radius", self.radius, "must be > 0 m")
            require(self.period > 0, "period", self.period, "must be > 0 s")
        require(self.lead_in >= 0, "lead_in", self.lead_in, "must be >= 0 s")
        return self


def path_xy(config: ReferencePathConfig, center, tau: float) -> np.ndarray:
    """x, y of the path itself `tau` seconds after engagement (no lead-in)."""
    center = np.asarray(center, dtype=float)
    if config.shape == "point":
        return center.copy()
    theta = 2 * np.pi * max(tau, 0.0) / config.period * (-1 if config.clockwise else 1)
    return center + config.radius * np.array([np.cos(theta), np.sin(theta)])


def reference_xy(config: ReferencePathConfig, center, tau: float, start=None) -> np.ndarray:
    """x, y of the reference `tau` seconds after engagement (tau < 0: the start point).

    Over the lead-in it blends from `start` (default: the centre) onto the path with a
    smoothstep weight; afterwards it is the path.
    """
    center = np.asarray(center, dtype=float)
    start = center if start is None else np.asarray(start, dtype=float)
    if tau <= 0:
        return start.copy()
    target = path_xy(config, center, tau)
    if config.lead_in > 0 and tau < config.lead_in:
        s = tau / config.lead_in
        w = s * s * (3 - 2 * s)
        return start + w * (target - start)
    return target


class ReferencePath(LeafSystem):
    """p_ref(t) = [x_ref, y_ref, z0, α0, β0, γ0] with the path clock started at engagement.

    Input port: engaged (1). Output port: pose_ref (6). State: engagement time (NaN: not
    yet), updated every period.
    """

    def __init__(self, config: ReferencePathConfig, start_pose, period: float = 0.02):
        super().__init__()
        self._config = config.validate()
        self._start = np.asarray(start_pose, dtype=float)
        self._center = (self._start[:2] if config.center is None
                        else np.asarray(config.center, dtype=float))
        self._engaged_port = self.DeclareVectorInputPort("engaged", 1)
        self._state_index = self.DeclareDiscreteState(np.array([np.nan]))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareVectorOutputPort("pose_ref", 6, self._calc_pose_ref)

    @property
    def center(self):
        return self._center

    @property
    def start_pose(self):
        """The tool pose the path starts from (p at the arm's initial configuration)."""
        return self._start.copy()

    def _engaged_time(self, context):
        t_engaged = context.get_discrete_state(self._state_index).get_value()[0]
        if np.isnan(t_engaged) and self._engaged_port.Eval(context)[0] > 0:
            return context.get_time()
        return t_engaged

    def _calc_pose_ref(self, context, output):
        t_engaged = self._engaged_time(context)
        tau = -1.0 if np.isnan(t_engaged) else context.get_time() - t_engaged
        xy = reference_xy(self._config, self._center, tau, self._start[:2])
        output.SetFromVector(np.concatenate([xy, self._start[2:]]))

    def _update(self, context, discrete_state):
        discrete_state.set_value(self._state_index, [self._engaged_time(context)])
