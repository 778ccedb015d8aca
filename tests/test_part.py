"""drake_polish.part: the curved parts' surfaces, their generated meshes and models."""

import math

import numpy as np
import pytest
from pydrake.geometry import (AddRigidHydroelasticProperties, Box,
                              HydroelasticContactRepresentation, ProximityProperties)
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.systems.framework import DiagramBuilder

from drake_polish.model_paths import ConfigureParser

from drake_polish.part import (AnalyticSurface, MeshSurface, PartConfig, grid_surface,
                               part_model_file, part_surface, read_obj, read_vtk, rest_height,
                               shell_tetrahedra, tetrahedra_volumes, top_surface, write_vtk)
from drake_polish.cell import TOOL_FACE_SIDE, contact_stiffness

HALF = 0.2
SHAPES = [PartConfig(shape="cylinder", radius=0.5), PartConfig(shape="cylinder", radius=0.3,
                                                               axis="y", convex=False),
          PartConfig(shape="sphere", radius=1.0), PartConfig(shape="saddle", radius=0.6,
                                                              radius_y=0.8)]


@pytest.mark.parametrize("config", SHAPES, ids=lambda c: f"{c.shape}-{c.radius}")
def test_surface_normal_is_the_gradient_normal_and_the_apex_is_the_origin(config):
    s = AnalyticSurface(config.validate(HALF), HALF)
    assert s.height(0, 0) == 0 and s.normal(0, 0) == pytest.approx((0, 0, 1))
    h = 1e-6
    for x, y in [(0.05, -0.03), (-0.15, 0.18), (0.19, 0.19)]:
        fx = (s.height(x + h, y) - s.height(x - h, y)) / (2 * h)
        fy = (s.height(x, y + h) - s.height(x, y - h)) / (2 * h)
        n = np.array([-fx, -fy, 1.0]) / math.sqrt(1 + fx * fx + fy * fy)
        np.testing.assert_allclose(s.normal(x, y), n, atol=1e-7)


def test_cylinder_height_is_the_circle_and_falls_away_when_convex():
    s = AnalyticSurface(PartConfig(shape="cylinder", radius=0.5), HALF)
    assert s.height(0.17, 0.1) == pytest.approx(-(0.5 - math.sqrt(0.25 - 0.01)))
    assert s.height(0.17, 0.0) == 0.0  # along the axis it is straight
    # The normal at y turns by asin(y/R) about the axis.
    assert math.degrees(math.acos(s.normal(0, 0.08)[2])) == pytest.approx(9.21, abs=0.01)


def test_the_shell_is_a_conforming_positive_mesh_with_an_interior_layer():
    s = AnalyticSurface(PartConfig(shape="sphere", radius=0.5), HALF)
    vertices, triangles = grid_surface(s, 0.05)
    normals = np.array([s.normal(x, y) for x, y, _ in vertices])
    points, tets, inverted = shell_tetrahedra(vertices, triangles, normals, 0.02)
    assert inverted == 0 and np.all(tetrahedra_volumes(points, tets) > 0)
    # Volume: a shell of depth d under a sphere's surface of area A holds A·d·(1 - d/R + ...).
    area = sum(0.5 * np.linalg.norm(np.cross(vertices[b] - vertices[a], vertices[c] - vertices[a]))
               for a, b, c in triangles)
    volume = tetrahedra_volumes(points, tets).sum()
    assert volume == pytest.approx(area * 0.02 * (1 - 0.02 / 0.5), rel=0.005)
    # Conforming: every face is shared by two tetrahedra or lies on the boundary, and the
    # boundary is the top, the bottom (a triangle each) and the side walls (4 per edge).
    faces = {}
    for tet in tets:
        for drop in range(4):
            key = tuple(sorted(int(tet[k]) for k in range(4) if k != drop))
            faces[key] = faces.get(key, 0) + 1
    assert set(faces.values()) == {1, 2}
    boundary_edges = 4 * (int(round(0.4 / 0.05)))
    assert sum(1 for c in faces.values() if c == 1) == 2 * len(triangles) + 4 * boundary_edges
    # The middle layer lies half the depth below the top, along the normal.
    n = len(vertices)
    np.testing.assert_allclose(np.linalg.norm(points[n:2 * n] - vertices, axis=1), 0.01)


