"""The removal study's tables for docs/removal.md, from a finished sweep's runs.csv.

    python3 scripts/removal_tables.py results/removal_by_law      # part x law
    python3 scripts/removal_tables.py results/removal_spacing     # spacing

Prints one markdown table per value of the sweep's first axis but the last (a part), with
the last axis (the law, or the spacing) as rows: the removal's non-uniformity, peak to
valley, coverage and mean depth beside the force error over the path phase, and each row's
rank by the removal's uniformity and by the force error, so that whether the two agree is
read off the table (and said below it as Spearman's rank correlation).
"""

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

COLUMNS = [  # (runs.csv column, header, format)
    ("removal.uniformity_rms_pct", "non-uniformity std/mean (%)", "{:.1f}"),
    ("removal.pv_um", "peak to valley (µm)", "{:.2f}"),
    ("removal.coverage_pct", "coverage (%)", "{:.1f}"),
    ("removal.mean_depth_um", "mean depth (µm)", "{:.3f}"),
    ("phase.path.force_rms_error_N", "force RMS, path (N)", "{:.2f}"),
    ("phase.path.force_max_abs_error_N", "force max, path (N)", "{:.2f}"),
    ("phase.path.contact_fraction", "contact fraction, path", "{:.3f}"),
    ("phase.path.tilt_rms_deg", "tilt RMS, path (deg)", "{:.2f}"),
]


def number(row, key):
    try:
        return float(row[key])
    except (KeyError, ValueError):
        return float("nan")


def ranks(values, finished):
    """1 for the smallest among the finished runs; None for a run that did not finish (its
    figures are of part of the path, not comparable)."""
    order = sorted((i for i in range(len(values)) if finished[i] and not np.isnan(values[i])),
                   key=lambda i: values[i])
    out = [None] * len(values)
    for rank, i in enumerate(order, start=1):
        out[i] = rank
    return out


def spearman(a, b):
    pairs = [(x, y) for x, y in zip(a, b) if x is not None and y is not None]
    if len(pairs) < 3:
        return float("nan")
    x, y = np.array(pairs, float).T
    return float(np.corrcoef(x, y)[0, 1])


def tables(folder: Path) -> str:
    rows = list(csv.DictReader((folder / "runs.csv").open()))
    if not rows:
        raise SystemExit(f"{folder}/runs.csv: no runs")
    axes = list(rows[0].keys())[:list(rows[0].keys()).index("run")]
    group_axes, row_axis = axes[:-1], axes[-1]
    groups = {}
    for row in rows:
        groups.setdefault(tuple(row[a] for a in group_axes), []).append(row)
    out = []
    for key, members in groups.items():
        if group_axes:
            out.append("**" + ", ".join(f"{a} = {v}" for a, v in zip(group_axes, key)) + "**\n")
        uniform = [number(r, "removal.uniformity_rms_pct") for r in members]
        force = [number(r, "phase.path.force_rms_error_N") for r in members]
        finished = [r["status"] == "completed" for r in members]
        by_removal, by_force = ranks(uniform, finished), ranks(force, finished)
        out.append("| " + row_axis + " | status | " + " | ".join(h for _, h, _ in COLUMNS)
                   + " | rank by removal | rank by force |")
        out.append("|" + "---|" * (len(COLUMNS) + 4))
        for r, ru, rf in zip(members, by_removal, by_force):
            cells = []
            for column, _, form in COLUMNS:
                value = number(r, column)
                cells.append("n/a" if np.isnan(value) else form.format(value))
            status = r["status"] + (f" ({r['reason']})" if r.get("reason") else "")
            out.append(f"| {r[row_axis]} | {status} | " + " | ".join(cells)
                       + f" | {ru or '—'} | {rf or '—'} |")
        rho = spearman(by_removal, by_force)
        n = sum(finished)
        out.append(f"\nSpearman's rank correlation of the two orders over the {n} finished "
                   f"runs: {rho:+.2f}.\n" if not np.isnan(rho) else
                   f"\n{n} finished runs: too few to rank.\n")
    return "\n".join(out)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep", type=Path, help="a finished sweep's folder (runs.csv)")
    args = parser.parse_args(argv)
    if not (args.sweep / "runs.csv").is_file():
        print(f"{args.sweep}: no runs.csv (not a sweep's folder)", file=sys.stderr)
        return 2
    print(tables(args.sweep))
    return 0


if __name__ == "__main__":
    sys.exit(main())
