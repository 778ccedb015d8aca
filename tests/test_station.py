"""The station: wrist sensor, joint servo, plate support and contact, on short runs."""

import numpy as np
import pytest
from pydrake.common import RandomGenerator
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.analysis import Simulator

from drake_polish.cell import TCP_FRAME, MakeArmPlant
from drake_polish.station import MakePolishingStation, StationConfig, tool_stiffness_report
from drake_polish.systems.plate_support import SupportKeyframe


def _downward_joint_velocity(q, speed):
    """Joint velocities that move the TCP straight down at `speed` (m/s) at q."""
    plant = MakeArmPlant()
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q)
    tcp = plant.GetFrameByName(TCP_FRAME)
    J = plant.CalcJacobianTranslationalVelocity(context, JacobianWrtVariable.kV, tcp,
                                                np.zeros(3), plant.world_frame(),
                                                plant.world_frame())
    return np.linalg.pinv(J) @ np.array([0.0, 0.0, -speed])


def _press(config, depth_time=2.8, hold=1.0, speed=0.005):
    """Lower the tool from q0 at `speed` for depth_time s, then hold still for `hold` s."""
    station = MakePolishingStation(config)
    context = station.CreateDefaultContext()
    station.SetRandomContext(context, RandomGenerator(0))
    port = station.GetInputPort("qdot_command")
    port.FixValue(context, _downward_joint_velocity(config.q_initial, speed))
    simulator = Simulator(station, context)
    simulator.AdvanceTo(depth_time)
    port.FixValue(context, np.zeros(7))
    simulator.AdvanceTo(depth_time + hold)
    return station, context


@pytest.fixture(scope="module")
def pressed():
    return _press(StationConfig())


def _contact_wrench_on_tool_in_tool_frame(station, context):
    """The contact's force and moment about the TCP on the tool, in the tool frame."""
    plant = station.GetSubsystemByName("plant")
    plant_context = plant.GetMyContextFromRoot(context)
    results = station.GetOutputPort("contact_results").Eval(context)
    assert results.num_hydroelastic_contacts() == 1
    info = results.hydroelastic_contact_info(0)
    tool = plant.GetBodyByName("tool")
    geometry_M = info.contact_surface().id_M()
    inspector = station.GetSubsystemByName("scene_graph").model_inspector()
    on_tool_is_M = plant.GetBodyFromFrameId(inspector.GetFrameId(geometry_M)).index() == tool.index()
    # F_Ac_W acts on body A (the one of geometry M) at the surface centroid.
    sign = 1 if on_tool_is_M else -1
    X_WT = plant.CalcRelativeTransform(plant_context, plant.world_frame(),
                                       plant.GetFrameByName(TCP_FRAME))
    F_W = info.F_Ac_W()
    F_Tcp_W = F_W.Shift(X_WT.translation() - info.contact_surface().centroid())
    R_TW = X_WT.rotation().inverse()
    return (sign * (R_TW @ F_Tcp_W.translational()), sign * (R_TW @ F_Tcp_W.rotational()))


def test_tool_reaches_the_plate_near_home(pressed):
    """Lowering the tool about 14 mm from q0 presses it on the plate (the cell is laid out so)."""
    station, context = pressed
    F = station.GetOutputPort("wrench_true").Eval(context)
    assert F[2] < -5.0


def test_sensor_reads_the_contact_force_within_one_percent(pressed):
    """In a static press the sensor's force equals the contact force on the tool within 1%,
    and its torques (what Level 1 controls) the contact moment about the TCP."""
    station, context = pressed
    F = station.GetOutputPort("wrench_true").Eval(context)
    f_contact_T, m_contact_T = _contact_wrench_on_tool_in_tool_frame(station, context)
    assert abs(F[2]) > 5.0
    np.testing.assert_allclose(F[:3], f_contact_T, rtol=0.01, atol=0.01 * abs(F[2]))
    assert np.abs(m_contact_T[:2]).max() > 1e-3  # the press is slightly off-centre
    np.testing.assert_allclose(F[3:], m_contact_T, rtol=0.01,
                               atol=0.01 * np.abs(m_contact_T).max())


def test_sensor_sign_convention(pressed):
    """Pressing reads Fz < 0 in the tool frame (z out of the face): the paper's Fz,ref < 0."""
    station, context = pressed
    assert station.GetOutputPort("wrench_true").Eval(context)[2] < 0


