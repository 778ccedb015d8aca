"""Unit tests of drake_polish.core.switching_gains: the gain laws of Section 3.2.

Every expected sequence below is worked out by hand (the arithmetic is in the comments),
never by calling the code under test a second time.
"""

import dataclasses

import numpy as np
import pytest

from drake_polish.core.switching_gains import (
    GAIN_LAWS,
    SwitchingGainConfig,
    make_gain_law,
)


def run(config, phis, ts, num_constraints=1):
    """Steps the law over the φ samples; returns (outputs w(k), effective gains, law)."""
    law = make_gain_law(config, num_constraints)
    state = law.initial_state()
    outputs, gains = [], []
    for phi in phis:
        state, w = law.step(state, np.atleast_1d(np.asarray(phi, dtype=float)), ts)
        outputs.append(np.array(w, dtype=float))
        gains.append(law.effective_gain(w))
    return np.array(outputs), np.array(gains), law


def single(**kwargs):
    """A config for one constraint with one weight of 1 (so the gain equals w)."""
    kwargs.setdefault("weights", [1.0])
    return SwitchingGainConfig(**kwargs)


# ----------------------------------------------------------------------------- FSG

def test_fsg_gain_mode_keeps_u_plus_and_paper_weights():
    """FSG (adapt="gain") keeps u⁺ = 0.84 and yields the gains W̄·u⁺ of Section 8.1."""
    cfg = SwitchingGainConfig(law="FSG", adapt="gain", u_plus=0.84, weights=[0.01, 1.0, 1.0])
    out, gains, _ = run(cfg, [[5.0, -1.0, 0.0], [-3.0, 2.0, 1.0], [0.0, 0.0, 0.0]], 0.02, 3)
    np.testing.assert_allclose(out[:, 0], [0.84, 0.84, 0.84])
    # 0.01*0.84 = 0.0084, 1*0.84 = 0.84
    for g in gains:
        np.testing.assert_allclose(g, [0.0084, 0.84, 0.84])


def test_fsg_weights_mode_keeps_each_weight():
    """FSG (adapt="weights") keeps every W̄_i and scales them by u⁺."""
    cfg = SwitchingGainConfig(law="FSG", adapt="weights", u_plus=0.5, weights=[0.02, 1.0, 3.0])
    out, gains, _ = run(cfg, [[1.0, 1.0, 1.0], [-1.0, 2.0, 0.0]], 0.02, 3)
    for w, g in zip(out, gains):
        np.testing.assert_allclose(w, [0.02, 1.0, 3.0])
        np.testing.assert_allclose(g, [0.01, 0.5, 1.5])  # 0.02*0.5, 1*0.5, 3*0.5


# ----------------------------------------------------------------------------- M1

def test_m1_gain_mode_hand_sequence():
    """M1 (eq. 13) gives u⁺(t0) + K_int·Σ Ts‖φ‖ including the current sample."""
    cfg = single(law="M1", u_plus=1.0, k_int=2.0)
    out, _, _ = run(cfg, [0.5, -0.3, 0.0, 1.0], ts=0.1)
    # I: 0.1*0.5 = 0.05; +0.1*0.3 = 0.08; +0 = 0.08; +0.1*1.0 = 0.18
    # w = 1 + 2*I: 1.10, 1.16, 1.16, 1.36
    np.testing.assert_allclose(out[:, 0], [1.10, 1.16, 1.16, 1.36])


def test_m1_never_decreases():
    """M1's gain is non-decreasing for any φ sequence (its integrand is ‖φ‖ ≥ 0)."""
    rng = np.random.default_rng(1)
    cfg = SwitchingGainConfig(law="M1", u_plus=0.3, k_int=0.7, weights=[0.01, 1.0, 1.0])
    phis = rng.normal(scale=2.0, size=(200, 3))
    phis[50:60] = 0.0
    out, _, _ = run(cfg, phis, ts=0.02, num_constraints=3)
    assert np.all(np.diff(out[:, 0]) >= 0.0)
    assert out[-1, 0] > out[0, 0]


