"""Scenario files: what one experiment is, as dataclasses loaded by yaml_load_typed.

A scenario file is YAML with a `kind` (`polishing` here, `dc_motor` for the Section 5
study) and the fields of its schema. Every field has a default (the paper's Section 8.1
values); a file sets only what differs.

One path, run once: the file is read into plain data (`read_scenario_data`), Drake's
`yaml_load_typed` is the schema (`typed_from_data`; when it refuses, the offending key is
found by asking it again about the parts), then the schema's cross-field rules run
(`check_polishing_scenario`). drake_polish.experiments.scenarios.load_scenario does this
for every kind and returns a LoadedScenario that the runner uses as it is.
"""

import collections.abc
import dataclasses
import math
import typing
from pathlib import Path
from typing import List, Optional

import yaml
from pydrake.common.yaml import yaml_dump, yaml_load, yaml_load_typed
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import LeafSystem

from drake_polish.core.switching_gains import SwitchingGainConfig, make_gain_law
from drake_polish.errors import ScenarioError
from drake_polish.station import StationConfig, arm_joint_count
from drake_polish.systems.admittance_force_task import AdmittanceForceTaskConfig, impedance_config
from drake_polish.systems.force_filter import ForceSensorFilterConfig
from drake_polish.systems.home_task import HomeConfigurationTaskConfig
from drake_polish.systems.pi_force_task import PIForceTaskConfig
from drake_polish.systems.reference import ReferencePathConfig
from drake_polish.systems.sensor_faults import FaultsConfig
from drake_polish.systems.supervisor import SupervisorConfig
from drake_polish.systems.sliding_mode_task import SlidingModeForceTaskConfig
from drake_polish.systems.tracking_task import TrackingTaskConfig

__all__ = ["ControllerConfig", "PhaseConfig", "PolishingScenario", "ScenarioError",
           "SCENARIO_KINDS", "FORCE_LAWS", "law_label", "load_polishing_scenario",
           "polishing_scenario_from_data",
           "check_polishing_scenario", "validate_polishing_scenario", "read_scenario_data",
           "typed_from_data", "scenario_kind", "data_kind"]


@dataclasses.dataclass
class ControllerConfig:
    """The paper's controller (Fig. 1) and how it talks to the robot.

    Attributes:
        period: Ts (s), the period of every control system; a whole multiple of the plant
            step.
        sensor_filter: the 73 Hz first-order filter (it runs at the sensor's rate: the
            plant step in simulation).
        force_law: Level 1's law once engaged: "sliding_mode" (the paper's; FSG and every
            ASG law, by `switching_gain`), or a baseline: "pi", "admittance", "impedance".
        level1: what every force law shares: Kc, Fz,ref, the sign convention, the approach
            phase and engagement (and Kc is every law's bandwidth budget, 1/Kc).
        switching_gain: the switching-gain law (FSG, M1-M5) of the sliding mode.
        pi: the PI baseline's gains (force_law "pi").
        admittance: the admittance baseline's (force_law "admittance").
        impedance: the impedance baseline's, an admittance with a virtual spring
            (force_law "impedance").
        level2: reference tracking.
        level3: the pull toward the home configuration.
        rcond: relative tolerance of the pseudoinverses (Section 7: 0.01).
        allow_design_rule_violations: accept a configuration that breaks Section 6's
            frequency rules, with a warning, instead of refusing it.
    """
    period: float = 0.02
    sensor_filter: ForceSensorFilterConfig = dataclasses.field(
        default_factory=ForceSensorFilterConfig)
    force_law: str = "sliding_mode"
    level1: SlidingModeForceTaskConfig = dataclasses.field(
        default_factory=SlidingModeForceTaskConfig)
    switching_gain: SwitchingGainConfig = dataclasses.field(default_factory=SwitchingGainConfig)
    pi: PIForceTaskConfig = dataclasses.field(default_factory=PIForceTaskConfig)
    admittance: AdmittanceForceTaskConfig = dataclasses.field(
        default_factory=AdmittanceForceTaskConfig)
    impedance: AdmittanceForceTaskConfig = dataclasses.field(default_factory=impedance_config)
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
# Level 1's laws (controller.force_law), and how reports name them (the sliding mode by its
# switching-gain law: FSG, M1-M5).
FORCE_LAWS = ("sliding_mode", "pi", "admittance", "impedance")
BASELINE_LABELS = {"pi": "PI", "admittance": "admittance", "impedance": "impedance"}
# The robot controller's bandwidth f_RC the design rules compare with (Section 8.1: about
# 30 Hz, which the simulated joint servo is built to match).
DESIGN_F_RC_HZ = 30.0
CONTACT_APPROXIMATIONS = ("lagged", "similar", "sap")
CONTACT_MODELS = ("hydroelastic_with_fallback", "point")


