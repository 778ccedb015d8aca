"""The bench's Markdown reports: a scenario's defaults beside its reference (report), its
removal on beside off (removal_report), and the convergence check against the reference.

The tolerances (TOLERANCES, GAIN_TOLERANCE): force RMS 0.15 N, tilt RMS 0.1°, XY RMS
0.1 mm, the same contact fraction and losses, the gain's min/max within 20 %.
"""

from typing import List

from drake_polish.results.catalogue import combined_heading, metric, select
from drake_polish.views.comparison import format_cell

TOLERANCES = {"force_rms_error_N": 0.15, "tilt_rms_deg": 0.1, "xy_rms_mm": 0.1}
GAIN_TOLERANCE = 0.2
# The metrics beside the reference (the catalogue's), at the precision a convergence check
# needs: three decimals where the tolerances are in tenths.
METRIC_ROWS = [(m, fmt) for m, fmt in zip(select([
    "contact_fraction", "contact_losses", "force_rms_error_N", "force_max_abs_error_N",
    "tilt_rms_deg", "xy_rms_mm", "sliding_fraction"]),
    ("{:.3f}", "{:d}", "{:.3f}", "{:.2f}", "{:.3f}", "{:.3f}", "{:.3f}"))]


def convergence(default: dict, reference: dict) -> List[str]:
    """The tolerances the defaults break against the reference ([] if none)."""
    broken = []
    for section, d, r in _sections(default["metrics"], reference["metrics"]):
        for key, tolerance in TOLERANCES.items():
            if d.get(key) is not None and r.get(key) is not None and \
                    abs(d[key] - r[key]) > tolerance:
                broken.append(f"{section}: {key} differs by {abs(d[key] - r[key]):.3f} "
                              f"(tolerance {tolerance})")
        for key in ("contact_fraction", "contact_losses"):
            if d.get(key) != r.get(key):
                broken.append(f"{section}: {key} {d.get(key)} against {r.get(key)}")
        scale = 0.1 * r.get("gain", {}).get("max", 0.0)  # a minimum near zero: of the max
        for key in ("min", "max"):
            dv, rv = d.get("gain", {}).get(key), r.get("gain", {}).get(key)
            if dv is not None and rv is not None and abs(dv - rv) > GAIN_TOLERANCE * max(
                    abs(rv), scale, 1e-12):
                broken.append(f"{section}: gain {key} {dv:.4g} against {rv:.4g} (more than "
                              f"{GAIN_TOLERANCE:.0%} apart)")
    return broken


def _sections(dm, rm):
    yield "contact phase", dm, rm
    for dp, rp in zip(dm.get("phases", []), rm.get("phases", [])):
        if dp.get("samples") or rp.get("samples"):
            yield dp["name"], dp, rp


def pace_quarters(run: dict):
    """(first, last): wall seconds per simulated second over the run's first and last
    quarter (from its chunks), or (None, None) for a run too short to tell."""
    pace = run.get("pace") or []
    if len(pace) < 8:
        return None, None
    t = [p[0] for p in pace]
    w = [p[1] for p in pace]
    q = len(pace) // 4
    first = (w[q] - w[0]) / (t[q] - t[0])
    last = (w[-1] - w[-1 - q]) / (t[-1] - t[-1 - q])
    return first, last


def _repeats_note(run: dict) -> str:
    """" (median of N; label: a, b, c)" after a figure measured more than once, else ""."""
    repeats = run.get("repeats") or []
    if len(repeats) < 2:
        return ""
    return f" (median of {len(repeats)}; {run['label']}: " + ", ".join(
        f"{value:.2f}" for value in repeats) + ")"


# The removal map's cost goal (docs/removal.md, "What it costs"): a run's wall time per plant
# step at most this much over the same run without the map, as the median of the rounds'
# own ratios (a round's two runs share the same minutes of the machine).
REMOVAL_COST = 0.15


def removal_costs(on: dict, off: dict, column: int) -> List[float]:
    """Each round's on / off − 1 of the time per plant step (column 0: wall, 1: CPU), both
    measured in the same round; [] where the runs did not record it."""
    on_rounds, off_rounds = on.get("round_steps") or [], off.get("round_steps") or []
    if on_rounds and len(on_rounds) == len(off_rounds):
        pairs = [(a[column], b[column]) for a, b in zip(on_rounds, off_rounds)]
    else:  # recorded before the rounds were, or not round for round: the medians
        key = ("wall_per_step_us", "cpu_per_step_us")[column]
        pairs = [(on.get(key), off.get(key))]
    return [a / b - 1 for a, b in pairs if a is not None and b]


def _cost_cell(costs: List[float], verdict: bool = True) -> str:
    """The median of the rounds' costs (against REMOVAL_COST with verdict), with each
    round's."""
    import statistics
    if not costs:
        return ""
    median = statistics.median(costs)
    cell = f"{median:+.1%}"
    if verdict:
        cell += f": {'met' if median <= REMOVAL_COST else '**not met**'} " \
                f"(≤ +{REMOVAL_COST:.0%})"
    if len(costs) > 1:
        cell += " (median of " + ", ".join(f"{c:+.1%}" for c in costs) + ")"
    return cell


