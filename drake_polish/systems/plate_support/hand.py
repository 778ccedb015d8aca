"""The held corner's vertical motion: a seeded band-limited drift and a sinusoid."""

import math
from typing import Sequence

import numpy as np

from drake_polish.systems.plate_support.config import HandMotionConfig


def hand_draw_count(config: HandMotionConfig) -> int:
    """How many uniform draws in [0, 1) the drift needs (0: no drift): a frequency offset
    within its sub-band and a phase per component."""
    return 2 * int(config.components) if config.drifts else 0


class HandMotion:
    """The held corner's vertical motion d(t) (m) of a HandMotionConfig and `draws`
    (hand_draw_count of them, uniform in [0, 1): the Context's random source in a
    simulation)."""

    def __init__(self, config: HandMotionConfig, draws: Sequence[float] = ()):
        n = int(config.components)
        self._terms = []
        if config.drifts:
            draws = np.asarray(draws, dtype=float)
            if draws.shape != (2 * n,):
                raise ValueError(f"the hand's drift needs {2 * n} draws, got {draws.size}")
            # Frequencies spread over the band (one per sub-band, placed at random in it).
            frequencies = (np.arange(n) + draws[:n]) * config.drift_bandwidth_hz / n
            phases = 2 * np.pi * draws[n:]
            a = config.drift_amplitude / math.sqrt(n)  # RMS of the sum = amplitude/√2
            self._terms = [(a, 2 * math.pi * float(f), float(ph))
                           for f, ph in zip(frequencies, phases)]
        if config.sinusoid_amplitude > 0:
            self._terms.append((config.sinusoid_amplitude,
                                2 * math.pi * config.sinusoid_frequency_hz, 0.0))
        self.active = bool(self._terms)

    def __call__(self, t: float) -> float:
        return sum(a * math.sin(w * t + ph) for a, w, ph in self._terms)
