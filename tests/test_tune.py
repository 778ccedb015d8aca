"""Tuning studies (tuning.tune): the machinery, on a stand-in objective (not the
physics): a quadratic's minimum found, a killed study resumed without losing a run, bad tune
files refused, best.yaml a scenario that loads. No test asserts a tuned number of a run."""

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from drake_polish.cli import main
from drake_polish.errors import UsageError
from drake_polish.errors import ScenarioError
from drake_polish.tuning.tune import TuneOptions, run_tune
from drake_polish.tuning.spec import load_tune, set_parameter
from drake_polish.scenario import load_polishing_scenario

QUADRATIC = """kind: tune
name: quadratic
base: comparison_asg
overrides: {{duration: 5}}
cases:
  seed: {{path: seed, values: [1, 2]}}
parameters:
  mu: {{path: controller.switching_gain.mu, low: 0.001, high: 0.1, log: true}}
  engage: {{path: controller.level1.engage_fraction, low: 0.5, high: 1.5}}
objectives:
  - {{metric: force_rms_error_N, direction: minimize, combine: {combine}}}
constraints:
  - {{metric: accel_z_rms, max: 10.0}}
sampler: {sampler}
trials: {trials}
seed: 3
"""


def stand_in(spec: dict) -> dict:
    """A run's result without a run: force_rms_error_N a quadratic bowl in (log10 mu,
    engage) with its minimum 0 at (-2, 1.1), plus 0.01 per seed (so the cases differ)."""
    controller = spec["data"]["controller"]
    x = math.log10(controller["switching_gain"]["mu"])
    y = controller["level1"]["engage_fraction"]
    value = (x + 2.0) ** 2 + (y - 1.1) ** 2 + 0.01 * spec["data"]["seed"]
    metrics = {"status": "completed", "force_rms_error_N": value, "accel_z_rms": 0.01}
    if os.environ.get("STAND_IN_SLEEP"):
        time.sleep(float(os.environ["STAND_IN_SLEEP"]))
    return {"name": spec["name"], "hash": spec["hash"], "axes": spec["axes"],
            "metrics": metrics, "files": {"metrics.json": json.dumps(metrics).encode()}}


def _tune(tmp_path, sampler="tpe", trials=30, combine="max"):
    path = tmp_path / "quadratic.yaml"
    path.write_text(QUADRATIC.format(sampler=sampler, trials=trials, combine=combine))
    return load_tune(path)


@pytest.mark.slow
def test_a_quadratic_stand_in_is_found_in_a_few_trials(tmp_path):
    tune = _tune(tmp_path)
    out = tmp_path / "study"
    summary = run_tune(tune, out, TuneOptions(workers=0, progress_stream=None), stand_in)
    assert summary["trials"] == 30
    rows = (out / "trials.csv").read_text().splitlines()
    assert len(rows) == 31 and "param.mu" in rows[0] and "objective.max force_rms_error_N" in rows[0]
    best = [r for r in rows[1:] if r.startswith(f"{summary['best']},")][0]
    assert float(best.split(",")[rows[0].split(",").index("objective.max force_rms_error_N")]) \
        < 0.02 + 0.05  # the max over the cases carries the seed's 0.02
    # Every trial's cases are written like a sweep's runs.
    assert len(list((out / "trials").glob("*/seed=*/metrics.json"))) == 60
    for name in ("summary.md", "best.yaml", "plots/history_0.png", "plots/importance.png",
                 "index.html"):
        assert (out / name).is_file(), name
    page = (out / "index.html").read_text()  # the study on one page: its trials, linked
    assert page.count('<td class="run"><a href="trials/') == 30 and "param.<wbr>mu" in page


@pytest.mark.slow
def test_best_yaml_is_a_scenario_that_loads_with_the_best_parameters(tmp_path):
    tune = _tune(tmp_path, trials=6)
    out = tmp_path / "study"
    summary = run_tune(tune, out, TuneOptions(workers=0, progress_stream=None), stand_in)
    scenario = load_polishing_scenario(out / "best.yaml")
    trial_dir = out / "trials" / str(summary["best"])
    run = json.loads((trial_dir / "seed=1" / "run.json").read_text())
    assert run["hash"]
    assert scenario.duration == 5.0 and scenario.controller.switching_gain.law == "M5"
    assert 0.001 <= scenario.controller.switching_gain.mu <= 0.1


