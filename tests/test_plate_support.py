"""PlateSupport alone: the table, the held corner, keyframes (forces against hand numbers)."""

import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant

from drake_polish.cell import load_cell, plate_rest_pose
from drake_polish.systems.plate_support import (PlateSupport, PlateSupportConfig,
                                                SupportKeyframe, hanging_sheet,
                                                interpolate_keyframes, keyframe_table)
from drake_polish.systems.plate_support.sheet import LANDING, liftoff_length, sheet_force


@pytest.fixture(scope="module")
def plant():
    plant = MultibodyPlant(0.002)
    load_cell(plant)
    plant.Finalize()
    return plant


def _support(plant, config=PlateSupportConfig()):
    return PlateSupport(plant, plant.GetBodyByName("plate"), plant.GetFrameByName("tcp"),
                        plate_rest_pose(plant), config)


def _evaluate(plant, support, X_W_plate, tcp_in_plate=(0.0, 0.0), t=0.0, v_plate=np.zeros(6)):
    """Forces with the plate at X_W_plate and the TCP above plate point tcp_in_plate."""
    context = support.CreateDefaultContext()
    context.SetTime(t)
    poses = [RigidTransform() for _ in range(plant.num_bodies())]
    poses[plant.GetBodyByName("plate").index()] = X_W_plate
    X_W_tcp = X_W_plate @ RigidTransform([tcp_in_plate[0], tcp_in_plate[1], 0.01])
    X_ToolTcp = plant.GetFrameByName("tcp").GetFixedPoseInBodyFrame()
    poses[plant.GetBodyByName("tool").index()] = X_W_tcp @ X_ToolTcp.inverse()
    support.GetInputPort("body_poses").FixValue(context, poses)
    state = np.concatenate([[1, 0, 0, 0, 0, 0, 0], v_plate])
    support.GetInputPort("plate_state").FixValue(context, state)
    forces = support.GetOutputPort("spatial_forces").Eval(context)
    return forces[0].F_Bq_W, support.GetOutputPort("support_state").Eval(context)


def test_resting_plate_is_carried_without_deflection(plant):
    """At its rest pose the support carries exactly the plate's weight (0.576 kg)."""
    support = _support(plant)
    F, state = _evaluate(plant, support, plate_rest_pose(plant))
    np.testing.assert_allclose(F.translational(), [0, 0, 0.576 * 9.81], atol=1e-9)
    assert state[8] == pytest.approx(0.0, abs=1e-12)


def test_table_stiffness_under_the_tool(plant):
    """Pushed 2 mm down, the plate feels k_table · 2 mm = 10 N back (plus its weight)."""
    support = _support(plant)
    X = plate_rest_pose(plant) @ RigidTransform([0, 0, -0.002])
    F, state = _evaluate(plant, support, X, tcp_in_plate=(0.05, -0.03))
    assert F.translational()[2] - 0.576 * 9.81 == pytest.approx(5e3 * 0.002, rel=1e-6)
    assert state[6] == pytest.approx(5e3)
    assert state[9:11] == pytest.approx([0.05, -0.03])


def test_normal_force_acts_at_the_point_under_the_tool(plant):
    """The spring force acts at the tool's point: its moment about the plate origin is r × f."""
    support = _support(plant)
    X = plate_rest_pose(plant) @ RigidTransform([0, 0, -0.002])
    F, _ = _evaluate(plant, support, X, tcp_in_plate=(0.1, 0.0))
    f_spring = 5e3 * 0.002
    # r = (0.1, 0, 0) and f = (0, 0, 10): moment (0, -1, 0) (the weight acts at the origin).
    assert F.rotational()[1] == pytest.approx(-0.1 * f_spring, rel=1e-6)


def test_damping_opposes_the_plate_velocity(plant):
    """A plate moving down is pushed up harder than one at rest (damping ratio 0.3)."""
    support = _support(plant)
    X = plate_rest_pose(plant)
    F_rest, _ = _evaluate(plant, support, X)
    F_moving, _ = _evaluate(plant, support, X, v_plate=np.array([0, 0, 0, 0, 0, -0.1]))
    c = 2 * 0.3 * np.sqrt(5e3 * 0.576)
    assert F_moving.translational()[2] - F_rest.translational()[2] == pytest.approx(c * 0.1,
                                                                                     rel=1e-6)


