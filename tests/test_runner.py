"""Closed-loop runs through the runner: what a results folder holds, determinism, aborts."""

import json

import numpy as np
import pytest

from drake_polish.model_paths import scenarios_dir
from drake_polish.results.recording import animation_tracks, recording_commands
from drake_polish.runs.run import run_polishing_scenario
from drake_polish.scenario import load_polishing_scenario

METRIC_KEYS = ["force_rms_error_N", "force_max_abs_error_N", "contact_fraction",
               "contact_losses", "sliding_fraction", "tilt_rms_deg", "tilt_max_deg",
               "xy_rms_mm", "gain", "controller_tick_us_median", "real_time_factor", "status",
               "reason", "phases"]
WALL_CLOCK_KEYS = {"controller_tick_us_median", "real_time_factor"}


def shipped(name):
    return load_polishing_scenario(scenarios_dir() / f"{name}.yaml")


@pytest.fixture(scope="module")
def short_asg_run(tmp_path_factory):
    """The ASG comparison's first 6 s (approach, engagement, the start of the circle)."""
    out = tmp_path_factory.mktemp("runs") / "asg"
    scenario = shipped("comparison_asg")
    scenario.phases[0].t1 = 6.0
    metrics = run_polishing_scenario(scenario, out, duration=6.0, recording=True,
                                     graphviz=True, progress_stream=None)
    return out, metrics


@pytest.mark.slow
def test_results_folder_holds_every_output(short_asg_run):
    """metrics.json (every key), log.npz, the four plots, recording.html, diagram.dot."""
    out, metrics = short_asg_run
    on_disk = json.loads((out / "metrics.json").read_text())
    for key in METRIC_KEYS:
        assert key in on_disk, key
    assert set(on_disk["gain"]) == {"min", "max", "median", "final"}
    assert on_disk["reengagements"] == 0 and on_disk["reengagement_times"] == []
    for key in METRIC_KEYS[:8]:
        assert key in on_disk["phases"][0], key
    for name in ("constraints", "force", "pose", "path"):
        assert (out / "plots" / f"{name}.png").stat().st_size > 10_000
    assert (out / "diagram.dot").read_text().startswith("digraph")
    assert on_disk["status"] == "completed" and on_disk["reason"] == ""
    assert not list(out.parent.glob(".asg.*"))  # the temporary folder was renamed


@pytest.mark.slow
def test_log_has_every_signal_of_the_figures(short_asg_run):
    """log.npz: φ, σ, gain, F, p, p_ref, q and q̇c, contact, plate pose and support."""
    out, _ = short_asg_run
    log = np.load(out / "log.npz")
    n = log["time"].size
    assert n == 301  # 6 s at 20 ms, both ends
    shapes = {"phi": 3, "sigma": 3, "switching_gain": 3, "wrench": 6, "pose": 6,
              "pose_ref": 6, "arm_state": 14, "qdot_command": 7, "truth": 16,
              "support_state": 11, "supervisor_status": 4}
    for name, rows in shapes.items():
        assert log[name].shape == (rows, n), name


@pytest.mark.slow
def test_closed_loop_converges_to_the_reference_force(short_asg_run):
    """After engagement the filtered Fz holds -15 N (RMS error < 1 N, never off contact)."""
    _, metrics = short_asg_run
    assert metrics["t_engaged"] < 4.0
    assert metrics["contact_fraction"] == 1.0
    assert metrics["force_rms_error_N"] < 1.0
    assert metrics["tilt_max_deg"] < 2.0


@pytest.mark.slow
def test_recording_is_self_contained_and_shows_the_robot_moving(short_asg_run):
    """recording.html loads nothing from the network and animates the arm and the tool."""
    out, _ = short_asg_run
    html = (out / "recording.html").read_text()
    assert "<script src=" not in html and "<link " not in html
    commands = recording_commands(html)
    assert any(c.get("type") == "set_object" and "plate" in c.get("path", "")
               for c in commands)
    assert any("reference_path" in c.get("path", "") for c in commands)
    tracks = animation_tracks(html)
    for body in ("sawyer/right_l6", "polishing_tool/tool", "ft_sensor/ft_sensor"):
        path = next(p for p in tracks if p.endswith(body))
        positions = np.array([v for _, v in tracks[path][".position"]])
        assert len(positions) > 100
        assert np.ptp(positions[:, 2]) > 0.005  # it came down to the plate