def test_vtk_round_trip_and_its_top_surface_is_the_working_surface(tmp_path):
    s = AnalyticSurface(PartConfig(shape="cylinder", radius=0.5), HALF)
    vertices, triangles = grid_surface(s, 0.04)
    normals = np.array([s.normal(x, y) for x, y, _ in vertices])
    points, tets, _ = shell_tetrahedra(vertices, triangles, normals, 0.02)
    write_vtk(tmp_path / "p.vtk", points, tets)
    points2, tets2 = read_vtk(tmp_path / "p.vtk")
    np.testing.assert_allclose(points2, points, atol=1e-9)
    np.testing.assert_array_equal(tets2, tets)
    top_v, top_t = top_surface(points2, tets2)
    assert len(top_t) == len(triangles)
    np.testing.assert_allclose(np.sort(top_v[:, 2]), np.sort(vertices[:, 2]), atol=1e-9)


def test_a_mesh_surface_interpolates_the_height_and_the_normal():
    analytic = AnalyticSurface(PartConfig(shape="sphere", radius=0.6), HALF)
    mesh = MeshSurface(*grid_surface(analytic, 0.01))
    for x, y in [(0.0, 0.0), (0.033, -0.071), (-0.18, 0.12)]:
        # The chord's sag over a 10 mm cell on R 0.6 m: < 0.05 mm.
        assert mesh.height(x, y) == pytest.approx(analytic.height(x, y), abs=5e-5)
        assert np.degrees(np.arccos(np.dot(mesh.normal(x, y), analytic.normal(x, y)))) < 0.2



