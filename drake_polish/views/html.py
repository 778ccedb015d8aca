"""The pages' shared HTML: values as a person reads them, the folder's files read safely,
figures, the document every page is, and its writing (through a temporary file renamed
over index.html). drake_polish.views.pages says what the pages are.
"""

import csv
import functools
import html
import json
import math
import os
import struct
import sys
import tempfile
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple
from urllib.parse import quote

from drake_polish.results.catalogue import Metric, find, heading_of, select, shown
from drake_polish.results.folders import current_umask

ASSETS = Path(__file__).with_name("page_assets")
PAGE = "index.html"
# Text files shown on a page are cut there (a page must stay quick to write and to open).
MAX_TEXT_CHARS = 200_000

# The pages' metric tables, selections of the catalogue (drake_polish.results.catalogue:
# each metric's label, unit, which way is better for the comparison's bold, its floor).
HEADLINE = select(["contact_fraction", "contact_losses", "force_rms_error_N",
                   "force_max_abs_error_N", "tilt_rms_deg", "tilt_max_deg", "xy_rms_mm",
                   "accel_z_rms", "sliding_fraction", "gain.min", "gain.max", "gain.final",
                   "real_time_factor"])
# Shown only when the run has them (a tool path; a process that removes material).
OPTIONAL = select(["part_deviation_mm", "path_length_m", "path_completed_fraction",
                   "coverage_pct",
                   "removal.volume_mm3", "removal.mean_depth_um", "removal.pv_um",
                   "removal.uniformity_rms_pct", "removal.coverage_pct",
                   "removal.rate_mm3_per_min"])
# The per-phase table's rows: the headline metrics a phase has.
PHASE_ROWS = [m for m in HEADLINE if m.key != "real_time_factor"]
# What the page itself shows of a polishing run's metrics.json (the rest is listed as it is).
SHOWN = {"scenario", "description", "status", "reason", "warnings", "phases", "law"}

# Figure captions by file stem; a figure not named here is captioned by its name.
CAPTIONS = {
    "force": "Force: the measured normal force Fz against its reference, the phases shaded.",
    "constraints": "Constraints: φ and σ of the normal force and the two torques, the "
                   "switching duty of φ_z, the switching gain u_z⁺, and a zoom on sign(φ_z) "
                   "where it switched least.",
    "pose": "Pose: the tool's position and orientation against the reference.",
    "path": "Path: the tool against its reference (on a tool path: the plan over the part "
            "and where the tool was in contact).",
    "removal": "Removal: the depth removed over the part (Preston's law) and a profile "
               "across the passes.",
    "overview": "The DC motor: the velocity, its error and the switching gain of each law.",
    "gain_per_method": "The DC motor: the switching gain of each law.",
    "map": "The map: what each law held, along the map's axis.",
}
FIGURE_ORDER = ["force", "constraints", "pose", "path", "removal", "overview"]
STATUS_CLASSES = {"completed", "aborted", "failed", "interrupted"}


# ---------------------------------------------------------------------------------------
# Values and small pieces of HTML.

def esc(value) -> str:
    return html.escape(str(value), quote=True)


def number_text(x: float) -> str:
    """4 significant digits; no exponent between 1e-4 and 1e15 (12350, not 1.235e+04)."""
    if x == 0:
        return "0"
    text = f"{x:.4g}"
    if "e+" in text and abs(x) < 1e15:
        text = f"{float(text):.0f}"
    return text


def format_value(value) -> str:
    """A metric as a person reads it: 4 significant digits, '—' for none or not a number."""
    if value is None or value == "":
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return number_text(value) if math.isfinite(value) else "—"
    if isinstance(value, (list, tuple)):
        return ", ".join(format_value(v) for v in value) if value else "none"
    return str(value)