def test_hanging_sheet_compliance_by_hand():
    """k_hanging at ξ = 0.25 of a 0.5 m span: 1/(ξ²(D-ξ)²/(3EID) + (ξ/D)²/k_h + (1-ξ/D)²/k_t)."""
    config = PlateSupportConfig()
    h, slope, k = hanging_sheet(0.25, 0.1, config, 1.0)
    compliance = (0.25 ** 2 * 0.25 ** 2 / (3 * 1.035 * 0.5) + 0.5 ** 2 / 2e3 + 0.5 ** 2 / 5e3)
    assert k == pytest.approx(1 / compliance)
    assert h == pytest.approx(0.05)
    assert slope == pytest.approx(0.2)
    assert hanging_sheet(-0.1, 0.1, config, 1.0) == (0.0, 0.0, 0.0)  # on the table
    assert hanging_sheet(0.25, 0.0, config, 1.0) == (0.0, 0.0, 0.0)


def test_sheet_leaves_the_table_tangentially_over_the_liftoff_length():
    """Across the lift-off line the unloaded sheet is the parabola tangent to the table at
    ξ = -L/2 and to h = H·ξ/D at +L/2, L = (8·EI/k_table)^(1/3) = 0.1183 m; at the line
    itself the beam's stiffness is the table's."""
    config = PlateSupportConfig()
    L = liftoff_length(config)
    assert L == pytest.approx((8 * 1.035 / 5e3) ** (1 / 3)) and L == pytest.approx(0.1183,
                                                                                   abs=1e-4)
    h, slope, k = hanging_sheet(0.0, 0.1, config, 1.0)
    assert h == pytest.approx(0.1 * (L / 2) ** 2 / (2 * L * 0.5))
    assert slope == pytest.approx(0.1 / 0.5 / 2) and k == pytest.approx(5e3)
    for xi, h_expected, slope_expected in ((-L / 2, 0.0, 0.0), (L / 2, 0.1 * L / 2 / 0.5, 0.2)):
        for side in (-1e-9, 1e-9):
            h, slope, _ = hanging_sheet(xi + side, 0.1, config, 1.0)
            assert h == pytest.approx(h_expected, abs=1e-9)
            assert slope == pytest.approx(slope_expected, abs=1e-7)
    # Beyond the hand (ξ > D) the overhang goes on straight, as stiff as the hand.
    h, slope, k = hanging_sheet(0.6, 0.1, config, 1.0)
    assert (h, slope, k) == (pytest.approx(0.12), pytest.approx(0.2), pytest.approx(2e3))


def test_sheet_force_closes_the_gap_then_meets_the_table():
    """f = k_hanging·min(u, h) + k_table·max(0, u - h), its corner rounded over LANDING."""
    k_hang, k_table, h = 400.0, 5e3, 0.01
    assert sheet_force(0.004, h, k_hang, k_table) == (pytest.approx(1.6), k_hang)
    f, k = sheet_force(0.015, h, k_hang, k_table)
    assert f == pytest.approx(400 * 0.01 + 5e3 * 0.005) and k == k_table
    f, k = sheet_force(h, h, k_hang, k_table)  # mid-landing: half the table's stiffness added
    assert k == pytest.approx(k_hang + 0.5 * (k_table - k_hang))
    assert f == pytest.approx(k_hang * h + (k_table - k_hang) * LANDING / 8)


