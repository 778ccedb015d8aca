"""The tool's footprint: the profile across a pass, the sum of parallel passes, the spacing
chosen (core.tif, on synthetic profiles), and `drake-polish tif` on a short stroke."""

import json

import numpy as np
import pytest

from drake_polish.cli import main
from drake_polish.core.tif import StrokeProfile, flattest_spacing, pass_sum, stroke_profile

PITCH = 0.001


def _profile(depth) -> StrokeProfile:
    depth = np.asarray(depth, dtype=float)
    offsets = (np.arange(depth.size) - depth.size // 2) * PITCH
    return StrokeProfile(offsets, depth, (0.0, 1.0))


def test_a_box_sums_flat_at_its_own_width_and_ripples_at_three_quarters():
    box = _profile(np.r_[np.zeros(30), np.ones(40), np.zeros(30)])
    assert box.width_m() == pytest.approx(0.040)
    assert pass_sum(box, 0.040)[1] == pytest.approx(0.0)
    # 30 mm apart: a third of each period under two passes, the rest under one.
    period, ripple = pass_sum(box, 0.030)
    assert period.mean() == pytest.approx(40 / 30)
    assert ripple == pytest.approx((2 - 1) / (40 / 30))
    choice = flattest_spacing(box)
    assert choice.spacing_m == pytest.approx(0.040) and choice.ripple == pytest.approx(0.0)
    assert choice.mean_depth_m == pytest.approx(box.area_m2 / 0.040)


def test_a_triangle_sums_flat_at_half_its_base():
    """A cone's cross-section (base 2w) sums exactly flat at w: each point under two
    passes whose depths add to the peak."""
    w = 20
    tri = _profile(np.r_[np.zeros(10), np.arange(w) / w, 1 - np.arange(w) / w, np.zeros(10)])
    choice = flattest_spacing(tri)
    assert choice.spacing_m == pytest.approx(w * PITCH)
    assert choice.ripple == pytest.approx(0.0, abs=1e-12)
    assert all(r > choice.ripple for s, r in choice.candidates if s != choice.spacing_m)


def test_the_profile_averages_the_steady_middle_of_the_pass():
    x = np.arange(0, 0.1, PITCH)
    y = np.arange(-0.03, 0.03, PITCH)
    depth = np.zeros((y.size, x.size))
    depth[20:40, :] = 1.0
    depth[20:40, :10] = 5.0  # the engagement's mark at the start: outside the range
    profile = stroke_profile(depth, x, y, (0.03, 0.08), y_center=0.0)
    assert profile.depth_m.max() == pytest.approx(1.0)
    assert profile.width_m() == pytest.approx(0.020)
    with pytest.raises(ValueError):
        stroke_profile(depth, x, y, (0.2, 0.3))
    with pytest.raises(ValueError):
        flattest_spacing(_profile(np.zeros(50)))


@pytest.mark.slow
def test_the_tif_command_measures_a_flat_plates_stroke(tmp_path, capsys):
    """A 60 mm stroke at 15 N on the flat plate: a pass removes k_p·F per metre (Preston's
    law summed across the face) within 10 %, over about the face's 43 mm."""
    out = tmp_path / "tif"
    assert main(["tif", "raster_flat", "--length", "0.06", "--out", str(out)]) == 0
    # A stroke of its own length is kept, but not for `spacing: auto` (the default stroke's).
    assert "kept for a raster's" not in capsys.readouterr().out
    summary = json.loads((out / "tif.json").read_text())
    k_p, force = summary["preston_coefficient_m2_per_N"], summary["force_N"]
    assert summary["pass_volume_mm3_per_m"] == pytest.approx(k_p * force * 1e9, rel=0.1)
    assert 40 <= summary["footprint_width_mm"] <= 48
    assert summary["spacing_mm"] <= summary["footprint_width_mm"]
    assert (out / "plots" / "tif.png").is_file() and (out / "tif.npz").is_file()
    assert (out / "stroke" / "metrics.json").is_file() and not (out / "spot").exists()
    assert str(out.resolve() / "stroke.csv") in (out / "stroke" / "scenario.yaml").read_text()
    # Again without --force is refused; with it, the folder is replaced.
    assert main(["tif", "raster_flat", "--length", "0.06", "--out", str(out)]) == 2


def test_the_stroke_runs_at_the_scenarios_own_press_without_its_dwell_plan(tmp_path):
    """A dwell plan would vary the press along the stroke (the footprint then of no fixed
    force); its target goes with it, and the rest of the process stays."""
    from drake_polish.model_paths import scenarios_dir
    from drake_polish.runs.tif import TifOptions, tif_scenarios
    from drake_polish.config_io import read_scenario_data
    data = read_scenario_data(scenarios_dir() / "dwell_uniform_orbital_flat.yaml")
    assert data["process"]["plan"] and data["process"]["target"]
    runs = tif_scenarios(data, "x.yaml", tmp_path / "stroke.csv", TifOptions())
    for run in runs.values():
        assert "plan" not in run["process"] and "target" not in run["process"]
        assert run["process"]["tool_motion"] == data["process"]["tool_motion"]
    assert runs["spot"] is not None  # the orbital pad's spot as well


def test_bad_input_leaves_no_folder(tmp_path, capsys):
    """A DC-motor study has no footprint; a stroke longer than the tool's range is refused."""
    out = tmp_path / "tif"
    assert main(["tif", "dc_motor_inertia", "--out", str(out)]) == 2
    assert main(["tif", "raster_flat", "--length", "0.5", "--out", str(out)]) == 2
    assert "--length: 0.5 must lie in [0.02, 0.3] m" in capsys.readouterr().err
    assert not out.exists()