def test_m1_gain_mode_uses_euclidean_norm_of_phi():
    """With one channel and three constraints M1 integrates the Euclidean norm ‖φ‖."""
    cfg = SwitchingGainConfig(law="M1", adapt="gain", u_plus=1.0, k_int=2.0,
                              weights=[0.01, 1.0, 1.0])
    out, gains, _ = run(cfg, [[3.0, -4.0, 0.0]], ts=0.1, num_constraints=3)
    # ‖[3,-4,0]‖ = 5 ; I = 0.1*5 = 0.5 ; w = 1 + 2*0.5 = 2.0
    np.testing.assert_allclose(out[0], [2.0])
    np.testing.assert_allclose(gains[0], [0.02, 2.0, 2.0])  # W̄*w = [0.01, 1, 1]*2


def test_m1_weights_mode_adapts_each_weight_with_its_own_phi():
    """M1 (adapt="weights") grows each W̄_i by K_int·Ts·|φ_i| and the gain is W̄_i·u⁺."""
    cfg = SwitchingGainConfig(law="M1", adapt="weights", u_plus=0.84, k_int=2.0,
                              weights=[0.01, 1.0, 1.0])
    out, gains, _ = run(cfg, [[0.5, -1.0, 0.0], [0.0, 1.0, -2.0]], ts=0.1, num_constraints=3)
    # step 1: I = 0.1*[0.5, 1, 0] = [0.05, 0.1, 0]; W = [0.01+0.1, 1+0.2, 1+0] = [0.11, 1.2, 1.0]
    np.testing.assert_allclose(out[0], [0.11, 1.2, 1.0])
    # gains = W*0.84 = [0.0924, 1.008, 0.84]
    np.testing.assert_allclose(gains[0], [0.0924, 1.008, 0.84])
    # step 2: I = [0.05, 0.2, 0.2]; W = [0.11, 1.4, 1.4]
    np.testing.assert_allclose(out[1], [0.11, 1.4, 1.4])


# ----------------------------------------------------------------------------- M2

def test_m2_gain_mode_hand_sequence_decreases_below_psi():
    """M2 (eq. 14) integrates ‖φ‖ − ψ, so the gain falls while ‖φ‖ < ψ and rises above."""
    cfg = single(law="M2", u_plus=1.0, k_int=2.0, psi=0.5)
    out, _, _ = run(cfg, [0.0, -0.25, 1.5], ts=0.1)
    # I: 0.1*(0-0.5) = -0.05 ; +0.1*(0.25-0.5) = -0.075 ; +0.1*(1.5-0.5) = 0.025
    # w = |1 + 2*I|: 0.90, 0.85, 1.05
    np.testing.assert_allclose(out[:, 0], [0.90, 0.85, 1.05])


def test_m2_takes_absolute_value():
    """M2 returns |u⁺(t0) + K_int∫(‖φ‖−ψ)| once the bracket goes negative."""
    cfg = single(law="M2", u_plus=0.1, k_int=1.0, psi=1.0)
    out, _, _ = run(cfg, [0.0, 0.0, 0.0], ts=0.1)
    # I: -0.1, -0.2, -0.3 ; |0.1 + I| = 0.0, 0.1, 0.2 (without |.|: 0, -0.1, -0.2)
    np.testing.assert_allclose(out[:, 0], [0.0, 0.1, 0.2], atol=1e-15)


def test_m2_weights_mode_hand_sequence():
    """M2 (adapt="weights") adapts each W̄_i with |φ_i| − ψ."""
    cfg = SwitchingGainConfig(law="M2", adapt="weights", u_plus=2.0, k_int=1.0, psi=0.5,
                              weights=[0.2, 1.0])
    out, gains, _ = run(cfg, [[0.0, 3.0], [0.0, -0.5]], ts=0.2, num_constraints=2)
    # step 1: I = 0.2*[-0.5, 2.5] = [-0.1, 0.5]; W = |[0.2-0.1, 1+0.5]| = [0.1, 1.5]
    np.testing.assert_allclose(out[0], [0.1, 1.5])
    # step 2: I = [-0.2, 0.5 + 0.2*0] = [-0.2, 0.5]; W = [|0.2-0.2|, 1.5] = [0.0, 1.5]
    np.testing.assert_allclose(out[1], [0.0, 1.5], atol=1e-15)
    np.testing.assert_allclose(gains[0], [0.2, 3.0])  # W*u⁺ = [0.1*2, 1.5*2]


