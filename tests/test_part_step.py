"""drake_polish.part.cad: a STEP solid read by gmsh's OpenCASCADE reader, in the file's own
unit, placed by station.part.scale and pose as a mesh is, its worked faces the ones facing
the tool or the ones named."""

import math
import subprocess
import sys

import numpy as np
import pytest

from drake_polish.part import PartConfig, part_surface
from drake_polish.part.cad import read_step, step_faces, step_length_unit
from drake_polish.part.config import PartPoseConfig

HALF = 0.2
CORNER = (1000.0, 500.0, 250.0)   # mm, the CAD frame's
SIDE, APEX, RADIUS = 360.0, 80.0, 600.0  # mm


def cylinder_block(path, radius=RADIUS, axis="x"):
    """A STEP block SIDE x SIDE mm whose top is a cylinder of `radius` (mm) along x (or
    y), its apex APEX above the corner CORNER: written by the kernel itself."""
    import gmsh
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        # OpenCASCADE's unit is process-wide, and a read in metres may have set it.
        gmsh.option.setString("Geometry.OCCTargetUnit", "MM")
        occ = gmsh.model.occ
        x0, y0, z0 = CORNER
        block = occ.addBox(x0, y0, z0, SIDE, SIDE, APEX + 10)
        z_axis = z0 + APEX - radius
        if axis == "x":
            cylinder = occ.addCylinder(x0 - 10, y0 + SIDE / 2, z_axis, SIDE + 20, 0, 0, radius)
        else:
            cylinder = occ.addCylinder(x0 + SIDE / 2, y0 - 10, z_axis, 0, SIDE + 20, 0, radius)
        occ.intersect([(3, block)], [(3, cylinder)])
        occ.synchronize()
        gmsh.write(str(path))
    finally:
        gmsh.finalize()
    return path


def apex_at_origin(path, **changes) -> PartConfig:
    """The block's part in metres, its apex at the part frame's origin."""
    x0, y0, z0 = CORNER
    pose = PartPoseConfig(xyz=[-(x0 + SIDE / 2) / 1e3, -(y0 + SIDE / 2) / 1e3, -(z0 + APEX) / 1e3])
    return PartConfig(shape="mesh", file=str(path), scale=0.001, pose=pose, **changes)


def cylinder_height(x, y, radius=RADIUS / 1e3):
    return -(radius - np.sqrt(radius ** 2 - y ** 2))


def test_a_step_block_with_a_cylindrical_top_becomes_that_surface(tmp_path):
    """In millimetres and off the origin, placed by scale and pose: the worked faces are the
    top's (OpenCASCADE splits the cylinder in two at its seam), and the simulated surface
    is the cylinder within the tolerance, its normals the cylinder's."""
    step = cylinder_block(tmp_path / "block.step")
    config = apex_at_origin(step).validate(HALF)
    surface = part_surface(config, HALF)
    report = surface.report
    kinds = {f.number: f.kind for f in step_faces(step)}
    assert sorted(kinds[n] for n in report.faces) == ["Cylinder", "Cylinder"]
    assert report.source == "resampled" and report.deviation <= config.tolerance
    assert report.smallest_radius == pytest.approx(0.6, rel=0.03)
    assert report.spacing <= 0.6 / 25 + 1e-9 and report.chord_error < 1e-5
    assert surface.bounds == pytest.approx((-0.18, 0.18, -0.18, 0.18), abs=1e-6)
    rng = np.random.default_rng(7)
    points = rng.uniform(-0.175, 0.175, (1500, 2))
    heights = np.array([surface.height(x, y) for x, y in points])
    assert np.abs(heights - cylinder_height(points[:, 0], points[:, 1])).max() <= \
        config.tolerance + 1e-6
    for x, y in [(0.0, 0.0), (0.1, 0.12), (-0.15, -0.17)]:
        n = surface.normal(x, y)
        assert math.degrees(math.acos(n[2])) == pytest.approx(
            math.degrees(math.asin(abs(y) / 0.6)), abs=0.3)


