"""Scenario files: what one experiment is, as dataclasses loaded by yaml_load_typed.

A scenario file is YAML with a `kind` (`polishing` here, `dc_motor` for the Section 5
study) and the fields of PolishingScenario. Every field has a default (the paper's
Section 8.1 values); a file sets only what differs. Unknown keys and wrong types are
errors (Drake's yaml_load_typed is strict).
"""

import dataclasses
import math
from pathlib import Path
from typing import List, Optional

import yaml
from pydrake.common.yaml import yaml_load_typed

from drake_polish.core.switching_gains import SwitchingGainConfig
from drake_polish.station import StationConfig
from drake_polish.systems.force_filter import ForceSensorFilterConfig
from drake_polish.systems.home_task import HomeConfigurationTaskConfig
from drake_polish.systems.reference import ReferencePathConfig
from drake_polish.systems.sliding_mode_task import SlidingModeForceTaskConfig
from drake_polish.systems.tracking_task import TrackingTaskConfig


@dataclasses.dataclass
class ControllerConfig:
    """The paper's controller (Fig. 1) and how it talks to the robot.

    Attributes:
        period: Ts (s), the period of every control system; a whole multiple of the plant
            step. The `period` fields of level1 and level2 are set from it.
        sensor_filter: the 73 Hz first-order filter (its time step is the plant's).
        level1: the sliding-mode force task and its approach phase.
        switching_gain: the switching-gain law (FSG, M1-M5) of Level 1.
        level2: reference tracking.
        level3: the pull toward the home configuration.
        rcond: relative tolerance of the pseudoinverses (Section 7: 0.01).
        communication_delay_samples: whole control periods between the command's
            computation and its arrival at the joint servo (0: the paper's loop).
        allow_design_rule_violations: accept a configuration that breaks Section 6's
            frequency rules, with a warning, instead of refusing it.
    """
    period: float = 0.02
    sensor_filter: ForceSensorFilterConfig = dataclasses.field(
        default_factory=ForceSensorFilterConfig)
    level1: SlidingModeForceTaskConfig = dataclasses.field(
        default_factory=SlidingModeForceTaskConfig)
    switching_gain: SwitchingGainConfig = dataclasses.field(default_factory=SwitchingGainConfig)
    level2: TrackingTaskConfig = dataclasses.field(default_factory=TrackingTaskConfig)
    level3: HomeConfigurationTaskConfig = dataclasses.field(
        default_factory=HomeConfigurationTaskConfig)
    rcond: float = 0.01
    communication_delay_samples: int = 0
    allow_design_rule_violations: bool = False


@dataclasses.dataclass
class PhaseConfig:
    """A time window over which metrics are reported separately (s)."""
    name: str = ""
    t0: float = 0.0
    t1: float = math.inf


@dataclasses.dataclass
class SupervisorConfig:
    """Placeholder filled by the safety issue; see drake_polish.supervisor."""
    enabled: bool = True


@dataclasses.dataclass
class PolishingScenario:
    """One polishing experiment (Section 8).

    Attributes:
        kind: "polishing".
        name: short name used in reports.
        description: one paragraph for the README and the metrics.
        seed: seeds every random source (sensor noise, faults).
        duration: simulated time (s).
        station: plant, robot, sensor, plate contact and support (keyframes).
        controller: the controller.
        reference: Level 2's reference path.
        phases: windows for per-phase metrics (the whole contact phase is always reported).
        recording_fps: frames per second of the Meshcat recording.
    """
    kind: str = "polishing"
    name: str = "polishing"
    description: str = ""
    seed: int = 0
    duration: float = 20.0
    station: StationConfig = dataclasses.field(default_factory=StationConfig)
    controller: ControllerConfig = dataclasses.field(default_factory=ControllerConfig)
    reference: ReferencePathConfig = dataclasses.field(default_factory=ReferencePathConfig)
    phases: List[PhaseConfig] = dataclasses.field(default_factory=list)
    recording_fps: float = 20.0


SCENARIO_KINDS = ("polishing", "dc_motor")


class ScenarioError(ValueError):
    """A scenario that cannot run; the message names the file, the key and the value."""


def load_yaml_typed(path: Path, schema):
    """yaml_load_typed with errors turned into ScenarioError naming the file."""
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"{path}: no such scenario file")
    try:
        return yaml_load_typed(schema=schema, filename=str(path))
    except Exception as e:  # Drake raises RuntimeError for schema and YAML errors.
        message = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise ScenarioError(f"{path}: {message}") from e


def scenario_kind(path: Path) -> str:
    """The `kind` of a scenario file ("polishing" when absent).

    The only key read before the schema is known; everything else is checked by the schema.
    """
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"{path}: no such scenario file")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as e:
        raise ScenarioError(f"{path}: not valid YAML ({str(e).splitlines()[0]})") from e
    if not isinstance(data, dict):
        raise ScenarioError(f"{path}: a scenario must be a YAML mapping, got "
                            f"{type(data).__name__}")
    kind = data.get("kind", "polishing")
    if kind not in SCENARIO_KINDS:
        raise ScenarioError(f"{path}: kind: {kind!r} is not a scenario kind (choose "
                            f"{' or '.join(SCENARIO_KINDS)})")
    return kind


def load_polishing_scenario(path: Path) -> PolishingScenario:
    """Loads and validates a polishing scenario file."""
    scenario = load_yaml_typed(path, PolishingScenario)
    return scenario


def validate_polishing_scenario(scenario: PolishingScenario, source: str = "") -> List[str]:
    """Raises ScenarioError (naming the file, key and value) for a scenario that cannot run;
    returns warnings for what runs but breaks a guideline."""
    where = f"{source}: " if source else ""
    warnings = []

    def fail(key, value, why):
        raise ScenarioError(f"{where}{key}: {value!r} {why}")

    if scenario.kind != "polishing":
        fail("kind", scenario.kind, "is not a polishing scenario")
    if not scenario.duration > 0:
        fail("duration", scenario.duration, "must be > 0 s")
    h = scenario.station.plant.time_step
    if not h > 0:
        fail("station.plant.time_step", h, "must be > 0 s (a discrete plant)")
    Ts = scenario.controller.period
    if not Ts > 0:
        fail("controller.period", Ts, "must be > 0 s")
    ratio = Ts / h
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        fail("controller.period", Ts, f"is not a whole multiple of the plant step {h} s")
    if scenario.controller.communication_delay_samples < 0:
        fail("controller.communication_delay_samples",
             scenario.controller.communication_delay_samples, "must be >= 0")
    for key, config in (("controller.switching_gain", scenario.controller.switching_gain),
                        ("controller.level1", scenario.controller.level1),
                        ("controller.level2", scenario.controller.level2),
                        ("controller.level3", scenario.controller.level3),
                        ("reference", scenario.reference),
                        ("station.plate_support", scenario.station.plate_support)):
        try:
            config.validate()
        except ValueError as e:
            raise ScenarioError(f"{where}{key}: {e}") from e
    if not scenario.recording_fps > 0:
        fail("recording_fps", scenario.recording_fps, "must be > 0")
    return warnings