# ----------------------------------------------------------------------------- M3

def test_m3_gain_mode_hand_sequence():
    """M3 (eq. 15) is η(e^‖φ‖ − 1) + K_int∫(‖φ‖ − ψ)."""
    cfg = single(law="M3", eta=0.5, k_int=1.0, psi=0.1)
    out, _, _ = run(cfg, [1.0, -2.0], ts=0.1)
    # step 1: I = 0.1*(1-0.1) = 0.09;  w = 0.5*(e^1 - 1) + 0.09 = 0.5*1.718281828 + 0.09
    #         = 0.859140914 + 0.09 = 0.949140914
    # step 2: I = 0.09 + 0.1*(2-0.1) = 0.28; w = 0.5*(e^2 - 1) + 0.28 = 0.5*6.389056099 + 0.28
    #         = 3.194528049 + 0.28 = 3.474528049
    np.testing.assert_allclose(out[:, 0], [0.949140914, 3.474528049], rtol=1e-9)


def test_m3_clipped_at_zero_while_integral_keeps_going():
    """M3 is clipped at zero, but its integral keeps going below zero underneath."""
    cfg = single(law="M3", eta=0.1, k_int=1.0, psi=0.5)
    out, _, _ = run(cfg, [0.0, 0.0, 0.0, 1.0, 1.0], ts=0.1)
    # I: -0.05, -0.10, -0.15 (value = 0.1*(e^0-1) + I < 0 -> clipped to 0)
    # step 4: I = -0.15 + 0.1*(1-0.5) = -0.10; w = 0.1*1.718281828 - 0.10 = 0.0718281828
    #   (an integral clipped at zero would give 0.1718281828 + 0.05 = 0.2218281828)
    # step 5: I = -0.05; w = 0.1718281828 - 0.05 = 0.1218281828
    np.testing.assert_allclose(out[:, 0], [0.0, 0.0, 0.0, 0.0718281828, 0.1218281828],
                               rtol=1e-9, atol=1e-15)


def test_m3_weights_mode_hand_sequence():
    """M3 (adapt="weights") gives one clipped value per constraint from |φ_i|."""
    cfg = SwitchingGainConfig(law="M3", adapt="weights", u_plus=0.5, eta=1.0, k_int=1.0,
                              psi=0.5, weights=[1.0, 1.0])
    out, gains, _ = run(cfg, [[1.0, 0.0]], ts=0.1, num_constraints=2)
    # ch 1: I = 0.1*(1-0.5) = 0.05; w = (e-1) + 0.05 = 1.768281828
    # ch 2: I = 0.1*(0-0.5) = -0.05; w = 0 - 0.05 -> clipped 0
    np.testing.assert_allclose(out[0], [1.768281828, 0.0], rtol=1e-9)
    np.testing.assert_allclose(gains[0], [0.884140914, 0.0], rtol=1e-9)  # *u⁺ = 0.5


# ----------------------------------------------------------------------------- M4

def test_m4_clipped_at_zero_while_integral_keeps_going():
    """M4 (eq. 16) integrates ‖φ‖·sign(‖φ‖ − ψ), clipped at zero with the integral unclipped."""
    cfg = single(law="M4", eta=0.1, k_int=2.0, psi=0.5)
    out, _, _ = run(cfg, [0.2, -0.2, 0.5, 1.0], ts=0.1)
    # step 1: I = 0.1*0.2*sign(-0.3) = -0.02; w = 0.1*(e^0.2-1) + 2*(-0.02)
    #         = 0.1*0.221402758 - 0.04 = -0.0178597 -> 0
    # step 2: I = -0.04; w = 0.0221402758 - 0.08 < 0 -> 0
    # step 3: ‖φ‖ = ψ: sign(0) = 0, I = -0.04; w = 0.1*(e^0.5-1) - 0.08
    #         = 0.06487212707 - 0.08 < 0 -> 0
    # step 4: I = -0.04 + 0.1*1.0 = 0.06; w = 0.1*1.718281828 + 2*0.06 = 0.2918281828
    #   (an integral clipped at zero would give 0.1718281828 + 0.2 = 0.3718281828)
    np.testing.assert_allclose(out[:, 0], [0.0, 0.0, 0.0, 0.2918281828], rtol=1e-9, atol=1e-15)


