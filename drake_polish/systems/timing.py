"""TickTimer: wall time spent in the controller's Python systems, per control tick.

The runner installs a timer around a simulation (`with timer.installed(): ...`); the
controller's callbacks, decorated with `timed`, report to the installed timer, and cost one
attribute read when none is installed. No system takes a timer as an argument.
"""

import contextlib
import time

import numpy as np

_installed = None  # the TickTimer callbacks report to, while a `with timer.installed()` runs


class TickTimer:
    """Accumulates the wall time of every control system's calculations per control tick.

    Each outermost timed callback adds its duration to the tick its context time falls in
    (round(t / period)); a callback that runs inside another (one system's calc pulling
    another's output) is part of the outer one's duration and is not counted again.
    `tick_durations_us()` returns the per-tick totals: the cost of one control update of
    all control systems together, including the framework's work between them.
    """

    def __init__(self, period: float):
        self.period = period
        self._inverse_period = 1.0 / period
        self._ticks = {}
        self.depth = 0

    def add(self, t: float, seconds: float):
        k = int(t * self._inverse_period + 0.5)  # round(t / period) for t >= 0
        ticks = self._ticks
        ticks[k] = ticks.get(k, 0.0) + seconds

    def tick_durations_us(self) -> np.ndarray:
        return np.array([self._ticks[k] for k in sorted(self._ticks)]) * 1e6

    def median_us(self) -> float:
        durations = self.tick_durations_us()
        return float(np.median(durations)) if durations.size else float("nan")

    @contextlib.contextmanager
    def installed(self):
        """Makes this the timer that `timed` callbacks report to, for the `with` block."""
        global _installed
        previous, _installed = _installed, self
        try:
            yield self
        finally:
            _installed = previous


def timed(method):
    """Decorates a LeafSystem callback (self, context, ...) to report to the installed timer."""
    def wrapper(self, context, *args):
        timer = _installed
        if timer is None or timer.depth > 0:
            return method(self, context, *args)
        timer.depth += 1
        start = time.perf_counter()
        try:
            return method(self, context, *args)
        finally:
            timer.depth -= 1
            timer.add(context.get_time(), time.perf_counter() - start)
    wrapper.__name__ = method.__name__
    wrapper.__doc__ = method.__doc__
    return wrapper
