"""The corner-held sheet's driving-point model: its unloaded height and local stiffness.

A sheet held at one corner, lifted by H, leaves the table along a line perpendicular to the
diagonal through the held corner, at distance free_span D from it. With ξ the distance from
that line toward the corner, the unloaded height is h = H·ξ/D, and a point load at
0 < ξ < D meets the bending of a beam of span D (simply supported by the table line and the
hand):

    1/k_hanging(ξ) = ξ²(D-ξ)²/(3·EI·D) + (ξ/D)²/k_hand + (1-ξ/D)²/k_table.
"""

from drake_polish.systems.plate_support.config import PlateSupportConfig


def hanging_sheet(xi, lift, config: PlateSupportConfig, scale: float):
    """(h, dh/dξ, k_hanging) of the corner-held sheet at ξ; k_hanging = 0 off the free span."""
    D = config.free_span
    if lift <= 0 or xi <= 0:
        return 0.0, 0.0, 0.0
    x = min(xi, D)
    compliance = (x * x * (D - x) ** 2 / (3.0 * config.sheet_bending_stiffness * D)
                  + (x / D) ** 2 / config.hand_stiffness
                  + (1.0 - x / D) ** 2 / config.table_stiffness) / scale
    return lift * x / D, (lift / D if xi < D else 0.0), 1.0 / compliance
