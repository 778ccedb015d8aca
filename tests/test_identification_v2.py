"""identify_sawyer_v2.yaml fits what docs/identification.md says it fits: its SMC and PID
cases are diagrams/authors_smc.yaml and authors_pid.yaml (the PID at the design rule's
gains, the shipped file's) on the study's station, and identified_pid_gains softens the
design rule's z gains by the factors it names."""

from pathlib import Path

import numpy as np
import pytest

from drake_polish.config_io import merge, read_scenario_data
from drake_polish.scenario import load_polishing_scenario, polishing_scenario_from_data
from drake_polish.tuning.spec import load_tune

REPO = Path(__file__).resolve().parents[1] / "diagrams"


@pytest.mark.slow
def test_the_v2_studys_cases_are_the_authors_scenarios_on_its_station():
    from scenario_compare import comparable
    tune = load_tune(REPO / "tunes" / "identify_sawyer_v2.yaml")
    assert "pi" not in tune.overrides.get("controller", {})    # the design rule's gains
    for case in tune.cases:
        data = merge(merge(tune.base_data, tune.overrides), case.settings)
        authors = REPO / f"authors_{case.labels['law'].lower()}.yaml"
        expected = merge(read_scenario_data(authors), tune.overrides)
        assert comparable(polishing_scenario_from_data(data)[0]) == comparable(
            polishing_scenario_from_data(expected)[0]), case.name


def test_the_v2_ranges_are_the_documented_ones():
    tune = load_tune(REPO / "tunes" / "identify_sawyer_v2.yaml")
    ranges = {p.name: (p.low, p.high) for p in tune.parameters}
    assert ranges == {"friction": (0.0, 10.0), "stiction": (1.0, 2.0),
                      "stiffness": (2000, 30000), "servo": (10, 60), "delay": (0, 1),
                      "noise": (0.034, 0.077)}
    # the noise within x1.5 of real_SMC's 0.051 N per 10 ms sample before contact
    assert ranges["noise"] == pytest.approx((0.051 / 1.5, 0.051 * 1.5), rel=0.01)


def test_the_softer_pid_gains_are_the_fractions_of_the_design_rule_they_name():
    from drake_polish.sweeps.spec import load_sweep
    from drake_polish.systems.pi_force_task import PIForceTaskConfig
    kp, ki = PIForceTaskConfig().gains(load_polishing_scenario(
        REPO / "authors_pid.yaml").controller.level1.kc)
    sweep = load_sweep(REPO / "sweeps" / "identified_pid_gains.yaml")
    factors = {"third": 1 / 3, "tenth": 1 / 10}
    runs = sweep.runs()
    assert sorted(run.axes["gains"] for run in runs) == ["tenth", "third"]
    for run in runs:
        pi = run.data["controller"]["pi"]
        factor = factors[run.axes["gains"]]
        np.testing.assert_allclose(pi["kp"][0], factor * kp[0], rtol=0.01)
        np.testing.assert_allclose(pi["ki"][0], factor * ki[0], rtol=0.01)
        np.testing.assert_allclose(pi["kp"][1:], kp[1:], rtol=2e-3)
