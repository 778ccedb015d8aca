"""drake_polish.scenario.dwell_plan and the keys it reads (systems.dwell_config, the rules in
scenario.polishing): a scenario's process.target and process.plan, checked and solved."""

from pathlib import Path

import numpy as np
import pytest

from drake_polish.config_io import read_scenario_data
from drake_polish.errors import ConfigError, ScenarioError
from drake_polish.scenario import prepare_scenario, scenario_from_data
from drake_polish.scenario.dwell_plan import plan_figures, plan_rates, read_target_map

SHIPPED = Path(__file__).resolve().parents[1] / "diagrams"


def _data(**process):
    data = read_scenario_data(SHIPPED / "dwell_uniform_flat.yaml")
    data["process"] = dict(data["process"], **process)
    return data


def test_feed_on_a_pad_that_only_translates_is_refused_in_one_line():
    plan = dict(_data()["process"]["plan"], lever="feed")
    with pytest.raises(ScenarioError) as error:
        scenario_from_data(_data(plan=plan), "own.yaml")
    text = str(error.value)
    assert "process.plan.lever" in text and "feed" in text and "\n" not in text
    assert "translates" in text and "tool_motion" in text


def test_a_plan_needs_a_target_and_a_planned_path():
    data = _data()
    del data["process"]["target"]
    with pytest.raises(ScenarioError, match="process.target"):
        scenario_from_data(data, "own.yaml")
    data = _data()
    data["reference"] = {"shape": "circle"}
    with pytest.raises(ScenarioError, match="reference.shape"):
        scenario_from_data(data, "own.yaml")


@pytest.mark.parametrize("force, key", [({"min": 0.5}, "process.plan.force.min"),
                                        ({"max": 80.0}, "process.plan.force.max"),
                                        ({"min": 16.0, "max": 20.0}, "process.plan.force")])
def test_force_bounds_keep_the_contact_and_the_supervisors_room(force, key):
    plan = dict(_data()["process"]["plan"], force=force)
    with pytest.raises(ScenarioError, match=key.replace(".", r"\.")):
        scenario_from_data(_data(plan=plan), "own.yaml")


def test_a_target_needs_exactly_one_of_depth_and_map():
    with pytest.raises(ScenarioError, match="depth_um"):
        scenario_from_data(_data(target={}), "own.yaml")
    with pytest.raises(ScenarioError, match="depth_um"):
        scenario_from_data(_data(target={"depth_um": 0.4, "map": "m.npz"}), "own.yaml")


def test_a_target_map_reads_from_npz_and_csv_alike(tmp_path):
    xs = np.linspace(-0.1, 0.1, 11)
    ys = np.linspace(-0.1, 0.1, 9)
    depth = 1e-7 * (1.0 + np.add.outer(ys, xs))  # linear: interpolation is exact
    np.savez(tmp_path / "m.npz", depth_m=depth, x_m=xs, y_m=ys)
    X, Y = np.meshgrid(xs, ys)
    rows = np.column_stack([X.ravel(), Y.ravel(), depth.ravel()])
    np.savetxt(tmp_path / "m.csv", rows, delimiter=",", header="x_m,y_m,depth_m", comments="")
    cx = np.linspace(-0.05, 0.05, 6)
    region = np.ones((6, 6), dtype=bool)
    expected = 1e-7 * (1.0 + np.add.outer(cx, cx))
    for name in ("m.npz", "m.csv"):
        got = read_target_map(str(tmp_path / name), cx, cx, region)
        assert np.allclose(got, expected, rtol=1e-9), name


def test_a_target_map_that_misses_the_region_or_is_negative_is_refused(tmp_path):
    xs = np.linspace(-0.01, 0.01, 3)
    np.savez(tmp_path / "small.npz", depth_m=np.ones((3, 3)) * 1e-7, x_m=xs, y_m=xs)
    np.savez(tmp_path / "neg.npz", depth_m=-np.ones((3, 3)) * 1e-7, x_m=xs * 10, y_m=xs * 10)
    cells = np.linspace(-0.05, 0.05, 5)
    region = np.ones((5, 5), dtype=bool)
    with pytest.raises(ConfigError, match="not the whole removal region"):
        read_target_map(str(tmp_path / "small.npz"), cells, cells, region)
    with pytest.raises(ConfigError, match="below 0"):
        read_target_map(str(tmp_path / "neg.npz"), cells, cells, region)
    with pytest.raises(ConfigError, match="no such file"):
        read_target_map(str(tmp_path / "none.npz"), cells, cells, region)


