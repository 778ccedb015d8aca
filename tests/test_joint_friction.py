"""Joint friction (drake_polish.systems.joint_friction) on one joint alone, with a Context:
a link on a revolute joint in a discrete plant with the friction actuators and JointFriction;
a torque ramp sticks until break-away and then slips at the running friction, the energy
balances, and the plant step (2.5 ms against 0.5 ms) does not change what it does."""

import numpy as np
import pytest
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import (PdControllerGains, RevoluteJoint, SpatialInertia,
                                    UnitInertia)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_polish.station_config import JointServoConfig
from drake_polish.systems.joint_friction import (V_ASSIST, AddFrictionActuators,
                                                 JointFriction, friction_damping,
                                                 friction_limits, friction_torques)

TAU_C, RATIO, CREEP, INERTIA = 5.0, 1.5, 1e-5, 0.5     # N·m, -, rad/s, kg·m²
RAMP = 4.0                                              # N·m/s


def _joint(h, tau_c=TAU_C, ratio=RATIO, spring=0.0, target=0.0):
    """One link on a revolute joint: a servo actuator (a spring of `spring` N·m/rad to the
    angle `target`, damped at 0.7 of critical, or none) and the friction actuators, at
    plant step h."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(
        time_step=h, discrete_contact_approximation="lagged"), builder)
    body = plant.AddRigidBody("link", SpatialInertia(
        1.0, np.zeros(3), UnitInertia(INERTIA, INERTIA, INERTIA)))
    joint = plant.AddJoint(RevoluteJoint("j", plant.world_frame(), body.body_frame(),
                                         [0, 0, 1], 0.0))
    servo = plant.AddJointActuator("j", joint, 1000.0)
    servo.set_controller_gains(PdControllerGains(
        p=max(spring, 1e-12), d=1.4 * np.sqrt(spring * INERTIA)))
    with_friction = AddFrictionActuators(plant, [joint], [tau_c], ratio, CREEP)
    plant.Finalize()
    friction = builder.AddSystem(JointFriction(1, with_friction, ratio > 1, CREEP))
    source = builder.AddSystem(ConstantVectorSource([target, 0.0]))
    builder.Connect(source.get_output_port(), friction.GetInputPort("servo_desired_state"))
    builder.Connect(plant.get_state_output_port(), friction.GetInputPort("arm_state"))
    builder.Connect(friction.GetOutputPort("desired_state"),
                    plant.get_desired_state_input_port(joint.model_instance()))
    diagram = builder.Build()
    return diagram, plant, friction


def _ramp(h, duration=3.0, ratio=RATIO):
    """Under an applied torque RAMP·t: rows (t, τ, q, v, slipping) after each step."""
    diagram, plant, friction = _joint(h, ratio=ratio)
    simulator = Simulator(diagram)
    root = simulator.get_mutable_context()
    context = plant.GetMyMutableContextFromRoot(root)
    port = plant.get_applied_generalized_force_input_port()
    rows = []
    for k in range(int(round(duration / h))):
        t = k * h
        port.FixValue(context, [RAMP * t])      # held over the step [t, t + h]
        simulator.AdvanceTo(t + h)
        slipping = friction.GetOutputPort("slipping").Eval(
            friction.GetMyContextFromRoot(root))[0]
        rows.append((t, RAMP * t, plant.GetPositions(context)[0],
                     plant.GetVelocities(context)[0], slipping))
    return np.array(rows)


def test_the_limits_make_break_away_and_running_friction():
    limit_a, limit_b = friction_limits([TAU_C], RATIO)
    assert limit_a + limit_b == pytest.approx(RATIO * TAU_C)
    assert limit_a - limit_b == pytest.approx(TAU_C)
    # the two dampers reach the break-away together at the creep speed
    assert friction_damping([TAU_C], RATIO, CREEP)[0] * CREEP == pytest.approx(limit_a[0])
    assert list(friction_torques([2.0], 3)) == [2.0, 2.0, 2.0]
    assert list(friction_torques([], 2)) == [0.0, 0.0]


def test_joint_friction_system_alone_switches_the_stiction_actuator_with_the_speed():
    system = JointFriction(2, [1], True, CREEP)
    context = system.CreateDefaultContext()
    system.GetInputPort("servo_desired_state").FixValue(context, [0.1, 0.2, 0.3, 0.4])
    for v1, assist, slipping in ((0.5 * CREEP, 0.0, 0.0), (-3 * CREEP, -V_ASSIST, 1.0),
                                 (2e-2, V_ASSIST, 1.0)):
        system.GetInputPort("arm_state").FixValue(context, [0.0, 0.0, 1.0, v1])
        x = system.GetOutputPort("desired_state").Eval(context)
        # [q servo (2), q friction, q stiction, v servo (2), v friction, v stiction]
        assert list(x[:2]) == [0.1, 0.2] and list(x[4:6]) == [0.3, 0.4]
        assert x[6] == 0.0 and x[7] == assist
        assert list(system.GetOutputPort("slipping").Eval(context)) == [0.0, slipping]


def test_a_torque_ramp_sticks_until_break_away_then_slips_at_the_running_friction():
    rows = _ramp(0.0025)
    t, tau, q, v, slipping = rows.T
    breaks = int(np.argmax(slipping > 0))
    # it sticks up to the break-away torque τ_s = 7.5 N·m (within one step of ramp)
    assert tau[breaks] == pytest.approx(RATIO * TAU_C, abs=2 * RAMP * 0.0025)
    assert np.all(slipping[:breaks] == 0)
    assert np.max(np.abs(q[:breaks])) < CREEP * t[breaks]       # crept, no more
    # and then slips at τ_c: M·dv/dt = RAMP·t - τ_c
    after = slice(breaks + 20, None)
    acceleration = np.gradient(v[after], t[after])
    # (within the ramp over one step: τ is held over a step, v read at its end)
    assert acceleration == pytest.approx((tau[after] - TAU_C) / INERTIA,
                                         abs=RAMP * 0.0025 / INERTIA + 0.01)
    assert np.all(slipping[after] == 1)


def test_the_friction_dissipates_what_the_torque_put_in_less_the_kinetic_energy():
    h = 0.0025
    rows = _ramp(h)
    t, tau, q, v, _ = rows.T
    # work of the torque held over each step on that step's displacement
    dq = np.diff(np.r_[0.0, q])
    work = float(np.sum(tau * dq))
    kinetic = 0.5 * INERTIA * v[-1] ** 2
    slipped = float(np.sum(np.abs(dq)[rows[:, 4] > 0]))
    dissipated = work - kinetic
    assert dissipated == pytest.approx(TAU_C * slipped, rel=0.01)


@pytest.mark.parametrize("ratio", [1.0, RATIO])
def test_2_5_ms_agrees_with_0_5_ms(ratio):
    """Break-away time within a coarse step, and the slip's displacement within 0.5 %."""
    coarse, fine = _ramp(0.0025, ratio=ratio), _ramp(0.0005, ratio=ratio)
    for rows in (coarse, fine):
        assert rows[-1, 2] > 0.1
    t_break = [rows[np.argmax(rows[:, 4] > 0), 0] for rows in (coarse, fine)]
    assert t_break[0] == pytest.approx(t_break[1], abs=0.0025)
    assert coarse[-1, 2] == pytest.approx(fine[-1, 2], rel=0.005)


