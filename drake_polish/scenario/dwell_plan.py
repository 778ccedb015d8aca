"""A scenario's dwell plan (process.plan): the profile along its planned path whose
predicted removal matches process.target (drake_polish.core.dwell's model and solve).

The model is the removal map's own grid (the part's footprint at process.grid), the
region its figures are taken over, the tool's face (43 mm square, turned by the path's
yaw) of uniform pressure, the path's points at half a cell, the profile's knots every
knot_spacing, and Preston's k_p. The closed loop (drake_polish.runs.dwell) hands back
what the simulated maps missed: the next plan aims at the target less it.
"""

import dataclasses
from pathlib import Path
from typing import Optional

import numpy as np

from drake_polish.cell import TOOL_FACE_SIDE
from drake_polish.core import dwell
from drake_polish.errors import ConfigError
from drake_polish.systems.reference import ReferenceTrajectory
from drake_polish.systems.removal import RemovalGrid, removal_grid


@dataclasses.dataclass
class DwellPlan:
    """A solved profile and what it predicts.

    Attributes:
        lever: "force", "feed" or "both".
        knots (m): arc lengths along the whole path (engagement to end).
        force (N): the press at the knots (the scenario's constant where not the lever).
        feed (m/s): the feed at the knots (the path's speed where not the lever).
        target, predicted (m, [ny, nx]): the depth wanted (the uniform layer the plan
            adds included) and the model's, on the removal map's cells.
        region: the cells the match is over ([ny, nx] bool).
        x_m, y_m: the cells' centres (part frame).
        piston (m): the uniform layer added to a map's target (0 for a uniform depth).
        regularization (-): the smoothing used; rate_limited: whether the slew limit acted.
        nominal_force (N), nominal_speed (m/s): the scenario's.
    """
    lever: str
    knots: np.ndarray
    force: np.ndarray
    feed: np.ndarray
    target: np.ndarray
    predicted: np.ndarray
    region: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    piston: float
    regularization: float
    rate_limited: bool
    nominal_force: float
    nominal_speed: float
    status: str = ""

    def apply(self, trajectory: ReferenceTrajectory) -> ReferenceTrajectory:
        """The trajectory with this profile along it (the force always, the feed where it
        varies)."""
        feed = None if self.lever == "force" else self.feed.copy()
        return dataclasses.replace(trajectory, profile_s=self.knots.copy(),
                                   force=self.force.copy(), feed=feed)


def map_grid(scenario, surface) -> RemovalGrid:
    """The removal map's cells (as the diagram's RemovalAccumulator has them)."""
    half = scenario.station.plate_support.half_size
    bounds = surface.bounds if surface is not None else (-half, half, -half, half)
    return removal_grid(bounds, scenario.process.grid, surface)


def plan_region(process, path, surface, x_m, y_m) -> np.ndarray:
    """The cells the removal's figures are taken over ([ny, nx] bool), as a run's removal
    map has them (drake_polish.runs.removal_report.region_of): process.region_margin from
    the part's edge, else the planned path's target region."""
    from drake_polish.toolpath.plan import in_target
    from drake_polish.toolpath.planners import margin_bounds
    X, Y = np.meshgrid(x_m, y_m)
    if process.region_margin is not None:
        from drake_polish.toolpath.geometry import FlatSurface
        cell = float(x_m[1] - x_m[0]) if len(x_m) > 1 else 0.0
        surface = surface or FlatSurface(0.5 * len(x_m) * cell)
        x0, x1, y0, y1 = margin_bounds(surface, process.region_margin)
        return (X >= x0) & (X <= x1) & (Y >= y0) & (Y <= y1)
    return in_target(path, X, Y, TOOL_FACE_SIDE)


