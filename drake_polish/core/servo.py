"""The simulated joint servo's calibration: its PD gains and the command lag that gives a
joint a velocity-step response of a chosen bandwidth at any plant step (numpy only).

One joint: inertia M (kg·m²), friction b (N·m·s/rad), a PD at natural frequency w (rad/s)
and damping ratio zeta, behind a first-order command lag at lag_hz, discretized at the
plant step h as drake_polish.station simulates it.
"""

import math

import numpy as np

from drake_polish.errors import ConfigError


def pd_gains(M, b, w, zeta):
    """(kp, kd) = (M·ω² + b·ω, 2ζ·M·ω). The b·ω term keeps the wrist joints, whose
    friction (5 N·m·s/rad) dwarfs their inertia, from lagging by b/kp."""
    return M * w * w + b * w, 2 * zeta * M * w


def series_stiffness_gains(M, kp, k_series, zeta):
    """(kp, kd) of a PD of stiffness kp in series with a spring k_series (N·m/rad), damped
    at zeta for that stiffness: kp·k_s/(kp + k_s), 2ζ·√(M·kp)."""
    kp = kp * k_series / (kp + k_series)
    return kp, 2 * zeta * np.sqrt(M * kp)


def servo_step_response(M, b, w, zeta, lag_hz, h, duration):
    """q̇/q̇c of one joint after a unit step of commanded velocity, at t = 0, h, 2h, ...

    The discrete servo as the station simulates it: the command lag and its integral to
    the position target (a feedthrough LinearSystem at step h), then the PD acting
    implicitly in the plant's step, M(v⁺ - v)/h = -kp(q + h·v⁺ - q_d) - kd(v⁺ - v_d) - b·v⁺,
    q⁺ = q + h·v⁺ (SAP's PD and joint damping).
    """
    kp, kd = pd_gains(M, b, w, zeta)
    a = math.exp(-2 * math.pi * lag_hz * h)
    D = M + h * (h * kp + kd + b)
    v_f = q_d = q = v = 0.0
    response = [0.0]
    for _ in range(int(round(duration / h))):
        v_f = a * v_f + (1 - a)       # the lag's output over this step (feedthrough)
        q_d = q_d + h * v_f
        v = (M * v - h * kp * (q - q_d) + h * kd * v_f) / D
        q = q + h * v
        response.append(v)
    return np.array(response)


def time_constant(response, h):
    """The time at which a unit step response first reaches 1 - 1/e (interpolated)."""
    target = 1 - math.exp(-1)
    k = int(np.argmax(response >= target))
    if response[k] < target:
        return math.inf
    return h * (k - 1 + (target - response[k - 1]) / (response[k] - response[k - 1]))


def lag_frequencies(M, b, bandwidths, pd_frequency_hz, zeta, h) -> np.ndarray:
    """The command lag's corner (Hz) of each joint so that the simulated servo at plant step
    h follows a velocity step with the time constant 1/(2π·bandwidth) (bisection on
    servo_step_response, each joint with its own inertia M[i] and friction b[i]).

    ConfigError (key bandwidth_hz) for a joint that no lag makes that fast."""
    w = 2 * np.pi * pd_frequency_hz
    lags = np.empty(len(M))
    for i in range(len(M)):
        target = 1.0 / (2 * np.pi * bandwidths[i])
        lo, hi = 0.1, 1e5
        for _ in range(60):
            mid = math.sqrt(lo * hi)
            tau = time_constant(servo_step_response(
                M[i], b[i], w, zeta, mid, h, 10 * target + 10 * h), h)
            lo, hi = (mid, hi) if tau > target else (lo, mid)
        if hi > 0.99e5:
            raise ConfigError(f"joint {i} cannot follow a velocity step at "
                              f"{bandwidths[i]:g} Hz with a {pd_frequency_hz:g} Hz PD at a "
                              f"{h:g} s plant step (raise pd_frequency_hz)",
                              key="bandwidth_hz", value=float(bandwidths[i]))
        lags[i] = math.sqrt(lo * hi)
    return lags
