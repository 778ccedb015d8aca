"""The polishing scenario: what one experiment is, composed of the configs of what it builds.

A scenario file is YAML (`kind: polishing`) with the fields of PolishingScenario; every
field has a default (the paper's Section 8.1 values), so a file sets only what differs.
Its keys, units, defaults and ranges: docs/scenario_reference.md (drake_polish.scenario.
reference). Its controller section (seed, duration, controller, reference, supervisor,
faults) is drake_polish.config_io.controller_section's, whose rules it checks with the
plant step as the sensor's period.

Two steps, each once:

* `polishing_scenario_from_data` (drake_polish.scenario.files reads the file) types the
  data (drake_polish.config_io) and checks it (`check_polishing_scenario`: types, ranges,
  the rules between keys). It only reads: nothing is generated, solved or written.
* `prepare_polishing_scenario(scenario)` does what building needs first: a curved part's
  mesh is generated into the cache, a computed start is solved by inverse kinematics, and
  the start is checked against the part. `drake-polish run` and `sweep` call it for every
  run before anything runs, so that bad geometry is refused in one line with nothing
  written; MakePolishingDiagram calls it when not given one.

Every config's own validate() names its field; this module places it (`station.start` +
`clearance`) and names the file, once (ScenarioError).
"""

import dataclasses
import math
from typing import List, Optional

from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import LeafSystem

from drake_polish.cell import TOOL_FACE_SIDE, arm_joint_count
from drake_polish.config_io import typed_from_data
from drake_polish.config_io.controller_section import ControllerSection, SensorRate
from drake_polish.controller import ControllerConfig, PolishingControllerConfig
from drake_polish.core.design_check import check_design
from drake_polish.core.design_rules import Severity
from drake_polish.errors import ConfigError, ScenarioError, prefixed, require
from drake_polish.scenario.footprint import with_auto_spacing
from drake_polish.start import check_start, solve_start_at
from drake_polish.station import PreparedStation, StationConfig, prepare_station
from drake_polish.station_profiles import apply_station_profile
from drake_polish.station_tool import PAD_HALF_DEPTH, pad_press, pad_sink
from drake_polish.systems.reference import ReferencePathConfig
from drake_polish.systems.removal import ProcessConfig
from drake_polish.systems.sensor_faults import FaultsConfig
from drake_polish.systems.supervisor import SupervisorConfig
from drake_polish.toolpath.plan import PlannedPath, check_on_part, check_reach, plan_path

# The robot controller's bandwidth f_RC the design rules compare with (Section 8.1: about
# 30 Hz, which the simulated joint servo is built to match).
DESIGN_F_RC_HZ = 30.0


@dataclasses.dataclass
class PhaseConfig:
    """A time window over which metrics are reported separately.

    Attributes:
        name: the phase's name in metrics.json and runs.csv (phase.<name>.<metric>).
        t0, t1 (s): the window [t0, t1) of simulated time.
    """
    name: str = ""
    t0: float = 0.0
    t1: float = math.inf


