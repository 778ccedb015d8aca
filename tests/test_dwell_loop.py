"""drake_polish.runs.dwell: a dwell plan in closed loop (plan, simulate, measure, correct),
every iteration's folder kept; on a stand-in plant (fast) and on the simulation (slow)."""

import json
from pathlib import Path

import numpy as np
import pytest

from drake_polish.config_io import read_scenario_data
from drake_polish.results.folders import is_run_folder
from drake_polish.runs import dwell as loop
from drake_polish.runs.run import RunOptions
from drake_polish.scenario import scenario_from_data

SHIPPED = Path(__file__).resolve().parents[1] / "diagrams"


def _loaded(iterations=3, margin=None):
    data = read_scenario_data(SHIPPED / "dwell_uniform_flat.yaml")
    data["process"]["plan"]["iterations"] = iterations
    if margin is not None:
        data["reference"]["margin"] = margin
    return scenario_from_data(data, str(SHIPPED / "dwell_uniform_flat.yaml"))


def _stand_in_plant(calls):
    """A run_scenario that removes 85 % of what the plan's model predicts plus a tilt along
    the passes (what the model does not know), as a run folder would hold it."""
    def run(loaded, folder, options):
        plan = loaded.prepared.dwell
        calls.append(plan)
        X = np.meshgrid(plan.x_m, plan.y_m)[0]
        depth = 0.85 * plan.predicted + 0.05e-6 * (X / 0.09) * plan.region
        folder = Path(folder)
        folder.mkdir(parents=True)
        np.savez(folder / "removal.npz", depth_m=depth)
        times = np.arange(0.0, 60.0, 0.1)
        np.savez(folder / "log.npz", time=times, engaged=np.ones((1, times.size)),
                 wrench=np.vstack([np.zeros((2, times.size)), -15.0 * np.ones(times.size),
                                   np.zeros((3, times.size))]))
        metrics = {"status": "completed", "path_time_s": 56.0,
                   "removal": {"uniformity_rms_pct": 1.0, "coverage_pct": 100.0}}
        (folder / "metrics.json").write_text(json.dumps(metrics))
        return metrics
    return run


def test_the_closed_loop_corrects_a_plant_the_model_does_not_know(tmp_path, monkeypatch):
    """Iteration 0 removes 15 % short and tilted; the correction (the model's error,
    simulated less predicted, aimed off by) brings the residual and the mean's error down,
    and every iteration is kept in its own folder beside the parent's table and figures."""
    calls = []
    monkeypatch.setattr(loop, "run_scenario", _stand_in_plant(calls))
    out = tmp_path / "run"
    metrics = loop.run_dwell(_loaded(3), out, RunOptions(recording=False))
    rows = metrics["iterations"]
    assert [r["status"] for r in rows] == ["completed"] * 3 and len(calls) == 3
    first, last = rows[0], rows[-1]
    assert first["removal.mean_error_pct"] < -10.0
    assert abs(last["removal.mean_error_pct"]) < 0.2 * abs(first["removal.mean_error_pct"])
    assert last["removal.residual_rms_um"] < 0.5 * first["removal.residual_rms_um"]
    assert metrics["best_iteration"] == 2 and metrics["best_folder"] == "iter_2"
    assert metrics["removal"]["residual_rms_um"] == last["removal.residual_rms_um"]
    for k in range(3):
        assert (out / f"iter_{k}" / "removal.npz").is_file()
    assert (out / "plan.md").read_text().count("\n| ") == 4  # the heading and three rows
    assert (out / "plots" / "dwell_force.png").is_file()
    assert (out / "plots" / "dwell_maps.png").is_file()
    with np.load(out / "dwell.npz") as saved:
        assert saved["force"].shape[0] == 3 and saved["simulated"].shape[0] == 3
        assert np.array_equal(saved["correction"][0], np.zeros_like(saved["target"][0]))
    # Each plan within its bounds, whatever the correction asked.
    for plan in calls:
        assert plan.force.min() >= 6.0 - 1e-9 and plan.force.max() <= 24.0 + 1e-9


def test_a_stopped_iteration_ends_the_loop_and_keeps_what_was_done(tmp_path, monkeypatch):
    calls = []
    plant = _stand_in_plant(calls)

    def run(loaded, folder, options):
        metrics = plant(loaded, folder, options)
        if len(calls) == 2:
            metrics["status"] = "aborted"
        return metrics
    monkeypatch.setattr(loop, "run_scenario", run)
    metrics = loop.run_dwell(_loaded(3), tmp_path / "run", RunOptions(recording=False))
    assert metrics["status"] == "aborted" and metrics["iterations_run"] == 2
    assert "iteration 1 aborted" in metrics["reason"]
    assert not (tmp_path / "run" / "iter_2").exists()


def test_a_dwell_folder_is_a_run_folder_that_force_may_replace(tmp_path):
    out = tmp_path / "run"
    (out / "iter_0").mkdir(parents=True)
    (out / "iter_0" / "metrics.json").write_text("{}")
    for name in ("metrics.json", "plan.md", "dwell.npz"):
        (out / name).write_text("")
    assert is_run_folder(out)
    (out / "notes.txt").write_text("mine")
    assert not is_run_folder(out)


def test_plan_md_names_its_columns_by_the_catalogues_headings():
    from drake_polish.results.catalogue import select
    row = {key: 1.0 for key in loop.TABLE_KEYS}
    row["status"] = "completed"
    table = loop.plan_table([row, row], best=1)
    for m in select(loop.TABLE_KEYS):
        assert m.heading in table
    assert "**1** (chosen)" in table


@pytest.mark.slow
def test_one_short_closed_loop_iteration_lowers_the_residual(tmp_path):
    """On the simulation: a short raster (three passes 43 mm apart, 48 s), two iterations:
    the second's distance from the target (residual RMS and mean's error together) is below
    the first's."""
    out = tmp_path / "run"
    metrics = loop.run_dwell(_loaded(2, margin=0.157), out,
                             RunOptions(duration=48.0, recording=False, plots=False,
                                        progress_stream=None))
    rows = metrics["iterations"]
    assert [r["status"] for r in rows] == ["completed", "completed"]
    assert loop.score(rows[1], True) < loop.score(rows[0], True)
    assert is_run_folder(out / "iter_0") and is_run_folder(out / "iter_1")


def test_a_split_run_of_a_dwell_plan_is_refused_in_one_line(tmp_path, capsys):
    from drake_polish import cli
    from drake_polish.errors import EXIT_BAD_INPUT
    out = tmp_path / "x"
    assert cli.main(["run", "dwell_uniform_flat", "--split", "--out", str(out)]) \
        == EXIT_BAD_INPUT
    error = capsys.readouterr().err.strip()
    assert "--split" in error and "process.plan" in error and "\n" not in error
    assert not out.exists()


def test_run_hands_a_scenario_with_a_plan_to_the_loop(tmp_path, monkeypatch):
    """`drake-polish run` sends a scenario with process.plan to runs.dwell (its status the
    exit status), and one without to the ordinary run."""
    from drake_polish import cli
    from drake_polish.errors import EXIT_STOPPED
    seen = []
    monkeypatch.setattr(loop, "run_dwell", lambda loaded, target, options: (
        seen.append((loaded.scenario.name, target)) or {"status": "aborted"}))
    code = cli.main(["run", "dwell_uniform_flat", "--no-recording", "--out",
                     str(tmp_path / "d")])
    assert code == EXIT_STOPPED and seen == [("dwell_uniform_flat", tmp_path / "d")]
