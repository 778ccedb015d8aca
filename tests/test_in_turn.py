"""bench.in_turn: the removal map's cost with both runs in one process, advanced in turn.

The costs themselves are measured and reported (docs/removal.md), never asserted.
"""

import contextlib
import json

import pytest
import yaml

from drake_polish.bench import in_turn
from drake_polish.bench.bench import is_bench_json
from drake_polish.bench.in_turn import (advance_in_turn, in_turn_cost, in_turn_report,
                                        removal_cost_in_turn)
from drake_polish.cli import main
from drake_polish.config_io import resolve_shipped


@pytest.mark.slow
def test_a_short_run_in_turn_times_both_runs_and_finds_them_alike():
    """comparison_asg's first second with the map and without it: both timed per plant
    step, the chunks as asked, and the two plants in the same state at the end (else it
    raises)."""
    run = removal_cost_in_turn(str(resolve_shipped("comparison_asg", "scenario")),
                               duration=1.0, chunk=0.25)
    assert run["label"] == "in turn" and run["duration"] == 1.0 and run["chunk"] == 0.25
    assert run["plant_step"] == 0.0025
    for key in ("wall_per_step_us", "cpu_per_step_us"):
        assert set(run[key]) == {"on", "off"} and all(v > 0 for v in run[key].values())
    assert -1 < run["chunk_cost_median"] < 10


@pytest.mark.slow
def test_a_run_its_supervisor_stops_is_refused(tmp_path):
    """A broken sensor cable at 0.3 s: the supervisor stops both runs, and a safe stop is
    not a cost of the scenario's work."""
    data = yaml.safe_load(resolve_shipped("comparison_asg", "scenario").read_text())
    data["faults"] = {"nonfinite_from": 0.3}
    path = tmp_path / "cut_cable.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(RuntimeError, match="supervisor stopped the run"):
        removal_cost_in_turn(str(path), duration=2.0, chunk=0.5)


class _Clock:
    """perf_counter and process_time of a machine whose time moves only when a fake
    simulator steps."""
    def __init__(self):
        self.now = 0.0

    def perf_counter(self):
        return self.now

    def process_time(self):
        return 0.5 * self.now


class _FakeSimulator:
    def __init__(self, name, calls, clock, cost):
        self.name, self.calls, self.clock, self.cost = name, calls, clock, cost

    def AdvanceTo(self, t):
        self.calls.append((self.name, t))
        self.clock.now += self.cost

    def get_context(self):
        return None


def _fakes(monkeypatch, on_cost=1.2, off_cost=1.0):
    clock, calls = _Clock(), []
    monkeypatch.setattr(in_turn, "time", clock)
    return calls, {"on": _FakeSimulator("on", calls, clock, on_cost),
                   "off": _FakeSimulator("off", calls, clock, off_cost)}


def test_the_two_runs_take_turns_the_order_swapped_every_chunk(monkeypatch):
    calls, simulators = _fakes(monkeypatch)
    chunks = []
    wall, cpu, t = advance_in_turn(simulators, lambda: 2.0, 0.5,
                                   after_chunk=lambda: chunks.append(len(calls)))
    assert calls == [("on", 0.5), ("off", 0.5), ("off", 1.0), ("on", 1.0),
                     ("on", 1.5), ("off", 1.5), ("off", 2.0), ("on", 2.0)]
    assert chunks == [2, 4, 6, 8] and t == 2.0
    assert wall["on"] == pytest.approx([1.2] * 4) and wall["off"] == pytest.approx([1.0] * 4)
    assert cpu["on"] == pytest.approx([0.6] * 4) and cpu["off"] == pytest.approx([0.5] * 4)


def test_the_stop_is_asked_before_every_chunk(monkeypatch):
    """A planned path's end, known once the tool has engaged, ends both runs there."""
    calls, simulators = _fakes(monkeypatch)
    stops = iter([5.0, 0.7, 0.7])
    _, _, t = advance_in_turn(simulators, lambda: next(stops), 0.5)
    assert t == 0.7 and calls[-1][1] == 0.7 and len(calls) == 4


