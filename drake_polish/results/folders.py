"""Output folders: what is in one, and whether --force may replace it.

Nothing a user has is lost: `--force` replaces only a folder this project wrote for the
same kind of output, recognised by the project's own files (a run folder by its
metrics.json and nothing but what a run writes; a sweep folder by its sweep.yaml and
runs.csv and nothing but what a sweep writes). Any other existing folder is refused in one
line that says what is in it. Folders are made with the user's normal permissions (the
umask's), not the 0700 of a temporary folder.
"""

import contextlib
import os
import re
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import List, Optional

from drake_polish.errors import OutputExistsError

# What a run writes into its folder (runs.run, the sweep's run.json), and a sweep
# into its own.
RUN_ENTRIES = {"metrics.json", "log.npz", "plots", "recording.html", "diagram.dot",
               "run.json", "index.html", "removal.npz", "bridge.json", "path.json",
               "scenario.yaml",
               ".split"}  # a split run's raw logs, kept if its folder could not be written
# A dwell plan's closed loop (runs.dwell) writes these beside a run's, and a run folder
# per iteration.
DWELL_ENTRIES = {"plan.md", "dwell.npz"}
DWELL_ITERATION = re.compile(r"^iter_\d+$")
SWEEP_ENTRIES = {"sweep.yaml", "runs.csv", "runs.csv.tmp", "summary.md", "map.md", "plots",
                 "runs", "index.html"}


# The temporary names this project's writers use (tempfile's random part between): a
# run's or a sweep's run folder while it is written (.<name>.XXXX.tmp), a page while it is
# written (.index.XXXX.html.tmp). A folder holding one is still this project's.
TEMPORARY = re.compile(r"^\.[^/]+\.tmp$")


def current_umask() -> int:
    """The process's umask, read without changing it (os.umask sets it to read it, which
    races with any thread creating a file meanwhile); the setting way where /proc has
    none."""
    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except OSError:
        pass
    mask = os.umask(0)
    os.umask(mask)
    return mask


def make_public(path: Path):
    """Gives a folder made by mkdtemp (0700) the permissions a plain mkdir would."""
    os.chmod(path, 0o777 & ~current_umask())


def is_run_folder(path: Path) -> bool:
    """A run's folder (its metrics.json), or a plan's (--plan-only: its path.json), holding
    nothing but what those write."""
    path = Path(path)
    if not ((path / "metrics.json").is_file() or (path / "path.json").is_file()):
        return False
    return all(entry.name in RUN_ENTRIES or TEMPORARY.match(entry.name)
               or (entry.name in DWELL_ENTRIES and (path / "plan.md").is_file())
               or (DWELL_ITERATION.match(entry.name) and is_run_folder(entry))
               for entry in path.iterdir())


def is_sweep_folder(path: Path) -> bool:
    path = Path(path)
    if not ((path / "sweep.yaml").is_file() and (path / "runs.csv").is_file()):
        return False
    if not all(entry.name in SWEEP_ENTRIES or TEMPORARY.match(entry.name)
               for entry in path.iterdir()):
        return False
    runs = path / "runs"
    return not runs.exists() or all(
        is_run_folder(run) or (TEMPORARY.match(run.name) and run.is_dir())
        for run in runs.iterdir())


TUNE_ENTRIES = {"tune.yaml", "study.db", "study.db-journal", "trials", "trials.csv",
                "best.yaml", "pareto", "plots", "summary.md", "index.html"}


def is_tune_folder(path: Path) -> bool:
    """A tuning study's folder: its files, and under trials/ a folder per trial holding
    the runs of its cases (run folders) and nothing else."""
    path = Path(path)
    if not ((path / "tune.yaml").is_file() and (path / "study.db").is_file()
            and all(entry.name in TUNE_ENTRIES or TEMPORARY.match(entry.name)
                    for entry in path.iterdir())):
        return False
    trials = path / "trials"
    return not trials.exists() or all(
        trial.is_dir() and all(is_run_folder(run) or (TEMPORARY.match(run.name) and
                                                         run.is_dir())
                               for run in trial.iterdir())
        for trial in trials.iterdir())


TIF_ENTRIES = {"tif.json", "tif.npz", "stroke.csv", "stroke", "spot", "plots"}