def test_held_corner_softens_the_support_under_the_tool(plant):
    """With the corner lifted, a press at the plate centre meets the hanging sheet's stiffness
    (a few hundred N/m), and the table's once pushed through the gap h onto it."""
    config = PlateSupportConfig(keyframes=[SupportKeyframe(time=0.0, lift=0.1)])
    support = _support(plant, config)
    xi = 0.5 - np.hypot(0.2, 0.2)  # the centre's distance from the lift-off line
    h, _, k_hang = hanging_sheet(xi, 0.1, config, 1.0)
    # The plate's centre 10 mm below the unloaded sheet (not yet on the table).
    X = plate_rest_pose(plant) @ RigidTransform([0, 0, h - 0.010])
    _, state = _evaluate(plant, support, X)
    assert state[6] == pytest.approx(k_hang)
    assert k_hang < 1e3
    # Pushed below the table: the sheet lies on the mount, which takes the further press.
    X = plate_rest_pose(plant) @ RigidTransform([0, 0, -0.001])
    F, state = _evaluate(plant, support, X)
    assert state[6] == pytest.approx(5e3)
    assert F.translational()[2] - 0.576 * 9.81 == pytest.approx(k_hang * h + 5e3 * 0.001)


def test_keyframes_interpolate_linearly_and_hold_at_the_ends():
    """Offsets, angles, stiffness and lift interpolate linearly between keyframes."""
    table = keyframe_table([SupportKeyframe(time=1.0, offset=[0, 0, 0.0], rpy_deg=[0, 0, 0]),
                            SupportKeyframe(time=3.0, offset=[0, 0, 0.02], rpy_deg=[10, 0, 0],
                                            stiffness_scale=3.0, lift=0.05)])
    offset, rpy, scale, lift = interpolate_keyframes(table, 2.0)
    np.testing.assert_allclose(offset, [0, 0, 0.01])
    assert rpy[0] == pytest.approx(np.radians(5))
    assert scale == pytest.approx(2.0) and lift == pytest.approx(0.025)
    assert interpolate_keyframes(table, 0.0)[2] == 1.0
    assert interpolate_keyframes(table, 9.0)[3] == pytest.approx(0.05)


def test_tilted_support_pulls_the_plate_toward_the_new_normal(plant):
    """A support tilted by 10° about x makes a level plate feel a restoring torque about +x."""
    config = PlateSupportConfig(keyframes=[SupportKeyframe(time=0.0, rpy_deg=[10, 0, 0])])
    support = _support(plant, config)
    F, state = _evaluate(plant, support, plate_rest_pose(plant))
    assert F.rotational()[0] > 0
    assert state[3] == pytest.approx(np.radians(10))


def test_invalid_support_is_refused():
    """Non-positive stiffness, decreasing keyframe times and negative lifts raise ValueError."""
    with pytest.raises(ValueError, match="table_stiffness"):
        PlateSupportConfig(table_stiffness=0).validate()
    with pytest.raises(ValueError, match="must not decrease"):
        PlateSupportConfig(keyframes=[SupportKeyframe(time=2), SupportKeyframe(time=1)]).validate()
    with pytest.raises(ValueError, match="lift"):
        PlateSupportConfig(keyframes=[SupportKeyframe(lift=-0.1)]).validate()


def test_hand_drift_is_seeded_band_limited_and_of_the_stated_size():
    """The held corner's drift: RMS amplitude/√2 over a long window, every component below
    the band, the same for a seed and different for another."""
    from drake_polish.systems.plate_support import HandMotion, HandMotionConfig, hand_draw_count
    config = HandMotionConfig(drift_amplitude=0.02, drift_bandwidth_hz=0.5)

    def draws(seed):
        return np.random.default_rng(seed).uniform(size=hand_draw_count(config))
    t = np.arange(0.0, 2000.0, 0.05)
    d = np.array([HandMotion(config, draws(1))(x) for x in t])
    assert np.sqrt(np.mean(d ** 2)) == pytest.approx(0.02 / np.sqrt(2), rel=0.1)
    assert HandMotion(config, draws(1))(3.7) == HandMotion(config, draws(1))(3.7)
    assert HandMotion(config, draws(2))(3.7) != HandMotion(config, draws(1))(3.7)
    spectrum = np.abs(np.fft.rfft(d)) ** 2
    f = np.fft.rfftfreq(d.size, 0.05)
    assert spectrum[f > 0.5].sum() < 0.01 * spectrum.sum()
    assert hand_draw_count(HandMotionConfig()) == 0
    assert not HandMotion(HandMotionConfig()).active


