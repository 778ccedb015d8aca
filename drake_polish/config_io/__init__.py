"""Scenario files into typed configs: the one reader every kind of file goes through.

    files (here)        read a file into plain data once (relative file names resolved),
                        its `kind`, `merge` (one partial scenario over another) and
                        `resolve_shipped` (a file as given, or a shipped name of a kind)
    typed               plain data into a config by Drake's yaml_load_typed, the offending
                        key named when it refuses (`typed_from_data`)
    controller_section  the controller's section of a polishing scenario (controller,
                        reference, supervisor, faults, seed, duration) and its rules: what
                        the full scenario embeds and the controller process loads alone
    headers             the header every sweep and tune file shares (kind, name,
                        description, base, overrides), typed

This package is the floor of reading a scenario: it imports none of the simulator (no
station, part, toolpath, diagram), so that a controller process can load it. The full
polishing scenario (drake_polish.scenario) and the sweep and tune files build on it.
"""

import copy
from pathlib import Path
from typing import List, Optional

import yaml
from pydrake.common.yaml import yaml_load

from drake_polish.config_io.typed import DERIVED_KEYS, typed_from_data
from drake_polish.errors import ScenarioError, UsageError
from drake_polish.model_paths import scenarios_dir

SCENARIO_KINDS = ("polishing", "dc_motor")


def read_scenario_data(path: Path) -> dict:
    """The scenario file as plain data (a mapping), read and parsed once."""
    path = Path(path)
    if not path.is_file():
        raise ScenarioError("no such scenario file", file=path)
    try:
        data = yaml_load(filename=str(path))
    except UnicodeDecodeError as e:
        raise ScenarioError(f"not a YAML file (not text: {e.reason})", file=path) from e
    except yaml.YAMLError as e:
        raise ScenarioError(f"not valid YAML ({str(e).splitlines()[0]})", file=path) from e
    if not isinstance(data, dict):
        raise ScenarioError(f"a scenario must be a YAML mapping of keys, got "
                            f"{type(data).__name__}", file=path)
    return resolve_relative_files(data, path.parent)


# The keys of a scenario that name a file: a relative name is taken from the folder of the
# file that names it (the scenario's, or a sweep's for its overrides and axes).
FILE_KEYS = (("station", "part", "file"), ("reference", "file"), ("process", "target", "map"))
# ... and keys that name a file only when it ends so (else a shipped name): station.profile.
NAME_OR_FILE_KEYS = ((("station", "profile"), (".yaml", ".yml")),)


def resolve_relative_files(data: dict, folder: Path) -> dict:
    """Scenario data with every relative file of FILE_KEYS (and of NAME_OR_FILE_KEYS) taken
    from `folder`; the data itself is not changed."""
    for path in FILE_KEYS:
        data = _resolve_file(data, path, Path(folder))
    for path, suffixes in NAME_OR_FILE_KEYS:
        data = _resolve_file(data, path, Path(folder), suffixes)
    return data


def _resolve_file(data, path, folder: Path, suffixes=None):
    if not isinstance(data, dict) or path[0] not in data:
        return data
    if len(path) == 1:
        value = data[path[0]]
        if isinstance(value, str) and value and not Path(value).is_absolute() and (
                suffixes is None or value.endswith(suffixes)):
            return dict(data, **{path[0]: str((folder / value).resolve())})
        return data
    inner = _resolve_file(data[path[0]], path[1:], folder, suffixes)
    return data if inner is data[path[0]] else dict(data, **{path[0]: inner})


def data_kind(data: dict, source: str = "") -> str:
    """The `kind` of scenario data ("polishing" when absent)."""
    kind = data.get("kind", "polishing")
    if kind not in SCENARIO_KINDS:
        raise ScenarioError(f"{kind!r} is not a scenario kind (choose "
                            f"{' or '.join(SCENARIO_KINDS)})", file=source, key="kind",
                            value=kind)
    return kind


def scenario_kind(path: Path) -> str:
    """The `kind` of a scenario file ("polishing" when absent)."""
    return data_kind(read_scenario_data(path), str(path))


def merge(base, over):
    """`over` merged into `base`: mappings key by key, anything else (a list, a value)
    replaced; neither is changed (what `over` brings is copied).

    The one merge of partial scenarios: a station profile under its scenario's station
    keys, a sweep's or a tune file's overrides, axes and parameters over its base."""
    if isinstance(base, dict) and isinstance(over, dict):
        out = dict(base)
        for key, value in over.items():
            out[key] = merge(base[key], value) if key in base else copy.deepcopy(value)
        return out
    return copy.deepcopy(over)


# ---------------------------------------------------------------------------------------
# Shipped files: diagrams/ and its folders, by kind.

# kind: (the folder under diagrams/, what the file is called, what the shipped ones are).
SHIPPED_KINDS = {
    "scenario": ("", "scenario file", "shipped scenarios"),
    "sweep": ("sweeps", "sweep file", "shipped sweeps"),
    "tune": ("tunes", "tune file", "shipped tune files"),
    "station": ("stations", "station profile file", "shipped station profiles"),
}


def shipped_dir(kind: str) -> Path:
    """The folder of the shipped files of `kind` (scenario, sweep, tune, station)."""
    return scenarios_dir() / SHIPPED_KINDS[kind][0]


def shipped_names(kind: str) -> List[str]:
    """The names of the shipped files of `kind`, sorted."""
    return sorted(p.stem for p in shipped_dir(kind).glob("*.yaml"))


def shipped_path(name, kind: str) -> Optional[Path]:
    """The shipped file of `kind` that `name` names (NAME or NAME.yaml), None if none."""
    folder = shipped_dir(kind)
    for candidate in (folder / str(name), folder / f"{name}.yaml"):
        if candidate.is_file():
            return candidate
    return None


def resolve_shipped(name, kind: str, relative_to: Optional[Path] = None) -> Path:
    """A file as given (first relative to `relative_to`, if given and `name` is relative),
    else the shipped file of `kind` that `name` names; UsageError listing the shipped
    names if neither.

    kind: "scenario" (diagrams/), "sweep" (diagrams/sweeps/), "tune" (diagrams/tunes/) or
    "station" (diagrams/stations/, the station profiles)."""
    name = str(name)
    candidates = [Path(name)]
    if relative_to is not None and not Path(name).is_absolute():
        candidates.insert(0, Path(relative_to) / name)
    for candidate in candidates:
        if candidate.is_file():
            return candidate
    shipped = shipped_path(name, kind)
    if shipped is not None:
        return shipped
    _, what, names = SHIPPED_KINDS[kind]
    raise UsageError(f"no such {what} ({names}: {', '.join(shipped_names(kind))})",
                     file=name)


__all__ = ["DERIVED_KEYS", "FILE_KEYS", "NAME_OR_FILE_KEYS", "SCENARIO_KINDS",
           "SHIPPED_KINDS", "data_kind", "merge", "read_scenario_data",
           "resolve_relative_files", "resolve_shipped", "scenario_kind", "shipped_dir",
           "shipped_names", "shipped_path", "typed_from_data"]
