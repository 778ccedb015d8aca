"""Sweeps: a grid of scenario variants, run on Dask's distributed scheduler, resumably.

A sweep file (`kind: sweep`) names a base scenario, overrides merged into every run, and
axes; every combination of every axis' entries is one run:

    kind: sweep
    name: law_by_seed
    base: comparison_asg          # a scenario file, relative to this file, or a shipped name
    overrides: {duration: 40}     # merged into every run (same nested form as a scenario)
    axes:
      law:                        # named variants: each a partial scenario merged over it
        FSG: {controller: {switching_gain: {law: FSG}}}
        ASG: {controller: {switching_gain: {law: M5, adapt: weights, mu: 0.02}}}
      seed: {path: seed, values: [1, 2, 3]}   # one key (dotted path), a list of values

The pieces, data in and data out:

* `load_sweep(path)` reads the file; `Sweep.runs()` resolves it to SweepRuns (a readable
  unique name, the axis values, the scenario data, a hash of that data); `check_runs`
  types and checks every run like a scenario file before anything is submitted.
* `run_one(spec)` is what a Dask worker calls: scenario data in (plain data: it pickles,
  and the worker needs no file of the client's), the run's metrics and files out (bytes,
  so that a remote worker needs no shared disk).
* `run_sweep` submits, collects with `as_completed`, and writes DIR/runs/<run>/ (through a
  temporary folder renamed when complete), DIR/runs.csv (rewritten as runs finish),
  DIR/sweep.yaml, DIR/summary.md and DIR/plots/.
"""

import csv
import dataclasses
import hashlib
import io
import itertools
import json
import math
import os
import re
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Dict, List, Optional

import yaml

from drake_polish.errors import OutputExistsError, ScenarioError

SWEEP_KEYS = ("kind", "name", "description", "base", "overrides", "axes", "map")
# One thread per worker, and no BLAS/OpenMP threads of their own: each run is one core.
SINGLE_THREAD_ENVIRONMENT = {name: "1" for name in (
    "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "VECLIB_MAXIMUM_THREADS",
    "NUMEXPR_NUM_THREADS")}
# The summary's metrics and which way is worse.
SUMMARY_METRICS = [("contact_fraction", min), ("contact_losses", max),
                   ("force_rms_error_N", max), ("force_max_abs_error_N", max),
                   ("sliding_fraction", min), ("tilt_rms_deg", max), ("xy_rms_mm", max),
                   ("accel_z_rms", max), ("gain.max", max)]
PLOT_METRICS = ["contact_losses", "force_rms_error_N", "sliding_fraction",
                "contact_fraction", "force_max_abs_error_N", "tilt_rms_deg"]
HEATMAP_METRICS = ["contact_losses", "force_rms_error_N", "sliding_fraction"]
NOT_METRICS = ("description", "source", "warnings", "phases", "gain")
FINISHED = ("completed", "aborted")


@dataclasses.dataclass
class Axis:
    """One axis: its entries' labels (for names and columns) and the data each merges in."""
    name: str
    kind: str                   # "variants" or "values"
    labels: List[str]
    values: List[Any]           # the variant's name, or the value
    settings: List[dict]        # what each entry merges into the scenario data
    path: Optional[str] = None

    @property
    def is_seed(self) -> bool:
        return self.name == "seed" or self.path == "seed"


@dataclasses.dataclass
class SweepRun:
    """One resolved run."""
    name: str
    axes: Dict[str, Any]
    labels: Dict[str, str]
    data: dict
    hash: str


