"""A tool path's clock: how far along it (arc length) the reference is, t seconds after it
starts, at a constant speed reached and left smoothly (numpy only).

The speed rises from 0 to `speed` over `ramp` seconds as a smoothstep of time
(v = V·(3u² - 2u³), u = t/ramp: continuous in position, velocity and acceleration), stays
there, and falls the same way to stop at the path's end, where the reference holds. A path
too short for two ramps at that speed keeps the ramps' shape at a lower top speed.
"""

import dataclasses

import numpy as np


@dataclasses.dataclass(frozen=True)
class SpeedProfile:
    """s(t) of a path of `length` (m) at `speed` (m/s) with ramps of `ramp` (s)."""
    length: float
    speed: float
    ramp: float

    @property
    def top_speed(self) -> float:
        """The speed reached (m/s): `speed`, or less on a path shorter than speed·ramp."""
        if self.ramp <= 0:
            return self.speed
        return min(self.speed, self.length / self.ramp)

    @property
    def duration(self) -> float:
        """Seconds from the start to the stop at the end (s)."""
        v = self.top_speed
        if v <= 0:
            return 0.0
        return self.length / v + self.ramp

    def arc_length(self, t: float) -> float:
        """The distance along the path (m) t seconds after it starts (held beyond)."""
        v, T, L = self.top_speed, self.ramp, self.length
        if t <= 0 or v <= 0:
            return 0.0
        end = self.duration
        if t >= end:
            return L
        if T <= 0:
            return v * t
        if t < T:
            return v * T * _ramp_integral(t / T)
        if t > end - T:
            return L - v * T * _ramp_integral((end - t) / T)
        return v * T * 0.5 + v * (t - T)

    def time_at(self, s: float) -> float:
        """The time (s) at which the reference reaches arc length s (m), by bisection."""
        lo, hi = 0.0, self.duration
        s = min(max(s, 0.0), self.length)
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if self.arc_length(mid) < s else (lo, mid)
        return hi


def _ramp_integral(u: float) -> float:
    """∫₀ᵘ (3x² - 2x³) dx: the distance covered over a ramp, in units of V·T."""
    return u ** 3 - 0.5 * u ** 4


def interpolate_along(s_samples: np.ndarray, values: np.ndarray, s: float) -> np.ndarray:
    """values (N x k) at arc length s, linear between the samples s_samples (N, rising)."""
    i = int(np.searchsorted(s_samples, s, side="right"))
    if i <= 0:
        return values[0].copy()
    if i >= len(s_samples):
        return values[-1].copy()
    w = (s - s_samples[i - 1]) / (s_samples[i] - s_samples[i - 1])
    return (1 - w) * values[i - 1] + w * values[i]