@pytest.mark.slow
def test_a_killed_study_resumes_without_losing_a_run(tmp_path):
    """The study in a process killed mid-trial (SIGKILL): --resume tells or asks again the
    trial it left running, reuses every run on disk, and ends with the trials asked for."""
    tune_file = tmp_path / "quadratic.yaml"
    tune_file.write_text(QUADRATIC.format(sampler="tpe", trials=8, combine="mean"))
    out = tmp_path / "study"
    script = tmp_path / "study.py"
    script.write_text(
        "import sys\n"
        f"sys.path.insert(0, {str(Path(__file__).parent)!r})\n"
        "from test_tune import stand_in\n"
        "from drake_polish.tuning.tune import TuneOptions, run_tune\n"
        "from drake_polish.tuning.spec import load_tune\n"
        f"run_tune(load_tune({str(tune_file)!r}), {str(out)!r}, TuneOptions(workers=0, "
        "progress_stream=None), stand_in)\n")
    process = subprocess.Popen([sys.executable, str(script)],
                               env=dict(os.environ, STAND_IN_SLEEP="0.4"))
    deadline = time.time() + 120
    while time.time() < deadline and len(list(out.glob("trials/*/*/metrics.json"))) < 5:
        time.sleep(0.05)
    process.send_signal(signal.SIGKILL)
    process.wait()
    runs_before = {p: p.stat().st_mtime_ns for p in out.glob("trials/*/*/metrics.json")}
    assert 5 <= len(runs_before) < 16
    calls = []

    def counting(spec):
        calls.append(spec["hash"])
        return stand_in(spec)
    summary = run_tune(load_tune(tune_file), out, TuneOptions(workers=0, resume=True,
                                                              progress_stream=None), counting)
    assert summary["trials"] >= 8
    for path, stamp in runs_before.items():
        assert path.stat().st_mtime_ns == stamp  # finished runs kept as they were
    # No finished run was run again (by its scenario's hash).
    import optuna
    finished_hashes = {json.loads((p.parent / "run.json").read_text())["hash"]
                       for p in runs_before}
    assert not finished_hashes & set(calls)
    study = optuna.load_study(study_name="quadratic", storage=f"sqlite:///{out / 'study.db'}")
    assert not [t for t in study.trials if t.state == optuna.trial.TrialState.RUNNING]


def test_set_parameter_indexes_a_list_from_the_defaults():
    data = set_parameter({}, "controller.switching_gain.weights[0]", 0.02)
    assert data["controller"]["switching_gain"]["weights"] == [0.02, 1.0, 1.0]


BAD = {
    "not_in_scenario": ("  mu: {path: controller.switching_gain.muu, low: 0.1, high: 1}\n",
                        "parameters.mu.path: 'controller.switching_gain.muu' cannot run"),
    "low_above_high": ("  mu: {path: controller.switching_gain.mu, low: 0.1, high: 0.01}\n",
                       "parameters.mu.low: 0.1 should be below high = 0.01"),
    "log_of_zero": ("  mu: {path: controller.switching_gain.mu, low: 0.0, high: 0.1, log: true}\n",
                    "parameters.mu.low: 0.0 should be > 0 for a log scale"),
    "through_a_value": ("  mu: {path: duration.x, low: 0.1, high: 1}\n",
                        "parameters.mu.path: 'duration.x' cannot run"),
    "low_not_a_number": ("  mu: {path: controller.switching_gain.mu, low: small, high: 1}\n",
                         "parameters.mu.low: 'small' should be a number"),
    "parameter_not_a_mapping": ("  mu: 0.1\n", "parameters.mu: 0.1 should be a mapping with "
                                                "path and low/high or choices"),
    "unknown_parameter_key": ("  mu: {path: controller.switching_gain.mu, low: 0.1, high: 1, "
                              "steps: 3}\n", "parameters.mu.steps: unknown key"),
    "pulling_force": ("  fz: {path: controller.level1.fz_ref, low: -20.0, high: 20.0}\n",
                      "parameters.fz.path: 'controller.level1.fz_ref' cannot run "
                      "(parameters.fz = 20.0): controller.level1.fz_ref: 20.0 pulls"),
}


@pytest.mark.parametrize("case", sorted(BAD) + ["not_a_metric", "cmaes_constraint",
                                                "match_combine"])