@dataclasses.dataclass
class Sweep:
    """A sweep file, read."""
    source: str
    name: str
    description: str
    base: str
    base_data: dict
    overrides: dict
    axes: List[Axis]
    map: Optional[Any] = None   # experiments.maps.MapSpec: what DIR/map.md reports

    def runs(self, duration: Optional[float] = None) -> List[SweepRun]:
        """Every combination of every axis' entries (the first axis varies slowest)."""
        from drake_polish.scenario import resolve_part_file
        runs, names = [], set()
        base = merge(self.base_data, self.overrides)
        for combination in itertools.product(*[range(len(a.labels)) for a in self.axes]):
            data = base
            for axis, i in zip(self.axes, combination):
                data = merge(data, axis.settings[i])
            # A part's file named by the overrides or an axis: relative to the sweep file.
            data = resolve_part_file(data, Path(self.source).parent)
            if duration is not None:
                data = merge(data, {"duration": float(duration)})
            labels = {a.name: a.labels[i] for a, i in zip(self.axes, combination)}
            digest = run_hash(data)
            name = "__".join(f"{_safe(k)}={_safe(v)}" for k, v in labels.items()) or "run"
            if name in names:
                name = f"{name}-{digest[:8]}"
            names.add(name)
            runs.append(SweepRun(name, {a.name: a.values[i] for a, i in
                                        zip(self.axes, combination)}, labels, data, digest))
        return runs

    def resolved(self, runs: List[SweepRun]) -> dict:
        """The sweep as resolved, for DIR/sweep.yaml."""
        return {"kind": "sweep", "name": self.name, "description": self.description,
                "source": self.source, "base": self.base, "overrides": self.overrides,
                "axes": {a.name: ({"path": a.path, "values": a.values} if a.kind == "values"
                                  else dict(zip(a.labels, a.settings))) for a in self.axes},
                "map": dataclasses.asdict(self.map) if self.map is not None else None,
                "runs": [{"run": r.name, "axes": r.axes, "hash": r.hash} for r in runs]}


def merge(a, b):
    """b merged into a (dicts key by key, anything else replaced); neither is changed."""
    if isinstance(a, dict) and isinstance(b, dict):
        out = dict(a)
        for key, value in b.items():
            out[key] = merge(a[key], value) if key in a else _copy(value)
        return out
    return _copy(b)


def _copy(value):
    return json.loads(json.dumps(value))


def set_path(path: str, value) -> dict:
    """The partial scenario data that sets the dotted `path` to `value`."""
    data = value
    for key in reversed(path.split(".")):
        data = {key: data}
    return data


def run_hash(data: dict) -> str:
    """What identifies a run for --resume: a hash of its resolved scenario data."""
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _safe(text) -> str:
    return re.sub(r"[^A-Za-z0-9._+-]+", "_", str(text)).strip("_") or "_"


def _label(value) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def load_sweep(path: Path) -> Sweep:
    """Reads a sweep file (ScenarioError naming the file and the key if it is malformed)."""
    from drake_polish.experiments.scenarios import resolve_scenario
    from drake_polish.scenario import data_kind, read_scenario_data
    from drake_polish.errors import UsageError
    path = Path(path)
    source = str(path)
    raw = read_scenario_data(path)

    def fail(key, value, why):
        raise ScenarioError(f"{value!r} {why}" if value is not None else why, file=source,
                            key=key, value=value)
    if raw.get("kind") != "sweep":
        fail("kind", raw.get("kind"), "is not a sweep (a sweep file says kind: sweep)")
    for key in raw:
        if key not in SWEEP_KEYS:
            fail(key, None, f"unknown key (known here: {', '.join(SWEEP_KEYS)})")
    name = raw.get("name", path.stem)
    if not isinstance(name, str) or not name:
        fail("name", name, "should be a non-empty string")
    if "base" not in raw or not isinstance(raw["base"], str):
        fail("base", raw.get("base"), "should name a scenario file or a shipped scenario")
    try:
        base_path = resolve_scenario(raw["base"], relative_to=path.parent)
    except UsageError as error:
        raise ScenarioError(error.reason, file=source, key="base", value=raw["base"]) from error
    base_data = read_scenario_data(base_path)
    if data_kind(base_data, str(base_path)) != "polishing":
        fail("base", raw["base"], "is not a polishing scenario")
    overrides = raw.get("overrides") or {}
    if not isinstance(overrides, dict):
        fail("overrides", overrides, "should be a mapping (the nested form of a scenario)")
    axes_data = raw.get("axes") or {}
    if not isinstance(axes_data, dict) or not axes_data:
        fail("axes", axes_data, "should be a mapping of at least one axis")
    axes = [_axis(name_, spec, fail) for name_, spec in axes_data.items()]
    from drake_polish.experiments.maps import map_spec
    spec = map_spec(raw.get("map"), source, [a.name for a in axes])
    return Sweep(source, name, str(raw.get("description", "")), str(base_path), base_data,
                 overrides, axes, spec)


