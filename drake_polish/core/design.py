"""The design procedure of the control parameters: Section 6 (Table 1, guidelines 1st-5th).

Pure numpy, no pydrake import. Section 6.1 lists the frequencies involved:

* f_FC (Hz): cutoff of the force sensor's low-pass filter (1st step, an input);
* f_RC (Hz): bandwidth of the robot's low-level controller (an input);
* f_SM = 1/(2 Ts) (Hz): frequency of the sliding-mode (SM) control action, which must be
  below f_FC and f_RC (2nd step);
* f_KC,i: bandwidth of the kinematic control of Level i, given by its fastest pole:
  1/K_c,i for Level 1, the roots of s² + K_T,v s + K_T,p for Level 2 and of
  s² + K3,v s + K3,p for Level 3. They must be well below f_SM (3rd step, a-c).

Pole convention. The paper compares the magnitude of a pole, in rad/s, with frequencies in
Hz directly, without 2π: its Section 8.1 design (Ts = 20 ms, f_SM = 25 Hz) has
1/K_c = 1/0.15 = 6.67 ≈ 25/4 and the fastest root of s² + 5s + 3 at 4.30 ≈ 25/6. This is
``convention="paper"``, the default: f_KC = |p| (the number in rad/s read as Hz). The
alternative ``convention="2pi"`` converts properly, f_KC = |p|/(2π) Hz, and yields gains
2π times faster (Kc 2π times smaller) for the same rules.

Steps 4th (F_z,ref) and 5th (u⁺, W̄_i, μ) are task dependent and empirically tuned; they
are not designed here.
"""

import dataclasses
import enum
import math
from typing import Iterable, List, Sequence, Tuple, Union

import numpy as np

PAPER_CONVENTION = "paper"
TWO_PI_CONVENTION = "2pi"
POLE_CONVENTIONS = (PAPER_CONVENTION, TWO_PI_CONVENTION)
_CONVENTION_LABELS = {
    PAPER_CONVENTION: "f_KC = |pole| (rad/s read as Hz, no 2*pi: the paper's convention)",
    TWO_PI_CONVENTION: "f_KC = |pole|/(2*pi) Hz",
}

# The rules check_design() evaluates, name -> what they require (Section 6).
RULES = {
    "positive_values": "every period, frequency and gain is a positive finite number",
    "f_sm_below_f_fc": "f_SM = 1/(2 Ts) < f_FC (2nd step)",
    "f_sm_below_f_rc": "f_SM = 1/(2 Ts) < f_RC (2nd step)",
    "level1_bandwidth": "f_KC,1 = 1/min(Kc) well below f_SM (3rd step a)",
    "level2_bandwidth": "fastest pole of s^2 + K_T,v s + K_T,p well below f_SM (3rd step b)",
    "level3_bandwidth": "fastest pole of s^2 + K3,v s + K3,p well below f_SM (3rd step c)",
    "level2_damping": "K_T,v >= 2 sqrt(K_T,p): at least critically damped (3rd step b)",
    "level3_damping": "K3,v >= 2 sqrt(K3,p): at least critically damped (3rd step c)",
    "period_on_plant_step": "Ts is a whole multiple of the plant's time step (if given)",
}

# Relative tolerance for comparisons on grids and at equality boundaries.
_RTOL = 1e-9


class Severity(str, enum.Enum):
    """How bad a broken rule is: ``error`` breaks Section 6.1's frequency ordering (the
    paper's stability argument) or is meaningless; ``warning`` departs from a guideline
    (overdamping, sampling alignment) without that risk."""
    ERROR = "error"
    WARNING = "warning"


@dataclasses.dataclass(frozen=True)
class DesignViolation:
    """One rule of Section 6 that a configuration breaks.

    Attributes:
        rule: the rule's name, a key of ``RULES``.
        message: one line for a human, with the numbers.
        severity: ``Severity.ERROR`` or ``Severity.WARNING``.
    """
    rule: str
    message: str
    severity: Severity

    def __str__(self):
        return f"{self.severity.value}: {self.rule}: {self.message}"


