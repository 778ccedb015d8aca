"""The metric catalogue (results.catalogue): one name per metric, and every table, page and
figure using it -- the labels identical everywhere."""

import ast
import json
import math
import re
import sys
from pathlib import Path

import numpy as np
import pytest

from drake_polish.results import catalogue
from drake_polish.results.catalogue import (CATALOGUE, GAIN_FLOOR_M_PER_S, UNITLESS,
                                            combined_heading, find, heading_of, metric,
                                            select, shown, status_counts)

PACKAGE = Path(__file__).resolve().parents[1] / "drake_polish"
sys.path.insert(0, str(Path(__file__).parent))


def test_every_metric_has_a_label_a_unit_a_format_and_a_direction_of_its_own():
    labels = [m.label for m in CATALOGUE.values()]
    assert len(set(labels)) == len(labels)  # no two metrics read the same
    for m in CATALOGUE.values():
        assert m.label and m.label == m.label.strip() and "|" not in m.label, m
        assert m.better in (None, "low", "high"), m
        assert m.text(1) != "n/a" and m.text(None) == "n/a", m
        # A unit is said once: in the heading, never also in the label.
        assert m.unit not in UNITLESS or m.heading == m.label
        if m.unit not in UNITLESS:
            assert m.heading == f"{m.label} ({m.unit})" and f"({m.unit})" not in m.label


def test_the_two_coverages_are_named_apart_with_their_units():
    path, removal = metric("coverage_pct"), metric("removal.coverage_pct")
    assert (path.label, removal.label) == ("path coverage", "removal coverage")
    assert path.unit == removal.unit == "%"
    assert path.note != removal.note


def test_the_switching_gain_prints_0_below_the_floor_the_docstring_gives():
    assert GAIN_FLOOR_M_PER_S == 1e-9
    assert "1e-9 m/s" in catalogue.__doc__ and "gain.*" in catalogue.__doc__
    for key in ("gain.min", "gain.max", "gain.median", "gain.final"):
        m = metric(key)
        assert m.floor == GAIN_FLOOR_M_PER_S and m.unit == "m/s"
        assert m.floored(6.375108774214766e-19) == 0.0
        assert m.floored(-5e-10) == 0.0
        assert m.floored(2e-9) == 2e-9 and m.floored(0.0084) == 0.0084
        assert m.floored(math.nan) is not None and math.isnan(m.floored(math.nan))
    assert shown("phase.corner lifted.gain.min", 6.4e-19) == 0.0  # per phase too
    assert shown("force_rms_error_N", 1e-12) == 1e-12  # no floor elsewhere
    assert [m.key for m in CATALOGUE.values() if m.floor] == [
        "gain.min", "gain.max", "gain.median", "gain.final"]


def test_a_phase_column_is_its_metric_over_the_phase():
    assert find("phase.corner lifted.force_rms_error_N") == (
        metric("force_rms_error_N"), "corner lifted")
    assert find("phase.a.b.fz_power_0.1_0.5") == (metric("fz_power_0.1_0.5"), "a.b")
    assert find("phase.held.gain.median") == (metric("gain.median"), "held")
    assert find("law") == (None, None) and find("phase.held.name") == (None, None)
    assert heading_of("phase.held.xy_rms_mm") == "XY RMS error (mm), phase 'held'"
    assert combined_heading(["gain.min", "gain.max", "gain.final"]) == \
        "switching gain u_z⁺ min / max / final (m/s)"


def test_the_runs_statuses_are_counted_three_ways():
    rows = [{"status": "completed"}, {"status": "aborted"}, {"status": "failed"},
            {"status": "interrupted"}, {}]
    assert status_counts(rows) == {"completed": 1, "aborted": 1, "failed": 3}


# ---------------------------------------------------------------------------------------
# What a run writes is in the catalogue.

def test_every_metric_a_window_and_a_removal_write_is_in_the_catalogue():
    from test_metrics import _log
    from drake_polish.results.metrics import window_metrics
    from drake_polish.runs.removal_report import removal_metrics
    from drake_polish.sweeps.tables import flatten_metrics
    fz = -15.0 + np.sin(np.arange(0.0, 20.0, 0.02))
    log = dict(_log(fz), level1_acceleration=np.zeros((3, fz.size)))
    window = window_metrics(log, np.ones(fz.size, dtype=bool), -15.0, np.zeros(fz.size),
                            period=0.02)
    assert set(flatten_metrics(window)) == set(catalogue.WINDOW_KEYS)
    depth = np.full((4, 4), 1e-6)
    removal = removal_metrics({"depth_m": depth, "region": depth > 0},
                              {"volume_m3": 1e-9, "face_volume_m3": 1e-9,
                               "contact_time_s": 10.0})
    assert {f"removal.{k}" for k in removal} == {
        m.key for m in catalogue.REMOVAL_METRICS}


def test_the_tune_files_names_are_the_catalogues():
    """tuning.spec's lists of the names a tune file may use (the integrator makes them
    selections of the catalogue): every one a catalogue key."""
    from drake_polish.tuning import spec
    assert tuple(spec.WINDOW_METRICS) == catalogue.WINDOW_KEYS
    assert set(spec.RUN_METRICS) <= set(catalogue.RUN_KEYS)


