"""Scenario files of every kind: read once, typed by their schema, checked by their rules.

A file's `kind` chooses the schema: `polishing` (drake_polish.scenario.polishing.
PolishingScenario) or `dc_motor` (drake_polish.dc_motor.study.DcMotorScenario).
load_scenario and scenario_from_data return a LoadedScenario (checked: loading only
reads); prepare_scenario does what a run needs first (a curved part's mesh, a computed
start, the start check), which the runner then uses as it is.
"""

import dataclasses
from pathlib import Path
from typing import Any, List, Optional

from drake_polish.part import part_warnings
from drake_polish.config_io import data_kind, read_scenario_data, typed_from_data
from drake_polish.dc_motor.study import DcMotorScenario
from drake_polish.errors import ConfigError, ScenarioError
from drake_polish.scenario.polishing import (PolishingScenario, PreparedScenario,
                                             polishing_scenario_from_data,
                                             prepare_polishing_scenario)


@dataclasses.dataclass
class LoadedScenario:
    """A scenario that passed the schema and its rules, ready to run.

    Attributes:
        kind: "polishing" or "dc_motor".
        scenario: the PolishingScenario or DcMotorScenario.
        source: where it came from (a file name, or "" for one built in code).
        warnings: what runs but breaks a guideline (Section 6 rules allowed by the file).
        prepared: a polishing scenario's PreparedScenario, once prepare_scenario has run.
        data: the plain data it was typed from (what a worker process is sent: Drake's
            config structs do not pickle), None for one built in code.
    """
    kind: str
    scenario: Any
    source: str = ""
    warnings: List[str] = dataclasses.field(default_factory=list)
    prepared: Optional[PreparedScenario] = None
    data: Optional[dict] = None


def load_scenario(path: Path) -> LoadedScenario:
    """Reads, types and checks a scenario file of any kind (ScenarioError if it cannot run).
    Writes nothing."""
    return scenario_from_data(read_scenario_data(path), str(path))


def scenario_from_data(data: dict, source: str = "") -> LoadedScenario:
    """Types and checks scenario data of any kind (a file's, or a sweep's resolved run)."""
    kind = data_kind(data, source)
    if kind == "dc_motor":
        scenario = typed_from_data(data, DcMotorScenario, source)
        try:
            scenario.validate()
        except ConfigError as error:
            raise ScenarioError(error.reason, file=source, key=error.key,
                                value=error.value) from error
        return LoadedScenario(kind, scenario, source, [], data=data)
    scenario, warnings = polishing_scenario_from_data(data, source)
    return LoadedScenario(kind, scenario, source, warnings, data=data)


def prepare_scenario(loaded: LoadedScenario) -> LoadedScenario:
    """The scenario with what its run needs first (prepare_polishing_scenario: the part's
    mesh, a computed start, the start check; ScenarioError if the geometry cannot run).
    A DC-motor scenario needs nothing."""
    if loaded.kind != "polishing" or loaded.prepared is not None:
        return loaded
    prepared = prepare_polishing_scenario(loaded.scenario, loaded.source)
    # What only the prepared part tells: a user's file kept at its own (fine) triangles.
    station = loaded.scenario.station
    part = [f"{loaded.source}: station.part.{w}" if loaded.source else f"station.part.{w}"
            for w in part_warnings(station.part, station.plate_support.half_size)]
    return dataclasses.replace(loaded, prepared=prepared, warnings=loaded.warnings + part)


def _load_kind(path: Path, kind: str, what: str):
    """Reads a file that must be of `kind` (refused before it is typed if it is not)."""
    data = read_scenario_data(path)
    found = data_kind(data, str(path))
    if found != kind:
        raise ScenarioError(f"{found!r} is not {what}", file=path, key="kind", value=found)
    return scenario_from_data(data, str(path))


def load_polishing_scenario(path: Path) -> PolishingScenario:
    """Reads and checks a polishing scenario file (ScenarioError if it cannot run)."""
    return _load_kind(path, "polishing", "a polishing scenario").scenario


def load_dc_motor_scenario(path: Path) -> DcMotorScenario:
    """Reads and checks a DC-motor scenario file (ScenarioError naming the file, the key
    and the value)."""
    return _load_kind(path, "dc_motor", "a DC motor scenario").scenario


__all__ = ["LoadedScenario", "load_dc_motor_scenario", "load_polishing_scenario",
           "load_scenario", "prepare_scenario", "scenario_from_data"]
