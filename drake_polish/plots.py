"""Moved to drake_polish.experiments.plots (the experiment layer); this name keeps working."""

from drake_polish.experiments.plots import *  # noqa: F401,F403
