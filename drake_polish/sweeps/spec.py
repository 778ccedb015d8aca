"""A sweep file, read and resolved: its axes, its runs (scenario data each), its map section.

    kind: sweep
    name: law_by_seed
    base: comparison_asg          # a scenario file, relative to this file, or a shipped name
    overrides: {duration: 40}     # merged into every run (same nested form as a scenario)
    axes:
      law:                        # named variants: each a partial scenario merged over it
        FSG: {controller: {switching_gain: {law: FSG}}}
        ASG: {controller: {switching_gain: {law: M5, adapt: weights, mu: 0.02}}}
      seed: {path: seed, values: [1, 2, 3]}   # one key (dotted path), a list of values
    map: {kind: disturbance, axis: drift_m, phase: held}   # optional (sweeps.maps)

`load_sweep(path)` reads the file; `Sweep.runs()` resolves it to SweepRuns (a readable
unique name, the axis values, the scenario data, a hash of that data); `check_runs` types,
checks and prepares every run like a scenario file before anything is submitted.
"""

import dataclasses
import hashlib
import itertools
import json
import re
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence

from drake_polish.config_io import (data_kind, merge, read_scenario_data,
                                    resolve_relative_files, resolve_shipped, typed_from_data)
from drake_polish.errors import ScenarioError, UsageError, join_key
from drake_polish.runs.tif import measure_auto_spacing
from drake_polish.scenario import prepare_scenario, scenario_from_data

SWEEP_KEYS = ("kind", "name", "description", "base", "overrides", "axes", "map")
MAP_KINDS = ("disturbance", "unmodeled")


@dataclasses.dataclass
class MapSpec:
    """A sweep file's `map:` section (sweeps.maps; typed like a scenario's sections).

    Attributes:
        kind: "disturbance" (the largest `axis` value every run of a law holds) or
            "unmodeled" (the resting gain and the sliding of the two laws).
        axis: disturbance: the axis of the disturbance's size.
        phase: the phase the metrics are taken over ("": the whole contact phase).
        law_axis: unmodeled: the axis of the laws.
        resting_phase, lifted_phase: unmodeled: the phases at rest and lifted.
        asg, fsg: unmodeled: the law axis' labels of the adaptive and the fixed gain.
        resting_band (-): unmodeled: [low, high] of the resting W̄z = u_z⁺ / u⁺.
        u_plus: unmodeled: u⁺, the fixed gain the resting one is divided by.
    """
    kind: str = ""
    axis: str = ""
    phase: str = ""
    law_axis: str = "law"
    resting_phase: str = "supported"
    lifted_phase: str = "corner lifted"
    asg: str = "ASG"
    fsg: str = "FSG"
    resting_band: List[float] = dataclasses.field(default_factory=lambda: [0.005, 0.02])
    u_plus: float = 0.84


def map_spec(data, source: str, axis_names: Sequence[str]) -> Optional[MapSpec]:
    """The `map:` section of a sweep file (None when absent); ScenarioError naming the key."""
    if data is None:
        return None

    def fail(key, value, why):
        raise ScenarioError(f"{value!r} {why}", file=source, key=f"map.{key}", value=value)
    if not isinstance(data, dict):
        raise ScenarioError("should be a mapping with a kind", file=source, key="map")
    try:
        spec = typed_from_data(data, MapSpec, source)
    except ScenarioError as error:
        raise ScenarioError(error.reason, file=source, key=join_key("map", error.key),
                            value=error.value) from error
    if spec.kind not in MAP_KINDS:
        fail("kind", spec.kind, f"is not a map kind ({' or '.join(MAP_KINDS)})")
    if spec.kind == "disturbance" and spec.axis not in axis_names:
        fail("axis", spec.axis, f"is not an axis of the sweep ({', '.join(axis_names)})")
    if spec.kind == "unmodeled" and spec.law_axis not in axis_names:
        fail("law_axis", spec.law_axis, f"is not an axis of the sweep "
                                        f"({', '.join(axis_names)})")
    if len(spec.resting_band) != 2 or not 0 <= spec.resting_band[0] < spec.resting_band[1]:
        fail("resting_band", list(spec.resting_band), "should be [low, high], 0 <= low < high")
    return spec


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
    map: Optional["MapSpec"] = None   # what DIR/map.md reports

    def runs(self, duration: Optional[float] = None) -> List[SweepRun]:
        """Every combination of every axis' entries (the first axis varies slowest)."""
        runs, names = [], set()
        base = merge(self.base_data, self.overrides)
        for combination in itertools.product(*[range(len(a.labels)) for a in self.axes]):
            data = base
            for axis, i in zip(self.axes, combination):
                data = merge(data, axis.settings[i])
            # A part's file named by the overrides or an axis: relative to the sweep file.
            data = resolve_relative_files(data, Path(self.source).parent)
            if duration is not None:
                data = merge(data, {"duration": float(duration)})
            labels = {a.name: a.labels[i] for a, i in zip(self.axes, combination)}
            digest = run_hash(data)
            name = "__".join(f"{safe_name(k)}={safe_name(v)}" for k, v in labels.items()) or "run"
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


def safe_name(text) -> str:
    return re.sub(r"[^A-Za-z0-9._+-]+", "_", str(text)).strip("_") or "_"


