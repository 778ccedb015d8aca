"""The ranges of a scenario's keys, found by asking its checks (for the generated reference).

Each key of a valid scenario is set in turn to a few values its type allows but a range
may not (hugely negative, below zero, zero, a half, huge; an unknown name; an empty or a
negative list), the scenario's checks run (validate_polishing_scenario, DcMotorScenario.validate),
and every refusal that names the key (ConfigError.key) is kept in the checks' words, the
probed value cut from its front. A name the checks refuse with "choose one of A, B" (or
"is not one of A, B") is a mode: the keys beside it are asked again in each of its
choices, so that a rule that holds only in a mode (u_plus > 0 for some switching-gain
laws, spacing > 0 for a raster) is found, and says when it holds.

Nothing is copied from the checks: when a check changes, the reference changes with it.
"""

import collections
import re
import typing
from typing import Dict, List, Optional

from drake_polish.config_io.typed import _field_types, _unwrap_optional
from drake_polish.errors import ConfigError

NUMBERS = (-1e9, -1.0, 0.0, 0.5, 1e9)
WHOLE_NUMBERS = (-1, 0, 10 ** 9)
_CHOICES = (re.compile(r"\(choose (?:one of )?([^)]*)\)"),
            re.compile(r"is not one of ([\w, ]+?)(?: \(|$)"))


# The keys asked on a base of their own: process.plan is valid only along a planned path
# (a raster), which the circle's keys are not asked along.
PLANNED_KEYS = "process.plan."


def _base(kind: str, planned: bool = False):
    """(a valid scenario of `kind` with one item in each list of sections and every
    optional section set, its validator); planned: a raster with a dwell plan."""
    if kind == "polishing":
        from drake_polish.scenario.polishing import (PhaseConfig, PolishingScenario,
                                                     validate_polishing_scenario)
        from drake_polish.systems.dwell_config import DwellPlanConfig, TargetConfig
        from drake_polish.systems.removal import ProcessConfig
        from drake_polish.systems.sensor_faults import TimeWindow
        process = ProcessConfig(target=TargetConfig(depth_um=1.0),
                                plan=DwellPlanConfig() if planned else None)
        scenario = PolishingScenario(process=process, phases=[PhaseConfig("a")])
        scenario.faults.dropouts = [TimeWindow(1.0, 2.0)]
        if planned:
            scenario.reference.shape = "raster"
        return scenario, validate_polishing_scenario
    from drake_polish.dc_motor.study import DcMotorScenario, MotorGainLawConfig, SteadyWindow
    from drake_polish.systems.dc_motor import ScheduleSegment
    scenario = DcMotorScenario(methods={"FSG": MotorGainLawConfig(law="FSG")},
                               windows=[SteadyWindow(1.0, 2.0, "a")],
                               inertia=[ScheduleSegment("constant", 0.0, 8.0, value=0.1)])
    return scenario, lambda s: s.validate()


def _concrete(key: str, scenario) -> str:
    """The key as the checks name it: [i] is [0], <name> the first entry's name."""
    parts, node = [], scenario
    for part in key.replace("[i]", ".[0]").split("."):
        if part == "[0]":
            parts[-1] += "[0]"
            node = node[0]
        elif part == "<name>":
            name = next(iter(node))
            parts.append(name)
            node = node[name]
        else:
            parts.append(part)
            node = getattr(node, part)
    return ".".join(parts)


def _owner(key: str, scenario):
    """(the object that holds the key's value, the field's name)."""
    node = scenario
    parts = key.replace("[i]", ".[0]").split(".")
    for part in parts[:-1]:
        node = node[0] if part == "[0]" else next(iter(node.values())) if part == "<name>" \
            else getattr(node, part)
    return node, parts[-1]


def _values(t, default) -> list:
    """What a key of type `t` (its default `default`) is probed with."""
    t, _ = _unwrap_optional(t)
    if t is float:
        return list(NUMBERS)
    if t is int:
        return list(WHOLE_NUMBERS)
    if t is str:
        return ["?"]
    origin, args = typing.get_origin(t), typing.get_args(t)
    if origin is typing.Union:  # a number or a word ("auto"): probed as each
        return [v for arg in args if arg is not type(None) for v in _values(arg, default)]
    if origin in (list, typing.List) and args:
        n = max(1, len(default) if isinstance(default, list) else 1)
        if args[0] in (float, int):
            return [[], [-1.0] * n, [1e9] * n]
        if args[0] is str:
            return [[], ["?"]]
    return []


def _reason(error: ConfigError) -> str:
    """The refusal without the refused value in front ("-1.0 must be > 0": "must be > 0")."""
    text = error.reason
    front = f"{error.value!r} "
    return text[len(front):] if text.startswith(front) else text


