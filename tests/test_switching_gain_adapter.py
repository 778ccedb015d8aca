"""Tests of drake_polish.systems.switching_gain_adapter.SwitchingGainAdapter."""

import numpy as np
import pytest

from drake_polish.core.switching_gains import SwitchingGainConfig, make_gain_law
from drake_polish.systems.switching_gain_adapter import SwitchingGainAdapter

TS = 0.02


def make(config, period=TS):
    system = SwitchingGainAdapter(config, period)
    context = system.CreateDefaultContext()
    system.GetInputPort("enabled").FixValue(context, [1.0])
    system.GetInputPort("phi").FixValue(context, np.zeros(3))
    return system, context


def set_phi(system, context, phi):
    system.GetInputPort("phi").FixValue(context, np.asarray(phi, dtype=float))


def gain(system, context):
    return system.GetOutputPort("switching_gain").Eval(context).copy()


def adapted(system, context):
    return system.GetOutputPort("adapted").Eval(context).copy()


def step(system, context):
    xd = system.EvalUniquePeriodicDiscreteUpdate(context).get_vector().CopyToVector()
    context.SetDiscreteState(xd)
    return xd


def state(context):
    return context.get_discrete_state_vector().CopyToVector()


M5_WEIGHTS = SwitchingGainConfig(law="M5", adapt="weights", u_plus=2.0,
                                 weights=[0.1, 1.0, 2.0], mu=10.0)
PHI_SEQUENCE = [[1.0, 1.0, 1.0], [2.0, -1.0, 1.0], [-1.0, -3.0, 0.5], [1.0, 2.0, 0.2],
                [0.5, -0.1, 0.0], [0.4, 0.3, -0.7]]


def test_fsg_output_is_constant():
    """FSG (Section 8.1: u⁺ = 0.84, W̄ = [0.01, 1, 1]) outputs W̄·u⁺ whatever φ, tick after tick."""
    system, context = make(SwitchingGainConfig())
    for phi in PHI_SEQUENCE:
        set_phi(system, context, phi)
        np.testing.assert_allclose(gain(system, context), [0.0084, 0.84, 0.84], rtol=1e-15)
        np.testing.assert_allclose(adapted(system, context), [0.84], rtol=1e-15)
        step(system, context)


def test_m5_weights_sequence_by_hand():
    """M5 on the weights (Ts μ = 0.2, n = 1): each W̄_i moves ±0.2 by its own sign products."""
    system, context = make(M5_WEIGHTS)
    # W̄(k) = |W̄(k-1) + 0.2·sign(φ_i(k))·sign(φ_i(k-1))|, d = 0 at the first sample
    expected_w = [[0.1, 1.0, 2.0],   # first sample: no previous sign
                  [0.3, 0.8, 2.2],   # products [+, -, +]
                  [0.1, 1.0, 2.4],   # products [-, +, +]
                  [0.1, 0.8, 2.6],   # products [-, -, +]: |0.1 - 0.2| = 0.1
                  [0.3, 0.6, 2.6]]   # products [+, -, 0]: sign(0) = 0 leaves W̄_3
    for phi, w in zip(PHI_SEQUENCE, expected_w):
        set_phi(system, context, phi)
        np.testing.assert_allclose(adapted(system, context), w, atol=1e-12)
        np.testing.assert_allclose(gain(system, context), 2.0 * np.array(w), atol=1e-12)
        step(system, context)


@pytest.mark.parametrize("relax_samples", [1, 2, 3])
def test_m5_weights_sequence_equals_the_core_law(relax_samples):
    """Stepped by hand, M5 (weights mode, relaxed to n samples) outputs the core law's sequence."""
    config = SwitchingGainConfig(law="M5", adapt="weights", u_plus=2.0,
                                 weights=[0.1, 1.0, 2.0], mu=10.0, relax_samples=relax_samples)
    system, context = make(config)
    law = make_gain_law(config, 3)
    law_state = law.initial_state()
    rng = np.random.default_rng(relax_samples)
    for phi in PHI_SEQUENCE + list(rng.normal(size=(20, 3))):
        law_state, w = law.step(law_state, phi, TS)
        set_phi(system, context, phi)
        np.testing.assert_array_equal(adapted(system, context), w)
        np.testing.assert_array_equal(gain(system, context), law.effective_gain(w))
        step(system, context)


