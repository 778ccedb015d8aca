"""Material removal by Preston's law (core.preston, systems.removal): the grid conserves what
the pressure field removes, a spinning pad removes in proportion to the radius, a symmetric
stroke leaves a symmetric profile, a finer grid the same volume; bad input is refused."""

import json

import numpy as np
import pytest

from drake_polish.cli import main
from drake_polish.core.preston import (deposit, face_lattice, pad_velocity, patch_samples,
                                       uniformity)

STROKE = """kind: polishing
name: stroke
seed: 1
duration: {duration}
controller:
  switching_gain: {{law: M5, adapt: weights, mu: 0.02, relax_samples: 2, u_plus: 0.84,
                   weights: [0.01, 1.0, 1.0]}}
  level2: {{tracked_axes: [x, y, gamma]}}
reference: {reference}
process: {process}
"""


def _run(tmp_path, name, reference, process, duration):
    path = tmp_path / f"{name}.yaml"
    path.write_text(STROKE.format(duration=duration, reference=reference, process=process))
    out = tmp_path / name
    assert main(["run", str(path), "--out", str(out), "--no-recording"]) == 0
    log = dict(np.load(out / "log.npz"))
    return json.loads((out / "metrics.json").read_text()), dict(np.load(out / "removal.npz")), log


@pytest.fixture(scope="module")
def stroke(tmp_path_factory):
    """A straight stroke of 100 mm along x at y = 0 on the flat plate, at 20 mm/s."""
    tmp = tmp_path_factory.mktemp("stroke")
    (tmp / "line.csv").write_text("x, y\n-0.05, 0.0\n0.05, 0.0\n")
    return _run(tmp, "stroke", f"{{shape: waypoints, file: {tmp / 'line.csv'}, speed: 0.02}}",
                "{preston_coefficient: 1.0e-9, grid: 0.002}", 16.0)


def test_the_face_lattice_shares_each_triangle_and_keeps_the_patchs_area():
    lattice = face_lattice(0.043, 0.001)
    points = lattice.points
    assert points.shape == (43 * 43, 2) and np.allclose(points.mean(axis=0), 0.0)
    # Exactly the spacing asked (a whole fraction of the grid's cell), none on the edges.
    assert np.allclose(np.diff(np.unique(points[:, 0])), 0.001, rtol=0, atol=1e-15)
    assert np.abs(points).max() == pytest.approx(0.021)
    for side, spacing in ((0.043, 0.001), (0.043, 0.0005), (0.043, 0.0015), (0.05, 0.003)):
        inside = side / 2 - np.abs(face_lattice(side, spacing).points).max()
        assert 0.25 * spacing - 1e-12 <= inside <= 0.75 * spacing + 1e-12
    # A right triangle of 10 x 20 mm, a sliver of 20 mm by 0.01 mm, and a strip seen edge on
    # (vertical, 5 mm long): the first's area is shared by its points, the other two are
    # sampled along their longest edges, a sample per lattice spacing, weighted by their
    # width there (their area's centre is their centroid's); the weights are barycentric.
    # (Off the lattice's rows and columns by a fraction of its spacing, so that the sliver
    # holds none.)
    triangles = np.array([[[0, 0, 0], [0.01, 0, 0], [0, 0.02, 0]],
                          [[0, -0.005, 0], [0.02, -0.005, 0], [0.02, -0.00499, 0]],
                          [[0, 0.01, 0], [0, 0.015, 0], [0, 0.015, -0.0005]]],
                         dtype=float) + [0.0003, 0.0004, 0.0]
    owner, weights, shares = patch_samples(triangles, triangles[..., :2], lattice)
    area = [1e-4, 1e-7, 1.25e-6]
    for t in range(3):
        assert shares[owner == t].sum() == pytest.approx(area[t], rel=1e-12)
    assert np.count_nonzero(owner == 0) == pytest.approx(100, abs=12)  # 1 mm cells, 100 mm²
    # A sample per 1 mm of the longest edge's length on the plane, rounded up: the sliver's
    # is its 20.0000025 mm hypotenuse, the strip's 5 mm.
    assert np.count_nonzero(owner == 1) == 21 and np.count_nonzero(owner == 2) == 5
    assert np.allclose(weights.sum(axis=1), 1.0) and (weights >= -1e-9).all()
    points = np.einsum("mk,mkd->md", weights, triangles[owner])
    for t, length in ((1, 0.02), (2, 0.005)):
        along = points[owner == t]
        centre = (shares[owner == t, None] * along).sum(axis=0) / area[t]
        np.testing.assert_allclose(centre, triangles[t].mean(axis=0), rtol=0, atol=2e-5)
        extent = np.ptp(along[:, :2], axis=0).max()
        assert 0.7 * length <= extent <= length  # the end strips' centres are inside them
    inside = points[owner == 0]
    x, y = inside[:, 0] - 0.0003, inside[:, 1] - 0.0004
    assert (x >= 0).all() and (y >= 0).all() and (x / 0.01 + y / 0.02 <= 1 + 1e-9).all()
    assert patch_samples(np.zeros((0, 3, 3)), np.zeros((0, 3, 2)), lattice)[0].size == 0
    # A square fanned about an inner point: every lattice point exactly once, whatever
    # triangle its edge belongs to.
    c, h = np.array([0.003, -0.002, 0.0]), 0.0215
    corners = np.array([[-h, -h, 0], [h, -h, 0], [h, h, 0], [-h, h, 0]])
    fan = np.array([[c, corners[k], corners[(k + 1) % 4]] for k in range(4)])
    owner, weights, shares = patch_samples(fan, fan[..., :2], lattice)
    sampled = np.einsum("mk,mkd->md", weights, fan[owner])[:, :2]
    assert len(owner) == 43 * 43 and shares.sum() == pytest.approx(0.043 ** 2, rel=1e-12)
    assert len(np.unique(np.round(sampled / 1e-7).astype(int), axis=0)) == 43 * 43


