"""Figures of a polishing run, laid out like the paper's Figs. 6, 8, 10, 11 and 12."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from drake_polish.experiments.metrics import reengagement_indices, sliding_mask  # noqa: E402

DARK_BLUE, LIGHT_CYAN, RED = "#1f3f99", "#66d9ef", "#cc2222"


def plot_constraints(times, log, path: Path, title: str, sliding_mode: bool = True):
    """φ_i (dark blue) and σ_i (light cyan) for z, α, β; commutation; the switching gain u_z⁺
    (the sliding mode) or the commanded acceleration along the tool axis (a baseline)."""
    fig, axes = plt.subplots(5, 1, figsize=(10, 11), sharex=True)
    labels = [("z", "N"), ("α", "N·m"), ("β", "N·m")]
    for i, (name, unit) in enumerate(labels):
        ax = axes[i]
        ax.plot(times, log["sigma"][i], color=LIGHT_CYAN, lw=1.0, label=f"σ_{name}")
        ax.plot(times, log["phi"][i], color=DARK_BLUE, lw=0.6, label=f"φ_{name}")
        ax.set_ylabel(f"{name} ({unit})")
        ax.legend(loc="upper right", fontsize=8)
        ax.grid(alpha=0.3)
    axes[3].step(times, np.sign(log["phi"][0]), where="post", color=DARK_BLUE, lw=0.4)
    sliding = sliding_mask(log["phi"][0])
    axes[3].fill_between(times, -1.2, 1.2, where=~sliding & (log["engaged"][0] > 0),
                         color=RED, alpha=0.25, step="post", label="no crossing in 2 samples")
    for i in range(5):
        mark_reengagements(axes[i], times, log, label=(i == 0))
    axes[3].set_ylabel("sign(φ_z)")
    axes[3].set_ylim(-1.3, 1.3)
    axes[3].legend(loc="upper right", fontsize=8)
    if sliding_mode or "level1_acceleration" not in log:
        axes[4].plot(times, log["switching_gain"][0], color=DARK_BLUE)
        axes[4].set_ylabel("u_z⁺ = W̄_z·u⁺ (m/s)")
    else:
        axes[4].plot(times, log["level1_acceleration"][0], color=DARK_BLUE, lw=0.6)
        axes[4].set_ylabel("a_z asked (m/s²)")
    axes[4].set_xlabel("time (s)")
    axes[4].grid(alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def mark_reengagements(ax, times, log, label=True):
    """A dashed line at each re-engagement, and the off-contact spans shaded."""
    engaged = log["engaged"][0] > 0
    if not engaged.any():
        return
    after_first = times >= times[np.argmax(engaged)]
    off = after_first & ~engaged
    if off.any():
        ax.fill_between(times, 0, 1, where=off, transform=ax.get_xaxis_transform(),
                        color="0.6", alpha=0.3, step="post",
                        label="re-approaching" if label else None)
    for i, t in enumerate(times[reengagement_indices(engaged)]):
        ax.axvline(t, color="0.3", ls="--", lw=0.8,
                   label="re-engaged" if label and i == 0 else None)


def plot_force(times, log, fz_ref, path: Path, title: str):
    """The filtered normal force against its reference; re-engagements marked."""
    fig, ax = plt.subplots(figsize=(10, 3.5))
    ax.plot(times, log["wrench"][2], color=DARK_BLUE, lw=0.7, label="Fz (filtered sensor)")
    ax.axhline(fz_ref, color=RED, lw=1.5, label="Fz,ref")
    mark_reengagements(ax, times, log)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("N")
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(alpha=0.3)
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_pose(times, log, path: Path, title: str):
    """Like Fig. 11: tool position with the x, y references; orientation α, β, γ."""
    pose, ref = log["pose"], log["pose_ref"]
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    axes[0].plot(times, ref[0], color=RED, lw=2.5, label="x_ref")
    axes[0].plot(times, ref[1], color="#ff9999", lw=2.5, label="y_ref")
    axes[0].plot(times, pose[0], "k-", lw=0.8, label="x")
    axes[0].plot(times, pose[1], "k--", lw=0.8, label="y")
    axes[0].plot(times, pose[2], "k:", lw=0.8, label="z")
    axes[0].set_ylabel("m (base frame)")
    axes[0].legend(loc="upper right", fontsize=8, ncol=5)
    angles = np.unwrap(pose[3:6], axis=1)
    axes[1].plot(times, angles[0], "k-", lw=0.8, label="α")
    axes[1].plot(times, angles[1], "k--", lw=0.8, label="β")
    axes[1].plot(times, angles[2], "k:", lw=0.8, label="γ")
    axes[1].set_ylabel("rad")
    axes[1].set_xlabel("time (s)")
    axes[1].legend(loc="upper right", fontsize=8, ncol=3)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_path(times, log, path: Path, title: str):
    """Like Fig. 12: the tool path (thin blue) and the reference (thick red), 3D and top."""
    pose, ref = log["pose"], log["pose_ref"]
    engaged = log["engaged"][0] > 0
    fig = plt.figure(figsize=(11, 5))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax3.plot(ref[0, engaged], ref[1, engaged], ref[2, engaged], color=RED, lw=2.5)
    ax3.plot(pose[0], pose[1], pose[2], color=DARK_BLUE, lw=0.6)
    ax3.set_xlabel("x (m)")
    ax3.set_ylabel("y (m)")
    ax3.set_zlabel("z (m)")
    ax2 = fig.add_subplot(1, 2, 2)
    ax2.plot(ref[0, engaged], ref[1, engaged], color=RED, lw=2.5, label="reference")
    ax2.plot(pose[0], pose[1], color=DARK_BLUE, lw=0.6, label="tool")
    ax2.set_aspect("equal")
    ax2.set_xlabel("x (m)")
    ax2.set_ylabel("y (m)")
    ax2.legend(fontsize=8)
    ax2.grid(alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_plots(times, log, fz_ref, plots_dir: Path, title: str, sliding_mode: bool = True):
    """Writes every figure of a run into plots_dir; returns their paths."""
    plots_dir.mkdir(parents=True, exist_ok=True)
    paths = {
        "constraints": plots_dir / "constraints.png",
        "force": plots_dir / "force.png",
        "pose": plots_dir / "pose.png",
        "path": plots_dir / "path.png",
    }
    plot_constraints(times, log, paths["constraints"], title, sliding_mode)
    plot_force(times, log, fz_ref, paths["force"], title)
    plot_pose(times, log, paths["pose"], title)
    plot_path(times, log, paths["path"], title)
    return paths
