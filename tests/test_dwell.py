"""drake_polish.core.dwell: the removal a profile along a path leaves (footprint, influence
matrix) and the bounded, smooth, rate-limited solve that inverts it."""

import numpy as np
import pytest

from drake_polish.core import dwell

CELL = 0.002
SIDE = 0.043
K_P = 1.362e-9


def _grid(half=0.08):
    n = int(round(2 * half / CELL))
    return dwell.MapGrid(-half, -half, CELL, n, n, np.full((n, n), CELL * CELL))


def _line_model(knot_spacing=0.01):
    """A straight pass along x through the middle of a 160 mm grid, and its A [cells,
    knots] of the press."""
    grid = _grid()
    s = np.array([0.0, 0.16])
    xy = np.array([[-0.08, 0.0], [0.08, 0.0]])
    footprint = dwell.pad_footprint(SIDE, CELL)
    si, points, w = dwell.resample_path(s, xy, 0.5 * CELL)
    knots = dwell.knots_along(0.16, knot_spacing)
    G = dwell.influence_matrix(footprint, grid, points, w)
    return grid, knots, (G @ dwell.hat_basis(si, knots)).tocsr() * K_P


def test_a_footprint_sums_to_one_at_every_sub_cell_phase():
    footprint = dwell.pad_footprint(SIDE, CELL)
    sums = footprint.stamps.sum(axis=(2, 3))
    assert np.allclose(sums, 1.0)
    assert footprint.mean_speed == 1.0
    rotary = dwell.pad_footprint(SIDE, CELL, motion="rotary", rpm=600.0)
    assert np.allclose(rotary.stamps.sum(axis=(2, 3)), 1.0) and rotary.mean_speed > 0.1


def test_the_map_of_a_constant_press_is_k_p_force_per_face_width():
    """A pass of constant press F leaves k_p·F/side under the face's middle (Preston's law
    per metre for a pad that only translates)."""
    grid, knots, A = _line_model()
    depth = (A @ np.full(len(knots), 15.0)).reshape(grid.ny, grid.nx)
    middle = depth[grid.ny // 2, grid.nx // 2]
    assert middle == pytest.approx(K_P * 15.0 / SIDE, rel=0.03)
    assert depth[5, grid.nx // 2] == 0.0  # 70 mm off the pass: nothing


def test_the_deconvolution_recovers_a_known_profile_from_a_synthetic_footprint():
    """The map of a known smooth press profile is handed to the solve: it gives the
    profile back (within 2 %) where the face reaches the region."""
    grid, knots, A = _line_model()
    truth = 15.0 + 5.0 * np.sin(2 * np.pi * knots / 0.16)
    target = A @ truth
    X, Y = np.meshgrid(np.arange(grid.nx), np.arange(grid.ny))
    rows = np.flatnonzero((np.abs(Y - grid.ny / 2) < 8).ravel())
    solution = dwell.solve_profile(A[rows], target[rows], 5.0, 25.0, 15.0, 1e-6,
                                   lambda u: np.full(len(u) - 1, np.inf))
    inner = slice(3, -3)  # the ends: the face hangs off the grid there
    assert np.max(np.abs(solution.u[inner] - truth[inner]) / truth[inner]) < 0.02
    assert solution.piston == 0.0


def test_bounds_and_rate_limits_hold_where_the_target_asks_more():
    """A target no press within the bounds can give (a deep step along the pass): the
    profile stays in [lo, hi], its steps within the slew limit, its ends held."""
    grid, knots, A = _line_model()
    depth = np.where(np.arange(len(knots)) < len(knots) // 2, 5.0, 40.0)
    target = A @ depth
    step = 0.5  # N per knot
    solution = dwell.solve_profile(A, target, 6.0, 24.0, 15.0, 1e-4,
                                   lambda u: np.full(len(u) - 1, step),
                                   fixed={0: 15.0, len(knots) - 1: 15.0}, raises=2)
    assert solution.u.min() >= 6.0 - 1e-9 and solution.u.max() <= 24.0 + 1e-9
    assert np.all(np.abs(np.diff(solution.u)) <= step * (1 + 1e-6))
    assert solution.u[0] == pytest.approx(15.0) and solution.u[-1] == pytest.approx(15.0)
    assert solution.regularization > 1e-4  # the smoothing was raised for the rates


def test_a_free_piston_removes_a_form_up_to_a_layer_within_the_bounds():
    """A form that needs a negative press without a uniform layer: with the piston free,
    the solve adds a layer >= 0 and the profile stays within the bounds."""
    grid, knots, A = _line_model()
    target = A @ (10.0 * np.sin(2 * np.pi * knots / 0.16))  # negative half way
    solution = dwell.solve_profile(A, target, 5.0, 25.0, 15.0, 1e-5,
                                   lambda u: np.full(len(u) - 1, np.inf), free_piston=True)
    assert solution.piston > 0.0
    assert solution.u.min() >= 5.0 - 1e-9 and solution.u.max() <= 25.0 + 1e-9


def test_residual_figures_take_the_mean_off_the_residual_not_off_the_depth():
    region = np.ones((4, 4), dtype=bool)
    target = np.full((4, 4), 1e-6)
    figures = dwell.residual_figures(target * 1.1, target, region)
    assert figures["residual_rms_um"] == pytest.approx(0.0, abs=1e-12)
    assert figures["mean_error_pct"] == pytest.approx(10.0)
    assert figures["mean_depth_um"] == pytest.approx(1.1)
