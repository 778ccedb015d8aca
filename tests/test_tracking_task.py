"""Tests of drake_polish.systems.tracking_task.TrackingTask (Level 2, eqs. 29-30)."""

import dataclasses

import numpy as np
import pytest

from drake_polish.core.levels import tracking_task
from drake_polish.systems.tracking_task import TrackingMemory, TrackingTask, TrackingTaskConfig

N = 7
TS = 0.02
J1 = np.eye(6, N)  # then J q̇ = q̇[:6]
P = np.array([0.5, 0.1, 0.3, 3.0, 0.1, 0.2])
P_REF = np.array([0.52, 0.08, 0.3, 3.1, 0.1, 0.25])
QDOT = np.array([0.01, 0.0, 0.0, 0.02, 0.0, 0.0, 0.5])


def make(**changes):
    config = dataclasses.replace(TrackingTaskConfig(), **changes)  # Ts 0.02, K_T,v 5, K_T,p 3
    system = TrackingTask(config, N)
    context = system.CreateDefaultContext()
    fix(system, context)
    return system, context


def fix(system, context, pose=P, J=J1, qdot=QDOT, pose_ref=P_REF):
    system.GetInputPort("pose").FixValue(context, np.asarray(pose, float))
    system.GetInputPort("J").FixValue(context, np.asarray(J, float).reshape(-1))
    system.GetInputPort("arm_state").FixValue(context, np.concatenate([np.zeros(N), qdot]))
    system.GetInputPort("pose_ref").FixValue(context, np.asarray(pose_ref, float))


def out(system, context, name):
    return system.GetOutputPort(name).Eval(context).copy()


def step(system, context):
    xd = system.EvalUniquePeriodicDiscreteUpdate(context).get_vector().CopyToVector()
    context.SetDiscreteState(xd)
    return xd


def test_first_tick_b_has_no_reference_derivatives_nor_jdot():
    """First tick: ṗref = p̈ref = J̇ = 0, so b = K_T,v(-J q̇) + K_T,p(p_ref - p), by hand."""
    system, context = make()
    # e = [0.02, -0.02, 0, 0.1, 0, 0.05]; ė = -J q̇ = -[0.01, 0, 0, 0.02, 0, 0]
    # b = 5 ė + 3 e = [0.01, -0.06, 0, 0.2, 0, 0.15]
    np.testing.assert_allclose(out(system, context, "b"), [0.01, -0.06, 0.0, 0.2, 0.0, 0.15],
                               atol=1e-12)
    np.testing.assert_array_equal(out(system, context, "A").reshape(6, N), J1)


def test_first_tick_b_ignores_a_nonzero_J_history():
    """First tick with a J that is not I: still no J̇ term, b = core law with zero derivatives."""
    system, context = make()
    J = np.random.default_rng(1).normal(size=(6, N))
    fix(system, context, J=J)
    _, b = tracking_task(J, np.zeros((6, N)), QDOT, P, P_REF, np.zeros(6), np.zeros(6), 5.0, 3.0)
    np.testing.assert_allclose(out(system, context, "b"), b, rtol=1e-14, atol=1e-15)


