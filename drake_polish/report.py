"""Moved to drake_polish.experiments.report (the experiment layer); this name keeps working."""

from drake_polish.experiments.report import *  # noqa: F401,F403
