"""Tests of drake_polish.systems.velocity_integrator.VelocityCommandIntegrator (line 23)."""

import numpy as np
import pytest

from drake_polish.systems.velocity_integrator import VelocityCommandIntegrator


def step(system, context):
    xd = system.EvalUniquePeriodicDiscreteUpdate(context).get_vector().CopyToVector()
    context.SetDiscreteState(xd)
    return xd


def test_each_update_adds_ts_times_qddot():
    """q̇c += Ts·q̈c per update: 0.02·[1..7], then twice that."""
    system = VelocityCommandIntegrator(0.02, 7)
    context = system.CreateDefaultContext()
    system.get_input_port().FixValue(context, np.arange(1.0, 8.0))
    np.testing.assert_allclose(step(system, context), 0.02 * np.arange(1.0, 8.0), rtol=1e-15)
    system.get_input_port().FixValue(context, -np.arange(1.0, 8.0) / 2)
    np.testing.assert_allclose(step(system, context), 0.01 * np.arange(1.0, 8.0), rtol=1e-14)


def test_output_is_the_state_not_the_input():
    """The output is q̇c (the state); a new q̈c shows only after the next update."""
    system = VelocityCommandIntegrator(0.02, 3, qdot_initial=[0.1, -0.2, 0.3])
    context = system.CreateDefaultContext()
    system.get_input_port().FixValue(context, [100.0, 100.0, 100.0])
    np.testing.assert_array_equal(system.get_output_port().Eval(context), [0.1, -0.2, 0.3])
    step(system, context)
    np.testing.assert_allclose(system.get_output_port().Eval(context), [2.1, 1.8, 2.3],
                               rtol=1e-14)


def test_initial_command_defaults_to_zero():
    """Without qdot_initial the command starts at zero."""
    system = VelocityCommandIntegrator(0.02, 7)
    context = system.CreateDefaultContext()
    np.testing.assert_array_equal(system.get_output_port().Eval(context), np.zeros(7))


def test_update_period_is_ts():
    """The integrator updates every Ts from t = 0, and integrates with that Ts."""
    system = VelocityCommandIntegrator(0.005, 2)
    attribute = system.GetUniquePeriodicDiscreteUpdateAttribute()
    assert attribute.period_sec() == 0.005 and attribute.offset_sec() == 0.0
    context = system.CreateDefaultContext()
    system.get_input_port().FixValue(context, [2.0, -4.0])
    np.testing.assert_allclose(step(system, context), [0.01, -0.02], rtol=1e-15)


def test_nonpositive_period_raises():
    """A control period that is not positive raises ValueError."""
    with pytest.raises(ValueError):
        VelocityCommandIntegrator(0.0)