def test_the_cost_is_per_plant_step_and_the_chunks_median():
    wall = {"on": [0.3, 0.2, 0.25], "off": [0.2, 0.2, 0.2]}
    cpu = {"on": [0.3, 0.2, 0.2], "off": [0.2, 0.2, 0.2]}
    run = in_turn_cost(wall, cpu, 1.5, 0.0025, 0.5)
    assert run["wall_per_step_us"]["on"] == pytest.approx(1e6 * 0.75 / 600)
    assert run["wall_per_step_us"]["off"] == pytest.approx(1000.0)
    assert run["cpu_per_step_us"]["on"] == pytest.approx(1e6 * 0.7 / 600)
    assert run["chunk_cost_median"] == pytest.approx(0.25)
    assert run["duration"] == 1.5 and run["plant_step"] == 0.0025


def test_runs_that_end_apart_are_not_a_cost(monkeypatch):
    class Built:
        diagram = controller = supervisor = None

    class Scenario:
        duration = 1.0

        class reference:
            hold_at_end = None

        class controller:
            period = 0.02

        class station:
            class plant:
                time_step = 0.5

    class Timer:
        @contextlib.contextmanager
        def attached(self):
            yield
    _, simulators = _fakes(monkeypatch)
    monkeypatch.setattr(in_turn, "start_run", lambda path, with_map: (
        Scenario, Built(), simulators["on" if with_map else "off"]))
    monkeypatch.setattr("drake_polish.systems.timing.profile_diagram", lambda *a, **k: Timer())
    monkeypatch.setattr(in_turn, "_refuse_a_stopped_run", lambda runs: None)
    states = iter([[1.0], [1.5]])
    monkeypatch.setattr(in_turn, "plant_state", lambda built, simulator: next(states))
    with pytest.raises(RuntimeError, match="different states"):
        removal_cost_in_turn("any", chunk=0.5)


def _round(on, off):
    return {"label": "in turn", "plant_step": 0.0025, "duration": 185.0, "chunk": 0.5,
            "chunk_cost_median": on / off - 1, "wall_per_step_us": {"on": on, "off": off},
            "cpu_per_step_us": {"on": on, "off": off}}


def test_the_report_judges_the_median_of_the_rounds_against_the_goal():
    met = in_turn_report("raster_flat", [_round(1100, 1000), _round(1200, 1000),
                                         _round(1130, 1000)])
    assert "+13.0% in wall time, the median of 3 rounds: met (≤ +15%)" in met
    assert "| 2 | 1200 / 1000 | +20.0% |" in met
    missed = in_turn_report("raster_flat", [_round(1160, 1000)])
    assert "+16.0% in wall time: **not met**" in missed


@pytest.mark.parametrize("flag", [["--serial"], ["--window", "3"], ["--readme", "x.md"]])
def test_flags_in_turn_cannot_use_are_refused(flag, capsys):
    assert main(["bench", "raster_flat", "--in-turn", *flag]) == 2
    assert f"--in-turn and {flag[0]} cannot be used together" in capsys.readouterr().err


def test_the_command_measures_each_scenario_once_a_round_and_writes_its_rounds(
        monkeypatch, tmp_path, capsys):
    """`bench raster_flat+removal raster_flat --in-turn --repeat 2 --json F`: one scenario,
    the suffix dropped, measured twice; the file is a bench's (what --force may replace)."""
    measured = []

    def fake(path, duration):
        measured.append((path.rsplit("/", 1)[-1], duration))
        return _round(1100.0 + 10 * len(measured), 1000.0)
    monkeypatch.setattr("drake_polish.bench.bench.removal_cost_in_turn", fake)
    out = tmp_path / "in_turn.json"
    assert main(["bench", "raster_flat+removal", "raster_flat", "--in-turn", "--repeat", "2",
                 "--duration", "3", "--json", str(out)]) == 0
    assert measured == [("raster_flat.yaml", 3.0)] * 2
    data = json.loads(out.read_text())
    assert list(data) == ["raster_flat"] and len(data["raster_flat"]) == 2
    assert is_bench_json(out)
    assert "+11.5% in wall time, the median of 2 rounds: met" in capsys.readouterr().out