def axes_from_resolved(resolved: dict) -> List[Axis]:
    """The axes of a DIR/sweep.yaml (labels as the sweep made them)."""
    axes = []
    for name, spec in (resolved.get("axes") or {}).items():
        if isinstance(spec, dict) and set(spec) == {"path", "values"}:
            values = list(spec["values"])
            axes.append(Axis(name, "values", [_label(v) for v in values], values,
                             [set_path(spec["path"], v) for v in values], spec["path"]))
        else:
            axes.append(Axis(name, "variants", [str(v) for v in spec], [str(v) for v in spec],
                             list(spec.values())))
    return axes


def _axis(name, spec, fail) -> Axis:
    key = f"axes.{name}"
    if not isinstance(spec, dict) or not spec:
        fail(key, spec, "should be a mapping: named variants, or {path: KEY, values: [...]}")
    if set(spec) == {"path", "values"}:
        path, values = spec["path"], spec["values"]
        if not isinstance(path, str) or not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*"
                                                        r"(\.[A-Za-z_][A-Za-z0-9_]*)*", path):
            fail(f"{key}.path", path, "should be a dotted key of the scenario (e.g. "
                                      "controller.switching_gain.mu)")
        if not isinstance(values, list) or not values:
            fail(f"{key}.values", values, "should be a non-empty list")
        labels = [_label(v) for v in values]
        if len(set(labels)) != len(labels):
            fail(f"{key}.values", values, "has repeated values")
        return Axis(name, "values", labels, list(values), [set_path(path, v) for v in values],
                    path)
    for variant, setting in spec.items():
        if not isinstance(setting, dict):
            fail(f"{key}.{variant}", setting, "should be a partial scenario (a mapping)")
    return Axis(name, "variants", [str(v) for v in spec], [str(v) for v in spec],
                list(spec.values()))


def check_runs(sweep: Sweep, runs: List[SweepRun]) -> None:
    """Types and checks every run like a scenario file; the first that cannot run raises a
    ScenarioError naming the sweep file, the axis, the value and the key."""
    from drake_polish.experiments.scenarios import scenario_from_data
    from drake_polish.scenario import resolve_part_file
    base = merge(sweep.base_data, sweep.overrides)

    def check(data, where):
        try:
            scenario_from_data(resolve_part_file(data, Path(sweep.source).parent), "")
        except ScenarioError as error:
            message = f"{where}: " + (f"{error.key}: " if error.key else "") + error.reason
            raise ScenarioError(message, file=sweep.source, key=None,
                                value=error.value) from error
    check(base, f"base {Path(sweep.base).name} with the overrides")
    # An axis' entry alone over the base names the axis and the value that break it ...
    for axis in sweep.axes:
        for label, setting in zip(axis.labels, axis.settings):
            check(merge(base, setting), f"axis {axis.name} = {label}")
    # ... and every combination is checked as it will run.
    for run in runs:
        check(run.data, "run " + ", ".join(f"{k} = {v}" for k, v in run.labels.items()))


# ---------------------------------------------------------------------------------------
# On a worker.

def run_one(spec: dict) -> dict:
    """Runs one sweep run where it is called (a Dask worker); returns its row and files.

    spec: {"name", "data" (scenario data), "source", "recording", "hash", "axes"}. A run that
    raises is "failed" with the exception's last line (and whatever it wrote), never an
    exception here: the sweep goes on.
    """
    for name, value in SINGLE_THREAD_ENVIRONMENT.items():
        os.environ.setdefault(name, value)
    import socket
    from drake_polish.experiments.run import RunOptions, run_scenario
    from drake_polish.experiments.scenarios import scenario_from_data
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="drake_polish_run_") as tmp:
        out = Path(tmp) / "run"
        try:
            loaded = scenario_from_data(spec["data"], spec["source"])
            metrics = run_scenario(loaded, out, RunOptions(
                recording=spec.get("recording", False), plots=False, progress_stream=None))
        except (Exception, KeyboardInterrupt) as error:  # noqa: BLE001 -- a failed run
            text = str(error).strip().splitlines()
            reason = text[-1] if text else type(error).__name__
            metrics = _read_json(out / "metrics.json") or {}
            metrics["status"] = "failed"
            metrics["reason"] = f"{type(error).__name__}: {reason}"
        files = {}
        if out.is_dir():
            for file in sorted(out.rglob("*")):
                if file.is_file():
                    files[str(file.relative_to(out))] = file.read_bytes()
    files["metrics.json"] = (json.dumps(metrics, indent=2, default=_json_default) + "\n").encode()
    return {"name": spec["name"], "hash": spec["hash"], "axes": spec["axes"],
            "metrics": metrics, "files": files, "host": socket.gethostname(),
            "pid": os.getpid(), "wall_s": time.perf_counter() - start}


