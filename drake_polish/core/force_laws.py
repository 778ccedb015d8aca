"""Level 1 force laws: what every law shares, and the baselines beside the sliding mode.

Pure numpy. Every law acts on the same three rows as eq. (27), z, ωx, ωy of Jn in the
tool frame, and asks for a tool-frame acceleration a along them; its task is
A1 = Kc·Jn[z, ωx, ωy], b1 = Kc ⊙ a (Kc scales both sides, so the task-priority solver
sees the rows the sliding mode gives it, whatever the law).

Notation. σ = [Fz - Fz,ref, Fα, Fβ] (eqs. 23-25); s = constraint_gradient_sign, the sign
of ∂σ/∂(motion along or about the tool's own axes) (-1 with drake_polish's sensor: pressing
deeper makes Fz more negative). e = -s·σ is then the "push": positive when the tool must
move along (turn about) its own axis to reach the reference.

The baselines (`linear` laws, unlike the switching one):

* PI (`pi_acceleration`): the force loop a velocity-commanded arm runs, v = Kp·e + Ki·∫e
  on each row, in velocity form a = Ki·e + Kp·ė (the controller's integrator of q̈c holds
  the integral, so an approach speed at engagement is a bumpless start). franka_ros'
  force example adds a PI on Fz to a torque-controlled arm's wrench; on a velocity
  interface the same loop commands velocity. Anti-windup by conditional integration:
  no further acceleration away from rest once the measured speed reaches max_speed.
* Admittance (`admittance_acceleration`): FZI's cartesian_force_controller idea, a virtual
  mass-damper driven by the PD-controlled, error-scaled wrench error whose motion is
  commanded: M·a + D·v = error_scale·(P·e + Dₑ·ė). Here v is the measured twist (so the
  virtual body is the robot's tool and cannot drift from it).
* Impedance (the same with a virtual spring): the net force is P·(e - K·Δx), Δx the
  displacement from the pose at engagement (the surface as first touched: the nominal part)
  along its normal and the rotation about its x, y; the reference force is the force offset
  the spring is pre-loaded with. At rest on a surface displaced by Δ its force error is K·Δ.

Design rule (`design_pi_gains`, `design_admittance_gains`): every law gets the force
bandwidth the paper's Level 1 has, the fastest pole ω = 1/Kc,i that Section 6's 3rd step
(a) allows below f_SM (6.67 rad/s for Kc = 0.15 s), as a critically damped double pole of
its linear closed loop on a contact of stiffness k (the press test's estimate):

    PI:         s² + k·Kp·s + k·Ki = (s + ω)²  →  Kp = 2ω/k,  Ki = ω²/k;
    admittance: M·s² + D·s + P·(k + K) = M·(s + ω)²  →  D = 2Mω,  P = Mω²/(k + K).

The same pole budget, the same rule of Section 6 and the same stiffness knowledge for every
law: what differs is only the law. Critical damping because a force overshoot on a part is
a defect (and the sliding surface itself does not overshoot).
"""

import math

import numpy as np

from drake_polish.errors import require

# The contact the baselines' gains are designed for: a press test on the nominal station
# (drake_polish.station.tool_stiffness_report: joint servo, hydroelastic face and table
# support in series) gives 4.5e3 N/m along the tool axis and 6.9 N·m/rad about x and y.
NOMINAL_CONTACT_STIFFNESS = (4.5e3, 6.9, 6.9)


def approach_acceleration(twist, approach_speed: float, approach_gain: float) -> np.ndarray:
    """Before engagement: descend along the tool axis at approach_speed, hold orientation.

    a = [k·(v_app - v_z), -k·ω_x, -k·ω_y] with (v_z, ω_x, ω_y) = Jn[z, ωx, ωy]·q̇ measured
    and k = approach_gain (1/s).
    """
    k = approach_gain
    return np.array([k * (approach_speed - twist[0]), -k * twist[1], -k * twist[2]])


def aligned(wrench, torque_tolerance: float) -> bool:
    """Whether the face sits flat: both tilting torques within torque_tolerance (N·m); an
    alignment tolerance of 0 turns the alignment off (always aligned)."""
    return torque_tolerance <= 0 or max(abs(wrench[3]), abs(wrench[4])) <= torque_tolerance


