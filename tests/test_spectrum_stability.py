"""The force statistics are continuous in the window and the rate: one sample more or a
rate 0.2 % off moves each by less than 5 % (core.spectrum), on a seeded signal with the
recordings' features (a broad hump of lines near 0.5-1.3 Hz, a line at the 0.5 Hz band
edge, drift, noise, an asymmetric swing)."""

import numpy as np
import pytest

from drake_polish.core.spectrum import (STATISTICS, band_fractions, force_statistics,
                                        interpolated_peak, mean_rate, skewness, tail_ratio)

FS = 100.0


def _recording_like(seconds=24.0, seed=3):
    """Fz, Fx, Fy over the first `seconds` of one seeded 30 s signal."""
    t = np.arange(0.0, 30.0, 1 / FS)
    rng = np.random.default_rng(seed)
    fz = -15.0 + 0.3 * rng.standard_normal(t.size)
    for f, a in ((0.833, 2.6), (1.08, 1.6), (0.46, 1.2), (0.71, 1.1), (1.25, 0.9),
                 (0.499, 0.8), (0.2, 0.6), (3.1, 0.4)):
        fz += a * np.sin(2 * np.pi * f * t + rng.uniform(0, 2 * np.pi))
    fz -= 0.08 * np.maximum(0.0, -(fz + 15.0)) ** 2    # swings further into the part
    fx = 2.0 * np.cos(2 * np.pi * 0.417 * t) + 0.2 * rng.standard_normal(t.size)
    fy = 2.0 * np.sin(2 * np.pi * 0.417 * t) + 0.2 * rng.standard_normal(t.size)
    n = int(round(seconds * FS))
    return fz[:n], fx[:n], fy[:n]


def _relative_change(a, b):
    return abs(a - b) / max(abs(a), 1e-9)


@pytest.mark.parametrize("seed", [3, 4, 5])
@pytest.mark.parametrize("fs_factor", [1, 2])
def test_one_sample_more_or_a_rate_off_by_0_2_percent_moves_no_statistic_5_percent(
        seed, fs_factor):
    fz, fx, fy = (x[::fs_factor] for x in _recording_like(seed=seed))
    fs = FS / fs_factor
    base = force_statistics(fz, fx, fy, fs)
    variants = {"one sample less": force_statistics(fz[:-1], fx[:-1], fy[:-1], fs),
                "one sample later": force_statistics(fz[1:], fx[1:], fy[1:], fs),
                "rate +0.2 %": force_statistics(fz, fx, fy, fs * 1.002),
                "rate -0.2 %": force_statistics(fz, fx, fy, fs * 0.998)}
    longer = [x[::fs_factor] for x in _recording_like(24.0 + fs_factor / FS, seed)]
    variants["one sample more"] = force_statistics(*longer, fs)
    for name, stats in variants.items():
        for key in STATISTICS:
            assert _relative_change(base[key], stats[key]) < 0.05, (name, key, base[key],
                                                                     stats[key])


def test_a_bin_on_a_band_edge_is_split_not_moved_whole():
    """A line exactly on 0.5 Hz puts half its bin in each band, and moving the rate by a
    little moves a little of it."""
    freq = np.arange(0, 2.0, 0.05)
    power = np.zeros_like(freq)
    power[10] = 1.0       # the 0.5 Hz bin
    low, high = band_fractions(freq, power, [(0.1, 0.5), (0.5, 2.0)])
    assert low == pytest.approx(0.5) and high == pytest.approx(0.5)
    low2, _ = band_fractions(freq * 1.002, power, [(0.1, 0.5), (0.5, 2.0)])
    assert 0.45 < low2 < 0.5


def test_the_interpolated_peak_finds_a_line_between_bins():
    t = np.arange(0, 24.0, 1 / FS)
    for f0 in (0.81, 0.833, 0.85):
        fz = np.sin(2 * np.pi * f0 * t)
        window = np.hanning(t.size)
        amp = np.abs(np.fft.rfft(fz * window))
        freq = np.fft.rfftfreq(t.size, 1 / FS)
        k = int(np.argmax(amp))
        assert interpolated_peak(freq, amp, k) == pytest.approx(f0, abs=0.004)
        stats = force_statistics(fz, 0 * fz, 0 * fz, FS)
        assert stats["fz_peak_hz"] == pytest.approx(f0, abs=0.004)
        assert stats["fz_peak_share"] > 0.95


def test_skew_and_tail_ratio_say_which_way_the_press_swings():
    rng = np.random.default_rng(0)
    x = rng.exponential(1.0, 20000)
    fz = -15.0 - x          # a long tail into the part (more negative)
    assert skewness(fz) == pytest.approx(-2.0, abs=0.2)
    assert tail_ratio(fz) > 2.0
    assert skewness(-fz) == pytest.approx(2.0, abs=0.2) and tail_ratio(-fz) < 0.5
    symmetric = rng.standard_normal(20000)
    assert abs(skewness(symmetric)) < 0.05 and tail_ratio(symmetric) == pytest.approx(1, abs=0.05)
    assert skewness(np.ones(10)) == 0.0


def test_the_mean_rate_counts_samples_over_the_span():
    stamps = np.cumsum(np.r_[0.0, np.full(99, 0.01)]) + np.r_[0.0, 0.0005 * np.sin(np.arange(99))]
    assert mean_rate(stamps) == pytest.approx(99 / (stamps[-1] - stamps[0]))
    with pytest.raises(ValueError):
        mean_rate([1.0])
