"""Scenario files: what one experiment is, as dataclasses loaded by yaml_load_typed.

A scenario file is YAML with a `kind` (`polishing` here, `dc_motor` for the Section 5
study) and the fields of PolishingScenario. Every field has a default (the paper's
Section 8.1 values); a file sets only what differs. Unknown keys and wrong types are
errors (Drake's yaml_load_typed is strict).
"""

import dataclasses
import math
import typing
from pathlib import Path
from typing import List

import yaml
from pydrake.common.yaml import yaml_load_typed
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import LeafSystem

from drake_polish.core.switching_gains import SwitchingGainConfig, make_gain_law
from drake_polish.station import StationConfig
from drake_polish.systems.force_filter import ForceSensorFilterConfig
from drake_polish.systems.home_task import HomeConfigurationTaskConfig
from drake_polish.systems.reference import ReferencePathConfig
from drake_polish.systems.sensor_faults import FaultsConfig
from drake_polish.systems.supervisor import SupervisorConfig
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
    allow_design_rule_violations: bool = False


@dataclasses.dataclass
class PhaseConfig:
    """A time window over which metrics are reported separately (s)."""
    name: str = ""
    t0: float = 0.0
    t1: float = math.inf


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
        supervisor: the safety supervisor's thresholds.
        faults: faults injected on purpose (sensor, communication).
        recording_fps: frames per second of the Meshcat recording.
        simulator: Drake's SimulatorConfig (the plant is discrete, so its integrator settings
            do not matter; target_realtime_rate > 0 paces a run for live viewing).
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
    supervisor: SupervisorConfig = dataclasses.field(default_factory=SupervisorConfig)
    faults: FaultsConfig = dataclasses.field(default_factory=FaultsConfig)
    recording_fps: float = 20.0
    simulator: SimulatorConfig = dataclasses.field(default_factory=SimulatorConfig)


SCENARIO_KINDS = ("polishing", "dc_motor")
# The robot controller's bandwidth f_RC the design rules compare with (Section 8.1: about
# 30 Hz, which the simulated joint servo is built to match).
DESIGN_F_RC_HZ = 30.0
CONTACT_APPROXIMATIONS = ("lagged", "similar", "sap")
CONTACT_MODELS = ("hydroelastic_with_fallback", "point")


class ScenarioError(ValueError):
    """A scenario that cannot run; the message names the file, the key and the value."""


def _fields(schema):
    """{name: type} of a dataclass or of a Drake config struct (its __fields__)."""
    if dataclasses.is_dataclass(schema):
        return typing.get_type_hints(schema)
    fields = getattr(schema, "__fields__", None)
    if fields is not None:
        return {f.name: f.type for f in fields}
    return None


def _type_name(t) -> str:
    return getattr(t, "__name__", None) or str(t).replace("typing.", "")


def check_yaml_against_schema(data, schema, path: str = ""):
    """The first mismatch between parsed YAML `data` and `schema`, as "key: problem", or None.

    Names the dotted key and the offending value, which Drake's own errors do not always do.
    """
    origin = typing.get_origin(schema)
    args = typing.get_args(schema)
    where = path or "(top level)"
    if origin is typing.Union:  # Optional[X]
        if data is None and type(None) in args:
            return None
        schema = next(a for a in args if a is not type(None))
        return check_yaml_against_schema(data, schema, path)
    if origin in (list, typing.List):
        if not isinstance(data, list):
            return f"{where}: {data!r} should be a list"
        for i, item in enumerate(data):
            problem = check_yaml_against_schema(item, args[0] if args else object, f"{path}[{i}]")
            if problem:
                return problem
        return None
    if schema is float:
        if isinstance(data, bool) or not isinstance(data, (int, float)):
            return f"{where}: {data!r} should be a number"
        return None
    if schema is int:
        if isinstance(data, bool) or not isinstance(data, int):
            return f"{where}: {data!r} should be a whole number"
        return None
    if schema is bool:
        return None if isinstance(data, bool) else f"{where}: {data!r} should be true or false"
    if schema is str:
        return None if isinstance(data, str) else f"{where}: {data!r} should be a string"
    fields = _fields(schema)
    if fields is None:
        return None
    if not isinstance(data, dict):
        return f"{where}: {data!r} should be a mapping of {_type_name(schema)} fields"
    for key, value in data.items():
        if key not in fields:
            known = ", ".join(sorted(fields))
            return f"{(path + '.') if path else ''}{key}: unknown key (known here: {known})"
        problem = check_yaml_against_schema(value, fields[key], f"{path}.{key}" if path else key)
        if problem:
            return problem
    return None


def load_yaml_typed(path: Path, schema):
    """yaml_load_typed with errors turned into ScenarioError naming the file, key and value."""
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"{path}: no such scenario file")
    data = _read_yaml_mapping(path)
    problem = check_yaml_against_schema(data, schema)
    if problem:
        raise ScenarioError(f"{path}: {problem}")
    try:
        return yaml_load_typed(schema=schema, filename=str(path))
    except Exception as e:  # Drake raises RuntimeError for schema and YAML errors.
        message = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise ScenarioError(f"{path}: {message}") from e


def _read_yaml_mapping(path: Path) -> dict:
    try:
        data = yaml.safe_load(path.read_text())
    except UnicodeDecodeError as e:
        raise ScenarioError(f"{path}: not a YAML file (not text: {e.reason})") from e
    except yaml.YAMLError as e:
        raise ScenarioError(f"{path}: not valid YAML ({str(e).splitlines()[0]})") from e
    if not isinstance(data, dict):
        raise ScenarioError(f"{path}: a scenario must be a YAML mapping of keys, got "
                            f"{type(data).__name__}")
    return data


