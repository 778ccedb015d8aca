"""`drake-polish bench --in-turn`: the removal map's cost, both runs in one process, in turn.

Two runs of a few minutes, one process each (side by side or one after the other), differ
on a shared machine by more than the map costs (docs/removal.md). Here the scenario is
built with its removal map and without it in one process, and the two simulators are
advanced in turn, chunk by chunk (`CHUNK` simulated seconds, as `drake-polish run` advances
a run, its tick timer attached as there), the order swapped every chunk. Each chunk's wall
and CPU time is booked to its run. Whatever slows the machine slows both within the same
second, and a chunk's plant steps run as in a run, Drake taking them on its own.

Advancing one plant step at a time from Python instead (scripts/removal_step_cost.py, which
books each step by its place in the sample period) finds the same cost in µs per step, but
every step then pays Python's call into the simulator, with the map and without it: the
time per step is larger, and the map's share of it smaller than a run's.

At the end the plant's state is checked the same in both: the map does not act on the run,
so the two simulated the same steps. A run stops, as in `drake-polish run`, where a planned
path with reference.hold_at_end ends; a run its supervisor stops is refused (its safe stop
is not the scenario's work).
"""

import contextlib
import dataclasses
import statistics
import time
from typing import List, Optional

CHUNK = 0.5  # s of simulated time per turn: simulate_polishing's chunk


@dataclasses.dataclass
class InTurnCost:
    """One in-turn measurement of a scenario's removal map (the times per plant step, µs)."""
    label: str
    plant_step: float
    duration: float
    chunk: float
    wall_per_step_us: dict       # {"on": ..., "off": ...}
    cpu_per_step_us: dict
    chunk_cost_median: float     # the median over the chunks of each one's wall on / off − 1


def start_run(path: str, with_map: bool):
    """(scenario, built diagram, initialised simulator) of the scenario at `path`, with its
    removal map (ProcessConfig's defaults if it has none) or without it, set up as
    simulate_polishing sets up a run."""
    from drake_polish.runs.run import build_polishing, scenario_simulator
    from drake_polish.scenario import load_polishing_scenario
    from drake_polish.systems.removal import ProcessConfig
    scenario = load_polishing_scenario(path)
    if not with_map:
        scenario.process = None
    elif scenario.process is None:
        scenario.process = ProcessConfig()
    built = build_polishing(scenario)
    simulator = scenario_simulator(built.diagram, scenario)
    simulator.Initialize()
    return scenario, built, simulator


def plant_state(built, simulator):
    """The plant's positions and velocities in the simulator's context."""
    plant = built.station.GetSubsystemByName("plant")
    return plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(simulator.get_context()))


def removal_cost_in_turn(path: str, duration: Optional[float] = None,
                         chunk: float = CHUNK) -> dict:
    """The scenario at `path` with its removal map and without it, advanced in turn in this
    process to `duration` (default the scenario's; a planned path's run ends earlier as in
    `drake-polish run`): an InTurnCost's fields. Raises RuntimeError if the supervisor
    stops a run, or if the plant's state differs between the two at the end."""
    import numpy as np
    from drake_polish.runs.run import path_end_of
    from drake_polish.systems.timing import profile_diagram
    runs = {"on": start_run(path, True), "off": start_run(path, False)}
    scenario, built_on, simulator_on = runs["on"]
    duration = scenario.duration if duration is None else float(duration)
    path_end = path_end_of(built_on, simulator_on.get_context(),
                           scenario.reference.hold_at_end)
    with contextlib.ExitStack() as timers:
        for _, built, _ in runs.values():  # the tick timer a run has attached
            timers.enter_context(profile_diagram(
                built.diagram, scenario.controller.period, tick=built.controller).attached())
        wall, cpu, t = advance_in_turn(
            {name: simulator for name, (_, _, simulator) in runs.items()},
            lambda: duration if path_end is None else min(duration, path_end()), chunk,
            after_chunk=lambda: _refuse_a_stopped_run(runs))
    on_state, off_state = (plant_state(built, simulator) for _, built, simulator in
                           (runs["on"], runs["off"]))
    if not np.array_equal(on_state, off_state):
        raise RuntimeError("the runs with and without the removal map ended in different "
                           "states: their times are not a like-for-like cost")
    return in_turn_cost(wall, cpu, t, scenario.station.plant.time_step, chunk)