def test_a_mesh_surfaces_lookup_finds_the_triangle_a_search_of_all_finds():
    """Along a seeded walk (the tool's: small steps, so the last triangle is mostly the
    next one's) and at scattered points, on and off the mesh: the height is the one
    interpolated in a triangle that contains the point, found by testing every triangle."""
    analytic = AnalyticSurface(PartConfig(shape="saddle", radius=0.6, radius_y=0.8), HALF)
    vertices, triangles = grid_surface(analytic, (0.03, 0.017))
    mesh = MeshSurface(vertices, triangles)
    a, b, c = (vertices[triangles[:, i]] for i in range(3))
    det = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1])

    def searched(x, y):
        w1 = ((x - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (y - a[:, 1])) / det
        w2 = ((b[:, 0] - a[:, 0]) * (y - a[:, 1]) - (x - a[:, 0]) * (b[:, 1] - a[:, 1])) / det
        w = np.stack([1 - w1 - w2, w1, w2], axis=1)
        t = int(np.argmax(w.min(axis=1)))
        return float(w[t] @ vertices[triangles[t], 2]), float(w[t].min())

    rng = np.random.default_rng(7)
    walk = np.cumsum(rng.normal(0.0, 0.002, (400, 2)), axis=0) + [0.05, -0.02]
    scattered = rng.uniform(-HALF, HALF, (200, 2))
    for x, y in np.vstack([walk, scattered]):
        expected, worst = searched(x, y)
        assert worst >= -1e-12  # inside the footprint
        assert mesh.height(x, y) == pytest.approx(expected, abs=1e-12)
    # Off the mesh: the nearest vertex's height.
    assert mesh.height(HALF + 0.05, 0.0) == pytest.approx(
        vertices[np.argmin(np.hypot(vertices[:, 0] - HALF - 0.05, vertices[:, 1])), 2])

@pytest.mark.parametrize("changes, words", [
    (dict(shape="cone"), "is not a part shape"),
    (dict(shape="cylinder", radius=0.2), "too small"),
    (dict(shape="sphere", radius=0.3), "too small"),
    (dict(shape="cylinder", axis="z"), "axis: 'z' must be x or y"),
    (dict(shape="cylinder", resolution=0.08), "resolution"),
    (dict(shape="cylinder", axial_resolution=0.0), "axial_resolution"),
    (dict(shape="cylinder", axial_resolution=0.5), "axial_resolution"),
    (dict(shape="mesh"), "file: shape mesh needs a file"),
    (dict(shape="mesh", file="part.dwg"), "must be a .vtk, .obj, .stl, .ply, .step or .stp"),
    (dict(shape="mesh", file="/nonexistent/part.obj"), "no such file"),
    (dict(shape="cylinder", resolution="fine"), "resolution: 'fine' must be a number"),
    (dict(shape="cylinder", resolution="file"), "keeps a mesh file's own triangles"),
    (dict(shape="mesh", file="part.step", resolution="file"), "a .step has none"),
    (dict(shape="cylinder", tolerance=0.0), "tolerance: 0.0 must be a finite number > 0"),
    (dict(shape="cylinder", faces=[1]), "faces: \\[1\\] names a .step file's faces"),
    (dict(shape="mesh", file="part.obj", faces=[2]), "a mesh file has none"),
    (dict(shape="mesh", file="part.step", faces=[0, 2]), "distinct face numbers >= 1"),
])
def test_a_part_that_cannot_be_made_is_refused(changes, words):
    with pytest.raises(ValueError, match=words):
        PartConfig(**changes).validate(HALF)


def _press_force(model_url, delta):
    """The normal force (N) of the hydroelastic pressure on the tool's rigid face (43x43 mm)
    pressed `delta` into the part at its apex: the contact surface's pressure integrated
    (SceneGraph's contact surfaces, triangles with a linear pressure each)."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(
        time_step=0.002, contact_model="hydroelastic"), builder)
    parser = ConfigureParser(Parser(plant))
    part = parser.AddModels(url=model_url)[0]
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("plate", part))
    tool = plant.AddRigidBody("tool", plant.AddModelInstance("tool"),
                              SpatialInertia(1.0, np.zeros(3), UnitInertia(1, 1, 1)))
    props = ProximityProperties()
    AddRigidHydroelasticProperties(props)
    plant.RegisterCollisionGeometry(tool, RigidTransform([0, 0, 0.005]),
                                    Box(TOOL_FACE_SIDE, TOOL_FACE_SIDE, 0.01), "face", props)
    plant.Finalize()  # the tool a free body (two anchored bodies never touch in Drake)
    plant.SetDefaultFloatingBaseBodyPose(tool, RigidTransform([0, 0, -delta]))
    context = builder.Build().CreateDefaultContext()
    query = scene_graph.get_query_output_port().Eval(
        scene_graph.GetMyContextFromRoot(context))
    force = 0.0
    for surface in query.ComputeContactSurfaces(HydroelasticContactRepresentation.kTriangle):
        mesh, pressure = surface.tri_mesh_W(), surface.tri_e_MN()
        for f in range(mesh.num_triangles()):
            v = [mesh.element(f).vertex(i) for i in range(3)]
            mean = sum(pressure.EvaluateAtVertex(i) for i in v) / 3.0
            force += mesh.area(f) * mean * abs(mesh.face_normal(f)[2])
    return force


def test_a_nearly_flat_generated_part_presses_like_the_flat_plate(tmp_path, monkeypatch):
    """The generated shell's pressure field rises as E·depth/(d/2), like the flat plate's
    compliant box: the same press gives the same force, E·A·δ/(d/2)."""
    monkeypatch.setenv("DRAKE_POLISH_CACHE", str(tmp_path))
    model = part_model_file(PartConfig(shape="cylinder", radius=1000.0), HALF)
    k = contact_stiffness()
    for delta in (2e-4, 5e-4):
        flat = _press_force("package://drake_polish/scene/plate.sdf", delta)
        generated = _press_force(model.resolve().as_uri(), delta)
        assert flat == pytest.approx(k * delta, rel=0.01)
        assert generated == pytest.approx(flat, rel=0.01)


def test_the_model_is_generated_once_into_the_cache_and_loads(tmp_path, monkeypatch):
    monkeypatch.setenv("DRAKE_POLISH_CACHE", str(tmp_path))
    config = PartConfig(shape="saddle", radius=0.6)
    sdf = part_model_file(config, HALF)
    stamp = sdf.stat().st_mtime_ns
    assert part_model_file(config, HALF) == sdf and sdf.stat().st_mtime_ns == stamp
    assert {p.name for p in sdf.parent.iterdir()} == {"part.sdf", "part.vtk", "part.obj"}
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.002), builder)
    Parser(plant).AddModels(str(sdf))
    plant.Finalize()
    body = plant.GetBodyByName("plate")
    # 3 mm polycarbonate over the saddle's area (a little more than the 0.16 m² footprint).
    assert 0.576 < body.default_mass() < 0.60
    assert rest_height(config, HALF) > 0.003


def test_a_users_obj_surface_becomes_a_shell(tmp_path, monkeypatch):
    monkeypatch.setenv("DRAKE_POLISH_CACHE", str(tmp_path / "cache"))
    analytic = AnalyticSurface(PartConfig(shape="cylinder", radius=0.8), HALF)
    vertices, triangles = grid_surface(analytic, 0.02)
    obj = tmp_path / "hood.obj"
    obj.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in vertices)
                   + "".join(f"f {a + 1} {c + 1} {b + 1}\n" for a, b, c in triangles))  # down
    config = PartConfig(shape="mesh", file=str(obj)).validate(HALF)
    surface = part_surface(config, HALF)
    assert surface.height(0.05, 0.1) == pytest.approx(analytic.height(0.05, 0.1), abs=1e-4)
    assert surface.normal(0.0, 0.0)[2] > 0.99  # faces turned up
    points, tets = read_vtk(part_model_file(config, HALF).parent / "part.vtk")
    assert np.all(tetrahedra_volumes(points, tets) > 0)
    v, t = read_obj(obj)
    assert len(t) == len(triangles)


@pytest.mark.parametrize("suffix", [".obj", ".vtk"])
@pytest.mark.slow
def test_a_scenario_with_a_users_mesh_file_engages_on_it(suffix, tmp_path):
    """A user's part beside the scenario file (named relative to it): a cylinder R 0.8 m as
    a surface .obj or a tetrahedral .vtk; the computed start, the approach and Level 1's
    engagement on it, the tool on the surface's own normal (4 s)."""
    from drake_polish.runs.run import run_polishing_scenario
    from drake_polish.scenario import load_polishing_scenario
    analytic = AnalyticSurface(PartConfig(shape="cylinder", radius=0.8), HALF)
    vertices, triangles = grid_surface(analytic, 0.012)
    if suffix == ".obj":
        (tmp_path / "hood.obj").write_text(
            "".join(f"v {x} {y} {z}\n" for x, y, z in vertices)
            + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in triangles))
    else:
        normals = np.array([analytic.normal(x, y) for x, y, _ in vertices])
        write_vtk(tmp_path / "hood.vtk", *shell_tetrahedra(vertices, triangles, normals, 0.02)[:2])
    scenario_file = tmp_path / "hood.yaml"
    scenario_file.write_text(f"name: hood\nstation:\n  part: {{shape: mesh, file: hood{suffix}}}\n"
                             f"  start: {{clearance: 0.01}}\n")
    scenario = load_polishing_scenario(scenario_file)
    assert scenario.station.part.file == str(tmp_path / f"hood{suffix}")
    metrics = run_polishing_scenario(scenario, tmp_path / "out", duration=4.0, recording=False,
                                     progress_stream=None)
    assert metrics["status"] == "completed", metrics["reason"]
    assert metrics["t_engaged"] is not None and metrics["contact_fraction"] == 1.0
    assert metrics["tilt_max_deg"] < 1.0