def align_acceleration(twist, wrench, fz_touch: float, minus_s: float, force_gain: float,
                       tilt_gain: float, max_speed: float, max_rate: float,
                       approach_gain: float) -> np.ndarray:
    """While the face is not flat on the surface: press lightly and turn the face onto it.

    A velocity servo, damped like the approach (a = k·(v_des - v)), toward
        v_z,des = clip(g_F·e, ±max_speed),  e = -s·(Fz - Fz,touch): the light press,
        ω_des = clip(g_p·(-s)·[Fα, Fβ]/|Fz|, ±max_rate): turn toward the torque,
    (-s: the sliding mode's own sign, which drives each torque to zero). The torque divided
    by the normal force is the centre of pressure's offset from the TCP (m): on an edge it is
    half the face whatever the press, so the face turns at a rate that does not depend on
    the force, and it goes to zero as the face comes flat. The press is held light so that
    the torque on an edge stays within the sensor's range.

    Args:
        twist: (v_z, ω_x, ω_y) measured, tool frame. wrench: the reading (6).
        fz_touch: the light press (N, sensor convention). minus_s: -constraint_gradient_sign.
        force_gain: g_F, (m/s)/N. tilt_gain: g_p, (rad/s)/m of centre-of-pressure offset.
        max_speed (m/s), max_rate (rad/s): the bounds. approach_gain: k (1/s).
    """
    e = minus_s * (wrench[2] - fz_touch)
    v_des = min(max(force_gain * e, -max_speed), max_speed)
    fz = max(abs(wrench[2]), 1e-3 * abs(fz_touch) + 1e-9)
    w_des = [min(max(tilt_gain * minus_s * wrench[i] / fz, -max_rate), max_rate)
             for i in (3, 4)]
    k = approach_gain
    return np.array([k * (v_des - twist[0]), k * (w_des[0] - twist[1]),
                     k * (w_des[1] - twist[2])])


def press_reached(fz: float, fz_ref: float, engage_fraction: float) -> bool:
    """Whether Fz presses with engage_fraction·|Fz,ref| in the reference's direction (a press,
    not a pull of the same size): Level 1 engages then, and stays engaged."""
    return bool(fz * np.sign(fz_ref) >= engage_fraction * abs(fz_ref))


def design_pi_gains(kc, stiffness):
    """(Kp, Ki) of the PI law for the double pole ω = 1/Kc on a contact of `stiffness`.

    Args:
        kc: K_c,i (s), three values (z, α, β).
        stiffness: the contact's stiffness estimate k_i: N/m along z, N·m/rad about x, y.

    Returns:
        Kp ((m/s)/N, (rad/s)/(N·m)) and Ki ((m/s²)/N, (rad/s²)/(N·m)), three values each.
    """
    omega, k = _omega_and_stiffness(kc, stiffness)
    return 2.0 * omega / k, omega ** 2 / k


def design_admittance_gains(kc, stiffness, mass, stiffness_fraction: float = 0.0):
    """(P, D, K) of the admittance (K = 0) or impedance law for the double pole ω = 1/Kc.

    Args:
        kc: K_c,i (s), three values.
        stiffness: the contact's stiffness estimate k_i (N/m; N·m/rad).
        mass: the virtual mass M_i (kg; kg·m²).
        stiffness_fraction: κ ≥ 0, the virtual spring K = κ·k (0: admittance).

    Returns:
        P (-), D (N·s/m; N·m·s/rad) and K (N/m; N·m/rad), three values each.
    """
    omega, k = _omega_and_stiffness(kc, stiffness)
    mass = _three_positive(mass, "mass")
    if not stiffness_fraction >= 0:
        raise ValueError(f"stiffness_fraction must be >= 0, got {stiffness_fraction}")
    K = stiffness_fraction * k
    return mass * omega ** 2 / (k + K), 2.0 * mass * omega, K


def pi_closed_loop_poles(kp, ki, stiffness) -> np.ndarray:
    """Poles (rad/s; 3x2, one row per constraint) of the PI law's linear loop on a contact
    of `stiffness` (continuous time; no sampling, filter or servo lag):
    s² + k·Kp·s + k·Ki (ė = -k·v on a surface at rest)."""
    k = _three_positive(stiffness, "stiffness")
    return np.array([np.roots([1.0, k[i] * kp[i], k[i] * ki[i]]) for i in range(3)])


def admittance_closed_loop_poles(mass, damping, p, d, virtual_stiffness, error_scale,
                                 stiffness) -> np.ndarray:
    """Poles (rad/s; 3x2) of the admittance/impedance loop on a contact of `stiffness`:
    M·s² + (D + error_scale·Dₑ·k)·s + error_scale·P·(k + K)."""
    k = _three_positive(stiffness, "stiffness")
    return np.array([np.roots([mass[i], damping[i] + error_scale * d[i] * k[i],
                               error_scale * p[i] * (k[i] + virtual_stiffness[i])])
                     for i in range(3)])


def pi_acceleration(push, push_rate, ki, kp, twist, max_speed) -> np.ndarray:
    """The PI law in velocity form, a = Ki·e + Kp·ė, with conditional-integration anti-windup.

    Args:
        push: e = -s·σ (N; N·m), three values.
        push_rate: ė (filtered), per second.
        ki, kp: the gains (see design_pi_gains).
        twist: measured (v_z, ω_x, ω_y) (m/s, rad/s).
        max_speed: |v_i| at which the law stops accelerating further away from rest (m/s,
            rad/s): a contact lost does not wind the command up to the arm's limits.

    Returns:
        a (m/s², rad/s²), three values.
    """
    a = ki * push + kp * push_rate
    saturated = (np.abs(twist) >= max_speed) & (a * twist > 0)
    return np.where(saturated, 0.0, a)