# ---------------------------------------------------------------------------------------
# Reading: YAML text -> plain data -> typed (Drake's yaml_load_typed is the schema).

def law_label(controller: ControllerConfig) -> str:
    """How reports name a controller's Level 1 law: FSG, M1-M5, PI, admittance, impedance."""
    return BASELINE_LABELS.get(controller.force_law, controller.switching_gain.law)


def read_scenario_data(path: Path) -> dict:
    """The scenario file as plain data (a mapping), read and parsed once."""
    path = Path(path)
    if not path.is_file():
        raise ScenarioError("no such scenario file", file=path)
    try:
        data = yaml_load(filename=str(path))
    except UnicodeDecodeError as e:
        raise ScenarioError(f"not a YAML file (not text: {e.reason})", file=path) from e
    except yaml.YAMLError as e:
        raise ScenarioError(f"not valid YAML ({str(e).splitlines()[0]})", file=path) from e
    if not isinstance(data, dict):
        raise ScenarioError(f"a scenario must be a YAML mapping of keys, got "
                            f"{type(data).__name__}", file=path)
    return resolve_part_file(data, path.parent)


def resolve_part_file(data: dict, folder: Path) -> dict:
    """Scenario data with a relative station.part.file taken from `folder` (the folder of
    the file that names it); the data itself is not changed."""
    station = data.get("station")
    part = station.get("part") if isinstance(station, dict) else None
    if not (isinstance(part, dict) and isinstance(part.get("file"), str)
            and not Path(part["file"]).is_absolute()):
        return data
    resolved = dict(part, file=str((Path(folder) / part["file"]).resolve()))
    return dict(data, station=dict(station, part=resolved))


def data_kind(data: dict, source: str = "") -> str:
    """The `kind` of scenario data ("polishing" when absent)."""
    kind = data.get("kind", "polishing")
    if kind not in SCENARIO_KINDS:
        raise ScenarioError(f"{kind!r} is not a scenario kind (choose "
                            f"{' or '.join(SCENARIO_KINDS)})", file=source, key="kind",
                            value=kind)
    return kind


def scenario_kind(path: Path) -> str:
    """The `kind` of a scenario file ("polishing" when absent)."""
    return data_kind(read_scenario_data(path), str(path))


# Keys a file may not set because they follow from another one.
DERIVED_KEYS = {
    "controller.level1.period": "controller.period",
    "controller.level2.period": "controller.period",
    "controller.sensor_filter.time_step": "station.plant.time_step",
}


def typed_from_data(data: dict, schema, source: str = ""):
    """`data` loaded into `schema` by yaml_load_typed; ScenarioError naming the key if not."""
    try:
        return _drake_load(schema, data)
    except Exception as error:  # Drake raises RuntimeError, ValueError or AssertionError.
        key, value, reason = _locate_problem(data, schema, "") or (
            None, None, _first_line(error))
        if key in DERIVED_KEYS:
            reason = f"not settable: it follows from {DERIVED_KEYS[key]}"
        raise ScenarioError(reason, file=source, key=key, value=value) from error


