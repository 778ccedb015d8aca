"""The results pages (issue 25): a run's, a sweep's and the main job's index.html.

The pure-Python tests read the HTML written for small folders made here; they always run.
The browser tests open real pages in headless Chromium (tests/browser.py: Debian's chromium
and chromium-driver under Selenium, as .ci/run installs them) and skip in one line where
there is none. One browser serves the whole module.
"""

import csv
import json
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from queue import Empty, Queue

import pytest

from drake_polish.views import html as page_html, pages
from drake_polish.views.pages import (format_value, markdown_html, write_comparison_page,
                                            write_run_page, write_sweep_page)

import browser  # tests/browser.py (pytest puts the tests' folder on sys.path)

LAWS = ["comparison_fsg", "comparison_asg", "comparison_admittance", "comparison_pi",
        "comparison_impedance"]


# ---------------------------------------------------------------------------------------
# Small folders, written here.

def _png(path: Path, colour=(200, 40, 40), size=(60, 40)):
    from PIL import Image
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.new("RGB", size, colour).save(path)


def _metrics(**changes) -> dict:
    metrics = {
        "scenario": "comparison_asg", "description": "Section 8.2 with the discrete ASG.",
        "seed": 1, "duration_s": 100.0, "law": "M5", "force_law": "sliding_mode",
        "status": "completed", "reason": "", "t_end": 100.0, "real_time_factor": 0.91,
        "warnings": [], "t_engaged": 2.84, "samples": 3000,
        "force_rms_error_N": 0.2432291092285797, "force_max_abs_error_N": 0.9492228,
        "contact_fraction": 1.0, "contact_losses": 0, "sliding_fraction": 0.5637,
        "tilt_rms_deg": 0.1656, "tilt_max_deg": 0.3526, "xy_rms_mm": 0.4290,
        "accel_z_rms": 0.02204, "gain": {"min": 6.4e-19, "max": 0.01008, "median": 0.002,
                                         "final": 0.000336},
        "phases": [
            {"name": "supported", "t0": 0.0, "t1": 25.0, "samples": 700,
             "force_rms_error_N": 0.31, "contact_fraction": 1.0, "contact_losses": 0},
            {"name": "corner lifted", "t0": 26.0, "t1": 70.0, "samples": 0, "too_short": True},
        ],
    }
    metrics.update(changes)
    return metrics


def _run_folder(folder: Path, metrics=None, scenario_yaml: str = "name: comparison_asg\n",
                plots=("force", "constraints", "pose", "path"), recording=True) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    if metrics is not None:
        (folder / "metrics.json").write_text(json.dumps(metrics))
    if scenario_yaml is not None:
        (folder / "scenario.yaml").write_text(scenario_yaml)
    for name in plots:
        _png(folder / "plots" / f"{name}.png")
    if recording:
        (folder / "recording.html").write_text("<!DOCTYPE html><title>recording</title>")
    return folder