def test_scale_and_pose_place_a_step_as_they_place_a_mesh(tmp_path):
    """The same block with its axis along the CAD frame's y, turned by yaw 90°: the surface
    is the one along x."""
    step = cylinder_block(tmp_path / "block_y.step", axis="y")
    x0, y0, z0 = CORNER
    c = np.array([x0 + SIDE / 2, y0 + SIDE / 2, z0 + APEX]) / 1e3
    # p_P = R_z(90°)·(0.001·p_F) + xyz, the apex to the origin: xyz = -R·c.
    xyz = [c[1], -c[0], -c[2]]
    config = PartConfig(shape="mesh", file=str(step), scale=0.001,
                        pose=PartPoseConfig(xyz=xyz, rpy_deg=[0.0, 0.0, 90.0])).validate(HALF)
    surface = part_surface(config, HALF)
    for x, y in [(0.0, 0.0), (0.12, 0.1), (-0.1, -0.16)]:
        assert surface.height(x, y) == pytest.approx(cylinder_height(x, y), abs=1e-4)


def test_named_faces_are_worked_and_a_face_not_in_the_file_is_refused(tmp_path):
    step = cylinder_block(tmp_path / "block.step")
    faces = step_faces(step)
    tops = [f.number for f in faces if f.kind == "Cylinder"]
    bottom = [f.number for f in faces if f.normal[2] < -0.99]
    one = part_surface(apex_at_origin(step, faces=tops[:1]).validate(HALF), HALF)
    assert one.report.faces == tops[:1]
    assert one.bounds[3] - one.bounds[2] == pytest.approx(0.18, abs=1e-3)  # half the top
    from drake_polish.part.user import simulated_surface
    with pytest.raises(ValueError, match=rf"face {bottom[0]} faces away from the tool"):
        simulated_surface(apex_at_origin(step, faces=bottom).validate(HALF), HALF)
    with pytest.raises(ValueError, match=r"has no face 99 \(its faces are 1-7"):
        simulated_surface(apex_at_origin(step, faces=[99]).validate(HALF), HALF)


def test_the_files_own_unit_is_what_scale_converts(tmp_path):
    """The kernel's writer declares millimetres; declared metres, the same numbers are read
    as metres by OpenCASCADE, and handed on in the file's unit again: the same points."""
    step = cylinder_block(tmp_path / "block.step")
    assert step_length_unit(step) == 1e-3
    in_metres = tmp_path / "block_m.step"
    in_metres.write_text(step.read_text().replace("SI_UNIT(.MILLI.,.METRE.)",
                                                  "SI_UNIT($,.METRE.)"))
    assert step_length_unit(in_metres) == 1.0
    mm = read_step(step, [], 5.0)
    m = read_step(in_metres, [], 5.0)
    assert mm.vertices.min(axis=0) == pytest.approx(m.vertices.min(axis=0), rel=1e-9)
    assert mm.vertices.max(axis=0) == pytest.approx([1360.0, 860.0, 330.0], rel=1e-6)


def test_a_step_in_millimetres_left_at_scale_1_is_refused_naming_the_unit(tmp_path):
    step = cylinder_block(tmp_path / "block.step")
    config = apex_at_origin(step)
    config.scale = 1.0
    from drake_polish.part.user import simulated_surface
    with pytest.raises(ValueError, match=r"footprint at that scale \(set station.part.scale "
                                         r".* declares its unit 0.001 m"):
        simulated_surface(config.validate(HALF), HALF)


def test_the_shipped_step_part_lists_its_faces():
    from drake_polish.model_paths import models_dir
    path = models_dir() / "parts" / "cylinder_panel_mm.step"
    listing = subprocess.run([sys.executable, "-m", "drake_polish.part.cad", str(path)],
                             capture_output=True, text=True, check=True).stdout
    assert "7 faces; length unit 0.001 m" in listing
    assert listing.count("Cylinder") == 2 and listing.count("Plane") == 5