@dataclasses.dataclass
class PolishingScenario:
    """One polishing experiment (Section 8).

    Attributes:
        kind: "polishing" (a DC-motor study says "dc_motor").
        name: short name used in reports.
        description: one paragraph for the README and the metrics.
        seed (-): seeds every random source (sensor noise, faults, the hand's drift).
        duration (s): simulated time.
        station: plant, robot, sensor, part and its support (keyframes).
        controller: the controller.
        reference: Level 2's reference path.
        phases: windows for per-phase metrics (the whole contact phase is always reported).
        supervisor: the safety supervisor's thresholds.
        faults: faults injected on purpose (sensor, communication).
        process: what the surface gets: material removal by Preston's law
            (ProcessConfig; None: no removal map).
        recording_fps (1/s): frames per second of the Meshcat recording.
        simulator: Drake's SimulatorConfig (the plant is discrete, so its integrator settings
            do not matter; target_realtime_rate > 0 paces a run for live viewing).
        simulator.integration_scheme: Drake's integrator for the continuous states (the
            plant is discrete: unused but for the part's support).
        simulator.max_step_size (s): the integrator's largest step.
        simulator.accuracy (-): the integrator's target accuracy (with error control).
        simulator.use_error_control: whether the integrator controls its error.
        simulator.start_time (s): the simulation's initial time.
        simulator.target_realtime_rate (-): paces the simulation at this multiple of real
            time (0: as fast as it goes).
        simulator.publish_every_time_step: Drake's (deprecated by Drake): publish at every
            step.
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
    process: Optional[ProcessConfig] = None
    recording_fps: float = 20.0
    simulator: SimulatorConfig = dataclasses.field(default_factory=SimulatorConfig)

    def controller_section(self) -> ControllerSection:
        """The section of this scenario the controller runs from (its seed, duration,
        controller, reference, supervisor and faults: the same objects, not copies)."""
        return ControllerSection(seed=self.seed, duration=self.duration,
                                 controller=self.controller, reference=self.reference,
                                 supervisor=self.supervisor, faults=self.faults)


# ---------------------------------------------------------------------------------------
# Loading: read, type, check. Nothing is written.

def polishing_scenario_from_data(data: dict, source: str = ""):
    """(scenario, warnings) of polishing scenario data: its station profile's values under
    its own (drake_polish.station_profiles), the schema, then the rules."""
    data = apply_station_profile(data, source)
    scenario = typed_from_data(data, PolishingScenario, source)
    return scenario, check_polishing_scenario(scenario, source)


def check_polishing_scenario(scenario: PolishingScenario, source: str = "") -> List[str]:
    """Raises ScenarioError (naming the file, the key and the value) for a scenario that
    cannot run; returns warnings for what runs but breaks a guideline. Reads, never writes."""
    try:
        validate_polishing_scenario(scenario)
    except ConfigError as error:
        raise ScenarioError(error.reason, file=source, key=error.key,
                            value=error.value) from error
    where = f"{source}: " if source else ""
    warnings = [f"{where}station.{w}" for w in scenario.station.warnings()]
    return warnings + _pad_warnings(scenario, where) + _design_rule_warnings(scenario, source)


def validate_polishing_scenario(scenario: PolishingScenario):
    """ConfigError (the key from the scenario's top) for the first thing that cannot run:
    the run's rules and the station's, then the controller section's (controller, the rate
    rules against the plant step, reference, supervisor, faults, the force reference),
    then the rest."""
    require(scenario.kind == "polishing", "kind", scenario.kind, "is not a polishing scenario")
    section = scenario.controller_section()
    section.validate_run()
    with prefixed("station"):
        scenario.station.validate()
    section.validate_sections(arm_joint_count(),
                              SensorRate.plant_step(scenario.station.plant.time_step))
    if scenario.process is not None:
        with prefixed("process"):
            scenario.process.validate(TOOL_FACE_SIDE)
        period = removal_sample_period(scenario)
        h = scenario.station.plant.time_step
        require(abs(period / h - round(period / h)) <= 1e-9 and round(period / h) >= 1,
                "process.sample_period", period,
                f"is not a whole multiple of the plant step {h} s")
        _check_dwell(scenario)
    _check_pad(scenario)  # after the plan's own bounds: its force.max is a valid press
    if scenario.reference.planned:
        require(scenario.reference.overhang <= 0.5 * TOOL_FACE_SIDE, "reference.overhang",
                scenario.reference.overhang, f"m is more than half the tool's face "
                f"({0.5 * TOOL_FACE_SIDE:g} m): the tool's centre stays over the part")
    for i, phase in enumerate(scenario.phases):
        require(phase.t1 > phase.t0, f"phases[{i}].t1", phase.t1,
                f"must come after t0 = {phase.t0} s")
    require(scenario.recording_fps > 0, "recording_fps", scenario.recording_fps, "must be > 0")
    try:
        ApplySimulatorConfig(scenario.simulator, Simulator(_Nothing()))
    except Exception as e:  # Drake raises RuntimeError naming the bad value.
        raise ConfigError(_first_line(e), key="simulator") from e


# The share of the supervisor's force limit a planned press may reach: the force loop's
# error needs room above it.
PLAN_FORCE_LIMIT_SHARE = 0.8


def _check_dwell(scenario: PolishingScenario):
    """process.plan's rules against the rest of the scenario: a target to aim at, a planned
    path to vary along, a lever the tool's motion gives, and bounds that keep the contact
    and stay inside what the supervisor and the sensor allow."""
    process, plan = scenario.process, scenario.process.plan
    if plan is None:
        return
    require(process.target is not None, "process.plan", plan.kind,
            "needs process.target (the removal to plan for: depth_um or map)")
    require(scenario.reference.planned, "reference.shape", scenario.reference.shape,
            "is not a planned path: a dwell plan varies the force or the feed along a "
            "raster, spiral, boundary or waypoints")
    lever, motion = plan.lever_for(process.tool_motion.kind), process.tool_motion
    require(lever == "force" or (motion.kind != "none" and motion.rpm > 0), "process.plan.lever",
            lever, f"needs a pad that slides by its own motion (process.tool_motion.kind "
            f"{motion.kind}, rpm {motion.rpm:g}): one that only translates removes k_p·p per "
            f"metre whatever its feed, so the feed is no lever; use lever: force, or a rotary "
            f"or orbital tool_motion")
    fz, sup = abs(scenario.controller.level1.fz_ref), scenario.supervisor
    fmin, fmax = plan.force_bounds(scenario.controller.level1.fz_ref)
    keep = max(sup.contact_force, scenario.controller.level1.loss_force_fraction * fz)
    require(fmin > keep, "process.plan.force.min", fmin,
            f"N must be above {keep:g} N, where the contact counts as lost (the supervisor's "
            f"contact_force, Level 1's loss_force_fraction · |fz_ref|)")
    limit = min(sup.force_limit_factor * fz, sup.force_range[2]) if sup.enabled \
        else sup.force_range[2]
    require(fmax <= PLAN_FORCE_LIMIT_SHARE * limit, "process.plan.force.max", fmax,
            f"N must stay within {PLAN_FORCE_LIMIT_SHARE:g} of {limit:g} N, where the "
            f"supervisor stops the robot (force_limit_factor · |fz_ref|, or the sensor's z "
            f"range force_range[2]): the force loop's error needs room")
    require(fmin <= fz <= fmax, "process.plan.force", [fmin, fmax],
            f"must hold |controller.level1.fz_ref| = {fz:g} N, where the tool engages")
    vmin, vmax = plan.speed_bounds(scenario.reference.speed)
    require(vmin <= scenario.reference.speed <= vmax, "process.plan.speed", [vmin, vmax],
            f"must hold reference.speed = {scenario.reference.speed:g} m/s, where the path "
            f"starts and ends")


def largest_press(scenario: PolishingScenario) -> tuple:
    """(the largest press the scenario asks (N), the key that sets it): |fz_ref|, or the
    force.max of a dwell plan that varies the press."""
    press, key = abs(scenario.controller.level1.fz_ref), "controller.level1.fz_ref"
    process = scenario.process
    if process is not None and process.plan is not None \
            and process.plan.lever_for(process.tool_motion.kind) != "feed":
        most = process.plan.force_bounds(scenario.controller.level1.fz_ref)[1]
        if most > press:
            press, key = most, "process.plan.force.max"
    return press, key


def _check_pad(scenario: PolishingScenario):
    """A compliant pad must carry the largest press the scenario asks: sunk through to its
    middle, Drake's pad carries at most pad_press(E, its half depth), 0.785 · E · face area
    (drake_polish.station_tool; a run with 10 kPa at 15 N, 103 % of that, was stopped by
    the supervisor: docs/parts.md)."""
    modulus = scenario.station.tool.pad_modulus
    if modulus is None:
        return
    press, key = largest_press(scenario)
    per_pascal = pad_press(1.0, PAD_HALF_DEPTH, TOOL_FACE_SIDE)
    require(press < modulus * per_pascal, "station.tool.pad_modulus", modulus,
            f"cannot carry the largest press (at most {per_pascal / TOOL_FACE_SIDE ** 2:.3f} × "
            f"modulus × the {TOOL_FACE_SIDE * 1e3:g} mm face's area, sunk through to its "
            f"middle): {press:g} N ({key}) needs at least {math.floor(press / per_pascal) + 1} "
            f"Pa, or a lower press (docs/parts.md, \"A compliant pad\")")


# The share of a pad's half depth beyond which its sink at the largest press warns: what
# is left is all the part's waves and the press's error have before it sinks through.
PAD_SINK_SHARE = 0.7


def _pad_warnings(scenario: PolishingScenario, where: str) -> List[str]:
    """A warning where the largest press sinks the pad more than PAD_SINK_SHARE of its
    half depth (drake_polish.station_tool.pad_sink)."""
    modulus = scenario.station.tool.pad_modulus
    if modulus is None:
        return []
    press, key = largest_press(scenario)
    sink = pad_sink(modulus, press, TOOL_FACE_SIDE)
    if sink <= PAD_SINK_SHARE * PAD_HALF_DEPTH:
        return []
    return [f"{where}station.tool.pad_modulus: {modulus:g} Pa sinks {sink * 1e3:.1f} of its "
            f"{PAD_HALF_DEPTH * 1e3:g} mm at {press:g} N ({key}): a wavy part or the "
            f"press's error may push it through (docs/parts.md, \"A compliant pad\")"]


def removal_sample_period(scenario: PolishingScenario) -> float:
    """How often the removal samples the contact patch (s): process.sample_period, or the
    control period."""
    period = scenario.process.sample_period if scenario.process is not None else None
    return scenario.controller.period if period is None else period


def _first_line(error: Exception) -> str:
    text = str(error).strip()
    return text.splitlines()[0] if text else type(error).__name__


class _Nothing(LeafSystem):
    """A system with nothing in it, to try a SimulatorConfig on."""


def _design_rule_warnings(scenario: PolishingScenario, source: str) -> List[str]:
    """Section 6's frequency rules: refused, or warnings if allow_design_rule_violations."""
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


