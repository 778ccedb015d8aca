"""Moved to drake_polish.experiments.metrics (the experiment layer); this name keeps working."""

from drake_polish.experiments.metrics import *  # noqa: F401,F403
