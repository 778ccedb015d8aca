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


def models_dir() -> Path:
    """The folder that holds package.xml and the model files."""
    return Path(str(resources.files("drake_polish.models")))


def ConfigureParser(parser: Parser) -> Parser:
    """Registers ``package://drake_polish`` with ``parser`` and returns it."""
    package_map = parser.package_map()
    if not package_map.Contains(PACKAGE_NAME):
        package_map.AddPackageXml(str(models_dir() / "package.xml"))
    return parser