def test_a_bad_tune_file_gets_one_line_exit_2_and_nothing_written(case, tmp_path, capsys):
    parameters = BAD.get(case, ("  mu: {path: controller.switching_gain.mu, low: 0.01, "
                                "high: 0.1}\n", None))[0]
    metric = "force_rms_eror_N" if case == "not_a_metric" else "force_rms_error_N"
    sampler = "cmaes" if case == "cmaes_constraint" else "tpe"
    objective = ("{match: {fz_std_N: 3.24}, combine: worst}" if case == "match_combine"
                 else f"{{metric: {metric}}}")
    text = (f"kind: tune\nbase: comparison_asg\nparameters:\n{parameters}"
            f"objectives:\n  - {objective}\n"
            f"constraints:\n  - {{metric: accel_z_rms, max: 0.03}}\nsampler: {sampler}\n")
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    status = main(["tune", str(path), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and len(err) == 1, err
    expected = {"not_a_metric": "objectives[0].metric: 'force_rms_eror_N' is not a metric",
                "cmaes_constraint": "sampler: 'cmaes' takes no constraints",
                "match_combine": "objectives[0].combine: 'worst' should be one of"}.get(
        case, BAD.get(case, (None, None))[1])
    assert expected in err[0] and str(path) in err[0], err[0]
    assert list(tmp_path.iterdir()) == [path]


def test_a_phase_objective_must_name_a_phase(tmp_path):
    path = tmp_path / "phase.yaml"
    path.write_text("kind: tune\nbase: comparison_asg\nparameters:\n"
                    "  mu: {path: controller.switching_gain.mu, low: 0.01, high: 0.1}\n"
                    "objectives:\n  - {metric: phase.lifted.force_rms_error_N}\n")
    with pytest.raises(ScenarioError, match="names no phase of the scenario"):
        load_tune(path)


def test_a_phase_match_may_name_statistics_with_dots_in_them(tmp_path):
    """fz_power_0.1_0.5 and gain.max hold dots: a phase's metric is read to the end."""
    path = tmp_path / "match.yaml"
    path.write_text("kind: tune\nbase: comparison_asg\nparameters:\n"
                    "  mu: {path: controller.switching_gain.mu, low: 0.01, high: 0.1}\n"
                    "objectives:\n  - match: {phase.supported.fz_power_0.1_0.5: 0.14, "
                    "phase.corner lifted.gain.max: 0.02, fz_peak_hz: 0.83}\n")
    tune = load_tune(path)
    assert list(tune.objectives[0].match) == ["phase.supported.fz_power_0.1_0.5",
                                              "phase.corner lifted.gain.max", "fz_peak_hz"]
    path.write_text(path.read_text().replace("fz_power_0.1_0.5", "fz_power_0.1_0.6"))
    with pytest.raises(ScenarioError, match="is not a metric"):
        load_tune(path)


def test_every_shipped_tune_file_loads():
    from drake_polish.model_paths import scenarios_dir
    files = sorted((scenarios_dir() / "tunes").glob("*.yaml"))
    assert files
    for path in files:
        load_tune(path)


def test_resuming_with_another_tune_file_is_refused_and_keeps_the_study(tmp_path, capsys):
    """--resume of a study with a changed tune file: one line, the stored tune.yaml kept."""
    out = tmp_path / "study"
    run_tune(_tune(tmp_path, trials=2), out, TuneOptions(workers=0, progress_stream=None),
             stand_in)
    stored = (out / "tune.yaml").read_text()
    with pytest.raises(UsageError, match="another tune file"):
        run_tune(_tune(tmp_path, trials=2, combine="mean"), out,
                 TuneOptions(workers=0, resume=True, progress_stream=None), stand_in)
    assert (out / "tune.yaml").read_text() == stored


def test_a_list_parameter_sets_one_value_for_every_joint(tmp_path):
    """list: true puts [value] at the path (one bandwidth for all joints), in every run and
    in best.yaml's scenario; a non-boolean list is refused naming the key."""
    from drake_polish.tuning.tune import best_scenario_data
    path = tmp_path / "servo.yaml"
    path.write_text("kind: tune\nbase: comparison_asg\nparameters:\n"
                    "  servo: {path: station.servo.bandwidth_hz, low: 5, high: 30, list: true}\n"
                    "objectives:\n  - {metric: force_rms_error_N}\n")
    tune = load_tune(path)
    data = tune.run_data({"servo": 12.5}, tune.cases[0])
    assert data["station"]["servo"]["bandwidth_hz"] == [12.5]
    assert best_scenario_data(tune, {"servo": 7.0})["station"]["servo"]["bandwidth_hz"] == [7.0]
    path.write_text(path.read_text().replace("list: true", "list: yes please"))
    with pytest.raises(ScenarioError, match="parameters.servo.list"):
        load_tune(path)


@pytest.mark.slow
def test_the_identification_studys_cases_are_the_authors_scenarios():
    """identify_sawyer.yaml's SMC and PID cases run exactly diagrams/authors_smc.yaml and
    authors_pid.yaml (but for their names, and the switching gain a PI does not use): the
    study fits what the docs say it fits (a point's circle settings unused too)."""
    from scenario_compare import comparable
    from drake_polish.config_io import merge
    from drake_polish.scenario import polishing_scenario_from_data
    repo = Path(__file__).resolve().parents[1] / "diagrams"
    tune = load_tune(repo / "tunes" / "identify_sawyer.yaml")
    for case in tune.cases:
        data = merge(merge(tune.base_data, tune.overrides), case.settings)
        expected = load_polishing_scenario(repo / f"authors_{case.labels['law'].lower()}.yaml")
        assert comparable(polishing_scenario_from_data(data)[0]) == comparable(expected), \
            case.name


@pytest.mark.slow
def test_the_wide_studys_pid_gains_start_from_the_design_rule():
    """identify_sawyer_wide.yaml writes the PI's gains out (so that z's can vary): they are
    the design rule's on the authors' Kc, to the three figures written."""
    import numpy as np
    from drake_polish.systems.pi_force_task import PIForceTaskConfig
    repo = Path(__file__).resolve().parents[1] / "diagrams"
    tune = load_tune(repo / "tunes" / "identify_sawyer_wide.yaml")
    kp, ki = PIForceTaskConfig().gains(load_polishing_scenario(
        repo / "authors_pid.yaml").controller.level1.kc)
    pi = tune.overrides["controller"]["pi"]
    np.testing.assert_allclose(pi["kp"], kp, rtol=2e-3)
    np.testing.assert_allclose(pi["ki"], ki, rtol=2e-3)


def test_a_study_is_the_same_wherever_its_shipped_base_is_installed():
    """--resume compares what a study asks, not where its files lie: the same tune with its
    base in another install is the same study; another base, or another bound, is not."""
    from drake_polish.tuning.tune import _same_study
    tune = load_tune(Path(__file__).resolve().parents[1] / "diagrams" / "tunes"
                     / "tune_m5_hand.yaml")
    resolved = tune.resolved()
    elsewhere = dict(resolved, base="/site-packages/drake_polish/diagrams/hand_held.yaml",
                     source="/home/user/tune_m5_hand.yaml")
    assert _same_study(elsewhere, resolved)
    assert not _same_study(dict(resolved, base="/x/comparison_asg.yaml"), resolved)
    tighter = dict(resolved, constraints=[dict(c, max=0.03) for c in resolved["constraints"]])
    assert not _same_study(tighter, resolved)


@pytest.mark.parametrize("entry, expected", [
    ("trials: 0\n", "trials: 0 should be a whole number >= 1"),
    ("trials: 2.5\n", "trials: 2.5 should be a whole number"),
    ("sampler: 5\n", "sampler: 5 should be a string"),
    ("objectives:\n  - 5\n", "objectives[0]: 5 should be a mapping (metric, direction, "
                              "combine)"),
    ("objectives:\n  - {match: {fz_std_N: high}}\n",
     "objectives[0].match.fz_std_N: 'high' should be a number"),
    ("constraints:\n  - {metric: accel_z_rms, max: [1]}\n",
     "constraints[0].max: [1] should be a number"),
    ("constraints:\n  - {metric: accel_z_rms}\n",
     "constraints[0]: {'metric': 'accel_z_rms'} needs max or min")])
def test_a_tune_files_keys_are_typed_with_file_key_and_value(entry, expected, tmp_path):
    """Every key but the overrides and the cases (partial scenarios) is typed like a
    scenario's: a wrong type or a missing bound is one error naming the key."""
    text = ("kind: tune\nbase: comparison_asg\nparameters:\n"
            "  mu: {path: controller.switching_gain.mu, low: 0.01, high: 0.1}\n")
    if not entry.startswith("objectives"):
        text += "objectives:\n  - {metric: force_rms_error_N}\n"
    path = tmp_path / "typed.yaml"
    path.write_text(text + entry)
    with pytest.raises(ScenarioError) as error:
        load_tune(path)
    assert str(error.value) == f"{path}: {expected}" or expected in str(error.value), \
        str(error.value)
    assert error.value.file == str(path)


def test_typed_choices_and_orders_are_the_files(tmp_path):
    """Choices keep their YAML type (1 a whole number, M5 a string), and the parameters
    and a match keep the file's order (a typed mapping's is the loader's)."""
    path = tmp_path / "choices.yaml"
    path.write_text("kind: tune\nbase: comparison_asg\nparameters:\n"
                    "  relax: {path: controller.switching_gain.relax_samples, choices: [2, 1]}\n"
                    "  law: {path: controller.switching_gain.law, choices: [M5, EQ]}\n"
                    "  a_mu: {path: controller.switching_gain.mu, low: 0.01, high: 0.1}\n"
                    "objectives:\n  - match: {fz_std_N: 3.0, accel_z_rms: 0.01}\n")
    tune = load_tune(path)
    assert [p.name for p in tune.parameters] == ["relax", "law", "a_mu"]
    assert tune.parameters[0].choices == [2, 1]
    assert [type(c) for c in tune.parameters[0].choices] == [int, int]
    assert tune.parameters[1].choices == ["M5", "EQ"]
    assert list(tune.objectives[0].match) == ["fz_std_N", "accel_z_rms"]


def aborting_stand_in(spec: dict) -> dict:
    """stand_in, but the run of seed 2 is stopped at 3.2 s wherever mu > 0.01 (the
    supervisor's way: status aborted, a reason, t_abort), and with mu > 0.05 it fails."""
    result = stand_in(spec)
    mu = spec["data"]["controller"]["switching_gain"]["mu"]
    if spec["data"]["seed"] == 2 and mu > 0.01:
        metrics = dict(result["metrics"], status="aborted", t_abort=3.2,
                       reason="supervisor: excessive force (|Fz| 61.0 N > 60 N)")
        if mu > 0.05:
            metrics = {"status": "failed", "reason": "simulation error at t = 0.100 s: boom"}
        result.update(metrics=metrics, files={"metrics.json": json.dumps(metrics).encode()})
    return result


def test_a_study_counts_and_names_the_runs_that_were_stopped(tmp_path, monkeypatch):
    """summary.md and run_tune's summary count the runs completed, aborted and failed; the
    summary names each stopped run, when and why; the history marks such a trial with a ×
    on whole trial numbers; trials.csv counts each trial's runs."""
    from matplotlib.figure import Figure
    from drake_polish.tuning.trials import run_counts
    kept = []
    save = Figure.savefig
    monkeypatch.setattr(Figure, "savefig",
                        lambda fig, *a, **k: kept.append(fig) or save(fig, *a, **k))
    tune = _tune(tmp_path, sampler="random", trials=12)
    out = tmp_path / "study"
    summary = run_tune(tune, out, TuneOptions(workers=0, progress_stream=None),
                       aborting_stand_in)
    import optuna
    study = optuna.load_study(study_name="quadratic", storage=f"sqlite:///{out / 'study.db'}")
    mus = {t.number: t.params["mu"] for t in study.trials}
    aborted = sorted(n for n, mu in mus.items() if 0.01 < mu <= 0.05)
    failed = sorted(n for n, mu in mus.items() if mu > 0.05)
    assert aborted, mus  # the seed of the sampler gives some of each
    expected = {"completed": 24 - len(aborted) - len(failed), "aborted": len(aborted),
                "failed": len(failed)}
    assert run_counts(study.trials) == expected
    assert {k: summary[k] for k in expected} == expected
    text = (out / "summary.md").read_text()
    assert (f"Runs: {expected['completed']} completed, {expected['aborted']} aborted, "
            f"{expected['failed']} failed") in text
    for n in aborted:
        assert (f"- trial {n}, seed=2: aborted at 3.20 s: supervisor: excessive force "
                "(|Fz| 61.0 N > 60 N)") in text
    for n in failed:
        assert f"- trial {n}, seed=2: failed: simulation error at t = 0.100 s: boom" in text
    assert "mean force RMS error (N)" in text or "max force RMS error (N)" in text
    history = next(f for f in reversed(kept)
                   if f.axes[0].get_title().startswith("quadratic: history"))
    ax = history.axes[0]
    crosses = [x for line in ax.get_lines() if line.get_marker() == "x"
               for x in line.get_xdata()]
    assert sorted(crosses) == aborted
    ticks = [t for t in ax.get_xticks() if ax.get_xlim()[0] <= t <= ax.get_xlim()[1]]
    assert ticks and all(float(t).is_integer() for t in ticks), ticks
    assert "max force RMS error (N)" in ax.get_ylabel()
    rows = (out / "trials.csv").read_text().splitlines()
    header = rows[0].split(",")
    for n in aborted:
        row = next(r.split(",") for r in rows[1:] if r.startswith(f"{n},"))
        assert row[header.index("runs.aborted")] == "1"
        assert row[header.index("runs.completed")] == "1"
