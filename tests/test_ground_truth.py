"""GroundTruth alone: the tool against the flat plate and against a curved part."""

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant

from drake_polish.part import PartConfig
from drake_polish.station import StationConfig, load_station_cell
from drake_polish.systems.ground_truth import GroundTruth, GroundTruthView


def _truth(station, p_P, R_PT, force_T=(0.0, 0.0, -10.0)):
    """The truth with the part at the origin and the TCP at p_P, turned R_PT, in it."""
    plant = MultibodyPlant(0.002)
    load_station_cell(plant, station)
    plant.Finalize()
    tcp = plant.GetFrameByName("tcp")
    system = GroundTruth(plant, tcp, plant.GetBodyByName("plate"), station.surface())
    context = system.CreateDefaultContext()
    poses = [RigidTransform() for _ in range(plant.num_bodies())]
    X_PT = RigidTransform(R_PT, p_P)
    poses[tcp.body().index()] = X_PT @ tcp.GetFixedPoseInBodyFrame().inverse()
    system.GetInputPort("body_poses").FixValue(context, poses)
    system.GetInputPort("wrench_true").FixValue(context, np.concatenate([force_T, np.zeros(3)]))
    return GroundTruthView(system.GetOutputPort("truth").Eval(context))


# The tool's z points into the part: perpendicular to the flat plate it is -z_P.
DOWN = RotationMatrix.MakeXRotation(math.pi)


def test_on_the_flat_plate_tilt_is_against_the_plate_normal():
    truth = _truth(StationConfig(), [0.05, 0.02, 0.001], DOWN)
    assert truth.tilt_deg == pytest.approx(0.0, abs=1e-9)
    assert truth.tcp_in_plate_z == pytest.approx(0.001)
    # The plate pushes the tool out along its normal: the press, signed along -n, is -10 N.
    assert truth.contact_normal_force == pytest.approx(-10.0) and truth.contact == 1.0


def test_on_a_curved_part_tilt_and_height_use_the_local_normal():
    station = StationConfig(part=PartConfig(shape="cylinder", radius=0.5))
    surface = station.surface()
    y = 0.1
    n = np.array(surface.normal(0.0, y))
    angle = math.acos(n[2])  # 11.5 deg about the part's x
    foot = np.array([0.0, y, surface.height(0.0, y)])
    # Perpendicular to the surface there, 1 mm above it: 1 mm high, and tilted only by the
    # normal's turn over the 0.2 mm the TCP's (x, y) moved (1 mm·sin 11.5°;
    # dθ/dy = 1/(R cos θ)).
    perpendicular = RotationMatrix.MakeXRotation(-angle) @ DOWN
    truth = _truth(station, foot + 0.001 * n, perpendicular)
    assert truth.tilt_deg == pytest.approx(math.degrees(0.001 * n[1] / (0.5 * n[2])), rel=1e-3)
    assert truth.tcp_in_plate_z == pytest.approx(0.001, rel=1e-3)
    assert truth.contact_normal_force == pytest.approx(-10.0, rel=1e-6)
    # Straight down (perpendicular to the part frame's plane): tilted by the slope.
    truth = _truth(station, foot, DOWN)
    assert truth.tilt_deg == pytest.approx(math.degrees(angle), abs=1e-6)
    assert truth.tcp_in_plate_z == pytest.approx(0.0, abs=1e-12)
