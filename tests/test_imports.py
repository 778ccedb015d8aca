"""The package's import graph: one direction, no cycles, and a controller without the simulator.

    core (numpy) <- systems | config_io <- station | controller | config_io.controller_section
        <- scenario | dc_motor <- diagram <- results <- views <- runs
        <- sweeps | bench | bridge <- tuning <- cli

Every `import` of a drake_polish module counts, at the top of a module or inside a function
(an import inside a function must not hide a cycle). Read from the source (ast), so that
nothing is imported to find out.
"""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "drake_polish"

# What a process that only runs the controller against a robot must not load.
SIMULATOR = ("drake_polish.station", "drake_polish.station_profiles", "drake_polish.part",
             "drake_polish.start",
             "drake_polish.toolpath",
             "drake_polish.scenario", "drake_polish.diagram", "drake_polish.results",
             "drake_polish.views", "drake_polish.runs", "drake_polish.sweeps",
             "drake_polish.tuning", "drake_polish.dc_motor", "drake_polish.bench",
             "drake_polish.cli", "drake_polish.systems.plate_support",
             "drake_polish.systems.ft_sensor", "drake_polish.systems.ground_truth",
             "drake_polish.systems.dc_motor", "drake_polish.systems.motor_velocity_smc",
             "drake_polish.bridge.station_side", "drake_polish.bridge.split")
# The layers, lowest first: a module may import its own layer's and lower layers' only.
LAYERS = [
    ("drake_polish.errors", "drake_polish.model_paths", "drake_polish.core"),
    ("drake_polish.systems", "drake_polish.cell", "drake_polish.config_io"),
    ("drake_polish.part", "drake_polish.start", "drake_polish.station",
     "drake_polish.station_config", "drake_polish.station_prepare", "drake_polish.station_servo",
     "drake_polish.station_tool",
     "drake_polish.station_profiles", "drake_polish.controller",
     # The controller's section of a scenario: what a controller process loads.
     "drake_polish.config_io.controller_section",
     "drake_polish.fk_report", "drake_polish.design_cli",
     "drake_polish.toolpath", "drake_polish.robots",
     # The bridge's controller side sits beside the controller ...
     "drake_polish.bridge.args", "drake_polish.bridge.wire", "drake_polish.bridge.stats",
     "drake_polish.bridge.inject", "drake_polish.bridge.pacing",
     "drake_polish.bridge.messages", "drake_polish.bridge.systems",
     "drake_polish.bridge.watchdogs",
     "drake_polish.bridge.controller_loop", "drake_polish.bridge.controller_side"),
    # The scenario of every kind (Section 5's study is its own product on core and systems).
    ("drake_polish.scenario", "drake_polish.dc_motor"),
    # ... its station side beside the diagram, ...
    ("drake_polish.diagram", "drake_polish.bridge.station_side"),
    # The experiment layers: what a run leaves (and Section 5's own study), its views, the
    # runs, then what runs many (the split runner, and the package, beside the sweeps).
    ("drake_polish.results",),
    ("drake_polish.views",),
    ("drake_polish.runs",),
    ("drake_polish.sweeps", "drake_polish.bench", "drake_polish.bridge"),
    ("drake_polish.tuning",),
    ("drake_polish.cli",),
]


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def imports_of(path: Path):
    """The drake_polish modules a source file imports, anywhere in it."""
    tree = ast.parse(path.read_text())
    package = module_name(path) if path.name == "__init__.py" else module_name(path).rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.startswith("drake_polish"))
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[:len(package.split(".")) - node.level + 1]
                                + ([base] if base else []))
            if base.startswith("drake_polish"):
                found.add(base)
                # `from drake_polish.systems import timing` imports a module.
                for alias in node.names:
                    candidate = f"{base}.{alias.name}"
                    if (PACKAGE.parent / Path(*candidate.split("."))).with_suffix(".py").is_file() \
                            or (PACKAGE.parent / Path(*candidate.split(".")) / "__init__.py").is_file():
                        found.add(candidate)
    return found