@pytest.mark.slow
def test_the_recording_opens_on_the_tool_and_the_part(short_asg_run):
    """The default camera looks at the tool's start from CAMERA_FROM_TARGET, far enough
    back for the whole arm (Meshcat's camera position is in its y-up frame: (x, z, -y))."""
    from drake_polish.diagram import CAMERA_FROM_TARGET
    out, _ = short_asg_run
    commands = recording_commands((out / "recording.html").read_text())
    position = next(c["value"] for c in commands
                    if c.get("path") == "/Cameras/default/rotated/<object>"
                    and c.get("property") == "position")
    x, y, z = position[0], -position[2], position[1]
    assert 1.0 < np.linalg.norm(CAMERA_FROM_TARGET) < 1.5
    # The tool starts at (0.448, 0.161, 0.87) m in the world, 10 mm above the plate.
    np.testing.assert_allclose([x, y, z], np.array([0.448, 0.161, 0.87]) + CAMERA_FROM_TARGET,
                               atol=0.02)


@pytest.mark.slow
def test_meshcat_serves_the_run_live_and_holds_it_until_ctrl_c(tmp_path, capsys):
    """--meshcat: the URL printed, the viewer still serving after the run (the results
    already written), Ctrl-C closes it as a normal exit."""
    import os
    import re
    import signal
    import threading
    import urllib.request
    from drake_polish.cli import main
    served = []

    def look_then_interrupt():
        err = ""
        try:
            # Until the run is written and the viewer held (a loaded machine takes a while;
            # an interrupt before the hold would end the run, not the hold).
            for _ in range(6000):
                err += capsys.readouterr().err
                if "holds the run" in err:
                    break
                threading.Event().wait(0.1)
            url = re.search(r"(http://localhost:\d+)", err)
            with urllib.request.urlopen(url.group(1), timeout=30) as page:
                served.append(page.status)
        finally:  # whatever happened, end the hold: a failed look must not hang the suite
            os.kill(os.getpid(), signal.SIGINT)
    # A process started in the background by a shell ignores SIGINT: Ctrl-C's handler, as
    # in a terminal, for this test.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    watcher = threading.Thread(target=look_then_interrupt)
    watcher.start()
    assert main(["run", "comparison_asg", "--duration", "0.4", "--meshcat",
                 "--realtime-rate", "0", "--out", str(tmp_path / "live")]) == 0
    watcher.join()
    signal.signal(signal.SIGINT, previous)
    assert served == [200]
    assert (tmp_path / "live" / "metrics.json").is_file()
    assert "Meshcat: closed" in capsys.readouterr().err
    assert (tmp_path / "live" / "recording.html").stat().st_size > 10_000
    assert main(["run", "comparison_asg", "--meshcat", "--realtime-rate", "-1",
                 "--out", str(tmp_path / "bad")]) == 2


def _short(seed=7, duration=4.0, **faults):
    scenario = shipped("comparison_asg")
    scenario.seed = seed
    scenario.phases = []
    for key, value in faults.items():
        setattr(scenario.faults, key, value)
    return scenario, duration


@pytest.mark.slow
def test_same_seed_gives_the_same_metrics(tmp_path):
    """Two runs with one seed agree on every metric but the wall-clock ones."""
    results = []
    for i in range(2):
        scenario, duration = _short(seed=7)
        metrics = run_polishing_scenario(scenario, tmp_path / f"run{i}", duration=duration,
                                         recording=False, progress_stream=None)
        results.append({k: v for k, v in metrics.items() if k not in WALL_CLOCK_KEYS})
    assert results[0] == results[1]
    logs = [np.load(tmp_path / f"run{i}" / "log.npz") for i in range(2)]
    np.testing.assert_array_equal(logs[0]["wrench"], logs[1]["wrench"])
    scenario, duration = _short(seed=8)
    other = run_polishing_scenario(scenario, tmp_path / "other", duration=duration,
                                   recording=False, progress_stream=None)
    assert other["force_rms_error_N"] != results[0]["force_rms_error_N"]