def _json_default(value):
    try:
        return float(value)
    except (TypeError, ValueError):
        return str(value)


def _read_json(path: Path):
    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None


# ---------------------------------------------------------------------------------------
# On the client.

@dataclasses.dataclass
class SweepOptions:
    """How to run a sweep (what the `sweep` command's flags set).

    Attributes:
        workers: LocalCluster worker processes (default: the number of cores).
        scheduler: the address of an existing Dask scheduler (then no LocalCluster).
        resume: continue DIR: skip finished runs, rerun failed or missing ones.
        force: replace DIR.
        duration: simulated seconds of every run (None: the scenarios').
        recording: write each run's recording.html.
        progress_stream: where the progress line goes (None: nowhere).
        retries: Dask retries of a run whose task raised or whose worker died (>= 1).
    """
    workers: Optional[int] = None
    scheduler: Optional[str] = None
    resume: bool = False
    force: bool = False
    duration: Optional[float] = None
    recording: bool = False
    progress_stream: object = sys.stderr
    retries: int = 1


class _Progress:
    def __init__(self, total, stream):
        self.total, self.stream, self.start = total, stream, time.perf_counter()

    def update(self, done, failed, final=False):
        if self.stream is None:
            return
        elapsed = time.perf_counter() - self.start
        eta = elapsed / done * (self.total - done) if done else float("nan")
        width = 30
        filled = int(width * done / self.total) if self.total else width
        self.stream.write(f"\r  [{'#' * filled}{'.' * (width - filled)}] {done}/{self.total} "
                          f"runs, {failed} failed, elapsed {_clock(elapsed)}, "
                          f"ETA {_clock(eta)}  ")
        if final:
            self.stream.write("\n")
        self.stream.flush()


def _clock(seconds):
    if not math.isfinite(seconds):
        return "--:--"
    seconds = int(round(seconds))
    return f"{seconds // 60}:{seconds % 60:02d}"


def _finished_run(out_dir: Path, run: SweepRun) -> Optional[dict]:
    """The metrics of a run already in DIR with this run's hash and a finished status."""
    record = _read_json(out_dir / "runs" / run.name / "run.json")
    metrics = _read_json(out_dir / "runs" / run.name / "metrics.json")
    if record and metrics and record.get("hash") == run.hash and \
            metrics.get("status") in FINISHED:
        return metrics
    return None


def _write_run(out_dir: Path, result: dict):
    """A run's folder under DIR/runs: written beside it, renamed when complete."""
    runs = out_dir / "runs"
    target = runs / result["name"]
    tmp = Path(tempfile.mkdtemp(prefix=f".{result['name']}.", suffix=".tmp", dir=runs))
    for relative, content in result["files"].items():
        file = tmp / relative
        file.parent.mkdir(parents=True, exist_ok=True)
        file.write_bytes(content)
    (tmp / "run.json").write_text(json.dumps({
        "run": result["name"], "hash": result["hash"], "axes": result["axes"],
        "status": result["metrics"].get("status"), "host": result.get("host"),
        "wall_s": result.get("wall_s")}, indent=2, default=_json_default) + "\n")
    if target.exists():
        shutil.rmtree(target)
    tmp.rename(target)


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


def _rows(sweep: Sweep, runs: List[SweepRun], results: Dict[str, dict]) -> List[dict]:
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
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    import numpy as np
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
                path = plot_dir / f"heatmap_{_safe(label(combo))}_{metric}.png"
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


def _client(options: SweepOptions):
    """(client, cluster or None): the given scheduler, or a LocalCluster on 127.0.0.1."""
    import dask
    from distributed import Client, LocalCluster
    for name, value in SINGLE_THREAD_ENVIRONMENT.items():
        os.environ.setdefault(name, value)   # inherited by the worker processes
    if options.scheduler:
        return Client(options.scheduler), None
    workers = options.workers or os.cpu_count() or 1
    with dask.config.set({"distributed.nanny.pre-spawn-environ": dict(
            SINGLE_THREAD_ENVIRONMENT, MALLOC_TRIM_THRESHOLD_=65536)}):
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address=None,
                               silence_logs=40)  # logging.ERROR
    return Client(cluster), cluster