def removal_report(name: str, runs: List[dict]) -> str:
    """A Markdown report of one scenario's [removal on, removal off] runs: the cost in wall
    time (what a user waits: the goal's measure) and in CPU time (what the machine's other
    load does not move), each the median of the rounds' own ratios, not the ratio of the
    medians beside it."""
    on, off = runs
    how = "side by side" if on.get("side_by_side", True) else "one after the other"
    lines = [f"**{name}**, removal on and off ({on['duration']:g} s, one process each, {how})",
             "",
             "| | removal on | removal off | on / off (the rounds' own, their median) |",
             "|---|---|---|---|",
             f"| {metric('real_time_factor').heading}{_repeats_note(on)} | "
             f"{on['real_time_factor']:.2f} | {off['real_time_factor']:.2f} | |",
             f"| wall time per plant step (µs) | {on['wall_per_step_us']:.0f} | "
             f"{off['wall_per_step_us']:.0f} | {_cost_cell(removal_costs(on, off, 0))} |"]
    if on.get("cpu_per_step_us") is not None and off.get("cpu_per_step_us") is not None:
        lines.append(f"| CPU time per plant step (µs) | {on['cpu_per_step_us']:.0f} | "
                     f"{off['cpu_per_step_us']:.0f} | "
                     f"{_cost_cell(removal_costs(on, off, 1), verdict=False)} |")
    lines.append(f"| · the removal map's own (µs per step) | "
                 f"{on['split_us'].get('removal', 0.0):.0f} | | |")
    (f1, l1), (f2, l2) = pace_quarters(on), pace_quarters(off)
    if f1 is not None and f2 is not None:
        lines.append(f"| wall s per simulated s, first / last quarter | {f1:.3f} / {l1:.3f} "
                     f"| {f2:.3f} / {l2:.3f} | |")
    return "\n".join(lines) + "\n"


def report(name: str, runs: List[dict]) -> str:
    """A Markdown report of one scenario's [defaults, reference] runs."""
    if runs[0].get("removal") is True:
        return removal_report(name, runs)
    d, r = runs
    ratio = (d["real_time_factor"] / r["real_time_factor"]) if r["real_time_factor"] else None
    lines = [f"**{name}** ({d['duration']:g} s; plant step {d['plant_step'] * 1e3:g} ms "
             f"against {r['plant_step'] * 1e3:g} ms)", "",
             f"| | {d['label']} | {r['label']} | defaults − reference |", "|---|---|---|---|",
             f"| {metric('real_time_factor').heading}{_repeats_note(d)} | "
             f"{d['real_time_factor']:.2f} | {r['real_time_factor']:.2f} | "
             f"× {format_cell(ratio, '{:.2f}')} |",
             f"| {metric('controller_tick_us_median').heading} | "
             f"{d['controller_tick_us_median']:.0f} | "
             f"{r['controller_tick_us_median']:.0f} | |",
             f"| wall time per plant step (µs; split in the proportions of a "
             f"{d['profiled_window_s']:g} s instrumented window) | {d['wall_per_step_us']:.0f} | "
             f"{r['wall_per_step_us']:.0f} | |"]
    for key in d["split_us"]:
        lines.append(f"| · {key} (µs per step) | "
                     f"{d['split_us'][key]:.0f} | {r['split_us'][key]:.0f} | |")
    for section, dm, rm in _sections(d["metrics"], r["metrics"]):
        lines.append(f"| **{section}** | | | |")
        for row, fmt in METRIC_ROWS:
            dv, rv = dm.get(row.key), rm.get(row.key)
            diff = "" if dv is None or rv is None else (
                f"{dv - rv:+.3f}" if isinstance(dv, float) else f"{dv - rv:+d}")
            lines.append(f"| {row.heading} | {row.text(dv, fmt)} | {row.text(rv, fmt)} | "
                         f"{diff} |")
        dg, rg = dm.get("gain", {}), rm.get("gain", {})
        if dg and rg:
            gain_min, gain_max = metric("gain.min"), metric("gain.max")
            lines.append(f"| {combined_heading(['gain.min', 'gain.max'])} | "
                         f"{gain_min.text(dg['min'], '{:.4f}')} / "
                         f"{gain_max.text(dg['max'], '{:.4f}')} | "
                         f"{gain_min.text(rg['min'], '{:.4f}')} / "
                         f"{gain_max.text(rg['max'], '{:.4f}')} | |")
    broken = convergence(d, r)
    lines += ["", "Convergence tolerances: " + ("all met." if not broken else
                                                "broken: " + "; ".join(broken))]
    return "\n".join(lines) + "\n"
