"""`drake-polish bench` on short runs: every field is reported, and the defaults converge.

The speed figures themselves are measured and reported (README, Performance), never
asserted: the machines are shared and noisy.
"""

import json

import pytest

from drake_polish.bench.bench import README_BEGIN, README_END, write_into_readme
from drake_polish.bench.measure import bench, profiled_split
from drake_polish.bench.report import TOLERANCES, convergence, pace_quarters, report
from drake_polish.cli import main

FIELDS = {"label", "plant_step", "duration", "real_time_factor", "controller_tick_us_median",
          "wall_per_step_us", "split_us", "profiled_window_s", "metrics", "pace", "removal",
          "repeats", "cpu_per_step_us", "side_by_side"}
SPLIT = {"plant", "ft_sensor", "plate_support", "ground_truth", "controller"}


@pytest.fixture(scope="module")
def short_bench():
    """The ASG comparison's first 6 s at the defaults (2.5 ms) and at the 1 ms reference."""
    return bench("comparison_asg", duration=6.0, profile_window=1.0)


@pytest.mark.slow
def test_bench_reports_every_field_for_both_configurations(short_bench):
    """Both runs carry every field; the split has the plant, the per-step systems and the
    controller, adds up to the clean wall time per step; the reference runs at 1 ms."""
    defaults, reference = short_bench
    for run in (defaults, reference):
        assert set(run) == FIELDS
        assert set(run["split_us"]) == SPLIT
        assert sum(run["split_us"].values()) == pytest.approx(run["wall_per_step_us"],
                                                              rel=1e-9)
        assert all(value >= 0 for value in run["split_us"].values())
        assert run["real_time_factor"] > 0 and run["controller_tick_us_median"] > 0
        assert run["metrics"]["status"] == "completed"
    assert defaults["plant_step"] == 0.0025 and reference["plant_step"] == 0.001
    text = report("comparison_asg", short_bench)
    for label in ("real-time factor", "controller tick median", "wall time per plant step",
                  "plant", "ft_sensor", "plate_support", "controller", "force RMS error",
                  "tilt RMS", "XY RMS error", "contact losses", "Convergence tolerances"):
        assert label in text, label


def test_the_profiled_window_is_split_by_the_diagrams_systems():
    """A short profiled window of comparison_asg with a removal map: the plant, each Python
    system of the station and the experiment by its name, the controller; the removal map's
    own key comes from its system, not from a list."""
    from drake_polish.scenario import load_polishing_scenario
    from drake_polish.config_io import resolve_shipped
    from drake_polish.systems.removal import ProcessConfig
    scenario = load_polishing_scenario(str(resolve_shipped("comparison_asg", "scenario")))
    split = profiled_split(scenario, 0.0, 0.2)
    assert list(split) == ["plant", "ft_sensor", "plate_support", "ground_truth", "controller"]
    assert split["controller"] > 0 and split["ft_sensor"] > 0
    scenario.process = ProcessConfig(grid=0.004)
    assert set(profiled_split(scenario, 0.0, 0.2)) == SPLIT | {"removal"}


def test_the_removal_report_gives_its_cost_and_its_pace_early_and_late():
    """bench --removal's table from two runs' fields: the cost per step and the pace over
    the first and last quarter (a pace that grows shows)."""
    def run(label, per_step, removal_us, slope_late):
        pace = [[0.5 * k, 0.5 * k * (1.0 if k < 30 else slope_late)] for k in range(1, 41)]
        return {"label": label, "duration": 20.0, "real_time_factor": 2.0,
                "wall_per_step_us": per_step, "split_us": {"removal": removal_us},
                "pace": pace, "removal": label == "removal on"}
    on, off = run("removal on", 1150.0, 150.0, 1.2), run("removal off", 1000.0, 0.0, 1.0)
    first, last = pace_quarters(on)
    assert first == pytest.approx(1.0) and last > 1.1
    text = report("raster_flat", [on, off])
    assert "+15.0%" in text and "| 150 |" in text and "first / last quarter" in text
    assert pace_quarters({"pace": [[0.5, 0.1]]}) == (None, None)