def _drake_load(schema, data):
    return yaml_load_typed(schema=schema, data=yaml_dump(data))


def _first_line(error: Exception) -> str:
    text = str(error).strip()
    return text.splitlines()[0] if text else type(error).__name__


def _field_types(schema) -> Optional[dict]:
    """{name: type} of a dataclass or of a Drake config struct (its __fields__), else None."""
    if dataclasses.is_dataclass(schema):
        return typing.get_type_hints(schema)
    fields = getattr(schema, "__fields__", None)
    if fields is not None:
        return {f.name: f.type for f in fields}
    return None


def _unwrap_optional(t):
    if typing.get_origin(t) is typing.Union:
        args = [a for a in typing.get_args(t) if a is not type(None)]
        if len(args) == 1:
            return args[0], True
    return t, False


def _describe(t) -> str:
    names = {float: "a number", int: "a whole number", bool: "true or false", str: "a string"}
    if t in names:
        return names[t]
    origin = typing.get_origin(t)
    if origin in (list, typing.List):
        return "a list"
    if origin in (dict, collections.abc.Mapping):
        return "a mapping"
    return f"a mapping of {getattr(t, '__name__', str(t))} fields"


def _accepts(t, value) -> bool:
    """Whether yaml_load_typed takes `value` as a `t` (asked of a one-field holder)."""
    default = t() if _field_types(t) is not None else None
    holder = dataclasses.make_dataclass("_Holder", [("v", t, dataclasses.field(
        default_factory=lambda: default))])
    try:
        _drake_load(holder, {"v": value})
        return True
    except Exception:  # whatever Drake refuses it with
        return False


def _locate_problem(value, t, path):
    """(dotted key, value, reason) of the first part of `value` that yaml_load_typed refuses
    as a `t`, or None. Only Drake's loader judges; this walks the schema to name the key."""
    t, optional = _unwrap_optional(t)
    if value is None and optional:
        return None
    where = path or "(top level)"
    fields = _field_types(t)
    if fields is not None:
        if not isinstance(value, collections.abc.Mapping):
            return where, value, f"{value!r} should be {_describe(t)}"
        for key, item in value.items():
            full = f"{path}.{key}" if path else str(key)
            if key not in fields:
                return full, None, f"unknown key (known here: {', '.join(sorted(fields))})"
            problem = _locate_problem(item, fields[key], full)
            if problem:
                return problem
        return None
    origin, args = typing.get_origin(t), typing.get_args(t)
    if origin in (list, typing.List):
        if not isinstance(value, list):
            return where, value, f"{value!r} should be a list"
        for i, item in enumerate(value):
            problem = _locate_problem(item, args[0], f"{path}[{i}]")
            if problem:
                return problem
        return None
    if origin in (dict, collections.abc.Mapping):
        if not isinstance(value, collections.abc.Mapping):
            return where, value, f"{value!r} should be a mapping"
        for key, item in value.items():
            problem = _locate_problem(item, args[1], f"{path}.{key}")
            if problem:
                return problem
        return None
    if _accepts(t, value):
        return None
    return where, value, f"{value!r} should be {_describe(t)}"


# ---------------------------------------------------------------------------------------
# Loading a polishing scenario (every kind: drake_polish.experiments.scenarios).

def polishing_scenario_from_data(data: dict, source: str = ""):
    """(scenario, warnings) of polishing scenario data: the schema, then the rules."""
    scenario = typed_from_data(data, PolishingScenario, source)
    return scenario, check_polishing_scenario(scenario, source)


def load_polishing_scenario(path: Path) -> PolishingScenario:
    """Loads and checks a polishing scenario file (ScenarioError if it cannot run)."""
    data = read_scenario_data(path)
    kind = data_kind(data, str(path))
    if kind != "polishing":
        raise ScenarioError(f"{kind!r} is not a polishing scenario", file=path, key="kind",
                            value=kind)
    return polishing_scenario_from_data(data, str(path))[0]


