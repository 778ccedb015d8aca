"""The support's pose over time: keyframes, interpolated, and the frame they place."""

import bisect
from typing import List

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from drake_polish.systems.plate_support.config import SupportKeyframe


def support_in_rest(offset, rpy, pivot) -> RigidTransform:
    """X_rest_S: the support frame moved by `offset` (m) and turned by roll-pitch-yaw `rpy`
    (rad) about `pivot` (m), all in the rest frame."""
    pivot = np.asarray(pivot, dtype=float)
    return (RigidTransform(np.asarray(offset, dtype=float) + pivot)
            @ RigidTransform(RotationMatrix(RollPitchYaw(np.asarray(rpy, dtype=float))))
            @ RigidTransform(-pivot))


def keyframe_table(keyframes: List[SupportKeyframe]):
    """(times, rows): rows = [offset(3), rpy (rad, 3), stiffness_scale, lift] per keyframe."""
    times = np.array([k.time for k in keyframes], dtype=float)
    rows = np.array([list(k.offset) + list(np.radians(k.rpy_deg))
                     + [k.stiffness_scale, k.lift] for k in keyframes], dtype=float)
    return times, rows


class Schedule:
    """The keyframe table as plain floats, for the per-step lookup (numpy's per-call cost
    dominates on 8-vectors): values at t, and whether the support frame is still there."""

    def __init__(self, table):
        times, rows = table
        self.times = [float(x) for x in times]
        self.rows = [[float(x) for x in row] for row in rows]
        # Segment i runs from keyframe i-1 to i; the frame does not move over it when the
        # offset and angles of its two ends are equal.
        self.still = [True] + [self.rows[i - 1][:6] == self.rows[i][:6]
                               for i in range(1, len(self.rows))] + [True]

    def at(self, t: float):
        """(row of values at t, index of the keyframe whose frame holds there or None)."""
        times, rows = self.times, self.rows
        if t <= times[0] or len(times) == 1:
            return rows[0], 0
        if t >= times[-1]:
            return rows[-1], len(rows) - 1
        i = bisect.bisect_right(times, t)
        w = (t - times[i - 1]) / (times[i] - times[i - 1])
        a, b = rows[i - 1], rows[i]
        return [(1 - w) * x + w * y for x, y in zip(a, b)], (i if self.still[i] else None)


def interpolate_keyframes(table, t: float):
    """(offset, rpy_rad, stiffness_scale, lift) at time t, held beyond the ends."""
    times, rows = table
    if t <= times[0] or len(times) == 1:
        values = rows[0]
    elif t >= times[-1]:
        values = rows[-1]
    else:
        i = int(np.searchsorted(times, t, side="right"))
        w = (t - times[i - 1]) / (times[i] - times[i - 1])
        values = (1 - w) * rows[i - 1] + w * rows[i]
    return values[:3], values[3:6], float(values[6]), float(values[7])
