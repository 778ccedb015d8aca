"""ReferencePath: the reference pose p_ref of Level 2: a circle on the plate, a point, or
a planned tool path (raster, spiral, boundary, waypoints) given as a ReferenceTrajectory;
and, along a path with a planned profile (the dwell planner's), the force and the feed."""

import dataclasses
import math
from typing import List, Optional, Union

import numpy as np

from drake_polish.core.feed_profile import FeedProfile
from drake_polish.core.path_timing import SpeedProfile, interpolate_along
from drake_polish.errors import ConfigError, prefixed, require
from drake_polish.systems.timing import ProfiledLeafSystem

# Shapes the reference computes itself, and shapes a planner (drake_polish.toolpath) lays
# over the part before the run and hands over as a ReferenceTrajectory.
REFERENCE_SHAPES = ("circle", "point", "raster", "spiral", "boundary", "waypoints")
PLANNED_SHAPES = ("raster", "spiral", "boundary", "waypoints")
LEAD_IN_KINDS = ("outside", "center")


@dataclasses.dataclass
class LeadInConfig:
    """How the reference leads onto its path (reference.lead_in).

    Attributes:
        kind: a planned path's engagement: "outside" (the tool engages off the target
            region, in the band between it and the part's edge, and leads in along the
            band, so that it is moving along the path when it reaches the region; the
            start is computed there when station.start.clearance is set) or "center" (it
            engages where the station starts it and runs straight onto the path's first
            point). A circle or a point always blends from the start point.
        time (s): the time over which the reference blends (smoothstep) from the tool's
            start point onto a circle or a point, so that it starts where the tool is:
            with the default centre this is a spiral out to the circle. On a planned path,
            the time over which the speed rises from rest to `speed` (and falls to rest at
            the end).
    """
    kind: str = "outside"
    time: float = 2.0

    def validate(self):
        require(self.kind in LEAD_IN_KINDS, "kind", self.kind,
                f"is not a lead-in (choose one of {', '.join(LEAD_IN_KINDS)})")
        require(self.time >= 0 and math.isfinite(self.time), "time", self.time,
                "must be a finite number >= 0 s")
        return self


