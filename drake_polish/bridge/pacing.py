"""Pacing to absolute deadlines: iteration k is due at start + k·period (wall clock).

One loop, no thread (DrakeLcm.HandleSubscriptions holds Python's interpreter lock; a thread
blocked in it starves the others): wait for the deadline, do the iteration's work, and
wait again. A late iteration does not move the deadlines that follow (they are absolute):
the loop runs late iterations back to back until it has caught up, and every one is
measured (Lateness).
"""

import os
import time

from drake_polish.bridge.stats import Lateness

# The loops' scheduling: a real-time class where the process may have one (as robot
# drivers run theirs), else a higher share of the time-sharing class, else as it is.
REALTIME_PRIORITY = 10

# The last part of a wait is spun instead of slept: time.sleep wakes up to ~0.1 ms late.
_SPIN = 2e-4


def sleep_until(deadline: float, clock=time.monotonic):
    """Returns at `deadline` (of `clock`) or just after it."""
    while True:
        remaining = deadline - clock()
        if remaining <= 0:
            return
        if remaining > _SPIN:
            time.sleep(remaining - _SPIN)


class Pacer:
    """Deadlines start + k·period; wait() returns each iteration's lateness (s).

    tolerance: an iteration that starts more than this after its deadline is late
    (Lateness counts the runs of them)."""

    def __init__(self, start: float, period: float, tolerance: float, clock=time.monotonic):
        self.start = start
        self.period = period
        self.clock = clock
        self.k = 0
        self.lateness = Lateness(period, tolerance)

    @property
    def deadline(self) -> float:
        return self.start + self.k * self.period

    def wait(self) -> float:
        """Sleeps to iteration k's deadline; returns how late it started (s, >= 0)."""
        sleep_until(self.deadline, self.clock)
        late = max(0.0, self.clock() - self.deadline)
        self.lateness.add(late)
        return late

    def next(self):
        self.k += 1


def raise_priority(realtime: bool = True) -> str:
    """Asks the scheduler to run this process's loop first: SCHED_FIFO at a low real-time
    priority (the kernel still leaves 5 % of each CPU to the others), else nice -10; says
    what it got. A busy machine otherwise delays a wake-up by tens of milliseconds.

    realtime False: nice -10 only. The station simulates: when it falls behind the wall
    clock it runs its late steps back to back, which at a real-time priority would take a
    core from everything else on the machine; the controller's tick is short."""
    if realtime:
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(REALTIME_PRIORITY))
            return f"SCHED_FIFO priority {REALTIME_PRIORITY}"
        except (AttributeError, OSError):
            pass
    try:
        os.nice(-10)
        return "nice -10"
    except OSError:
        return f"unchanged (nice {os.nice(0)}): no privilege to raise it"