def test_m4_gain_mode_positive_sequence():
    """M4 grows by K_int·Ts·‖φ‖ (not ‖φ‖ − ψ) when ‖φ‖ > ψ."""
    cfg = single(law="M4", eta=0.5, k_int=1.0, psi=0.1)
    out, _, _ = run(cfg, [1.0, 1.0], ts=0.1)
    # step 1: I = 0.1*1*(+1) = 0.1; w = 0.5*1.718281828 + 0.1 = 0.959140914
    # step 2: I = 0.2; w = 0.859140914 + 0.2 = 1.059140914   (M3 would add 0.09 per step)
    np.testing.assert_allclose(out[:, 0], [0.959140914, 1.059140914], rtol=1e-9)


def test_m4_weights_mode_hand_sequence():
    """M4 (adapt="weights") adapts each W̄_i with |φ_i|·sign(|φ_i| − ψ)."""
    cfg = SwitchingGainConfig(law="M4", adapt="weights", u_plus=1.0, eta=1.0, k_int=10.0,
                              psi=0.5, weights=[1.0, 1.0])
    out, _, _ = run(cfg, [[2.0, 0.25], [0.0, 0.25]], ts=0.1, num_constraints=2)
    # ch 1, step 1: I = 0.1*2 = 0.2; w = (e^2-1) + 10*0.2 = 6.389056099 + 2 = 8.389056099
    # ch 2, step 1: I = 0.1*0.25*(-1) = -0.025; w = (e^0.25-1) - 0.25
    #               = 0.2840254167 - 0.25 = 0.0340254167
    np.testing.assert_allclose(out[0], [8.389056099, 0.0340254167], rtol=1e-9)
    # ch 1, step 2: |φ| = 0 -> integrand 0, I = 0.2; w = 0 + 2 = 2.0
    # ch 2, step 2: I = -0.05; w = 0.2840254167 - 0.5 < 0 -> 0
    np.testing.assert_allclose(out[1], [2.0, 0.0], rtol=1e-9, atol=1e-15)


# ----------------------------------------------------------------------------- M5

def test_m5_n1_equals_eq17_including_sign_zero():
    """M5 with n = 1 is eq. (17): w(k) = |w(k−1) + Ts·μ·sign(φ(k))·sign(φ(k−1))|, sign(0) = 0."""
    cfg = single(law="M5", u_plus=1.0, mu=2.0, relax_samples=1)
    out, _, _ = run(cfg, [1.0, 1.0, -1.0, -1.0, 0.0, 1.0, 1.0], ts=0.1)
    # Ts*μ = 0.2
    # k1: no φ(k-1) -> 0 -> 1.0      k2: (+)(+) -> 1.2      k3: (-)(+) -> 1.0
    # k4: (-)(-) -> 1.2              k5: 0*(-) = 0 -> 1.2    k6: (+)*0 = 0 -> 1.2
    # k7: (+)(+) -> 1.4
    np.testing.assert_allclose(out[:, 0], [1.0, 1.2, 1.0, 1.2, 1.2, 1.2, 1.4])


def test_m5_first_sample_gives_no_change():
    """M5's first sample (no φ history) leaves the gain at u⁺(k0), for n = 1 and n = 2."""
    for n in (1, 2):
        cfg = single(law="M5", u_plus=0.7, mu=5.0, relax_samples=n)
        out, _, law = run(cfg, [3.0], ts=0.1)
        np.testing.assert_allclose(out[0], [0.7])
        np.testing.assert_allclose(law.initial_values(), [0.7])