def is_tif_folder(path: Path) -> bool:
    """A footprint's folder (`drake-polish tif`): tif.json, its map and figure, and the
    stroke's and the spot's run folders."""
    path = Path(path)
    if not (path / "tif.json").is_file():
        return False
    return all((entry.name in TIF_ENTRIES and (entry.name not in ("stroke", "spot")
                                              or is_run_folder(entry)))
               or TEMPORARY.match(entry.name) for entry in path.iterdir())


def describe(path: Path) -> str:
    """What an existing folder holds, in a few words ("5 run folders and comparison.md")."""
    path = Path(path)
    if not path.is_dir():
        return "a file" if path.exists() else "nothing"
    entries = sorted(path.iterdir())
    if not entries:
        return "nothing"
    if is_sweep_folder(path):
        return "a sweep's results"
    if is_tune_folder(path):
        return "a tuning study's results"
    if is_run_folder(path):
        return "a run's results"
    return _summarise(entries, path)


def _summarise(entries, root: Path, shown_at_most: int = 3) -> str:
    """Entries in a few words: run and sweep folders counted, the others named."""
    runs = [e for e in entries if e.is_dir() and is_run_folder(e)]
    sweeps = [e for e in entries if e.is_dir() and is_sweep_folder(e)]
    others = [e for e in entries if e not in runs and e not in sweeps]
    parts = []
    if runs:
        parts.append(f"{len(runs)} run folder{'s' if len(runs) > 1 else ''}")
    if sweeps:
        parts.append(f"{len(sweeps)} sweep folder{'s' if len(sweeps) > 1 else ''}")
    shown = [str(e.relative_to(root)) + ("/" if e.is_dir() else "")
             for e in others[:shown_at_most]]
    if len(others) > shown_at_most:
        shown.append(f"{len(others) - shown_at_most} more")
    parts += shown
    return ", ".join(parts[:-1]) + " and " + parts[-1] if len(parts) > 1 else parts[0]


def check_target(path: Path, kind: str, force: bool, suggestion: Optional[Path] = None,
                 resume: bool = False):
    """Refuses (OutputExistsError, one line) an existing `path` unless it may be replaced:
    --force and a folder of this `kind` ("run" or "sweep"; an empty folder always may).
    resume: a sweep folder may be continued."""
    path = Path(path)
    if not path.exists():
        return
    if path.is_dir() and not any(path.iterdir()):
        return
    own = {"run": is_run_folder, "sweep": is_sweep_folder, "tune": is_tune_folder,
           "tif": is_tif_folder}[kind](path)
    if own and (force or resume):
        return
    if own:
        hint = ("pass --resume to continue it, --force to replace it, or give another --out"
                if kind in ("sweep", "tune") else
                "pass --force to replace it, or give another --out")
        raise OutputExistsError(f"exists (holds {describe(path)}): {hint}", file=path)
    better = f", e.g. {suggestion}" if suggestion is not None else ""
    raise OutputExistsError(f"holds {foreign_entries(path, kind)}, not a {kind}'s results: "
                            f"--force replaces only those; give a new --out{better}",
                            file=path)


# What each kind's folder must hold to be recognised, and what it may hold.
_KIND_ENTRIES = {"run": (RUN_ENTRIES, ("metrics.json", "path.json")),
                 "tif": (TIF_ENTRIES, ("tif.json",)),
                 "sweep": (SWEEP_ENTRIES, ("sweep.yaml", "runs.csv")),
                 "tune": (TUNE_ENTRIES, ("tune.yaml", "study.db"))}


def foreign_entries(path: Path, kind: str) -> str:
    """Why an existing folder is not a `kind`'s results, in a few words: what it holds that
    such a folder never does (those entries, not the folder's own), else what it lacks."""
    path = Path(path)
    if not path.is_dir():
        return "a file" if path.exists() else "nothing"
    allowed, needed = _KIND_ENTRIES[kind]
    foreign = [e for e in sorted(path.iterdir())
               if e.name not in allowed and not TEMPORARY.match(e.name)]
    inner = {"sweep": ("runs", is_run_folder), "tune": ("trials", is_tune_trial)}.get(kind)
    if inner is not None and (path / inner[0]).is_dir():
        foreign += [e for e in sorted((path / inner[0]).iterdir())
                    if not TEMPORARY.match(e.name) and not (e.is_dir() and inner[1](e))]
    if foreign:
        return _summarise(foreign, path, shown_at_most=4)
    present = [n for n in needed if (path / n).exists()]
    missing = " or ".join(needed) if kind == "run" else " and ".join(
        n for n in needed if n not in present)
    return f"{describe(path)} but no {missing}"


