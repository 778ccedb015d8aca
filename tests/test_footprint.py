"""The kept footprint behind a raster's `spacing: auto` (drake_polish.scenario.footprint)."""

import json

import pytest
import yaml

from drake_polish.cli import main
from drake_polish.config_io import merge, read_scenario_data, resolve_shipped
from drake_polish.errors import ConfigError, ScenarioError
from drake_polish.runs.tif import TifOptions
from drake_polish.scenario import prepare_scenario, scenario_from_data
from drake_polish.scenario.footprint import (DEFAULT_STROKE, auto_spacing, footprint_dir,
                                             footprint_key, keep_footprint, kept_footprint,
                                             with_auto_spacing)
from drake_polish.systems.reference import ReferencePathConfig


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """An empty cache of its own: nothing measured."""
    monkeypatch.setenv("DRAKE_POLISH_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


def _raster(**changes):
    data = read_scenario_data(resolve_shipped("raster_flat", "scenario"))
    return scenario_from_data(merge(data, changes), "raster_flat.yaml")


def test_the_key_follows_what_the_stroke_depends_on_and_nothing_else():
    base = footprint_key(_raster().scenario)
    # What the stroke's run does not see: the name, the duration, the path's other keys,
    # the support's keyframes (the stroke runs on the table).
    assert footprint_key(_raster(name="other", duration=30.0).scenario) == base
    assert footprint_key(_raster(reference={"spacing": "auto", "margin": 0.09,
                                            "angle_deg": 30.0}).scenario) == base
    assert footprint_key(_raster(station={"plate_support": {"keyframes": [
        {"time": 0.0}, {"time": 5.0, "lift": 0.05}]}}).scenario) == base
    # Nor a dwell plan and its target: the stroke runs at the scenario's own press.
    planned = {"process": {"target": {"depth_um": 0.4},
                           "plan": {"kind": "dwell", "lever": "force", "iterations": 1}}}
    assert footprint_key(_raster(**planned).scenario) == footprint_key(
        _raster(process={}).scenario)
    # What it does see: the press, the feed, the law, the seed, the stroke's settings.
    for changed in (_raster(controller={"level1": {"fz_ref": -20.0}}),
                    _raster(reference={"speed": 0.03}), _raster(seed=7),
                    _raster(controller={"switching_gain": {"law": "FSG"}}),
                    _raster(process={"preston_coefficient": 2.0e-9}),
                    _raster(process={"tool_motion": {"kind": "rotary", "rpm": 600.0}})):
        assert footprint_key(changed.scenario) != base
    assert footprint_key(_raster().scenario, dict(DEFAULT_STROKE, length=0.06)) != base


def test_the_default_stroke_is_the_tif_commands():
    options = TifOptions()
    assert DEFAULT_STROKE == {"length": options.length, "dwell": options.dwell,
                              "grid": options.grid}


def test_auto_without_a_kept_footprint_is_refused_with_the_command_that_measures_it(cache):
    scenario = _raster(reference={"spacing": "auto"}).scenario
    with pytest.raises(ConfigError) as error:
        auto_spacing(scenario, "/somewhere/raster_flat.yaml")
    assert error.value.key == "reference.spacing" and error.value.value == "auto"
    assert "`drake-polish tif raster_flat.yaml`" in error.value.reason
    # A planned run refuses it at prepare, naming the file.
    with pytest.raises(ScenarioError) as error:
        prepare_scenario(_raster(reference={"spacing": "auto"}))
    assert error.value.key == "reference.spacing"


def test_a_kept_footprint_sets_the_rasters_spacing(cache):
    loaded = _raster(reference={"spacing": "auto"})
    assert keep_footprint(loaded.scenario, {"reason": "the stroke did not complete"}) is None
    assert kept_footprint(loaded.scenario) is None
    file = keep_footprint(loaded.scenario, {"spacing_mm": 25.0, "ripple_pct": 3.0})
    assert file.parent == footprint_dir() and json.loads(file.read_text())["spacing_mm"] == 25
    assert with_auto_spacing(loaded.scenario).reference.spacing == pytest.approx(0.025)
    # The raster spreads its passes evenly, at most that far apart.
    path = prepare_scenario(loaded).prepared.path
    assert 0.8 * 0.025 < path.info["spacing_m"] <= 0.025
    # A number is left as it is; a torn file counts as none kept.
    numbered = _raster(reference={"spacing": 0.03}).scenario
    assert with_auto_spacing(numbered) is numbered
    file.write_text("{ torn")
    assert kept_footprint(loaded.scenario) is None


def test_auto_is_a_rasters_and_a_word_other_than_auto_is_refused():
    ReferencePathConfig(shape="raster", spacing="auto").validate()
    for shape in ("spiral", "boundary"):
        with pytest.raises(ConfigError, match="is a raster's"):
            ReferencePathConfig(shape=shape, spacing="auto", loops=2).validate()
    with pytest.raises(ConfigError, match=r'or "auto" \(parallel passes only\)'):
        ReferencePathConfig(shape="raster", spacing="wide").validate()
    # Where the spacing is unused (a circle), its value is not asked about.
    ReferencePathConfig(shape="circle", spacing="auto").validate()


def test_plan_only_does_not_measure(cache, tmp_path, capsys):
    """A plan alone simulates nothing: `spacing: auto` without a kept footprint is refused
    there in one line, and nothing is written."""
    data = read_scenario_data(resolve_shipped("raster_flat", "scenario"))
    file = tmp_path / "auto.yaml"
    file.write_text(yaml.safe_dump(merge(data, {"reference": {"spacing": "auto"}})))
    out = tmp_path / "plan"
    assert main(["run", str(file), "--plan-only", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "reference.spacing" in err and "`drake-polish tif auto.yaml` measures it" in err
    assert not out.exists() and not (cache / "footprints").exists()


@pytest.mark.slow
def test_run_measures_the_footprint_once_and_plans_with_it(cache, tmp_path):
    """`run` measures a missing footprint (the tif command's stroke), keeps it, plans the
    raster with its spacing; a second run finds it kept."""
    data = read_scenario_data(resolve_shipped("raster_flat", "scenario"))
    file = tmp_path / "auto.yaml"
    file.write_text(yaml.safe_dump(merge(data, {"reference": {"spacing": "auto"}})))
    assert main(["run", str(file), "--duration", "3", "--no-recording",
                 "--out", str(tmp_path / "a")]) == 0
    loaded = scenario_from_data(yaml.safe_load(file.read_text()), str(file))
    kept = kept_footprint(loaded.scenario)
    assert kept is not None and kept["spacing_mm"] > 0
    runs = list((footprint_dir() / "runs").iterdir())
    assert len(runs) == 1 and (runs[0] / "tif.json").is_file()
    path = json.loads((tmp_path / "a" / "path.json").read_text())
    assert path["spacing_m"] <= kept["spacing_mm"] * 1e-3 + 1e-12
    assert main(["run", str(file), "--duration", "1", "--no-recording",
                 "--out", str(tmp_path / "b")]) == 0
    assert list((footprint_dir() / "runs").iterdir()) == runs


def test_a_cache_that_cannot_be_written_keeps_nothing(tmp_path, monkeypatch):
    """A file where the cache's folder should be: nothing kept, nothing raised (the tif
    command's own folder holds the measurement)."""
    blocker = tmp_path / "cache"
    blocker.write_text("not a folder")
    monkeypatch.setenv("DRAKE_POLISH_CACHE", str(blocker))
    loaded = _raster(reference={"spacing": "auto"})
    assert keep_footprint(loaded.scenario, {"spacing_mm": 25.0}) is None
    assert kept_footprint(loaded.scenario) is None
