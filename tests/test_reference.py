"""Tests of drake_polish.systems.reference.ReferencePath (Level 2's reference p_ref)."""

import dataclasses
import math

import numpy as np
import pytest

from drake_polish.errors import ConfigError
from drake_polish.systems.reference import LeadInConfig, ReferencePath, ReferencePathConfig

START = np.array([0.6, 0.1, 0.2, 3.1, 0.05, -0.3])
T_ENGAGE = 0.4


def make(**changes):
    config = dataclasses.replace(ReferencePathConfig(), **changes)  # R 0.08 m, 10 s, lead-in 2 s
    system = ReferencePath(config, START, period=0.02)
    context = system.CreateDefaultContext()
    system.GetInputPort("engaged").FixValue(context, [0.0])
    return system, context


def set_engaged(system, context, engaged):
    system.GetInputPort("engaged").FixValue(context, [float(engaged)])


def step(system, context):
    xd = system.EvalUniquePeriodicDiscreteUpdate(context).get_vector().CopyToVector()
    context.SetDiscreteState(xd)
    return xd


def pose_ref(system, context, t=None):
    if t is not None:
        context.SetTime(t)
    return system.GetOutputPort("pose_ref").Eval(context).copy()


def engage(system, context, t=T_ENGAGE):
    """Engaged seen at the tick at t: the path clock starts there."""
    context.SetTime(t)
    set_engaged(system, context, 1)
    step(system, context)


def test_before_engagement_the_reference_is_the_start_pose():
    """Until Level 1 engages, p_ref is the start pose, whatever the time and the updates."""
    system, context = make()
    for t in (0.0, 0.02, 1.3):
        context.SetTime(t)
        step(system, context)
        np.testing.assert_array_equal(pose_ref(system, context), START)


def test_the_path_starts_at_the_start_pose_when_engaged():
    """At the engagement tick (tau = 0) p_ref is still the start pose (the circle's centre)."""
    system, context = make()
    context.SetTime(T_ENGAGE)
    set_engaged(system, context, 1)
    np.testing.assert_allclose(pose_ref(system, context), START, atol=1e-15)
    x = step(system, context)
    assert x[0] == T_ENGAGE
    np.testing.assert_allclose(pose_ref(system, context), START, atol=1e-15)


@pytest.mark.parametrize("tau, dxy", [
    # r = R·s²(3 - 2s), s = tau / 2 s; θ = 2π tau / 10 s
    (0.5, [0.0125 * math.cos(0.1 * math.pi), 0.0125 * math.sin(0.1 * math.pi)]),
    (1.0, [0.04 * 0.8090169943749475, 0.04 * 0.5877852522924731]),
    (1.5, [0.0675 * math.cos(0.3 * math.pi), 0.0675 * math.sin(0.3 * math.pi)]),
])
def test_lead_in_spirals_out_with_a_smoothstep_radius(tau, dxy):
    """During the lead-in the radius grows as R·s²(3 - 2s) while the angle turns at 2π/period."""
    system, context = make()
    engage(system, context)
    p = pose_ref(system, context, T_ENGAGE + tau)
    np.testing.assert_allclose(p[:2] - START[:2], dxy, atol=1e-12)
    np.testing.assert_array_equal(p[2:], START[2:])


@pytest.mark.parametrize("tau, xy", [(2.5, [0.6, 0.18]), (5.0, [0.52, 0.1]), (7.5, [0.6, 0.02]),
                                     (10.0, [0.68, 0.1]), (12.5, [0.6, 0.18])])
def test_after_the_lead_in_the_path_is_the_circle(tau, xy):
    """After the lead-in, p_ref runs on the circle of radius 0.08 m, one turn per 10 s."""
    system, context = make()
    engage(system, context)
    p = pose_ref(system, context, T_ENGAGE + tau)
    np.testing.assert_allclose(p[:2], xy, atol=1e-12)
    np.testing.assert_array_equal(p[2:], START[2:])


def test_radius_and_period_are_configurable():
    """With R = 0.05 m, 4 s per turn, no lead-in: at tau = 1 s p_ref = centre + [0, 0.05]."""
    system, context = make(radius=0.05, period=4.0, lead_in=LeadInConfig(time=0.0))
    engage(system, context)
    np.testing.assert_allclose(pose_ref(system, context, T_ENGAGE + 1.0)[:2], [0.6, 0.15],
                               atol=1e-12)
    np.testing.assert_allclose(pose_ref(system, context, T_ENGAGE + 3.0)[:2], [0.6, 0.05],
                               atol=1e-12)


