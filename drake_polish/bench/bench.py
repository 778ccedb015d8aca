"""`drake-polish bench`: speed and accuracy of the defaults beside a fine reference.

For a scenario, two configurations are simulated side by side (one process each, one per
core): the current defaults, and the reference, the same scenario at a 1 ms plant step
(everything else as the defaults). For each it reports

* the real-time factor and the controller's tick median (the clean run, as `run` measures
  them);
* the wall time of one plant step split by system, from a second, profiled run over a
  window (bench.measure): each Python system of the diagram (the F/T sensor, the plate
  support, the ground truth, the removal map) its own time under its name, the
  controller's systems together, and the plant (Drake's step, the C++ systems, and the
  Drake work the Python systems' input reads trigger);
* the comparison metrics (contact phase and per phase) and their differences against the
  reference, checked against the convergence tolerances (bench.report).

The profiler (drake_polish.systems.timing.profile_diagram, split) is attached only in the
profiling run's process and only while its window runs.

With `removal=True` (`drake-polish bench --removal`) the two configurations are instead the
scenario with its removal map (its `process:`, or the defaults of ProcessConfig) and
without it, both at the default step: what the map costs, its own time per step, and the
pace (wall seconds per simulated second) over the first and the last quarter of each run,
so that a cost that grows with the run's length shows. A scenario named `NAME+removal` is
benched that way whatever the flag.

With more than one scenario the report ends with the performance targets (bench.targets):
each part's pace against the flat plate's `comparison_asg` in the same bench (at least
0.7), each scenario's wall time per plant step against its plant's own (at most 1.2×), and
a removal run's real-time factor (at least 3) and its pace over the first and last quarter
(within 10 %). `--repeat N` runs every scenario N times in rounds and reports the medians
(median_of_repeats; a part's pace ratio the median of the rounds' own, pace_ratio).

With `in_turn=True` (`drake-polish bench --in-turn`) each scenario's removal map is measured
instead with both runs in this process, advanced in turn (bench.in_turn): the steadier
measure of the map's cost, reported per round with the rounds' median against its goal.
"""

import json
from pathlib import Path
from typing import List, Optional

from drake_polish.bench.in_turn import in_turn_report, removal_cost_in_turn
from drake_polish.bench.measure import bench
from drake_polish.bench.report import report
from drake_polish.bench.targets import split_removal_suffix, targets_report


def median_of_repeats(runs: List[dict]) -> dict:
    """One configuration's repeats as one run: the median of each speed figure (real-time
    factor, tick, wall and split per step), the pace of the repeat with the median real-time
    factor, the metrics of the first (a run is deterministic: every repeat computes the
    same), and every repeat's real-time factor in `repeats`."""
    import statistics
    ordered = sorted(runs, key=lambda run: run["real_time_factor"])
    merged = dict(ordered[(len(ordered) - 1) // 2])
    for key in ("real_time_factor", "controller_tick_us_median", "wall_per_step_us",
                "cpu_per_step_us"):
        values = [run[key] for run in runs if run.get(key) is not None]
        merged[key] = statistics.median(values) if values else None
    merged["split_us"] = {key: statistics.median(run["split_us"][key] for run in runs)
                          for key in runs[0]["split_us"]}
    merged["metrics"] = runs[0]["metrics"]
    merged["repeats"] = [run["real_time_factor"] for run in runs]
    # Each repeat's (wall, CPU) per plant step (µs), in the order of the rounds.
    merged["round_steps"] = [[run["wall_per_step_us"], run.get("cpu_per_step_us")]
                             for run in runs]
    return merged


README_BEGIN = "<!-- drake-polish bench: begin -->"
README_END = "<!-- drake-polish bench: end -->"


def write_into_readme(readme: Path, text: str):
    """Replaces the text between the README's bench markers with `text`."""
    readme = Path(readme)
    content = readme.read_text()
    if README_BEGIN not in content or README_END not in content:
        from drake_polish.errors import UsageError
        raise UsageError(f"has no {README_BEGIN} ... {README_END} section to replace",
                         file=readme)
    head, rest = content.split(README_BEGIN, 1)
    _, tail = rest.split(README_END, 1)
    readme.write_text(f"{head}{README_BEGIN}\n{text}{README_END}{tail}")


def is_bench_json(path: Path) -> bool:
    """Whether a file is measurements this module wrote (what bench --force may replace)."""
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return False
    return isinstance(data, dict) and bool(data) and all(
        isinstance(runs, list) and runs and isinstance(runs[0], dict) and "label" in runs[0]
        and "plant_step" in runs[0] for runs in data.values())


def main_bench(scenarios: List[str], duration: Optional[float], profile_window: float,
               json_path: Optional[str], readme: Optional[str], parallel: bool = True,
               removal: bool = False, repeat: int = 1, in_turn: bool = False) -> str:
    """What `drake-polish bench` does: run, print (and optionally save) the reports."""
    if in_turn:
        return _main_in_turn(scenarios, duration, json_path, readme, repeat)
    # Repeats in rounds (every scenario once per round), so that each round's ratios
    # compare runs of the same minutes of a machine whose speed drifts.
    rounds = []
    for _ in range(repeat):
        round_ = {}
        for name in scenarios:
            scenario, suffixed = split_removal_suffix(name)
            round_[name] = bench(scenario, duration, profile_window, parallel=parallel,
                                 removal=removal or suffixed)
        rounds.append(round_)
    data = {name: [median_of_repeats([r[name][i] for r in rounds]) for i in range(2)]
            if repeat > 1 else rounds[0][name] for name in scenarios}
    parts = [report(split_removal_suffix(name)[0], runs) for name, runs in data.items()]
    if len(scenarios) > 1:
        parts.append(targets_report(data, rounds))
    text = "\n".join(part for part in parts if part)
    return _written(data, text, json_path, readme)


def _main_in_turn(scenarios, duration, json_path, readme, repeat) -> str:
    """The removal map's cost of each scenario, in turn in this process, `repeat` rounds."""
    from drake_polish.config_io import resolve_shipped
    names = list(dict.fromkeys(split_removal_suffix(name)[0] for name in scenarios))
    paths = {name: str(resolve_shipped(name, "scenario")) for name in names}
    rounds = [{name: removal_cost_in_turn(paths[name], duration) for name in names}
              for _ in range(repeat)]
    data = {name: [round_[name] for round_ in rounds] for name in names}
    text = "\n".join(in_turn_report(name, runs) for name, runs in data.items())
    return _written(data, text, json_path, readme)


def _written(data, text, json_path, readme) -> str:
    if json_path:
        Path(json_path).write_text(json.dumps(data, indent=2) + "\n")
    if readme:
        write_into_readme(Path(readme), text)
    return text