def test_the_default_grid_keeps_facets_within_radius_over_25():
    assert PartConfig(shape="cylinder", radius=0.3).grid_resolution() == pytest.approx(0.012)
    assert PartConfig(shape="cylinder", radius=0.5).grid_resolution() == pytest.approx(0.020)
    assert PartConfig(shape="saddle", radius=2.0, radius_y=0.4).grid_resolution() == \
        pytest.approx(0.016)
    assert PartConfig(shape="sphere", radius=5.0).grid_resolution() == 0.024  # the cap
    assert PartConfig(shape="sphere", radius=5.0, resolution=0.01).grid_resolution() == 0.01
    # "auto" is the rule, as None is.
    assert PartConfig(shape="cylinder", radius=0.5, resolution="auto").grid_resolution() == \
        pytest.approx(0.020)


def test_a_cylinders_grid_is_coarse_only_along_its_straight_axis():
    """Across the curvature the R/25 rule; along the axis AXIAL_RESOLUTION (never finer
    than across); the other shapes square."""
    from drake_polish.part.config import AXIAL_RESOLUTION
    assert PartConfig(shape="cylinder", radius=0.5).grid_spacing() == \
        pytest.approx((AXIAL_RESOLUTION, 0.020))
    assert PartConfig(shape="cylinder", radius=0.5, axis="y").grid_spacing() == \
        pytest.approx((0.020, AXIAL_RESOLUTION))
    assert PartConfig(shape="cylinder", radius=0.5, axial_resolution=0.01).grid_spacing() == \
        pytest.approx((0.020, 0.020))
    assert PartConfig(shape="saddle", radius=0.6).grid_spacing() == pytest.approx((0.024, 0.024))
    surface = part_surface(PartConfig(shape="cylinder", radius=0.5), HALF)
    vertices, _ = grid_surface(surface, PartConfig(shape="cylinder", radius=0.5).grid_spacing())
    assert len(np.unique(vertices[:, 0])) == 5 and len(np.unique(vertices[:, 1])) == 21
    # Along the axis the grid is exact: every vertex on the cylinder.
    assert np.allclose(vertices[:, 2], [surface.height(x, y) for x, y, _ in vertices])


