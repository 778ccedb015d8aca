"""A path's clock at a feed that varies along it (numpy only): the dwell planner's feed.

The feed v(s) is linear in arc length between knots. The path is timed on a virtual arc
length σ(s) = ∫ V/v(s) ds at the nominal speed V, with core.path_timing.SpeedProfile's
smooth rise and fall: σ advances at V between the ramps, so s advances at v(s) (ds/dt =
σ̇·v/V), and the rise from rest and the stop at the end are the nominal path's, scaled by
the feed there. With v linear between knots, s(σ) is exact within a segment:
v(s) = v_k·exp(b·(σ − σ_k)/V), b = dv/ds, so the speed is continuous and the tangential
acceleration v·dv/ds is bounded (by the planner's accel_max).
"""

import dataclasses
import math

import numpy as np

from drake_polish.core.path_timing import SpeedProfile

# The step of the central difference that speed_at takes (s).
_DT = 1e-4


@dataclasses.dataclass(frozen=True)
class FeedProfile:
    """s(t) of a path of `length` (m) at the feed `feed` (m/s) at arc lengths `knots`
    (m, from 0 to length), the ramps of `ramp` (s) at the nominal `speed` (m/s)."""
    length: float
    speed: float
    ramp: float
    knots: np.ndarray
    feed: np.ndarray

    def __post_init__(self):
        v, s = np.asarray(self.feed, float), np.asarray(self.knots, float)
        if np.any(v <= 0) or np.any(np.diff(s) <= 0):
            raise ValueError("a feed profile needs feeds > 0 at rising knots")
        dv, ds = np.diff(v), np.diff(s)
        slope = dv / ds
        flat = np.abs(dv) <= 1e-12 * v[:-1]
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(flat, self.speed * ds / v[:-1],
                            self.speed / np.where(flat, 1.0, slope) * np.log(v[1:] / v[:-1]))
        object.__setattr__(self, "_sigma", np.concatenate([[0.0], np.cumsum(step)]))
        object.__setattr__(self, "_slope", np.where(flat, 0.0, slope))
        object.__setattr__(self, "_base", SpeedProfile(float(self._sigma[-1]) + max(
            0.0, self.length - float(s[-1])) * self.speed / float(v[-1]), self.speed,
            self.ramp))

    @property
    def top_speed(self) -> float:
        return self._base.top_speed

    @property
    def duration(self) -> float:
        return self._base.duration

    def sigma_of_s(self, s: float) -> float:
        """The virtual arc length at s (m)."""
        knots, v = self.knots, self.feed
        s = min(max(float(s), 0.0), self.length)
        if s >= knots[-1]:
            return float(self._sigma[-1] + (s - knots[-1]) * self.speed / v[-1])
        k = int(np.clip(np.searchsorted(knots, s, side="right") - 1, 0, len(knots) - 2))
        b, d = self._slope[k], s - knots[k]
        if b == 0.0:
            return float(self._sigma[k] + self.speed * d / v[k])
        return float(self._sigma[k] + self.speed / b * math.log((v[k] + b * d) / v[k]))

    def s_of_sigma(self, sigma: float) -> float:
        """The arc length (m) at the virtual arc length sigma."""
        knots, v, S = self.knots, self.feed, self._sigma
        if sigma >= S[-1]:
            return float(min(self.length, knots[-1] + (sigma - S[-1]) * v[-1] / self.speed))
        k = int(np.clip(np.searchsorted(S, sigma, side="right") - 1, 0, len(S) - 2))
        b, d = self._slope[k], max(sigma - S[k], 0.0)
        if b == 0.0:
            return float(knots[k] + v[k] * d / self.speed)
        return float(knots[k] + v[k] / b * math.expm1(b * d / self.speed))

    def arc_length(self, t: float) -> float:
        """The distance along the path (m) t seconds after it starts (held beyond)."""
        return self.s_of_sigma(self._base.arc_length(t))

    def time_at(self, s: float) -> float:
        """The time (s) at which the reference reaches arc length s (m)."""
        return self._base.time_at(self.sigma_of_s(s))

    def speed_at(self, t: float) -> float:
        """ds/dt (m/s) at t (a central difference)."""
        a, b = max(t - _DT, 0.0), t + _DT
        return (self.arc_length(b) - self.arc_length(a)) / (b - a)

    def feed_at(self, s: float) -> float:
        """The planned feed v(s) (m/s)."""
        return float(np.interp(s, self.knots, self.feed))
