"""The errors drake_polish raises for input a user can fix, under one root.

A `DrakePolishError` is the user's to act on: the CLI prints its one line and exits with
status 2. Anything else that escapes is a bug: the CLI exits with status 1 and the traceback.
"""

from typing import Any, Optional


class DrakePolishError(Exception):
    """Input that cannot be used, described in one line.

    Attributes:
        file: the file the input came from (None: not from a file).
        key: the dotted key of the offending value (e.g. "controller.level1.kc"), if any.
        value: the offending value, if any.
        reason: what is wrong with it, in words.
    """

    def __init__(self, reason: str, *, file: Optional[str] = None, key: Optional[str] = None,
                 value: Any = None):
        self.file = None if file in (None, "") else str(file)
        self.key = key
        self.value = value
        self.reason = reason
        parts = [p for p in (self.file, key) if p]
        super().__init__(": ".join(parts + [reason]))


class ScenarioError(DrakePolishError, ValueError):
    """A scenario (or sweep) that cannot run; the message names the file, the key and the value."""


class OutputExistsError(DrakePolishError, FileExistsError):
    """The output folder exists and neither --force nor --resume was given."""


class UsageError(DrakePolishError):
    """A bad command line (an argument out of range, a scenario name that does not exist)."""
