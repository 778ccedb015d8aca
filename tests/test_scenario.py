"""Scenario files: every shipped one loads; bad input gets one clear line and exit status 2."""

import subprocess
import sys

import pytest

from drake_polish.cli import main
from drake_polish.model_paths import scenarios_dir
from drake_polish.errors import ScenarioError
from drake_polish.config_io import scenario_kind
from drake_polish.scenario import check_polishing_scenario, load_polishing_scenario

SHIPPED = sorted(scenarios_dir().glob("*.yaml"))
AUTHORS_GAINS = {name: ["Section 6 rule level2_damping", "Section 6 rule level3_damping"]
                 for name in ("authors_smc", "authors_pid")}


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_every_shipped_scenario_loads_and_validates(path):
    """Each file in diagrams/ loads with its schema and passes validation."""
    if scenario_kind(path) == "dc_motor":
        from drake_polish.scenario import load_dc_motor_scenario
        load_dc_motor_scenario(path)
    else:
        scenario = load_polishing_scenario(path)
        warnings = check_polishing_scenario(scenario, str(path))
        if path.stem in AUTHORS_GAINS:
            # The authors' Levels 2 and 3 are underdamped by Section 6's rule: warned, kept.
            assert [w.split(": ")[1] for w in warnings] == AUTHORS_GAINS[path.stem]
        else:
            assert warnings == []


def test_comparison_files_differ_only_in_the_law():
    """comparison_fsg and comparison_asg are the same experiment but for the gain law."""
    fsg = load_polishing_scenario(scenarios_dir() / "comparison_fsg.yaml")
    asg = load_polishing_scenario(scenarios_dir() / "comparison_asg.yaml")
    assert fsg.controller.switching_gain.law == "FSG"
    assert asg.controller.switching_gain.law == "M5"
    assert asg.controller.switching_gain.u_plus == fsg.controller.switching_gain.u_plus == 0.84
    assert list(asg.controller.switching_gain.weights) == [0.01, 1.0, 1.0]
    fsg.controller.switching_gain = asg.controller.switching_gain
    fsg.name, fsg.description = asg.name, asg.description
    assert repr(fsg) == repr(asg)


@pytest.mark.parametrize("law", ["admittance", "pi", "impedance"])
def test_baseline_comparison_files_differ_only_in_the_force_law(law):
    """comparison_<baseline> is comparison_fsg but for controller.force_law (its gains by the
    design rule: nothing tuned per scenario)."""
    fsg = load_polishing_scenario(scenarios_dir() / "comparison_fsg.yaml")
    baseline = load_polishing_scenario(scenarios_dir() / f"comparison_{law}.yaml")
    assert fsg.controller.force_law == "sliding_mode" and baseline.controller.force_law == law
    assert getattr(baseline.controller, law) == getattr(type(baseline.controller)(), law)
    baseline.controller.force_law = "sliding_mode"
    baseline.controller.switching_gain = fsg.controller.switching_gain
    baseline.name, baseline.description = fsg.name, fsg.description
    assert repr(baseline) == repr(fsg)


