"""The metric catalogue: every metric a run, a sweep or a study shows, named once; and the
three ways a run ends, as every table counts them (STATUSES).

A Metric is (key, label, unit, format, better): its key as metrics.json and runs.csv name
it (dotted for a nested one: gain.min, removal.coverage_pct), the words a reader sees, its
unit, how a table prints it, and which way is better (for the comparison's bold; None
where neither is). Every table of metrics in the package is a selection of these keys
(`select`): the run, sweep, study and comparison pages, comparison.md, a sweep's
summary.md and figures, the robustness maps, a study's plots, the bench's report and the
names a tune file may use. A per-phase value (runs.csv's phase.<phase>.<key>) is its key's
metric over that phase (`find`, `heading_of`).

Units. A physical unit follows the label in a heading ("force RMS error (N)"); the
dimensionless ones (UNITLESS: "0–1" a fraction, "count", "×" a ratio) are shown in a
page's unit column only.

Floors: the magnitude (in the metric's unit) below which a value prints as 0, in every
table, page and figure text; metrics.json and runs.csv keep the value itself.
    gain.* (the switching gain u_z⁺, GAIN_FLOOR_M_PER_S): 1e-9 m/s. The discrete ASG
        lowers its gain by a factor each step while the force error stays small, so a
        run's minimum can reach ~1e-19 m/s (comparison_asg's: 6.375e-19), orders of
        magnitude below any velocity the arm can carry out: printed as a number it would
        read as noise.
No other metric has a floor.
"""

import dataclasses
import math
from typing import Dict, Iterable, List, Optional, Tuple

from drake_polish.core.spectrum import FZ_BANDS_HZ, band_name

# Units shown in a unit column but not after a label.
UNITLESS = ("", "0–1", "count", "×")


@dataclasses.dataclass(frozen=True)
class Metric:
    """One metric, as every table names and prints it.

    Attributes:
        key: its name in metrics.json and runs.csv (dotted for a nested one).
        label: the words a reader sees, without the unit.
        unit: its unit ("N", "mm", "m/s", "%"...; UNITLESS ones are not printed after the
            label).
        format: how a Markdown table prints it (str.format; "{:d}" for a count).
        better: "low" or "high", which way is better; None where neither is.
        floor: a magnitude (in `unit`) below which it prints as 0 (the module docstring).
        note: what it means, in a few words (a page's hover text).
    """
    key: str
    label: str
    unit: str = ""
    format: str = "{:.4g}"
    better: Optional[str] = None
    floor: float = 0.0
    note: str = ""

    @property
    def heading(self) -> str:
        """The label with its unit: "force RMS error (N)", "contact fraction"."""
        return self.label if self.unit in UNITLESS else f"{self.label} ({self.unit})"

    def floored(self, value):
        """The value as shown: 0 (of its type) where |value| is below the floor."""
        if isinstance(value, float) and math.isfinite(value) and abs(value) < self.floor:
            return 0.0
        return value

    def text(self, value, spec: Optional[str] = None) -> str:
        """The value as a Markdown table prints it ("n/a" for none); `spec` overrides the
        format (a table that needs another precision)."""
        if value is None:
            return "n/a"
        try:
            return (spec or self.format).format(self.floored(value))
        except (ValueError, TypeError):
            return str(value)

    @property
    def worst(self):
        """min or max: the worse of two values (a summary's worst seed); the larger where
        neither is better."""
        return min if self.better == "high" else max


def _m(key, label, unit="", format="{:.4g}", better=None, floor=0.0, note="") -> Metric:
    return Metric(key, label, unit, format, better, floor, note)


GAIN_FLOOR_M_PER_S = 1e-9
_GAIN_NOTE = "u_z⁺ = W̄_z·u⁺, the normal force's switching gain (sliding-mode laws only)"

