"""The Sawyer's joint servo as the station simulates it: per-joint PD gains, the command
lag calibrated to the servo's bandwidth, and AddJointServo, which wires them into the
station's diagram (see drake_polish.station's module docstring for the model).
"""

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.controllers import InverseDynamics
from pydrake.systems.primitives import (ConstantVectorSource, LinearSystem, MatrixGain,
                                        Saturation, SharedPointerSystem)

from drake_polish.cell import ARM_MODEL, arm_joints, arm_limits
from drake_polish.core.servo import lag_frequencies, pd_gains, series_stiffness_gains
from drake_polish.station_config import JointServoConfig
from drake_polish.systems.joint_friction import (AddFrictionActuators, JointFriction,
                                                 friction_torques)


def _joint_inertia_and_friction(arm_plant: MultibodyPlant, q):
    context = arm_plant.CreateDefaultContext()
    arm_plant.SetPositions(context, q)
    M = np.diag(arm_plant.CalcMassMatrix(context))
    b = np.array([j.default_damping() for j in arm_joints(arm_plant)])
    return M, b


def servo_lag_frequencies(arm_plant: MultibodyPlant, q, config: JointServoConfig,
                          h: float) -> np.ndarray:
    """The command lag's corner (Hz) of each joint so that the simulated servo at plant step
    h follows a velocity step with the time constant 1/(2π·bandwidth_hz)
    (core.servo.lag_frequencies, each joint with its own inertia at q and friction)."""
    M, b = _joint_inertia_and_friction(arm_plant, q)
    return lag_frequencies(M, b, config.bandwidths(len(M)), config.pd_frequency_hz,
                           config.pd_damping_ratio, h)


def joint_pd_gains(arm_plant: MultibodyPlant, q, config: JointServoConfig):
    """(kp, kd) per joint at configuration q: kp = M_ii·ω² + b_i·ω, kd = 2ζ·M_ii·ω; with
    joint_stiffness k_s, kp in series with k_s and kd = 2ζ·√(M_ii·kp) for that kp."""
    M, b = _joint_inertia_and_friction(arm_plant, q)
    kp, kd = pd_gains(M, b, 2 * np.pi * config.pd_frequency_hz, config.pd_damping_ratio)
    if len(config.joint_stiffness):
        config.validate(kp.size)
        k_s = np.broadcast_to(np.asarray(config.joint_stiffness, dtype=float), kp.shape)
        kp, kd = series_stiffness_gains(M, kp, k_s, config.pd_damping_ratio)
    return kp, kd


def _servo_lag_integrator(n, time_step, lag_hz, q_initial):
    """Discrete [v_f; q_des]: v_f low-passes q̇c at lag_hz (per joint), q_des integrates v_f.

    The output is the state after this step's update (a feedthrough of q̇c): the plant's
    step that starts now already works toward it, instead of one step later.
    """
    a = np.diag(np.exp(-2 * np.pi * np.asarray(lag_hz) * time_step))
    I = np.eye(n)
    A = np.block([[a, 0 * I], [time_step * a, I]])
    B = np.vstack([I - a, time_step * (I - a)])
    C = np.block([[time_step * a, I], [a, 0 * I]])   # output [q_des⁺; v_des⁺]
    D = np.vstack([time_step * (I - a), I - a])
    system = LinearSystem(A, B, C, D, time_step)
    system.configure_default_state(np.concatenate([np.zeros(n), q_initial]))
    return system


def AddJointFrictionActuators(plant, servo: JointServoConfig, joint_names):
    """Before Finalize: the friction actuators of the arm's joints (named in the servo's
    order) that have friction, none without; returns their indices in that order
    (drake_polish.systems.joint_friction)."""
    if not servo.has_friction():
        return []
    arm = plant.GetModelInstanceByName(ARM_MODEL)
    joints = [plant.GetJointByName(name, arm) for name in joint_names]
    return AddFrictionActuators(plant, joints, friction_torques(servo.joint_friction,
                                                                len(joints)),
                                servo.stiction_ratio, servo.friction_creep_speed)


def AddJointServo(builder, plant, arm_plant, servo: JointServoConfig, q_initial, lag_hz,
                  friction_joints=()):
    """Sawyer's joint velocity servo: velocity limits, servo lag, integration to the
    position target of the plant's PD actuators, and gravity compensation; with joint
    friction, JointFriction between the servo's target and the plant (friction_joints:
    what AddJointFrictionActuators returned)."""
    arm = plant.GetModelInstanceByName(ARM_MODEL)
    n = plant.num_velocities(arm)
    _, _, v_limit = arm_limits(arm_plant)   # the station plant may have friction actuators too
    saturation = builder.AddNamedSystem("velocity_limits", Saturation(-v_limit, v_limit))
    lag = builder.AddNamedSystem("joint_servo", _servo_lag_integrator(
        n, plant.time_step(), lag_hz, q_initial))
    builder.Connect(saturation.get_output_port(), lag.get_input_port())
    builder.ExportInput(saturation.get_input_port(), "qdot_command")
    actuators = plant.num_actuators(arm)
    if friction_joints:
        friction = builder.AddNamedSystem("joint_friction", JointFriction(
            n, friction_joints, servo.stiction_ratio > 1, servo.friction_creep_speed))
        builder.Connect(lag.get_output_port(), friction.GetInputPort("servo_desired_state"))
        builder.Connect(plant.get_state_output_port(arm), friction.GetInputPort("arm_state"))
        builder.Connect(friction.GetOutputPort("desired_state"),
                        plant.get_desired_state_input_port(arm))
        # The friction actuators take no feed-forward: the servo's n first, zeros after.
        pad = builder.AddNamedSystem("actuation_padding", MatrixGain(
            np.eye(actuators, n)))
        actuation = pad.get_input_port()
        builder.Connect(pad.get_output_port(), plant.get_actuation_input_port(arm))
    else:
        builder.Connect(lag.get_output_port(), plant.get_desired_state_input_port(arm))
        actuation = plant.get_actuation_input_port(arm)
    # Gravity compensation feeds forward; the PD acts inside the plant's solver, and the
    # plant clips the sum to the effort limits.
    if servo.gravity_compensation:
        # InverseDynamics keeps only a pointer to arm_plant: the diagram owns it.
        SharedPointerSystem.AddToBuilder(builder, arm_plant)
        gravity = builder.AddNamedSystem("gravity_compensation", InverseDynamics(
            arm_plant, InverseDynamics.InverseDynamicsMode.kGravityCompensation))
        builder.Connect(plant.get_state_output_port(arm), gravity.get_input_port_estimated_state())
        builder.Connect(gravity.get_output_port_generalized_force(), actuation)
    else:
        zero = builder.AddNamedSystem("no_gravity_compensation", ConstantVectorSource(np.zeros(n)))
        builder.Connect(zero.get_output_port(), actuation)


__all__ = ["AddJointFrictionActuators", "AddJointServo", "joint_pd_gains",
           "servo_lag_frequencies"]
