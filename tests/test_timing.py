"""Tests of drake_polish.systems.timing: TickTimer and the `timed` decorator."""

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder, LeafSystem

from drake_polish.systems import timing
from drake_polish.systems.timing import TickTimer, timed


class FakeClock:
    """Stands in for the `time` module inside timing: perf_counter only moves when told."""

    def __init__(self):
        self.now = 100.0

    def perf_counter(self):
        return self.now


@pytest.fixture
def clock(monkeypatch):
    fake = FakeClock()
    monkeypatch.setattr(timing, "time", fake)
    return fake


class Inner(LeafSystem):
    """Its timed output costs `cost` seconds of (fake) wall time."""

    def __init__(self, clock, cost):
        super().__init__()
        self._clock, self._cost = clock, cost
        self.DeclareVectorOutputPort("y", 1, self._calc)

    @timed
    def _calc(self, context, output):
        self._clock.now += self._cost
        output.SetFromVector([1.0])


class Outer(LeafSystem):
    """Its timed output costs `cost` seconds and pulls Inner's output through its input port."""

    def __init__(self, clock, cost):
        super().__init__()
        self._clock, self._cost = clock, cost
        self._u = self.DeclareVectorInputPort("u", 1)
        self.DeclareVectorOutputPort("y", 1, self._calc)

    @timed
    def _calc(self, context, output):
        self._clock.now += self._cost
        output.SetFromVector(self._u.Eval(context) + 1.0)


class Failing(LeafSystem):
    def __init__(self, clock):
        super().__init__()
        self._clock = clock
        self.DeclareVectorOutputPort("y", 1, self._calc)

    @timed
    def _calc(self, context, output):
        self._clock.now += 0.5
        raise RuntimeError("boom")


def make_chain(clock):
    builder = DiagramBuilder()
    inner = builder.AddSystem(Inner(clock, 2.0))
    outer = builder.AddSystem(Outer(clock, 1.0))
    builder.Connect(inner.get_output_port(), outer.get_input_port())
    builder.ExportOutput(outer.get_output_port(), "y")
    return builder.Build(), inner, outer


def test_add_accumulates_per_tick_in_tick_order():
    """add() sums the seconds of each tick round(t/Ts); tick_durations_us lists them in order."""
    timer = TickTimer(0.02)
    timer.add(0.04, 1e-6)
    timer.add(0.0, 3e-6)
    timer.add(0.0401, 2e-6)   # same tick as 0.04
    timer.add(0.02, 5e-6)
    np.testing.assert_allclose(timer.tick_durations_us(), [3.0, 5.0, 3.0], rtol=1e-12)
    assert timer.median_us() == pytest.approx(3.0)


def test_median_of_no_ticks_is_nan():
    """With nothing recorded the median is NaN and the durations are empty."""
    timer = TickTimer(0.02)
    assert timer.tick_durations_us().size == 0
    assert np.isnan(timer.median_us())


def test_nested_timed_calls_are_not_double_counted(clock):
    """Outer (1 s) pulling Inner (2 s) through a port records 3 s for the tick, not 5 s."""
    timer = TickTimer(0.02)
    diagram, _, _ = make_chain(clock)
    context = diagram.CreateDefaultContext()
    context.SetTime(0.04)
    with timer.installed():
        assert diagram.GetOutputPort("y").Eval(context)[0] == 2.0
    np.testing.assert_allclose(timer.tick_durations_us(), [3.0e6], rtol=1e-12)
    assert timer.depth == 0


def test_separate_ticks_are_recorded_separately(clock):
    """Evaluations at two context times land in their own ticks."""
    timer = TickTimer(0.02)
    diagram, inner, _ = make_chain(clock)
    context = diagram.CreateDefaultContext()
    context.SetTime(0.02)
    with timer.installed():
        diagram.GetOutputPort("y").Eval(context)
        context.SetTime(0.06)
        inner_context = inner.GetMyContextFromRoot(context)
        inner.get_output_port().Eval(inner_context)   # Inner alone, outermost: 2 s
    np.testing.assert_allclose(timer.tick_durations_us(), [3.0e6, 2.0e6], rtol=1e-12)


def test_an_exception_still_records_and_resets_the_depth(clock):
    """A timed callback that raises still adds its time and leaves depth at 0."""
    timer = TickTimer(0.02)
    system = Failing(clock)
    context = system.CreateDefaultContext()
    with timer.installed(), pytest.raises(RuntimeError):
        system.get_output_port().Eval(context)
    assert timer.depth == 0
    np.testing.assert_allclose(timer.tick_durations_us(), [0.5e6], rtol=1e-12)


def test_without_a_timer_the_callback_just_runs(clock):
    """With no timer installed the decorated callback computes its output; a timer installed
    before or after records nothing of it."""
    before, after = TickTimer(0.02), TickTimer(0.02)
    with before.installed():
        pass
    system = Inner(clock, 2.0)
    context = system.CreateDefaultContext()
    assert system.get_output_port().Eval(context)[0] == 1.0
    assert clock.now == 102.0
    with after.installed():
        pass
    assert before.tick_durations_us().size == 0 and after.tick_durations_us().size == 0


def test_installed_timers_nest_and_restore(clock):
    """A timer installed inside another's block takes the reports until its block ends."""
    outer_timer, inner_timer = TickTimer(0.02), TickTimer(0.02)
    system = Inner(clock, 2.0)
    context = system.CreateDefaultContext()
    with outer_timer.installed():
        with inner_timer.installed():
            system.get_output_port().Eval(context)
        context.SetTime(0.02)
        system.get_output_port().Eval(context)
    np.testing.assert_allclose(inner_timer.tick_durations_us(), [2.0e6], rtol=1e-12)
    np.testing.assert_allclose(outer_timer.tick_durations_us(), [2.0e6], rtol=1e-12)
    assert timing._installed is None
