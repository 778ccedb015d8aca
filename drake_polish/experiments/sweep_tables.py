"""A sweep's tables and figures: runs.csv, summary.md and plots/, from the runs' metrics."""

import csv
import io
import itertools
from pathlib import Path
from typing import Any, Dict, List

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from drake_polish.experiments.sweep_spec import Sweep, SweepRun, safe_name

# The summary's metrics and which way is worse.
SUMMARY_METRICS = [("contact_fraction", min), ("contact_losses", max),
                   ("force_rms_error_N", max), ("force_max_abs_error_N", max),
                   ("sliding_fraction", min), ("tilt_rms_deg", max), ("xy_rms_mm", max),
                   ("accel_z_rms", max), ("gain.max", max)]
PLOT_METRICS = ["contact_losses", "force_rms_error_N", "sliding_fraction",
                "contact_fraction", "force_max_abs_error_N", "tilt_rms_deg"]
HEATMAP_METRICS = ["contact_losses", "force_rms_error_N", "sliding_fraction"]
NOT_METRICS = ("description", "source", "warnings", "phases", "gain", "removal", "path")
FINISHED = ("completed", "aborted")


def flatten_metrics(metrics: dict) -> Dict[str, Any]:
    """The scalar metrics of a metrics.json, flat: gain.min, phase.<name>.<metric>, ..."""
    row = {}
    for key, value in metrics.items():
        if key in NOT_METRICS:
            continue
        if isinstance(value, (int, float, str, bool)) or value is None:
            row[key] = value
    for key, value in (metrics.get("gain") or {}).items():
        row[f"gain.{key}"] = value
    for key, value in (metrics.get("removal") or {}).items():
        row[f"removal.{key}"] = value
    for phase in metrics.get("phases") or []:
        for key, value in phase.items():
            if key in ("name", "t0", "t1"):
                continue
            if key == "gain" and isinstance(value, dict):
                for k, v in value.items():
                    row[f"phase.{phase['name']}.gain.{k}"] = v
            elif isinstance(value, (int, float, str, bool)) or value is None:
                row[f"phase.{phase['name']}.{key}"] = value
    return row


def sweep_rows(sweep: Sweep, runs: List[SweepRun], results: Dict[str, dict]) -> List[dict]:
    rows = []
    for run in runs:
        if run.name not in results:
            continue
        metrics = results[run.name]
        row = {axis.name: run.labels[axis.name] for axis in sweep.axes}
        row.update(run=run.name, status=metrics.get("status"), reason=metrics.get("reason", ""))
        # An axis' column keeps its name (a metric of the same name, e.g. law, gives way).
        row.update({k: v for k, v in flatten_metrics(metrics).items()
                    if k not in row and k not in ("status", "reason")})
        rows.append(row)
    return rows


def write_table(path: Path, rows: List[dict]):
    """DIR/runs.csv: one row per run, every column any row has (written, then renamed)."""
    columns = []
    for row in rows:
        for key in row:
            if key not in columns:
                columns.append(key)
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns, extrasaction="ignore")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: ("" if v is None else v) for k, v in row.items()})
    tmp = Path(path).with_suffix(".csv.tmp")
    tmp.write_text(buffer.getvalue())
    tmp.rename(path)