def test_clockwise_runs_the_other_way():
    """Clockwise, a quarter turn after the lead-in start is at centre - [0, R]."""
    system, context = make(clockwise=True)
    engage(system, context)
    np.testing.assert_allclose(pose_ref(system, context, T_ENGAGE + 2.5)[:2], [0.6, 0.02],
                               atol=1e-12)


def test_engagement_time_latches():
    """Once latched, later ticks keep the first engagement time, engaged or not."""
    system, context = make()
    engage(system, context)
    for t, engaged in ((0.42, 1), (0.44, 0), (0.46, 1)):
        context.SetTime(t)
        set_engaged(system, context, engaged)
        assert step(system, context)[0] == T_ENGAGE
    set_engaged(system, context, 0)
    np.testing.assert_allclose(pose_ref(system, context, T_ENGAGE + 2.5)[:2], [0.6, 0.18],
                               atol=1e-12)


def test_point_shape_blends_to_the_configured_point_then_holds_it():
    """The "point" shape: the start pose before engagement, a smoothstep blend from the
    start to the configured x, y over the 2 s lead-in (halfway at 1 s), then the point."""
    system, context = make(shape="point", center=[0.5, 0.0])
    np.testing.assert_array_equal(pose_ref(system, context, 0.1), START)
    engage(system, context)
    np.testing.assert_allclose(pose_ref(system, context, T_ENGAGE), START, atol=1e-12)
    halfway = (START[:2] + np.array([0.5, 0.0])) / 2
    np.testing.assert_allclose(pose_ref(system, context, T_ENGAGE + 1.0)[:2], halfway,
                               atol=1e-12)
    for tau in (2.0, 7.3):
        p = pose_ref(system, context, T_ENGAGE + tau)
        np.testing.assert_allclose(p, [0.5, 0.0, *START[2:]], atol=1e-12)


def test_point_shape_without_centre_stays_at_the_start():
    """The "point" shape with no centre holds the start x, y."""
    system, context = make(shape="point")
    engage(system, context)
    np.testing.assert_array_equal(pose_ref(system, context, T_ENGAGE + 3.0), START)


def test_configured_centre_is_the_circle_centre():
    """With a configured centre, the circle runs around it after the lead-in."""
    system, context = make(center=[0.55, 0.05])
    engage(system, context)
    np.testing.assert_allclose(pose_ref(system, context, T_ENGAGE + 5.0)[:2], [0.47, 0.05],
                               atol=1e-12)


@pytest.mark.parametrize("changes", [dict(shape="square"), dict(center=[0.1]),
                                     dict(radius=0.0), dict(period=-1.0),
                                     dict(lead_in=LeadInConfig(time=-0.5)),
                                     dict(lead_in=LeadInConfig(kind="inside"))])
def test_invalid_config_raises(changes):
    """An invalid configuration raises ValueError when the system is built."""
    with pytest.raises(ValueError):
        ReferencePath(dataclasses.replace(ReferencePathConfig(), **changes), START)


@pytest.mark.parametrize("changes, key", [
    (dict(lead_in=LeadInConfig(kind="around")), "lead_in.kind"),
    (dict(lead_in=LeadInConfig(time=math.nan)), "lead_in.time"),
    (dict(shape="raster", overhang=-0.01), "overhang"),
    (dict(shape="raster", overhang=math.inf), "overhang")])
def test_a_bad_lead_in_or_overhang_names_its_key(changes, key):
    """The lead-in's kind and time, and a planned path's overhang, are refused by name."""
    with pytest.raises(ConfigError) as error:
        dataclasses.replace(ReferencePathConfig(), **changes).validate()
    assert error.value.key == key


@pytest.mark.parametrize("shape, cross, refused", [
    ("spiral", True, "not a spiral's"), ("circle", True, "not a circle's"),
    ("raster", 1, "must be true or false"), ("raster", True, None),
    ("spiral", False, None)])
def test_cross_is_a_rasters_and_a_yes_or_no(shape, cross, refused):
    """reference.cross crosses a raster's passes: on any other shape, or as anything but
    true or false, it is refused in one line naming the key."""
    config = ReferencePathConfig(shape=shape, cross=cross)
    if refused is None:
        assert config.validate().cross is cross
        return
    with pytest.raises(ConfigError, match=refused) as error:
        config.validate()
    assert error.value.key == "cross" and "\n" not in str(error.value)


