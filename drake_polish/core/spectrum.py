"""Spectral statistics of a wrist-force signal (pure numpy): one definition for a recording
(scripts/real_sawyer_bag.py) and for a simulated run's metrics (results.metrics).

Every spectrum is of the mean-removed signal through a Hann window (the mean is the
press, not its variation); a band's share is the fraction of that variance whose frequency
lies in [lo, hi) Hz, the DC bin left out (it holds only the removed mean's leakage). The
shares are fractions of the whole variance up to the Nyquist frequency, so they depend on
the sample rate: compare a recording and a run at the same rate (a run logs at the control
period, 50 Hz; `decimate` takes a 100 Hz recording to it as the controller saw it).

Every statistic is a continuous function of the samples and the rate, so that one sample
more in the window or a rate 0.2 % off moves it by a little, not by a bin: a bin k stands
for the interval [f_k - df/2, f_k + df/2) and counts in a band by the fraction of that
interval inside it (a bin on a band's edge is split, not all in or all out), and the peak
is placed between bins by the parabola through the log amplitudes of its bin and its two
neighbours (the standard interpolation for a Hann window). tests/test_spectrum_stability.py
checks it.

The statistics (`force_statistics`, the names a run's metrics.json and runs.csv use):
    fz_std_N            standard deviation of Fz (N);
    fz_power_<lo>_<hi>  share of Fz's variance in each band of FZ_BANDS_HZ (-);
    fz_peak_hz          frequency of Fz's largest spectral line (Hz): the largest local
                        maximum of the amplitude spectrum from its third bin on (the first
                        two hold the window's leakage of the slowest drift), interpolated;
    fz_peak_share       share of Fz's variance within ±PEAK_HALF_WIDTH_HZ (0.1 Hz) of that
                        peak (-): how much of the roughness is one line;
    fz_skew             skewness of Fz (-), the third standardized moment: negative when
                        the press (Fz < 0) swings further into the part than out of it;
    fz_tail_ratio       (median - 2.5th percentile) / (97.5th percentile - median) of Fz
                        (-): the same asymmetry as a positive ratio (1 symmetric, above 1
                        the longer tail toward harder presses), which a match can take;
    fz_rms_0.5_2_N      the RMS of Fz's variation in 0.5-2 Hz (N): fz_std_N times the
                        square root of that band's share (the roughness a force loop's
                        limit cycle puts there, apart from the sensor's noise above it);
    fxy_std_N           the in-plane force's spread as the recording's table reports it,
                        the RMS of its magnitude sqrt(<Fx² + Fy²>) (N): friction included,
                        mean not removed (the name is the tune files' reserved one).
"""

import math
from typing import Dict, List, Sequence, Tuple

import numpy as np

FZ_BANDS_HZ: Tuple[Tuple[float, float], ...] = ((0.1, 0.5), (0.5, 2.0), (2.0, 10.0))
# Fewer samples than this give no spectrum worth a statistic (a few bins).
MIN_SAMPLES = 16


def band_name(lo: float, hi: float) -> str:
    """The metric's name of the share in [lo, hi) Hz: fz_power_0.1_0.5."""
    return f"fz_power_{lo:g}_{hi:g}"


STATISTICS = ("fz_std_N",) + tuple(band_name(lo, hi) for lo, hi in FZ_BANDS_HZ) + (
    "fz_peak_hz", "fxy_std_N", "fz_peak_share", "fz_skew", "fz_tail_ratio", "fz_rms_0.5_2_N")
# The half width (Hz) of the band around the peak that fz_peak_share counts.
PEAK_HALF_WIDTH_HZ = 0.1


def mean_rate(stamps) -> float:
    """A stream's rate (Hz) from its time stamps (s): samples less one over the span. The
    mean, not the median interval: a jittered stream's median interval is biased by its
    clock's quantization (real_SMC's header stamps: a median of 99.898 Hz, a mean of
    100.000 Hz)."""
    stamps = np.asarray(stamps, dtype=float)
    span = stamps[-1] - stamps[0] if stamps.size > 1 else 0.0
    if not span > 0:
        raise ValueError("a rate needs at least two increasing time stamps")
    return (stamps.size - 1) / span


def amplitude_spectrum(x, fs: float):
    """(freq (Hz), amplitude of a sine in x's units, power) of mean-removed x, Hann window."""
    x = np.asarray(x, dtype=float)
    window = np.hanning(len(x))
    spec = np.fft.rfft((x - x.mean()) * window)
    return np.fft.rfftfreq(len(x), 1 / fs), 2 * np.abs(spec) / window.sum(), np.abs(spec) ** 2


def top_peaks(freq, amp, count: int = 5) -> List[Tuple[float, float]]:
    """Local maxima of the amplitude spectrum from the third bin on, largest first."""
    idx = [i for i in range(2, len(amp) - 1) if amp[i] > amp[i - 1] and amp[i] >= amp[i + 1]]
    return [(float(freq[i]), float(amp[i])) for i in sorted(idx, key=lambda i: -amp[i])[:count]]


