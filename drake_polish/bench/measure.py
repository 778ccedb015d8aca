"""The bench's measurements: one configuration's clean run and its profiled window.

The clean run is `simulate_polishing` (the real-time factor and the controller's tick
median as `run` measures them). The profiled window is a second simulation of the same
scenario with a split profiler (drake_polish.systems.timing.profile_diagram) attached to
every Python system of the diagram: its wall time per plant step is split by system, each
Python system's own time under its name, the controller's systems together under
"controller", and the rest (Drake's step, the C++ systems, the input reads) under "plant".
"""

import concurrent.futures
import dataclasses
import multiprocessing
import time
from pathlib import Path
from typing import Dict, List, Optional

REFERENCE_STEP = 0.001
CONTROLLER = "controller"  # the category of the controller's systems (the tick's)
PLANT = "plant"            # everything that is not a Python system's own time


@dataclasses.dataclass
class BenchRun:
    """What one configuration measured."""
    label: str
    plant_step: float
    duration: float
    real_time_factor: float
    controller_tick_us_median: float
    wall_per_step_us: float
    split_us: Dict[str, float]
    profiled_window_s: float
    metrics: dict
    pace: List[List[float]] = dataclasses.field(default_factory=list)  # [t, wall] per chunk
    removal: Optional[bool] = None  # None: as the scenario has it
    repeats: List[float] = dataclasses.field(default_factory=list)  # each repeat's RTF
    # The clean run's CPU time per plant step (µs): what the machine's other load takes
    # from the wall time does not count in it.
    cpu_per_step_us: Optional[float] = None
    # Whether the two configurations ran side by side (one per core) or one after the other
    # (`--serial`); set by bench().
    side_by_side: Optional[bool] = None


def _resolve(name: str) -> Path:
    from drake_polish.config_io import resolve_shipped
    return resolve_shipped(name, "scenario")


def bench(scenario: str = "comparison_asg", duration: Optional[float] = None,
          profile_window: float = 10.0, reference_step: float = REFERENCE_STEP,
          parallel: bool = True, removal: bool = False) -> List[dict]:
    """[defaults, reference] of one scenario (dicts of BenchRun fields); with removal,
    [removal on, removal off]."""
    path = str(_resolve(scenario))
    if removal:
        jobs = [(path, "removal on", None, duration, profile_window, True),
                (path, "removal off", None, duration, profile_window, False)]
    else:
        jobs = [(path, "defaults", None, duration, profile_window),
                (path, f"reference ({reference_step * 1e3:g} ms)", reference_step, duration,
                 profile_window)]
    if not parallel:
        return [dict(_bench_one(*job), side_by_side=False) for job in jobs]
    context = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(max_workers=2, mp_context=context) as pool:
        return [dict(run, side_by_side=True) for run in pool.map(_bench_one, *zip(*jobs))]


def _bench_one(path: str, label: str, plant_step: Optional[float], duration: Optional[float],
               profile_window: float, removal: Optional[bool] = None) -> dict:
    """One configuration, in its own process: the clean run, then the profiled window.
    removal: True adds the scenario's removal map (ProcessConfig's defaults if it has
    none), False takes it away, None leaves the scenario as it is."""
    import os
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    from drake_polish.runs.run import polishing_metrics, simulate_polishing
    from drake_polish.scenario import load_polishing_scenario
    from drake_polish.systems.removal import ProcessConfig
    scenario = load_polishing_scenario(path)
    if plant_step is not None:
        scenario.station.plant.time_step = plant_step
    if removal is True and scenario.process is None:
        scenario.process = ProcessConfig()
    elif removal is False:
        scenario.process = None
    duration = scenario.duration if duration is None else duration
    pace, wall0 = [], time.perf_counter()
    result = simulate_polishing(
        scenario, duration, progress_stream=None,
        on_chunk=lambda t: pace.append([t, time.perf_counter() - wall0]))
    metrics = polishing_metrics(scenario, result, path, duration=duration)
    h = scenario.station.plant.time_step
    # The profiled window: profile_window seconds from 4 s (in contact, the circle under
    # way), or the run's last profile_window seconds if it is shorter.
    window = min(profile_window, duration)
    split = profiled_split(scenario, min(4.0, duration - window), window)
    # The profiled run is slower than the clean one; its proportions are kept and scaled
    # to the clean run's wall time per step.
    # Per step of what was simulated: a planned path's run may end before `duration`.
    clean_per_step = 1e6 * result.wall_time_s / (result.t_end / h)
    cpu_per_step = 1e6 * result.cpu_time_s / (result.t_end / h)
    total = sum(split.values())
    split = {key: value * clean_per_step / total for key, value in split.items()}
    run = BenchRun(label=label, plant_step=h, duration=duration,
                   real_time_factor=result.real_time_factor,
                   controller_tick_us_median=result.controller_tick_us_median,
                   wall_per_step_us=clean_per_step, split_us=split, profiled_window_s=window,
                   metrics=metrics, pace=pace, removal=removal, cpu_per_step_us=cpu_per_step)
    return dataclasses.asdict(run)


def profiled_split(scenario, start_time: float, window: float) -> Dict[str, float]:
    """The wall time per plant step (µs) of `window` simulated seconds from start_time,
    split by system (system_split), with the profiler's own cost taken out."""
    from pydrake.common import RandomGenerator
    from pydrake.systems.analysis import Simulator
    from drake_polish.diagram import MakePolishingDiagram
    from drake_polish.systems.timing import measure_overhead, profile_diagram
    overhead = measure_overhead()
    built = MakePolishingDiagram(scenario)
    simulator = Simulator(built.diagram)
    context = simulator.get_mutable_context()
    built.diagram.SetRandomContext(context, RandomGenerator(scenario.seed))
    simulator.Initialize()
    simulator.AdvanceTo(start_time)
    profiler = profile_diagram(built.diagram, scenario.controller.period,
                               tick=built.controller, split=True)
    start = time.perf_counter()
    with profiler.attached():
        simulator.AdvanceTo(start_time + window)
    wall = time.perf_counter() - start
    steps = window / scenario.station.plant.time_step
    own = {key: max(0.0, seconds) / steps * 1e6
           for key, seconds in system_split(profiler, overhead["inside"]).items()}
    total = (wall - profiler.calls() * overhead["whole"]) / steps * 1e6
    return {PLANT: total - sum(own.values()), **own}


def system_split(profiler, inside_overhead: float = 0.0) -> Dict[str, float]:
    """The profiled systems' own seconds by category: the tick's systems (the controller)
    together under CONTROLLER, every other system under its own name; the controller last,
    the others in the diagram's order. inside_overhead: the profiler's own seconds per call
    inside what it books (measure_overhead), taken out."""
    split = {}
    for times in sorted(profiler.systems, key=lambda times: times.in_tick):
        key = CONTROLLER if times.in_tick else times.name
        split[key] = split.get(key, 0.0) + times.seconds - times.calls * inside_overhead
    return split
