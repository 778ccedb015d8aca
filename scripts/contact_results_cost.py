"""What the plant's contact results cost when the removal map reads them.

The removal map samples the contact patch every control period (20 ms), reading the plant's
contact results (drake_polish/systems/removal.py). Without the map nothing asks for them,
so their computation is part of what the map costs, booked under the plant in
`drake-polish bench --removal`. This runs a scenario without its map to `--start`, then
advances one sample at a time. After each it first evaluates the plant's discrete update
(what the plant's own step computes anyway: the contact surfaces, pairs and solve, all
cached), then times the contact results' evaluation on top of it: what the map adds.
Prints the median per sample and per plant step.

    python3 scripts/contact_results_cost.py --scenario raster_flat
"""

import argparse
import statistics
import time

from pydrake.common import RandomGenerator
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram

from drake_polish.config_io import resolve_shipped
from drake_polish.diagram import MakePolishingDiagram
from drake_polish.scenario import load_polishing_scenario


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="raster_flat")
    parser.add_argument("--start", type=float, default=10.0, help="s, in contact by then")
    parser.add_argument("--samples", type=int, default=200)
    args = parser.parse_args(argv)
    scenario = load_polishing_scenario(resolve_shipped(args.scenario, "scenario"))
    scenario.process = None  # nothing else reads the contact results
    built = MakePolishingDiagram(scenario)
    simulator = Simulator(built.diagram)
    context = simulator.get_mutable_context()
    built.diagram.SetRandomContext(context, RandomGenerator(scenario.seed))
    simulator.Initialize()
    simulator.AdvanceTo(args.start)
    station = next(s for s in built.diagram.GetSystems()
                   if isinstance(s, Diagram) and s.HasSubsystemNamed("plant"))
    plant = station.GetSubsystemByName("plant")
    plant_context = plant.GetMyContextFromRoot(context)
    port = plant.get_contact_results_output_port()
    period, step = scenario.controller.period, scenario.station.plant.time_step
    evaluations, t = [], args.start
    for _ in range(args.samples):
        t += period
        simulator.AdvanceTo(t)
        plant.EvalUniquePeriodicDiscreteUpdate(plant_context)  # the plant's own step's work
        start = time.perf_counter()
        port.Eval(plant_context)
        evaluations.append(time.perf_counter() - start)
    median = statistics.median(evaluations) * 1e6
    print(f"{args.scenario}: the contact results {median:.0f} µs per sample "
          f"({median * step / period:.0f} µs per plant step), median of {args.samples}")


if __name__ == "__main__":
    main()
