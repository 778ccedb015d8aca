"""SensorFaults alone: noise, bias, drift, dropouts, a broken cable."""

import numpy as np
import pytest
from pydrake.common import RandomGenerator
from pydrake.systems.analysis import Simulator

from drake_polish.diagram import MakePolishingDiagram
from drake_polish.scenario import PolishingScenario
from drake_polish.systems.sensor_faults import FaultsConfig, SensorFaults, TimeWindow

TS = 0.02
F0 = np.array([0.1, 0.2, -15.0, 0.01, 0.02, 0.0])


def seen(config, t, noise=np.zeros(6), wrench=F0, held=None):
    system = SensorFaults(config, TS)
    context = system.CreateDefaultContext()
    system.GetInputPort("wrench").FixValue(context, wrench)
    system.GetInputPort("noise").FixValue(context, noise)
    if held is not None:
        context.SetDiscreteState(held)
    context.SetTime(t)
    return system.GetOutputPort("wrench_seen").Eval(context), system, context


def test_no_fault_passes_the_reading():
    """With every fault off the controller reads the filtered wrench unchanged."""
    assert not FaultsConfig().affects_reading
    np.testing.assert_array_equal(seen(FaultsConfig(), 1.0)[0], F0)


def test_bias_and_drift_add_up():
    """Reading = F + bias + drift·(t - drift_start) after drift_start, + bias before."""
    config = FaultsConfig(bias=[0, 0, 0.5, 0, 0, 0], drift=[0, 0, 0.02, 0, 0, 0], drift_start=10)
    assert seen(config, 5.0)[0][2] == pytest.approx(-14.5)
    assert seen(config, 20.0)[0][2] == pytest.approx(-15.0 + 0.5 + 0.2)


def test_noise_is_scaled_per_axis():
    """Unit samples are scaled by the force and torque standard deviations."""
    config = FaultsConfig(force_noise_std=0.2, torque_noise_std=0.002)
    value = seen(config, 1.0, noise=np.ones(6))[0]
    np.testing.assert_allclose(value - F0, [0.2] * 3 + [0.002] * 3)


def test_dropout_holds_the_last_value_delivered():
    """Inside a dropout the reading is the value delivered at the last tick before it."""
    config = FaultsConfig(dropouts=[TimeWindow(1.0, 1.1)])
    held = np.array([1, 2, -3, 0.1, 0.2, 0.3])
    value, system, context = seen(config, 1.05, held=held)
    np.testing.assert_array_equal(value, held)
    context.SetTime(0.98)
    update = system.EvalUniquePeriodicDiscreteUpdate(context).get_vector().value()
    np.testing.assert_array_equal(update, F0)  # outside the window the state follows F
    context.SetTime(1.1)
    np.testing.assert_array_equal(system.GetOutputPort("wrench_seen").Eval(context), F0)


def test_broken_cable_reads_nan_from_its_time():
    """From nonfinite_from on the reading is NaN (and the held value stays finite)."""
    config = FaultsConfig(nonfinite_from=2.0)
    assert np.all(np.isfinite(seen(config, 1.99)[0]))
    value, system, context = seen(config, 2.0)
    assert np.all(np.isnan(value))
    update = system.EvalUniquePeriodicDiscreteUpdate(context).get_vector().value()
    assert np.all(np.isfinite(update))


def test_invalid_faults_are_refused():
    """Negative noise, a window with t1 <= t0 and a fractional delay raise ValueError."""
    with pytest.raises(ValueError, match="noise"):
        FaultsConfig(force_noise_std=-1).validate()
    with pytest.raises(ValueError, match="dropout"):
        FaultsConfig(dropouts=[TimeWindow(2, 1)]).validate()
    with pytest.raises(ValueError, match="communication_delay_samples"):
        FaultsConfig(communication_delay_samples=1.5).validate()


def _seen_log(seed, duration=0.3):
    scenario = PolishingScenario()
    scenario.faults.force_noise_std = 0.5
    built = MakePolishingDiagram(scenario)
    simulator = Simulator(built.diagram)
    built.diagram.SetRandomContext(simulator.get_mutable_context(), RandomGenerator(seed))
    simulator.AdvanceTo(duration)
    return built.loggers["wrench_seen"].FindLog(simulator.get_context()).data()


def test_fault_noise_is_seeded_in_the_diagram():
    """In a diagram the injected noise repeats with the seed and changes with another."""
    a, b, c = _seen_log(1), _seen_log(1), _seen_log(2)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    assert 0.2 < np.std(a[2]) < 1.0
