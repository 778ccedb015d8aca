"""scripts/removal_tables.py: the removal study's tables from a sweep's runs.csv (nothing
simulated: a runs.csv written here)."""

import csv
import importlib.util
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "removal_tables.py"
spec = importlib.util.spec_from_file_location("removal_tables", SCRIPT)
removal_tables = importlib.util.module_from_spec(spec)
spec.loader.exec_module(removal_tables)


def write_runs(folder: Path, rows):
    columns = ["part", "law", "run", "status", "reason", "removal.uniformity_rms_pct",
               "phase.path.force_rms_error_N"]
    with (folder / "runs.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=columns)
        writer.writeheader()
        for part, law, status, uniform, force in rows:
            writer.writerow({"part": part, "law": law, "run": f"part={part}__law={law}",
                             "status": status, "reason": "" if status == "completed" else "x",
                             "removal.uniformity_rms_pct": uniform,
                             "phase.path.force_rms_error_N": force})


def test_ranks_within_a_part_and_a_stopped_run_unranked(tmp_path):
    write_runs(tmp_path, [("flat", "A", "completed", 40.0, 0.3),
                          ("flat", "B", "completed", 42.0, 0.2),
                          ("flat", "C", "completed", 41.0, 0.1),
                          ("flat", "D", "aborted", 10.0, ""),
                          ("hand", "A", "aborted", 300.0, "")])
    text = removal_tables.tables(tmp_path)
    flat = text[text.index("part = flat"):text.index("part = hand")]
    rows = {line.split("|")[1].strip(): line for line in flat.splitlines()
            if line.startswith("| ") and "status" not in line}
    # by removal: A 1, C 2, B 3; by force: C 1, B 2, A 3; D finished nothing: no rank.
    assert rows["A"].rstrip(" |").endswith("| 1 | 3")
    assert rows["C"].rstrip(" |").endswith("| 2 | 1")
    assert rows["D"].rstrip(" |").endswith("| — | —")
    assert "over the 3 finished runs: -0.50" in flat
    assert "0 finished runs: too few to rank" in text[text.index("part = hand"):]


def test_a_folder_without_runs_csv_is_refused(tmp_path, capsys):
    assert removal_tables.main([str(tmp_path)]) == 2
    assert "no runs.csv" in capsys.readouterr().err
