"""Tests of drake_polish.systems.force_filter: the sensor electronics' first-order low pass."""

import math

import numpy as np
import pytest

from drake_polish.systems.force_filter import (ForceSensorFilter, ForceSensorFilterConfig,
                                               low_pass_coefficient)


def step(system, context):
    """One discrete update of `system` applied to `context` (by hand)."""
    xd = system.EvalUniquePeriodicDiscreteUpdate(context).get_vector().CopyToVector()
    context.SetDiscreteState(xd)
    return xd


def test_default_coefficient_is_exp_minus_2pi_f_h():
    """The default filter (73 Hz, 2.5 ms, the default plant step) has a = exp(-2π·73·0.0025)
    = 0.31769 on every channel; at 2 ms it would be 0.39958."""
    system = ForceSensorFilter()
    a_hand = 0.31768933154193774  # exp(-1.146681...) evaluated once by hand
    assert system.coefficient == pytest.approx(a_hand, rel=1e-14)
    assert low_pass_coefficient(73.0, 0.0025) == pytest.approx(a_hand, rel=1e-14)
    assert low_pass_coefficient(73.0, 0.002) == pytest.approx(0.3995784930516494, rel=1e-14)
    np.testing.assert_allclose(system.A(), a_hand * np.eye(6), rtol=1e-14, atol=0)
    np.testing.assert_allclose(system.B(), (1 - a_hand) * np.eye(6), rtol=1e-14, atol=0)


def test_one_update_is_a_y0_plus_one_minus_a_u():
    """One discrete update gives y1 = a·y0 + (1-a)·u channel by channel."""
    config = ForceSensorFilterConfig(cutoff_hz=20.0)
    system = ForceSensorFilter(config, time_step=0.001)
    a = math.exp(-2 * math.pi * 20.0 * 0.001)
    context = system.CreateDefaultContext()
    y0 = np.array([1.0, -2.0, -15.0, 0.3, -0.4, 0.05])
    u = np.array([0.0, 4.0, -20.0, -0.3, 0.6, 0.05])
    context.SetDiscreteState(y0)
    system.get_input_port().FixValue(context, u)
    y1 = step(system, context)
    np.testing.assert_allclose(y1, a * y0 + (1 - a) * u, rtol=1e-14, atol=1e-14)
    # and a second update from y1
    y2 = step(system, context)
    np.testing.assert_allclose(y2, a * y1 + (1 - a) * u, rtol=1e-14, atol=1e-14)


def test_output_is_the_state_with_one_step_of_delay():
    """The output y0 is the state: a new input shows only after the next update."""
    system = ForceSensorFilter()
    context = system.CreateDefaultContext()
    y0 = np.array([0.5, 0, -3.0, 0, 0, 0])
    context.SetDiscreteState(y0)
    system.get_input_port().FixValue(context, np.full(6, 100.0))
    np.testing.assert_array_equal(system.get_output_port().Eval(context), y0)
    step(system, context)
    assert not np.allclose(system.get_output_port().Eval(context), y0)


def test_update_period_is_the_plant_step():
    """The filter updates every time_step (the plant rate) from t = 0."""
    system = ForceSensorFilter(ForceSensorFilterConfig(cutoff_hz=73.0), time_step=0.0015)
    attribute = system.GetUniquePeriodicDiscreteUpdateAttribute()
    assert attribute.period_sec() == 0.0015
    assert attribute.offset_sec() == 0.0


def test_step_response_reaches_63_percent_after_one_time_constant():
    """A unit step first reaches 1 - 1/e (63.2 %) within one step of t = 1/(2π f)."""
    f, h = 5.0, 0.001
    system = ForceSensorFilter(ForceSensorFilterConfig(cutoff_hz=f), time_step=h)
    context = system.CreateDefaultContext()
    system.get_input_port().FixValue(context, np.ones(6))
    target = 1.0 - math.exp(-1.0)
    k = 0
    while system.get_output_port().Eval(context)[2] < target:
        step(system, context)
        k += 1
        assert k < 1000
    tau = 1.0 / (2 * math.pi * f)  # 31.83 ms
    assert abs(k * h - tau) <= h
    assert k == 32  # 1 - a^k ≥ 1 - 1/e ⟺ k ≥ 31.83
    # one time constant later it is at 1 - 1/e² (86.5 %), to the step's resolution
    for _ in range(32):
        step(system, context)
    assert system.get_output_port().Eval(context)[0] == pytest.approx(
        1 - math.exp(-2 * math.pi * f * h * 64), rel=1e-12)


@pytest.mark.parametrize("cutoff_hz", [250.0, 250.0001, 300.0, 1e4])
def test_cutoff_at_or_above_nyquist_raises(cutoff_hz):
    """A cutoff at or above the Nyquist frequency 1/(2h) = 250 Hz at h = 2 ms raises ValueError."""
    with pytest.raises(ValueError):
        ForceSensorFilter(ForceSensorFilterConfig(cutoff_hz=cutoff_hz), time_step=0.002)
    with pytest.raises(ValueError):
        low_pass_coefficient(cutoff_hz, 0.002)


def test_cutoff_just_below_nyquist_is_accepted():
    """A cutoff just below Nyquist (249.9 Hz at 2 ms) builds, with a = exp(-2π f h)."""
    system = ForceSensorFilter(ForceSensorFilterConfig(cutoff_hz=249.9), time_step=0.002)
    assert system.coefficient == pytest.approx(math.exp(-2 * math.pi * 249.9 * 0.002), rel=1e-14)


@pytest.mark.parametrize("cutoff_hz, time_step", [(0.0, 0.002), (-5.0, 0.002), (73.0, 0.0),
                                                  (73.0, -0.002)])
def test_nonpositive_cutoff_or_time_step_raises(cutoff_hz, time_step):
    """A cutoff or time step that is not positive raises ValueError."""
    with pytest.raises(ValueError):
        ForceSensorFilter(ForceSensorFilterConfig(cutoff_hz=cutoff_hz), time_step=time_step)