# ---------------------------------------------------------------------------------------
# Preparing: what building needs, found once before anything runs.

@dataclasses.dataclass
class PreparedScenario:
    """A checked scenario and what building it needs (prepare_polishing_scenario).

    Attributes:
        scenario: the scenario.
        station: the prepared station (joint angles at t = 0, the part's model file).
        path: a planned reference path (drake_polish.toolpath.plan.PlannedPath), None for
            a circle or a point; timed at the dwell plan's feed where it has one.
        dwell: the dwell plan along the path (drake_polish.scenario.dwell_plan.DwellPlan:
            process.plan's profile of force and feed), None without one.
    """
    scenario: PolishingScenario
    station: PreparedStation
    path: Optional[PlannedPath] = None
    dwell: Optional[object] = None

    @property
    def q_initial(self) -> List[float]:
        return list(self.station.q_initial)

    def controller_config(self) -> PolishingControllerConfig:
        """The controller the scenario runs (its reference starts at the tool pose at
        q_initial)."""
        scenario = self.scenario
        trajectory = None if self.path is None else self.path.trajectory()
        if self.dwell is not None:
            trajectory = self.dwell.apply(trajectory)
        return scenario.controller_section().controller_config(
            self.q_initial, scenario.station.plant.time_step, trajectory)

    def with_dwell(self, dwell) -> "PreparedScenario":
        """This scenario along another dwell plan (the path timed at its feed)."""
        path = self.path
        if dwell is not None and dwell.lever != "force":
            path = dataclasses.replace(path, profile=dwell.apply(path.trajectory()).profile)
        return dataclasses.replace(self, path=path, dwell=dwell)