def test_the_removal_cost_is_the_median_of_each_rounds_own_ratio():
    """With rounds, the cost is taken within each round (wall and CPU time alike), then the
    median against the +15 % target: a round the machine slowed for both runs cancels."""
    from drake_polish.bench.bench import median_of_repeats
    from drake_polish.bench.report import removal_costs

    def repeat(label, wall, cpu):
        return {"label": label, "duration": 20.0, "real_time_factor": 2.0,
                "controller_tick_us_median": 900.0, "wall_per_step_us": wall,
                "cpu_per_step_us": cpu, "split_us": {"removal": 60.0}, "pace": [],
                "metrics": {}, "removal": label == "removal on"}
    on = median_of_repeats([repeat("removal on", w, c)
                            for w, c in [(1100, 1050), (1600, 1040), (1050, 1080)]])
    off = median_of_repeats([repeat("removal off", w, c)
                             for w, c in [(1000, 1000), (1500, 1000), (1000, 1000)]])
    assert removal_costs(on, off, 0) == pytest.approx([0.1, 1 / 15, 0.05])
    assert removal_costs(on, off, 1) == pytest.approx([0.05, 0.04, 0.08])
    text = report("raster_flat", [on, off])
    assert "+6.7%: met (≤ +15%) (median of +10.0%, +6.7%, +5.0%)" in text
    assert "| CPU time per plant step (µs) | 1050 | 1000 | +5.0% (median of +5.0%, +4.0%, +8.0%) |" in text
    # A round with the map 20 % dearer in two of three: not met.
    on["round_steps"] = [[1200, 1200], [1800, 1200], [1050, 1050]]
    assert "+20.0%: **not met**" in report("raster_flat", [on, off])
    assert "side by side" in text
    # Rounds that do not pair (a repeat without them): the medians' ratio, not a mismatch.
    short = dict(on, round_steps=on["round_steps"][:2])
    assert removal_costs(short, off, 0) == pytest.approx([1100 / 1000 - 1])
    on["side_by_side"] = off["side_by_side"] = False  # bench --serial
    assert "one process each, one after the other" in report("raster_flat", [on, off])


@pytest.mark.slow
def test_defaults_converge_to_the_reference_on_a_short_window(short_bench):
    """Over the first 6 s (approach, engagement, the circle under way) the 2.5 ms defaults
    agree with the 1 ms reference within the tolerances (seeded: the same numbers every run)."""
    defaults, reference = short_bench
    assert convergence(defaults, reference) == []
    for key, tolerance in TOLERANCES.items():
        assert abs(defaults["metrics"][key] - reference["metrics"][key]) <= tolerance


@pytest.mark.slow
def test_convergence_names_a_broken_tolerance(short_bench):
    """A difference beyond a tolerance is reported with the metric and the tolerance."""
    defaults, reference = short_bench
    worse = json.loads(json.dumps(defaults))
    worse["metrics"]["xy_rms_mm"] = reference["metrics"]["xy_rms_mm"] + 0.5
    broken = convergence(worse, reference)
    assert any("xy_rms_mm differs by 0.500 (tolerance 0.1)" in line for line in broken)


def test_bench_section_of_a_readme_is_replaced(tmp_path):
    """--readme replaces the text between the markers and nothing else; a README without
    them is refused with one line."""
    readme = tmp_path / "README.md"
    readme.write_text(f"# Title\nbefore\n{README_BEGIN}\nold\n{README_END}\nafter\n")
    write_into_readme(readme, "new table\n")
    assert readme.read_text() == f"# Title\nbefore\n{README_BEGIN}\nnew table\n{README_END}\nafter\n"
    plain = tmp_path / "PLAIN.md"
    plain.write_text("no markers\n")
    from drake_polish.errors import UsageError
    with pytest.raises(UsageError, match="section to replace"):
        write_into_readme(plain, "x")


@pytest.mark.parametrize("argv, expected", [
    (["bench", "--duration", "-1"], "--duration"),
    (["bench", "--window", "0"], "--window"),
    (["bench", "no_such_scenario"], "no such scenario file"),
    (["bench", "--repeat", "0"], "--repeat"),
])
def test_bench_bad_input_is_one_line_and_status_2(argv, expected, capsys):
    """Bad arguments to bench: one line naming the problem, exit 2."""
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and expected in err[0]


def _run(label, rtf, wall, plant, removal=None, pace=None):
    return {"label": label, "real_time_factor": rtf, "wall_per_step_us": wall,
            "split_us": {"plant": plant}, "removal": removal, "pace": pace or []}


