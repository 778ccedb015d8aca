"""Statistics of the authors' wrist-wrench recording of the real Sawyer under their SMC.

The bag is src/polish_sr300/comp_data/SMC/real/real_SMC.bag of github.com/sento86/sawyer_ws
(HEAD 93c50b9; recorded 2018-08-10): ROS 1, one topic /netft_data_192_168_1_11
(geometry_msgs/WrenchStamped, ATI Nano25 via netft_rdt_driver, ~100 Hz). The repository gives
no licence for it: read it locally, do not redistribute it. Prints Markdown tables.

    python3 scripts/real_sawyer_bag.py /tmp/real_SMC.bag [--fz-ref -15] [--plot out.png]

The spectra and the statistics a run's metrics name (fz_std_N, fz_power_<band>, fz_peak_hz,
fxy_std_N) are drake_polish.core.spectrum's, one implementation for both.

The same statistics of a simulated run, for comparison (its log.npz: the filtered wrench
at the control period, 50 Hz), over its first T seconds:

    python3 scripts/real_sawyer_bag.py results/comparison_fsg/log.npz --t-max 25
"""
import argparse
import sys

import numpy as np

from drake_polish.core import spectrum
from drake_polish.core.spectrum import amplitude_spectrum, top_peaks

BANDS_HZ = [(0.0, 0.5), (0.5, 2.0), (2.0, 10.0), (10.0, np.inf)]
CHANNELS = ["Fx", "Fy", "Fz", "Tx", "Ty", "Tz"]
SETTLE_S = 1.0  # left out after first reaching Fz_ref: the impact overshoot is not tracking
# The authors' circle (TCST17.py: theta += 0.0005 per tick at 50 Hz, phase theta/2) turns once
# per 2*pi*2/0.025 ticks = 10.05 s: the paper's "radius 80 mm, period 10 s".
PATH_HZ = 1 / 10.05


def rms(x):
    return np.sqrt(np.mean(np.square(x)))


def load_wrench(path):
    """Header stamps (s from the first sample), bag receive times (s) and the n x 6 wrench."""
    try:
        from rosbags.rosbag1 import Reader
        from rosbags.typesys import Stores, get_typestore
    except ImportError:
        sys.exit("rosbags is missing: python3 -m pip install \".[bag]\" (or rosbags)")
    store = get_typestore(Stores.ROS1_NOETIC)
    stamps, received, wrench = [], [], []
    with Reader(path) as reader:
        conns = [c for c in reader.connections if c.msgtype.endswith("WrenchStamped")]
        if not conns:
            sys.exit(f"{path}: no WrenchStamped topic")
        for conn, t_ns, raw in reader.messages(connections=conns[:1]):
            msg = store.deserialize_ros1(raw, conn.msgtype)
            f, m = msg.wrench.force, msg.wrench.torque
            stamps.append(msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec)
            received.append(1e-9 * t_ns)
            wrench.append([f.x, f.y, f.z, m.x, m.y, m.z])
    stamps = np.array(stamps)
    return stamps - stamps[0], np.array(received) - received[0], np.array(wrench), conns[0].topic


def load_simulation(path, t_max=None):
    """The same as load_wrench for a drake_polish log.npz (the filtered wrench, 6 x n)."""
    log = np.load(path)
    t, w = log["time"], log["wrench"].T
    keep = t <= t_max if t_max is not None else np.ones(t.size, dtype=bool)
    return t[keep], t[keep], w[keep], f"simulation {path}"


def band_fractions(freq, power):
    """Share of the (mean-removed) variance in each band of BANDS_HZ."""
    return spectrum.band_fractions(freq, power, BANDS_HZ)


def rotation(fx, fy, fs):
    """Signed dominant frequency of the in-plane force vector (+ = counter-clockwise in x-y)."""
    z, window = fx + 1j * fy, np.hanning(len(fx))
    spec = np.fft.fft((z - z.mean()) * window)
    k = int(np.argmax(np.abs(spec[1:]))) + 1
    angle = np.unwrap(np.angle(z))  # net turns of the raw vector, not of its fluctuation
    turns = (angle[-1] - angle[0]) / (2 * np.pi)
    return np.fft.fftfreq(len(z), 1 / fs)[k], 2 * abs(spec[k]) / window.sum(), turns