def test_hand_moves_only_a_lifted_corner(plant):
    """The support's lift (SupportState.lift) follows lift + drift once lifted (past the
    20 mm fade-in), and stays 0 on the table."""
    from drake_polish.systems.plate_support import HandMotion, HandMotionConfig
    hand = HandMotionConfig(sinusoid_amplitude=0.01, sinusoid_frequency_hz=0.25)
    lifted = PlateSupportConfig(keyframes=[SupportKeyframe(time=0.0, lift=0.1)], hand=hand)
    on_table = PlateSupportConfig(hand=hand)
    for t in (1.0, 2.0, 3.0):
        _, state = _evaluate(plant, _support(plant, lifted), plate_rest_pose(plant), t=t)
        assert state[7] == pytest.approx(0.1 + HandMotion(hand)(t), abs=1e-12)
        _, state = _evaluate(plant, _support(plant, on_table), plate_rest_pose(plant), t=t)
        assert state[7] == 0.0


def test_push_slides_the_support_in_its_plane(plant):
    """A push at 20 mm/s along +y from 1 s to 3 s: the support frame has moved 20 mm at 2 s
    and 40 mm from 3 s on (SupportState x, y)."""
    from drake_polish.systems.plate_support import PushConfig
    config = PlateSupportConfig(push=PushConfig(speed=0.02, direction_deg=90, t0=1.0, t1=3.0))
    still = PlateSupportConfig()
    _, rest = _evaluate(plant, _support(plant, still), plate_rest_pose(plant), t=0.0)
    for t, moved in ((0.5, 0.0), (2.0, 0.02), (5.0, 0.04)):
        _, state = _evaluate(plant, _support(plant, config), plate_rest_pose(plant), t=t)
        np.testing.assert_allclose(state[:3] - rest[:3], [0.0, moved, 0.0], atol=1e-12)


@pytest.mark.parametrize("change, match", [
    (dict(hand={"drift_amplitude": -0.01}), "drift_amplitude"),
    (dict(hand={"drift_bandwidth_hz": 0.0}), "drift_bandwidth_hz"),
    (dict(push={"speed": 0.01, "t0": 2.0, "t1": 1.0}), "push.t1")])
def test_bad_hand_and_push_settings_are_refused(change, match):
    from drake_polish.systems.plate_support import HandMotionConfig, PushConfig
    config = PlateSupportConfig(hand=HandMotionConfig(**change.get("hand", {})),
                                push=PushConfig(**change.get("push", {})))
    with pytest.raises(ValueError, match=match):
        config.validate()


@pytest.fixture(scope="module")
def curved():
    """A plant with a cylindrical part (R 0.5 m, axis x), its rest pose and its surface."""
    from drake_polish.part import PartConfig
    from drake_polish.station import StationConfig, load_station_cell
    station = StationConfig(part=PartConfig(shape="cylinder", radius=0.5))
    plant = MultibodyPlant(0.002)
    load_station_cell(plant, station)
    plant.Finalize()
    return plant, plate_rest_pose(plant, station.part_rest_height()), station.surface()


def test_a_curved_part_at_rest_is_carried_without_deflection_anywhere(curved):
    """The point under the tool is on the curved surface (below the part frame's plane):
    at rest it sits where it rests, whatever its height."""
    plant, X_rest, surface = curved
    support = PlateSupport(plant, plant.GetBodyByName("plate"), plant.GetFrameByName("tcp"),
                           X_rest, PlateSupportConfig(), surface=surface)
    mass = plant.GetBodyByName("plate").default_mass()
    for s in [(0.0, 0.0), (0.05, 0.15), (-0.1, -0.12)]:
        F, state = _evaluate(plant, support, X_rest, tcp_in_plate=s)
        assert state[8] == pytest.approx(0.0, abs=1e-12)
        np.testing.assert_allclose(F.translational(), [0, 0, mass * 9.81], atol=1e-9)