@dataclasses.dataclass(frozen=True)
class Design:
    """Control parameters proposed by ``propose_design`` (Section 6.2, Table 1).

    Gains are the "chosen" (rounded) values a scenario uses; ``*_exact`` are the rules'
    values before rounding. Bandwidths f_KC,i are in the units of ``convention`` (see the
    module docstring); poles are magnitudes in rad/s.

    Attributes:
        f_fc_hz: f_FC, sensor filter cutoff (Hz), input.
        f_rc_hz: f_RC, robot controller bandwidth (Hz), input.
        ts: Ts, control period (s); the config field ``period``.
        ts_exact: the bound f_SM_margin/(2 min(f_FC, f_RC)) (s) before snapping to the grid.
        f_sm_hz: f_SM = 1/(2 Ts) (Hz).
        kc: K_c,i (s), the same for the three constraints.
        kc_exact: the rule's K_c (s): 1/K_c = f_SM/level1_ratio (×2π in "2pi").
        k_tv, k_tp: K_T,v (1/s), K_T,p (1/s²).
        k_tv_exact, k_tp_exact: their rule values.
        k3v, k3p: K3,v (1/s), K3,p (1/s²).
        k3v_exact, k3p_exact: their rule values.
        f_kc1_target, f_kc2_target, f_kc3_target: f_SM/level{1,2,3}_ratio.
        f_kc1, f_kc2, f_kc3: bandwidths the chosen gains achieve.
        pole1, pole2, pole3: fastest pole magnitudes of the chosen gains (rad/s).
        convention: "paper" or "2pi".
        f_sm_margin: min(f_FC, f_RC)/f_SM is at least this (-).
        period_step: grid of Ts (s): 1 ms or the plant's time step.
        level1_ratio, level2_ratio, level3_ratio: f_SM/f_KC,i targets (-): 4, 6, 10.
        damping_factor: K_v = damping_factor·sqrt(K_p) (-): 3, i.e. ζ = 1.5.
        kc_resolution: Kc rounding, a fraction of its decade (-); see round_in_decade.
        gain_step: rounding grid of K_p and K_v (1/s², 1/s).
        violations: ``check_design`` of the chosen values (empty when all rules hold).
    """
    f_fc_hz: float
    f_rc_hz: float
    ts: float
    ts_exact: float
    f_sm_hz: float
    kc: float
    kc_exact: float
    k_tv: float
    k_tp: float
    k_tv_exact: float
    k_tp_exact: float
    k3v: float
    k3p: float
    k3v_exact: float
    k3p_exact: float
    f_kc1_target: float
    f_kc2_target: float
    f_kc3_target: float
    f_kc1: float
    f_kc2: float
    f_kc3: float
    pole1: float
    pole2: float
    pole3: float
    convention: str
    f_sm_margin: float
    period_step: float
    level1_ratio: float
    level2_ratio: float
    level3_ratio: float
    damping_factor: float
    kc_resolution: float
    gain_step: float
    violations: Tuple[DesignViolation, ...] = ()


def _is_positive(x) -> bool:
    try:
        x = float(x)
    except (TypeError, ValueError):
        return False
    return math.isfinite(x) and x > 0


def _require_positive(name: str, value, unit: str) -> float:
    if not _is_positive(value):
        raise ValueError(f"{name} must be a positive finite number ({unit}), got {value!r}")
    return float(value)


def _require_convention(convention: str) -> str:
    if convention not in POLE_CONVENTIONS:
        raise ValueError(
            f"unknown pole convention {convention!r}; choose one of {list(POLE_CONVENTIONS)}")
    return convention


def sm_frequency(ts: float) -> float:
    """f_SM = 1/(2 Ts): Section 6.1.

    Args:
        ts: control period Ts (s), > 0.

    Returns:
        f_SM (Hz), the frequency of a control action that switches sign every period.
    """
    return 1.0 / (2.0 * _require_positive("ts", ts, "s"))