def test_the_deposit_keeps_every_amount_even_past_the_edge():
    volume = np.zeros((5, 4))
    xy = np.array([[0.0005, 0.0005], [0.0035, 0.0045], [-1.0, 0.002], [0.01, 9.0]])
    deposit(volume, 0.0, 0.0, 0.001, xy, np.array([1.0, 2.0, 3.0, 4.0]))
    assert volume.sum() == 10.0 and volume[0, 0] == 1.0 and volume[4, 3] == 2.0 + 4.0


def test_pad_velocity_rotary_and_orbital():
    r = np.array([[0.01, 0.0, 0.0], [0.0, 0.02, 0.0]])
    v = pad_velocity("rotary", 60.0, 0.0, 0.0, r)  # 1 rev/s: ω = 2π
    assert np.allclose(v, [[0, 2 * np.pi * 0.01, 0], [-2 * np.pi * 0.02, 0, 0]])
    v = pad_velocity("orbital", 60.0, 0.005, 0.25, r)
    assert np.allclose(v, [[-2 * np.pi * 0.005, 0, 0]] * 2)
    assert not pad_velocity("none", 600.0, 0.005, 1.0, r).any()


def test_uniformity_figures():
    depth = np.array([[1.0, 1.0], [1.0, 3.0]]) * 1e-6
    figures = uniformity(depth, np.ones((2, 2), dtype=bool))
    assert figures["mean_depth_um"] == pytest.approx(1.5) and figures["pv_um"] == pytest.approx(2)
    assert figures["uniformity_rms_pct"] == pytest.approx(100 * np.std([1, 1, 1, 3]) / 1.5)
    assert figures["coverage_pct"] == 100.0