def test_the_shipped_uniform_plan_holds_its_bounds_and_rates_and_matches_the_target():
    """The model's plan (before any simulation): within process.plan.force's bounds and
    rate, the path's ends at |Fz,ref|, the predicted mean within 1 % of the target."""
    loaded = prepare_scenario(scenario_from_data(_data(), str(SHIPPED / "x.yaml")))
    plan = loaded.prepared.dwell
    config = loaded.scenario.process.plan
    assert plan.force.min() >= config.force.min - 1e-9
    assert plan.force.max() <= config.force.max + 1e-9
    assert plan_rates(plan)["force_rate_max_N_s"] <= config.force.rate_max * (1 + 1e-6)
    assert plan.force[0] == pytest.approx(15.0) and plan.force[-1] == pytest.approx(15.0)
    figures = plan_figures(plan)
    assert abs(figures["predicted_mean_error_pct"]) < 1.0
    assert np.all(plan.feed == loaded.scenario.reference.speed)
    # ... and the controller follows it: the trajectory carries the planned press.
    trajectory = loaded.prepared.controller_config().trajectory
    assert np.array_equal(trajectory.force, plan.force) and trajectory.feed is None


def test_the_shipped_figure_plan_reads_its_map_and_adds_a_layer():
    data = read_scenario_data(SHIPPED / "dwell_figure_flat.yaml")
    loaded = prepare_scenario(scenario_from_data(data, str(SHIPPED / "dwell_figure_flat.yaml")))
    plan = loaded.prepared.dwell
    figures = plan_figures(plan)
    assert plan.piston >= 0.0
    assert figures["predicted_residual_rms_um"] < 0.5 * figures["predicted_target_form_rms_um"]


@pytest.mark.parametrize("lever", ["feed", "both"])
def test_a_rotary_pads_feed_plan_holds_its_bounds_and_rates(lever):
    """With a pad that slides by its own motion the feed is a lever: the plan's feed stays
    within process.plan.speed's bounds, its v·dv/ds within accel_max, the press's rate
    within rate_max (at the planned feed), the ends at reference.speed."""
    data = _data(tool_motion={"kind": "rotary", "rpm": 600},
                 plan=dict(_data()["process"]["plan"], lever=lever))
    loaded = prepare_scenario(scenario_from_data(data, str(SHIPPED / "x.yaml")))
    plan, config = loaded.prepared.dwell, loaded.scenario.process.plan
    speed = loaded.scenario.reference.speed
    vmin, vmax = config.speed_bounds(speed)
    assert plan.feed.min() >= vmin * (1 - 1e-9) and plan.feed.max() <= vmax * (1 + 1e-9)
    rates = plan_rates(plan)
    assert rates["accel_max_m_s2"] <= config.accel_max * 1.01
    assert rates["force_rate_max_N_s"] <= config.force.rate_max * (1 + 1e-6)
    assert plan.feed[0] == pytest.approx(speed) and plan.feed[-1] == pytest.approx(speed)
    # The path is timed at the planned feed.
    assert loaded.prepared.controller_config().trajectory.feed is not None


@pytest.mark.parametrize("name", ["dwell_uniform_orbital_flat", "dwell_uniform_cylinder",
                                  "dwell_uniform_stl_panel",
                                  "dwell_uniform_orbital_crossed_flat"])
def test_the_shipped_uniform_plans_on_the_feed_and_the_curved_parts_are_sane(name):
    """The model's first plan of each: its lever's bounds and rates held, the ends at the
    scenario's press and feed, the predicted mean within 1 % of the target and its
    residual under a tenth of it (the passes tile the region: on the STL panel at 43 mm
    the raster would take five passes that overlap by a quarter, and the model's own map
    would vary by ±40 % across them)."""
    path = SHIPPED / f"{name}.yaml"
    loaded = prepare_scenario(scenario_from_data(read_scenario_data(path), str(path)))
    plan, config = loaded.prepared.dwell, loaded.scenario.process.plan
    fz_ref, speed = loaded.scenario.controller.level1.fz_ref, loaded.scenario.reference.speed
    press = abs(fz_ref)
    fmin, fmax = config.force_bounds(fz_ref)
    vmin, vmax = config.speed_bounds(speed)
    assert fmin - 1e-9 <= plan.force.min() and plan.force.max() <= fmax + 1e-9
    assert vmin * (1 - 1e-9) <= plan.feed.min() and plan.feed.max() <= vmax * (1 + 1e-9)
    rates = plan_rates(plan)
    assert rates["force_rate_max_N_s"] <= config.force.rate_max * (1 + 1e-6)
    assert rates["accel_max_m_s2"] <= config.accel_max * 1.01
    assert plan.force[[0, -1]] == pytest.approx([press, press])
    assert plan.feed[[0, -1]] == pytest.approx([speed, speed])
    figures = plan_figures(plan)
    assert abs(figures["predicted_mean_error_pct"]) < 1.0
    assert figures["predicted_residual_rms_um"] < 0.1 * figures["predicted_target_mean_um"]
    assert plan.lever == ("feed" if "orbital" in name else "force")