@dataclasses.dataclass
class ReferencePathConfig:
    """The reference of Level 2, in the arm's base frame.

    Attributes:
        shape: "circle" (Section 8.2: radius 80 mm, period 10 s), "point" (the
            reorientation experiment: one fixed 2D point), or a path planned on the part:
            "raster", "spiral", "boundary", "waypoints" (drake_polish.toolpath).
        center (m): x, y of the circle's centre or of the point; None = where the tool
            is at the start.
        radius (m): the circle's radius.
        period (s): the circle's time per revolution.
        lead_in: how the reference leads onto its path (LeadInConfig: where a planned
            path engages, and the lead-in's time).
        clockwise: the direction seen from above.
        spacing (m): raster: the distance between passes, measured on the surface (the
            passes are spread evenly between the margins, so no more than this apart),
            or "auto": the spacing that sums the tool's measured footprint flattest
            (measured by the tif command, kept in the cache; drake_polish.scenario.footprint);
            spiral: its pitch; boundary: between loops.
        angle_deg (deg): raster: the passes' direction about the part's z (0 = along x).
        cross: raster: after its passes, the same region again by passes along
            angle_deg + 90° (the same spacing), reached by a transit along the band
            outside the region: every point under passes in both directions.
        margin (m): from the part's edge to the tool's centre on the outermost pass or
            ring, on the surface; the target region is the part inside it less half the
            tool's face.
        overhang (m): how far the tool's face may reach past the part's edge anywhere on
            a planned path (at most half the face); 0 keeps the face on the part.
        speed (m/s): along the surface, on a planned path.
        loops (-): boundary: how many loops, `spacing` apart inward from the margin.
        file: waypoints: a CSV (columns x, y in m) or YAML list of [x, y], in the part
            frame; a relative name is taken from the scenario file's folder.
        hold_at_end (s): a planned path's run ends this long after the reference has
            stopped at the path's end (0: as it stops), or at `duration` if that comes
            first. null (None, the default): the run lasts `duration`, the tool held pressed
            where the path ended. A pad that spins or orbits while it is held there digs a
            spot; a run that ends with its path is also shorter (the dwell planner's
            iterations).
    The path's clock starts when Level 1 engages; before that, p_ref is the start pose.
    z, α, β, γ of p_ref stay at the start pose's values. A planned path (raster, spiral,
    boundary, waypoints) is laid in the part frame (its apex at the origin, the working
    surface facing +z) on the part's surface, then followed in the base frame's x, y.
    """
    shape: str = "circle"
    center: Optional[List[float]] = None
    radius: float = 0.08
    period: float = 10.0
    lead_in: LeadInConfig = dataclasses.field(default_factory=LeadInConfig)
    clockwise: bool = False
    spacing: Union[float, str] = 0.03
    angle_deg: float = 0.0
    cross: bool = False
    margin: float = 0.03
    overhang: float = 0.0
    speed: float = 0.02
    loops: int = 1
    file: Optional[str] = None
    hold_at_end: Optional[float] = None

    @property
    def planned(self) -> bool:
        """Whether a planner lays the path (drake_polish.toolpath) before the run."""
        return self.shape in PLANNED_SHAPES

    def validate(self):
        require(self.shape in REFERENCE_SHAPES, "shape", self.shape,
                f"is not a reference shape (choose one of {', '.join(REFERENCE_SHAPES)})")
        if self.center is not None:
            require(len(self.center) == 2 and all(math.isfinite(c) for c in self.center),
                    "center", list(self.center), "needs x and y, finite numbers (m)")
        if self.shape == "circle":
            require(0 < self.radius < math.inf, "radius", self.radius,
                    "must be a finite number > 0 m")
            require(0 < self.period < math.inf, "period", self.period,
                    "must be a finite number > 0 s")
        with prefixed("lead_in"):
            self.lead_in.validate()
        require(isinstance(self.cross, bool), "cross", self.cross, "must be true or false")
        require(not self.cross or self.shape == "raster", "cross", self.cross,
                f"crosses a raster's passes (a second raster at angle_deg + 90°), not a "
                f"{self.shape}'s: set shape: raster, or drop cross")
        require(self.hold_at_end is None or self.planned, "hold_at_end", self.hold_at_end,
                "ends a planned path's run (raster, spiral, boundary, waypoints); a circle "
                "or a point has no end: drop hold_at_end, or set duration")
        if self.planned:
            require(0 < self.speed < math.inf, "speed", self.speed,
                    "must be a finite number > 0 m/s")
            require(math.isfinite(self.margin), "margin", self.margin, "must be a number (m)")
            require(0 <= self.overhang < math.inf, "overhang", self.overhang,
                    "must be a finite number >= 0 m")
            if self.spacing == "auto":
                # The footprint measured is a straight pass's: the raster's parallel passes.
                require(self.shape == "raster", "spacing", self.spacing,
                        f"is a raster's (the spacing of its parallel passes from the tool's "
                        f"measured footprint), not a {self.shape}'s: give a number (m)")
            elif self.shape in ("raster", "spiral") or (self.shape == "boundary"
                                                        and self.loops > 1):
                require(not isinstance(self.spacing, str) and 0 < self.spacing < math.inf,
                        "spacing", self.spacing,
                        'must be a finite number > 0 m, or "auto" (parallel passes only)')
            if self.shape == "raster":
                require(math.isfinite(self.angle_deg), "angle_deg", self.angle_deg,
                        "must be a number (deg)")
            if self.shape == "boundary":
                require(int(self.loops) == self.loops and self.loops >= 1, "loops",
                        self.loops, "must be a whole number >= 1")
            if self.hold_at_end is not None:
                require(isinstance(self.hold_at_end, (int, float))
                        and not isinstance(self.hold_at_end, bool)
                        and 0 <= self.hold_at_end < math.inf, "hold_at_end", self.hold_at_end,
                        "must be a finite number >= 0 s, or null (the run lasts duration)")
            if self.shape == "waypoints" and not self.file:
                raise ConfigError("shape waypoints needs a file (CSV of x, y or a YAML list "
                                  "of [x, y], in m)", key="file")
        return self


@dataclasses.dataclass
class ReferenceTrajectory:
    """A planned path as the reference follows it: points along it in the base frame and
    its clock (plain data: a robot's controller process gets it as it is).

    Attributes:
        s: arc length along the path on the surface at each point (m, rising from 0).
        xy: the points' x, y in the arm's base frame (N x 2, m).
        speed, ramp: the speed along the surface (m/s) and the time its rises and falls
            take (s): core.path_timing.SpeedProfile.
        path_start: the arc length where the path proper starts (m): before it, the
            lead-in from the engagement point (the tool's start) onto the path.
        profile_s: the arc lengths of a planned profile's knots (m, from 0 to the path's
            end), or None: the force and the feed are the scenario's constants.
        force: the press along the path at profile_s (N, > 0: Fz,ref = -force), linear
            between the knots, or None.
        feed: the feed along the path at profile_s (m/s), linear between the knots
            (core.feed_profile.FeedProfile times it), or None: `speed` throughout.
    """
    s: np.ndarray
    xy: np.ndarray
    speed: float
    ramp: float
    path_start: float = 0.0
    profile_s: Optional[np.ndarray] = None
    force: Optional[np.ndarray] = None
    feed: Optional[np.ndarray] = None

    @property
    def profile(self):
        """The path's clock: core.path_timing.SpeedProfile, or a FeedProfile with a feed."""
        if self.feed is not None:
            cached = self.__dict__.get("_feed_profile")  # built once: it integrates the feed
            if cached is None:
                cached = FeedProfile(float(self.s[-1]), self.speed, self.ramp,
                                     np.asarray(self.profile_s, float),
                                     np.asarray(self.feed, float))
                self.__dict__["_feed_profile"] = cached
            return cached
        return SpeedProfile(float(self.s[-1]), self.speed, self.ramp)

    def press_at(self, tau: float) -> float:
        """The planned press (N, > 0) tau seconds after engagement (its first value
        before)."""
        s = self.profile.arc_length(tau) if tau > 0 else 0.0
        return float(np.interp(s, self.profile_s, self.force))

    def xy_at(self, tau: float) -> np.ndarray:
        """x, y (base frame) tau seconds after engagement."""
        return interpolate_along(self.s, self.xy, self.profile.arc_length(tau))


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
    lead_in = config.lead_in.time
    if lead_in > 0 and tau < lead_in:
        s = tau / lead_in
        w = s * s * (3 - 2 * s)
        return start + w * (target - start)
    return target