# ---------------------------------------------------------------------------------------
# The polishing scenario's cross-field rules.

def check_polishing_scenario(scenario: PolishingScenario, source: str = "") -> List[str]:
    """Raises ScenarioError (naming the file, key and value) for a scenario that cannot run;
    returns warnings for what runs but breaks a guideline."""
    def fail(key, value, why):
        raise ScenarioError(f"{value!r} {why}", file=source, key=key, value=value)

    if scenario.kind != "polishing":
        fail("kind", scenario.kind, "is not a polishing scenario")
    if not (scenario.duration > 0 and math.isfinite(scenario.duration)):
        fail("duration", scenario.duration, "must be a finite number > 0 s")
    if not 0 <= scenario.seed < 2 ** 32:
        fail("seed", scenario.seed, "must be a whole number in [0, 2^32)")
    _check_plant_and_rates(scenario, fail)
    if not 0 <= scenario.controller.rcond < 1:
        fail("controller.rcond", scenario.controller.rcond, "must lie in [0, 1)")
    if scenario.controller.force_law not in FORCE_LAWS:
        fail("controller.force_law", scenario.controller.force_law,
             f"is not a force law (choose one of {', '.join(FORCE_LAWS)})")
    try:
        make_gain_law(scenario.controller.switching_gain, 3)  # e.g. one weight per constraint
    except ValueError as e:
        raise ScenarioError(str(e), file=source, key="controller.switching_gain") from e
    for key, config in (("controller.level1", scenario.controller.level1),
                        ("controller.pi", scenario.controller.pi),
                        ("controller.admittance", scenario.controller.admittance),
                        ("controller.impedance", scenario.controller.impedance),
                        ("controller.level2", scenario.controller.level2),
                        ("controller.level3", scenario.controller.level3),
                        ("reference", scenario.reference),
                        ("station.plate_support", scenario.station.plate_support),
                        ("supervisor", scenario.supervisor),
                        ("faults", scenario.faults),
                        ("station.servo", scenario.station.servo),
                        ("station.start", scenario.station.start),
                        ("station.sensor", scenario.station.sensor)):
        try:
            config.validate()
        except ValueError as e:
            raise ScenarioError(str(e), file=source, key=key) from e
    if not scenario.recording_fps > 0:
        fail("recording_fps", scenario.recording_fps, "must be > 0")
    n = arm_joint_count()
    for key, q in (("station.q_initial", scenario.station.q_initial),
                   ("controller.level3.q0", scenario.controller.level3.q0)):
        if len(q) != n:
            fail(key, list(q), f"needs {n} joint angles")
    part_warnings = _check_part(scenario, source)
    _check_start(scenario, source)
    try:
        ApplySimulatorConfig(scenario.simulator, Simulator(_Nothing()))
    except Exception as e:  # Drake raises RuntimeError naming the bad value.
        raise ScenarioError(_first_line(e), file=source, key="simulator") from e
    return part_warnings + _check_design_rules(scenario, source)


