"""A dwell plan's figures (drake_polish.runs.dwell): the press along the path, planned and
achieved, for every iteration; and the target, predicted, simulated and residual maps of
one, side by side."""

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from drake_polish.core.dwell import residual_figures
from drake_polish.results.catalogue import metric


def plot_dwell_force(plans, pressed, path: Path, title: str) -> Path:
    """The press (N) along the path's arc length: each iteration's plan (a line) and the
    filtered sensor's press (thin, same colour)."""
    fig = Figure(figsize=(10.0, 4.5), constrained_layout=True)
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    colours = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown"]
    for k, (plan, (s, press)) in enumerate(zip(plans, pressed)):
        colour = colours[k % len(colours)]
        if s.size:
            ax.plot(s, press, color=colour, lw=0.4, alpha=0.5)
        ax.plot(plan.knots, plan.force, color=colour, lw=1.6,
                label=f"iteration {k}: planned (thin: achieved)")
    ax.axhline(plans[0].nominal_force, color="0.4", ls="--", lw=0.8,
               label=f"|Fz,ref| {plans[0].nominal_force:g} N")
    ax.set_xlabel("arc length along the path, from the engagement (m)")
    ax.set_ylabel("press (N)")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"{title}: the press along the path", fontsize=10)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    return path


def plot_dwell_maps(plan, simulated: np.ndarray, path: Path, title: str) -> Path:
    """Four maps over the region's bounding box (µm): the target, the model's prediction,
    the simulated removal and the residual (simulated − target, its mean taken off)."""
    region = plan.region
    rows, cols = np.flatnonzero(region.any(axis=1)), np.flatnonzero(region.any(axis=0))
    box = (slice(rows[0], rows[-1] + 1), slice(cols[0], cols[-1] + 1))
    x, y = plan.x_m[box[1]] * 1e3, plan.y_m[box[0]] * 1e3
    inside = region[box]
    residual = simulated - plan.target
    residual = residual - residual[region].mean()
    maps = [("target", plan.target), ("predicted (model)", plan.predicted),
            ("simulated", simulated), ("residual (mean off)", residual)]
    fig = Figure(figsize=(16.0, 4.6), constrained_layout=True)
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, 4)
    depth_lo = min(float(m[box][inside].min()) for _, m in maps[:3]) * 1e6
    depth_hi = max(float(m[box][inside].max()) for _, m in maps[:3]) * 1e6
    extent = (x[0], x[-1], y[0], y[-1])
    for k, (ax, (name, values)) in enumerate(zip(axes, maps)):
        shown = np.where(inside, values[box] * 1e6, np.nan)
        if k < 3:
            image = ax.imshow(shown, extent=extent, origin="lower", cmap="viridis",
                              vmin=depth_lo, vmax=depth_hi, interpolation="nearest")
        else:
            bound = float(np.nanmax(np.abs(shown))) or 1.0
            image = ax.imshow(shown, extent=extent, origin="lower", cmap="RdBu_r",
                              vmin=-bound, vmax=bound, interpolation="nearest")
        fig.colorbar(image, ax=ax, shrink=0.75, label="µm")
        ax.set_title(name, fontsize=10)
        ax.set_xlabel("x (mm)")
        ax.set_aspect("equal")
    axes[0].set_ylabel("y (mm)")
    figures = residual_figures(simulated, plan.target, region)
    text = ", ".join(f"{m.label} {m.text(figures[m.key.split('.', 1)[1]])} {m.unit}"
                     for m in (metric("removal.residual_rms_um"),
                               metric("removal.residual_pv_um"),
                               metric("removal.mean_error_pct")))
    fig.suptitle(f"{title}\n{text}", fontsize=10)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    return path