def test_the_lead_in_defaults_to_outside_for_every_shape():
    """Outside is the default (a circle ignores the kind: it blends from its start)."""
    assert ReferencePathConfig().lead_in == LeadInConfig(kind="outside", time=2.0)
    assert ReferencePathConfig(shape="raster").validate().lead_in.kind == "outside"
    ReferencePathConfig(lead_in=LeadInConfig(kind="center")).validate()


def _profiled(force=None, feed=None):
    """A raster's reference along a straight 0.2 m path with a planned profile."""
    from drake_polish.systems.reference import ReferenceTrajectory
    s = np.array([0.0, 0.2])
    trajectory = ReferenceTrajectory(s, np.array([[0.6, 0.1], [0.8, 0.1]]), 0.02, 2.0,
                                     profile_s=np.array([0.0, 0.1, 0.2]),
                                     force=None if force is None else np.asarray(force, float),
                                     feed=None if feed is None else np.asarray(feed, float))
    config = dataclasses.replace(ReferencePathConfig(), shape="raster")
    system = ReferencePath(config, START, period=0.02, trajectory=trajectory)
    context = system.CreateDefaultContext()
    system.GetInputPort("engaged").FixValue(context, [0.0])
    return system, context, trajectory


def test_a_planned_press_is_an_output_only_where_one_is_planned():
    system, _, _ = _profiled()
    assert not system.HasOutputPort("fz_ref")
    system, context, trajectory = _profiled(force=[15.0, 25.0, 15.0])
    fz = system.GetOutputPort("fz_ref")
    context.SetTime(0.1)
    assert fz.Eval(context)[0] == pytest.approx(-15.0)  # before engagement: the first
    engage(system, context, 0.2)
    tau = 4.0  # past the ramp, s about 0.06 m: the press rising toward its peak
    context.SetTime(0.2 + tau)
    s = trajectory.profile.arc_length(tau)
    expected = np.interp(s, [0.0, 0.1, 0.2], [15.0, 25.0, 15.0])
    value, rate = fz.Eval(context)
    assert value == pytest.approx(-expected)
    # Its rate: the backward difference over a period, in the sensor's sign.
    assert rate == pytest.approx(-(expected - trajectory.press_at(tau - 0.02)) / 0.02)
    assert rate < 0  # the press rises here: Fz,ref falls


def test_a_planned_feed_retimes_the_path_and_keeps_its_length():
    _, _, plain = _profiled()
    _, _, slow = _profiled(feed=[0.02, 0.01, 0.02])
    assert slow.profile.arc_length(1e6) == pytest.approx(0.2)
    assert slow.profile.arc_length(8.0) < plain.profile.arc_length(8.0)


def test_the_path_end_time_is_the_engagement_plus_the_paths_clock():
    """path_end_time: NaN before engagement (and on a circle); after it, when the reference
    stops at the path's end, where it then stays."""
    system, context, trajectory = _profiled()
    assert math.isnan(system.path_end_time(context))
    engage(system, context, 0.3)
    t_end = system.path_end_time(context)
    assert t_end == pytest.approx(0.3 + trajectory.profile.duration)
    assert np.allclose(pose_ref(system, context, t_end)[:2], [0.8, 0.1])
    assert np.allclose(pose_ref(system, context, t_end + 5.0)[:2], [0.8, 0.1])
    assert not np.allclose(pose_ref(system, context, t_end - 1.0)[:2], [0.8, 0.1])
    circle, circle_context = make()
    engage(circle, circle_context)
    assert math.isnan(circle.path_end_time(circle_context))


@pytest.mark.parametrize("shape, hold, refused", [
    ("raster", 0.0, None), ("spiral", 1.5, None), ("raster", None, None),
    ("circle", 1.0, "has no end"), ("point", 0.0, "has no end"),
    ("raster", -0.1, ">= 0 s"), ("raster", math.inf, ">= 0 s"), ("raster", True, ">= 0 s"),
    ("raster", "1", ">= 0 s")])
def test_hold_at_end_is_a_planned_paths_and_a_time(shape, hold, refused):
    """reference.hold_at_end ends a planned path's run: on a circle or a point, or as
    anything but a finite time >= 0, it is refused in one line naming the key."""
    config = ReferencePathConfig(shape=shape, hold_at_end=hold)
    if refused is None:
        assert config.validate().hold_at_end == hold
        return
    with pytest.raises(ConfigError, match=refused) as error:
        config.validate()
    assert error.value.key == "hold_at_end" and "\n" not in str(error.value)