def test_a_curved_part_pushed_down_feels_the_fixture_at_the_surface_point(curved):
    plant, X_rest, surface = curved
    support = PlateSupport(plant, plant.GetBodyByName("plate"), plant.GetFrameByName("tcp"),
                           X_rest, PlateSupportConfig(), surface=surface)
    mass = plant.GetBodyByName("plate").default_mass()
    F, state = _evaluate(plant, support, X_rest @ RigidTransform([0, 0, -0.002]),
                         tcp_in_plate=(0.0, 0.15))
    assert F.translational()[2] - mass * 9.81 == pytest.approx(5e3 * 0.002, rel=1e-6)
    # The 10 N act at (0, 0.15, f(0, 0.15)): the moment about the origin is r × f.
    assert F.rotational()[0] == pytest.approx(0.15 * 10.0, rel=1e-6)
    assert state[9:11] == pytest.approx([0.0, 0.15])
    assert surface.height(0.0, 0.15) < -0.02


def test_a_curved_part_cannot_be_lifted_at_a_corner(curved):
    plant, X_rest, surface = curved
    lifted = PlateSupportConfig(keyframes=[SupportKeyframe(time=0.0), SupportKeyframe(
        time=1.0, lift=0.05)])
    with pytest.raises(ValueError, match="curved part cannot be lifted"):
        PlateSupport(plant, plant.GetBodyByName("plate"), plant.GetFrameByName("tcp"),
                     X_rest, lifted, surface=surface)


# The continuity of the corner-held sheet's force: fine sweeps through a Context across
# every boundary of its branches (the lift-off band at ξ = ±L/2 and the line ξ = 0, the
# held corner ξ = D, the landing at u = h, the lift leaving 0), each step's change bounded
# by the slope the model allows times the step.
LIFTED = PlateSupportConfig(keyframes=[SupportKeyframe(time=0.0, lift=0.1)])


def _diagonal_sweep(plant, support, config, xis, offset=(0.0, 0.0), dz=-0.002):
    """(normal force less the weight, torque, k, u) with the tool at distance ξ from the
    lift-off line, on the diagonal through the held corner moved by offset (m)."""
    d = np.array(config.held_corner) / np.linalg.norm(config.held_corner)
    base = np.linalg.norm(config.held_corner) - config.free_span
    X = plate_rest_pose(plant) @ RigidTransform([0, 0, dz])
    rows = []
    for xi in xis:
        s = (xi + base) * d + np.asarray(offset)
        F, state = _evaluate(plant, support, X, tcp_in_plate=s)
        rows.append([F.translational()[2] - 0.576 * 9.81, *F.rotational(), state[6], state[8]])
    rows = np.array(rows)
    return rows[:, 0], rows[:, 1:4], rows[:, 4], rows[:, 5]


def _largest_steps(values):
    return np.max(np.abs(np.diff(values, axis=0)))


@pytest.mark.parametrize("offset", [(0.0, 0.0), (-0.02, 0.02)])
def test_force_is_continuous_across_the_liftoff_line(plant, offset):
    """Pressed 2 mm at points 0.5 mm apart through the lift-off band (ξ from the plate's
    corner, -0.066 m, to 0.1 m; on the diagonal and through the sheet point (-0.17, -0.13)):
    no step in force beyond (2·k_max·H/D + |u|·max|dk/dξ|)·Δξ (5e3 N/m·Δξ, with a margin
    of 2), in torque beyond 2e3 N·m/m·Δξ, in k beyond 2e5 N/m²·Δξ. The model of main
    doubled the force (k_hanging + k_table = 1e4 N/m) and turned the plate's normal by
    11° at ξ = 0: a step of 10 N (and of 20 N·m in torque)."""
    support = _support(plant, LIFTED)
    step = 5e-4
    xis = np.arange(-0.07, 0.1 + step / 2, step)
    f, tau, k, _ = _diagonal_sweep(plant, support, LIFTED, xis, offset)
    assert _largest_steps(f) < 5e3 * step
    assert _largest_steps(tau) < 2e3 * step
    assert _largest_steps(k) < 2e5 * step
    # On the table side the table alone, past the line the sheet pressed onto the table.
    assert k[0] == pytest.approx(5e3) and k[-1] == pytest.approx(5e3)
    if offset == (0.0, 0.0):  # the plate's corner on the table: the table alone
        assert f[0] == pytest.approx(5e3 * 0.002, rel=1e-6)


