"""drake_polish.part with a user's file: resampled at the pace of its shape (resolution
auto), its deviation measured and held to station.part.tolerance, STEP files read by the CAD
kernel, large files read in seconds, the cache keyed by content and settings."""

import time

import numpy as np
import pytest

from drake_polish.errors import ConfigError
from drake_polish.part import (AnalyticSurface, PartConfig, part_deviation_mm,
                               part_model_file, part_surface, prepare_part,
                               shell_tetrahedra, tetrahedra_volumes)
from drake_polish.part.grid import Grid, deviation, smallest_radius
from drake_polish.part.store import surface_key

HALF = 0.2


def write_obj(path, f, side=0.4, cell=0.01, jitter=0.0, seed=0):
    """A height field z = f(x, y) over a side x side square as an .obj, `cell` apart (two
    triangles a cell, counter-clockwise from above); jitter moves the inner vertices in x, y
    by up to that fraction of a cell (a CAD tool's irregular triangles)."""
    n = int(round(side / cell)) + 1
    u = np.linspace(-side / 2, side / 2, n)
    X, Y = np.meshgrid(u, u)
    if jitter:
        rng = np.random.default_rng(seed)
        inner = (np.abs(X) < side / 2 - 1e-9) & (np.abs(Y) < side / 2 - 1e-9)
        X = X + inner * rng.uniform(-jitter, jitter, X.shape) * cell
        Y = Y + inner * rng.uniform(-jitter, jitter, Y.shape) * cell
    Z = f(X, Y)
    a = (np.arange(n - 1)[None, :] + n * np.arange(n - 1)[:, None]).ravel() + 1
    faces = np.concatenate([np.stack([a, a + 1, a + n + 1], 1), np.stack([a, a + n + 1, a + n], 1)])
    text = "".join(map("v %.9f %.9f %.9f\n".__mod__, zip(X.ravel(), Y.ravel(), Z.ravel())))
    text += "".join(map("f %d %d %d\n".__mod__, map(tuple, faces.tolist())))
    path.write_text(text)
    return path


def sphere(radius):
    return lambda x, y: -(radius - np.sqrt(radius ** 2 - x ** 2 - y ** 2))


def wavy(x, y):
    """The shipped wavy_surface.obj's shape (m): a dome falling 12 mm to its corners."""
    return 0.006 * (np.cos(2 * np.pi * x / 0.4) * np.cos(2 * np.pi * y / 0.4) - 1.0)


def test_a_resampled_surface_lies_within_the_tolerance_of_the_analytic_one(tmp_path):
    """A sphere cap R 1 m as a fine, irregular .obj (4 mm, every vertex jittered): auto
    fits a coarser grid that keeps R/25, and the simulated surface lies within the
    tolerance of the sphere itself (the file's own chord error is 0.002 mm)."""
    obj = write_obj(tmp_path / "cap.obj", sphere(1.0), cell=0.004, jitter=0.3)
    config = PartConfig(shape="mesh", file=str(obj)).validate(HALF)
    surface = part_surface(config, HALF)
    report = surface.report
    assert report.source == "resampled" and report.triangles < report.file_triangles / 10
    assert report.smallest_radius == pytest.approx(1.0, rel=0.05)
    assert report.spacing <= 0.024 and report.spacing <= report.smallest_radius / 25 + 1e-9
    assert 0 < report.deviation <= config.tolerance
    rng = np.random.default_rng(3)
    points = rng.uniform(-0.19, 0.19, (2000, 2))
    truth = sphere(1.0)(points[:, 0], points[:, 1])
    gaps = np.abs([surface.height(x, y) for x, y in points] - truth)
    assert gaps.max() <= config.tolerance + 2e-6
    # An interpolation would sit below the cap everywhere; the fit lies on both sides.
    above = np.array([surface.height(x, y) for x, y in points]) > truth
    assert 0.2 < above.mean() < 0.8


def test_a_grid_coarser_than_the_tolerance_allows_is_refused_in_one_line(tmp_path,
                                                                         monkeypatch):
    monkeypatch.setenv("DRAKE_POLISH_CACHE", str(tmp_path / "cache"))
    obj = write_obj(tmp_path / "cap.obj", sphere(0.6), cell=0.005)
    config = PartConfig(shape="mesh", file=str(obj), resolution=0.05).validate(HALF)
    with pytest.raises(ConfigError) as refused:
        part_model_file(config, HALF)
    error = refused.value
    assert error.key == "tolerance" and error.value == config.tolerance
    assert str(obj) in error.reason and "\n" not in str(error)
    assert error.reason.startswith("0.0001 m (0.1 mm) is less than the ")
    config.tolerance = 0.005  # raised: the same grid is made
    assert prepare_part(config, HALF).model_file.is_file()