def test_m5_takes_absolute_value():
    """M5 returns |w(k−1) − Ts·μ| when a decrease would go below zero."""
    cfg = single(law="M5", u_plus=0.15, mu=2.0, relax_samples=1)
    out, _, _ = run(cfg, [1.0, -1.0, 1.0], ts=0.1)
    # k1: 0.15 ; k2: |0.15 - 0.2| = 0.05 ; k3: |0.05 - 0.2| = 0.15   (no |.|: -0.05, -0.25)
    np.testing.assert_allclose(out[:, 0], [0.15, 0.05, 0.15])


def test_m5_relaxed_two_samples_hand_sequence():
    """M5 with n = 2 goes down if φ changed sign in either of the last two transitions, else up."""
    cfg = single(law="M5", u_plus=1.0, mu=2.0, relax_samples=2)
    out, _, _ = run(cfg, [1.0, 1.0, 1.0, -1.0, -1.0, -1.0, 1.0, -1.0], ts=0.1)
    # Ts*μ = 0.2; c(j) = s(j)s(j-1) over the last two transitions (fewer at the start)
    # k1: none -> 0 -> 1.0
    # k2: [+]  -> up   1.2
    # k3: [+,+] -> up  1.4
    # k4: [-,+] -> down 1.2
    # k5: [+,-] -> down 1.0      (n = 1 would go up here)
    # k6: [+,+] -> up   1.2
    # k7: [-,+] -> down 1.0
    # k8: [-,-] -> down 0.8
    np.testing.assert_allclose(out[:, 0], [1.0, 1.2, 1.4, 1.2, 1.0, 1.2, 1.0, 0.8])


def test_m5_relaxed_two_samples_zero_sign_holds():
    """M5 with n = 2 holds the gain while a zero sign is in the window and no crossing occurred."""
    cfg = single(law="M5", u_plus=1.0, mu=2.0, relax_samples=2)
    out, _, _ = run(cfg, [1.0, 0.0, 1.0, 1.0, 1.0], ts=0.1)
    # k2: [0] -> 0 ; k3: [0, 0] -> 0 ; k4: [+, 0] -> not all > 0 -> 0 ; k5: [+, +] -> up
    np.testing.assert_allclose(out[:, 0], [1.0, 1.0, 1.0, 1.0, 1.2])


def test_m5_weights_mode_is_pseudo_code_line_11():
    """M5 (adapt="weights") is line 11: W̄ = |W̄_prev + Ts·μ·sign(φ)∘sign(φ_prev)|."""
    cfg = SwitchingGainConfig(law="M5", adapt="weights", u_plus=0.84, mu=0.02,
                              weights=[0.01, 1.0, 1.0], relax_samples=1)
    phis = [[1.0, -1.0, 0.5], [2.0, 1.0, -0.5], [0.0, 1.0, -1.0]]
    out, gains, _ = run(cfg, phis, ts=0.02, num_constraints=3)
    # Ts*μ = 0.0004
    # k1: no history -> [0.01, 1, 1]
    # k2: signs (+,+), (+,-), (-,+) -> [+1, -1, -1] -> [0.0104, 0.9996, 0.9996]
    # k3: (0,+), (+,+), (-,-) -> [0, +1, +1] -> [0.0104, 1.0, 1.0]
    np.testing.assert_allclose(out[0], [0.01, 1.0, 1.0])
    np.testing.assert_allclose(out[1], [0.0104, 0.9996, 0.9996])
    np.testing.assert_allclose(out[2], [0.0104, 1.0, 1.0])
    np.testing.assert_allclose(gains[2], [0.008736, 0.84, 0.84])  # 0.0104*0.84 = 0.008736


def test_m5_weights_mode_relaxed_two_samples():
    """M5 (adapt="weights", n = 2) applies the two-transition rule to each W̄_i separately."""
    cfg = SwitchingGainConfig(law="M5", adapt="weights", u_plus=1.0, mu=1.0,
                              weights=[1.0, 1.0], relax_samples=2)
    phis = [[1.0, 1.0], [-1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0]]
    out, _, _ = run(cfg, phis, ts=0.1, num_constraints=2)
    # Ts*μ = 0.1
    # k1: none -> [1.0, 1.0]
    # k2: ch1 [-] down, ch2 [+] up -> [0.9, 1.1]
    # k3: ch1 [+,-] down 0.8, ch2 [+,+] up 1.2
    # k4: ch1 [+,+] up 0.9,   ch2 [-,+] down 1.1
    np.testing.assert_allclose(out, [[1.0, 1.0], [0.9, 1.1], [0.8, 1.2], [0.9, 1.1]])