def graph():
    modules = {module_name(p): p for p in PACKAGE.rglob("*.py")}
    edges = {}
    for name, path in modules.items():
        targets = set()
        for target in imports_of(path):
            # Importing a.b.c runs a/__init__ and a/b/__init__ too, but for the packages
            # that hold the importing module itself (they are already being imported).
            parts = target.split(".")
            for k in range(2, len(parts) + 1):
                candidate = ".".join(parts[:k])
                if candidate in modules and candidate != name and \
                        not name.startswith(candidate + "."):
                    targets.add(candidate)
        edges[name] = targets
    return edges


def closure(edges, start):
    seen, stack = set(), [start]
    while stack:
        for target in edges[stack.pop()]:
            if target not in seen:
                seen.add(target)
                stack.append(target)
    return seen


def test_there_is_no_import_cycle():
    edges = graph()
    state, cycles = {}, []

    def visit(node, path):
        state[node] = "open"
        for target in sorted(edges[node]):
            if state.get(target) == "open":
                cycles.append(path[path.index(target):] + [target])
            elif target not in state:
                visit(target, path + [target])
        state[node] = "done"
    for node in sorted(edges):
        if node not in state:
            visit(node, [node])
    assert cycles == [], "import cycles: " + "; ".join(" -> ".join(c) for c in cycles)


# What a controller process loads: the controller, and the scenario's section it runs.
CONTROLLER_PROCESS = ("drake_polish.controller", "drake_polish.config_io.controller_section")


@pytest.mark.parametrize("start", CONTROLLER_PROCESS)
def test_the_controller_reaches_none_of_the_simulator(start):
    reached = closure(graph(), start)
    bad = sorted(m for m in reached if m.startswith(SIMULATOR))
    assert bad == [], f"{start} imports the simulator through {bad}"


def _layer(module):
    """The layer of the longest prefix that names `module` (config_io.controller_section
    sits above config_io)."""
    if module == "drake_polish":
        return 0
    found = [(len(prefix), i) for i, layer in enumerate(LAYERS) for prefix in layer
             if module == prefix or module.startswith(prefix + ".")]
    if not found:
        raise AssertionError(f"{module} is in no layer of this test")
    return max(found)[1]


def test_imports_point_down_the_layers():
    edges = graph()
    upward = sorted(f"{a} -> {b}" for a, targets in edges.items() for b in targets
                    if _layer(b) > _layer(a))
    assert upward == [], "imports up the layers: " + "; ".join(upward)


def test_a_controller_process_loads_no_simulator_module():
    """In a fresh interpreter: loading a scenario's controller section and building the
    controller from it loads none of it."""
    code = ("import sys\n"
            "from drake_polish.config_io.controller_section import load_controller_section\n"
            "from drake_polish.controller import MakePolishingController\n"
            "from drake_polish.model_paths import scenarios_dir\n"
            "section = load_controller_section(scenarios_dir() / 'comparison_asg.yaml')\n"
            "MakePolishingController(section.controller_config([0.0] * 7, 0.0025))\n"
            f"bad = sorted(m for m in sys.modules if m.startswith({SIMULATOR!r}))\n"
            "print(bad)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=PACKAGE.parent, check=True).stdout.strip()
    assert out == "[]", out


def test_this_test_sees_the_known_edges():
    """The parser finds imports at the top and inside functions (a test that cannot fail is
    none): the CLI imports the runs inside its commands."""
    edges = graph()
    assert "drake_polish.station" in edges["drake_polish.scenario.polishing"]
    assert "drake_polish.runs.run" in edges["drake_polish.cli.run"] or \
        "drake_polish.runs.batch" in edges["drake_polish.cli.run"]
    assert "drake_polish.systems.plate_support.config" in edges[
        "drake_polish.systems.plate_support.system"]


@pytest.mark.parametrize("name", ["drake_polish.station", "drake_polish.scenario"])
def test_layer_of_every_module_is_known(name):
    assert _layer(name) >= 2
    for module in graph():
        _layer(module)
