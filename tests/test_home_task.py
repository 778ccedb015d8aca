"""Tests of drake_polish.systems.home_task.HomeConfigurationTask (Level 3, eq. 31)."""

import numpy as np
import pytest

from drake_polish.core.dh import SAWYER_Q0
from drake_polish.core.levels import home_configuration_task
from drake_polish.systems.home_task import HomeConfigurationTask, HomeConfigurationTaskConfig


def evaluate(system, q, qdot):
    context = system.CreateDefaultContext()
    system.GetInputPort("arm_state").FixValue(context, np.concatenate([q, qdot]))
    n = len(q)
    A = system.GetOutputPort("A").Eval(context).reshape(n, n)
    b = system.GetOutputPort("b").Eval(context).copy()
    return A, b


def test_default_b_by_hand():
    """Defaults (K3,v = 3, K3,p = 1, q0 of Section 8.1): b = -3 q̇ + (q0 - q), by hand."""
    q = SAWYER_Q0 + np.array([0.1, 0, 0, 0, 0, 0, -0.2])
    qdot = np.array([0, 0.2, 0, 0, 0, 0, 0.1])
    _, b = evaluate(HomeConfigurationTask(), q, qdot)
    np.testing.assert_allclose(b, [-0.1, -0.6, 0, 0, 0, 0, 0.2 - 0.3], atol=1e-12)


def test_A_is_the_identity():
    """A3 = I (7 x 7 by default)."""
    A, _ = evaluate(HomeConfigurationTask(), SAWYER_Q0, np.zeros(7))
    np.testing.assert_array_equal(A, np.eye(7))


def test_custom_gains_and_home_by_hand():
    """With K3,v = 2, K3,p = 4 and q0 = [1, -1, 0]: b = -2 q̇ + 4 (q0 - q) on 3 joints."""
    config = HomeConfigurationTaskConfig(k3v=2.0, k3p=4.0, q0=[1.0, -1.0, 0.0])
    system = HomeConfigurationTask(config)
    A, b = evaluate(system, np.array([0.5, -1.0, 0.25]), np.array([0.1, 0.3, -0.2]))
    np.testing.assert_array_equal(A, np.eye(3))
    np.testing.assert_allclose(b, [-0.2 + 2.0, -0.6, 0.4 - 1.0], atol=1e-15)


def test_b_equals_the_core_law_at_random_states():
    """b equals core.home_configuration_task on the same q, q̇ (the port split q | q̇)."""
    rng = np.random.default_rng(4)
    system = HomeConfigurationTask()
    for _ in range(3):
        q, qdot = rng.normal(size=7), rng.normal(size=7)
        _, b = evaluate(system, q, qdot)
        _, b_core = home_configuration_task(q, qdot, SAWYER_Q0, 3.0, 1.0)
        np.testing.assert_array_equal(b, b_core)


def test_b_is_zero_at_rest_at_home():
    """At q = q0 and q̇ = 0 the task asks for no acceleration."""
    _, b = evaluate(HomeConfigurationTask(), SAWYER_Q0, np.zeros(7))
    np.testing.assert_array_equal(b, np.zeros(7))


@pytest.mark.parametrize("changes", [dict(k3v=0.0), dict(k3p=-1.0)])
def test_nonpositive_gain_raises(changes):
    """A gain that is not positive raises ValueError."""
    with pytest.raises(ValueError):
        HomeConfigurationTask(HomeConfigurationTaskConfig(**changes))