def read_target_map(path: str, x_m: np.ndarray, y_m: np.ndarray, region: np.ndarray,
                    key: str = "process.target.map") -> np.ndarray:
    """A depth map file (TargetConfig.map) on the grid's cells (m, [ny, nx]): linear
    between its points; ConfigError where it cannot serve."""
    from scipy.interpolate import RegularGridInterpolator
    file = Path(path)
    if not file.is_file():
        raise ConfigError("no such file", key=key, value=path)
    try:
        if file.suffix.lower() == ".npz":
            with np.load(file) as data:
                depth, xs, ys = (np.asarray(data[k], float) for k in ("depth_m", "x_m", "y_m"))
        else:
            rows = np.genfromtxt(file, delimiter=",", skip_header=_header_lines(file))
            xs, ys = np.unique(rows[:, 0]), np.unique(rows[:, 1])
            depth = np.full((len(ys), len(xs)), np.nan)
            depth[np.searchsorted(ys, rows[:, 1]), np.searchsorted(xs, rows[:, 0])] = rows[:, 2]
    except (KeyError, ValueError, IndexError, OSError) as e:
        raise ConfigError(f"cannot be read as a depth map ({type(e).__name__}: {e}; an .npz "
                          f"needs depth_m, x_m, y_m, a .csv columns x_m, y_m, depth_m)",
                          key=key, value=path) from e
    if depth.shape != (len(ys), len(xs)) or len(xs) < 2 or len(ys) < 2 \
            or not np.all(np.isfinite(depth)):
        raise ConfigError(f"is not a full grid of finite depths (depth_m {depth.shape} "
                          f"against x_m {len(xs)}, y_m {len(ys)})", key=key, value=path)
    X, Y = np.meshgrid(x_m, y_m)
    inside = (X >= xs[0]) & (X <= xs[-1]) & (Y >= ys[0]) & (Y <= ys[-1])
    if not np.all(inside[region]):
        raise ConfigError(f"covers x {xs[0]:g}..{xs[-1]:g} m, y {ys[0]:g}..{ys[-1]:g} m, "
                          f"not the whole removal region", key=key, value=path)
    if np.any(depth < 0):
        raise ConfigError(f"has depths below 0 (least {depth.min():.3g} m): a depth to "
                          f"remove is >= 0", key=key, value=path)
    interpolate = RegularGridInterpolator((ys, xs), depth, bounds_error=False, fill_value=0.0)
    return interpolate(np.column_stack([Y.ravel(), X.ravel()])).reshape(X.shape)


def _header_lines(file: Path) -> int:
    first = file.read_text().splitlines()[:1]
    try:
        [float(v) for v in first[0].split(",")] if first else None
        return 0
    except ValueError:
        return 1


def target_depth(process, x_m, y_m, region) -> np.ndarray:
    """The target on the cells (m, [ny, nx])."""
    target = process.target
    if target.depth_um is not None:
        return np.full((len(y_m), len(x_m)), target.depth_um * 1e-6)
    return read_target_map(target.map, x_m, y_m, region)


def _model(scenario, path, grid: RemovalGrid, lever: str, knots: np.ndarray):
    """A [cells, knots]: the depth per unit of the lever's profile at the knots."""
    process = scenario.process
    motion = process.tool_motion
    footprint = dwell.pad_footprint(TOOL_FACE_SIDE, grid.cell, path.yaw, motion.kind,
                                    motion.rpm, motion.eccentricity)
    cells = dwell.MapGrid(grid.x0, grid.y0, grid.cell, grid.nx, grid.ny, grid.surface_area)
    s, points, weights = dwell.resample_path(path.s, path.points[:, :2], 0.5 * grid.cell)
    G = dwell.influence_matrix(footprint, cells, points, weights)
    A = (G @ dwell.hat_basis(s, knots)).tocsr() * process.preston_coefficient
    if lever == "force":
        return A
    # A moving pad: per second at its own speed; the dwell per metre, at the force.
    scale = footprint.mean_speed * (abs(scenario.controller.level1.fz_ref)
                                    if lever == "feed" else 1.0)
    return A * scale