def _label(value) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


@dataclasses.dataclass
class SpecFileHeader:
    """The keys a sweep and a tune file begin with, typed like a scenario's sections (a
    tune file's schema adds its own).

    Attributes:
        kind: "sweep" or "tune".
        name: the results' name (default: the file's name without .yaml).
        description: free text.
        base: the scenario every run starts from: a file (relative to this file) or the
            name of a shipped scenario.
    """
    kind: str = ""
    name: str = ""
    description: str = ""
    base: str = ""


# Where Drake's "should be a string" would say less than what the file needs.
HEADER_HINTS = {"base": "should name a scenario file or a shipped scenario"}


@dataclasses.dataclass
class SpecHeader:
    """What a sweep and a tune file share: the raw data, the file (for messages), the name,
    the base scenario (its file and data) and the overrides, the typed keys (`typed`, of
    the schema read_spec was given), and `fail(key, value, why)`, which raises the
    ScenarioError naming the file, the key and the value."""
    raw: dict
    source: str
    name: str
    base_path: Path
    base_data: dict
    overrides: dict
    fail: Any
    typed: Any = None


def read_spec(path: Path, kind: str, keys, what: str, schema=SpecFileHeader,
              untyped=("overrides",), hints=None) -> SpecHeader:
    """Reads a file of `kind` (what: "a sweep", "a tune file") and checks its header: the
    kind, no unknown key (`keys`: the file's, in the order a message lists them), the keys
    but `untyped` (partial scenarios, typed when the runs are) typed by `schema` (a
    SpecFileHeader), a name, a polishing base scenario, overrides a mapping.

    hints: {regular expression of a key: reason} for a typing error at such a key (and
    HEADER_HINTS), where the file needs more words than a type."""
    path = Path(path)
    source = str(path)
    raw = read_scenario_data(path)

    def fail(key, value, why):
        raise ScenarioError(f"{value!r} {why}" if value is not None else why, file=source,
                            key=key, value=value)
    if raw.get("kind") != kind:
        file = what if what.endswith(" file") else f"{what} file"
        fail("kind", raw.get("kind"), f"is not {what} ({file} says kind: {kind})")
    for key in raw:
        if key not in keys:
            fail(key, None, f"unknown key (known here: {', '.join(keys)})")
    try:
        typed = typed_from_data({k: v for k, v in raw.items() if k not in untyped}, schema,
                                source)
    except ScenarioError as error:
        for pattern, why in dict(HEADER_HINTS, **(hints or {})).items():
            if error.key and re.fullmatch(pattern, error.key):
                fail(error.key, error.value, why)
        raise
    name = typed.name if "name" in raw else path.stem
    if not name:
        fail("name", name, "should be a non-empty string")
    if not typed.base:
        fail("base", raw.get("base"), HEADER_HINTS["base"])
    try:
        base_path = resolve_shipped(typed.base, "scenario", relative_to=path.parent)
    except UsageError as error:
        raise ScenarioError(error.reason, file=source, key="base", value=raw["base"]) from error
    base_data = read_scenario_data(base_path)
    if data_kind(base_data, str(base_path)) != "polishing":
        fail("base", raw["base"], "is not a polishing scenario")
    overrides = raw.get("overrides") or {}
    if not isinstance(overrides, dict):
        fail("overrides", overrides, "should be a mapping (the nested form of a scenario)")
    return SpecHeader(raw, source, name, base_path, base_data, overrides, fail, typed)


def load_sweep(path: Path) -> Sweep:
    """Reads a sweep file (ScenarioError naming the file and the key if it is malformed)."""
    header = read_spec(path, "sweep", SWEEP_KEYS, "a sweep",
                       untyped=("overrides", "axes", "map"))
    raw, source, name, fail = header.raw, header.source, header.name, header.fail
    base_path, base_data, overrides = header.base_path, header.base_data, header.overrides
    axes_data = raw.get("axes") or {}
    if not isinstance(axes_data, dict) or not axes_data:
        fail("axes", axes_data, "should be a mapping of at least one axis")
    axes = [parse_axis(name_, spec, fail) for name_, spec in axes_data.items()]
    spec = map_spec(raw.get("map"), source, [a.name for a in axes])
    return Sweep(source, name, header.typed.description, str(base_path), base_data,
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


def parse_axis(name, spec, fail, key_prefix: str = "axes") -> Axis:
    """One axis of a sweep file (or a tune file's cases): named variants, or a dotted path
    and its values; fail(key, value, why) for what cannot be."""
    key = f"{key_prefix}.{name}"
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
    """Types and checks every run like a scenario file, then prepares it (the part's mesh,
    a computed start, the start check); the first that cannot run raises a ScenarioError
    naming the sweep file, the axis, the value and the key. Writes nothing but the part
    cache, and the footprint a raster's `spacing: auto` measures (each setting once)."""
    base = merge(sweep.base_data, sweep.overrides)
    folder = Path(sweep.source).parent
    prepared = {}

    def check(data, where):
        try:
            loaded = scenario_from_data(resolve_relative_files(data, folder), "")
            key = run_hash(data)
            if key not in prepared:
                # A raster's `spacing: auto`: its footprint measured (and kept) first.
                prepared[key] = prepare_scenario(measure_auto_spacing(loaded))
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