def prepare_polishing_scenario(scenario: PolishingScenario,
                               source: str = "") -> PreparedScenario:
    """Generates the part, solves a computed start, checks the start and plans a planned
    reference path (ScenarioError naming the file, the key and the value). May write the
    part's mesh into the cache. A raster's `spacing: auto` takes the kept footprint's
    (scenario.footprint; refused when none is kept). With process.plan, solves the dwell
    plan along the path (scenario.dwell_plan: the model's, before any simulation)."""
    dwell = None
    try:
        scenario = with_auto_spacing(scenario, source)
        with prefixed("station"):
            station = prepare_station(scenario.station,
                                      scenario.controller.level1.approach_speed)
        path = None
        if scenario.reference.planned:
            station, path = _plan(scenario, station)
        if scenario.process is not None and scenario.process.plan is not None:
            from drake_polish.scenario.dwell_plan import plan_dwell
            dwell = plan_dwell(scenario, path, station.surface)
    except ConfigError as error:
        raise ScenarioError(error.reason, file=source, key=error.key,
                            value=error.value) from error
    except OSError as error:  # the part cache cannot be written
        raise ScenarioError(f"cannot prepare the part: {error}", file=source,
                            key="station.part") from error
    return PreparedScenario(scenario, station, path).with_dwell(dwell)


def _plan(scenario: PolishingScenario, station: PreparedStation):
    """(station, path): the planned path, checked on the part and against the arm's reach,
    and the station with its start at the path's engagement point when the lead-in is
    outside and the start is computed (station.start.clearance): the tool approaches the
    part there, in the band off the target region."""
    reference, config = scenario.reference, scenario.station
    with prefixed("reference"):
        path = plan_path(reference, config, station)
    if reference.lead_in.kind == "outside" and config.start.clearance is not None:
        with prefixed("station"):
            q = solve_start_at(station.q_initial, config.plate_support,
                               config.start.clearance, path.engagement, station.surface,
                               station.rest_height)
            check_start(q, config.plate_support, config.start,
                        scenario.controller.level1.approach_speed, computed=True,
                        surface=station.surface, height=station.rest_height)
        station = dataclasses.replace(station, q_initial=q)
    check_on_part(path)  # its keys are the scenario's own
    with prefixed("reference"):
        check_reach(path, station.q_initial, reference)
    return station, path


__all__ = ["DESIGN_F_RC_HZ", "PhaseConfig", "PolishingScenario", "PreparedScenario",
           "removal_sample_period", "check_polishing_scenario",
           "polishing_scenario_from_data", "prepare_polishing_scenario",
           "validate_polishing_scenario"]