def fastest_pole(k_v: float, k_p: float) -> float:
    """Magnitude of the fastest root of s² + K_v s + K_p: Section 6.1, Levels 2 and 3.

    For K_v ≥ 2√K_p the roots are real, -(K_v ± sqrt(K_v² - 4K_p))/2, and the fastest is
    (K_v + sqrt(K_v² - 4K_p))/2; otherwise both have magnitude √K_p.

    Args:
        k_v: K_v (1/s).
        k_p: K_p (1/s²).

    Returns:
        max |root| (rad/s).
    """
    return float(np.max(np.abs(np.roots([1.0, float(k_v), float(k_p)]))))


def pole_to_bandwidth(pole_rad_s: float, convention: str = PAPER_CONVENTION) -> float:
    """Bandwidth f_KC of a pole magnitude |p|, Section 6.1 (see the module docstring).

    Args:
        pole_rad_s: |p| (rad/s).
        convention: "paper": f_KC = |p| (rad/s read as Hz, no 2π); "2pi": f_KC = |p|/(2π) Hz.

    Returns:
        f_KC (Hz in the chosen convention).
    """
    _require_convention(convention)
    return pole_rad_s if convention == PAPER_CONVENTION else pole_rad_s / (2 * math.pi)


def bandwidth_to_pole(f_hz: float, convention: str = PAPER_CONVENTION) -> float:
    """Inverse of ``pole_to_bandwidth``: |p| (rad/s) = f (paper) or 2π f (2pi)."""
    _require_convention(convention)
    return f_hz if convention == PAPER_CONVENTION else 2 * math.pi * f_hz


def pd_gains_for_pole(pole_rad_s: float, damping_factor: float = 3.0) -> Tuple[float, float]:
    """Exact (K_v, K_p) with K_v = r√K_p whose fastest pole is |p|: Section 6.2, 3rd b/c.

    With K_v = r√K_p (r ≥ 2) the roots of s² + K_v s + K_p are -√K_p (r ± sqrt(r² - 4))/2,
    so the fastest has magnitude √K_p·c with c = (r + sqrt(r² - 4))/2 (c = 2.618 for r = 3).
    Hence √K_p = |p|/c, K_p = (|p|/c)², K_v = r|p|/c.

    Args:
        pole_rad_s: the wanted fastest pole magnitude (rad/s).
        damping_factor: r (-), 3 in the paper (K_v ≈ 3√K_p; 2 is critical damping).

    Returns:
        (K_v (1/s), K_p (1/s²)).
    """
    r = float(damping_factor)
    c = (r + math.sqrt(r * r - 4.0)) / 2.0
    sqrt_kp = pole_rad_s / c
    return r * sqrt_kp, sqrt_kp * sqrt_kp


def round_to_step(value: float, step: float) -> float:
    """Nearest multiple of ``step``; when that is 0, ``value`` to one significant figure.

    The fallback keeps a small gain positive (e.g. K3,p = 0.23 on a grid of 1 → 0.2).
    """
    k = math.floor(value / step + 0.5)
    if k >= 1:
        return round(k * step, 12)
    exponent = math.floor(math.log10(value))
    return round(round(value, -exponent), 12)


def round_in_decade(value: float, resolution: float = 0.5) -> float:
    """Nearest multiple of resolution·10^floor(log10 value): a scale-free rounding.

    With resolution 0.5 the second significant figure becomes 0 or 5: Kc = 0.16 s → 0.15 s
    (Section 8.1's value), 0.0255 s → 0.025 s, 0.18 s → 0.2 s.
    """
    scale = 10.0 ** math.floor(math.log10(value))
    step = resolution * scale
    return round(max(1, math.floor(value / step + 0.5)) * step, 12)


def _snap_period(ts_min: float, period_step: float) -> float:
    """Smallest whole multiple of period_step ≥ ts_min (within _RTOL), rounded to 1e-12 s."""
    k = max(1, math.ceil(ts_min / period_step * (1 - _RTOL)))
    return round(k * period_step, 12)


