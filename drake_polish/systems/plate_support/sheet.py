"""The corner-held sheet's driving-point model: its unloaded height, stiffness and force.

A sheet held at one corner, lifted by H, leaves the table along a line perpendicular to the
diagonal through the held corner, at distance free_span D from it. With ξ the distance from
that line toward the corner, a point load at 0 < ξ < D meets the bending of a beam of span
D (simply supported by the table line and the hand):

    1/k_hanging(ξ) = ξ²(D-ξ)²/(3·EI·D) + (ξ/D)²/k_hand + (1-ξ/D)²/k_table.

The unloaded height is h = H·ξ/D, except across the lift-off line: a sheet on a compliant
mount does not leave it at a kink but tangentially, over the length a load spreads along a
beam on an elastic foundation. The mount's driving-point stiffness k_table = 8·EI·λ³ (an
infinite beam on a Winkler foundation) gives that length, L = 1/λ = (8·EI/k_table)^(1/3)
(0.118 m for the defaults); h is the parabola tangent to the table and to the straight
sheet over |ξ| < L/2, so h and its slope are continuous and h = H·ξ/D beyond.

Pushed down by u at ξ, the sheet meets k_hanging until it has closed the gap h to the table;
beyond that it lies on the mount under the tool and the further press meets the mount:

    f(u) = k_hanging·min(u, h) + k_table·max(0, u - h)

(not k_hanging in parallel with the table: the (1-ξ/D)²/k_table share of k_hanging is that
same mount, so at the lift-off line, or as H → 0, the parallel sum counted the table twice,
and the stiffness doubled across the line). The corner of min/max is rounded over a landing
of LANDING of deflection, so that k (and the damping and tilt stiffness made from it) are
continuous too.
"""

from drake_polish.systems.plate_support.config import PlateSupportConfig

# m: the deflection over which the sheet lands on the mount. It lands under the tool's
# 43 mm face, not at a point (sloped 1:5, 0.1 m over 0.5 m, the sheet closes its gap
# across the face over 8 mm of press); 1 mm, less than that, only rounds the corner.
LANDING = 1.0e-3


def liftoff_length(config: PlateSupportConfig) -> float:
    """L (m) = (8·EI/k_table)^(1/3): over it the sheet leaves the mount (scale-free: every
    stiffness scales alike)."""
    return (8.0 * config.sheet_bending_stiffness / config.table_stiffness) ** (1.0 / 3.0)


def hanging_sheet(xi, lift, config: PlateSupportConfig, scale: float):
    """(h, dh/dξ, k_hanging) of the corner-held sheet at ξ; k_hanging = 0 where the unloaded
    sheet lies on the table (ξ <= -L/2, or no lift)."""
    if lift <= 0:
        return 0.0, 0.0, 0.0
    D = config.free_span
    half = 0.5 * liftoff_length(config)
    if xi <= -half:
        return 0.0, 0.0, 0.0
    if xi < half:  # the parabola tangent to the table at -L/2 and to h = H·ξ/D at L/2
        h = lift * (xi + half) ** 2 / (4.0 * half * D)
        slope = lift * (xi + half) / (2.0 * half * D)
    else:  # beyond the hand (ξ > D) the overhang goes on straight
        h, slope = lift * xi / D, lift / D
    x = min(max(xi, 0.0), D)  # the beam's stiffness at the nearer of its supports
    compliance = (x * x * (D - x) ** 2 / (3.0 * config.sheet_bending_stiffness * D)
                  + (x / D) ** 2 / config.hand_stiffness
                  + (1.0 - x / D) ** 2 / config.table_stiffness) / scale
    return h, slope, 1.0 / compliance


def sheet_force(u, h, k_hanging, k_table):
    """(f, df/du): the hanging sheet pushed down by u (m) onto the table the gap h below it;
    f = k_hanging·u + (k_table - k_hanging)·ramp(u - h), ramp = max(0, ·) rounded over
    LANDING."""
    e = u - h
    if e <= -0.5 * LANDING:
        ramp, dramp = 0.0, 0.0
    elif e >= 0.5 * LANDING:
        ramp, dramp = e, 1.0
    else:
        a = e + 0.5 * LANDING
        ramp, dramp = a * a / (2.0 * LANDING), a / LANDING
    dk = k_table - k_hanging
    return k_hanging * u + dk * ramp, k_hanging + dk * dramp
