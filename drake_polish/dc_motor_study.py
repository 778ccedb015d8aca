"""Moved to drake_polish.experiments.dc_motor_study (the experiment layer); this name keeps working."""

from drake_polish.experiments.dc_motor_study import *  # noqa: F401,F403