def scenario_kind(path: Path) -> str:
    """The `kind` of a scenario file ("polishing" when absent).

    The only key read before the schema is known; everything else is checked by the schema.
    """
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"{path}: no such scenario file")
    kind = _read_yaml_mapping(path).get("kind", "polishing")
    if kind not in SCENARIO_KINDS:
        raise ScenarioError(f"{path}: kind: {kind!r} is not a scenario kind (choose "
                            f"{' or '.join(SCENARIO_KINDS)})")
    return kind


def load_polishing_scenario(path: Path) -> PolishingScenario:
    """Loads and validates a polishing scenario file (ScenarioError if it cannot run)."""
    scenario = load_yaml_typed(path, PolishingScenario)
    validate_polishing_scenario(scenario, str(path))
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
    if not (scenario.duration > 0 and math.isfinite(scenario.duration)):
        fail("duration", scenario.duration, "must be a finite number > 0 s")
    if not 0 <= scenario.seed < 2 ** 32:
        fail("seed", scenario.seed, "must be a whole number in [0, 2^32)")
    plant = scenario.station.plant
    if plant.discrete_contact_approximation not in CONTACT_APPROXIMATIONS:
        fail("station.plant.discrete_contact_approximation", plant.discrete_contact_approximation,
             f"is not one of {', '.join(CONTACT_APPROXIMATIONS)} (the joint servo's PD needs "
             f"a SAP-based approximation)")
    if plant.contact_model not in CONTACT_MODELS:
        fail("station.plant.contact_model", plant.contact_model,
             f"is not one of {', '.join(CONTACT_MODELS)}")
    h = scenario.station.plant.time_step
    if not h > 0:
        fail("station.plant.time_step", h, "must be > 0 s (a discrete plant)")
    Ts = scenario.controller.period
    if not Ts > 0:
        fail("controller.period", Ts, "must be > 0 s")
    ratio = Ts / h
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        fail("controller.period", Ts, f"is not a whole multiple of the plant step {h} s")
    cutoff = scenario.controller.sensor_filter.cutoff_hz
    if not 0 < cutoff < 0.5 / h:
        fail("controller.sensor_filter.cutoff_hz", cutoff,
             f"must lie in (0, {0.5 / h:g}) Hz, below the Nyquist frequency of the plant step")
    if not 0 <= scenario.controller.rcond < 1:
        fail("controller.rcond", scenario.controller.rcond, "must lie in [0, 1)")
    try:
        make_gain_law(scenario.controller.switching_gain, 3)  # e.g. one weight per constraint
    except ValueError as e:
        raise ScenarioError(f"{where}controller.switching_gain: {e}") from e
    for key, config in (("controller.switching_gain", scenario.controller.switching_gain),
                        ("controller.level1", scenario.controller.level1),
                        ("controller.level2", scenario.controller.level2),
                        ("controller.level3", scenario.controller.level3),
                        ("reference", scenario.reference),
                        ("station.plate_support", scenario.station.plate_support),
                        ("supervisor", scenario.supervisor),
                        ("faults", scenario.faults),
                        ("station.servo", scenario.station.servo),
                        ("station.sensor", scenario.station.sensor)):
        try:
            config.validate()
        except ValueError as e:
            raise ScenarioError(f"{where}{key}: {e}") from e
    if not scenario.recording_fps > 0:
        fail("recording_fps", scenario.recording_fps, "must be > 0")
    if len(scenario.station.q_initial) != 7:
        fail("station.q_initial", list(scenario.station.q_initial), "needs 7 joint angles")
    if len(scenario.controller.level3.q0) != 7:
        fail("controller.level3.q0", list(scenario.controller.level3.q0), "needs 7 joint angles")
    try:
        ApplySimulatorConfig(scenario.simulator, Simulator(_Nothing()))
    except Exception as e:  # Drake raises RuntimeError naming the bad value.
        raise ScenarioError(f"{where}simulator: {str(e).splitlines()[0]}") from e
    warnings += _check_design_rules(scenario, where)
    return warnings


class _Nothing(LeafSystem):
    """A system with nothing in it, to try a SimulatorConfig on."""


def _check_design_rules(scenario: PolishingScenario, where: str) -> List[str]:
    """Section 6's frequency rules: refused, or warnings if allow_design_rule_violations."""
    from drake_polish.core.design import Severity, check_design
    ctrl = scenario.controller
    violations = check_design(
        ctrl.period, ctrl.sensor_filter.cutoff_hz, DESIGN_F_RC_HZ, list(ctrl.level1.kc),
        ctrl.level2.k_tv, ctrl.level2.k_tp, ctrl.level3.k3v, ctrl.level3.k3p,
        plant_step=scenario.station.plant.time_step)
    errors = [v for v in violations if v.severity == Severity.ERROR]
    warnings = [f"{where}Section 6 rule {v.rule}: {v.message}" for v in violations
                if v.severity != Severity.ERROR]
    if errors and not ctrl.allow_design_rule_violations:
        v = errors[0]
        raise ScenarioError(f"{where}controller: Section 6 rule {v.rule} is broken: {v.message} "
                            f"(set controller.allow_design_rule_violations: true to run anyway)")
    warnings += [f"{where}Section 6 rule {v.rule} is broken (allowed): {v.message}"
                 for v in errors]
    return warnings