@pytest.mark.slow
def test_an_aborted_run_writes_everything_up_to_the_abort(tmp_path):
    """A broken sensor cable at 3.5 s: status aborted, reason and t_abort, every output written,
    logs through the safe stop, and the command brought to zero."""
    scenario, _ = _short(nonfinite_from=3.5)
    out = tmp_path / "aborted"
    metrics = run_polishing_scenario(scenario, out, duration=10.0, recording=True,
                                     progress_stream=None)
    assert metrics["status"] == "aborted"
    assert "non-finite sensor value" in metrics["reason"]
    assert metrics["t_abort"] == pytest.approx(3.5, abs=0.021)
    for name in ("metrics.json", "log.npz", "recording.html", "plots/constraints.png"):
        assert (out / name).exists(), name
    log = np.load(out / "log.npz")
    t = log["time"]
    assert t[-1] == pytest.approx(metrics["t_abort"] + scenario.supervisor.stop_duration + 0.2,
                                  abs=0.03)
    after = t > metrics["t_abort"] + scenario.supervisor.stop_time + 0.02
    assert np.abs(log["qdot_sent"][:, after]).max() < 1e-9


@pytest.mark.slow
def test_the_printed_level1_sign_diverges_with_this_sensor(tmp_path):
    """With eq. (27) as printed (sign +1) and drake_polish's sensor convention the force runs
    away from Fz,ref instead of converging (so the sign flip is needed, not cosmetic)."""
    scenario, _ = _short()
    scenario.controller.level1.constraint_gradient_sign = 1.0
    metrics = run_polishing_scenario(scenario, tmp_path / "wrong_sign", duration=6.0,
                                     recording=False, progress_stream=None)
    assert metrics["status"] == "aborted" or metrics["force_rms_error_N"] > 5.0


def _raise_at(monkeypatch, t_fail, error):
    """Makes Level 3's calculation raise `error` from t_fail on (a bug, or Ctrl-C)."""
    from drake_polish.systems.home_task import HomeConfigurationTask
    original = HomeConfigurationTask._calc_b

    def failing(self, context, output):
        if context.get_time() >= t_fail:
            raise error
        return original(self, context, output)
    monkeypatch.setattr(HomeConfigurationTask, "_calc_b", failing)


@pytest.mark.slow
def test_a_run_that_raises_is_failed_keeps_its_results_and_raises(tmp_path, monkeypatch):
    """An exception mid-run is not an abort: status "failed" with the error's line, every
    output up to it written, and the error raised again for the caller."""
    _raise_at(monkeypatch, 1.0, RuntimeError("a bug in Level 3"))
    scenario, _ = _short()
    out = tmp_path / "failed"
    with pytest.raises(RuntimeError, match="a bug in Level 3"):
        run_polishing_scenario(scenario, out, duration=3.0, recording=False,
                               progress_stream=None)
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["status"] == "failed"
    assert "a bug in Level 3" in metrics["reason"]
    assert metrics["t_abort"] == pytest.approx(1.0, abs=0.021)
    assert np.load(out / "log.npz")["time"][-1] <= 1.0


@pytest.mark.slow
def test_ctrl_c_is_interrupted_and_keeps_the_results(tmp_path, monkeypatch):
    """Ctrl-C mid-run: status "interrupted", results kept, KeyboardInterrupt raised again."""
    _raise_at(monkeypatch, 0.5, KeyboardInterrupt())
    scenario, _ = _short()
    out = tmp_path / "interrupted"
    with pytest.raises(KeyboardInterrupt):
        run_polishing_scenario(scenario, out, duration=3.0, recording=False,
                               progress_stream=None)
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["status"] == "interrupted"
    assert "interrupted by the user" in metrics["reason"]