class _Prober:
    """Asks the checks of one valid scenario, one changed key at a time."""

    def __init__(self, kind: str, keys, planned: bool = False):
        self.scenario, self.validate = _base(kind, planned)
        # Every refusal below is a probed value's only if the scenario asked is valid.
        self.validate(self.scenario)
        self.keys = [k.key for k in keys]
        self.found: Dict[str, Dict[str, list]] = collections.defaultdict(dict)

    def refusal(self, key: str, value) -> Optional[ConfigError]:
        """The checks' refusal with `key` set to `value` (None if they accept it); the
        scenario is left as it was."""
        owner, name = _owner(key, self.scenario)
        old = getattr(owner, name)
        try:
            setattr(owner, name, value)
        except (TypeError, ValueError):  # a Drake struct's field takes its type only
            return None
        try:
            self.validate(self.scenario)
            return None
        except ConfigError as error:
            return error
        finally:
            setattr(owner, name, old)

    def probe(self, key: str, mode=None) -> List[str]:
        """Records every refusal that names `key` (in `mode`: (key, value), or None at
        the defaults); returns their reasons."""
        owner, name = _owner(key, self.scenario)
        hints = _field_types(type(owner))
        if hints is None or name not in hints:
            return []
        concrete = _concrete(key, self.scenario)
        reasons = []
        for value in _values(hints[name], getattr(owner, name)):
            error = self.refusal(key, value)
            # The base is valid: a refusal is the value's. Kept if it names the key, or
            # the section or list item that holds it (Drake's simulator config).
            if error is not None and (error.key == concrete or concrete.startswith(
                    (f"{error.key}.", f"{error.key}["))):
                reason = _reason(error)
                self.found[key].setdefault(reason, []).append(mode)
                reasons.append(reason)
        return reasons

    def modes(self, key: str, reasons: List[str]) -> List[str]:
        """The choices a refusal of `key` lists ("choose one of A, B")."""
        for reason in reasons:
            for pattern in _CHOICES:
                match = pattern.search(reason)
                if match:
                    return [c for c in re.split(r", | or ", match.group(1)) if c]
        return []

    def _set(self, key: str, value):
        owner, name = _owner(key, self.scenario)
        old = getattr(owner, name)
        setattr(owner, name, value)
        return key, old

    def _undo(self, changes):
        for key, old in reversed(changes):
            self._set(key, old)

    def enter(self, key: str, option, parent: str) -> Optional[list]:
        """Sets `key` to `option` and, while the checks refuse a number beside it (a law
        that needs its rate), that number to 1; the changes made (to undo), or None
        (undone) if the mode cannot be made valid so."""
        changes = [self._set(key, option)]
        for _ in range(6):
            try:
                self.validate(self.scenario)
                return changes
            except ConfigError as error:
                other = self.by_concrete.get(error.key)
            if other is None or not other.startswith(parent) or \
                    other in [k for k, _ in changes] or not self.is_number.get(other):
                break
            changes.append(self._set(other, 1.0))
        self._undo(changes)
        return None

    def _current(self, key: str):
        owner, name = _owner(key, self.scenario)
        return getattr(owner, name)

    def run(self) -> Dict[str, str]:
        self.by_concrete = {_concrete(k, self.scenario): k for k in self.keys}
        self.is_number = {}
        for key in self.keys:
            owner, name = _owner(key, self.scenario)
            hints = _field_types(type(owner)) or {}
            self.is_number[key] = _unwrap_optional(hints.get(name))[0] in (float, int)
        choices = {key: self.modes(key, self.probe(key)) for key in self.keys}
        for key, options in choices.items():
            default = self._current(key)
            parent = key.rsplit(".", 1)[0] + "." if "." in key else ""
            for option in options:
                if option == default:
                    continue
                changes = self.enter(key, option, parent)
                if changes is None:
                    continue  # the mode itself needs more (a mesh needs its file)
                try:
                    for other in self.keys:
                        if other != key and other.startswith(parent):
                            self.probe(other, (key, option))
                finally:
                    self._undo(changes)
        return {key: _render(found) for key, found in self.found.items()}


def _render(found: Dict[str, list]) -> str:
    """The reasons of one key, each once; those found in a mode say which (a reason that
    names its mode itself lists the modes it holds in)."""
    plain, templates = [], collections.OrderedDict()
    for reason, modes in found.items():
        if None in modes:
            plain.append(reason)
            continue
        for mode_key, value in modes:
            if str(value) in reason:
                template = reason.replace(str(value), "{}", 1)
            else:
                template = reason + f" (when {mode_key} is {{}})"
            templates.setdefault(template, []).append(str(value))
    texts = []
    for reason in plain:  # a default's reason that a mode's template also makes
        for template, values in templates.items():
            pattern = re.escape(template).replace(re.escape("{}"), r"(\S+)")
            match = re.fullmatch(pattern, reason)
            if match:
                values.insert(0, match.group(1))
                break
        else:
            texts.append(_choices(reason))
    for template, values in templates.items():
        unique = list(dict.fromkeys(values))
        joiner = " or " if "(when " in template else ", "
        text = _choices(template.format(joiner.join(unique)))
        if text not in texts:
            texts.append(text)
    return "; ".join(texts)


def _choices(reason: str) -> str:
    """"is not a force law (choose one of a, b)" reads, as a range, "one of a, b"."""
    match = re.fullmatch(r"is not an? [^(]*\(choose (?:one of )?([^)]*)\)", reason)
    if match:
        return f"one of {match.group(1)}"
    match = re.fullmatch(r"is not one of (.*)", reason)
    return f"one of {match.group(1)}" if match else reason


def probe_ranges(kind: str, keys) -> Dict[str, str]:
    """{key: its range in the checks' words} for the KeyDocs `keys` of a `kind` scenario
    (keys the checks never refuse are left out)."""
    keys = list(keys)
    planned = [k for k in keys if k.key.startswith(PLANNED_KEYS)]
    ranges = _Prober(kind, [k for k in keys if k not in planned]).run()
    if planned and kind == "polishing":
        ranges.update(_Prober(kind, planned, planned=True).run())
    return ranges


__all__ = ["probe_ranges"]
