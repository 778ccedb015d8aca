"""Writes diagrams/maps/figure_error.npz: the form error dwell_figure_flat.yaml corrects.

A smooth bump (a Gaussian, 30 mm wide along the passes and 80 mm across them) plus a tilt
along x, as depth to remove (m, >= 0, the least 0) on a 5 mm grid over the middle 200 mm
of the flat plate (part frame): about 0.5 µm peak to valley over the scenario's region.

    python scripts/make_figure_error_map.py [OUT]
"""

import sys
from pathlib import Path

import numpy as np


def figure_error(x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
    X, Y = np.meshgrid(x_m, y_m)
    bump = 0.30e-6 * np.exp(-0.5 * (((X - 0.02) / 0.03) ** 2 + ((Y + 0.01) / 0.08) ** 2))
    tilt = 0.20e-6 * (X / 0.086)
    depth = bump + tilt
    return depth - depth.min()


def main():
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else \
        Path(__file__).resolve().parents[1] / "diagrams" / "maps" / "figure_error.npz"
    x_m = np.round(np.arange(-0.1, 0.1 + 1e-9, 0.005), 6)
    y_m = x_m.copy()
    depth = figure_error(x_m, y_m)
    out.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(out, depth_m=depth, x_m=x_m, y_m=y_m)
    inner = np.abs(x_m) <= 0.086
    region = depth[np.ix_(inner, inner)]
    print(f"{out}: {depth.shape}, PV over |x|, |y| <= 86 mm "
          f"{(region.max() - region.min()) * 1e6:.3f} µm")


if __name__ == "__main__":
    main()
