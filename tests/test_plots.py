"""The figures a user sees: each plot function on a short synthetic log, what its axes say
and show (orientation in degrees about the reference, the phases named), and the sweep's
labels and summary."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from drake_polish.experiments import plots


def synthetic_log(duration=6.0, dt=0.02, gamma_offset=0.0):
    """A run's log as run.py saves it: the approach until 1 s, φ_z chattering in contact,
    a lost contact over 3.0-3.5 s; α near ±π (it wraps), γ `gamma_offset` from its
    reference."""
    times = np.arange(0.0, duration + dt / 2, dt)
    n = times.size
    engaged = (times >= 1.0) & ~((times >= 3.0) & (times < 3.5))
    chatter = np.where(np.arange(n) % 2 == 0, 0.4, -0.4)
    phi = np.vstack([np.where(engaged, chatter, 15.0), 0.01 * chatter, 0.02 * chatter])
    pose_ref = np.tile(np.array([[0.448], [0.161], [-0.03], [3.136], [0.0], [-1.575]]),
                       (1, n))
    pose = pose_ref.copy()
    pose[0] += 0.08 * np.sin(times)
    pose[2] -= 0.013
    pose[3] = -3.141  # 0.35 deg from 3.136 across the wrap, not -359.65
    pose[5] += gamma_offset
    wrench = np.zeros((6, n))
    wrench[2] = np.where(engaged, -15.0 + 0.3 * chatter, 0.0)
    return times, {
        "phi": phi, "sigma": 0.5 * phi, "engaged": engaged[None].astype(float),
        "switching_gain": np.full((3, n), 0.008), "level1_acceleration": 0.01 * phi,
        "wrench": wrench, "pose": pose, "pose_ref": pose_ref,
    }


@pytest.fixture
def figures(monkeypatch):
    """The figures the plot functions close, kept for their axes to be read."""
    kept = []
    monkeypatch.setattr(plots.plt, "close", kept.append)
    return kept


@pytest.mark.parametrize("sliding_mode", [True, False])
def test_write_plots_writes_every_figure(tmp_path, sliding_mode):
    times, log = synthetic_log()
    phases = [SimpleNamespace(name="table", t0=0.0, t1=3.0),
              SimpleNamespace(name="after", t0=3.5, t1=math.inf)]
    paths = plots.write_plots(times, log, -15.0, tmp_path, "synthetic", sliding_mode,
                              phases=phases)
    assert set(paths) == {"constraints", "force", "pose", "path"}
    for path in paths.values():
        assert path.stat().st_size > 10_000


def test_the_pose_figure_shows_the_orientation_error_in_degrees(tmp_path, figures):
    times, log = synthetic_log(gamma_offset=0.01)
    plots.plot_pose(times, log, tmp_path / "pose.png", "synthetic")
    positions, height, orientation = figures[-1].axes
    assert orientation.get_ylabel() == "orientation error (deg)"
    lines = {line.get_label(): line.get_ydata() for line in orientation.get_lines()}
    np.testing.assert_allclose(lines["γ − γ_ref"], 0.573, atol=1e-3)
    np.testing.assert_allclose(lines["α − α_ref"], np.degrees(-3.141 - 3.136 + 2 * np.pi))
    assert "mm" in positions.get_ylabel() and "mm" in height.get_ylabel()
    x = next(line for line in positions.get_lines() if line.get_label() == "x")
    np.testing.assert_allclose(x.get_ydata(), 1000 * log["pose"][0])


def test_wrap_degrees_is_half_open():
    np.testing.assert_allclose(plots.wrap_degrees(np.radians([180, -180, 190, -190, 0])),
                               [180, 180, -170, 170, 0], atol=1e-9)


def test_the_force_figure_names_the_phases_and_marks_the_reference(tmp_path, figures):
    times, log = synthetic_log()
    phases = [SimpleNamespace(name="table", t0=0.0, t1=3.0),
              SimpleNamespace(name="after", t0=3.5, t1=math.inf),
              SimpleNamespace(name="beyond the run", t0=10.0, t1=20.0)]
    plots.plot_force(times, log, -15.0, tmp_path / "force.png", "synthetic", phases)
    ax = figures[-1].axes[0]
    assert ax.get_ylabel() == "F_z (N)"
    assert [t.get_text() for t in ax.texts] == ["table", "after"]
    assert ax.get_xlim() == (times[0], times[-1])  # the open phase stops at the last sample
    labels = ax.get_legend_handles_labels()[1]
    assert "F_z,ref = -15 N" in labels and "re-engaged" in labels


def test_switching_duty_counts_sign_changes_in_contact():
    times = np.arange(0.0, 4.0, 0.02)
    engaged = times >= 1.0
    chatter = np.where(np.arange(times.size) % 2 == 0, 1.0, -1.0)
    phi = np.where(times < 2.5, chatter, 1.0)  # switching, then stuck on one side
    duty = plots.switching_duty(times, phi, engaged)
    assert np.isnan(duty[~engaged]).all()
    np.testing.assert_allclose(duty[(times > 1.6) & (times < 1.9)], 1.0)
    np.testing.assert_allclose(duty[times > 3.1], 0.0)
    t0, t1 = plots.least_switching_window(times, phi, engaged, duty)
    assert t1 - t0 == pytest.approx(plots.ZOOM_S) and (t0 + t1) / 2 > 2.5  # on the stuck span


def test_the_constraints_figure_draws_sigma_over_phi(tmp_path, figures):
    times, log = synthetic_log()
    plots.plot_constraints(times, log, tmp_path / "constraints.png", "synthetic")
    z = figures[-1].axes[0]
    phi, sigma = z.get_lines()[:2]  # in drawing order: σ last, on top
    assert (phi.get_label(), sigma.get_label()) == ("φ_z", "σ_z")
    assert phi.get_alpha() < 1 and sigma.get_color() != phi.get_color()