@pytest.mark.slow
def test_cli_exit_status_tells_a_bug_from_bad_input(tmp_path, monkeypatch, capsys):
    """A bug exits 1 with its traceback; Ctrl-C exits 130; bad input exits 2 (see
    test_scenario.py)."""
    from drake_polish import cli
    _raise_at(monkeypatch, 0.3, RuntimeError("a bug in Level 3"))
    status = cli.main(["run", "comparison_asg", "--duration", "1", "--no-recording",
                       "--out", str(tmp_path / "bug")])
    err = capsys.readouterr().err
    assert status == 1
    assert "Traceback" in err and "a bug in Level 3" in err
    assert json.loads((tmp_path / "bug" / "metrics.json").read_text())["status"] == "failed"


def test_a_figure_that_fails_is_a_warning_and_the_run_is_kept(tmp_path, monkeypatch, capsys):
    """A view of the results that cannot be drawn (here: the figures) loses nothing: the
    log and metrics.json are written, the failure is a warning in both."""
    import drake_polish.runs.run as run_module

    def broken(*args, **kwargs):
        raise ValueError("no figure today")
    monkeypatch.setattr(run_module, "write_run_plots", broken)
    scenario = shipped("comparison_asg")
    out = tmp_path / "run"
    metrics = run_polishing_scenario(scenario, out, duration=0.5, recording=False,
                                     progress_stream=None)
    assert metrics["status"] == "completed"
    assert (out / "log.npz").is_file() and (out / "metrics.json").is_file()
    written = json.loads((out / "metrics.json").read_text())
    assert any("plots/ was not written (ValueError: no figure today)" in w
               for w in written["warnings"])
    assert "no figure today" in capsys.readouterr().err


HELD_STROKE = """kind: polishing
name: {name}
seed: 1
duration: 14.0
controller:
  switching_gain: {{law: M5, adapt: weights, mu: 0.02, relax_samples: 2, u_plus: 0.84,
                   weights: [0.01, 1.0, 1.0]}}
  level2: {{tracked_axes: [x, y, gamma]}}
reference: {{shape: waypoints, file: {file}, speed: 0.02{hold}}}
process: {{preston_coefficient: 1.0e-9, grid: 0.002,
          tool_motion: {{kind: orbital, rpm: 6000.0, eccentricity: 0.0025}}}}
"""


@pytest.mark.slow
def test_a_run_held_after_its_path_ends_there_and_leaves_no_spot(tmp_path):
    """reference.hold_at_end: the run ends that long after the path's end, completed, with
    a reason saying so; without it the orbiting pad held at the end digs a spot there."""
    from drake_polish.cli import main
    (tmp_path / "line.csv").write_text("x, y\n-0.02, 0.0\n0.02, 0.0\n")
    runs = {}
    for name, hold in (("held", ", hold_at_end: 0.5"), ("plain", "")):
        path = tmp_path / f"{name}.yaml"
        path.write_text(HELD_STROKE.format(name=name, file=tmp_path / "line.csv", hold=hold))
        assert main(["run", str(path), "--out", str(tmp_path / name), "--no-recording"]) == 0
        runs[name] = (json.loads((tmp_path / name / "metrics.json").read_text()),
                      np.load(tmp_path / name / "removal.npz")["depth_m"])
    held, plain = runs["held"][0], runs["plain"][0]
    t_path_end = json.loads((tmp_path / "held" / "path.json").read_text())["t_path_end_s"]
    assert held["status"] == "completed" and "hold_at_end" in held["reason"]
    # Ended at the path's end and the hold (the engagement's tick is a period before the
    # metrics' t_engaged at most).
    assert held["t_end"] == pytest.approx(held["t_engaged"] + t_path_end + 0.5, abs=0.03)
    assert plain["t_end"] == pytest.approx(14.0) and plain["reason"] == ""
    # The same path to its end (the two runs are one until then); then the plain run's pad
    # orbits where it stopped, for several seconds: a spot far deeper than the stroke.
    depth_held, depth_plain = runs["held"][1], runs["plain"][1]
    assert held["t_end"] < 12.0
    assert depth_plain.max() > 2.0 * depth_held.max()