def propose_design(f_fc_hz: float, f_rc_hz: float, *,
                   f_sm_margin: float = 1.2,
                   period_step: float = 0.001,
                   level1_ratio: float = 4.0,
                   level2_ratio: float = 6.0,
                   level3_ratio: float = 10.0,
                   damping_factor: float = 3.0,
                   kc_resolution: float = 0.5,
                   gain_step: float = 1.0,
                   convention: str = PAPER_CONVENTION) -> Design:
    """Propose Ts, Kc, K_T,v, K_T,p, K3,v, K3,p from f_FC and f_RC: Section 6.2, steps 2-3.

    2nd step, Ts "as low as possible" with f_SM = 1/(2 Ts) below f_FC and f_RC: the
    smallest whole multiple of ``period_step`` with f_SM ≤ min(f_FC, f_RC)/f_sm_margin,
    i.e. Ts = ceil(Ts_min/period_step)·period_step, Ts_min = f_sm_margin/(2 min(f_FC, f_RC)).
    The default margin 1.2 is the paper's own (f_RC/f_SM = 30/25, Section 8.1); on the
    default 1 ms grid 73/30 Hz gives Ts_min = 1.2/60 = 20 ms exactly, hence Ts = 20 ms and
    f_SM = 25 Hz. Pass the plant's time step as ``period_step`` so that Ts is a multiple of it.

    3rd step a: f_KC,1 = 1/Kc ≈ f_SM/level1_ratio → Kc = level1_ratio/f_SM (paper
    convention; /(2π) more in "2pi"); 4/25 = 0.16 s, rounded by ``round_in_decade`` (a
    second significant figure of 0 or 5 by default) to 0.15 s.

    3rd steps b, c: K_v = damping_factor·√K_p and fastest pole ≈ f_SM/level{2,3}_ratio,
    solved exactly by ``pd_gains_for_pole``: Level 2 → K_T,p = 2.533, K_T,v = 4.775;
    Level 3 → K3,p = 0.912, K3,v = 2.865. Rounding: K_p to the nearest multiple of
    ``gain_step``, then K_v = damping_factor·√(rounded K_p) likewise: 3, 5 and 1, 3 as in the
    paper (fastest poles 4.30 ≈ 25/6 = 4.17 and 2.62 ≈ 25/10). A value that would round to
    0 is kept to one significant figure instead (``round_to_step``).

    Args:
        f_fc_hz: f_FC (Hz), the sensor filter cutoff.
        f_rc_hz: f_RC (Hz), the robot controller bandwidth.
        f_sm_margin: > 1 (-), min(f_FC, f_RC)/f_SM must be at least this.
        period_step: grid of Ts (s), e.g. 0.001 or the plant's time step.
        level1_ratio, level2_ratio, level3_ratio: f_SM/f_KC,i wanted (-).
        damping_factor: r ≥ 2 in K_v = r√K_p (-).
        kc_resolution: Kc is rounded to a multiple of kc_resolution·10^floor(log10 Kc)
            (-), in (0, 1].
        gain_step: rounding grid of K_p (1/s²) and K_v (1/s).
        convention: "paper" (default) or "2pi", how a pole in rad/s compares with Hz.

    Returns:
        The ``Design``, with ``violations`` = ``check_design`` of its chosen values.

    Raises:
        ValueError: a frequency, step or ratio is not positive and finite, the margin is not
            > 1, damping_factor < 2, or the convention is unknown.
    """
    f_fc_hz = _require_positive("f_fc_hz (f_FC)", f_fc_hz, "Hz")
    f_rc_hz = _require_positive("f_rc_hz (f_RC)", f_rc_hz, "Hz")
    f_sm_margin = _require_positive("f_sm_margin", f_sm_margin, "-")
    if not f_sm_margin > 1:
        raise ValueError(f"f_sm_margin must be > 1 so that f_SM is strictly below "
                         f"min(f_FC, f_RC), got {f_sm_margin}")
    period_step = _require_positive("period_step", period_step, "s")
    ratios = [_require_positive(f"level{i}_ratio", r, "-")
              for i, r in enumerate((level1_ratio, level2_ratio, level3_ratio), start=1)]
    damping_factor = _require_positive("damping_factor", damping_factor, "-")
    if damping_factor < 2:
        raise ValueError(f"damping_factor must be >= 2 (critical damping) for the paper's "
                         f"overdamped response, got {damping_factor}")
    kc_resolution = _require_positive("kc_resolution", kc_resolution, "-")
    if kc_resolution > 1:
        raise ValueError(f"kc_resolution must lie in (0, 1], got {kc_resolution}")
    gain_step = _require_positive("gain_step", gain_step, "1/s or 1/s^2")
    _require_convention(convention)

    ts_exact = f_sm_margin / (2.0 * min(f_fc_hz, f_rc_hz))
    ts = _snap_period(ts_exact, period_step)
    f_sm = sm_frequency(ts)
    targets = [f_sm / r for r in ratios]

    kc_exact = 1.0 / bandwidth_to_pole(targets[0], convention)
    kc = round_in_decade(kc_exact, kc_resolution)

    def level_gains(target):
        kv_exact, kp_exact = pd_gains_for_pole(bandwidth_to_pole(target, convention),
                                               damping_factor)
        kp = round_to_step(kp_exact, gain_step)
        kv = round_to_step(damping_factor * math.sqrt(kp), gain_step)
        return kv, kp, kv_exact, kp_exact

    k_tv, k_tp, k_tv_exact, k_tp_exact = level_gains(targets[1])
    k3v, k3p, k3v_exact, k3p_exact = level_gains(targets[2])
    poles = (1.0 / kc, fastest_pole(k_tv, k_tp), fastest_pole(k3v, k3p))
    bandwidths = [pole_to_bandwidth(p, convention) for p in poles]
    violations = check_design(ts, f_fc_hz, f_rc_hz, [kc] * 3, k_tv, k_tp, k3v, k3p,
                              convention=convention)
    return Design(
        f_fc_hz=f_fc_hz, f_rc_hz=f_rc_hz, ts=ts, ts_exact=ts_exact, f_sm_hz=f_sm,
        kc=kc, kc_exact=kc_exact,
        k_tv=k_tv, k_tp=k_tp, k_tv_exact=k_tv_exact, k_tp_exact=k_tp_exact,
        k3v=k3v, k3p=k3p, k3v_exact=k3v_exact, k3p_exact=k3p_exact,
        f_kc1_target=targets[0], f_kc2_target=targets[1], f_kc3_target=targets[2],
        f_kc1=bandwidths[0], f_kc2=bandwidths[1], f_kc3=bandwidths[2],
        pole1=poles[0], pole2=poles[1], pole3=poles[2],
        convention=convention, f_sm_margin=f_sm_margin, period_step=period_step,
        level1_ratio=ratios[0], level2_ratio=ratios[1], level3_ratio=ratios[2],
        damping_factor=damping_factor, kc_resolution=kc_resolution, gain_step=gain_step,
        violations=tuple(violations))