# Over a window of samples (results.metrics.window_metrics): the whole contact phase, and
# each phase.
WINDOW_METRICS = [
    _m("samples", "samples", "count", "{:d}"),
    _m("tcp_penetration_max_mm", "TCP penetration max", "mm", "{:.2f}", "low",
       note="the tool's deepest point below the part's surface"),
    _m("force_rms_error_N", "force RMS error", "N", "{:.2f}", "low"),
    _m("force_max_abs_error_N", "force max abs error", "N", "{:.2f}", "low"),
    _m("contact_fraction", "contact fraction", "0–1", "{:.3f}", "high",
       note="of the samples, those with |F_z| of 1 N or more"),
    _m("contact_losses", "contact losses", "count", "{:d}", "low"),
    _m("sliding_fraction", "sliding fraction", "0–1", "{:.3f}",
       note="of the samples, those where φ_z crossed zero within 2 samples"),
    _m("tilt_rms_deg", "tilt RMS", "deg", "{:.2f}", "low"),
    _m("tilt_max_deg", "tilt max", "deg", "{:.2f}", "low"),
    _m("xy_rms_mm", "XY RMS error", "mm", "{:.2f}", "low",
       note="the tool against its reference in the part's plane"),
    _m("accel_z_rms", "commanded a_z RMS", "m/s²", "{:.4f}", "low",
       note="the command's smoothness: lower is smoother"),
    _m("gain.min", "switching gain u_z⁺ min", "m/s", "{:.4f}", floor=GAIN_FLOOR_M_PER_S,
       note=_GAIN_NOTE),
    _m("gain.max", "switching gain u_z⁺ max", "m/s", "{:.4f}", floor=GAIN_FLOOR_M_PER_S,
       note=_GAIN_NOTE),
    _m("gain.median", "switching gain u_z⁺ median", "m/s", "{:.4f}",
       floor=GAIN_FLOOR_M_PER_S, note=_GAIN_NOTE),
    _m("gain.final", "switching gain u_z⁺ final", "m/s", "{:.4f}", floor=GAIN_FLOOR_M_PER_S,
       note=_GAIN_NOTE),
    # core.spectrum.force_statistics, over the window's samples in contact.
    _m("fz_std_N", "F_z standard deviation", "N", "{:.3f}"),
    *[_m(band_name(lo, hi), f"F_z variance share {lo:g}–{hi:g} Hz", "0–1", "{:.3f}")
      for lo, hi in FZ_BANDS_HZ],
    _m("fz_peak_hz", "F_z spectral peak", "Hz", "{:.2f}"),
    _m("fxy_std_N", "in-plane force RMS", "N", "{:.3f}",
       note="sqrt(<F_x² + F_y²>), friction included"),
    _m("fz_peak_share", "F_z variance share at its peak", "0–1", "{:.3f}",
       note="within ±0.1 Hz of the spectral peak"),
    _m("fz_skew", "F_z skewness", "", "{:.2f}",
       note="negative: the press swings further into the part"),
    _m("fz_tail_ratio", "F_z tail ratio", "", "{:.2f}",
       note="(median − P2.5) / (P97.5 − median): above 1, the longer tail into the part"),
    _m("fz_rms_0.5_2_N", "F_z RMS 0.5–2 Hz", "N", "{:.3f}",
       note="F_z standard deviation × √(its 0.5–2 Hz share)"),
]
# Of the run as a whole (metrics.json's top level, and runs.csv's columns of the same name).
RUN_METRICS = [
    _m("duration_s", "duration", "s", "{:g}"),
    _m("t_end", "ended at", "s", "{:.2f}"),
    _m("t_abort", "stopped at", "s", "{:.2f}"),
    _m("t_engaged", "in contact from", "s", "{:.2f}"),
    _m("reengagements", "re-engagements", "count", "{:d}"),
    _m("real_time_factor", "real-time factor", "×", "{:.2f}"),
    _m("controller_tick_us_median", "controller tick median", "µs", "{:.0f}"),
    _m("part_deviation_mm", "part deviation", "mm", "{:.3f}", "low",
       note="the largest gap between a user's file's working surface and the simulated "
            "one (bounds their Hausdorff distance)"),
]
# A planned path's (runs.path_report.path_metrics).
PATH_METRICS = [
    _m("path_length_m", "path length", "m", "{:.2f}"),
    _m("path_time_s", "path time", "s", "{:.0f}"),
    _m("path_completed_fraction", "path completed", "0–1", "{:.3f}", "high"),
    _m("coverage_pct", "path coverage", "%", "{:.1f}", "high",
       note="of the target region, the share the tool's face covered in contact"),
]
# A process that removes material (runs.removal_report.removal_metrics: metrics.json's
# `removal`).
REMOVAL_METRICS = [
    _m("removal.volume_mm3", "volume removed", "mm³", "{:.3g}"),
    _m("removal.mean_depth_um", "mean depth removed", "µm", "{:.3g}"),
    _m("removal.pv_um", "removal peak to valley", "µm", "{:.3g}", "low"),
    _m("removal.uniformity_rms_pct", "removal non-uniformity RMS", "%", "{:.1f}", "low",
       note="the depth's standard deviation over its mean, over the region"),
    _m("removal.coverage_pct", "removal coverage", "%", "{:.1f}", "high",
       note="of the region, the share removed to half the mean depth or more"),
    _m("removal.rate_mm3_per_min", "removal rate", "mm³/min", "{:.3g}",
       note="per minute in contact"),
    _m("removal.face_volume_mm3", "volume under the face", "mm³", "{:.3g}",
       note="the conservation check: the same volume summed at the face"),
    _m("removal.contact_time_s", "time removing", "s", "{:.1f}"),
]

# A dwell plan's closed loop (runs.dwell: its metrics.json's `removal` against the target,
# and plan.md's columns).
DWELL_METRICS = [
    _m("removal.residual_rms_um", "removal residual RMS", "µm", "{:.3g}", "low",
       note="simulated less target over the region, its mean taken off"),
    _m("removal.residual_pv_um", "removal residual peak to valley", "µm", "{:.3g}", "low",
       note="simulated less target over the region"),
    _m("removal.target_mean_um", "target mean depth", "µm", "{:.3g}",
       note="over the region, the uniform layer the plan adds included"),
    _m("removal.mean_error_pct", "mean depth error", "%", "{:+.1f}",
       note="the region's mean depth against the target's"),
    _m("plan.force_rms_N", "planned press RMS", "N", "{:.2f}",
       note="the planned press along the path"),
    _m("plan.force_error_rms_N", "press RMS error against the plan", "N", "{:.2f}", "low",
       note="the sensor's press less the planned one along the path"),
    _m("plan.predicted_residual_rms_um", "predicted residual RMS", "µm", "{:.3g}", "low",
       note="the model's map less the target it was planned for"),
]