def test_disabled_holds_the_gain_and_the_state():
    """While enabled = 0 the output is the held gain and an update leaves the state unchanged."""
    system, context = make(M5_WEIGHTS)
    for phi in PHI_SEQUENCE[:3]:
        set_phi(system, context, phi)
        step(system, context)
    held_state = state(context)
    held_w = held_state[:3].copy()  # [0.1, 1.0, 2.4] after three samples
    np.testing.assert_allclose(held_w, [0.1, 1.0, 2.4], atol=1e-12)
    system.GetInputPort("enabled").FixValue(context, [0.0])
    for phi in ([5.0, 5.0, 5.0], [-5.0, 5.0, -5.0], [1.0, -1.0, 1.0]):
        set_phi(system, context, phi)
        np.testing.assert_array_equal(adapted(system, context), held_w)
        np.testing.assert_allclose(gain(system, context), 2.0 * held_w, rtol=1e-15)
        step(system, context)
        np.testing.assert_array_equal(state(context), held_state)
    # re-enabled, it resumes from the held state: s(k-1) = sign of PHI_SEQUENCE[2]
    system.GetInputPort("enabled").FixValue(context, [1.0])
    set_phi(system, context, [-1.0, 1.0, 1.0])  # products [+, -, +]
    np.testing.assert_allclose(adapted(system, context), [0.3, 0.8, 2.6], atol=1e-12)


def test_disabled_from_the_start_outputs_the_initial_gain():
    """Disabled from t = 0, M1 outputs W̄·u⁺(t0) and never integrates."""
    config = SwitchingGainConfig(law="M1", u_plus=1.0, weights=[0.01, 1.0, 1.0], k_int=2.0)
    system, context = make(config)
    system.GetInputPort("enabled").FixValue(context, [0.0])
    set_phi(system, context, [3.0, 4.0, 0.0])
    x0 = state(context)
    for _ in range(3):
        np.testing.assert_allclose(gain(system, context), [0.01, 1.0, 1.0], rtol=1e-15)
        step(system, context)
    np.testing.assert_array_equal(state(context), x0)


def test_output_follows_phi_at_the_same_tick():
    """A change of φ at the same tick changes the output at once (feedthrough, no delay)."""
    system, context = make(M5_WEIGHTS)
    set_phi(system, context, [1.0, 1.0, 1.0])
    step(system, context)  # s(k-1) = [+, +, +], W̄ = [0.1, 1, 2]
    set_phi(system, context, [1.0, 1.0, 1.0])
    np.testing.assert_allclose(adapted(system, context), [0.3, 1.2, 2.2], atol=1e-12)
    set_phi(system, context, [-1.0, 1.0, -1.0])
    np.testing.assert_allclose(adapted(system, context), [0.1, 1.2, 1.8], atol=1e-12)
    np.testing.assert_allclose(gain(system, context), [0.2, 2.4, 3.6], atol=1e-12)


def test_m1_gain_mode_uses_the_current_phi_at_the_first_tick():
    """M1 at the first tick: u⁺ = u⁺(t0) + K_int·Ts·‖φ‖ = 1 + 2·0.02·5 = 1.2; gain = W̄·u⁺."""
    config = SwitchingGainConfig(law="M1", u_plus=1.0, weights=[0.01, 1.0, 0.5], k_int=2.0)
    system, context = make(config)
    set_phi(system, context, [3.0, 4.0, 0.0])
    np.testing.assert_allclose(adapted(system, context), [1.2], rtol=1e-14)
    np.testing.assert_allclose(gain(system, context), [0.012, 1.2, 0.6], rtol=1e-14)
    step(system, context)
    set_phi(system, context, [0.0, 0.0, 1.0])  # + 2·0.02·1
    np.testing.assert_allclose(adapted(system, context), [1.24], rtol=1e-14)


def test_adapter_uses_its_period_in_the_law():
    """The law integrates with the adapter's period and the update fires every period."""
    config = SwitchingGainConfig(law="M5", adapt="weights", u_plus=1.0,
                                 weights=[1.0, 1.0, 1.0], mu=10.0)
    system, context = make(config, period=0.05)
    attribute = system.GetUniquePeriodicDiscreteUpdateAttribute()
    assert attribute.period_sec() == 0.05 and attribute.offset_sec() == 0.0
    set_phi(system, context, [1.0, 1.0, -1.0])
    step(system, context)
    set_phi(system, context, [1.0, -1.0, -1.0])
    np.testing.assert_allclose(adapted(system, context), [1.5, 0.5, 1.5], atol=1e-12)


def test_nonpositive_period_raises():
    """A control period that is not positive raises ValueError."""
    with pytest.raises(ValueError):
        SwitchingGainAdapter(SwitchingGainConfig(), 0.0)