def _overlap(freq, lo: float, hi: float) -> np.ndarray:
    """The fraction of each bin's interval [f - df/2, f + df/2) inside [lo, hi)."""
    freq = np.asarray(freq, dtype=float)
    df = freq[1] - freq[0] if freq.size > 1 else 1.0
    left, right = freq - df / 2, freq + df / 2
    return np.clip((np.minimum(right, hi) - np.maximum(left, lo)) / df, 0.0, 1.0)


def band_fractions(freq, power, bands: Sequence[Tuple[float, float]]) -> List[float]:
    """Share of the (mean-removed) variance in each band [lo, hi) (the DC bin left out; a
    bin on an edge split by the fraction of its interval inside)."""
    freq = np.asarray(freq, dtype=float)
    power = np.where(freq > 0, power, 0.0)
    total = power.sum()
    if not total > 0:
        return [0.0] * len(bands)
    return [float((power * _overlap(freq, lo, hi)).sum() / total) for lo, hi in bands]


def interpolated_peak(freq, amp, index: int) -> float:
    """The frequency (Hz) of the line at bin `index`, between bins: the vertex of the
    parabola through the log amplitudes of bins index-1, index, index+1."""
    a, b, c = (math.log(max(float(amp[index + k]), 1e-300)) for k in (-1, 0, 1))
    denominator = a - 2 * b + c
    offset = 0.5 * (a - c) / denominator if denominator < 0 else 0.0
    return float(freq[index] + max(-0.5, min(0.5, offset)) * (freq[1] - freq[0]))


def skewness(x) -> float:
    """The third standardized moment of x (0 for a constant)."""
    x = np.asarray(x, dtype=float)
    d = x - x.mean()
    s = math.sqrt(float(np.mean(d * d)))
    return float(np.mean(d ** 3) / s ** 3) if s > 0 else 0.0


def tail_ratio(x) -> float:
    """(median - 2.5th percentile) / (97.5th percentile - median) of x (1 if either is 0)."""
    low, median, high = np.percentile(np.asarray(x, dtype=float), [2.5, 50.0, 97.5])
    return float((median - low) / (high - median)) if high > median and median > low else 1.0


def in_plane_rms(fx, fy) -> float:
    """sqrt(<Fx² + Fy²>) (N): the in-plane force's RMS magnitude, mean included."""
    return float(np.sqrt(np.mean(np.square(fx) + np.square(fy))))


def decimate(x, factor: int):
    """Every factor-th sample (what a loop at 1/factor of the stream's rate reads: the latest
    sample, no anti-alias filter)."""
    return np.asarray(x)[::int(factor)]


def force_statistics(fz, fx, fy, fs: float) -> Dict[str, float]:
    """The statistics of the module docstring over these samples (rate fs, Hz); {} if there
    are fewer than MIN_SAMPLES."""
    fz = np.asarray(fz, dtype=float)
    if fz.size < MIN_SAMPLES:
        return {}
    if not (fs > 0 and math.isfinite(fs)):
        raise ValueError(f"sample rate {fs!r} must be a finite number > 0 Hz")
    freq, amp, power = amplitude_spectrum(fz, fs)
    result = {"fz_std_N": float(fz.std())}
    for (lo, hi), share in zip(FZ_BANDS_HZ, band_fractions(freq, power, FZ_BANDS_HZ)):
        result[band_name(lo, hi)] = share
    peaks = [i for i in range(2, len(amp) - 1) if amp[i] > amp[i - 1] and amp[i] >= amp[i + 1]]
    if peaks:
        peak = interpolated_peak(freq, amp, max(peaks, key=lambda i: amp[i]))
    else:
        peak = float(freq[int(np.argmax(amp[1:])) + 1])
    result["fz_peak_hz"] = peak
    result["fxy_std_N"] = in_plane_rms(fx, fy)
    result["fz_peak_share"] = band_fractions(
        freq, power, [(peak - PEAK_HALF_WIDTH_HZ, peak + PEAK_HALF_WIDTH_HZ)])[0]
    result["fz_skew"] = skewness(fz)
    result["fz_tail_ratio"] = tail_ratio(fz)
    result["fz_rms_0.5_2_N"] = result["fz_std_N"] * math.sqrt(result[band_name(0.5, 2.0)])
    return result


__all__ = ["FZ_BANDS_HZ", "MIN_SAMPLES", "PEAK_HALF_WIDTH_HZ", "STATISTICS",
           "amplitude_spectrum", "band_fractions", "band_name", "decimate", "force_statistics",
           "in_plane_rms", "interpolated_peak", "mean_rate", "skewness", "tail_ratio",
           "top_peaks"]
