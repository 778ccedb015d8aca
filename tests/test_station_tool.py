"""station_tool: the tool's pad. The rigid face by default (the model's own properties, left
as they are); with a modulus, a compliant pad of that modulus, dissipation and friction; bad
values refused; in closed loop the pad sinks deeper than the rigid face and keeps contact."""

import math

import pytest

from drake_polish.errors import ConfigError
from drake_polish.station import MakePolishingStation
from drake_polish.station_config import StationConfig
from drake_polish.station_tool import PAD_HALF_DEPTH, ToolConfig, pad_press, pad_sink


def _tool_properties(config: StationConfig):
    station = MakePolishingStation(config)
    plant = station.GetSubsystemByName("plant")
    inspector = station.GetSubsystemByName("scene_graph").model_inspector()
    geometries = plant.GetCollisionGeometriesForBody(plant.GetBodyByName("tool"))
    assert len(geometries) == 1
    return inspector.GetProximityProperties(geometries[0])


def test_the_face_stays_rigid_without_a_modulus_and_becomes_a_pad_with_one():
    rigid = _tool_properties(StationConfig())
    assert not rigid.HasProperty("hydroelastic", "hydroelastic_modulus")  # rigid: none
    config = StationConfig()
    config.tool = ToolConfig(pad_modulus=4.0e4, pad_dissipation=15.0)
    pad = _tool_properties(config)
    assert pad.GetProperty("hydroelastic", "hydroelastic_modulus") == 4.0e4
    assert pad.GetProperty("material", "hunt_crossley_dissipation") == 15.0
    # The model's friction kept (models/end_effector/polishing_tool.sdf: 0.3 and 0.25).
    friction = pad.GetProperty("material", "coulomb_friction")
    assert (friction.static_friction(), friction.dynamic_friction()) == (0.3, 0.25)
    rigid_friction = rigid.GetProperty("material", "coulomb_friction")
    assert (rigid_friction.static_friction(), rigid_friction.dynamic_friction()) == (0.3, 0.25)


@pytest.mark.parametrize("key, value", [
    ("pad_modulus", 0.0), ("pad_modulus", -1.0), ("pad_modulus", math.inf),
    ("pad_modulus", True), ("pad_dissipation", -1.0), ("pad_dissipation", math.nan)])
def test_bad_pad_values_are_refused_naming_the_key(key, value):
    config = StationConfig()
    setattr(config.tool, key, value)
    with pytest.raises(ConfigError, match=f"tool.{key}"):
        config.validate()


def test_a_pad_under_point_contact_is_refused():
    config = StationConfig()
    config.tool.pad_modulus = 4.0e4
    config.plant.contact_model = "point"
    with pytest.raises(ConfigError, match="tool.pad_modulus.*hydroelastic"):
        config.validate()


def _drake_pad_press(modulus, sink):
    """The press Drake's own contact surface gives: a compliant 43 x 43 x 10 mm box sunk
    `sink` into a rigid half-space, its pressure integrated over the surface."""
    import numpy as np
    from pydrake.geometry import (AddCompliantHydroelasticProperties,
                                  AddRigidHydroelasticProperties, Box, FramePoseVector,
                                  GeometryFrame, GeometryInstance, HalfSpace,
                                  HydroelasticContactRepresentation, ProximityProperties,
                                  SceneGraph)
    from pydrake.math import RigidTransform
    scene_graph = SceneGraph()
    source = scene_graph.RegisterSource("pad")
    frame = scene_graph.RegisterFrame(source, GeometryFrame("pad"))
    pad = scene_graph.RegisterGeometry(source, frame, GeometryInstance(
        RigidTransform(), Box(0.043, 0.043, 0.010), "pad"))
    properties = ProximityProperties()
    AddCompliantHydroelasticProperties(0.005, modulus, properties)
    scene_graph.AssignRole(source, pad, properties)
    floor = scene_graph.RegisterAnchoredGeometry(source, GeometryInstance(
        RigidTransform(), HalfSpace(), "floor"))
    properties = ProximityProperties()
    AddRigidHydroelasticProperties(0.01, properties)
    scene_graph.AssignRole(source, floor, properties)
    context = scene_graph.CreateDefaultContext()
    poses = FramePoseVector()
    poses.set_value(frame, RigidTransform([0.0, 0.0, PAD_HALF_DEPTH - sink]))
    scene_graph.get_source_pose_port(source).FixValue(context, poses)
    query = scene_graph.get_query_output_port().Eval(context)
    press = 0.0
    for surface in query.ComputeContactSurfaces(HydroelasticContactRepresentation.kTriangle):
        mesh, field = surface.tri_mesh_W(), surface.tri_e_MN()
        for i in range(mesh.num_triangles()):
            press += mesh.area(i) * field.Evaluate(i, np.full(3, 1.0 / 3.0))
    return press


@pytest.mark.parametrize("sink", [0.001, 0.0025, 0.004, 0.005])
def test_what_the_pad_carries_is_drakes_own_field_integrated(sink):
    # The rim carries less (the field falls to 0 at the sides): sunk through, 0.785 E·A.
    assert pad_press(2.0e4, sink) == pytest.approx(_drake_pad_press(2.0e4, sink), rel=0.01)
    assert pad_press(2.0e4, PAD_HALF_DEPTH) == pytest.approx(0.7855 * 2.0e4 * 0.043 ** 2,
                                                             rel=1e-3)


def test_the_pad_sink_inverts_the_press_and_is_infinite_past_what_it_carries():
    for press in (1.0, 15.0, 28.0):
        assert pad_press(2.0e4, pad_sink(2.0e4, press)) == pytest.approx(press, rel=1e-9)
    assert pad_sink(2.0e4, 29.1) == math.inf


def test_the_stiffness_report_puts_the_pad_in_series_with_the_part():
    from drake_polish.cell import contact_stiffness
    from drake_polish.station import tool_stiffness_report
    rigid = tool_stiffness_report(StationConfig())["contact_N_per_m"]
    config = StationConfig()
    config.tool.pad_modulus = 4.0e4
    padded = tool_stiffness_report(config)["contact_N_per_m"]
    pad = 4.0e4 * 0.043 ** 2 / 0.005
    assert rigid == pytest.approx(contact_stiffness())
    assert padded == pytest.approx(1.0 / (1.0 / rigid + 1.0 / pad))


@pytest.mark.slow
def test_in_closed_loop_the_pad_sinks_deeper_than_the_rigid_face_and_keeps_contact():
    from drake_polish.runs.run import polishing_metrics, simulate_polishing
    from drake_polish.scenario import load_polishing_scenario
    from drake_polish.model_paths import scenarios_dir
    depths = {}
    for modulus in (None, 4.0e4):
        scenario = load_polishing_scenario(scenarios_dir() / "comparison_asg.yaml")
        scenario.station.tool = ToolConfig(pad_modulus=modulus)
        result = simulate_polishing(scenario, 6.0, progress_stream=None)
        metrics = polishing_metrics(scenario, result, "pad", duration=6.0)
        assert result.error is None and metrics["contact_losses"] == 0
        assert metrics["force_rms_error_N"] < 1.0
        depths[modulus] = metrics["tcp_penetration_max_mm"]
    # 5 mm · p / E: about 1 mm at 15 N on the pad, against the plate's own 0.15-0.7 mm.
    assert depths[4.0e4] > depths[None] + 0.3
