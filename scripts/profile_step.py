"""Where a polishing run's time goes, per plant step: the README's performance numbers.

Simulates a scenario (default the ASG comparison) from t0 to t1 and prints the wall time per
2 ms plant step, split into the controller (TickTimer), the F/T sensor and the plate support
(their Python callbacks, including the Drake work their input reads trigger) and the rest.

    python scripts/profile_step.py [--scenario comparison_asg] [--t0 4] [--t1 14]
"""

import argparse
import time

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.systems.analysis import Simulator

from drake_polish.diagram import MakePolishingDiagram
from drake_polish.model_paths import scenarios_dir
from drake_polish.scenario import load_polishing_scenario
from drake_polish.systems import ft_sensor, plate_support
from drake_polish.systems.timing import TickTimer


def _timed(cls, name, totals, key):
    method = getattr(cls, name)

    def wrapper(self, *args):
        start = time.perf_counter()
        try:
            return method(self, *args)
        finally:
            totals[key] += time.perf_counter() - start
    setattr(cls, name, wrapper)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="comparison_asg")
    parser.add_argument("--t0", type=float, default=4.0)
    parser.add_argument("--t1", type=float, default=14.0)
    args = parser.parse_args()
    totals = {"support": 0.0, "sensor": 0.0}
    _timed(plate_support.PlateSupport, "_evaluate", totals, "support")
    _timed(ft_sensor.ForceTorqueSensor, "_calc_wrench", totals, "sensor")
    scenario = load_polishing_scenario(scenarios_dir() / f"{args.scenario}.yaml")
    built = MakePolishingDiagram(scenario)
    simulator = Simulator(built.diagram)
    context = simulator.get_mutable_context()
    built.diagram.SetRandomContext(context, RandomGenerator(scenario.seed))
    simulator.AdvanceTo(args.t0)
    totals.update(support=0.0, sensor=0.0)
    timer = TickTimer(scenario.controller.period)
    start = time.perf_counter()
    with timer.installed():
        simulator.AdvanceTo(args.t1)
    wall = time.perf_counter() - start
    ticks = timer.tick_durations_us()
    steps = (args.t1 - args.t0) / scenario.station.plant.time_step
    per_step = {key: value / steps * 1e6 for key, value in totals.items()}
    control = ticks.sum() / steps
    rest = wall / steps * 1e6 - control - sum(per_step.values())
    print(f"{args.scenario}, {args.t0:g}-{args.t1:g} s: real-time factor "
          f"{(args.t1 - args.t0) / wall:.2f}; per plant step {wall / steps * 1e6:.0f} µs = "
          f"controller {control:.0f} (tick median {np.median(ticks):.0f}) + sensor "
          f"{per_step['sensor']:.0f} + plate support {per_step['support']:.0f} + rest "
          f"{rest:.0f}")


if __name__ == "__main__":
    main()