def test_unknown_force_law_is_refused_naming_the_key(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("controller:\n  force_law: pid\n")
    with pytest.raises(ScenarioError, match="controller.force_law.*'pid' is not a force law"):
        load_polishing_scenario(path)


def test_bad_baseline_gains_are_refused_naming_the_key(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("controller:\n  force_law: pi\n  pi: {kp: [0.001, 0.1]}\n")
    with pytest.raises(ScenarioError, match=r"controller.pi.kp: \[0.001, 0.1\] needs three positive"):
        load_polishing_scenario(path)


BAD = {
    "unknown_key": ("kind: polishing\nduratoin: 5\n", "duratoin: unknown key"),
    "nested_unknown_key": ("controller:\n  level1:\n    kcc: [1, 2, 3]\n",
                           "controller.level1.kcc: unknown key"),
    "wrong_type": ("duration: five\n", "duration: 'five' should be a number"),
    "wrong_type_in_list": ("phases:\n  - {name: a, t0: x}\n", "phases[0].t0: 'x'"),
    "not_yaml": ("kind: polishing\n  duration: [1\n", "not valid YAML"),
    "not_a_mapping": ("- 1\n- 2\n", "must be a YAML mapping"),
    "zero_gain": ("controller:\n  switching_gain: {law: FSG, u_plus: 0.0}\n",
                  "controller.switching_gain.u_plus: 0.0 must be > 0 for switching gain law FSG"),
    "negative_mu": ("controller:\n  switching_gain: {law: M5, mu: -1.0}\n",
                    "controller.switching_gain.mu: -1.0 must be > 0"),
    "negative_kc": ("controller:\n  level1: {kc: [0.15, -0.1, 0.15]}\n", "controller.level1.kc: [0.15, -0.1, 0.15] needs three positive"),
    "period_not_multiple": ("controller: {period: 0.021}\n",
                            "controller.period: 0.021 is not a whole multiple of the plant step"),
    "design_rule_f_sm": ("controller: {period: 0.01}\n",
                         "Section 6 rule f_sm_below_f_rc is broken"),
    "design_rule_kc": ("controller:\n  level1: {kc: [0.05, 0.05, 0.05]}\n",
                       "Section 6 rule level1_bandwidth is broken"),
    "unknown_law": ("controller:\n  switching_gain: {law: M9}\n", "controller.switching_gain.law: 'M9' is not a switching gain law"),
    "filter_above_nyquist": ("controller: {sensor_filter: {cutoff_hz: 300}}\n",
                             "controller.sensor_filter.cutoff_hz: 300.0 must lie in (0, 200) Hz"),
    "two_weights": ("controller:\n  switching_gain: {weights: [0.01, 1.0]}\n",
                    "controller.switching_gain.weights: [0.01, 1.0] has 2 entries for 3 constraints"),
    "negative_seed": ("seed: -1\n", "seed: -1 must be a whole number"),
    "bad_approximation": ("station: {plant: {discrete_contact_approximation: bogus}}\n",
                          "discrete_contact_approximation: 'bogus' is not one of"),
    "bad_integrator": ("simulator: {integration_scheme: bogus}\n", "simulator: Unknown"),
    "rcond": ("controller: {rcond: 1.5}\n", "controller.rcond: 1.5 must lie in [0, 1)"),
    "held_corner": ("station: {plate_support: {held_corner: [0, 0]}}\n", "held_corner"),
    "keyframe_offset": ("station: {plate_support: {keyframes: [{time: 0, offset: [0, 0]}]}}\n",
                        "station.plate_support.keyframes[0].offset: [0.0, 0.0] needs [x, y, z]"),
    "zero_fz_ref": ("controller: {level1: {fz_ref: 0}}\n", "controller.level1.fz_ref: 0.0 must be a non-zero press"),
    "pulling_fz_ref": ("controller: {level1: {fz_ref: 20.0}}\n",
                       "controller.level1.fz_ref: 20.0 pulls the tool away from the part: in "
                       "the sensor's convention (the force the part applies to the tool, along "
                       "the tool's z) a press is negative (fz_ref: -15.0 presses with 15 N)"),
    "fz_ref_beyond_the_sensor": ("controller: {level1: {fz_ref: -200}}\n",
                                 "controller.level1.fz_ref: -200.0 is beyond the sensor's z "
                                 "range supervisor.force_range[2] = 100 N"),
    "sensor_range_below_fz_ref": ("supervisor: {force_range: [25, 25, 10]}\n",
                                  "controller.level1.fz_ref: -15.0 is beyond the sensor's z "
                                  "range supervisor.force_range[2] = 10 N"),
    "force_limit_at_the_press": ("supervisor: {force_limit_factor: 0.9}\n",
                                 "supervisor.force_limit_factor: 0.9 must be > 1: the "
                                 "supervisor stops the robot beyond force_limit_factor"),
    "nan_fz_ref": ("controller: {level1: {fz_ref: .nan}}\n",
                   "controller.level1.fz_ref: nan must be a number of N"),
    "infinite_duration": ("duration: .inf\n", "duration: inf must be a finite number"),
    "negative_servo": ("station: {servo: {pd_frequency_hz: -1}}\n",
                       "station.servo.pd_frequency_hz: -1.0 must be > 0"),
    "servo_bandwidth": ("station: {servo: {bandwidth_hz: [30, 0]}}\n",
                        "station.servo.bandwidth_hz: [30.0, 0.0] must be positive"),
    "short_q_initial": ("station: {q_initial: [0, 0, 0, 0, 0, 0]}\n",
                        "station.q_initial: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0] needs 7 joint angles"),
    "motor_negative_duration": ("kind: dc_motor\nduration: -1\n", "duration: -1.0 must be > 0 s"),
    "motor_unknown_key": ("kind: dc_motor\nfoo: 1\n", "foo: unknown key"),
    "derived_period": ("controller:\n  level1: {period: 0.01}\n",
                       "controller.level1.period: not settable: it follows from "
                       "controller.period"),
    "derived_filter_step": ("controller: {sensor_filter: {time_step: 0.001}}\n",
                            "controller.sensor_filter.time_step: not settable"),
    "not_a_mapping_inside": ("station: 5\n", "station: 5 should be a mapping of StationConfig"),
    "list_for_a_number": ("station: {plant: {time_step: [1]}}\n",
                          "station.plant.time_step: [1] should be a number"),
    "unknown_kind": ("kind: welding\n", "kind: 'welding' is not a scenario kind"),
    "part_shape": ("station: {part: {shape: cone}}\n", "station.part.shape: 'cone' is not a part shape"),
    "part_radius": ("station: {part: {shape: sphere, radius: 0.2}, start: {clearance: 0.01}}\n",
                    "station.part.radius: 0.2 m is too small"),
    "part_file": ("station: {part: {shape: mesh, file: nowhere.obj}}\n",
                  "station.part.file: no such file '"),
    "curved_lifted": ("station:\n  part: {shape: cylinder}\n  start: {clearance: 0.01}\n"
                      "  plate_support: {keyframes: [{time: 0}, {time: 5, lift: 0.05}]}\n",
                      "station.plate_support: a curved part cannot be lifted"),
    "curved_inside": ("station: {part: {shape: cylinder}}\n",
                      "station.q_initial: puts the tool 31."),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_scenario_gets_one_line_naming_file_key_value_and_status_2(case, tmp_path, capsys):
    """Each bad input: one line on stderr naming the file and the problem; exit 2; no output."""
    text, expected = BAD[case]
    path = tmp_path / f"{case}.yaml"
    path.write_text(text)
    out = tmp_path / "out"
    status = main(["run", str(path), "--out", str(out), "--no-recording", "--duration", "0.1"])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2
    assert len(err) == 1, err
    assert str(path) in err[0] and expected in err[0], err[0]
    assert not out.exists()
    assert list(tmp_path.iterdir()) == [path]  # nothing half-written beside it either


def test_missing_file_gets_one_line_and_status_2(tmp_path, capsys):
    """A missing scenario file: one line that names it, exit 2."""
    status = main(["run", str(tmp_path / "nope.yaml"), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and len(err) == 1 and "nope.yaml: no such scenario file" in err[0]


def test_design_rule_violation_allowed_runs_with_a_warning(tmp_path):
    """allow_design_rule_violations: true accepts the scenario and records the warning."""
    path = tmp_path / "allowed.yaml"
    path.write_text("controller:\n  allow_design_rule_violations: true\n"
                    "  level1: {kc: [0.05, 0.05, 0.05]}\n")
    scenario = load_polishing_scenario(path)
    warnings = check_polishing_scenario(scenario, str(path))
    assert any("level1_bandwidth is broken (allowed)" in w for w in warnings)


def test_existing_output_folder_is_refused_without_force(tmp_path, capsys):
    """An existing results folder is never overwritten silently: exit 2, its files kept."""
    out = tmp_path / "results"
    out.mkdir()
    (out / "metrics.json").write_text("{}")
    status = main(["run", "comparison_asg", "--out", str(out), "--no-recording",
                   "--duration", "0.1"])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and len(err) == 1 and "--force" in err[0]
    assert (out / "metrics.json").read_text() == "{}"


@pytest.mark.parametrize("value", ["-1", "0", "inf", "nan"])
def test_bad_duration_is_refused(value, capsys):
    """--duration must be a finite positive number: one line naming it, exit 2."""
    assert main(["run", "comparison_asg", "--duration", value]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--duration" in err[0] and "finite number > 0" in err[0]


def test_cli_usage_error_exits_2():
    """An unknown subcommand or option exits 2 (argparse's one-line usage error)."""
    result = subprocess.run([sys.executable, "-m", "drake_polish.cli", "frobnicate"],
                            capture_output=True, text=True)
    assert result.returncode == 2


def test_loading_a_curved_scenario_writes_nothing_and_preparing_makes_the_part(
        tmp_path, monkeypatch):
    """Loading only reads: with an empty cache, a curved part's scenario loads and checks
    without writing a file; prepare_polishing_scenario generates the part (and solves its
    start) once."""
    from drake_polish.part import cached_model_file
    from drake_polish.scenario import prepare_polishing_scenario
    cache = tmp_path / "cache"
    monkeypatch.setenv("DRAKE_POLISH_CACHE", str(cache))
    monkeypatch.chdir(tmp_path)
    before = sorted(tmp_path.rglob("*"))
    scenario = load_polishing_scenario(scenarios_dir() / "curved_cylinder.yaml")
    assert check_polishing_scenario(scenario) == []
    assert sorted(tmp_path.rglob("*")) == before
    station = scenario.station
    assert cached_model_file(station.part, station.plate_support.half_size) is None
    prepared = prepare_polishing_scenario(scenario)
    assert prepared.station.part_file == cached_model_file(
        station.part, station.plate_support.half_size)
    assert prepared.station.part_file.is_file() and cache in prepared.station.part_file.parents
    assert prepared.q_initial != list(station.q_initial)  # the computed start (clearance)


def test_bad_geometry_is_refused_at_prepare_naming_the_key(tmp_path):
    """A start inside a curved part passes loading (a file's types and ranges) and is
    refused by the prepare step that run and sweep call before anything runs."""
    from drake_polish.scenario import prepare_polishing_scenario
    path = tmp_path / "inside.yaml"
    path.write_text("station: {part: {shape: cylinder}}\n")
    scenario = load_polishing_scenario(path)
    with pytest.raises(ScenarioError, match="station.q_initial: puts the tool 31.") as e:
        prepare_polishing_scenario(scenario, str(path))
    assert e.value.file == str(path) and e.value.key == "station.q_initial"


def test_a_pulling_reference_passes_plan_only_no_more(tmp_path, capsys):
    """fz_ref: 20 (a pull) on a planned path is refused by --plan-only too: it loads
    nothing that the supervisor would have to stop."""
    path = tmp_path / "pull.yaml"
    path.write_text("reference: {shape: raster}\ncontroller: {level1: {fz_ref: 20.0}}\n")
    status = main(["run", str(path), "--plan-only", "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and len(err) == 1 and "pulls the tool away" in err[0], err
    assert not (tmp_path / "out").exists()


def test_the_force_reference_rules_allow_what_presses_within_the_range():
    """The refusals have edges: a press just inside the sensor's range and a limit factor
    just above 1 load; a disabled supervisor sets no limit (the sensor's range stays)."""
    from drake_polish.config_io.controller_section import check_force_reference
    from drake_polish.controller import ControllerConfig
    from drake_polish.errors import ConfigError
    from drake_polish.systems.supervisor import SupervisorConfig
    controller = ControllerConfig()
    controller.level1.fz_ref = -99.9
    check_force_reference(controller, SupervisorConfig())
    check_force_reference(controller, SupervisorConfig(force_limit_factor=1.01))
    check_force_reference(controller, SupervisorConfig(enabled=False, force_limit_factor=0.5))
    controller.level1.fz_ref = -100.0
    with pytest.raises(ConfigError) as error:
        check_force_reference(controller, SupervisorConfig(enabled=False))
    assert error.value.key == "controller.level1.fz_ref" and error.value.value == -100.0


def test_the_controller_section_is_the_full_scenarios_and_loads_alone(tmp_path):
    """A controller process reads the same section with the same rules (the rate rules
    against the sensor period it is told), and names the same file, key and value."""
    from drake_polish.config_io.controller_section import (ControllerSection,
                                                           load_controller_section)
    path = scenarios_dir() / "comparison_asg.yaml"
    full = load_polishing_scenario(path)
    alone = load_controller_section(path)
    assert alone.name == full.name and alone.source == str(path)
    for key in ("seed", "duration", "controller", "reference", "supervisor", "faults"):
        assert repr(getattr(alone, key)) == repr(getattr(full, key)), key
    assert isinstance(full.controller_section(), ControllerSection)
    assert full.controller_section().controller is full.controller
    alone.check_rates(0.0025)
    with pytest.raises(ScenarioError, match="controller.period: 0.02 is not a whole multiple "
                                            "of the sensor period 0.003 s"):
        alone.check_rates(0.003)
    planned = tmp_path / "raster.yaml"
    planned.write_text("reference: {shape: raster}\n")
    load_polishing_scenario(planned)
    with pytest.raises(ScenarioError, match="reference.shape: shape raster is planned over "
                                            "the part by the simulator"):
        load_controller_section(planned)
    for text, key in (("controller: {level1: {fz_ref: 20.0}}\n", "controller.level1.fz_ref"),
                      ("seed: -1\n", "seed"), ("duration: five\n", "duration"),
                      ("controller:\n  level1:\n    kcc: [1]\n", "controller.level1.kcc")):
        bad = tmp_path / "bad.yaml"
        bad.write_text(text)
        for load in (load_polishing_scenario, load_controller_section):
            with pytest.raises(ScenarioError) as error:
                load(bad)
            assert (error.value.file, error.value.key) == (str(bad), key), (load, text)


@pytest.mark.parametrize("kind, words", [("scenario", "no such scenario file (shipped "
                                                       "scenarios: authors_pid, "),
                                         ("sweep", "no such sweep file (shipped sweeps: "),
                                         ("tune", "no such tune file (shipped tune files: ")])
def test_one_lookup_of_shipped_names(kind, words, tmp_path):
    """resolve_shipped: a file as given, a shipped name of its kind, or a UsageError that
    lists the shipped names."""
    from drake_polish.config_io import resolve_shipped, shipped_names
    from drake_polish.errors import UsageError
    name = shipped_names(kind)[0]
    assert resolve_shipped(name, kind).stem == name
    assert resolve_shipped(f"{name}.yaml", kind).stem == name
    own = tmp_path / "own.yaml"
    own.write_text("{}\n")
    assert resolve_shipped("own.yaml", kind, relative_to=tmp_path) == own
    with pytest.raises(UsageError) as error:
        resolve_shipped("no_such_name", kind)
    assert str(error.value).startswith("no_such_name: " + words), str(error.value)


def test_one_merge():
    """Mappings merge key by key, lists and values are replaced, neither input changes,
    and what the second brings is copied (the result shares none of its lists)."""
    from drake_polish.config_io import merge
    a = {"x": {"y": 1, "z": [1, 2]}, "k": 3}
    b = {"x": {"z": [5]}, "new": {"n": [1]}}
    out = merge(a, b)
    assert out == {"x": {"y": 1, "z": [5]}, "k": 3, "new": {"n": [1]}}
    assert a == {"x": {"y": 1, "z": [1, 2]}, "k": 3}
    out["new"]["n"].append(2)
    assert b == {"x": {"z": [5]}, "new": {"n": [1]}}


def _padded(modulus, fz_ref=-15.0, force_max=None):
    """comparison_asg with a pad (and, given force_max, dwell_uniform_stl_panel_pad's plan)."""
    from drake_polish.station_tool import ToolConfig
    name = "comparison_asg" if force_max is None else "dwell_uniform_stl_panel_pad"
    scenario = load_polishing_scenario(scenarios_dir() / f"{name}.yaml")
    scenario.station.tool = ToolConfig(pad_modulus=modulus)
    scenario.controller.level1.fz_ref = fz_ref
    if force_max is not None:
        scenario.process.plan.force.max = force_max
    return scenario


def test_a_pad_too_soft_for_the_press_is_refused_naming_the_modulus_it_needs():
    # 10 kPa carries at most 14.5 N on the 43 mm face, sunk through to its middle: the run
    # at 15 N the supervisor stopped (docs/parts.md) is refused.
    with pytest.raises(ScenarioError, match=r"station.tool.pad_modulus.*cannot carry the "
                                            r"largest press.*15 N \(controller.level1.fz_ref\) "
                                            r"needs at least 10329 Pa"):
        check_polishing_scenario(_padded(1.0e4))
    with pytest.raises(ScenarioError, match=r"19 N \(process.plan.force.max\) needs at least"):
        check_polishing_scenario(_padded(1.2e4, force_max=19.0))  # the plan's press counts
    assert check_polishing_scenario(_padded(1.0e4, fz_ref=-9.0)) == []  # 2.8 of 5 mm


def test_a_pad_sunk_most_of_the_way_warns():
    warnings = check_polishing_scenario(_padded(1.0e4, fz_ref=-12.0))
    assert len(warnings) == 1 and "sinks 3.9 of its 5 mm at 12 N" in warnings[0]
    assert check_polishing_scenario(_padded(4.0e4)) == []
    assert check_polishing_scenario(_padded(None)) == []