def run_sweep(sweep: Sweep, out_dir: Path, options: SweepOptions = SweepOptions()) -> dict:
    """Runs the sweep into out_dir (see the module docstring). Returns a summary:
    {"total", "skipped", "ran", "failed", "wall_s", "rows"}."""
    out_dir = Path(out_dir)
    runs = sweep.runs(options.duration)
    check_runs(sweep, runs)
    if out_dir.exists() and not (options.resume or options.force):
        raise OutputExistsError("the sweep's folder exists; pass --resume to continue it, "
                                "--force to replace it, or choose another --out",
                                file=out_dir)
    if out_dir.exists() and options.force and not options.resume:
        shutil.rmtree(out_dir)
    (out_dir / "runs").mkdir(parents=True, exist_ok=True)
    if options.progress_stream is not None:
        print(f"{sweep.source} -> {out_dir}", file=options.progress_stream)
    (out_dir / "sweep.yaml").write_text(yaml.safe_dump(sweep.resolved(runs), sort_keys=False))
    results = {}
    for run in runs:
        finished = _finished_run(out_dir, run) if options.resume else None
        if finished is not None:
            results[run.name] = finished
    pending = [run for run in runs if run.name not in results]
    skipped = len(results)
    progress = _Progress(len(runs), options.progress_stream)
    failed = 0
    start = time.perf_counter()

    def publish():
        rows = _rows(sweep, runs, results)
        write_table(out_dir / "runs.csv", rows)
        return rows
    rows = publish()
    if pending:
        client, cluster = _client(options)
        futures = {}
        try:
            for run in pending:
                spec = {"name": run.name, "data": run.data, "hash": run.hash,
                        "axes": run.axes, "recording": options.recording,
                        "source": f"{sweep.source} [{run.name}]"}
                future = client.submit(run_one, spec, pure=False, retries=options.retries,
                                       key=f"drake-polish-{run.name}-{run.hash}-{time.time_ns()}")
                futures[future] = run
            progress.update(len(results), failed)
            for future in _as_completed(futures):
                run = futures[future]
                try:
                    result = future.result()
                except Exception as error:  # noqa: BLE001 -- the task itself failed
                    text = str(error).strip().splitlines()
                    result = {"name": run.name, "hash": run.hash, "axes": run.axes,
                              "metrics": {"status": "failed", "reason": f"{type(error).__name__}"
                                          f": {text[-1] if text else ''}"}, "files": {}}
                    result["files"]["metrics.json"] = (json.dumps(result["metrics"]) +
                                                       "\n").encode()
                _write_run(out_dir, result)
                results[run.name] = result["metrics"]
                failed += result["metrics"].get("status") not in FINISHED
                rows = publish()
                progress.update(len(results), failed)
        except KeyboardInterrupt:
            for future in futures:
                future.cancel()
            raise
        finally:
            progress.update(len(results), failed, final=True)
            rows = publish()
            _write_summary(sweep, out_dir, rows)
            client.close()
            if cluster is not None:
                cluster.close()
    else:
        _write_summary(sweep, out_dir, rows)
    return {"total": len(runs), "skipped": skipped, "ran": len(results) - skipped,
            "failed": failed, "wall_s": time.perf_counter() - start, "rows": rows}


def _as_completed(futures):
    """The futures as they finish, with Ctrl-C seen within a quarter second.

    A SIGINT that lands inside Dask's client machinery can be swallowed there (the sweep
    then ran on to the end); so in the main thread the signal only sets a flag, which this
    loop turns into KeyboardInterrupt at a point of its own."""
    import queue
    import signal
    import threading
    finished = queue.Queue()
    for future in futures:
        future.add_done_callback(finished.put)
    interrupted = threading.Event()
    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, lambda *_: interrupted.set()) if main else None
    try:
        for _ in range(len(futures)):
            while True:
                if interrupted.is_set():
                    raise KeyboardInterrupt
                try:
                    future = finished.get(timeout=0.25)
                    break
                except queue.Empty:
                    continue
            yield future
    finally:
        if main:
            signal.signal(signal.SIGINT, previous)


def _write_summary(sweep, out_dir, rows):
    (out_dir / "summary.md").write_text(summary_table(sweep, rows))
    write_plots(sweep, rows, out_dir / "plots")
    if sweep.map is not None and rows:
        from drake_polish.experiments.maps import write_map
        write_map(sweep.map, sweep.axes, rows, out_dir, sweep.name, sweep.description)