def test_sensor_compensates_the_tool_weight():
    """Off contact, at rest, the reading is zero although the tool weighs 0.49 N."""
    config = StationConfig()
    station = MakePolishingStation(config)
    context = station.CreateDefaultContext()
    station.GetInputPort("qdot_command").FixValue(context, np.zeros(7))
    Simulator(station, context).AdvanceTo(0.5)
    np.testing.assert_allclose(station.GetOutputPort("wrench_true").Eval(context), 0,
                               atol=1e-3)
    config.sensor.compensate_tool_weight = False
    station = MakePolishingStation(config)
    context = station.CreateDefaultContext()
    station.GetInputPort("qdot_command").FixValue(context, np.zeros(7))
    Simulator(station, context).AdvanceTo(0.5)
    F = station.GetOutputPort("wrench_true").Eval(context)
    assert np.linalg.norm(F[:3]) == pytest.approx(0.0499 * 9.81, rel=0.02)


def test_sensor_noise_is_seeded():
    """The same seed gives the same noisy reading; another seed another one."""
    def reading(seed):
        station = MakePolishingStation(StationConfig())
        context = station.CreateDefaultContext()
        station.SetRandomContext(context, RandomGenerator(seed))
        station.GetInputPort("qdot_command").FixValue(context, np.zeros(7))
        Simulator(station, context).AdvanceTo(0.1)
        return station.GetOutputPort("wrench").Eval(context)
    a, b, c = reading(3), reading(3), reading(4)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    assert 0 < np.std(a[:3]) < 0.2


def test_gravity_compensation_holds_the_arm():
    """With zero commanded velocity the arm stays at q0 (within 1 mrad over 1 s)."""
    config = StationConfig()
    station = MakePolishingStation(config)
    context = station.CreateDefaultContext()
    station.GetInputPort("qdot_command").FixValue(context, np.zeros(7))
    Simulator(station, context).AdvanceTo(1.0)
    q = station.GetOutputPort("arm_state").Eval(context)[:7]
    np.testing.assert_allclose(q, config.q_initial, atol=1e-3)


def _still_station(config):
    """(station, context, qdot_command port, simulator) of `config`'s station held still
    (zero command) for 0.2 s."""
    station = MakePolishingStation(config)
    context = station.CreateDefaultContext()
    port = station.GetInputPort("qdot_command")
    port.FixValue(context, np.zeros(7))
    simulator = Simulator(station, context)
    simulator.AdvanceTo(0.2)
    return station, context, port, simulator


@pytest.mark.parametrize("time_step", [0.001, 0.0025, 0.004])
@pytest.mark.parametrize("joint", [0, 3, 6])
def test_joint_servo_bandwidth_holds_at_every_plant_step(joint, time_step):
    """A step in commanded joint velocity is followed with the time constant of the servo's
    bandwidth (30 Hz on the shoulder and elbow, 23 Hz on the last wrist joint) within 1.5 Hz,
    at a 1, 2.5 or 4 ms plant step (the default is 2.5 ms): the servo means f_RC at any
    step."""
    config = StationConfig()
    config.plant.time_step = time_step
    station, context, port, simulator = _still_station(config)
    step = np.zeros(7)
    step[joint] = 0.1
    port.FixValue(context, step)
    t0 = context.get_time()
    times, velocity = [0.0], [0.0]
    while context.get_time() < t0 + 0.1 - 1e-9:
        simulator.AdvanceTo(context.get_time() + time_step)
        times.append(context.get_time() - t0)
        velocity.append(station.GetOutputPort("arm_state").Eval(context)[7 + joint])
    velocity = np.array(velocity) / 0.1
    tau = np.interp(1 - np.exp(-1), velocity, times)
    bandwidth_hz = 1 / (2 * np.pi * tau)
    assert bandwidth_hz == pytest.approx(config.servo.bandwidths(7)[joint], abs=1.5)
    assert velocity[-1] == pytest.approx(1.0, abs=0.05)
    assert velocity.max() < 1.05  # no ringing


def test_servo_lag_is_calibrated_to_the_bandwidth():
    """The command lag found for a step reproduces the servo's bandwidth in the joint model
    it is found with, and a faster servo needs a faster lag."""
    from drake_polish.core.servo import servo_step_response, time_constant
    from drake_polish.station_config import JointServoConfig
    from drake_polish.station_servo import _joint_inertia_and_friction, servo_lag_frequencies
    arm_plant = MakeArmPlant()
    q = StationConfig().q_initial
    slow, fast = JointServoConfig(bandwidth_hz=[20.0]), JointServoConfig(bandwidth_hz=[35.0])
    lags_slow = servo_lag_frequencies(arm_plant, q, slow, 0.004)
    lags_fast = servo_lag_frequencies(arm_plant, q, fast, 0.004)
    assert np.all(lags_fast > lags_slow)
    M, b = _joint_inertia_and_friction(arm_plant, q)
    response = servo_step_response(M[0], b[0], 2 * np.pi * 70.0, 1.0, lags_slow[0], 0.004, 0.2)
    assert 1 / (2 * np.pi * time_constant(response, 0.004)) == pytest.approx(20.0, rel=1e-6)