def test_force_is_continuous_across_the_held_corner(plant):
    """A corner held at (0.1, 0.1) m leaves plate beyond the hand (ξ > D): across ξ = D the
    force, torque and k step no more than the slope allows (the overhang goes on at the
    span's slope; main's flattened it, turning the normal by 11° there)."""
    config = PlateSupportConfig(keyframes=[SupportKeyframe(time=0.0, lift=0.1)],
                                held_corner=[0.1, 0.1])
    support = _support(plant, config)
    step = 5e-4
    xis = np.arange(0.45, 0.55 + step / 2, step)
    f, tau, k, _ = _diagonal_sweep(plant, support, config, xis, dz=-0.002)
    assert _largest_steps(f) < 5e3 * step
    assert _largest_steps(tau) < 2e3 * step
    assert _largest_steps(k) < 2e5 * step


@pytest.mark.parametrize("tcp_in_plate", [(0.0, 0.0), (-0.17, -0.13)])
def test_force_and_stiffness_are_continuous_in_the_deflection(plant, tcp_in_plate):
    """The plate moving down at 0.1 m/s, pressed in 10 µm steps through the landing on the
    table (u = h): force steps below (k_max + ζ·|u̇|·√(m/k_hanging)·k_table/LANDING)·Δu (the
    spring and the damping made from k), k below k_table/LANDING·Δu. At the plate's centre
    and at the sheet point where main's model chattered (ξ = 5 mm); main's k jumped by
    k_table there, its damping force by 2.5 N and 1.4 N."""
    support = _support(plant, LIFTED)
    xi = np.dot(tcp_in_plate, [0.5 ** 0.5] * 2) + 0.5 - np.hypot(0.2, 0.2)
    h, _, k_hang = hanging_sheet(xi, 0.1, LIFTED, 1.0)
    step = 1e-5
    dzs = h - np.arange(h - 3 * LANDING, h + 3 * LANDING, step)  # u = h - dz from -3 to 3 mm
    v = np.array([0, 0, 0, 0, 0, -0.1])
    rows = []
    for dz in dzs:
        F, state = _evaluate(plant, support, plate_rest_pose(plant) @ RigidTransform([0, 0, dz]),
                             tcp_in_plate=tcp_in_plate, v_plate=v)
        rows.append([F.translational()[2], *F.rotational(), state[6], state[8] - h])
    rows = np.array(rows)
    assert rows[0, 5] < -LANDING and rows[-1, 5] > LANDING  # through the whole landing
    k_max = max(k_hang, 5e3)
    slope = k_max + 0.3 * 0.1 * np.sqrt(0.576 / min(k_hang, 5e3)) * 5e3 / LANDING
    assert _largest_steps(rows[:, 0]) < slope * step
    assert _largest_steps(rows[:, 4]) < 5e3 / LANDING * step
    # The torque: the force's moment (|r| < 0.3 m) and the tilt spring k·ℓ² on the angle
    # to the unloaded normal (< H/D = 0.2 rad), whose k changes by k_table over LANDING.
    tilt = 0.1155 ** 2 * 0.2 * 5e3 / LANDING
    assert _largest_steps(rows[:, 1:4]) < (0.3 * slope + tilt) * step
    assert rows[0, 4] == pytest.approx(k_hang) and rows[-1, 4] == pytest.approx(5e3)


def test_pressed_sheet_force_is_continuous_as_the_corner_leaves_the_table(plant):
    """Pressed 3 mm at the plate centre, the force just after the lift starts (1 µm) is the
    table's: lifting the corner does not step it (main's added k_hanging·u = 1.2 N at once)."""
    config = PlateSupportConfig(keyframes=[SupportKeyframe(time=0.0, lift=0.0),
                                           SupportKeyframe(time=1.0, lift=0.1)])
    support = _support(plant, config)
    X = plate_rest_pose(plant) @ RigidTransform([0, 0, -0.003])
    F0, s0 = _evaluate(plant, support, X, t=0.0)
    F1, s1 = _evaluate(plant, support, X, t=1e-5)
    assert s1[7] == pytest.approx(1e-6) and s0[7] == 0.0
    assert abs(F1.translational()[2] - F0.translational()[2]) < 5e3 * 1e-6 * 2
    assert s1[6] == pytest.approx(s0[6])