def csv_value(text: str):
    """A runs.csv cell as a number when it is one (int, float), else the text."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def get_dotted(data: dict, dotted: str):
    """data['gain']['min'] for 'gain.min'; None when any step is missing."""
    for part in dotted.split("."):
        if not isinstance(data, dict):
            return None
        data = data.get(part)
    return data


def status_class(status) -> str:
    return f"status-{status}" if status in STATUS_CLASSES else "status-other"


def badge(status) -> str:
    return f'<span class="badge {status_class(status)}">{esc(status)}</span>'


def status_badges(counts: Dict[str, int]) -> str:
    """'3 completed 1 aborted 0 failed' as badges, each in its status' colour."""
    return " ".join(f'<span class="badge {status_class(s)}">{n} {esc(s)}</span>'
                    for s, n in counts.items())


def href(*parts: str) -> str:
    """A relative link to a file in a sub-folder, each part URL-quoted (run names hold '=')."""
    return "/".join(quote(p) for p in parts)


def stem_title(stem: str) -> str:
    return stem.replace("_", " ")


@functools.cache
def asset(name: str) -> str:
    return (ASSETS / name).read_text(encoding="utf-8")


def read_text(path: Path) -> Optional[str]:
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError:
        return None
    if len(text) > MAX_TEXT_CHARS:
        text = text[:MAX_TEXT_CHARS] + f"\n… (cut at {MAX_TEXT_CHARS} characters)"
    return text


def read_json(path: Path) -> Optional[dict]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def png_size(path: Path) -> Optional[Tuple[int, int]]:
    """A PNG's width and height from its header (the page reserves the space: no jumps)."""
    try:
        with open(path, "rb") as f:
            head = f.read(24)
    except OSError:
        return None
    if len(head) < 24 or head[:8] != b"\x89PNG\r\n\x1a\n":
        return None
    return struct.unpack(">II", head[16:24])


def img(folder: Path, relative: str, alt: str) -> str:
    size = png_size(folder / relative)
    dims = f' width="{size[0]}" height="{size[1]}"' if size else ""
    # Loaded at once, not lazily: local files, and a page whose every figure is there
    # when it has loaded (a test, a screenshot, a print) is worth more than the ms saved.
    return f'<img src="{esc(href(*relative.split("/")))}" alt="{esc(alt)}"{dims}>'


def figure(folder: Path, relative: str, caption: str) -> str:
    image = img(folder, relative, caption)
    name = relative.rsplit("/", 1)[-1]
    return (f"<figure>{image}<figcaption><b>{esc(name)}</b>: {esc(caption)}"
            f"</figcaption></figure>")


def plots_of(folder: Path, exclude: Sequence[str] = ()) -> List[Path]:
    """plots/*.png: the run figures in their usual order, then the others by name."""
    plots = folder / "plots"
    try:
        found = sorted(p for p in plots.iterdir() if p.suffix == ".png" and p.is_file())
    except OSError:
        return []
    found = [p for p in found if p.stem not in exclude]
    rank = {name: i for i, name in enumerate(FIGURE_ORDER)}
    return sorted(found, key=lambda p: (rank.get(p.stem, len(rank)), p.stem))


def caption(stem: str, over_runs: bool = False) -> str:
    """A figure's caption by its file's stem; over_runs: a sweep's figure of a metric."""
    if stem in CAPTIONS:
        return CAPTIONS[stem]
    if over_runs and find(stem)[0] is not None:
        return f"{heading_of(stem)} over the sweep's runs."
    return stem_title(stem) + "."


def document(title: str, body: str, kind: str) -> str:
    return (
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
        "<meta name=\"generator\" content=\"drake_polish.views.pages\">\n"
        f"<title>{esc(title)}</title>\n<style>\n{asset('page.css')}</style>\n</head>\n"
        f"<body class=\"{kind}-page\">\n{body}\n"
        "<footer><p>Written by drake_polish from the files in this folder; it opens "
        "offline.</p></footer>\n"
        f"<script>\n{asset('page.js')}</script>\n</body>\n</html>\n")


def is_page(path: Path) -> bool:
    """Whether the file at path is a page this module wrote (its generator tag)."""
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            return 'content="drake_polish.views.pages"' in f.read(2048)
    except OSError:
        return False