def summary_table(sweep: Sweep, rows: List[dict]) -> str:
    """DIR/summary.md: the runs grouped by the axes other than seed, mean and worst."""
    group_axes = [a.name for a in sweep.axes if not a.is_seed]
    groups: Dict[tuple, List[dict]] = {}
    for row in rows:
        groups.setdefault(tuple(row[a] for a in group_axes), []).append(row)
    header = group_axes + ["runs", "finished"] + [f"{m} mean / worst" for m, _ in
                                                   SUMMARY_METRICS]
    lines = [f"# {sweep.name}", "", sweep.description, "",
             "Mean and worst over the seeds (worst: the largest error, the smallest "
             "fraction).", "",
             "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for key, members in groups.items():
        finished = [r for r in members if r.get("status") in FINISHED]
        cells = list(key) + [str(len(members)), str(len(finished))]
        for metric, worst in SUMMARY_METRICS:
            values = [r[metric] for r in finished if isinstance(r.get(metric), (int, float))]
            cells.append(f"{sum(values) / len(values):.4g} / {worst(values):.4g}" if values
                         else "n/a")
        lines.append("| " + " | ".join(cells) + " |")
    failed = [r for r in rows if r.get("status") not in FINISHED]
    if failed:
        lines += ["", "Runs that did not finish:", ""]
        lines += [f"- {r['run']}: {r.get('status')}: {r.get('reason', '')}" for r in failed]
    return "\n".join(lines) + "\n"


def write_plots(sweep: Sweep, rows: List[dict], plot_dir: Path) -> List[Path]:
    """One non-seed value axis: each metric against it, a line per variant, the spread over
    seeds; two: a heat map per variant; none: a bar per variant."""
    finished = [r for r in rows if r.get("status") in FINISHED]
    if not finished:
        return []
    plot_dir.mkdir(parents=True, exist_ok=True)
    variants = [a for a in sweep.axes if a.kind == "variants" and not a.is_seed]
    values = [a for a in sweep.axes if a.kind == "values" and not a.is_seed]
    combos = list(itertools.product(*[a.labels for a in variants])) or [()]

    def select(combo):
        return [r for r in finished if all(r[a.name] == c for a, c in zip(variants, combo))]

    def label(combo):
        return ", ".join(combo) or sweep.name
    written = []
    if len(values) == 1:
        axis = values[0]
        try:
            xs = [float(v) for v in axis.values]
        except (TypeError, ValueError):
            xs = list(range(len(axis.values)))
        for metric in PLOT_METRICS:
            fig = Figure(figsize=(7, 4.2), constrained_layout=True)
            FigureCanvasAgg(fig)
            ax = fig.subplots()
            for combo in combos:
                members = select(combo)
                stats = []
                for x, lab in zip(xs, axis.labels):
                    vals = [r[metric] for r in members if r[axis.name] == lab and
                            isinstance(r.get(metric), (int, float))]
                    if vals:
                        stats.append((x, np.mean(vals), min(vals), max(vals)))
                if stats:
                    x, mean, lo, hi = map(np.array, zip(*stats))
                    line, = ax.plot(x, mean, marker="o", label=label(combo))
                    ax.fill_between(x, lo, hi, color=line.get_color(), alpha=0.2)
            ax.set_xlabel(axis.path or axis.name)
            if xs == list(range(len(axis.values))):
                ax.set_xticks(xs, axis.labels)
            ax.set_ylabel(metric)
            ax.grid(alpha=0.3)
            if ax.get_legend_handles_labels()[0]:  # no line when no run has the metric
                ax.legend(fontsize=8)
            ax.set_title(f"{sweep.name}: {metric} (line: mean over seeds; band: min-max)")
            path = plot_dir / f"{metric}.png"
            fig.savefig(path, dpi=110)
            written.append(path)
    elif len(values) == 2:
        ax_x, ax_y = values
        for combo in combos:
            members = select(combo)
            for metric in HEATMAP_METRICS:
                grid = np.full((len(ax_y.labels), len(ax_x.labels)), np.nan)
                for i, ly in enumerate(ax_y.labels):
                    for j, lx in enumerate(ax_x.labels):
                        vals = [r[metric] for r in members if r[ax_x.name] == lx and
                                r[ax_y.name] == ly and isinstance(r.get(metric), (int, float))]
                        if vals:
                            grid[i, j] = np.mean(vals)
                fig = Figure(figsize=(6.5, 5), constrained_layout=True)
                FigureCanvasAgg(fig)
                ax = fig.subplots()
                image = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
                ax.set_xticks(range(len(ax_x.labels)), ax_x.labels)
                ax.set_yticks(range(len(ax_y.labels)), ax_y.labels)
                ax.set_xlabel(ax_x.path or ax_x.name)
                ax.set_ylabel(ax_y.path or ax_y.name)
                for i in range(grid.shape[0]):
                    for j in range(grid.shape[1]):
                        if np.isfinite(grid[i, j]):
                            ax.text(j, i, f"{grid[i, j]:.3g}", ha="center", va="center",
                                    color="w", fontsize=8)
                fig.colorbar(image, ax=ax, label=f"{metric} (mean over seeds)")
                ax.set_title(f"{sweep.name}: {label(combo)}")
                path = plot_dir / f"heatmap_{safe_name(label(combo))}_{metric}.png"
                fig.savefig(path, dpi=110)
                written.append(path)
    elif variants:
        for metric in PLOT_METRICS:
            fig = Figure(figsize=(7, 4.2), constrained_layout=True)
            FigureCanvasAgg(fig)
            ax = fig.subplots()
            for k, combo in enumerate(combos):
                vals = [r[metric] for r in select(combo) if isinstance(r.get(metric),
                                                                       (int, float))]
                if vals:
                    ax.bar(k, np.mean(vals), color="tab:blue", alpha=0.7)
                    ax.errorbar(k, np.mean(vals), yerr=[[np.mean(vals) - min(vals)],
                                                        [max(vals) - np.mean(vals)]],
                                color="k", capsize=4)
            ax.set_xticks(range(len(combos)), [label(c) for c in combos])
            ax.set_ylabel(metric)
            ax.grid(alpha=0.3, axis="y")
            ax.set_title(f"{sweep.name}: {metric} (bar: mean over seeds; bar: min-max)")
            path = plot_dir / f"{metric}.png"
            fig.savefig(path, dpi=110)
            written.append(path)
    return written