def test_m5_gain_mode_crossed_only_if_every_constraint_crossed():
    """M5 with one channel and three constraints goes down only when all three crossed."""
    cfg = SwitchingGainConfig(law="M5", adapt="gain", u_plus=0.84, mu=0.5,
                              weights=[0.01, 1.0, 1.0], relax_samples=1)
    phis = [[1.0, 1.0, 1.0], [-1.0, -1.0, -1.0], [1.0, 1.0, -1.0]]
    out, gains, _ = run(cfg, phis, ts=0.02, num_constraints=3)
    # Ts*μ = 0.01 ; k2: all three crossed -> 0.83 ; k3: constraint 3 did not -> up, 0.84
    np.testing.assert_allclose(out[:, 0], [0.84, 0.83, 0.84])
    np.testing.assert_allclose(gains[1], [0.0083, 0.83, 0.83])


# ----------------------------------------------------------------------------- bounds

def test_lower_bound_clamps_m5_and_feeds_back():
    """A lower bound clamps M5's output and the clamped value is the next w(k−1)."""
    cfg = single(law="M5", u_plus=1.0, mu=2.0, lower_bound=0.95)
    out, _, _ = run(cfg, [1.0, -1.0, 1.0, 1.0], ts=0.1)
    # k2: 1 - 0.2 = 0.8 -> 0.95 ; k3: 0.95 - 0.2 = 0.75 -> 0.95 ; k4: 0.95 + 0.2 = 1.15
    np.testing.assert_allclose(out[:, 0], [1.0, 0.95, 0.95, 1.15])


def test_upper_bound_clamps_m1():
    """An upper bound clamps M1's output."""
    cfg = single(law="M1", u_plus=1.0, k_int=2.0, upper_bound=1.1)
    out, _, _ = run(cfg, [0.25, 1.0, 1.0], ts=0.1)
    # unclamped: 1 + 2*0.025 = 1.05 ; 1 + 2*0.125 = 1.25 -> 1.1 ; 1.45 -> 1.1
    np.testing.assert_allclose(out[:, 0], [1.05, 1.1, 1.1])


def test_lower_bound_lifts_clipped_m3():
    """A lower bound lifts M3's zero-clipped output to the bound."""
    cfg = single(law="M3", eta=0.1, k_int=1.0, psi=0.5, lower_bound=0.05)
    out, _, law = run(cfg, [0.0, 1.0], ts=0.1)
    # k1: max(0, -0.05) = 0 -> 0.05 ; k2: I = -0.05 + 0.05 = 0; w = 0.1718281828
    np.testing.assert_allclose(out[:, 0], [0.05, 0.1718281828], rtol=1e-9)
    np.testing.assert_allclose(law.initial_values(), [0.05])


def test_bounds_are_off_by_default():
    """Without bounds M1 grows past any value and M2 can reach zero."""
    out, _, _ = run(single(law="M1", u_plus=1.0, k_int=100.0), [10.0, 10.0], ts=0.1)
    np.testing.assert_allclose(out[:, 0], [101.0, 201.0])  # 1 + 100*1, 1 + 100*2
    out, _, _ = run(single(law="M2", u_plus=0.1, k_int=1.0, psi=1.0), [0.0], ts=0.1)
    np.testing.assert_allclose(out[:, 0], [0.0], atol=1e-15)  # |0.1 - 0.1|