@pytest.mark.slow
def test_the_grid_conserves_what_the_pressure_field_removes(stroke):
    """A straight stroke without pad motion: the map's volume is k_p ∫ Σ p·A·|v_t| dt over
    the contact surface's faces within 1 %, and ≈ k_p ∫ F_n·|v| dt (F_n the pressure field's
    normal force, v the tool's speed over the part) within 1 %."""
    metrics, removal, log = stroke
    figures = metrics["removal"]
    assert figures["volume_mm3"] > 0
    assert figures["volume_mm3"] == pytest.approx(figures["face_volume_mm3"], rel=0.01)
    assert removal["depth_m"].sum() > 0
    # Σ volume per cell = the map's volume (depth x the cells' surface area: flat, cell²).
    assert float(removal["depth_m"].sum()) * 0.002 ** 2 * 1e9 == pytest.approx(
        figures["volume_mm3"], rel=1e-9)
    from drake_polish.systems.ground_truth import GroundTruthView
    truth = GroundTruthView(log["truth"])
    xy = np.array([truth.tcp_in_plate_x, truth.tcp_in_plate_y])
    t = log["time"]
    speed = np.linalg.norm(np.gradient(xy, t, axis=1), axis=0)
    force = log["removal_rate"][1]
    # The pressure field's normal force is the press itself (against the sensor's
    # reference: Fz,ref = 15 N), an independent check of the triangles read.
    engaged = log["engaged"][0] > 0
    assert np.median(force[engaged]) == pytest.approx(15.0, rel=0.05)
    dt = np.diff(t, prepend=t[0])
    assert 1e-9 * np.sum(force * speed * dt) * 1e9 == pytest.approx(figures["volume_mm3"],
                                                                   rel=0.01)


def test_a_stroke_leaves_its_profile_centred_on_its_line():
    """The deposit itself: a square patch of uniform pressure, fanned into four triangles
    about its centre, slid along x over the grid at places across a cell: the profile
    across is centred on the stroke's line (the sampling and the grid create no bias: a
    row of the lattice lands in the cell it falls in, a shift within ±half a cell that
    averages out over the places), its width the patch's."""
    half = 0.0215
    corners = np.array([[-half, -half, 0], [half, -half, 0], [half, half, 0], [-half, half, 0]])
    triangles = np.array([[np.zeros(3), corners[i], corners[(i + 1) % 4]] for i in range(4)])
    lattice = face_lattice(0.043, 0.001)
    y = -0.2 + (np.arange(200) + 0.5) * 0.002
    shifts = []
    for across in (np.arange(10) + 0.5) * 0.0002:
        volume = np.zeros((200, 200))
        for x in np.arange(-0.05, 0.05, 0.0004):
            moved = triangles + [x, across, 0.0]
            owner, weights, shares = patch_samples(moved, moved[..., :2] - [x, across],
                                                   lattice)
            points = np.einsum("mk,mkd->md", weights, moved[owner])
            deposit(volume, -0.2, -0.2, 0.002, points[:, :2], shares, lattice.pitch)
        profile = volume[:, 80:120].mean(axis=1)
        shifts.append(np.sum(profile * y) / profile.sum() - across)
        # Its width: as deep as the middle over the patch's side (the edge cells hold
        # half a cell's rows or less, wherever the line runs).
        width = profile.sum() * 0.002 / np.median(profile[profile > 0.9 * profile.max()])
        assert width == pytest.approx(0.043, abs=0.0021)
    assert np.abs(shifts).max() < 0.0005
    assert abs(np.mean(shifts)) < 2e-5


def test_a_spread_point_is_shared_by_area_among_the_cells_it_overlaps():
    volume = np.zeros((4, 4))
    # 1 mm cells; a 0.5 mm square centred on a corner, one inside a cell, one across an
    # edge at a quarter, one past the map's edge.
    xy = np.array([[0.001, 0.001], [0.0025, 0.0015], [0.002, 0.0031], [0.0052, 0.0005]])
    deposit(volume, 0.0, 0.0, 0.001, xy, np.array([4.0, 1.0, 2.0, 8.0]), spread=0.0005)
    assert volume.sum() == pytest.approx(15.0)
    assert volume[0:2, 0:2] == pytest.approx(np.ones((2, 2)))
    assert volume[1, 2] == pytest.approx(1.0)
    # The third: half and half across x = 2 mm; 0.15 and 0.35 mm of its 0.5 either side
    # of y = 3 mm.
    assert volume[2:4, 1:3] == pytest.approx(2.0 * np.array([[0.15, 0.15], [0.35, 0.35]]))
    assert volume[0, 3] == pytest.approx(8.0)