def check_design(ts: float, f_fc_hz: float, f_rc_hz: float,
                 kc: Union[float, Sequence[float]],
                 k_tv: float, k_tp: float, k3v: float, k3p: float, *,
                 well_below: float = 0.5,
                 convention: str = PAPER_CONVENTION,
                 plant_step: Union[float, None] = None) -> List[DesignViolation]:
    """The rules of Section 6 (6.1 and the 2nd-3rd guidelines of 6.2) a configuration breaks.

    Rules (names as in ``RULES``):

    * ``positive_values`` (error): Ts, f_FC, f_RC, every K_c,i and the four gains are
      positive finite numbers; the rules that need a bad value are then skipped.
    * ``f_sm_below_f_fc``, ``f_sm_below_f_rc`` (error): f_SM = 1/(2 Ts) < f_FC, < f_RC.
    * ``level1_bandwidth`` (error): f_KC,1 = 1/min(K_c,i) ≤ well_below·f_SM.
    * ``level2_bandwidth``, ``level3_bandwidth`` (error): the fastest root magnitude of
      s² + K_v s + K_p, as a bandwidth in ``convention``, ≤ well_below·f_SM.
      "Well below" (Section 6.1's "significantly lower") defaults to f_SM/2; the paper's
      own values sit at 0.27, 0.17 and 0.10 of f_SM.
    * ``level2_damping``, ``level3_damping`` (warning): K_v ≥ 2√K_p, at least critically
      damped, since the paper wants overdamped responses (it proposes K_v ≈ 3√K_p).
    * ``period_on_plant_step`` (warning, only when ``plant_step`` is given): Ts is a whole
      multiple of the plant's time step, so that the controller samples in step with it.

    Args:
        ts: Ts (s).
        f_fc_hz: f_FC (Hz).
        f_rc_hz: f_RC (Hz).
        kc: K_c,i (s), a scalar or one per constraint (three in the project's config).
        k_tv, k_tp: K_T,v (1/s), K_T,p (1/s²).
        k3v, k3p: K3,v (1/s), K3,p (1/s²).
        well_below: the largest allowed f_KC,i/f_SM (-), in (0, 1].
        convention: "paper" (f_KC = |pole|, no 2π, default) or "2pi" (|pole|/(2π)).
        plant_step: the plant's time step (s), or None to skip that rule.

    Returns:
        The broken rules, in the order above; empty when all hold.

    Raises:
        ValueError: ``well_below`` outside (0, 1], a non-positive ``plant_step``, or an
            unknown convention (these configure the check, they are not the design).
    """
    _require_convention(convention)
    if not (_is_positive(well_below) and well_below <= 1):
        raise ValueError(f"well_below must lie in (0, 1], got {well_below!r}")
    if plant_step is not None:
        plant_step = _require_positive("plant_step", plant_step, "s")
    kcs = list(np.atleast_1d(np.asarray(kc, dtype=object)).ravel())
    values = {"Ts": ts, "f_FC": f_fc_hz, "f_RC": f_rc_hz, "K_T,v": k_tv, "K_T,p": k_tp,
              "K3,v": k3v, "K3,p": k3p}
    values.update({f"Kc[{i}]": k for i, k in enumerate(kcs)})
    ok = {name: _is_positive(v) for name, v in values.items()}
    violations = []

    def add(rule, message, severity=Severity.ERROR):
        violations.append(DesignViolation(rule, message, severity))

    bad = [f"{name} = {values[name]!r}" for name, good in ok.items() if not good]
    if not kcs:
        bad.append("Kc is empty")
    if bad:
        add("positive_values", "must be positive finite numbers: " + ", ".join(bad))

    f_sm = sm_frequency(ts) if ok["Ts"] else None
    if f_sm is not None and ok["f_FC"] and not f_sm < f_fc_hz:
        add("f_sm_below_f_fc", f"f_SM = 1/(2 Ts) = {f_sm:.4g} Hz (Ts = {ts * 1e3:.4g} ms) "
            f"is not below the sensor filter cutoff f_FC = {f_fc_hz:.4g} Hz")
    if f_sm is not None and ok["f_RC"] and not f_sm < f_rc_hz:
        add("f_sm_below_f_rc", f"f_SM = 1/(2 Ts) = {f_sm:.4g} Hz (Ts = {ts * 1e3:.4g} ms) "
            f"is not below the robot controller bandwidth f_RC = {f_rc_hz:.4g} Hz")

    unit = "Hz" if convention == TWO_PI_CONVENTION else "Hz (|pole| in rad/s, no 2*pi)"
    limit = None if f_sm is None else well_below * f_sm * (1 + _RTOL)
    if limit is not None and kcs and all(ok[f"Kc[{i}]"] for i in range(len(kcs))):
        kc_min = min(float(k) for k in kcs)
        f_kc1 = pole_to_bandwidth(1.0 / kc_min, convention)
        if f_kc1 > limit:
            add("level1_bandwidth", f"f_KC,1 = 1/min(Kc) = 1/{kc_min:.4g} = {f_kc1:.4g} {unit}"
                f" is not well below f_SM = {f_sm:.4g} Hz (limit {well_below:g}*f_SM = "
                f"{well_below * f_sm:.4g}); raise Kc to >= "
                f"{1.0 / bandwidth_to_pole(well_below * f_sm, convention):.4g} s")
    for level, kv_name, kp_name, kv, kp in ((2, "K_T,v", "K_T,p", k_tv, k_tp),
                                            (3, "K3,v", "K3,p", k3v, k3p)):
        if not (ok[kv_name] and ok[kp_name]):
            continue
        pole = fastest_pole(kv, kp)
        f_kc = pole_to_bandwidth(pole, convention)
        if limit is not None and f_kc > limit:
            add(f"level{level}_bandwidth",
                f"f_KC,{level} = fastest pole of s^2 + {kv:.4g} s + {kp:.4g} = {f_kc:.4g} "
                f"{unit} is not well below f_SM = {f_sm:.4g} Hz (limit {well_below:g}*f_SM"
                f" = {well_below * f_sm:.4g})")
    for level, kv_name, kp_name, kv, kp in ((2, "K_T,v", "K_T,p", k_tv, k_tp),
                                            (3, "K3,v", "K3,p", k3v, k3p)):
        if ok[kv_name] and ok[kp_name] and kv < 2 * math.sqrt(kp) * (1 - _RTOL):
            add(f"level{level}_damping",
                f"{kv_name} = {kv:.4g} < 2 sqrt({kp_name}) = {2 * math.sqrt(kp):.4g}: "
                f"underdamped (damping ratio {kv / (2 * math.sqrt(kp)):.3g}); the paper "
                f"proposes {kv_name} ~ 3 sqrt({kp_name}) = {3 * math.sqrt(kp):.4g}",
                Severity.WARNING)
    if plant_step is not None and ok["Ts"]:
        ratio = ts / plant_step
        if abs(ratio - round(ratio)) > 1e-6 * max(1.0, ratio) or round(ratio) < 1:
            add("period_on_plant_step", f"Ts = {ts * 1e3:.6g} ms is not a whole multiple of "
                f"the plant step {plant_step * 1e3:.6g} ms (ratio {ratio:.6g})",
                Severity.WARNING)
    return violations