def _spring_cycle(h, duration=2.0):
    """A spring (9e3 N·m/rad) wound by a target that moves at ±2 mrad/s (a triangle, 1 Hz):
    the link sticks, breaks free, sticks again. Returns q sampled every 10 ms."""
    diagram, plant, _ = _joint(h, spring=9e3)
    simulator = Simulator(diagram)
    root = simulator.get_mutable_context()
    context = plant.GetMyMutableContextFromRoot(root)
    samples = []
    # The spring k·(θ(t) - q) as the servo's spring to 0 plus an applied k·θ(t).
    applied = plant.get_applied_generalized_force_input_port()
    for k in range(int(round(duration / h))):
        t = k * h
        theta = 2e-3 * (1 - abs(1 - 2 * ((t + 0.25) % 1.0))) - 1e-3
        applied.FixValue(context, [9e3 * theta])
        simulator.AdvanceTo(t + h)
        if abs((t + h) / 0.01 - round((t + h) / 0.01)) < 1e-6:
            samples.append(plant.GetPositions(context)[0])
    return np.array(samples)


def test_a_wound_spring_stick_slip_cycle_is_the_same_at_both_steps():
    band = 2 * RATIO * TAU_C / 9e3
    coarse, fine = _spring_cycle(0.0025), _spring_cycle(0.0005)
    n = min(coarse.size, fine.size)
    assert np.ptp(coarse) > 0.2 * band            # it moved (the winding exceeds the band)
    # The tolerance: a break-away falls within one coarse step of the fine one's, so the
    # positions differ most just after it (measured 5 % of the band), and on average
    # little (0.4 %).
    difference = np.abs(coarse[:n] - fine[:n])
    assert np.max(difference) < 0.08 * band and np.mean(difference) < 0.01 * band


def test_the_servo_config_validates_friction_keys():
    JointServoConfig(joint_friction=[5.0], stiction_ratio=1.3).validate(7)
    JointServoConfig(joint_friction=[0.0] * 7).validate(7)
    for bad in (dict(joint_friction=[-1.0]), dict(joint_friction=[1.0, 2.0]),
                dict(stiction_ratio=0.9), dict(friction_creep_speed=0.0)):
        with pytest.raises(Exception, match=next(iter(bad))):
            JointServoConfig(**bad).validate(7)
    assert not JointServoConfig().has_friction()
    assert not JointServoConfig(joint_friction=[0.0]).has_friction()
