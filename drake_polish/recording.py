"""Moved to drake_polish.experiments.recording (the experiment layer); this name keeps working."""

from drake_polish.experiments.recording import *  # noqa: F401,F403