def _yaml_float(x: float) -> str:
    """A float YAML 1.1 reads back as a float (never an int or a string): 5 → '5.0',
    0.02 → '0.02', 1e-05 → '1.0e-05' (PyYAML needs a dot in the mantissa)."""
    mantissa, _, exponent = f"{float(x):.12g}".partition("e")
    if "." not in mantissa:
        mantissa += ".0"
    return mantissa + ("e" + exponent if exponent else "")


YAML_LAYOUTS = ("flat", "controller")


def design_yaml(design: Design, layout: str = "flat") -> str:
    """A YAML fragment with the project's config field names: Section 8.1's parameters.

    Keys: ``period`` (Ts, s), ``kc`` (three K_c,i, s), ``k_tv`` (1/s), ``k_tp`` (1/s²),
    ``k3v`` (1/s), ``k3p`` (1/s²), as in SlidingModeForceTaskConfig, TrackingTaskConfig and
    HomeConfigurationTaskConfig. Comments carry the inputs and the convention.

    Args:
        design: from ``propose_design``.
        layout: "flat" (the six keys at the top level) or "controller" (nested as the
            scenario's ControllerConfig: ``controller: {period, level1: {kc},
            level2: {k_tv, k_tp}, level3: {k3v, k3p}}``).

    Raises:
        ValueError: an unknown layout.
    """
    if layout not in YAML_LAYOUTS:
        raise ValueError(f"unknown YAML layout {layout!r}; choose one of {list(YAML_LAYOUTS)}")
    f = _yaml_float
    header = [
        f"# Control design (Section 6.2) for f_FC = {design.f_fc_hz:g} Hz, "
        f"f_RC = {design.f_rc_hz:g} Hz: f_SM = 1/(2 Ts) = {design.f_sm_hz:.4g} Hz.",
        f"# Bandwidths: {_CONVENTION_LABELS[design.convention]}.",
    ]
    period = f"period: {f(design.ts)}"
    kc = f"kc: [{f(design.kc)}, {f(design.kc)}, {f(design.kc)}]"
    level2 = [f"k_tv: {f(design.k_tv)}", f"k_tp: {f(design.k_tp)}"]
    level3 = [f"k3v: {f(design.k3v)}", f"k3p: {f(design.k3p)}"]
    if layout == "flat":
        body = [period, kc, *level2, *level3]
    else:
        body = ["controller:", f"  {period}", "  level1:", f"    {kc}", "  level2:",
                *[f"    {line}" for line in level2], "  level3:",
                *[f"    {line}" for line in level3]]
    return "\n".join(header + body) + "\n"


