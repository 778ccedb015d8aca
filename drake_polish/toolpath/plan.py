"""A scenario's tool path, planned before the run: laid on the part, timed, checked against
the arm's reach, and handed to the controller's reference as a ReferenceTrajectory.

The path lives in the part frame P at t = 0 (drake_polish.start.surface_at_start: its apex
at the origin, the working surface facing +z, where the part's first keyframe puts it in
the arm's base frame B). It starts at the tool's start point (the TCP at q_initial, below
it on the surface), runs onto the planner's first point and follows the path at
`reference.speed` along the surface, its speed rising from rest over `reference.lead_in`
and falling to rest at the end, where the reference holds.
"""

import dataclasses
from typing import List, Optional

import numpy as np

from drake_polish.core.path_timing import SpeedProfile
from drake_polish.errors import ConfigError
from drake_polish.start import solve_tool_pose, surface_at_start, tcp_pose
from drake_polish.systems.reference import ReferencePathConfig, ReferenceTrajectory
from drake_polish.toolpath.geometry import FlatSurface, arc_length, lifted
from drake_polish.toolpath.planners import (Layout, boundary, margin_bounds, raster, spiral,
                                            waypoints)

# The reach check's sampling along the path (m of arc length), besides every corner.
REACH_SAMPLE = 0.04


@dataclasses.dataclass
class PlannedPath:
    """A planned tool path (see the module docstring).

    Attributes:
        shape: the reference's shape.
        points: the path on the surface in the part frame (N x 3, m), from the start point.
        s: the arc length along it (m).
        path_start: the arc length where the path proper starts (m): before it, the run
            from the start point onto the path.
        profile: its clock (core.path_timing.SpeedProfile over the whole of it).
        X_BP: the part frame in the base frame at t = 0 (4 x 4).
        vertices: the planner's corners, part frame x, y (m).
        info: what the planner says of it (passes, spacing used, ...).
        margin: the reference's margin (m).
        surface: the part's working surface (FlatSurface for the flat plate).
    """
    shape: str
    points: np.ndarray
    s: np.ndarray
    path_start: float
    profile: SpeedProfile
    X_BP: np.ndarray
    vertices: np.ndarray
    info: dict
    margin: float
    surface: object

    @property
    def length(self) -> float:
        """The path proper's length on the surface (m)."""
        return float(self.s[-1] - self.path_start)

    @property
    def travel(self) -> float:
        """The run from the start point onto the path (m)."""
        return float(self.path_start)

    @property
    def t_path_start(self) -> float:
        """Seconds after engagement at which the path proper starts."""
        return self.profile.time_at(self.path_start)

    @property
    def t_path_end(self) -> float:
        """Seconds after engagement at which the reference stops at the path's end."""
        return self.profile.duration

    @property
    def path_time(self) -> float:
        """The path proper's time (s), its end's slowing down included."""
        return self.t_path_end - self.t_path_start

    def completed_fraction(self, tau: float) -> float:
        """How much of the path proper the reference has covered tau s after engagement."""
        if self.length <= 0:
            return 1.0
        done = self.profile.arc_length(tau) - self.path_start
        return float(min(1.0, max(0.0, done / self.length)))

    def points_in_base(self) -> np.ndarray:
        R, p = self.X_BP[:3, :3], self.X_BP[:3, 3]
        return self.points @ R.T + p

    def trajectory(self) -> ReferenceTrajectory:
        """What the controller's ReferencePath follows: the points' base-frame x, y."""
        return ReferenceTrajectory(s=self.s.copy(), xy=self.points_in_base()[:, :2].copy(),
                                   speed=self.profile.speed, ramp=self.profile.ramp,
                                   path_start=self.path_start)

    def describe(self) -> str:
        """What the planner made, in words ("13 passes 28.3 mm apart")."""
        info = self.info
        if "passes" in info:
            return f"{info['passes']} passes {info['spacing_m'] * 1e3:.1f} mm apart"
        if "turns" in info:
            return f"{info['turns']:.1f} turns"
        if "loops" in info:
            return f"{info['loops']} loop{'s' if info['loops'] > 1 else ''}"
        return f"{info.get('waypoints', 0)} waypoints"

    def summary(self) -> dict:
        """The plan in numbers (path.json; `drake-polish run --plan-only` prints it)."""
        return {"shape": self.shape, "path_length_m": self.length,
                "path_time_s": self.path_time, "travel_m": self.travel,
                "t_path_start_s": self.t_path_start, "t_path_end_s": self.t_path_end,
                "speed_m_per_s": self.profile.speed, "margin_m": self.margin,
                **{k: v for k, v in self.info.items() if k != "margin_bounds"}}


def plan_path(reference: ReferencePathConfig, station, prepared_station) -> PlannedPath:
    """The planned path of `reference` on the station's part (ConfigError, keys relative to
    the reference, for a path that cannot be: no area, a spacing too large, a file that
    cannot serve); check_on_part and check_reach check it then. station: the
    StationConfig; prepared_station: its PreparedStation (q_initial, surface, rest
    height)."""
    surface = prepared_station.surface or FlatSurface(station.plate_support.half_size)
    X_BP = surface_at_start(station.plate_support, prepared_station.rest_height)
    if X_BP is None:
        raise ConfigError("needs the part at rest at t = 0 (the first keyframe lifts a "
                          "corner): the path is laid on the part where it lies then",
                          key="shape", value=reference.shape)
    X_BP = X_BP.GetAsMatrix4()
    R, p = X_BP[:3, :3], X_BP[:3, 3]
    start_P = R.T @ (tcp_pose(prepared_station.q_initial).translation() - p)
    start_xy = surface.clamp(start_P[0], start_P[1])
    layout = _layout(reference, surface, start_xy)
    points = lifted(layout.points, surface)
    s = arc_length(points)
    profile = SpeedProfile(float(s[-1]), reference.speed, reference.lead_in)
    return PlannedPath(reference.shape, points, s, float(s[layout.path_start]), profile, X_BP,
                       layout.vertices, layout.info, reference.margin, surface)