@pytest.mark.parametrize("across", [0.0, 0.0003, 0.0007, 0.0011])
def test_a_uniform_stroke_is_flat_across_wherever_it_runs(across):
    """A square patch of uniform pressure slid along x at any place across the grid leaves
    the same depth in every cell it covers fully: each cell holds the same number of the
    lattice's rows. (A lattice tiling the face, 44 rows 0.977 mm apart, put three rows in
    one 2 mm cell of 21 and two in the others: +50 % on a line along the stroke.)"""
    half = 0.0215
    corners = np.array([[-half, -half, 0], [half, -half, 0], [half, half, 0], [-half, half, 0]])
    triangles = np.array([[np.zeros(3), corners[i], corners[(i + 1) % 4]] for i in range(4)])
    volume = np.zeros((200, 200))
    lattice = face_lattice(0.043, 0.001)
    for x in np.arange(-0.05, 0.05, 0.0004):
        moved = triangles + [x, across, 0.0]
        owner, weights, shares = patch_samples(moved, moved[..., :2] - [x, across], lattice)
        points = np.einsum("mk,mkd->md", weights, moved[owner])
        deposit(volume, -0.2, -0.2, 0.002, points[:, :2], shares, lattice.pitch)
    y = -0.2 + (np.arange(200) + 0.5) * 0.002
    profile = volume[:, 80:120].mean(axis=1)
    full = np.abs(y - across) < half - 0.002   # the cells the face covers whole
    assert profile[full].max() < 1.01 * profile[full].min()


@pytest.mark.slow
def test_the_simulated_strokes_profile_spans_the_face(stroke):
    """The simulated stroke's profile across: as wide as the face; its slope across is the
    face's residual tilt (0.2° about x under the torque constraints' switching, ±7 % of the
    depth here: docs/removal.md), not the grid's."""
    _, removal, _ = stroke
    depth, x, y = removal["depth_m"], removal["x_m"], removal["y_m"]
    profile = depth[:, (x > -0.03) & (x < 0.03)].mean(axis=1)
    wide = y[profile > 0.5 * profile.max()]
    assert wide.max() - wide.min() == pytest.approx(0.043, abs=0.0045)
    inside = np.abs(y) < 0.019
    assert profile[inside].min() > 0.75 * profile[inside].max()


@pytest.mark.slow
def test_the_map_records_the_coefficient_its_depths_scale_with(stroke):
    """removal.npz keeps the scenario's k_p (here 1e-9, not the default) beside the depths."""
    _, removal, _ = stroke
    assert float(removal["preston_coefficient_m2_per_N"]) == 1.0e-9


def test_halving_the_grid_keeps_the_volume(stroke, tmp_path):
    metrics, _, _ = stroke
    (tmp_path / "line.csv").write_text("x, y\n-0.05, 0.0\n0.05, 0.0\n")
    fine, removal, _ = _run(tmp_path, "fine", f"{{shape: waypoints, file: "
                            f"{tmp_path / 'line.csv'}, speed: 0.02}}",
                            "{preston_coefficient: 1.0e-9, grid: 0.001}", 16.0)
    assert removal["depth_m"].shape == (400, 400)
    assert fine["removal"]["volume_mm3"] == pytest.approx(metrics["removal"]["volume_mm3"],
                                                          rel=0.01)