def advance_in_turn(simulators: dict, t_stop, chunk: float, after_chunk=None):
    """Advances the simulators (by name) in turn, `chunk` s at a time, the order swapped
    every chunk, until t_stop() (asked before every chunk); after_chunk() after each.
    Returns ({name: [wall s per chunk]}, {name: [CPU s per chunk]}, the time reached)."""
    wall = {name: [] for name in simulators}
    cpu = {name: [] for name in simulators}
    names, t, k = list(simulators), 0.0, 0
    while True:
        stop = t_stop()
        if t >= stop - 1e-9:
            return wall, cpu, t
        t = min(stop, t + chunk)
        for name in names if k % 2 == 0 else names[::-1]:
            w0, c0 = time.perf_counter(), time.process_time()
            simulators[name].AdvanceTo(t)
            wall[name].append(time.perf_counter() - w0)
            cpu[name].append(time.process_time() - c0)
        k += 1
        if after_chunk is not None:
            after_chunk()


def in_turn_cost(wall: dict, cpu: dict, t: float, h: float, chunk: float) -> dict:
    """An InTurnCost's fields from advance_in_turn's times ("on" and "off"), to t s of plant
    steps of h s."""
    steps = t / h
    ratios = [a / b - 1 for a, b in zip(wall["on"], wall["off"]) if b > 0]
    return dataclasses.asdict(InTurnCost(
        label="in turn", plant_step=h, duration=t, chunk=chunk,
        wall_per_step_us={name: 1e6 * sum(wall[name]) / steps for name in wall},
        cpu_per_step_us={name: 1e6 * sum(cpu[name]) / steps for name in cpu},
        chunk_cost_median=statistics.median(ratios)))


def _refuse_a_stopped_run(runs):
    """A RuntimeError if a run's supervisor has stopped it."""
    from drake_polish.systems.supervisor import SupervisorStatus
    for name, (_, built, simulator) in runs.items():
        supervisor = built.supervisor
        status = SupervisorStatus(supervisor.GetOutputPort("status").Eval(
            supervisor.GetMyContextFromRoot(simulator.get_context())))
        if status.aborted:
            raise RuntimeError(f"the supervisor stopped the run with the map {name} at t = "
                               f"{float(status.t_abort):.3f} s: its safe stop is not a cost "
                               "of the scenario's work")


def _cost(run: dict, key: str) -> float:
    return run[key]["on"] / run[key]["off"] - 1


def in_turn_report(name: str, rounds: List[dict]) -> str:
    """A Markdown report of one scenario's in-turn measurements (one per round): each
    round's time per plant step with the map and without, its cost, and the rounds' median
    cost against the goal (bench.report.REMOVAL_COST, on the wall time)."""
    from drake_polish.bench.report import REMOVAL_COST
    first = rounds[0]
    lines = [f"**{name}**, removal on and off in turn ({first['duration']:g} s, one process, "
             f"{first['chunk']:g} s chunks, the order swapped every chunk)", "",
             "| round | wall per plant step, on / off (µs) | cost, wall | CPU per plant step, "
             "on / off (µs) | cost, CPU | the chunks' median cost |",
             "|---|---|---|---|---|---|"]
    for i, run in enumerate(rounds, 1):
        w, c = run["wall_per_step_us"], run["cpu_per_step_us"]
        lines.append(f"| {i} | {w['on']:.0f} / {w['off']:.0f} | "
                     f"{_cost(run, 'wall_per_step_us'):+.1%} | {c['on']:.0f} / {c['off']:.0f} "
                     f"| {_cost(run, 'cpu_per_step_us'):+.1%} | "
                     f"{run['chunk_cost_median']:+.1%} |")
    median = statistics.median(_cost(run, "wall_per_step_us") for run in rounds)
    verdict = "met" if median <= REMOVAL_COST else "**not met**"
    of = f", the median of {len(rounds)} rounds" if len(rounds) > 1 else ""
    lines += ["", f"The removal map's cost: {median:+.1%} in wall time{of}: {verdict} "
                  f"(≤ +{REMOVAL_COST:.0%})."]
    return "\n".join(lines) + "\n"
