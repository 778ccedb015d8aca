"""Scenarios: the one reader of a scenario file of every kind, and the polishing scenario.

    polishing   PolishingScenario (its schema, embedding the controller section of
                drake_polish.config_io.controller_section), its rules, prepare (the part,
                the start, a planned path)
    dwell_plan  process.plan solved along the planned path: the profile of force and
                feed whose predicted removal matches process.target
    files       a file of any kind (polishing, dc_motor) read, typed, checked:
                load_scenario, scenario_from_data, prepare_scenario, LoadedScenario
    reference   docs/scenario_reference.md, generated from the config dataclasses
                (`python3 -m drake_polish.scenario.reference` rewrites it)
    probe       each key's range, asked of the real checks (the reference quotes it)
    footprint   the tool's measured footprint kept for a raster's `spacing: auto`

Built on drake_polish.config_io (reading, typing, merge, shipped names), which the
controller process loads without this package (it imports the simulator).
"""

from drake_polish.scenario.files import (LoadedScenario, load_dc_motor_scenario,
                                         load_polishing_scenario, load_scenario,
                                         prepare_scenario, scenario_from_data)
from drake_polish.scenario.polishing import (DESIGN_F_RC_HZ, PhaseConfig, PolishingScenario,
                                             PreparedScenario, check_polishing_scenario,
                                             polishing_scenario_from_data,
                                             prepare_polishing_scenario,
                                             removal_sample_period,
                                             validate_polishing_scenario)

__all__ = ["DESIGN_F_RC_HZ", "LoadedScenario", "PhaseConfig", "PolishingScenario",
           "PreparedScenario", "check_polishing_scenario", "load_dc_motor_scenario",
           "load_polishing_scenario", "load_scenario", "polishing_scenario_from_data",
           "prepare_polishing_scenario", "prepare_scenario", "removal_sample_period",
           "scenario_from_data", "validate_polishing_scenario"]