# ---------------------------------------------------------------------------------------
# Every table and figure names a metric as the catalogue does.

def _metrics_json():
    from test_pages import _metrics
    return _metrics(part_deviation_mm=0.074, path_length_m=1.2, path_completed_fraction=1.0,
                    coverage_pct=99.4,
                    removal={"volume_mm3": 3.2, "mean_depth_um": 1.1, "pv_um": 2.0,
                             "uniformity_rms_pct": 12.0, "coverage_pct": 86.5,
                             "rate_mm3_per_min": 4.0})


def test_comparison_md_names_each_row_by_its_heading():
    from drake_polish.views.comparison import ROWS, RUN_ROWS, comparison_table
    table = comparison_table({"a": _metrics_json(), "b": _metrics_json()})
    rows = [line.split("|")[1].strip() for line in table.splitlines()[2:]]
    for m in ROWS + RUN_ROWS:
        assert m.heading in rows, m.heading
    assert combined_heading(["gain.min", "gain.max", "gain.final"]) in rows
    assert "| switching gain u_z⁺ min / max / final (m/s) | 0.0000 / 0.0101 / 0.0003 |" \
        in table


def test_the_pages_name_each_metric_by_its_label_and_unit(tmp_path):
    from test_pages import _run_folder
    from drake_polish.views.html import HEADLINE, OPTIONAL
    from drake_polish.views.pages import write_comparison_page, write_run_page
    page = write_run_page(_run_folder(tmp_path / "run", _metrics_json())).read_text()
    labels = re.findall(r"<tr><th(?: title=\"[^\"]*\")?>([^<]+)</th>(?:<td class=\"unit\">"
                        r"([^<]*)</td>)?", page)
    found = {label: unit for label, unit in labels}
    for m in HEADLINE + OPTIONAL:
        assert m.label in found, m.label
    for m in select(["force_rms_error_N", "xy_rms_mm", "gain.min", "contact_fraction"]):
        assert found[m.label] == m.unit
    for name in ("a", "b"):
        _run_folder(tmp_path / "results" / name, _metrics_json(), plots=(), recording=False)
    page = write_comparison_page(tmp_path / "results", ["a", "b"]).read_text()
    for m in HEADLINE + OPTIONAL:
        assert re.search(rf">{re.escape(m.label)}</th><td class=\"unit\">"
                         rf"{re.escape(m.unit)}</td>", page), m.label


def test_the_sweeps_tables_and_figures_name_each_metric_by_its_heading(tmp_path):
    from test_sweep import _drift_rows, _drift_sweep
    from drake_polish.sweeps.figures import sweep_figures
    from drake_polish.sweeps.tables import PLOT_METRICS, SUMMARY_METRICS, summary_table
    sweep, rows = _drift_sweep(), _drift_rows()
    header = next(line for line in summary_table(sweep, rows).splitlines()
                  if line.startswith("| law |"))
    for key, _ in SUMMARY_METRICS:
        assert f"| {metric(key).heading} |" in header, key
    figures = dict(sweep_figures(sweep, rows))
    for key in PLOT_METRICS:
        assert figures[f"{key}.png"].axes[0].get_ylabel() == metric(key).heading


def test_no_module_but_the_catalogue_spells_a_metrics_label():
    """A label or heading written out as a string anywhere else would drift again."""
    words = {m.label for m in CATALOGUE.values() if " " in m.label} | {
        m.heading for m in CATALOGUE.values() if " " in m.heading}
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        relative = str(path.relative_to(PACKAGE))
        if relative == "results/catalogue.py":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Constant) and isinstance(node.value, str) and \
                    node.value.strip() in words:
                found.append(f"{relative}:{node.lineno}: {node.value!r}")
    assert not found, found


def test_the_drifted_labels_are_gone():
    """The drifted spellings of earlier versions: nowhere in the package."""
    for path in sorted(PACKAGE.rglob("*.py")):
        text = path.read_text()
        for old in ("x-y RMS", "force max |error|", "coverage of the target region (%)",
                    "u_z⁺ min (m/s)"):
            assert old not in text, f"{path}: {old}"


def test_metrics_json_is_not_touched_by_the_labels(tmp_path):
    """The catalogue only names and prints: a page written from metrics.json leaves it as
    it was, byte for byte."""
    from test_pages import _run_folder
    from drake_polish.views.pages import write_run_page
    folder = _run_folder(tmp_path / "run", _metrics_json())
    before = (folder / "metrics.json").read_bytes()
    write_run_page(folder)
    assert (folder / "metrics.json").read_bytes() == before
    assert json.loads(before)["gain"]["min"] == 6.4e-19


@pytest.mark.parametrize("key", sorted(CATALOGUE))
def test_a_metrics_note_if_any_is_a_phrase(key):
    note = metric(key).note
    assert note == "" or (note == note.strip() and not note.endswith("."))