CATALOGUE: Dict[str, Metric] = {
    m.key: m for m in WINDOW_METRICS + RUN_METRICS + PATH_METRICS + REMOVAL_METRICS
    + DWELL_METRICS}
assert len(CATALOGUE) == len(WINDOW_METRICS + RUN_METRICS + PATH_METRICS + REMOVAL_METRICS
                             + DWELL_METRICS)

# The key families, as tune files and runs.csv name them.
WINDOW_KEYS: Tuple[str, ...] = tuple(m.key for m in WINDOW_METRICS)
RUN_KEYS: Tuple[str, ...] = tuple(m.key for m in RUN_METRICS + PATH_METRICS + REMOVAL_METRICS)


def metric(key: str) -> Metric:
    """The catalogue's metric of a key (KeyError for one it does not have)."""
    return CATALOGUE[key]


def select(keys: Iterable[str]) -> List[Metric]:
    """A table's metrics, in the table's order (KeyError for a key not in the catalogue)."""
    return [CATALOGUE[k] for k in keys]


def find(column: str) -> Tuple[Optional[Metric], Optional[str]]:
    """(metric, phase) of a runs.csv column: "force_rms_error_N" -> (its metric, None);
    "phase.corner lifted.gain.max" -> (gain.max's, "corner lifted"); (None, None) for a
    column that is no metric. A phase's name may hold dots: the metric is the longest
    known key the column ends with."""
    if column in CATALOGUE:
        return CATALOGUE[column], None
    if column.startswith("phase."):
        endings = [k for k in WINDOW_KEYS if column.endswith("." + k)
                   and len(column) > len("phase.") + len(k) + 1]
        if endings:
            key = max(endings, key=len)
            return CATALOGUE[key], column[len("phase."):-len(key) - 1]
    return None, None


def heading_of(column: str) -> str:
    """A column's words for a reader: its metric's heading (and phase), else the column."""
    found, phase = find(column)
    if found is None:
        return column
    return found.heading if phase is None else f"{found.heading}, phase '{phase}'"


def label_of(key: str) -> str:
    """A key's label (without unit), else the key itself."""
    return CATALOGUE[key].label if key in CATALOGUE else key


def shown(key: str, value):
    """A value as every view shows it: floored by its metric (the module docstring); a
    value of a column that is no metric as it is."""
    found, _ = find(key) if isinstance(key, str) else (None, None)
    return found.floored(value) if found is not None else value


def combined_heading(keys: Iterable[str]) -> str:
    """One heading for metrics shown in one cell: their labels' common words once, then
    each one's own, split by " / ", and the unit: "switching gain u_z⁺ min / max (m/s)"."""
    metrics = select(keys)
    words = [m.label.split(" ") for m in metrics]
    common = 0
    while all(len(w) > common + 1 and w[common] == words[0][common] for w in words):
        common += 1
    head = " ".join(words[0][:common])
    rest = " / ".join(" ".join(w[common:]) for w in words)
    label = f"{head} {rest}" if head else rest
    units = {m.unit for m in metrics}
    unit = units.pop() if len(units) == 1 else ""
    return label if unit in UNITLESS else f"{label} ({unit})"


# How every table and figure counts a run: it ran to its end (completed), the supervisor
# or a watchdog stopped it (aborted: its metrics end at the stop), or it has no metrics
# (failed; any other status, e.g. interrupted, counts with these).
STATUSES = ("completed", "aborted", "failed")
# What a sweep's or a study's --resume keeps: a run that ran, to its end or to its stop
# (run again, the same scenario stops the same way).
FINISHED = ("completed", "aborted")


def status_of(row: dict) -> str:
    """completed, aborted or failed, of a run's metrics or a runs.csv row (its status)."""
    status = row.get("status")
    return status if status in FINISHED else "failed"


def status_counts(rows: Iterable[dict]) -> Dict[str, int]:
    """{"completed": n, "aborted": n, "failed": n} of these runs."""
    counts = dict.fromkeys(STATUSES, 0)
    for row in rows:
        counts[status_of(row)] += 1
    return counts


def counts_text(counts: Dict[str, int]) -> str:
    """'3 completed, 1 aborted, 0 failed'."""
    return ", ".join(f"{counts[s]} {s}" for s in STATUSES)


__all__ = ["CATALOGUE", "FINISHED", "STATUSES", "counts_text", "status_counts", "status_of", "GAIN_FLOOR_M_PER_S", "Metric", "PATH_METRICS", "REMOVAL_METRICS",
           "RUN_KEYS", "RUN_METRICS", "UNITLESS", "WINDOW_KEYS", "WINDOW_METRICS",
           "combined_heading", "find", "heading_of", "label_of", "metric", "select", "shown"]