def is_tune_trial(path: Path) -> bool:
    """A tuning study's trial folder: run folders of its cases and nothing else."""
    return all(is_run_folder(run) or (TEMPORARY.match(run.name) and run.is_dir())
               for run in Path(path).iterdir())


def check_file_target(path: Path, force: bool, own, where: Optional[str] = None):
    """Refuses an existing file unless --force and `own(path)` (it is this project's).
    where: how to write elsewhere (e.g. "give another --out"), said when refused."""
    path = Path(path)
    if not path.exists():
        return
    if path.is_file() and force and own(path):
        return
    what = "was not written by this command" if path.is_file() else "is a folder"
    raise OutputExistsError(
        "exists; pass --force to replace it" if path.is_file() and own(path) else
        f"exists and {what}: {where or 'give another name'}", file=path)


def new_scratch(out_dir: Path) -> Path:
    """A fresh temporary folder beside out_dir, with the user's normal permissions."""
    out_dir = Path(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", suffix=".tmp", dir=out_dir.parent))
    make_public(tmp)
    return tmp


def _beside(out_dir: Path, why: str) -> Path:
    """A new name beside out_dir for results that must not replace it."""
    stamp = time.strftime("%Y%m%d-%H%M%S")
    target = out_dir.with_name(f"{out_dir.name}.{why}-{stamp}")
    k = 1
    while target.exists():
        target, k = out_dir.with_name(f"{out_dir.name}.{why}-{stamp}-{k}"), k + 1
    return target


def replace_with(tmp_dir: Path, out_dir: Path, kind: str = "run", force: bool = False,
                 complete: bool = True) -> Path:
    """Moves the temporary folder to out_dir, replacing what check_target allowed; returns
    where the results are.

    Checked again now: a folder that appeared at out_dir while the block ran (another
    process) is not replaced, and the results go beside it. Results that are not complete
    (the block failed or was interrupted) never replace an earlier folder: they go beside
    it too. Either way a line on stderr says where."""
    out_dir = Path(out_dir)
    if out_dir.exists():
        try:
            check_target(out_dir, kind, force)
            allowed = complete
        except OutputExistsError:
            allowed = False
        if not allowed:
            target = _beside(out_dir, "new" if complete else "unfinished")
            Path(tmp_dir).rename(target)
            why = "it appeared while this ran" if complete else "these results are unfinished"
            print(f"{out_dir} was kept as it is ({why}); these results are in {target}",
                  file=sys.stderr)
            return target
        shutil.rmtree(out_dir)
    Path(tmp_dir).rename(out_dir)
    return out_dir


@contextlib.contextmanager
def results_folder(out_dir: Path, force: bool, kind: str = "run",
                   suggestion: Optional[Path] = None):
    """A temporary folder beside out_dir, renamed to out_dir when the block ends.

    If the block fails, what it wrote is kept (no result is lost): under out_dir, or beside
    an earlier out_dir that --force would have replaced (an unfinished run does not replace
    a finished one); if it wrote nothing, the temporary folder is removed and out_dir is
    left as it was.
    """
    check_target(out_dir, kind, force, suggestion)
    tmp_dir = new_scratch(out_dir)
    try:
        yield tmp_dir
    except BaseException:
        if any(tmp_dir.iterdir()):
            replace_with(tmp_dir, out_dir, kind, force, complete=False)
        else:
            shutil.rmtree(tmp_dir)
        raise
    replace_with(tmp_dir, out_dir, kind, force)


def run_targets(out: Path, names: List[str], single: bool) -> List[Path]:
    """Where each of several runs goes: `out` itself for one scenario given with --out, else
    out/<name> each."""
    return [Path(out)] if single else [Path(out) / name for name in names]