@pytest.mark.slow
def test_a_rotary_pad_at_rest_removes_in_proportion_to_the_radius(tmp_path):
    """The tool pressed at a point with the pad spinning at 600 rpm: the sliding speed is ω·r,
    the pressure uniform under the level face, so the depth grows linearly with the radius
    from the axis (within 2 %, over 4-18 mm, inside the face's inscribed circle)."""
    metrics, removal, log = _run(
        tmp_path, "rotary", "{shape: point}",
        "{preston_coefficient: 1.0e-9, grid: 0.001, tool_motion: {kind: rotary, rpm: 600}}", 6.0)
    from drake_polish.systems.ground_truth import GroundTruthView
    truth = GroundTruthView(log["truth"])
    engaged = log["engaged"][0] > 0
    centre = np.array([np.median(np.asarray(truth.tcp_in_plate_x)[engaged]),
                       np.median(np.asarray(truth.tcp_in_plate_y)[engaged])])
    X, Y = np.meshgrid(removal["x_m"], removal["y_m"])
    r = np.hypot(X - centre[0], Y - centre[1])
    edges = np.arange(0.004, 0.0181, 0.002)
    radii, depths = [], []
    for a, b in zip(edges[:-1], edges[1:]):
        ring = (r >= a) & (r < b)
        radii.append(float(r[ring].mean()))
        depths.append(float(removal["depth_m"][ring].mean()))
    radii, depths = np.array(radii), np.array(depths)
    slope = float(radii @ depths / (radii @ radii))  # depth = slope·r, through the axis
    assert np.max(np.abs(depths - slope * radii) / (slope * radii)) < 0.02


BAD = {
    "negative_coefficient": ("{preston_coefficient: -1.0e-9}",
                             "process.preston_coefficient: -1e-09 must be a finite number >= 0"),
    "zero_grid": ("{grid: 0.0}", "process.grid: 0.0 must lie in (0, 0.043] m"),
    "coarse_grid": ("{grid: 0.05}", "process.grid: 0.05 must lie in (0, 0.043] m"),
    "negative_rpm": ("{tool_motion: {kind: rotary, rpm: -10}}",
                     "process.tool_motion.rpm: -10.0 must be a finite number >= 0"),
    "unknown_motion": ("{tool_motion: {kind: belt}}",
                       "process.tool_motion.kind: 'belt' is not a tool motion"),
    "sample_period": ("{sample_period: 0.003}",
                      "process.sample_period: 0.003 is not a whole multiple of the plant step"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_process_input_gets_one_line_exit_2_and_nothing_written(case, tmp_path, capsys):
    text, expected = BAD[case]
    path = tmp_path / f"{case}.yaml"
    path.write_text(f"process: {text}\n")
    status = main(["run", str(path), "--out", str(tmp_path / "out"), "--duration", "0.1",
                   "--no-recording"])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and len(err) == 1, err
    assert expected in err[0], err[0]
    assert list(tmp_path.iterdir()) == [path]


def test_the_patch_from_the_plants_contact_results_is_the_querys():
    """The accumulator reads the surface the plant's step computed; SceneGraph's query (what
    it reads under point contact, where the plant computes none) gives the same patch."""
    from pydrake.common import RandomGenerator
    from pydrake.systems.analysis import Simulator
    from drake_polish.diagram import MakePolishingDiagram
    from drake_polish.config_io import resolve_shipped
    from drake_polish.scenario import load_polishing_scenario
    from drake_polish.systems.removal import ProcessConfig
    scenario = load_polishing_scenario(resolve_shipped("raster_flat", "scenario"))
    scenario.process = ProcessConfig()
    built = MakePolishingDiagram(scenario)
    simulator = Simulator(built.diagram)
    context = simulator.get_mutable_context()
    built.diagram.SetRandomContext(context, RandomGenerator(scenario.seed))
    simulator.AdvanceTo(5.0)  # pressed on the plate
    removal = built.removal
    sub = removal.GetMyContextFromRoot(context)
    assert removal._from_plant
    from_plant = removal._patch(sub)
    removal._from_plant = False
    try:
        queried = removal._patch(sub)
    finally:
        removal._from_plant = True
    assert from_plant is not None and len(from_plant[0]) > 4
    np.testing.assert_allclose(from_plant[0], queried[0], rtol=0, atol=1e-15)
    np.testing.assert_allclose(from_plant[1], queried[1], rtol=1e-12)