def test_targets_report_compares_each_run_with_the_flat_plate_and_its_own_plant():
    """The targets table: a part's pace over the flat plate's (0.7), wall over plant per
    step (1.2×), a removal run's real-time factor (3) and its quarters' pace (10 %)."""
    from drake_polish.bench.targets import split_removal_suffix, targets_report
    pace = [[t, 0.3 * t] for t in range(0, 100, 10)]  # even: 0.3 s per s throughout
    data = {"comparison_asg": [_run("defaults", 3.0, 830, 700), _run("reference", 1.3, 0, 0)],
            "curved_cylinder": [_run("defaults", 2.4, 1000, 800), _run("reference", 1, 0, 0)],
            "curved_saddle": [_run("defaults", 1.8, 1300, 1000), _run("reference", 1, 0, 0)],
            "raster_flat+removal": [_run("removal on", 2.2, 1100, 800, True, pace),
                                    _run("removal off", 3.0, 800, 700, False)]}
    table = targets_report(data).splitlines()
    row = {line.split(" | ")[0].lstrip("| "): line for line in table if line.startswith("| ")}
    assert "1 (the reference)" in row["comparison_asg"]
    assert "0.80: met" in row["curved_cylinder"] and "1.25×: **not met**" in row["curved_cylinder"]
    assert "0.60: **not met**" in row["curved_saddle"]
    assert "1.19×: met" in row["comparison_asg"]
    assert "2.20: **not met** (≥ 3)" in row["raster_flat"]
    assert "(+0%): met" in row["raster_flat"]
    assert split_removal_suffix("raster_flat+removal") == ("raster_flat", True)
    assert split_removal_suffix("raster_flat") == ("raster_flat", False)
    assert targets_report({"curved_cylinder": data["curved_cylinder"]}) == ""


def test_repeats_are_reported_by_their_medians():
    """bench --repeat: each speed figure the median over the repeats, the metrics the first's,
    every repeat's real-time factor kept and shown."""
    from drake_polish.bench.bench import median_of_repeats
    runs = [{"label": "defaults", "real_time_factor": rtf, "controller_tick_us_median": tick,
             "wall_per_step_us": wall, "split_us": {"plant": plant, "controller": 100.0},
             "metrics": {"seed": k}, "pace": [[0, k]], "removal": None, "repeats": []}
            for k, (rtf, tick, wall, plant) in enumerate(
                [(3.0, 900, 800, 600), (2.0, 1000, 1200, 900), (3.2, 800, 780, 580)])]
    merged = median_of_repeats(runs)
    assert merged["real_time_factor"] == 3.0 and merged["wall_per_step_us"] == 800
    assert merged["split_us"] == {"plant": 600, "controller": 100.0}
    assert merged["metrics"] == {"seed": 0} and merged["pace"] == [[0, 0]]
    assert merged["repeats"] == [3.0, 2.0, 3.2]
    d, r = dict(merged), dict(merged)
    r["label"], r["plant_step"], d["plant_step"], d["duration"] = "reference", 0.001, 0.0025, 10
    d["profiled_window_s"] = 1.0
    d["metrics"] = r["metrics"] = {}
    assert "(median of 3; defaults: 3.00, 2.00, 3.20)" in report("x", [d, r])


def test_the_pace_ratio_of_repeats_is_the_median_of_each_rounds_own():
    """With rounds, a part's ratio to the flat plate is taken within each round (the same
    minutes of the machine), then the median: a slow round slows both and cancels."""
    from drake_polish.bench.targets import pace_ratio, targets_report
    rounds = [{"comparison_asg": [_run("defaults", flat, 800, 600), _run("reference", 1, 0, 0)],
               "curved_saddle": [_run("defaults", part, 900, 800), _run("reference", 1, 0, 0)]}
              for flat, part in [(3.0, 2.4), (2.0, 1.6), (3.2, 2.0)]]
    assert pace_ratio(rounds[0], "curved_saddle", rounds) == pytest.approx(0.8)
    assert pace_ratio(rounds[2], "curved_saddle") == pytest.approx(0.625)
    assert "0.80: met (median of 0.80, 0.80, 0.62)" in targets_report(rounds[0], rounds)
