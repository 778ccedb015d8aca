"""The removal map's face lattice against a finer one: a convergence check of the sampling.

    python3 scripts/removal_lattice.py SCENARIO [--duration 40] [--out DIR]

runs SCENARIO's first seconds with its removal map (`--removal`) three times: as the map
samples (a lattice half a grid cell apart, each point's square shared among the cells it
overlaps), as it sampled before (the lattice that tiled the face, side/n apart with n the
even count at most half a cell apart: 44 rows 0.977 mm apart on the 43 mm face, each point
in one cell, a triangle that holds none at its centroid), and with a lattice four times
finer as the reference; then prints each map's L2 difference from the reference over the
treated cells (where the reference removed more than a tenth
of its largest depth in the region) and its volume's. docs/removal.md, "The face's
lattice", has what it measured.
"""

import argparse
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _run_one(kind: str, scenario: str, duration: float, out: Path):
    """In this process: the run with the sampling `kind` (shipped, earlier, fine)."""
    sys.path.insert(0, str(ROOT))
    import drake_polish.core.preston as preston
    import drake_polish.systems.removal as removal
    from drake_polish.cli import main

    def tiling(side, spacing):
        n = max(1, int(math.ceil(side / spacing - 1e-9)))
        n += n % 2
        return preston.FaceLattice(float(side), n, side / n)

    if kind == "earlier":
        # The numpy path: the compiled one's disk cache holds the slivers' sampling built in.
        os.environ["DRAKE_POLISH_REMOVAL_KERNEL"] = "numpy"
        import drake_polish.core.preston_kernel as kernel
        removal.face_lattice = tiling
        # Each point in one cell: the update's spread (its sixth argument) taken away.
        for module, name in ((removal, "patch_update"), (kernel, "patch_update")):
            def unspread(*args, _update=getattr(module, name)):
                return _update(*args[:5], 0.0, *args[6:])
            setattr(module, name, unspread)

        # And a triangle the lattice misses whole at its centroid (before it is compiled).
        def centroid(corners, plane, pitch, bary, fraction):
            return 1
        kernel.sliver_samples = preston.sliver_samples = centroid
    elif kind == "fine":
        removal.face_lattice = lambda side, spacing: preston.face_lattice(side, spacing / 4)
    sys.argv = ["drake-polish", "run", scenario, "--removal", "--no-recording",
                "--duration", str(duration), "--out", str(out)]
    return main()


def _compare(folders: dict):
    reference = np.load(folders["fine"] / "removal.npz")
    h_ref, region = reference["depth_m"], reference["region"]
    treated = region & (h_ref > 0.1 * h_ref[region].max())
    for kind in ("shipped", "earlier"):
        h = np.load(folders[kind] / "removal.npz")["depth_m"]
        l2 = np.sqrt(np.sum((h - h_ref)[treated] ** 2) / np.sum(h_ref[treated] ** 2))
        worst = np.abs(h - h_ref)[treated].max() / h_ref[treated].mean()
        print(f"{kind:8s} sampling: L2 difference from the fine one {100 * l2:.2f} %, "
              f"volume {100 * (h.sum() / h_ref.sum() - 1):+.3f} %, worst cell "
              f"{100 * worst:.1f} % of the mean")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenario")
    parser.add_argument("--duration", type=float, default=40.0)
    parser.add_argument("--out", type=Path, default=None)
    parser.add_argument("--one", choices=("shipped", "earlier", "fine"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        return _run_one(args.one, args.scenario, args.duration, args.out)
    out = args.out or Path(tempfile.mkdtemp(prefix="removal_lattice_"))
    folders = {kind: out / kind for kind in ("shipped", "earlier", "fine")}
    for kind, folder in folders.items():
        subprocess.run([sys.executable, __file__, args.scenario, "--one", kind, "--duration",
                        str(args.duration), "--out", str(folder)], check=True)
    _compare(folders)
    return 0


if __name__ == "__main__":
    sys.exit(main())