def _layout(reference: ReferencePathConfig, surface, start_xy) -> Layout:
    if reference.shape == "raster":
        return raster(surface, reference.spacing, reference.angle_deg, reference.margin,
                      start_xy)
    if reference.shape == "spiral":
        return spiral(surface, reference.spacing, reference.margin, start_xy)
    if reference.shape == "boundary":
        return boundary(surface, reference.spacing, reference.margin, int(reference.loops),
                        start_xy)
    return waypoints(surface, reference.file, start_xy, reference.speed)


def check_on_part(plan: PlannedPath, step: float = 0.005):
    """A user's mesh under every point of the path (every `step` m): ConfigError (key
    file) naming the first point over a hole or past its edge."""
    covers = getattr(plan.surface, "covers", None)
    if covers is None:
        return
    for i in np.searchsorted(plan.s, np.arange(0.0, plan.s[-1], step)):
        x, y, _ = plan.points[min(i, len(plan.s) - 1)]
        if not covers(x, y):
            raise ConfigError(f"the part's surface is open (no face) under the path at "
                              f"({x:.3f}, {y:.3f}) m in the part frame, {plan.s[i]:.2f} m "
                              f"along it: close the mesh there or keep the path off it "
                              f"(reference.margin)", key="file", value=None)


def reach_samples(plan: PlannedPath) -> List[int]:
    """The indices of the points the reach check solves for: every REACH_SAMPLE of arc
    length, the corners (where a path is farthest out), and the end."""
    indices = set(np.searchsorted(plan.s, np.arange(0.0, plan.s[-1], REACH_SAMPLE)).tolist())
    for vertex in plan.vertices:
        indices.add(int(np.argmin(np.linalg.norm(plan.points[:, :2] - vertex, axis=1))))
    indices.add(len(plan.s) - 1)
    return sorted(i for i in indices if i < len(plan.s))


def check_reach(plan: PlannedPath, q_initial, reference: ReferencePathConfig):
    """Every sampled point of the path reachable with the tool perpendicular to the surface
    there (the start's inverse kinematics, within the joint limits, each from the last
    solution); ConfigError naming the first point that is not."""
    R, p = plan.X_BP[:3, :3], plan.X_BP[:3, 3]
    q = list(q_initial)
    samples = reach_samples(plan)
    for count, i in enumerate(samples, start=1):
        x, y, z = plan.points[i]
        n_P = np.array(plan.surface.normal(*plan.surface.clamp(x, y)))
        target, axis = R @ plan.points[i] + p, -(R @ n_P)
        # From the last solution, then (a local solver can stall on the way) from the
        # start's joint angles: a point is unreachable only if neither finds one.
        solution = solve_tool_pose(q, target, axis)
        if solution is None:
            solution = solve_tool_pose(q_initial, target, axis)
        if solution is None:
            key = "file" if reference.shape == "waypoints" else "margin"
            raise ConfigError(
                f"the path leaves the arm's reach at ({x:.3f}, {y:.3f}) m in the part frame, "
                f"{plan.s[i]:.2f} m along it (point {count} of {len(samples)} checked): no "
                f"joint angles within the limits hold the tool perpendicular there",
                key=key, value=getattr(reference, key))
        q = solution


def target_region(plan: PlannedPath, tool_side: float):
    """The part frame x, y rectangle a path is meant to cover: the part inside the margin
    less half the tool's width (the face reaches that far past the tool's centre), or the
    whole part for margins within half the width; a waypoints path: the whole part."""
    if plan.shape == "waypoints":
        return tuple(plan.surface.bounds)
    inset = plan.margin - 0.5 * tool_side
    return tuple(plan.surface.bounds) if inset <= 0 else margin_bounds(plan.surface, inset)


def target_hole(plan: PlannedPath, tool_side: float) -> Optional[tuple]:
    """The rectangle inside a boundary path's loops that its target region leaves out (the
    innermost loop's rectangle less half the tool's width), None for the other shapes."""
    if plan.shape != "boundary":
        return None
    loops = int(plan.info.get("loops", 1))
    spacing = float(plan.info.get("spacing_m", 0.0))
    return margin_bounds(plan.surface, plan.margin + (loops - 1) * spacing + 0.5 * tool_side)


def in_target(plan: PlannedPath, X: np.ndarray, Y: np.ndarray, tool_side: float) -> np.ndarray:
    """Which points (part frame x, y arrays) lie in the path's target region: the rectangle
    of target_region, less a boundary path's inner rectangle (its loops treat a band)."""
    x0, x1, y0, y1 = target_region(plan, tool_side)
    mask = (X >= x0) & (X <= x1) & (Y >= y0) & (Y <= y1)
    hole = target_hole(plan, tool_side)
    if hole is not None and hole[0] < hole[1] and hole[2] < hole[3]:
        mask &= ~((X > hole[0]) & (X < hole[1]) & (Y > hole[2]) & (Y < hole[3]))
    return mask


def margin_rectangle(plan: PlannedPath) -> Optional[tuple]:
    """The margin's rectangle (where the tool's centre stays), None for waypoints."""
    if plan.shape == "waypoints":
        return None
    return margin_bounds(plan.surface, plan.margin)


__all__ = ["PlannedPath", "check_on_part", "check_reach", "in_target", "margin_rectangle",
           "plan_path", "reach_samples", "target_hole", "target_region"]