def test_second_and_third_tick_use_backward_differences():
    """Ticks 2-3: ṗref, p̈ref, J̇ are backward differences over Ts (pseudo-code lines 4-6)."""
    system, context = make()
    qdot = np.zeros(N)
    qdot[6] = 0.5                                  # only J̇'s last column sees q̇
    fix(system, context, qdot=qdot)
    step(system, context)
    D = np.zeros((6, N))
    D[0, 6] = 0.4                                  # J̇[0, 6] = 0.4 1/s
    ref2 = P_REF + np.array([0.001, 0, 0, 0, 0, 0])  # ṗref,x = 0.05 m/s, p̈ref,x = 2.5 m/s²
    fix(system, context, J=J1 + TS * D, qdot=qdot, pose_ref=ref2)
    # e = ref2 - P = [0.021, -0.02, 0, 0.1, 0, 0.05]; (J q̇)_x = 0.02·0.4·0.5 = 0.004
    # ė_x = ṗref,x - (J q̇)_x = 0.05 - 0.004 = 0.046; (J̇ q̇)_x = 0.4·0.5 = 0.2
    # b_x = p̈ref + 5 ė + 3 e - J̇ q̇ = 2.5 + 0.23 + 0.063 - 0.2 = 2.593
    expected = np.array([2.593, -0.06, 0.0, 0.3, 0.0, 0.15])
    np.testing.assert_allclose(out(system, context, "b"), expected, atol=1e-12)
    step(system, context)
    ref3 = ref2 + np.array([0.003, 0, 0, 0, 0, 0])  # ṗref,x = 0.15, p̈ref,x = (0.15-0.05)/0.02 = 5
    fix(system, context, J=J1 + TS * D, qdot=qdot, pose_ref=ref3)  # J constant now: J̇ = 0
    # (J q̇)_x = 0.004; ė_x = 0.15 - 0.004 = 0.146; e_x = 0.024
    # b_x = 5 + 5·0.146 + 3·0.024 - 0 = 5.802
    np.testing.assert_allclose(out(system, context, "b")[0], 5.802, atol=1e-12)


def test_b_follows_eq_30_sign():
    """b2 = p̈ref + K_T,v ė + K_T,p e - J̇q̇ with e = p_ref - p: a reference ahead pulls forward."""
    system, context = make(k_tv=2.0, k_tp=7.0)
    pose = np.zeros(6)
    ref = np.array([0.01, 0, 0, 0, 0, 0])
    qdot = np.zeros(N)
    qdot[0] = 0.1                                   # moving forward at 0.1 m/s along x
    fix(system, context, pose=pose, qdot=qdot, pose_ref=ref)
    # b_x = 2·(0 - 0.1) + 7·0.01 = -0.13; the other rows 0
    np.testing.assert_allclose(out(system, context, "b"), [-0.13, 0, 0, 0, 0, 0], atol=1e-15)


def test_b_equals_the_core_law_over_a_random_sequence():
    """Over several ticks b equals core.tracking_task with the differences computed here."""
    system, context = make()
    rng = np.random.default_rng(5)
    p_ref_prev = pdot_ref_prev = J_prev = None
    for k in range(4):
        J = rng.normal(size=(6, N))
        qdot = rng.normal(size=N)
        pose = rng.normal(size=6)
        ref = rng.normal(size=6)
        fix(system, context, pose=pose, J=J, qdot=qdot, pose_ref=ref)
        if k == 0:
            pdot_ref, pddot_ref, Jdot = np.zeros(6), np.zeros(6), np.zeros((6, N))
        else:
            d = ref - p_ref_prev
            d[3:] = (d[3:] + np.pi) % (2 * np.pi) - np.pi
            pdot_ref = d / TS
            pddot_ref = (pdot_ref - pdot_ref_prev) / TS
            Jdot = (J - J_prev) / TS
        _, b = tracking_task(J, Jdot, qdot, pose, ref, pdot_ref, pddot_ref, 5.0, 3.0)
        np.testing.assert_allclose(out(system, context, "b"), b, rtol=1e-11, atol=1e-9)
        step(system, context)
        p_ref_prev, pdot_ref_prev, J_prev = ref, pdot_ref, J


def test_angle_error_wraps_across_pi():
    """With α = 3.1 and α_ref = -3.1 the error is 2π - 6.2 = +0.0832 rad, in error and b."""
    system, context = make()
    pose = np.array([0, 0, 0, 3.1, -3.1, 0.0])
    ref = np.array([0, 0, 0, -3.1, 3.1, np.pi - 0.01])
    fix(system, context, pose=pose, qdot=np.zeros(N), pose_ref=ref)
    e_hand = [0, 0, 0, 2 * np.pi - 6.2, 6.2 - 2 * np.pi, np.pi - 0.01]
    np.testing.assert_allclose(out(system, context, "error"), e_hand, atol=1e-12)
    np.testing.assert_allclose(out(system, context, "b"), 3.0 * np.array(e_hand), atol=1e-12)


