"""What the sheet asks of Level 1 in a run: the numbers behind the README's FSG analysis.

Reads DIR/log.npz of a polishing run and prints, over a time window (default: the lifted
corner, 30-70 s): the support's stiffness under the tool, the speed at which the surface
gives way under the reference force, 15 N · d(1/k)/dt, against the fixed switching
authority W̄z·u⁺, and the tool's acceleration along its axis (0.2 s moving average)
against W̄z·u⁺/Kc.

    python scripts/sliding_condition.py results/comparison_fsg
"""

import argparse
from pathlib import Path

import numpy as np

from drake_polish.systems.plate_support import SupportState


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", help="a results folder (holding log.npz)")
    parser.add_argument("--t0", type=float, default=30.0)
    parser.add_argument("--t1", type=float, default=70.0)
    parser.add_argument("--force", type=float, default=15.0, help="|Fz,ref| (N)")
    parser.add_argument("--gain", type=float, default=0.0084, help="W̄z·u⁺ (m/s)")
    parser.add_argument("--kc", type=float, default=0.15, help="Kc (s)")
    args = parser.parse_args()
    log = np.load(Path(args.run) / "log.npz")
    t = log["time"]
    Ts = float(np.median(np.diff(t)))
    window = (t > args.t0) & (t < args.t1)
    k = SupportState(log["support_state"]).stiffness
    yield_speed = np.abs(np.gradient(args.force / k, Ts))
    n = max(1, int(round(0.2 / Ts)))
    z = np.convolve(log["pose"][2], np.ones(n) / n, mode="same")
    z_ddot = np.abs(np.gradient(np.gradient(z, Ts), Ts))
    print(f"support stiffness under the tool: {k[window].min():.0f} .. {k[window].max():.0f} N/m")
    print(f"surface gives way at up to {yield_speed[window].max() * 1e3:.2f} mm/s "
          f"(switching authority W̄z·u⁺ = {args.gain * 1e3:.2f} mm/s)")
    print(f"tool acceleration along its axis up to {z_ddot[window].max():.4f} m/s² "
          f"(authority W̄z·u⁺/Kc = {args.gain / args.kc:.4f} m/s²)")


if __name__ == "__main__":
    main()