def test_m5_mu_up_raises_faster_than_it_lowers():
    """Asymmetric M5: up by Ts·mu_up when φ has not crossed, down by Ts·mu when it has."""
    cfg = single(law="M5", u_plus=1.0, mu=1.0, mu_up=5.0, relax_samples=1)
    out, _, _ = run(cfg, [1.0, 1.0, 1.0, -1.0, 1.0], ts=0.1)
    # k1: 1.0; k2: +0.5 -> 1.5; k3: 2.0; k4: crossed, -0.1 -> 1.9; k5: 1.8
    np.testing.assert_allclose(out[:, 0], [1.0, 1.5, 2.0, 1.9, 1.8])
    symmetric, _, _ = run(single(law="M5", u_plus=1.0, mu=1.0, relax_samples=1),
                          [1.0, 1.0, 1.0], ts=0.1)
    np.testing.assert_allclose(symmetric[:, 0], [1.0, 1.1, 1.2])


def test_eq_settles_at_the_need_over_alpha_when_phi_keeps_crossing():
    """EQ with φ alternating + + - (a duty that averages the need to w/3): the filtered
    action tends to w/3, so w settles where w = (w/3)/α + ε·w0 (a filter slow against the
    3-sample cycle, so that w barely ripples within it)."""
    cfg = single(law="EQ", u_plus=1.0, eq_time_constant=1.0, eq_alpha=0.5, eq_margin=0.1)
    phis = [1.0, 1.0, -1.0] * 1000
    out, _, _ = run(cfg, phis, ts=0.02)
    tail = out[-300:, 0]
    # w = (2/3)·w + 0.1  ->  w = 0.3 (the mean over the cycle; ū ripples a little)
    assert abs(tail.mean() - 0.3) < 0.03
    assert tail.min() > 0.1 and tail.max() < 0.5


def test_eq_grows_when_phi_stops_crossing_and_never_falls_below_its_floor():
    """EQ: from a low gain, φ of one sign makes ū → w, so w grows by 1/α per time constant
    (fast); with φ balanced it falls back, never below ε·w0."""
    cfg = single(law="EQ", u_plus=1.0, eq_time_constant=0.1, eq_alpha=0.5, eq_margin=0.2)
    out, _, _ = run(cfg, [1.0, -1.0] * 50 + [1.0] * 50, ts=0.02)
    balanced, one_sided = out[:100, 0], out[100:, 0]
    assert balanced.min() >= 0.2 - 1e-12
    assert balanced[-1] < 0.3
    assert one_sided[-1] > 10 * balanced[-1]
    assert np.all(np.diff(one_sided) > 0)


def test_eq_weights_mode_follows_each_constraint():
    cfg = SwitchingGainConfig(law="EQ", adapt="weights", u_plus=1.0, weights=[0.01, 1.0, 1.0],
                              eq_margin=0.25)
    phis = [[1.0, 1.0, -1.0], [1.0, -1.0, 1.0]] * 100
    out, gains, _ = run(cfg, phis, ts=0.02, num_constraints=3)
    assert out[-1, 0] > out[0, 0]          # φz one-sided: W̄z grows
    assert out[-1, 1] < 0.5                # φα, φβ alternate: their weights settle low
    np.testing.assert_allclose(gains[-1], out[-1] * 1.0)


def test_initial_values_per_law():
    """initial_values() is u⁺(t0) for FSG/M1/M2/M5 and 0 for M3/M4 (both terms vanish)."""
    assert make_gain_law(single(law="FSG", u_plus=0.4), 1).initial_values()[0] == 0.4
    assert make_gain_law(single(law="M1", u_plus=0.4, k_int=1.0), 1).initial_values()[0] == 0.4
    assert make_gain_law(single(law="M2", u_plus=0.4, k_int=1.0, psi=0.1),
                         1).initial_values()[0] == 0.4
    assert make_gain_law(single(law="M3", eta=1.0, k_int=1.0, psi=0.1),
                         1).initial_values()[0] == 0.0
    assert make_gain_law(single(law="M4", eta=1.0, k_int=1.0, psi=0.1),
                         1).initial_values()[0] == 0.0
    assert make_gain_law(single(law="M5", u_plus=0.4, mu=1.0), 1).initial_values()[0] == 0.4


# ----------------------------------------------------------------------------- validation