def write_page(folder: Path, text: str) -> Path:
    """folder/index.html through a temporary file beside it, renamed over it: a reader
    never sees half a page. With the user's normal permissions (mkstemp's are 0600)."""
    target = Path(folder) / PAGE
    fd, tmp = tempfile.mkstemp(prefix=".index.", suffix=".html.tmp", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.chmod(tmp, 0o666 & ~current_umask())
        os.replace(tmp, target)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    return target


def value_cell(value, key: Optional[str] = None) -> str:
    """A value's cell; with its metric's key, as the catalogue shows it (its floor), the
    value itself on hover."""
    numeric = isinstance(value, (int, float)) and not isinstance(value, bool)
    text = esc(format_value(shown(key, value) if key else value))
    title = f' title="{esc(repr(value))}"' if isinstance(value, float) else ""
    return f'<td class="num"{title}>{text}</td>' if numeric else f"<td>{text}</td>"


def metric_th(m: Metric, text: Optional[str] = None) -> str:
    """A metric's row header: its label (or `text`), what it means on hover."""
    note = f' title="{esc(m.note)}"' if m.note else ""
    return f"<th{note}>{esc(text if text is not None else m.label)}</th>"


def text_html(title: str, text: Optional[str], source: str, anchor: str) -> str:
    if text is None:
        return ""
    lines = text.count("\n") + 1
    return (f'<section id="{anchor}"><h2>{esc(title)}</h2><details><summary>'
            f"Show {esc(source)} ({lines} lines)</summary>"
            f'<pre class="text">{esc(text)}</pre></details></section>')


def read_csv(path: Path) -> Tuple[List[str], List[Dict[str, str]]]:
    try:
        with open(path, newline="", encoding="utf-8") as f:
            reader = csv.DictReader(f)
            rows = list(reader)
            return list(reader.fieldnames or []), rows
    except (OSError, csv.Error):
        return [], []


def read_yaml(path: Path) -> dict:
    text = read_text(path)
    if text is None:
        return {}
    import yaml  # a sweep page reads sweep.yaml, which is small
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError:
        return {}
    return data if isinstance(data, dict) else {}



def header_text(column: str) -> str:
    # Long names (phase.corner lifted.force_rms_error_N) may wrap after a dot, and a long
    # part after an underscore too: the columns are then about as narrow as their numbers,
    # and a short name (duration_s) stays whole.
    parts = [esc(p) if len(p) <= 14 else esc(p).replace("_", "_<wbr>")
             for p in column.split(".")]
    return ".<wbr>".join(parts)


def csv_cell(text: str, numeric: bool, column: str = "") -> str:
    """A table cell: a number formatted (as the catalogue shows its column's metric), its
    full value kept to sort by and on hover."""
    if numeric and text:
        return (f'<td class="num" data-v="{esc(text)}" title="{esc(text)}">'
                f"{esc(format_value(shown(column, csv_value(text))))}</td>")
    return f"<td>{esc(text)}</td>"


def filtered_table(noun: str, example: str, head: str, body: List[str]) -> str:
    """The sortable table with its filter box. The box and the hint on sorting need the
    script: it shows them."""
    data_noun = "" if noun == "runs" else f' data-noun="{noun}"'
    return (f'<p class="filter" hidden><label>Filter the {noun}: <input type="search" '
            f'data-filter="runs"{data_noun} placeholder="e.g. {example}"></label> '
            "<output></output>"
            f"<br>Click a column's header to sort the {noun} by it (again: the other way).</p>"
            '<div class="table-box"><table id="runs" class="runs sortable-table">'
            f"<thead>{head}</thead><tbody>{''.join(body)}</tbody></table></div>")


def write_page_or_warn(writer, *args) -> Optional[Path]:
    """writer(*args), a page writer above; a page that cannot be written is a warning on
    stderr, never a lost run (the page only shows what the folder already holds)."""
    try:
        return writer(*args)
    except Exception as e:  # noqa: BLE001 -- a view of results, not the results
        print(f"warning: {args[0]}/{PAGE} was not written ({type(e).__name__}: {e})",
              file=sys.stderr)
        return None
