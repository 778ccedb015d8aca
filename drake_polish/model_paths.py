"""Where the project's models live, and a Parser that can find them.

Every model resolves through ``package://drake_polish/...``; nothing is fetched from
the internet (Drake's ``drake_models`` package is never used).
"""

from importlib import resources
from pathlib import Path

from pydrake.multibody.parsing import Parser

PACKAGE_NAME = "drake_polish"
CELL_DIRECTIVES = f"package://{PACKAGE_NAME}/polishing_cell.dmd.yaml"
ARM_DIRECTIVES = f"package://{PACKAGE_NAME}/sawyer_with_tool.dmd.yaml"
SAWYER_SDF = f"package://{PACKAGE_NAME}/sawyer/sawyer.sdf"


def _data_dir(subpackage: str) -> Path:
    """An installed data folder (drake_polish.<subpackage>), or the source tree's top-level
    folder of that name when drake_polish is imported from a checkout (e.g. by
    `python -m pytest` run at the repository root, which puts the checkout first on the
    path: there the data folders are not inside the package)."""
    try:
        return Path(str(resources.files(f"drake_polish.{subpackage}")))
    except ModuleNotFoundError:
        return Path(__file__).resolve().parents[1] / subpackage


def models_dir() -> Path:
    """The folder that holds package.xml and the model files."""
    return _data_dir("models")


def scenarios_dir() -> Path:
    """The folder of the shipped scenario files (diagrams/)."""
    return _data_dir("diagrams")


def ConfigureParser(parser: Parser) -> Parser:
    """Registers ``package://drake_polish`` with ``parser`` and returns it."""
    package_map = parser.package_map()
    if not package_map.Contains(PACKAGE_NAME):
        package_map.AddPackageXml(str(models_dir() / "package.xml"))
    return parser