def test_a_scenario_names_the_tolerance_key_when_it_refuses(tmp_path, monkeypatch):
    monkeypatch.setenv("DRAKE_POLISH_CACHE", str(tmp_path / "cache"))
    from drake_polish.errors import ScenarioError
    from drake_polish.scenario import load_polishing_scenario, prepare_polishing_scenario
    write_obj(tmp_path / "cap.obj", sphere(0.6), cell=0.005)
    (tmp_path / "cap.yaml").write_text(
        "name: cap\nstation:\n  part: {shape: mesh, file: cap.obj, resolution: 0.05}\n"
        "  start: {clearance: 0.01}\n")
    scenario = load_polishing_scenario(tmp_path / "cap.yaml")
    with pytest.raises(ScenarioError) as refused:
        prepare_polishing_scenario(scenario, str(tmp_path / "cap.yaml"))
    line = str(refused.value)
    assert "cap.yaml" in line and "station.part.tolerance" in line and "0.0001" in line
    assert "\n" not in line


def test_auto_keeps_a_coarse_files_own_triangles():
    """The shipped wavy_surface.obj (800 triangles, 20 mm) is no finer than any grid within
    R/25 and 0.1 mm of it: auto keeps it, so its shell is the file's as before."""
    from drake_polish.model_paths import models_dir
    from drake_polish.part.mesh import read_obj
    config = PartConfig(shape="mesh", file=str(models_dir() / "parts" / "wavy_surface.obj"))
    surface = part_surface(config.validate(HALF), HALF)
    assert surface.report.source == "file" and surface.report.deviation == 0.0
    vertices, triangles = read_obj(config.file)
    assert len(surface.triangles) == len(triangles) == 800
    assert part_deviation_mm(surface) == 0.0


@pytest.mark.parametrize("cell", [0.01, 0.0025])
def test_the_same_shape_at_any_fineness_gets_about_the_same_grid(tmp_path, cell):
    """The wavy panel at 3,200 and 51,200 triangles: a grid of 21-23 mm (800-900
    triangles, the shipped file's pace), within 0.1 mm of each file."""
    obj = write_obj(tmp_path / "wavy.obj", wavy, cell=cell)
    report = part_surface(PartConfig(shape="mesh", file=str(obj)).validate(HALF), HALF).report
    assert report.source == "resampled" and 0.020 < report.spacing <= 0.0235
    assert report.triangles <= 900 and report.deviation <= 1e-4


def test_a_200k_face_file_loads_within_a_bound(tmp_path, monkeypatch):
    """A 204,800-triangle wavy panel (1.25 mm) is read, its working surface found, resampled
    and its shell generated. The bound (120 s of this process's CPU time, which other
    processes on a shared machine do not stretch as they do the wall clock) is generous:
    it takes about 4 s of CPU. It is there to catch an algorithm that grows with the
    square of the faces (hours at this size), not to time it."""
    monkeypatch.setenv("DRAKE_POLISH_CACHE", str(tmp_path / "cache"))
    obj = write_obj(tmp_path / "wavy.obj", wavy, cell=0.00125)
    start = time.process_time()
    config = PartConfig(shape="mesh", file=str(obj)).validate(HALF)
    prepared = prepare_part(config, HALF)
    elapsed = time.process_time() - start
    assert prepared.report.file_triangles == 204800 and prepared.report.triangles < 1000
    assert prepared.model_file.is_file() and elapsed < 120.0


def test_the_deviation_finds_a_gap_between_the_vertices():
    """A roof whose ridge (an edge of the file) crosses a grid's valley (a line of the grid)
    between the vertices of both: the largest gap is there, ridge height plus valley depth,
    and a look at the vertices alone would miss it."""
    ridge, valley = 0.002, 0.001
    v = np.array([[0, 0, 0], [0.1, 0, 0], [0.1, 0.08, ridge], [0, 0.05, ridge],
                  [0.1, 0.1, 0], [0, 0.1, 0]], dtype=float)
    t = np.array([[0, 1, 2], [0, 2, 3], [3, 2, 4], [3, 4, 5]])
    xs, ys = np.array([0.0, 0.05, 0.1]), np.array([0.0, 0.1])
    z = np.array([[0.0, -valley, 0.0], [0.0, -valley, 0.0]])
    grid = Grid(xs, ys, z, np.ones((1, 2), dtype=bool))
    assert deviation(v, t, grid) == pytest.approx(ridge + valley, abs=1e-12)
    at_vertices = max(np.abs(v[:, 2] - grid.height(v[:, :2])).max(), valley)
    assert at_vertices < ridge + valley - 1e-4