def _format_rows(rows: Iterable[Sequence[str]]) -> List[str]:
    rows = [list(r) for r in rows]
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]


def design_table(design: Design, checks: bool = True) -> str:
    """A plain-text table of the design, step by step as in Table 1 of Section 6.2.

    Columns: step, parameter, rule, exact (the rule's value), chosen (rounded), achieved
    (the resulting frequency). Frequencies in Hz; f_KC,i in the named pole convention.
    """
    d = design
    fk = "f_KC"
    rows = [
        ("step", "parameter", "rule", "exact", "chosen", "achieved"),
        ("1st", "f_FC", "sensor filter cutoff (input)", "", f"{d.f_fc_hz:g} Hz", ""),
        ("-", "f_RC", "robot controller bandwidth (input)", "", f"{d.f_rc_hz:g} Hz", ""),
        ("2nd", "Ts", f"min Ts on a {d.period_step * 1e3:g} ms grid with f_SM = 1/(2 Ts)"
                      f" <= min(f_FC, f_RC)/{d.f_sm_margin:g}",
         f"{d.ts_exact * 1e3:.4g} ms", f"{d.ts * 1e3:.6g} ms", f"f_SM = {d.f_sm_hz:.4g} Hz"),
        ("3rd a", "Kc", f"{fk},1 = 1/Kc = f_SM/{d.level1_ratio:g} = {d.f_kc1_target:.4g}",
         f"{d.kc_exact:.4g} s", f"{d.kc:g} s",
         f"{fk},1 = {d.f_kc1:.4g} = f_SM/{d.f_sm_hz / d.f_kc1:.3g}"),
        ("3rd b", "K_T,p, K_T,v",
         f"fastest pole = f_SM/{d.level2_ratio:g} = {d.f_kc2_target:.4g}, "
         f"K_T,v = {d.damping_factor:g} sqrt(K_T,p)",
         f"{d.k_tp_exact:.4g}, {d.k_tv_exact:.4g}", f"{d.k_tp:g}, {d.k_tv:g}",
         f"{fk},2 = {d.f_kc2:.4g} = f_SM/{d.f_sm_hz / d.f_kc2:.3g}"),
        ("3rd c", "K3,p, K3,v",
         f"fastest pole = f_SM/{d.level3_ratio:g} = {d.f_kc3_target:.4g}, "
         f"K3,v = {d.damping_factor:g} sqrt(K3,p)",
         f"{d.k3p_exact:.4g}, {d.k3v_exact:.4g}", f"{d.k3p:g}, {d.k3v:g}",
         f"{fk},3 = {d.f_kc3:.4g} = f_SM/{d.f_sm_hz / d.f_kc3:.3g}"),
    ]
    lines = ["Control design, Section 6.2 (Table 1) of the paper; units s, Hz, 1/s, 1/s^2.",
             f"Pole convention: {_CONVENTION_LABELS[d.convention]}; "
             f"poles (rad/s): 1/Kc = {d.pole1:.4g}, level 2 = {d.pole2:.4g}, "
             f"level 3 = {d.pole3:.4g}."]
    lines += _format_rows(rows)
    if not checks:
        pass
    elif d.violations:
        lines.append("Checks (Section 6): " + f"{len(d.violations)} rule(s) broken:")
        lines += [f"  {v}" for v in d.violations]
    else:
        lines.append("Checks (Section 6): all rules hold.")
    return "\n".join(lines) + "\n"


__all__ = [
    "Design",
    "DesignViolation",
    "POLE_CONVENTIONS",
    "RULES",
    "Severity",
    "YAML_LAYOUTS",
    "bandwidth_to_pole",
    "check_design",
    "design_table",
    "design_yaml",
    "fastest_pole",
    "pd_gains_for_pole",
    "pole_to_bandwidth",
    "propose_design",
    "round_in_decade",
    "round_to_step",
    "sm_frequency",
]
