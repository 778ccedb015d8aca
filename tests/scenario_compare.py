"""A test helper: a typed scenario as text, with what a tune's case may differ in from the
authors' file it stands for taken out (names, a PI's unused switching gain, a point's
unused circle)."""

from pydrake.common.yaml import yaml_dump_typed

from drake_polish.core.switching_gains import SwitchingGainConfig


def comparable(scenario) -> str:
    """yaml_dump_typed of `scenario` (changed in place) without the fields a case of an
    identification study may leave different from the authors' scenario."""
    scenario.name = scenario.description = ""
    if scenario.controller.force_law != "sliding_mode":
        scenario.controller.switching_gain = SwitchingGainConfig()
    if scenario.reference.shape == "point":
        scenario.reference.radius = scenario.reference.period = 0.0
    return yaml_dump_typed(scenario)