def test_the_curvature_is_the_shapes_at_the_coarsest_grids_scale(tmp_path):
    from drake_polish.part.mesh import read_obj
    for radius in (0.5, 1.0):
        v, t = read_obj(write_obj(tmp_path / "s.obj", sphere(radius), cell=0.004))
        assert smallest_radius(v, t) == pytest.approx(radius, rel=0.03)
    v, t = read_obj(write_obj(tmp_path / "flat.obj", lambda x, y: 0 * x + 0.01, cell=0.02))
    assert smallest_radius(v, t) > 1e6  # flat: only rounding curves it


def test_the_cache_is_keyed_by_the_files_content_and_the_settings(tmp_path, monkeypatch):
    monkeypatch.setenv("DRAKE_POLISH_CACHE", str(tmp_path / "cache"))
    a = write_obj(tmp_path / "a.obj", sphere(1.0), cell=0.005)
    b = tmp_path / "b.obj"
    b.write_text(a.read_text())
    config = PartConfig(shape="mesh", file=str(a))
    key = surface_key(config, HALF)
    assert surface_key(PartConfig(shape="mesh", file=str(b)), HALF) == key  # same content
    assert surface_key(PartConfig(shape="mesh", file=str(a), tolerance=2e-4), HALF) != key
    assert surface_key(PartConfig(shape="mesh", file=str(a), resolution=0.01), HALF) != key
    assert surface_key(PartConfig(shape="mesh", file=str(a), resolution="auto"), HALF) == key
    # Generated once; read back, the simulated surface and its report are the same.
    from drake_polish.part import surface as surfaces
    sdf = part_model_file(config.validate(HALF), HALF)
    made = part_surface(config, HALF)
    surfaces._SURFACES.clear()
    read_back = part_surface(config, HALF)
    assert read_back is not made and read_back.report == made.report
    np.testing.assert_array_equal(read_back.vertices, made.vertices)
    assert part_model_file(config, HALF) == sdf
    # The generated shapes' keys ignore the tolerance (nothing is fitted).
    assert surface_key(PartConfig(shape="cylinder", tolerance=1e-3), HALF) == surface_key(
        PartConfig(shape="cylinder"), HALF)


def test_the_vectorised_shell_is_the_per_triangle_one():
    """shell_tetrahedra against the former per-triangle loop, on a grid with both windings."""
    s = AnalyticSurface(PartConfig(shape="sphere", radius=0.5), HALF)
    from drake_polish.part import grid_surface
    vertices, triangles = grid_surface(s, 0.05, edge_band=0.01)
    triangles = triangles.copy()
    triangles[::3] = triangles[::3][:, [1, 2, 0]]  # other rotations of the same triangles
    normals = np.array([s.normal(x, y) for x, y, _ in vertices])
    points, tets, inverted = shell_tetrahedra(vertices, triangles, normals, 0.02)
    n, expected = len(vertices), []
    for layer in range(2):
        top, bottom = layer * n, (layer + 1) * n
        for tri in triangles.tolist():
            i, j, k = sorted(tri)
            kept = (i, j, k) in ((tri[0], tri[1], tri[2]), (tri[1], tri[2], tri[0]),
                                 (tri[2], tri[0], tri[1]))
            for tet in ((top + i, top + j, top + k, bottom + i),
                        (top + j, top + k, bottom + i, bottom + j),
                        (top + k, bottom + i, bottom + j, bottom + k)):
                expected.append((tet[0], tet[2], tet[1], tet[3]) if kept else tet)
    assert inverted == 0 and tets.tolist() == [list(t) for t in expected]
    assert np.all(tetrahedra_volumes(points, tets) > 0)


def test_a_files_fixed_resolution_and_file_keep_what_they_say(tmp_path):
    obj = write_obj(tmp_path / "cap.obj", sphere(1.0), cell=0.005)
    fixed = part_surface(PartConfig(shape="mesh", file=str(obj), resolution=0.01,
                                    tolerance=1e-3).validate(HALF), HALF).report
    assert fixed.source == "resampled" and fixed.spacing == pytest.approx(0.01)
    own = part_surface(PartConfig(shape="mesh", file=str(obj),
                                  resolution="file").validate(HALF), HALF).report
    assert own.source == "file" and own.triangles == own.file_triangles == 2 * 80 * 80


def test_the_flat_plate_and_the_generated_shapes_have_no_deviation():
    assert part_deviation_mm(part_surface(PartConfig(), HALF)) is None
    assert part_deviation_mm(prepare_part(PartConfig(shape="flat"), HALF)) is None
    assert part_deviation_mm(part_surface(PartConfig(shape="saddle", radius=0.6), HALF)) is None