def test_a_grid_coarser_than_the_study_supports_is_warned_about():
    from drake_polish.scenario import polishing_scenario_from_data
    data = {"station": {"part": {"shape": "cylinder", "radius": 0.3, "resolution": 0.016},
                        "start": {"clearance": 0.01}}}
    _, warnings = polishing_scenario_from_data(data, "coarse.yaml")
    assert any("station.part.resolution 0.016 m is coarser" in w for w in warnings)
    data["station"]["part"]["resolution"] = 0.012
    assert not any("station.part" in w for w in polishing_scenario_from_data(data, "")[1])
    data["station"]["part"]["resolution"] = "auto"
    assert not any("station.part" in w for w in polishing_scenario_from_data(data, "")[1])


def test_the_generated_parts_share_the_flat_plates_contact_properties():
    """CONTACT_PROPERTIES is a copy of models/scene/plate.sdf's: they must not drift apart."""
    import re
    from drake_polish.model_paths import models_dir
    from drake_polish.part import CONTACT_PROPERTIES
    sdf = (models_dir() / "scene" / "plate.sdf").read_text()
    for name, value in CONTACT_PROPERTIES.items():
        found = re.search(rf"<drake:{name}>([^<]+)</drake:{name}>", sdf)
        assert found and float(found.group(1)) == value, name
    assert "<size>0.4 0.4 0.02</size>" in sdf  # the depth PartConfig.depth defaults to


def test_a_shell_folding_within_its_depth_is_refused(tmp_path, monkeypatch):
    """A trough of 0.25 m with a 0.3 m deep shell: the inner layers cross the axis and the
    prisms turn inside out there; the count says how many, and nothing is cached."""
    monkeypatch.setenv("DRAKE_POLISH_CACHE", str(tmp_path))
    s = AnalyticSurface(PartConfig(shape="cylinder", radius=0.25), HALF)
    vertices, triangles = grid_surface(s, 0.02)
    normals = np.array([s.normal(x, y) for x, y, _ in vertices])
    assert shell_tetrahedra(vertices, triangles, normals, 0.3)[2] > 0
    assert shell_tetrahedra(vertices, triangles, normals, 0.02)[2] == 0
    with pytest.raises(ValueError, match="depth: .* tetrahedra are inverted"):
        part_model_file(PartConfig(shape="cylinder", radius=0.25, depth=0.3), HALF)
    assert list((tmp_path / "parts").iterdir()) == []  # the scratch folder removed


def test_the_top_of_a_steep_troughs_mesh_leaves_its_side_walls_out():
    """A trough of 0.3 m: at its edges the surface slopes 42°, and the walls square to it
    face up by 48°; the working surface read back is the surface alone."""
    config = PartConfig(shape="cylinder", radius=0.3, convex=False)
    s = AnalyticSurface(config, HALF)
    vertices, triangles = grid_surface(s, 0.02)
    normals = np.array([s.normal(x, y) for x, y, _ in vertices])
    top_v, top_t = top_surface(*shell_tetrahedra(vertices, triangles, normals, 0.02)[:2])
    assert len(top_t) == len(triangles)
    mesh = MeshSurface(top_v, top_t)
    assert mesh.bounds == pytest.approx(s.bounds)
    assert np.dot(mesh.normal(0.0, -0.195), s.normal(0.0, -0.195)) > 0.999


def test_a_sweep_names_a_part_file_relative_to_itself(tmp_path, monkeypatch):
    """A sweep beside its mesh, loaded from another folder: the axis' relative file is the
    sweep file's neighbour."""
    from drake_polish.sweeps.spec import check_runs, load_sweep
    analytic = AnalyticSurface(PartConfig(shape="cylinder", radius=0.8), HALF)
    vertices, triangles = grid_surface(analytic, 0.02)
    folder = tmp_path / "study"
    folder.mkdir()
    (folder / "hood.obj").write_text(
        "".join(f"v {x} {y} {z}\n" for x, y, z in vertices)
        + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in triangles))
    (folder / "hoods.yaml").write_text(
        "kind: sweep\nname: hoods\nbase: curved_cylinder\naxes:\n  part:\n"
        "    hood: {station: {part: {shape: mesh, file: hood.obj}}}\n")
    monkeypatch.chdir(tmp_path)
    sweep = load_sweep(folder / "hoods.yaml")
    runs = sweep.runs()
    assert runs[0].data["station"]["part"]["file"] == str(folder / "hood.obj")
    check_runs(sweep, runs)