def test_reference_rate_wraps_across_pi():
    """A reference γ stepping from 3.13 to -3.13 rad is a +0.0232 rad move, not -6.26 rad."""
    system, context = make()
    pose = np.zeros(6)
    fix(system, context, pose=pose, qdot=np.zeros(N), pose_ref=[0, 0, 0, 0, 0, 3.13])
    step(system, context)
    fix(system, context, pose=pose, qdot=np.zeros(N), pose_ref=[0, 0, 0, 0, 0, -3.13])
    d = 2 * np.pi - 6.26                            # 0.02319 rad
    pdot = d / TS                                   # 1.159 rad/s
    pddot = pdot / TS                               # ṗref,prev = 0 at the first tick
    e = -3.13                                       # p_ref - p, already in [-π, π)
    np.testing.assert_allclose(out(system, context, "b")[5], pddot + 5 * pdot + 3 * e,
                               atol=1e-9)


@pytest.mark.parametrize("axes", [["x", "y", "gamma"], ["gamma", "y", "x"]])
def test_tracked_axes_select_rows_of_A_and_b(axes):
    """tracked_axes x, y, γ (any order) select rows 0, 1, 5 of J and of the full b."""
    system, context = make(tracked_axes=axes)
    J = np.random.default_rng(2).normal(size=(6, N))
    fix(system, context, J=J)
    assert system.num_rows == 3
    _, b_full = tracking_task(J, np.zeros((6, N)), QDOT, P, P_REF, np.zeros(6), np.zeros(6),
                              5.0, 3.0)
    np.testing.assert_array_equal(out(system, context, "A").reshape(3, N), J[[0, 1, 5]])
    np.testing.assert_allclose(out(system, context, "b"), b_full[[0, 1, 5]], rtol=1e-14)
    assert out(system, context, "error").shape == (6,)


# q̇_x = 0.015 makes ė_x = -0.015 and e_x = 0.02: ė + (3/5)e = -0.003 < 0 on x, where the
# ratio inverted (5/3) or left out (1) would give > 0. On y: -0.012; z, β: 0; α: -0.02 + 0.06;
# γ: 0.03.
QDOT_RELAY = np.array([0.015, 0.0, 0.0, 0.02, 0.0, 0.0, 0.5])
RELAY_SIGNS = np.array([-1.0, -1.0, 0.0, 1.0, 0.0, 1.0])


def test_relay_adds_its_size_times_the_sign_of_the_sliding_variable():
    """relay r: b gains r·sign(ė + (K_T,p/K_T,v)·e) row by row, and nothing where it is 0."""
    plain, plain_context = make()
    relayed, relayed_context = make(relay=0.01)
    for system, context in ((plain, plain_context), (relayed, relayed_context)):
        fix(system, context, qdot=QDOT_RELAY)
    # b without the relay, by hand: 5 ė + 3 e = [-0.015, -0.06, 0, 0.2, 0, 0.15].
    b_plain = out(plain, plain_context, "b")
    np.testing.assert_allclose(b_plain, [-0.015, -0.06, 0.0, 0.2, 0.0, 0.15], atol=1e-12)
    np.testing.assert_allclose(out(relayed, relayed_context, "b") - b_plain, 0.01 * RELAY_SIGNS,
                               rtol=0, atol=1e-15)


def test_relay_acts_on_the_tracked_rows_only():
    """With x, y, γ tracked, the relay's rows are those three of the full b's."""
    system, context = make(tracked_axes=["x", "y", "gamma"], relay=0.5)
    fix(system, context, qdot=QDOT_RELAY)
    np.testing.assert_allclose(out(system, context, "b"),
                               np.array([-0.015, -0.06, 0.15]) + 0.5 * RELAY_SIGNS[[0, 1, 5]],
                               atol=1e-12)


