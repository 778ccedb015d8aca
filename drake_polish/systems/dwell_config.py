"""The removal's target and the dwell plan that aims at it (a scenario's process.target
and process.plan): their keys and each one's own checks (the rules between them and the
rest of the scenario are drake_polish.scenario.polishing's)."""

import dataclasses
import math
from typing import Optional

from drake_polish.core.dwell import LEVERS
from drake_polish.errors import ConfigError, prefixed, require

PLAN_KINDS = ("dwell",)
TARGET_MAP_SUFFIXES = (".npz", ".csv")


@dataclasses.dataclass
class TargetConfig:
    """The removal wanted (process.target): a uniform depth over the region, or a map.

    Attributes:
        depth_um (µm): a uniform depth over the removal's region.
        map: a depth map to remove, in the part frame: an .npz with depth_m [ny, nx], x_m
            [nx] and y_m [ny] (m, cell centres), or a .csv with columns x_m, y_m, depth_m
            (m; one row a grid point, a header line allowed); for example a measured form
            error. A relative name is taken from the scenario file's folder. The plan may
            remove a uniform layer more (a form is corrected up to a constant).
    """
    depth_um: Optional[float] = None
    map: Optional[str] = None

    def validate(self):
        if (self.depth_um is None) == (self.map is None):
            raise ConfigError("needs one of depth_um (a uniform depth, µm) and map (a depth "
                              "map file)", key="depth_um", value=self.depth_um)
        if self.depth_um is not None:
            require(0 < self.depth_um < math.inf, "depth_um", self.depth_um,
                    "must be a finite number > 0 µm")
        else:
            require(str(self.map).lower().endswith(TARGET_MAP_SUFFIXES), "map", self.map,
                    "is not an .npz or a .csv depth map")
        return self


@dataclasses.dataclass
class ForceBoundsConfig:
    """The press a dwell plan may ask along the path (process.plan.force).

    Attributes:
        min (N): the least press (> 0: the contact is kept); None: a third of
            |controller.level1.fz_ref|.
        max (N): the largest; None: five thirds of |controller.level1.fz_ref|.
        rate_max (N/s): how fast the press may change (the force loop follows a varying
            reference within its bandwidth, 1/Kc).
    """
    min: Optional[float] = None
    max: Optional[float] = None
    rate_max: float = 10.0


@dataclasses.dataclass
class SpeedBoundsConfig:
    """The feed a dwell plan may ask along the path (process.plan.speed).

    Attributes:
        min (m/s): the least feed; None: half reference.speed.
        max (m/s): the largest; None: twice reference.speed.
    """
    min: Optional[float] = None
    max: Optional[float] = None


@dataclasses.dataclass
class DwellPlanConfig:
    """A profile along the path solved so that the removal matches process.target
    (process.plan; docs/removal.md).

    Attributes:
        kind: "dwell".
        lever: what the plan varies along the path: "force" (Fz,ref; any tool motion),
            "feed" (the feed, at the scenario's force: only with a rotary or orbital
            process.tool_motion, whose own motion slides the pad) or "both"; None: force
            for a pad that only translates, feed for a rotary or orbital one.
        iterations (-): how many plans `drake-polish run` simulates, each corrected from
            the removal the previous ones left (each iteration's run folder kept).
        force: the press's bounds and rate (ForceBoundsConfig).
        speed: the feed's bounds (SpeedBoundsConfig).
        accel_max (m/s²): the feed's largest change along the path, v·dv/ds.
        regularization (-): the smoothing's weight against the match (a second difference
            over the knots, relative to the removal's own weight); raised where the rates
            need it.
        knot_spacing (m): the profile's knots along the path, linear between them.
        gain (-): the share of the last iteration's model error (simulated less
            predicted, over the region) the next plan aims off by.
    """
    kind: str = "dwell"
    lever: Optional[str] = None
    iterations: int = 3
    force: ForceBoundsConfig = dataclasses.field(default_factory=ForceBoundsConfig)
    speed: SpeedBoundsConfig = dataclasses.field(default_factory=SpeedBoundsConfig)
    accel_max: float = 0.05
    regularization: float = 0.001
    knot_spacing: float = 0.005
    gain: float = 1.0

    def validate(self):
        require(self.kind in PLAN_KINDS, "kind", self.kind,
                f"is not a plan (choose one of {', '.join(PLAN_KINDS)})")
        if self.lever is not None:
            require(self.lever in LEVERS, "lever", self.lever,
                    f"is not a lever (choose one of {', '.join(LEVERS)})")
        require(int(self.iterations) == self.iterations and 1 <= self.iterations <= 20,
                "iterations", self.iterations, "must be a whole number in [1, 20]")
        with prefixed("force"):
            for name in ("min", "max"):
                value = getattr(self.force, name)
                if value is not None:
                    require(0 < value < math.inf, name, value, "must be a finite number > 0 N")
            require(0 < self.force.rate_max < math.inf, "rate_max", self.force.rate_max,
                    "must be a finite number > 0 N/s")
        with prefixed("speed"):
            for name in ("min", "max"):
                value = getattr(self.speed, name)
                if value is not None:
                    require(0 < value < math.inf, name, value,
                            "must be a finite number > 0 m/s")
        for name, unit in (("accel_max", "m/s²"), ("knot_spacing", "m")):
            require(0 < getattr(self, name) < math.inf, name, getattr(self, name),
                    f"must be a finite number > 0 {unit}")
        require(0 <= self.regularization < math.inf, "regularization", self.regularization,
                "must be a finite number >= 0")
        require(0 < self.gain <= 1, "gain", self.gain, "must lie in (0, 1]")
        return self

    def lever_for(self, tool_motion: str) -> str:
        """The lever in use: the key's, or the tool motion's default."""
        if self.lever is not None:
            return self.lever
        return "force" if tool_motion == "none" else "feed"

    def force_bounds(self, fz_ref: float):
        """(min, max) press (N) for a scenario's Fz,ref."""
        nominal = abs(fz_ref)
        return (nominal / 3.0 if self.force.min is None else self.force.min,
                nominal * 5.0 / 3.0 if self.force.max is None else self.force.max)

    def speed_bounds(self, speed: float):
        """(min, max) feed (m/s) for a path's speed."""
        return (speed / 2.0 if self.speed.min is None else self.speed.min,
                speed * 2.0 if self.speed.max is None else self.speed.max)