@pytest.mark.parametrize("kwargs, name", [
    (dict(law="M5", mu=0.0), "mu"),
    (dict(law="M5", mu=-1.0), "mu"),
    (dict(law="M1", k_int=-1.0), "k_int"),
    (dict(law="M2", k_int=1.0, psi=0.0), "psi"),
    (dict(law="M3", k_int=1.0, psi=0.1, eta=0.0), "eta"),
    (dict(law="M4", k_int=0.0, psi=0.1, eta=1.0), "k_int"),
    (dict(law="FSG", u_plus=0.0), "u_plus"),
    (dict(law="M5", mu=1.0, u_plus=-0.1), "u_plus"),
    (dict(law="M3", adapt="weights", u_plus=0.0, k_int=1.0, psi=0.1, eta=1.0), "u_plus"),
    (dict(law="M5", mu=1.0, relax_samples=0), "relax_samples"),
    (dict(law="M5", mu=1.0, relax_samples=1.5), "relax_samples"),
    (dict(law="M5", mu=1.0, mu_up=0.0), "mu_up"),
    (dict(law="EQ", eq_alpha=1.0), "eq_alpha"),
    (dict(law="EQ", eq_time_constant=0.0), "eq_time_constant"),
    (dict(law="EQ", eq_margin=-0.1), "eq_margin"),
    (dict(law="M7"), "M7"),
    (dict(law="FSG", adapt="both"), "adapt"),
    (dict(law="FSG", weights=[0.01, -1.0, 1.0]), "weights"),
    (dict(law="FSG", weights=[0.0, 0.0, 0.0]), "weight"),
    (dict(law="FSG", lower_bound=2.0, upper_bound=1.0), "lower_bound"),
    (dict(law="FSG", lower_bound=-0.1), "lower_bound"),
])
def test_validate_raises_naming_parameter(kwargs, name):
    """validate() raises ValueError naming the parameter the law cannot use."""
    with pytest.raises(ValueError, match=name):
        SwitchingGainConfig(**kwargs).validate()
    with pytest.raises(ValueError, match=name):
        make_gain_law(SwitchingGainConfig(**kwargs), 3)


def test_unknown_law_message_names_law():
    """An unknown law name raises ValueError that lists the known laws."""
    with pytest.raises(ValueError, match="law") as info:
        SwitchingGainConfig(law="m5").validate()
    for name in GAIN_LAWS:
        assert name in str(info.value)


def test_validate_accepts_what_each_law_needs():
    """validate() accepts each law given only its own parameters (M3/M4 gain mode need no u⁺)."""
    good = {
        "FSG": dict(),
        "M1": dict(k_int=1.0),
        "M2": dict(k_int=1.0, psi=0.1),
        "M3": dict(k_int=1.0, psi=0.1, eta=1.0, u_plus=0.0),
        "M4": dict(k_int=1.0, psi=0.1, eta=1.0, u_plus=0.0),
        "M5": dict(mu=0.02, relax_samples=2),
        "EQ": dict(),
    }
    for law, kwargs in good.items():
        cfg = SwitchingGainConfig(law=law, **kwargs)
        assert cfg.validate() is cfg


def test_weights_count_must_match_constraints():
    """A weights list whose length is neither 1 nor the number of constraints raises."""
    with pytest.raises(ValueError, match="weights"):
        make_gain_law(SwitchingGainConfig(weights=[1.0, 1.0]), 3)
    law = make_gain_law(SwitchingGainConfig(weights=[0.5], u_plus=2.0), 3)
    np.testing.assert_allclose(law.effective_gain(law.initial_values()), [1.0, 1.0, 1.0])


def test_step_rejects_wrong_phi_size():
    """step() raises ValueError when φ has the wrong number of entries."""
    law = make_gain_law(SwitchingGainConfig(law="M5", mu=1.0), 3)
    with pytest.raises(ValueError, match="phi"):
        law.step(law.initial_state(), np.zeros(2), 0.02)


def test_law_does_not_mutate_config():
    """Running a law leaves its config's initial weights untouched."""
    cfg = SwitchingGainConfig(law="M5", adapt="weights", mu=10.0, weights=[0.01, 1.0, 1.0])
    before = dataclasses.replace(cfg)
    run(cfg, [[1.0, 1.0, 1.0]] * 5, ts=0.1, num_constraints=3)
    assert cfg.weights == before.weights == [0.01, 1.0, 1.0]