def admittance_acceleration(push, push_rate, displacement, twist, mass, damping, p, d,
                            stiffness, error_scale: float) -> np.ndarray:
    """a = (error_scale·(P·(e - K·Δx) + Dₑ·ė) - D·v) / M: a virtual mass-damper(-spring).

    Args:
        push, push_rate: e = -s·σ and its rate (see pi_acceleration).
        displacement: Δx along the rows since engagement (m, rad); unused when K = 0.
        twist: measured (v_z, ω_x, ω_y), the motion of the virtual body (m/s, rad/s).
        mass, damping, p, d, stiffness: M, D, P, Dₑ (s), K, three values each.
        error_scale: the common scale of the PD on the error (FZI's solver/error_scale).
    """
    force = error_scale * (p * (push - stiffness * displacement) + d * push_rate)
    return (force - damping * twist) / mass


def rotation_step(R, omega, dt: float) -> np.ndarray:
    """R·exp([ω]×·dt): a rotation advanced by the body-frame angular velocity ω for dt."""
    theta = np.asarray(omega, dtype=float) * dt
    angle = float(np.linalg.norm(theta))
    if angle < 1e-12:
        return np.asarray(R, dtype=float).copy()
    k = theta / angle
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return R @ (np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K))


def rotation_vector(R) -> np.ndarray:
    """θ·k of a rotation matrix (angle θ in [0, π) about the unit axis k)."""
    R = np.asarray(R, dtype=float)
    vee = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    s = float(np.linalg.norm(vee))
    c = 0.5 * (np.trace(R) - 1.0)
    angle = math.atan2(s, c)
    return vee * (angle / s) if s > 1e-12 else vee


def baseline_design_table(kc, stiffness=NOMINAL_CONTACT_STIFFNESS, mass=(1.0, 1.0, 1.0),
                          impedance_fraction: float = 0.1) -> str:
    """The baselines' gains by the design rule, as `drake-polish design` prints them."""
    kc = _three_positive(kc, "kc")
    k = _three_positive(stiffness, "stiffness")
    kp, ki = design_pi_gains(kc, k)
    p_a, d_a, _ = design_admittance_gains(kc, k, mass)
    p_i, d_i, K_i = design_admittance_gains(kc, k, mass, impedance_fraction)
    rows = [("law", "gain", "z", "alpha", "beta", "unit (z; alpha, beta)"),
            ("pi", "Kp", *_e(kp), "(m/s)/N; (rad/s)/(N m)"),
            ("pi", "Ki", *_e(ki), "(m/s^2)/N; (rad/s^2)/(N m)"),
            ("admittance", "M", *_e(mass), "kg; kg m^2"),
            ("admittance", "D", *_e(d_a), "N s/m; N m s/rad"),
            ("admittance", "P", *_e(p_a), "-"),
            ("impedance", "K", *_e(K_i), f"N/m; N m/rad (= {impedance_fraction:g} k)"),
            ("impedance", "D", *_e(d_i), "N s/m; N m s/rad"),
            ("impedance", "P", *_e(p_i), "-")]
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["Baselines (controller.force_law: pi, admittance, impedance) by the design rule:",
             f"a critically damped double pole at 1/Kc = {1 / kc[0]:.4g} rad/s (z), "
             f"{1 / kc[1]:.4g}, {1 / kc[2]:.4g} (alpha, beta),",
             f"on a contact of k = {k[0]:.4g} N/m, {k[1]:.4g}, {k[2]:.4g} N m/rad "
             f"(the nominal station's unless --contact-stiffness)."]
    lines += ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
    return "\n".join(lines) + "\n"


def _e(values):
    return [f"{v:.4g}" for v in values]


def _omega_and_stiffness(kc, stiffness):
    kc = _three_positive(kc, "kc")
    return 1.0 / kc, _three_positive(stiffness, "stiffness")


def _three_positive(values, name) -> np.ndarray:
    values = np.asarray(values, dtype=float)
    if values.ndim == 0:
        values = np.full(3, float(values))
    if values.shape != (3,) or not np.all(np.isfinite(values)) or np.any(values <= 0):
        raise ValueError(f"{name} needs three positive finite values, got "
                         f"{[float(v) for v in np.ravel(values)]}")
    return values


def check_three_positive(name, values):
    """ConfigError (key `name`) unless `values` are three positive finite numbers (z, α, β)."""
    values = list(values)
    require(len(values) == 3 and all(v > 0 and np.isfinite(v) for v in values), name, values,
            "needs three positive values (z, alpha, beta)")