def _sweep_folder(folder: Path) -> Path:
    """Two axes (law, seed), four runs, one aborted, run pages for all but one."""
    import yaml
    folder.mkdir(parents=True)
    (folder / "sweep.yaml").write_text(yaml.safe_dump({
        "kind": "sweep", "name": "law_by_seed", "description": "FSG and ASG over seeds.",
        "axes": {"law": {"FSG": {}, "ASG": {}}, "seed": {"path": "seed", "values": [1, 2]}}}))
    columns = ["law", "seed", "run", "status", "reason", "force_rms_error_N",
               "contact_losses", "phase.supported.force_rms_error_N"]
    rows = [["FSG", 1, "law=FSG__seed=1", "completed", "", 0.2432291092285797, 0, 0.25],
            ["FSG", 2, "law=FSG__seed=2", "aborted", "supervisor: <contact> lost", 1.5, 2, ""],
            ["ASG", 1, "law=ASG__seed=1", "completed", "", 0.4176280071050112, 0, 0.41],
            ["ASG", 2, "law=ASG__seed=2", "completed", "", 0.0123456, 0, 0.01]]
    with open(folder / "runs.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(columns)
        writer.writerows(rows)
    for row in rows[:3]:
        _run_folder(folder / "runs" / row[2], _metrics(status=row[3]), plots=(),
                    recording=False)
        write_run_page(folder / "runs" / row[2])
    (folder / "summary.md").write_text(
        "# law_by_seed\n\nFSG and ASG over seeds.\n\nMean and worst over the seeds.\n\n"
        "| law | runs | force_rms_error_N mean / worst |\n|---|---|---|\n"
        "| FSG | 2 | 0.8716 / 1.5 |\n| ASG | 2 | 0.2150 / 0.4176 |\n")
    for name in ("force_rms_error_N", "contact_losses", "map"):
        _png(folder / "plots" / f"{name}.png")
    (folder / "map.md").write_text("# law_by_seed: disturbance map\n\nHeld up to: `drift_m`."
                                   "\n\n| law | held up to |\n|---|---|\n| FSG | 0.02 |\n")
    return folder


def _srcs(page: str):
    return re.findall(r'<img src="([^"]+)"', page)


# ---------------------------------------------------------------------------------------
# Pure Python: what the HTML holds.

@pytest.mark.parametrize("value, text", [
    (0.2432291092285797, "0.2432"), (1485.0090005893435, "1485"), (12345.6, "12350"),
    (6.375108774214766e-19, "6.375e-19"), (0.0084, "0.0084"), (1.0, "1"), (0, "0"),
    (259, "259"), (None, "—"), (float("nan"), "—"), (True, "yes"), ([], "none")])
def test_numbers_read_with_four_significant_digits(value, text):
    assert format_value(value) == text


def test_run_page_shows_the_scenario_status_metrics_units_figures_and_recording(tmp_path):
    folder = _run_folder(tmp_path / "run", _metrics(), plots=("pose", "force", "removal",
                                                              "constraints", "path"))
    path = write_run_page(folder)
    assert path == folder / "index.html"
    page = path.read_text()
    assert "<h1>comparison_asg" in page and "Section 8.2 with the discrete ASG." in page
    assert 'class="badge status-completed">completed<' in page
    assert ">0.2432<" in page and ">N<" in page and ">deg<" in page and ">m/s²<" in page
    assert "switching gain u_z⁺ final" in page and ">0.000336<" in page
    # The figures in the run's order, linked beside the page, each with a caption.
    assert _srcs(page) == [f"plots/{n}.png" for n in
                           ("force", "constraints", "pose", "path", "removal")]
    assert page.count("<figcaption>") == 5
    assert 'width="60" height="40"' in page
    # The recording is linked, and its frame gets its src only on a click.
    assert '<a href="recording.html">' in page
    assert re.search(r'<iframe[^>]*data-src="recording\.html"', page)
    assert not re.search(r"<iframe[^>]*\ssrc=", page)
    # Offline: nothing is fetched from anywhere but this folder.
    assert not re.search(r'(src|href)="(https?:)?//', page)
    assert "@import" not in page and "url(http" not in page


def test_optional_metrics_show_only_when_the_run_has_them(tmp_path):
    plain = write_run_page(_run_folder(tmp_path / "plain", _metrics())).read_text()
    assert "path length" not in plain and "volume removed" not in plain
    metrics = _metrics(path_length_m=4.613713, path_completed_fraction=0.063,
                       coverage_pct=18.93, removal={
                           "volume_mm3": 10.604, "mean_depth_um": 0.0719, "pv_um": 1.0438,
                           "uniformity_rms_pct": 234.13, "coverage_pct": 18.476,
                           "rate_mm3_per_min": 22.854, "contact_time_s": 27.8})
    page = write_run_page(_run_folder(tmp_path / "removal", metrics)).read_text()
    for text in ("path length", ">4.614<", "volume removed",
                 ">10.6<", "mm³", "mean depth removed", "µm", "removal peak to valley",
                 "removal non-uniformity RMS", ">234.1<", "removal rate", "mm³/min"):
        assert text in page, text
    # The two coverages, named apart: the path's (the tool's face over the target region)
    # and the removal's (the region removed to half the mean depth or more).
    assert re.search(r">path coverage</th><td class=\"num\"[^>]*>18.93<", page)
    assert re.search(r">removal coverage</th><td class=\"num\"[^>]*>18.48<", page)
    assert "coverage of the target region" not in page
    assert "removal.contact_time_s" in page  # the rest of the removal object, as it is


def test_the_switching_gain_prints_0_below_its_floor_and_keeps_its_value_on_hover(tmp_path):
    from drake_polish.results.catalogue import GAIN_FLOOR_M_PER_S
    metrics = _metrics(gain={"min": 6.375108774214766e-19, "max": 0.01008, "median": 0.002,
                             "final": 2 * GAIN_FLOOR_M_PER_S})
    page = write_run_page(_run_folder(tmp_path / "run", metrics)).read_text()
    assert re.search(r'u_z⁺ min</th><td class="unit">m/s</td>'
                     r'<td class="num" title="6.375108774214766e-19">0</td>', page)
    assert ">2e-09<" in page  # above the floor: the value
    assert "6.375e-19" not in page


def test_a_phase_too_short_to_report_says_so(tmp_path):
    page = write_run_page(_run_folder(tmp_path / "run", _metrics())).read_text()
    assert re.search(r'<td class="too-short" rowspan="\d+">too short</td>', page)
    assert "corner lifted" in page and ">0.31<" in page


def test_html_in_the_scenario_and_metrics_is_escaped(tmp_path):
    yaml_text = 'description: "<script>alert(1)</script> & <b>bold</b>"\n'
    metrics = _metrics(description="a <b>plate</b> & <script>x()</script>",
                       warnings=["<img src=x onerror=alert(1)>"])
    page = write_run_page(_run_folder(tmp_path / "run", metrics, yaml_text)).read_text()
    assert "&lt;script&gt;alert(1)&lt;/script&gt; &amp; &lt;b&gt;bold&lt;/b&gt;" in page
    assert "a &lt;b&gt;plate&lt;/b&gt; &amp; &lt;script&gt;x()&lt;/script&gt;" in page
    assert "&lt;img src=x onerror=alert(1)&gt;" in page
    assert "<script>alert" not in page and "<script>x()" not in page and "<img src=x" not in page


def test_an_aborted_run_shows_its_status_in_colour_and_its_reason(tmp_path):
    metrics = _metrics(status="aborted", reason="supervisor: contact lost (|Fz| < 1 N)",
                       warnings=["phase 'supported again' too short"])
    page = write_run_page(_run_folder(tmp_path / "run", metrics)).read_text()
    assert 'class="badge status-aborted">aborted<' in page
    assert re.search(r'class="notice status-aborted"><p><strong>aborted</strong>: '
                     r"supervisor: contact lost \(\|Fz\| &lt; 1 N\)", page)
    assert "1 warning</strong>" in page and "phase &#x27;supported again&#x27; too short" in page
    assert ".status-aborted" in page  # the colour, in the inlined style sheet


def test_a_failed_run_with_few_files_still_gets_a_page(tmp_path):
    metrics = {"scenario": "comparison_asg", "status": "failed", "reason":
               "simulation error at t = 0.120 s: boom", "warnings": [], "t_end": 0.12}
    folder = _run_folder(tmp_path / "run", metrics, scenario_yaml=None, plots=(),
                         recording=False)
    page = write_run_page(folder).read_text()
    assert "status-failed" in page and "boom" in page
    assert "<img" not in page and "recording.html" not in page and "scenario.yaml" not in page
    assert "No samples in contact" in page
    empty = tmp_path / "empty"
    empty.mkdir()
    assert "no readable metrics.json" in write_run_page(empty).read_text()


def test_a_dc_motor_run_shows_its_methods_and_windows(tmp_path):
    windows = [{"t0": 0.5, "t1": 2.0, "label": "J_m = 0.1"},
               {"t0": 3.0, "t1": 5.0, "label": "J_m = 0.3"}]
    metrics = {
        "scenario": {"kind": "dc_motor", "name": "dc_motor_inertia",
                     "description": "Fig. 2: FSG and M1-M5 with J_m <changing>.",
                     "duration": 8.0, "windows": windows},
        "methods": {law: {"phases": [dict(w, error_rms=0.0017 * (i + 1), gain_mean=100.0 + i)
                                     for w in windows], "gain_final": 100.0 + i,
                          "gain_max": 120.0 + i} for i, law in enumerate(["FSG", "M5"])}}
    folder = _run_folder(tmp_path / "motor", metrics, scenario_yaml=None,
                         plots=("gain_per_method", "overview"), recording=False)
    page = write_run_page(folder).read_text()
    assert "<h1>dc_motor_inertia" in page and "J_m &lt;changing&gt;." in page
    assert ">gain_final<" in page and ">FSG<" in page and ">M5<" in page and ">121<" in page
    assert "J_m = 0.1 (0.5–2 s)" in page and "J_m = 0.3 (3–5 s)" in page
    assert ">0.0034<" in page and ">error_rms<" in page
    assert _srcs(page) == ["plots/overview.png", "plots/gain_per_method.png"]
    assert "kind: dc_motor" in page  # the scenario, as YAML text


def test_a_page_is_written_whole_with_normal_permissions_and_quickly(tmp_path, monkeypatch):
    folder = _run_folder(tmp_path / "run", _metrics())
    (folder / "log.npz").write_bytes(b"not read" * 1_000_000)  # a page never reads the log
    start = time.perf_counter()
    write_run_page(folder)
    assert time.perf_counter() - start < 0.2
    assert sorted(p.name for p in folder.iterdir()) == [
        "index.html", "log.npz", "metrics.json", "plots", "recording.html", "scenario.yaml"]
    mask = os.umask(0)
    os.umask(mask)
    assert (folder / "index.html").stat().st_mode & 0o777 == 0o666 & ~mask
    # A write that fails leaves the page that was there, and no temporary file.
    before = (folder / "index.html").read_text()

    def fail(*args):
        raise OSError("disk full")
    monkeypatch.setattr(page_html.os, "replace", fail)  # where the page is written
    with pytest.raises(OSError):
        write_run_page(folder)
    assert (folder / "index.html").read_text() == before
    assert not [p for p in folder.iterdir() if p.name.startswith(".index.")]


def test_a_page_written_in_a_temporary_folder_holds_after_the_rename(tmp_path):
    # The run code writes its folder as .NAME.xxxx.tmp and renames it when complete: the
    # page must name nothing of the temporary folder, and link only relatively.
    scratch = _run_folder(tmp_path / ".run.k3j2.tmp", _metrics())
    write_run_page(scratch)
    scratch.rename(tmp_path / "run")
    page = (tmp_path / "run" / "index.html").read_text()
    assert "k3j2" not in page and str(tmp_path) not in page
    assert all(not src.startswith(("/", "file:")) for src in _srcs(page))


def test_sweep_page_has_every_column_axes_first_and_a_table_without_javascript(tmp_path):
    folder = _sweep_folder(tmp_path / "sweep")
    page = write_sweep_page(folder).read_text()
    table = page[page.index('<table id="runs"'):page.index("</table>", page.index('<table id="runs"'))]
    found = re.findall(r'data-index="(\d+)"[^>]*data-column="([^"]+)"', table)
    columns = [name for _, name in sorted(found, key=lambda f: int(f[0]))]
    assert columns == ["law", "seed", "run", "status", "reason", "force_rms_error_N",
                       "contact_losses", "phase.supported.force_rms_error_N"]
    # The runs counted completed, aborted and failed apart, in the header.
    header = page[:page.index("</header>")]
    assert re.findall(r'class="badge status-(\w+)">(\d+) (\w+)<', header) == [
        ("completed", "3", "completed"), ("aborted", "1", "aborted"), ("failed", "0", "failed")]
    # A column's full name on hover: its catalogue heading, with its phase.
    assert 'data-column="phase.supported.force_rms_error_N" title="force RMS error (N), ' \
           "phase &#x27;supported&#x27;\"" in table
    # Plain rows in the HTML itself: the table is there with JavaScript off; the filter box,
    # which needs it, is hidden until the script shows it.
    assert table.count("<tr>") == 2 + 4  # the header's two rows, the runs
    # A phase's columns sit under one cell naming the phase, each saying only its metric.
    assert '<th scope="colgroup" colspan="1" class="phase-group"><span>phase &#x2018;supported' in table
    assert '>force_<wbr>rms_<wbr>error_<wbr>N</th></tr></thead>' in table
    assert '<p class="filter" hidden>' in page
    assert ">0.2432<" in table and 'data-v="0.2432291092285797"' in table and ">0.01235<" in table
    assert 'data-type="number" data-column="force_rms_error_N"' in table
    assert 'data-type="text" data-column="law"' in table
    assert '<td class="status-aborted">aborted</td>' in table
    assert "supervisor: &lt;contact&gt; lost" in table
    # Each run links to its page; one without a page yet, to its folder.
    assert 'href="runs/law%3DFSG__seed%3D1/index.html"' in table
    assert 'href="runs/law%3DASG__seed%3D2/"' in table
    # The summary (its table as HTML) and the figures, the map's apart.
    assert "Mean and worst over the seeds." in page and "<td class=\"num\">0.8716 / 1.5</td>" in page
    assert page.count("<h1>") == 1 and "law_by_seed: disturbance map" in page
    assert "<code>drift_m</code>" in page
    assert _srcs(page) == ["plots/contact_losses.png", "plots/force_rms_error_N.png",
                           "plots/map.png"]
    assert "force RMS error (N) over the sweep" in page


def test_a_study_page_counts_its_trials_runs(tmp_path):
    import yaml
    from drake_polish.views.pages import write_study_page
    folder = tmp_path / "study"
    folder.mkdir()
    (folder / "tune.yaml").write_text(yaml.safe_dump({"name": "s", "parameters": []}))
    (folder / "trials.csv").write_text(
        "trial,state,runs.completed,runs.aborted,runs.failed\n0,COMPLETE,2,0,0\n"
        "1,COMPLETE,1,1,0\n2,FAIL,1,0,1\n3,FAIL,,,\n")
    header = write_study_page(folder).read_text().split("</header>")[0]
    assert re.findall(r'class="badge status-(\w+)">(\d+) ', header) == [
        ("completed", "4"), ("aborted", "1"), ("failed", "1")]


def test_a_sweep_folder_without_its_tables_yet_gets_a_page(tmp_path):
    (tmp_path / "sweep").mkdir()
    (tmp_path / "sweep" / "sweep.yaml").write_text("name: s\naxes: {seed: {}}\n")
    page = write_sweep_page(tmp_path / "sweep").read_text()
    assert "No runs.csv yet" in page and "<img" not in page


def test_comparison_page_puts_the_laws_side_by_side(tmp_path):
    folder = tmp_path / "results"
    for i, name in enumerate(LAWS):
        _run_folder(folder / name, _metrics(scenario=name, law=name.split("_")[1],
                                            force_rms_error_N=0.2 + 0.1 * i))
    (folder / "comparison.md").write_text(
        "| metric | comparison_fsg (FSG) | comparison_asg (M5) |\n|---|---|---|\n"
        "| **contact phase** | | |\n| force RMS error (N) | 0.25 | 0.47 |\n"
        "| **corner lifted** | | |\n| force RMS error (N) | too short | too short |\n")
    page = write_comparison_page(folder, LAWS).read_text()
    header = page[page.index('<table class="comparison">'):page.index("</thead>")]
    assert re.findall(r'href="([^"]+)"', header) == [f"{name}/index.html" for name in LAWS]
    assert '<td class="num best"' in page and ">0.2<" in page and ">0.6<" in page
    assert _srcs(page) == [f"{n}/plots/{s}.png" for s in ("force", "constraints") for n in LAWS]
    for name in LAWS:  # every figure links to its run's page
        assert f'<a href="{name}/index.html"><img src="{name}/plots/force.png"' in page
    assert '<tr class="section"><td><strong>contact phase</strong></td>' in page
    assert '<td class="too-short">too short</td>' in page


def test_markdown_is_escaped():
    html = markdown_html("# <b>t</b>\n\nx < y & `a<b`\n\n- one **two**\n")
    assert html == ("<h3>&lt;b&gt;t&lt;/b&gt;</h3>\n<p>x &lt; y &amp; <code>a&lt;b</code></p>\n"
                    "<ul><li>one <strong>two</strong></li></ul>")


def test_the_page_assets_are_package_data():
    # They are inlined into every page: a wheel must carry them (pyproject's package-data).
    text = (Path(__file__).parents[1] / "pyproject.toml").read_text()
    assert re.search(r'^"drake_polish\.views" = \["page_assets/\*"\]', text, re.MULTILINE)
    assert {p.name for p in pages.ASSETS.iterdir()} >= {"page.css", "page.js"}


# ---------------------------------------------------------------------------------------
# In a real browser.

@pytest.fixture(scope="module")
def chrome(tmp_path_factory):
    reason = browser.unavailable()
    if reason is not None:
        pytest.skip(reason)
    driver = browser.start(tmp_path_factory.mktemp("chromium-profile"))
    yield driver
    driver.quit()


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    """A real 3 s run of comparison_asg (plots and recording) with its page."""
    from drake_polish.cli import main
    out = tmp_path_factory.mktemp("pages") / "run"
    assert main(["run", "comparison_asg", "--duration", "3", "--out", str(out)]) == 0
    write_run_page(out)
    return out


def _open(chrome, path: Path):
    chrome.get(browser.file_url(path))
    browser.wait_for(chrome, "return document.readyState === 'complete'")


@pytest.mark.slow
def test_browser_run_page_loads_every_image_and_shows_status_and_metrics(chrome, short_run):
    _open(chrome, short_run / "index.html")
    images = chrome.execute_script(
        "return Array.from(document.images).map(i => [i.getAttribute('src'), i.complete, "
        "i.naturalWidth])")
    assert {src for src, _, _ in images} >= {"plots/force.png", "plots/constraints.png",
                                             "plots/pose.png", "plots/path.png"}
    assert all(complete and width > 0 for _, complete, width in images), images
    metrics = json.loads((short_run / "metrics.json").read_text())
    badge = chrome.find_element("css selector", "h1 .badge.status-completed")
    assert badge.text == metrics["status"] == "completed" and badge.is_displayed()
    text = chrome.find_element("id", "metrics").text
    assert "force RMS error" in text and format_value(metrics["force_rms_error_N"]) in text
    # The recording's frame is empty until asked for, then loads the recording.
    frame = chrome.find_element("css selector", "#recording-frame iframe")
    assert frame.get_attribute("src") in (None, "")
    chrome.find_element("css selector", "button[data-frame]").click()
    assert frame.get_attribute("src").endswith("/recording.html") and frame.is_displayed()


@pytest.mark.slow
def test_browser_recording_draws_the_scene_and_replays_the_run(chrome, short_run):
    """recording.html (Drake's Meshcat.StaticHtml()) keeps its three.js viewer in the global
    `viewer`; browser.meshcat_image pauses its Animator, seeks a time and renders the
    canvas to a PNG (viewer.capture_image). The scene must show against the bare
    background (Drake's objects hidden), and the arm must have moved between the start
    and the end of the replay."""
    _open(chrome, short_run / "recording.html")
    browser.wait_for(chrome, browser.MESHCAT_READY, 60)
    browser.wait_for(chrome, browser.ANIMATION_READY, 60)
    duration = chrome.execute_script("return viewer.animator.duration")
    assert duration == pytest.approx(3.0, abs=0.1)
    start = browser.meshcat_image(chrome, 0.0)
    end = browser.meshcat_image(chrome, duration)
    background = browser.meshcat_image(chrome, 0.0, scene=False)
    assert browser.colours(start) > 100
    assert browser.changed_fraction(start, background) > 0.05  # the arm, the table, the plate
    assert browser.changed_fraction(start, end) > 0.005        # the arm went down to the plate


def _run_a_tiny_sweep(folder: Path):
    from drake_polish.cli import main
    spec = folder.parent / "two_seeds.yaml"
    spec.write_text("kind: sweep\nname: two_seeds\ndescription: Two seeds, 1 s each.\n"
                    "base: comparison_asg\naxes:\n  seed: {path: seed, values: [1, 2]}\n")
    assert main(["sweep", str(spec), "--duration", "1", "--workers", "2", "--out",
                 str(folder)]) == 0
    for run in (folder / "runs").iterdir():
        write_run_page(run)
    write_sweep_page(folder)


def _comparison_folder(folder: Path) -> Path:
    """The main job's results/: five laws, each with force.png and constraints.png of the
    size the run writes them (1210 x 418 and 1210 x 1430 px)."""
    for i, name in enumerate(LAWS):
        _run_folder(folder / name, _metrics(scenario=name, law=name.split("_")[1]),
                    plots=(), recording=False)
        _png(folder / name / "plots" / "force.png", (40, 40 + 40 * i, 160), (1210, 418))
        _png(folder / name / "plots" / "constraints.png", (160, 40 + 40 * i, 40), (1210, 1430))
    write_comparison_page(folder, LAWS)
    return folder


# Where each of the overview's figures is, its drawn and natural widths, and the page's.
FIGURE_BOXES = """
const figures = Array.from(document.querySelectorAll('#figures .laws figure'));
return {
  page: document.documentElement.scrollWidth, window: document.documentElement.clientWidth,
  figures: figures.map(f => {
    const img = f.querySelector('img'), r = img.getBoundingClientRect();
    return {law: (f.querySelector('figcaption') || {}).textContent || '',
            src: img.getAttribute('src'),
            left: r.left, right: r.right, width: r.width, natural: img.naturalWidth,
            loaded: img.complete && img.naturalWidth > 0};
  })};
"""


@pytest.mark.slow
def test_browser_overview_shows_every_law_legibly_at_1400_px(chrome, tmp_path):
    """At 1400 px every law's force.png and constraints.png is within the window (nothing
    off to the side, no sideways scrolling) and drawn at 90 % of its size or more: its
    text as the run wrote it, ~14 px for the ticks, ~11 px for the legends."""
    folder = _comparison_folder(tmp_path / "results")
    size = chrome.get_window_size()
    try:
        chrome.set_window_size(1400, 900)
        _open(chrome, folder / "index.html")
        boxes = chrome.execute_script(FIGURE_BOXES)
    finally:
        chrome.set_window_size(size["width"], size["height"])
    assert boxes["page"] <= boxes["window"] <= 1400
    assert sorted(f["src"] for f in boxes["figures"]) == sorted(
        f"{n}/plots/{s}.png" for n in LAWS for s in ("force", "constraints"))
    for f in boxes["figures"]:
        assert f["loaded"], f
        assert 0 <= f["left"] and f["right"] <= boxes["window"], f
        assert f["width"] >= 0.9 * f["natural"], f
        assert f["src"].split("/")[0] in f["law"], f  # under its law's name


def _column(chrome, name: str):
    index = int(chrome.find_element(
        "css selector", f'#runs th[data-column="{name}"]').get_attribute("data-index"))
    return chrome.execute_script(
        "return Array.from(document.querySelectorAll('#runs tbody tr'))"
        ".map(tr => parseFloat(tr.cells[arguments[0]].dataset.v))", index)


@pytest.mark.slow
def test_browser_sweep_table_sorts_filters_and_links(chrome, tmp_path):
    folder = tmp_path / "sweep"
    _run_a_tiny_sweep(folder)
    _open(chrome, folder / "index.html")
    metric = "real_time_factor"  # differs from run to run, whatever the runs did
    before = _column(chrome, metric)
    assert len(before) == 2 and before[0] != before[1]
    header = chrome.find_element("css selector", f'#runs th[data-column="{metric}"]')
    header.click()
    ascending = _column(chrome, metric)
    assert ascending == sorted(before) and header.get_attribute("aria-sort") == "ascending"
    header.click()
    descending = _column(chrome, metric)
    assert descending == sorted(before, reverse=True)
    assert before in (ascending, descending) and ascending != descending
    # The filter box shows the rows that match.
    box = chrome.find_element("css selector", "input[data-filter]")
    box.send_keys("seed=2")
    visible = [r.text for r in chrome.find_elements("css selector", "#runs tbody tr")
               if r.is_displayed()]
    assert len(visible) == 1 and "seed=2" in visible[0]
    # A run's name opens its page.
    chrome.find_element("link text", "seed=2").click()
    browser.wait_for(chrome, "return document.readyState === 'complete'")
    assert chrome.current_url.endswith("/runs/seed%3D2/index.html")
    assert chrome.find_element("css selector", "h1").text.startswith("comparison_asg")


def _stderr_lines(process) -> Queue:
    """The process' stderr, line by line, read on a thread (so its pipe never fills)."""
    lines = Queue()

    def read():
        for line in process.stderr:
            lines.put(line)
    threading.Thread(target=read, daemon=True).start()
    return lines


def _drained(lines: Queue) -> str:
    """What the process wrote to stderr and is still in the queue (the reader thread reads
    on until the process ends)."""
    time.sleep(0.5)  # the reader's last lines
    seen = []
    while True:
        try:
            seen.append(lines.get_nowait())
        except Empty:
            return "".join(seen)


def _meshcat_url(lines: Queue, timeout: float = 120.0) -> str:
    seen, deadline = [], time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            line = lines.get(timeout=1.0)
        except Empty:
            continue
        seen.append(line)
        match = re.search(r"Meshcat: (http://localhost:\d+) \(live", line)
        if match:
            return match.group(1)
    raise AssertionError(f"no Meshcat URL on stderr: {''.join(seen)!r}")


@pytest.mark.slow
def test_browser_live_meshcat_shows_the_running_scene(chrome, tmp_path):
    process = subprocess.Popen(
        [sys.executable, "-m", "drake_polish.cli", "run", "comparison_asg", "--meshcat",
         "--realtime-rate", "1", "--duration", "20", "--out", str(tmp_path / "live")],
        stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
        text=True)
    lines = _stderr_lines(process)
    failure = None
    try:
        url = _meshcat_url(lines)
        chrome.set_window_size(640, 480)  # a smaller canvas: software WebGL beside the run
        chrome.get(url)
        browser.wait_for(chrome, browser.MESHCAT_READY, 60)
        scene = browser.meshcat_image(chrome, size=(400, 300))
        background = browser.meshcat_image(chrome, scene=False, size=(400, 300))
        assert browser.colours(scene) > 100
        assert browser.changed_fraction(scene, background) > 0.05
    except Exception as e:  # reported below, with what the run said
        failure = e
    finally:
        chrome.set_window_size(1280, 900)
        process.send_signal(signal.SIGINT)
        try:
            code = process.wait(timeout=60)
        except subprocess.TimeoutExpired:
            process.kill()
            raise
    said = f"its stderr ended: {_drained(lines)[-3000:]}"
    if failure is not None:
        raise AssertionError(f"{type(failure).__name__}: {failure}; {said}") from failure
    # Ctrl-C mid-run (130), or once the finished run is held (0, "Meshcat: closed").
    assert code in (0, 130), f"exit {code}; {said}"
