"""What the removal map costs a plant step, by the step's place in the sample period.

The bench (`drake-polish bench SCENARIO --removal`) runs the scenario with its map and
without it as two processes and compares their whole runs; `--in-turn` runs both in one
process, advanced in turn 0.5 s at a time (bench.in_turn), which is the cost to judge by.
This one builds both diagrams in one process too, but advances them one plant step at a
time, in turn, and books each step's CPU time by its place in the map's sample period (the
map samples the contact once a period, at its first step); the order of the two is swapped
every period, so that neither always steps right after the other. It shows where in the
period the cost falls. Its µs per step are the in-turn bench's, but its share of the step
is smaller (docs/removal.md): a step at a time, every step pays Python's call into the
simulator, with the map and without it. It prints the CPU time per plant step for each
place and their mean, with and without the map, and the map's update itself (its callback,
its input reads included) per sample. The plant's state is checked the same at the end in
both: the map does not act on the simulation, so the two ran the same steps.

    python3 scripts/removal_step_cost.py --scenario raster_flat
"""

import argparse
import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as the bench: one thread's CPU time

import numpy as np  # noqa: E402 -- after the thread count, which numpy reads on import

from drake_polish.bench.in_turn import plant_state, start_run  # noqa: E402
from drake_polish.config_io import resolve_shipped  # noqa: E402
from drake_polish.scenario import removal_sample_period  # noqa: E402
from drake_polish.systems import removal  # noqa: E402


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="raster_flat")
    parser.add_argument("--start", type=float, default=10.0, help="s, in contact by then")
    parser.add_argument("--steps", type=int, default=6400, help="plant steps measured")
    args = parser.parse_args(argv)
    path = resolve_shipped(args.scenario, "scenario")
    # The update's own time, its input reads included: wrapped before the map is built,
    # since the event keeps the callback it was declared with.
    spent = {"s": 0.0, "calls": 0}
    update = removal.RemovalAccumulator._update

    def timed(self, context, state):
        start = time.process_time()
        try:
            return update(self, context, state)
        finally:
            spent["s"] += time.process_time() - start
            spent["calls"] += 1
    removal.RemovalAccumulator._update = timed
    try:
        runs = {"off": start_run(str(path), False), "on": start_run(str(path), True)}
    finally:
        removal.RemovalAccumulator._update = update
    scenario = runs["on"][0]
    h = scenario.station.plant.time_step
    per = int(round(removal_sample_period(scenario) / h))
    if abs(per * h - removal_sample_period(scenario)) > 1e-9:
        raise SystemExit("the map's sample period is not a whole number of plant steps")
    for _, _, simulator in runs.values():
        simulator.AdvanceTo(args.start)
    spent.update(s=0.0, calls=0)
    cpu = {name: np.zeros(per) for name in runs}
    names = list(runs)
    for k in range(args.steps):
        t = args.start + (k + 1) * h
        # The order swapped every period: the run stepped second would otherwise always step
        # right after the other's (its caches left as the other's step leaves them).
        for name in names if (k // per) % 2 == 0 else names[::-1]:
            start = time.process_time()
            runs[name][2].AdvanceTo(t)
            cpu[name][k % per] += time.process_time() - start
    states = [plant_state(built, simulator) for _, built, simulator in runs.values()]
    if not np.array_equal(*states):
        raise SystemExit("the runs with and without the map differ: not a like-for-like cost")
    periods = args.steps / per
    print(f"{args.scenario}: {args.steps} plant steps of {h * 1e3:g} ms from {args.start:g} s, "
          f"the map sampled every {per} steps; CPU µs per plant step by its place in the "
          f"period (the first: the map's sample)")
    for name in runs:
        values = 1e6 * cpu[name] / periods
        print(f"  map {name:3}: " + " ".join(f"{v:6.0f}" for v in values)
              + f"   mean {values.mean():6.1f}")
    on, off = (1e6 * cpu[name].sum() / args.steps for name in ("on", "off"))
    print(f"  the map's cost: {on - off:+.1f} µs per plant step ({on / off - 1:+.1%}); its "
          f"update {1e6 * spent['s'] / max(spent['calls'], 1):.0f} µs per sample "
          f"({spent['calls']} samples)")


if __name__ == "__main__":
    main()