def row(*cells):
    print("| " + " | ".join(cells) + " |")


def report(t, received, w, topic, fz_ref):
    # The mean rate, not the median interval's: the header clock's quantization biases the
    # median (real_SMC: 99.898 Hz against a mean of 100.000 Hz), and a rate 0.1 % off moves
    # a bin across a band's edge.
    dt, fs = np.diff(t), spectrum.mean_rate(t)
    # Contact as the authors' script saw it: the circle starts once |Fz| exceeds |Fz_ref|.
    pressed = np.nonzero(np.sign(fz_ref) * w[:, 2] >= abs(fz_ref))[0]
    if not len(pressed):
        sys.exit(f"Fz never reaches {fz_ref} N: no contact phase")
    start = int(pressed[0])
    steady = slice(start + int(round(SETTLE_S * fs)), len(t))
    fz, err = w[steady, 2], w[steady, 2] - fz_ref
    print(f"## {topic}: {len(t)} samples, {t[-1]:.2f} s\n")
    row("quantity", "value"), row("---", "---")
    row("header dt median / std / min / max (ms)",
        " / ".join(f"{1e3 * v:.3f}" for v in (np.median(dt), dt.std(), dt.min(), dt.max())))
    row("receive dt std (ms); rate (Hz)", f"{1e3 * np.diff(received).std():.3f}; {fs:.2f}")
    # Free air before the press, less the last second: sensor noise and offset (not tared).
    pre = slice(0, max(0, start - int(fs)))
    if pre.stop > fs:
        row("pre-contact span (s); Fz mean (N)", f"0 - {t[pre.stop]:.2f}; {w[pre, 2].mean():.3f}")
        row("pre-contact std Fx, Fy, Fz (N); Tx, Ty, Tz (N m)", "; ".join(", ".join(
            f"{w[pre, k].std():.2g}" for k in ks) for ks in (range(3), range(3, 6))))
    row("Fz_ref (N); contact (|Fz| >= |Fz_ref|) from (s); steady window (s)",
        f"{fz_ref:g}; {t[start]:.2f}; {t[steady.start]:.2f} - {t[-1]:.2f}")
    row("Fz mean / std (N)", f"{fz.mean():.2f} / {fz.std():.2f}")
    row("RMS(Fz - Fz_ref); worst, steady / incl. impact (N)", f"{rms(err):.2f}; "
        f"{np.abs(err).max():.2f} / {np.abs(w[start:, 2] - fz_ref).max():.2f}")
    freq, amp, _ = amplitude_spectrum(fz, fs)
    row(f"Fz amplitude at the path frequency {PATH_HZ:.4f} Hz (N)",
        f"{amp[np.argmin(np.abs(freq - PATH_HZ))]:.2f} (bins {freq[1]:.3f} Hz wide)")
    row("Tx, Ty mean / RMS (N m)", ", ".join(
        f"{w[steady, k].mean():.4f} / {rms(w[steady, k]):.4f}" for k in (3, 4)))
    fx, fy = w[steady, 0], w[steady, 1]
    f_rot, a_rot, turns = rotation(fx, fy, fs)
    row("in-plane RMS sqrt(<Fx^2+Fy^2>) (N); mean |Fxy|/|Fz|",
        f"{rms(np.hypot(fx, fy)):.2f}; {np.mean(np.hypot(fx, fy) / np.abs(fz)):.3f}")
    row("in-plane rotation: dominant f (Hz), amp (N); net turns (rev/s)", f"{f_rot:+.3f}, "
        f"{a_rot:.2f}; {turns:+.1f} ({turns / (t[-1] - t[steady.start]):+.3f})")
    print("\n## Spectra (steady window, Hann, mean removed; amplitude of a sine)\n")
    row("channel", "top 5 peaks: Hz (amplitude)", *(f"var {lo:g}-{hi:g} Hz" for lo, hi in BANDS_HZ))
    row(*["---"] * (2 + len(BANDS_HZ)))
    for k in range(5):
        freq, amp, power = amplitude_spectrum(w[steady, k], fs)
        peaks = ", ".join(f"{f:.3f} ({a:.3g})" for f, a in top_peaks(freq, amp))
        row(CHANNELS[k], peaks, *(f"{b:.1%}" for b in band_fractions(freq, power)))
    print("\n## The statistics a run's metrics name (core.spectrum; a tune file matches them)\n")
    statistics_table(w[steady], fs)
    print("\n## Their stability: the 50 Hz statistics with the window or the rate moved "
          "(largest relative change)\n")
    stability_table(w[steady], fs)
    return steady, fs