def test_zero_relay_leaves_b_bit_for_bit():
    """relay 0 (the default) gives the same bits as the task without it, over ticks, and
    the core law (eq. 30) with the backward differences taken here by hand."""
    rng = np.random.default_rng(4)
    default, zero = make(), make(relay=0.0)
    assert TrackingTaskConfig().relay == 0.0
    previous = None
    for tick in range(4):
        J = rng.normal(size=(6, N))
        inputs = dict(pose=P + rng.normal(scale=0.01, size=6), J=J,
                      qdot=rng.normal(scale=0.1, size=N),
                      pose_ref=P_REF + rng.normal(scale=0.01, size=6))
        bs = []
        for system, context in (default, zero):
            fix(system, context, **inputs)
            bs.append(out(system, context, "b"))
            step(system, context)
        np.testing.assert_array_equal(bs[0], bs[1])
        pdot, pddot, Jdot = np.zeros(6), np.zeros(6), np.zeros((6, N))  # the first tick
        if previous is not None:
            d = inputs["pose_ref"] - previous[0]
            d[3:] = (d[3:] + np.pi) % (2 * np.pi) - np.pi
            pdot = d / 0.02
            pddot = (pdot - previous[1]) / 0.02
            Jdot = (J - previous[2]) / 0.02
        _, b_core = tracking_task(J, Jdot, inputs["qdot"], inputs["pose"], inputs["pose_ref"],
                                  pdot, pddot, 5.0, 3.0)
        np.testing.assert_allclose(bs[0], b_core, rtol=1e-9, atol=1e-9)
        previous = (inputs["pose_ref"], pdot, J)


def test_error_output_is_ref_minus_pose():
    """The error output is e = p_ref - p (all six components)."""
    system, context = make(tracked_axes=["z"])
    np.testing.assert_allclose(out(system, context, "error"), [0.02, -0.02, 0, 0.1, 0, 0.05],
                               atol=1e-12)


def test_nonpositive_period_raises():
    """A control period that is not positive raises ValueError when the system is built."""
    with pytest.raises(ValueError, match="period"):
        TrackingTask(TrackingTaskConfig(), N, 0.0)


@pytest.mark.parametrize("changes", [dict(k_tv=0.0), dict(k_tp=-1.0),
                                     dict(tracked_axes=[]), dict(tracked_axes=["x", "w"]),
                                     dict(relay=-0.01), dict(relay=float("nan")),
                                     dict(relay=float("inf"))])
def test_invalid_config_raises(changes):
    """An invalid configuration raises ValueError when the system is built."""
    with pytest.raises(ValueError):
        TrackingTask(dataclasses.replace(TrackingTaskConfig(), **changes), N)


def test_memory_round_trips_through_its_state_vector():
    """TrackingMemory packs p_ref, ṗ_ref, J (row-major) and have_prev into one vector of
    6 + 6 + 6·nv + 1 values and reads the same arrays back."""
    rng = np.random.default_rng(3)
    memory = TrackingMemory(p_ref=rng.normal(size=6), pdot_ref=rng.normal(size=6),
                            J=rng.normal(size=(6, N)), have_prev=True)
    x = memory.to_vector()
    assert x.shape == (TrackingMemory.size(N),) == (55,)
    np.testing.assert_array_equal(x[12:54], memory.J.ravel())
    assert x[-1] == 1.0
    back = TrackingMemory.from_vector(x, N)
    for name in ("p_ref", "pdot_ref", "J"):
        np.testing.assert_array_equal(getattr(back, name), getattr(memory, name))
    assert back.have_prev
    assert not TrackingMemory.from_vector(np.zeros(55), N).have_prev


def test_a_tick_stores_the_reference_its_rate_and_J():
    """After two ticks the state holds this tick's p_ref, ṗ_ref = Δp_ref/Ts and J."""
    system, context = make()
    assert context.get_discrete_state_vector().size() == TrackingMemory.size(N)
    step(system, context)
    J2 = np.random.default_rng(4).normal(size=(6, N))
    ref2 = P_REF + np.array([0.002, 0, 0, 0, 0, 0])
    fix(system, context, J=J2, pose_ref=ref2)
    memory = TrackingMemory.from_vector(step(system, context), N)
    np.testing.assert_array_equal(memory.p_ref, ref2)
    np.testing.assert_allclose(memory.pdot_ref, [0.1, 0, 0, 0, 0, 0], atol=1e-12)
    np.testing.assert_array_equal(memory.J, J2)
    assert memory.have_prev
