"""bench.in_turn: the removal map's cost with both runs in one process, advanced in turn.

The costs themselves are measured and reported (docs/removal.md), never asserted.
"""

import pytest

from drake_polish.bench import in_turn
from drake_polish.bench.in_turn import in_turn_report, removal_cost_in_turn
from drake_polish.cli import main
from drake_polish.config_io import resolve_shipped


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


class _FakeSimulator:
    def __init__(self, name, calls):
        self.name, self.calls = name, calls

    def AdvanceTo(self, t):
        self.calls.append((self.name, t))


def _faked(monkeypatch, states):
    """in_turn with simulators that record their turns, and plant states as given."""
    calls = []

    class Scenario:
        duration = 2.0

        class station:
            class plant:
                time_step = 0.5

    monkeypatch.setattr(in_turn, "start_run", lambda path, with_map: (
        Scenario, "on" if with_map else "off",
        _FakeSimulator("on" if with_map else "off", calls)))
    monkeypatch.setattr(in_turn, "plant_state", lambda built, simulator: states[built])
    return calls


def test_the_two_runs_take_turns_the_order_swapped_every_chunk(monkeypatch):
    calls = _faked(monkeypatch, {"on": [1.0], "off": [1.0]})
    run = removal_cost_in_turn("any", chunk=0.5)
    assert calls == [("on", 0.5), ("off", 0.5), ("off", 1.0), ("on", 1.0),
                     ("on", 1.5), ("off", 1.5), ("off", 2.0), ("on", 2.0)]
    assert run["duration"] == 2.0


def test_runs_that_end_apart_are_not_a_cost(monkeypatch):
    _faked(monkeypatch, {"on": [1.0], "off": [1.5]})
    with pytest.raises(RuntimeError, match="different states"):
        removal_cost_in_turn("any", chunk=1.0)


def _round(on, off):
    return {"duration": 185.0, "chunk": 0.5, "chunk_cost_median": on / off - 1,
            "wall_per_step_us": {"on": on, "off": off}, "cpu_per_step_us": {"on": on, "off": off}}


def test_the_report_judges_the_median_of_the_rounds_against_the_goal():
    met = in_turn_report("raster_flat", [_round(1100, 1000), _round(1200, 1000),
                                         _round(1130, 1000)])
    assert "+13.0% in wall time, the median of 3 rounds: met (≤ +15%)" in met
    assert "| 2 | 1200 / 1000 | +20.0% |" in met
    missed = in_turn_report("raster_flat", [_round(1160, 1000)])
    assert "+16.0% in wall time: **not met**" in missed


def test_in_turn_and_serial_together_are_refused(capsys):
    assert main(["bench", "raster_flat", "--in-turn", "--serial"]) == 2
    assert "--in-turn and --serial cannot be used together" in capsys.readouterr().err