def _check_part(scenario: PolishingScenario, source: str) -> List[str]:
    """The part's shape, and what of the plate support applies to it; a warning for a
    grid coarser than the part_resolution sweep supports."""
    from drake_polish.part import FACETS_PER_RADIUS, part_model_file
    station = scenario.station
    try:
        station.part.validate(station.plate_support.half_size)
        if station.part.curved:
            # Reads a user's mesh and generates the part (once: it is cached), so that a
            # part that cannot be made is refused here, not half-way into building.
            part_model_file(station.part, station.plate_support.half_size)
            station.surface()
    except (ValueError, OSError, IndexError) as e:
        # The part's messages start with the key they are about: name it once.
        key, _, why = str(e).partition(" ")
        if not key.startswith("station.part."):
            key, why = "station.part", str(e)
        raise ScenarioError(why, file=source, key=key.rstrip(":")) from e
    if station.part.curved:
        support = station.plate_support
        if support.corner_held():
            lifted = [k.time for k in support.keyframes if k.lift > 0]
            raise ScenarioError(
                "a curved part cannot be lifted at a corner nor held by a hand: the hanging-"
                "sheet model is a flat sheet's (drop the keyframes' lift and "
                "plate_support.hand, or use station.part.shape: flat)", file=source,
                key="station.plate_support", value={"lift_at": lifted})
    part = station.part
    if part.curved and part.shape != "mesh" and part.resolution is not None \
            and part.resolution > part.smallest_radius() / FACETS_PER_RADIUS:
        where = f"{source}: " if source else ""
        return [f"{where}station.part.resolution {part.resolution:g} m is coarser than the "
                f"radius / {FACETS_PER_RADIUS:g} = {part.smallest_radius() / FACETS_PER_RADIUS:.4f}"
                f" m the part_resolution sweep supports: the facets may show in the force"]
    return []


def _check_start(scenario: PolishingScenario, source: str):
    """The tool against the part at t = 0 (drake_polish.start): not inside it, not too far."""
    from drake_polish.start import StartError, check_start, initial_positions
    station = scenario.station
    try:
        check_start(initial_positions(station), station.plate_support, station.start,
                    scenario.controller.level1.approach_speed,
                    computed=station.start.clearance is not None, surface=station.surface(),
                    height=station.part_rest_height())
    except StartError as e:
        raise ScenarioError(str(e), file=source, key=e.key, value=e.value) from e


def _check_plant_and_rates(scenario: PolishingScenario, fail):
    """The plant's contact settings, its step, the control period and the filter's cutoff."""
    plant = scenario.station.plant
    if plant.discrete_contact_approximation not in CONTACT_APPROXIMATIONS:
        fail("station.plant.discrete_contact_approximation", plant.discrete_contact_approximation,
             f"is not one of {', '.join(CONTACT_APPROXIMATIONS)} (the joint servo's PD needs "
             f"a SAP-based approximation)")
    if plant.contact_model not in CONTACT_MODELS:
        fail("station.plant.contact_model", plant.contact_model,
             f"is not one of {', '.join(CONTACT_MODELS)}")
    h = plant.time_step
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


def validate_polishing_scenario(scenario: PolishingScenario, source: str = "") -> List[str]:
    """The same as check_polishing_scenario (the name earlier releases used)."""
    return check_polishing_scenario(scenario, source)


class _Nothing(LeafSystem):
    """A system with nothing in it, to try a SimulatorConfig on."""


def _check_design_rules(scenario: PolishingScenario, source: str) -> List[str]:
    """Section 6's frequency rules: refused, or warnings if allow_design_rule_violations."""
    from drake_polish.core.design import Severity, check_design
    ctrl = scenario.controller
    where = f"{source}: " if source else ""
    violations = check_design(
        ctrl.period, ctrl.sensor_filter.cutoff_hz, DESIGN_F_RC_HZ, list(ctrl.level1.kc),
        ctrl.level2.k_tv, ctrl.level2.k_tp, ctrl.level3.k3v, ctrl.level3.k3p,
        plant_step=scenario.station.plant.time_step)
    errors = [v for v in violations if v.severity == Severity.ERROR]
    warnings = [f"{where}Section 6 rule {v.rule}: {v.message}" for v in violations
                if v.severity != Severity.ERROR]
    if errors and not ctrl.allow_design_rule_violations:
        v = errors[0]
        raise ScenarioError(f"Section 6 rule {v.rule} is broken: {v.message} (set "
                            f"controller.allow_design_rule_violations: true to run anyway)",
                            file=source, key="controller")
    warnings += [f"{where}Section 6 rule {v.rule} is broken (allowed): {v.message}"
                 for v in errors]
    return warnings
