"""Scenario files of every kind: read once, typed by their schema, checked by their rules.

A file's `kind` chooses the schema: `polishing` (drake_polish.scenario.PolishingScenario)
or `dc_motor` (drake_polish.experiments.dc_motor_study.DcMotorScenario). load_scenario and
scenario_from_data return a LoadedScenario, which the runner uses as it is (it is checked).
"""

import dataclasses
from pathlib import Path
from typing import Any, List

from drake_polish.errors import ScenarioError, UsageError
from drake_polish.scenario import (data_kind, polishing_scenario_from_data, read_scenario_data,
                                   typed_from_data)


@dataclasses.dataclass
class LoadedScenario:
    """A scenario that passed the schema and its rules, ready to run.

    Attributes:
        kind: "polishing" or "dc_motor".
        scenario: the PolishingScenario or DcMotorScenario.
        source: where it came from (a file name, or "" for one built in code).
        warnings: what runs but breaks a guideline (Section 6 rules allowed by the file).
    """
    kind: str
    scenario: Any
    source: str = ""
    warnings: List[str] = dataclasses.field(default_factory=list)


def packaged_scenarios_dir() -> Path:
    """The folder of the shipped scenario files (diagrams/)."""
    from drake_polish.model_paths import scenarios_dir
    return scenarios_dir()


def resolve_scenario(name, relative_to: Path = None) -> Path:
    """A scenario path as given (or relative to `relative_to`), or the name of a shipped
    one (diagrams/NAME or diagrams/NAME.yaml)."""
    name = str(name)
    candidates = [Path(name)]
    if relative_to is not None and not Path(name).is_absolute():
        candidates.insert(0, Path(relative_to) / name)
    for candidate in candidates:
        if candidate.is_file():
            return candidate
    for candidate in (packaged_scenarios_dir() / name, packaged_scenarios_dir() / f"{name}.yaml"):
        if candidate.is_file():
            return candidate
    shipped = sorted(p.stem for p in packaged_scenarios_dir().glob("*.yaml"))
    raise UsageError(f"no such scenario file (shipped scenarios: {', '.join(shipped)})",
                     file=name)


def load_scenario(path: Path) -> LoadedScenario:
    """Reads, types and checks a scenario file of any kind (ScenarioError if it cannot run)."""
    return scenario_from_data(read_scenario_data(path), str(path))


def scenario_from_data(data: dict, source: str = "") -> LoadedScenario:
    """Types and checks scenario data of any kind (a file's, or a sweep's resolved run)."""
    kind = data_kind(data, source)
    if kind == "dc_motor":
        from drake_polish.experiments.dc_motor_study import DcMotorScenario
        scenario = typed_from_data(data, DcMotorScenario, source)
        try:
            scenario.validate()
        except ValueError as error:
            raise ScenarioError(str(error), file=source) from error
        return LoadedScenario(kind, scenario, source, [])
    scenario, warnings = polishing_scenario_from_data(data, source)
    return LoadedScenario(kind, scenario, source, warnings)