def plan_dwell(scenario, path, surface, correction: Optional[np.ndarray] = None,
               region: Optional[np.ndarray] = None) -> DwellPlan:
    """The profile along `path` (a PlannedPath) for scenario.process.target.

    correction (m, [ny, nx]): what to aim off by (runs.dwell: the last iteration's model
    error, simulated less predicted, times the plan's gain): the plan solves for
    target − correction.
    region: the cells to match over (default: the removal's region, as the run's figures).
    """
    process, plan = scenario.process, scenario.process.plan
    grid = map_grid(scenario, surface)
    x_m, y_m = grid.x_m, grid.y_m
    if region is None:
        region = plan_region(process, path, surface, x_m, y_m)
    lever = plan.lever_for(process.tool_motion.kind)
    force0, speed0 = abs(scenario.controller.level1.fz_ref), scenario.reference.speed
    knots = dwell.knots_along(float(path.s[-1]), plan.knot_spacing)
    A = _model(scenario, path, grid, lever, knots)
    target = target_depth(process, x_m, y_m, region)
    aim = target - (0.0 if correction is None else correction)
    rows = np.flatnonzero(region.ravel())
    fmin, fmax = plan.force_bounds(scenario.controller.level1.fz_ref)
    vmin, vmax = plan.speed_bounds(speed0)
    step = np.diff(knots)
    if lever == "force":
        lo, hi, u0 = fmin, fmax, force0
        max_step = lambda u: plan.force.rate_max * step / speed0  # noqa: E731
    elif lever == "feed":
        lo, hi, u0 = 1.0 / vmax, 1.0 / vmin, 1.0 / speed0
        max_step = lambda u: plan.accel_max * step * np.minimum(u[:-1], u[1:]) ** 3  # noqa
    else:
        lo, hi, u0 = fmin / vmax, fmax / vmin, force0 / speed0
        max_step = lambda u: np.full(len(step), np.inf)  # noqa: E731 (limited when split)
    fixed = {0: u0, len(knots) - 1: u0}
    solution = dwell.solve_profile(A[rows], aim.ravel()[rows], lo, hi, u0,
                                   plan.regularization, max_step, fixed,
                                   free_piston=process.target.map is not None)
    force, feed = _split(lever, solution.u, force0, speed0, (fmin, fmax), (vmin, vmax),
                         plan, step)
    u = {"force": force, "feed": 1.0 / feed, "both": force / feed}[lever]
    predicted = (A @ u).reshape(grid.ny, grid.nx)
    return DwellPlan(lever, knots, force, feed, target + solution.piston, predicted, region,
                     x_m, y_m, solution.piston, solution.regularization,
                     solution.rate_limited, force0, speed0, solution.status)


def _split(lever, u, force0, speed0, force_bounds, speed_bounds, plan, step):
    """(force, feed) at the knots from the lever's solved profile."""
    ones = np.ones(len(u))
    if lever == "force":
        return u, speed0 * ones
    if lever == "feed":
        return force0 * ones, 1.0 / u
    force, tau = dwell.split_both(u, force0, 1.0 / speed0, force_bounds,
                                  (1.0 / speed_bounds[1], 1.0 / speed_bounds[0]))
    ends = (0, len(u) - 1)
    force[list(ends)], tau[list(ends)] = force0, 1.0 / speed0
    # dF/dt = dF/ds · v: held at the fastest feed the plan may take (the feed is not
    # known until the dwell is split).
    force = dwell.limit_slope(force, plan.force.rate_max * step / speed_bounds[1],
                              *force_bounds, ends)
    tau_lo, tau_hi = 1.0 / speed_bounds[1], 1.0 / speed_bounds[0]
    for _ in range(20):
        tau = dwell.limit_slope(tau, plan.accel_max * step * np.minimum(tau[:-1], tau[1:]) ** 3,
                                tau_lo, tau_hi, ends)
    return force, 1.0 / tau


def plan_figures(plan: DwellPlan) -> dict:
    """What the plan predicts over its region, and its profile's ranges."""
    figures = dwell.residual_figures(plan.predicted, plan.target, plan.region)
    return {"lever": plan.lever, "force_min_N": float(plan.force.min()),
            "force_max_N": float(plan.force.max()), "feed_min_mm_s": float(plan.feed.min()) * 1e3,
            "feed_max_mm_s": float(plan.feed.max()) * 1e3,
            "piston_um": plan.piston * 1e6, "regularization": plan.regularization,
            "rate_limited": plan.rate_limited,
            **{f"predicted_{k}": v for k, v in figures.items()}}


def plan_rates(plan: DwellPlan) -> dict:
    """The profile's largest rates: dF/dt (N/s) and the feed's v·dv/ds (m/s²), between
    knots at the planned feed."""
    ds = np.diff(plan.knots)
    v = 0.5 * (plan.feed[1:] + plan.feed[:-1])
    return {"force_rate_max_N_s": float(np.max(np.abs(np.diff(plan.force)) / ds * v)),
            "accel_max_m_s2": float(np.max(np.abs(np.diff(plan.feed)) / ds * v))}


__all__ = ["DwellPlan", "map_grid", "plan_dwell", "plan_region", "plan_figures", "plan_rates",
           "read_target_map", "target_depth"]
