"""Moved to drake_polish.experiments.run (the experiment layer); this name keeps working."""

from drake_polish.experiments.run import *  # noqa: F401,F403