# The rate a run's metrics see: its log at the control period (the authors' loop, 50 Hz).
CONTROL_HZ = 50.0


def statistics_table(w, fs):
    """force_statistics of the window at the file's rate and, for a faster stream, as a 50 Hz
    loop reads it (every k-th sample): the rate a simulated run's log has."""
    columns = [(f"{fs:.0f} Hz (the file's)", force_statistics_of(w, fs, 1))]
    factor = int(round(fs / CONTROL_HZ))
    if factor > 1:
        columns.append((f"{fs / factor:.0f} Hz (1 sample in {factor})",
                        force_statistics_of(w, fs, factor)))
    row("statistic", *(name for name, _ in columns)), row(*["---"] * (1 + len(columns)))
    for key in spectrum.STATISTICS:
        row(key, *(f"{stats[key]:.3f}" if key in stats else "n/a" for _, stats in columns))


def stability_table(w, fs):
    """The 50 Hz statistics' largest relative change over a window one sample longer,
    shorter or later, and a rate 0.2 % off either way."""
    factor = max(1, int(round(fs / CONTROL_HZ)))
    base = force_statistics_of(w[:-factor], fs, factor)
    variants = [force_statistics_of(w, fs, factor), force_statistics_of(w[:-2 * factor], fs, factor),
                force_statistics_of(w[factor:-factor], fs, factor),
                force_statistics_of(w[:-factor], fs * 1.002, factor),
                force_statistics_of(w[:-factor], fs * 0.998, factor)]
    row("statistic", "value", "largest change"), row("---", "---", "---")
    for key in spectrum.STATISTICS:
        change = max(abs(v[key] - base[key]) / max(abs(base[key]), 1e-9) for v in variants)
        row(key, f"{base[key]:.3f}", f"{change:.1%}")


def force_statistics_of(w, fs, factor):
    d = spectrum.decimate(w, factor)
    return spectrum.force_statistics(d[:, 2], d[:, 0], d[:, 1], fs / factor)


def plot(path, t, w, fz_ref, steady, fs, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    freq, amp, _ = amplitude_spectrum(w[steady, 2], fs)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 6.5))
    top.plot(t, w[:, 2], lw=0.8, label="Fz")
    top.axhline(fz_ref, color="k", ls="--", lw=0.8, label="Fz_ref")
    top.axvspan(t[steady.start], t[-1], color="0.9", label="steady window")
    top.set(xlabel="time (s)", ylabel="Fz (N)", title=title)
    bottom.semilogx(freq[1:], amp[1:], lw=0.8)
    bottom.axvline(PATH_HZ, color="r", ls=":", lw=0.8, label=f"path {PATH_HZ:.4f} Hz")
    bottom.set(xlabel="frequency (Hz)", ylabel="amplitude (N)", title="Fz spectrum, steady window")
    top.legend(loc="lower left"), bottom.legend(), fig.tight_layout()
    fig.savefig(path, dpi=120)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bag", help="path to real_SMC.bag (ROS 1), or a simulated log.npz")
    parser.add_argument("--t-max", type=float, help="only the first T s (a log.npz)")
    parser.add_argument("--fz-ref", type=float, help="in the sensor's sign (default: 15 N, "
                        "signed like the press in the data)")
    parser.add_argument("--plot", metavar="OUT.png", help="write Fz(t) and its spectrum")
    args = parser.parse_args()
    if args.bag.endswith(".npz"):
        t, received, w, topic = load_simulation(args.bag, args.t_max)
    else:
        t, received, w, topic = load_wrench(args.bag)
    fz_ref = args.fz_ref
    if fz_ref is None:
        # A press reads negative on this sensor; take the sign of the largest excursion.
        excursion = w[:, 2] - w[0, 2]
        fz_ref = 15.0 * np.sign(excursion[np.argmax(np.abs(excursion))])
    steady, fs = report(t, received, w, topic, fz_ref)
    if args.plot:
        plot(args.plot, t, w, fz_ref, steady, fs, topic)


if __name__ == "__main__":
    main()