def test_an_impossible_servo_bandwidth_is_refused():
    """A bandwidth the PD cannot reach at the step (a 70 Hz PD cannot follow at 200 Hz)
    raises a ValueError naming the joint and the fix."""
    config = StationConfig()
    config.servo.bandwidth_hz = [200.0]
    with pytest.raises(ValueError, match="raise pd_frequency_hz"):
        MakePolishingStation(config)


def test_servo_clips_commanded_velocity_to_the_limits():
    """A command beyond a joint's velocity limit is clipped to the limit."""
    station = MakePolishingStation(StationConfig())
    context = station.CreateDefaultContext()
    command = np.zeros(7)
    command[6] = 50.0
    station.GetInputPort("qdot_command").FixValue(context, command)
    Simulator(station, context).AdvanceTo(0.3)
    servo = station.GetSubsystemByName("velocity_limits")
    limited = servo.get_output_port().Eval(servo.GetMyContextFromRoot(context))
    assert limited[6] == pytest.approx(4.545)


def test_effective_stiffness_at_the_tool_is_of_the_real_robots_order():
    """The chain servo + contact + support in series is of order 1e3-1e4 N/m (documented)."""
    report = tool_stiffness_report()
    assert 1e3 < report["series_N_per_m"] < 1e4
    assert report["support_N_per_m"] == 5e3


def test_static_press_stiffness_matches_the_support(pressed):
    """The plate sinks by F / k_table on its support: the compliance lives where documented."""
    station, context = pressed
    F = station.GetOutputPort("wrench_true").Eval(context)
    support = station.GetOutputPort("support_state").Eval(context)
    k, u = support[6], support[8]
    assert k == pytest.approx(5e3)
    assert u == pytest.approx(-F[2] / k, rel=0.05)


def test_lifted_corner_tilts_the_plate_under_the_tool():
    """Lifting a corner 0.1 m while the tool presses tilts the plate under it toward the
    unloaded sheet's slope atan(0.1 / 0.5) = 11.3 deg: the change reaches the tool through
    the plate's support."""
    config = StationConfig()
    config.plate_support.keyframes = [SupportKeyframe(time=3.8, lift=0.0),
                                      SupportKeyframe(time=4.8, lift=0.1)]
    station, context = _press(config, depth_time=2.8, hold=2.5)
    support = station.GetOutputPort("support_state").Eval(context)
    assert support[7] == pytest.approx(0.1)
    plant = station.GetSubsystemByName("plant")
    R_WP = plant.EvalBodyPoseInWorld(plant.GetMyContextFromRoot(context),
                                     plant.GetBodyByName("plate")).rotation().matrix()
    tilt_deg = np.degrees(np.arccos(R_WP[2, 2]))
    assert 5.0 < tilt_deg < 12.0


def _joint0_after(config, speed, seconds, settle=0.3):
    """Joint 0's angle change after commanding it `speed` rad/s for `seconds` s (then 0)."""
    station, context, port, simulator = _still_station(config)
    q0 = station.GetOutputPort("arm_state").Eval(context)[0]
    port.FixValue(context, np.r_[speed, np.zeros(6)])
    simulator.AdvanceTo(0.2 + seconds)
    port.FixValue(context, np.zeros(7))
    simulator.AdvanceTo(0.2 + seconds + settle)
    return station.GetOutputPort("arm_state").Eval(context)[0] - q0


def test_link_side_friction_makes_a_dead_band_behind_the_spring():
    """With 5 N·m (break-away 7.5) on a joint behind a 9e3 N·m/rad spring, the motor moved
    by 0.2 mrad (less than the band τ_s/k ≈ 0.83 mrad) leaves the link where it was; the
    same move without friction moves it all the way; a 5 mrad move goes through, less
    a part of the band."""
    plain = StationConfig()
    plain.servo.joint_stiffness = [9000.0]
    rough = StationConfig()
    rough.servo.joint_stiffness = [9000.0]
    rough.servo.joint_friction = [5.0]
    rough.servo.stiction_ratio = 1.5
    assert _joint0_after(plain, 0.005, 0.04) == pytest.approx(2e-4, rel=0.1)
    assert abs(_joint0_after(rough, 0.005, 0.04)) < 1e-5
    # the link sticks again behind the motor, the spring wound by no more than τ_s/k (how
    # much less depends on the link's momentum as it slows: measured 0.38 mrad)
    left_behind = _joint0_after(plain, 0.05, 0.1) - _joint0_after(rough, 0.05, 0.1)
    assert 0.1 * 5.0 / 9000 < left_behind < 1.2 * 7.5 / 9000