class ReferencePath(ProfiledLeafSystem):
    """p_ref(t) = [x_ref, y_ref, z0, α0, β0, γ0] with the path clock started at engagement.

    Input port: engaged (1). Output ports: pose_ref (6); with a planned force along the
    path (trajectory.force), fz_ref (2: Fz,ref in the sensor's convention, N, and its rate,
    N/s, the backward difference over a period), from the engagement time of the previous
    update (so that it does not depend on this tick's engagement, which depends on it: at
    the engagement tick it is the profile's first value, which the planner holds at the
    scenario's Fz,ref). State: engagement time (NaN: not yet), updated every period.
    """

    def __init__(self, config: ReferencePathConfig, start_pose, period: float = 0.02,
                 trajectory: Optional[ReferenceTrajectory] = None):
        """trajectory: the planned path of a planned shape (drake_polish.toolpath)."""
        super().__init__()
        self._config = config.validate()
        if config.planned and trajectory is None:
            raise ConfigError(f"shape {config.shape} needs a planned path (a "
                              f"ReferenceTrajectory; drake_polish.toolpath plans it)",
                              key="shape", value=config.shape)
        self._trajectory = trajectory if config.planned else None
        self._start = np.asarray(start_pose, dtype=float)
        self._center = (self._start[:2] if config.center is None
                        else np.asarray(config.center, dtype=float))
        self._engaged_port = self.DeclareVectorInputPort("engaged", 1)
        self._state_index = self.DeclareDiscreteState(np.array([np.nan]))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareVectorOutputPort("pose_ref", 6, self._calc_pose_ref)
        self._period = period
        if self._trajectory is not None and self._trajectory.force is not None:
            self.DeclareVectorOutputPort("fz_ref", 2, self._calc_fz_ref,
                                         {self.time_ticket(), self.xd_ticket()})

    @property
    def center(self):
        return self._center

    @property
    def trajectory(self) -> Optional[ReferenceTrajectory]:
        return self._trajectory

    @property
    def start_pose(self):
        """The tool pose the path starts from (p at the arm's initial configuration)."""
        return self._start.copy()

    def _latched_engagement(self, context) -> float:
        """The engagement time the state holds (s; NaN: not yet), as of the last update."""
        return context.get_discrete_state(self._state_index).get_value()[0]

    def path_end_time(self, context) -> float:
        """When the reference stops at a planned path's end (s, simulated time): the
        engagement time plus the path's clock; NaN before engagement or without a path."""
        if self._trajectory is None:
            return float("nan")
        t_engaged = self._latched_engagement(context)
        return float(t_engaged + self._trajectory.profile.duration)

    def _engaged_time(self, context):
        t_engaged = self._latched_engagement(context)
        if np.isnan(t_engaged) and self._engaged_port.Eval(context)[0] > 0:
            return context.get_time()
        return t_engaged

    def _calc_pose_ref(self, context, output):
        t_engaged = self._engaged_time(context)
        tau = -1.0 if np.isnan(t_engaged) else context.get_time() - t_engaged
        if self._trajectory is not None:
            xy = self._start[:2] if tau <= 0 else self._trajectory.xy_at(tau)
        else:
            xy = reference_xy(self._config, self._center, tau, self._start[:2])
        output.SetFromVector(np.concatenate([xy, self._start[2:]]))

    def _calc_fz_ref(self, context, output):
        t_engaged = self._latched_engagement(context)
        tau = -1.0 if np.isnan(t_engaged) else context.get_time() - t_engaged
        press = self._trajectory.press_at(tau)
        before = self._trajectory.press_at(tau - self._period)
        output.SetFromVector([-press, -(press - before) / self._period])

    def _update(self, context, discrete_state):
        discrete_state.set_value(self._state_index, [self._engaged_time(context)])
