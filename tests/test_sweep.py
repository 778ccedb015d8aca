"""Sweeps: resolving a sweep file, running it on a Dask cluster, resuming, faults."""

import csv
import os
import signal
import threading
import time

import numpy as np
import pytest

from drake_polish.cli import main
from drake_polish.sweeps import sweep as sweep_module
from drake_polish.sweeps.sweep import SweepOptions, run_sweep
from drake_polish.config_io import merge
from drake_polish.sweeps.spec import load_sweep, run_hash, set_path
from drake_polish.runs.worker import run_one

SWEEP_2X2 = """kind: sweep
name: two_by_two
base: comparison_asg
overrides: {duration: 4.5, phases: [{name: start, t0: 0.0, t1: 4.5}]}
axes:
  law:
    FSG: {controller: {switching_gain: {law: FSG}}}
    ASG: {controller: {switching_gain: {law: M5, adapt: weights, mu: 0.02, relax_samples: 2}}}
  seed: {path: seed, values: [1, 2]}
"""


def write(tmp_path, text, name="sweep.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def rows(out):
    with open(out / "runs.csv") as f:
        return list(csv.DictReader(f))


def test_resolve_is_every_combination_with_readable_unique_names(tmp_path):
    """Two axes of 2 give 4 runs named by their axis values, the variant merged over the
    base and overrides, the value set at its dotted path; the hash follows the data."""
    sweep = load_sweep(write(tmp_path, SWEEP_2X2))
    runs = sweep.runs()
    assert [r.name for r in runs] == ["law=FSG__seed=1", "law=FSG__seed=2",
                                      "law=ASG__seed=1", "law=ASG__seed=2"]
    assert runs[0].data["controller"]["switching_gain"]["law"] == "FSG"
    assert runs[2].data["controller"]["switching_gain"]["mu"] == 0.02
    assert runs[3].data["seed"] == 2 and runs[3].data["duration"] == 4.5
    # the base's other keys survive the merge
    assert runs[0].data["controller"]["level2"]["tracked_axes"] == ["x", "y", "gamma"]
    assert len({r.hash for r in runs}) == 4
    assert sweep.runs()[0].hash == runs[0].hash
    assert sweep.runs(duration=2.0)[0].hash != runs[0].hash


def test_merge_and_set_path():
    """Dicts merge key by key, lists and scalars are replaced, neither input changes."""
    a = {"x": {"y": 1, "z": [1, 2]}, "k": 3}
    b = {"x": {"z": [5]}, "new": {"n": 1}}
    assert merge(a, b) == {"x": {"y": 1, "z": [5]}, "k": 3, "new": {"n": 1}}
    assert a == {"x": {"y": 1, "z": [1, 2]}, "k": 3}
    assert set_path("a.b.c", 4) == {"a": {"b": {"c": 4}}}
    assert run_hash({"a": 1, "b": 2}) == run_hash({"b": 2, "a": 1})


BAD_SWEEPS = {
    "bad_variant": ("axes:\n  law:\n    FSG: {controller: {switching_gain: {law: BOGUS}}}\n",
                    "axis law = FSG: controller.switching_gain.law: 'BOGUS' is not a switching gain law"),
    "bad_path": ("axes:\n  x: {path: controller.level1.kcc, values: [1]}\n",
                 "axis x = 1: controller.level1.kcc: unknown key"),
    "bad_value_type": ("axes:\n  mu: {path: controller.switching_gain.mu, values: [fast]}\n",
                       "axis mu = fast: controller.switching_gain.mu: 'fast' should be a number"),
    "design_rule": ("axes:\n  kc: {path: controller.level1.kc, values: [[0.05, 0.05, 0.05]]}\n",
                    "Section 6 rule level1_bandwidth is broken"),
    "unknown_key": ("axes:\n  seed: {path: seed, values: [1]}\nfoo: 1\n", "foo: unknown key"),
    "no_axes": ("axes: {}\n", "axes: {} should be a mapping of at least one axis"),
    "bad_base": ("axes:\n  seed: {path: seed, values: [1]}\n", "base: no such scenario"),
    "pulling_force": ("axes:\n  fz: {path: controller.level1.fz_ref, values: [-15.0, 20.0]}\n",
                      "axis fz = 20: controller.level1.fz_ref: 20.0 pulls the tool away from "
                      "the part"),
    "force_beyond_the_sensor": ("axes:\n  fz: {path: controller.level1.fz_ref, "
                                "values: [-15.0, -150.0]}\n",
                                "axis fz = -150: controller.level1.fz_ref: -150.0 is beyond the "
                                "sensor's z range"),
    "base_not_a_name": ("axes:\n  seed: {path: seed, values: [1]}\n",
                        "base: 5 should name a scenario file or a shipped scenario"),
    "empty_map": ("axes:\n  seed: {path: seed, values: [1]}\nmap: {}\n",
                  "map.kind: '' is not a map kind (disturbance or unmodeled)"),
    "map_u_plus": ("axes:\n  law: {path: seed, values: [1]}\nmap: {kind: unmodeled, "
                   "u_plus: [1]}\n", "map.u_plus: [1] should be a number"),
    "map_unknown_key": ("axes:\n  seed: {path: seed, values: [1]}\nmap: {kind: disturbance, "
                        "axis: seed, colour: red}\n", "map.colour: unknown key"),
}


@pytest.mark.parametrize("case", sorted(BAD_SWEEPS))
def test_a_bad_sweep_is_one_line_exit_2_and_nothing_written(case, tmp_path, capsys):
    """Every resolved run is checked before anything is submitted: one line naming the
    sweep file, the axis, the value and the key; exit 2; no folder."""
    text, expected = BAD_SWEEPS[case]
    base = {"bad_base": "base: no_such_base\n", "base_not_a_name": "base: 5\n"}.get(
        case, "base: comparison_asg\n")
    path = write(tmp_path, "kind: sweep\nname: bad\n" + base + text)
    out = tmp_path / "out"
    status = main(["sweep", str(path), "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2
    assert len(err) == 1, err
    assert str(path) in err[0] and expected in err[0], err[0]
    assert not out.exists()


@pytest.fixture(scope="module")
def finished_sweep(tmp_path_factory):
    """The 2x2 sweep run once on a 2-worker LocalCluster."""
    tmp = tmp_path_factory.mktemp("sweep")
    path = write(tmp, SWEEP_2X2)
    out = tmp / "out"
    summary = run_sweep(load_sweep(path), out, SweepOptions(workers=2, progress_stream=None))
    return path, out, summary


@pytest.mark.slow
def test_sweep_writes_every_run_and_every_column(finished_sweep):
    """Four completed rows, one column per axis, run, status, reason, the scalar metrics,
    the gain's min/max/final and each phase's metrics; a folder per run with metrics.json
    and log.npz; sweep.yaml, summary.md and plots."""
    path, out, summary = finished_sweep
    assert summary["ran"] == 4 and summary["failed"] == 0
    statuses = [r["status"] for r in rows(out)]
    assert (summary["completed"], summary["aborted"]) == (
        statuses.count("completed"), statuses.count("aborted"))
    assert summary["completed"] + summary["aborted"] == 4
    table = rows(out)
    assert len(table) == 4
    for column in ("law", "seed", "run", "status", "reason", "force_rms_error_N",
                   "contact_fraction", "contact_losses", "sliding_fraction", "tilt_rms_deg",
                   "xy_rms_mm", "real_time_factor", "gain.min", "gain.max", "gain.final",
                   "phase.start.force_rms_error_N", "phase.start.gain.max"):
        assert column in table[0], column
    assert {r["status"] for r in table} == {"completed"}
    assert {(r["law"], r["seed"]) for r in table} == {("FSG", "1"), ("FSG", "2"),
                                                      ("ASG", "1"), ("ASG", "2")}
    for r in table:
        folder = out / "runs" / r["run"]
        assert (folder / "metrics.json").is_file() and (folder / "log.npz").is_file()
        assert not (folder / "recording.html").exists()
    assert not list((out / "runs").glob(".*.tmp"))
    assert "FSG" in (out / "summary.md").read_text()
    assert (out / "sweep.yaml").is_file()
    assert (out / "plots" / "force_rms_error_N.png").stat().st_size > 5000
    # the two laws really ran: FSG's gain is fixed, M5's adapts
    gains = {r["law"]: float(r["gain.max"]) - float(r["gain.min"]) for r in table}
    assert gains["FSG"] == 0.0 and gains["ASG"] > 0.0


@pytest.mark.slow
def test_existing_folder_is_refused_without_resume_or_force(finished_sweep, capsys):
    """A second sweep into the same folder: exit 2, one line, the runs untouched."""
    path, out, _ = finished_sweep
    before = (out / "runs.csv").read_text()
    assert main(["sweep", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--resume" in err[0]
    assert (out / "runs.csv").read_text() == before


@pytest.mark.slow
def test_resume_runs_nothing_when_done_and_only_what_is_missing(finished_sweep):
    """--resume with every run finished runs none; with one run folder deleted, only it."""
    path, out, _ = finished_sweep
    sweep = load_sweep(path)
    stamps = {p.name: (p / "run.json").stat().st_mtime_ns for p in (out / "runs").iterdir()}
    summary = run_sweep(sweep, out, SweepOptions(resume=True, progress_stream=None))
    assert summary["ran"] == 0 and summary["skipped"] == 4
    import shutil
    shutil.rmtree(out / "runs" / "law=ASG__seed=2")
    summary = run_sweep(sweep, out, SweepOptions(resume=True, workers=1,
                                                 progress_stream=None))
    assert summary["ran"] == 1 and summary["skipped"] == 3
    assert len(rows(out)) == 4 and {r["status"] for r in rows(out)} == {"completed"}
    for name, stamp in stamps.items():
        if name != "law=ASG__seed=2":
            assert (out / "runs" / name / "run.json").stat().st_mtime_ns == stamp, name


def test_a_run_that_raises_is_failed_with_its_last_line(monkeypatch):
    """run_one turns an exception into a failed run with the exception's last line."""
    from drake_polish.runs import worker as sweep_worker

    def broken(*args, **kwargs):
        raise RuntimeError("first line\nthe last line")
    monkeypatch.setattr(sweep_worker, "run_scenario", broken)
    from drake_polish.config_io import read_scenario_data
    from drake_polish.model_paths import scenarios_dir
    spec = {"name": "r", "hash": "h", "axes": {}, "source": "test",
            "data": read_scenario_data(scenarios_dir() / "comparison_asg.yaml")}
    result = run_one(spec)
    assert result["metrics"]["status"] == "failed"
    assert result["metrics"]["reason"] == "RuntimeError: the last line"
    assert b"failed" in result["files"]["metrics.json"]


@pytest.fixture
def separate_cluster():
    """A LocalCluster started by the test, not by the sweep (as `dask scheduler` would)."""
    from distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           host="127.0.0.1", dashboard_address=None, silence_logs=40)
    client = Client(cluster)
    yield cluster, client
    client.close()
    cluster.close()


@pytest.mark.slow
def test_scheduler_option_runs_on_an_existing_cluster(tmp_path, separate_cluster):
    """--scheduler submits to a cluster the sweep did not start, through the same path."""
    cluster, _ = separate_cluster
    path = write(tmp_path, SWEEP_2X2)
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--scheduler",
                 cluster.scheduler_address, "--duration", "1.0"]) == 0
    assert [r["status"] for r in rows(out)] == ["completed"] * 4
    assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")


@pytest.mark.slow
def test_a_killed_worker_loses_no_run(tmp_path, separate_cluster):
    """One worker process killed while the sweep runs: its task is retried on another
    worker and every run completes."""
    cluster, client = separate_cluster
    text = SWEEP_2X2.replace("values: [1, 2]", "values: [1, 2, 3]").replace(
        "duration: 4.5", "duration: 2.5")
    path = write(tmp_path, text)
    out = tmp_path / "out"
    pids = list(client.run(os.getpid).values())
    killed = []

    def kill_one_worker():
        # Wait until the sweep has finished a run (the workers are busy), then kill one.
        deadline = time.time() + 120
        while time.time() < deadline and not (out / "runs.csv").exists():
            time.sleep(0.1)
        while time.time() < deadline and len(rows(out)) < 1:
            time.sleep(0.1)
        os.kill(pids[0], signal.SIGKILL)
        killed.append(pids[0])
    thread = threading.Thread(target=kill_one_worker)
    thread.start()
    summary = run_sweep(load_sweep(path), out, SweepOptions(
        scheduler=cluster.scheduler_address, progress_stream=None))
    thread.join()
    assert killed
    assert summary["total"] == 6 and summary["failed"] == 0
    assert [r["status"] for r in rows(out)] == ["completed"] * 6


def test_shipped_sweep_loads_and_checks():
    """diagrams/sweeps/law_by_seed.yaml: 2 laws x 3 seeds, every run checked."""
    from drake_polish.model_paths import scenarios_dir
    sweep = load_sweep(scenarios_dir() / "sweeps" / "law_by_seed.yaml")
    runs = sweep.runs()
    sweep_module.check_runs(sweep, runs)
    assert len(runs) == 6


SHIPPED_SWEEPS = dict([
    ("law_by_seed", 6), ("force_laws_dynamic", 5), ("force_laws_reorientation", 5),
    ("force_laws_faults_ride_through", 5), ("hand_disturbance", 75),
    ("hand_disturbance_baselines", 45), ("hand_disturbance_late_lift", 24),
    ("hand_drift_band", 27),
    ("asg_variants", 75), ("unmodeled_dynamics", 72), ("lift_rate", 9),
    ("operator_push", 12), ("tilted_starts", 7), ("curved_parts", 11),
    ("part_resolution", 30), ("raster_spacing", 6), ("removal_by_law", 15),
    ("removal_spacing", 6), ("identified_check", 4), ("identified_station", 10),
    ("identified_friction", 16), ("identified_pid_friction", 8), ("identified_pid_gains", 2),
    ("authors_level2", 48),
    ("tuned_hand", 30), ("tuned_dynamic", 5), ("tuned_reorientation", 5)])


@pytest.mark.parametrize("name, count", SHIPPED_SWEEPS.items())
def test_every_shipped_sweep_loads_and_every_run_checks(name, count):
    """Every sweep in diagrams/sweeps/ resolves to its grid and each run is a valid
    scenario (nothing is simulated)."""
    from drake_polish.model_paths import scenarios_dir
    sweep = load_sweep(scenarios_dir() / "sweeps" / f"{name}.yaml")
    runs = sweep.runs()
    sweep_module.check_runs(sweep, runs)
    assert len(runs) == count


def test_every_sweep_file_is_in_the_list_above():
    from drake_polish.model_paths import scenarios_dir
    names = {p.stem for p in (scenarios_dir() / "sweeps").glob("*.yaml")}
    assert names == set(SHIPPED_SWEEPS)


@pytest.mark.slow
def test_ctrl_c_keeps_finished_runs_and_resume_continues(tmp_path):
    """SIGINT to `drake-polish sweep` while it runs: exit 130, every finished run kept
    (folder and row), and --resume runs only the rest."""
    import subprocess
    import sys
    text = SWEEP_2X2.replace("values: [1, 2]", "values: [1, 2, 3]")
    path = write(tmp_path, text)
    out = tmp_path / "out"
    command = [sys.executable, "-m", "drake_polish.cli", "sweep", str(path), "--out", str(out),
               "--workers", "1"]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.time() + 180
    while time.time() < deadline and not (
            (out / "runs.csv").exists() and len(rows(out)) >= 1):
        time.sleep(0.2)
    process.send_signal(signal.SIGINT)
    assert process.wait(timeout=120) == 130
    kept = rows(out)
    assert 1 <= len(kept) < 6
    for r in kept:
        assert r["status"] == "completed"
        assert (out / "runs" / r["run"] / "metrics.json").is_file()
    summary = run_sweep(load_sweep(path), out, SweepOptions(resume=True, workers=2,
                                                            progress_stream=None))
    assert summary["skipped"] == len(kept) and summary["ran"] == 6 - len(kept)
    assert [r["status"] for r in rows(out)] == ["completed"] * 6


# ---------------------------------------------------------------------------------------
# Runs that were stopped: counted, named and marked apart (synthetic rows).

def _drift_sweep(seeds=()):
    from drake_polish.sweeps.spec import Axis, Sweep
    axes = [Axis("law", "variants", ["FSG", "M5"], ["FSG", "M5"], [{}, {}]),
            Axis("drift_m", "values", ["0", "0.01", "0.02"], [0.0, 0.01, 0.02], [{}] * 3,
                 "station.plate_support.hand.drift_amplitude")]
    if seeds:
        axes.append(Axis("seed", "values", [str(s) for s in seeds], list(seeds),
                         [{}] * len(seeds), "seed"))
    return Sweep(source="", name="drift", description="Drift by law.", base="",
                 base_data={}, overrides={}, axes=axes)


ABORT_REASON = "supervisor: contact lost (|Fz| < 1 N for 0.5 s) at 16.3 s"


def _drift_rows(seeds=("1",)):
    """Every run completed but M5 at 20 mm of drift (aborted at 16.3 s with contact
    fraction 1.0, as in the issue) and FSG at 20 mm in the last seed (failed)."""
    rows = []
    for law in ("FSG", "M5"):
        for k, drift in enumerate(("0", "0.01", "0.02")):
            for seed in seeds:
                row = {"law": law, "drift_m": drift, "run": f"law={law}__drift_m={drift}"
                       + (f"__seed={seed}" if len(seeds) > 1 else ""),
                       "status": "completed", "reason": "", "t_end": 30.0,
                       "contact_fraction": 0.9 - 0.1 * k, "contact_losses": 0,
                       "force_rms_error_N": 0.3 + k, "force_max_abs_error_N": 1.0 + k,
                       "sliding_fraction": 0.6, "tilt_rms_deg": 0.2, "xy_rms_mm": 0.4,
                       "accel_z_rms": 0.02, "gain.max": 0.01}
                if len(seeds) > 1:
                    row["seed"] = seed
                if law == "M5" and drift == "0.02":
                    row.update(status="aborted", reason=ABORT_REASON, t_end=16.3,
                               t_abort=16.3, contact_fraction=1.0)
                    del row["force_rms_error_N"]  # a value it does not have
                if law == "FSG" and drift == "0.02" and seed == seeds[-1]:
                    row = {k: row[k] for k in ("law", "drift_m", "run", "seed")
                           if k in row}
                    row.update(status="failed", reason="worker died (KilledWorker)")
                rows.append(row)
    return rows


@pytest.mark.parametrize("seeds", [("1",), ("1", "2")])
def test_the_summary_counts_completed_aborted_and_failed_apart_and_names_the_stopped(seeds):
    from drake_polish.sweeps.tables import status_counts, summary_table
    rows = _drift_rows(seeds)
    sweep = _drift_sweep([int(s) for s in seeds] if len(seeds) > 1 else ())
    n = len(seeds)
    assert status_counts(rows) == {"completed": 5 * n - 1, "aborted": n, "failed": 1}
    text = summary_table(sweep, rows)
    lines = text.splitlines()
    header = next(line for line in lines if line.startswith("| law |"))
    cells = [c.strip() for c in header.strip("|").split("|")]
    assert cells[:6] == ["law", "drift (m)", "runs", "completed", "aborted", "failed"]
    assert "finished" not in text
    m5 = next(line for line in lines if line.startswith("| M5 | 0.02 |"))
    m5_cells = [c.strip() for c in m5.strip("|").split("|")]
    assert m5_cells[2:6] == [str(n), "0", str(n), "0"]
    # Its contact fraction (1.0 up to the stop) is not a completed run's: none here.
    assert m5_cells[6] == "n/a"
    fsg = next(line for line in lines if line.startswith("| FSG | 0.02 |"))
    assert [c.strip() for c in fsg.strip("|").split("|")][2:6] == [
        str(n), str(n - 1), "0", "1"]
    assert f"{6 * n} runs: {5 * n - 1} completed, {n} aborted, 1 failed." in text
    stopped = text[text.index("Runs stopped (aborted)"):]
    assert f"- law=M5__drift_m=0.02{'__seed=1' if n > 1 else ''}: aborted at 16.30 s: " \
           f"{ABORT_REASON}" in stopped
    assert "worker died (KilledWorker)" in text[text.index("Runs that failed"):]


def _stopped_marks(ax):
    """(x, y, in data coordinates?) of every × on the axes."""
    marks = []
    for line in ax.get_lines():
        if line.get_marker() == "x":
            data = line.get_transform() == ax.transData
            marks += [(float(x), float(y), data) for x, y in zip(line.get_xdata(),
                                                                  line.get_ydata())]
    return marks


@pytest.mark.parametrize("seeds", [("1",), ("1", "2")])
def test_the_sweep_figures_mark_the_aborted_run_and_draw_only_completed_ones(seeds):
    """M5's contact fraction at 20 mm (1.0 up to its stop) is a ×, not a point of its line;
    its force RMS, which it has none of, a × at the foot of the axes."""
    from drake_polish.sweeps.figures import NO_VALUE_LABEL, STOPPED_LABEL, sweep_figures
    sweep = _drift_sweep([int(s) for s in seeds] if len(seeds) > 1 else ())
    figures = dict(sweep_figures(sweep, _drift_rows(seeds)))
    ax = figures["contact_fraction.png"].axes[0]
    lines = {line.get_label(): line for line in ax.get_lines()}
    assert list(lines["M5"].get_xdata()) == [0.0, 0.01]  # the completed runs only
    # FSG at 20 mm failed in the last seed: a point there only with another seed.
    assert list(lines["FSG"].get_xdata()) == [0.0, 0.01, 0.02][:2 + (len(seeds) > 1)]
    assert _stopped_marks(ax) == [(0.02, 1.0, True)] * len(seeds)
    assert STOPPED_LABEL in [t.get_text() for t in ax.get_legend().get_texts()]
    counts = f"{5 * len(seeds) - 1} completed, {len(seeds)} aborted, 1 failed"
    assert counts in ax.get_title()
    ax = figures["force_rms_error_N.png"].axes[0]
    assert [(x, data) for x, _, data in _stopped_marks(ax)] == [(0.02, False)] * len(seeds)
    assert NO_VALUE_LABEL in [t.get_text() for t in ax.get_legend().get_texts()]
    # Every figure of a metric marks it.
    assert all(_stopped_marks(f.axes[0]) for name, f in figures.items())


def test_the_heat_maps_and_bars_mark_the_aborted_run():
    from drake_polish.sweeps.figures import sweep_figures
    from drake_polish.sweeps.spec import Axis, Sweep
    mu = Axis("mu", "values", ["0.01", "0.02"], [0.01, 0.02], [{}, {}], "controller.mu")
    drift = _drift_sweep().axes[1]
    rows = [{"mu": m, "drift_m": d, "run": f"{m}-{d}", "status": "completed",
             "contact_losses": 0, "force_rms_error_N": 0.3, "sliding_fraction": 0.5}
            for m in mu.labels for d in drift.labels]
    rows[-1].update(status="aborted", reason="watchdog: late tick")
    heat = Sweep("", "heat", "", "", {}, {}, [mu, drift])
    figures = dict(sweep_figures(heat, rows))
    ax = figures["heatmap_heat_force_rms_error_N.png"].axes[0]
    assert _stopped_marks(ax) == [(1.0, 2.0, True)]  # x: mu = 0.02, y: drift = 0.02
    assert np.ma.getmaskarray(ax.get_images()[0].get_array())[2, 1]  # no completed value
    bars = Sweep("", "bars", "", "", {}, {}, [_drift_sweep().axes[0]])
    rows = [{"law": "FSG", "run": "a", "status": "completed", "force_rms_error_N": 0.3},
            {"law": "M5", "run": "b", "status": "aborted", "reason": "r",
             "force_rms_error_N": 2.0}]
    ax = dict(sweep_figures(bars, rows))["force_rms_error_N.png"].axes[0]
    assert _stopped_marks(ax) == [(1.0, 2.0, True)]
    assert [p.get_height() for p in ax.patches] == [0.3]  # M5's bar: no completed run


def test_the_disturbance_map_marks_an_aborted_run_without_a_value(tmp_path):
    """M5 at 20 mm was stopped before the phase's end: no phase value; map.png marks it
    at the foot of both panels, where it used to drop it without a mark."""
    from drake_polish.sweeps.maps import MapSpec, plot_disturbance
    from matplotlib.figure import Figure
    rows = [dict(r, **{"phase.held.force_rms_error_N": 0.5, "phase.held.force_max_abs_error_N": 2.0})
            for r in _drift_rows() if r["status"] != "failed"]
    m5 = next(r for r in rows if r["status"] == "aborted")
    del m5["phase.held.force_rms_error_N"], m5["phase.held.force_max_abs_error_N"]
    kept = []
    save = Figure.savefig
    try:
        Figure.savefig = lambda fig, *a, **k: kept.append(fig) or save(fig, *a, **k)
        plot_disturbance(MapSpec(kind="disturbance", axis="drift_m", phase="held"), rows,
                         ["law"], ["0", "0.01", "0.02"], tmp_path / "map.png", "drift")
    finally:
        Figure.savefig = save
    top, bottom = kept[0].axes
    for ax in (top, bottom):
        assert [(x, data) for x, _, data in _stopped_marks(ax)] == [(0.02, False)]
    assert "× at the foot: aborted run without a value" in [
        t.get_text() for t in top.get_legend().get_texts()]
    assert "4 completed, 1 aborted, 0 failed" in top.get_title()
