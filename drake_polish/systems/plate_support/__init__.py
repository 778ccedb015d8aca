"""PlateSupport: what holds the plate — the table, a hand at one corner — as a force system.

The plate is a rigid free body in the MultibodyPlant; it carries the contact geometry and
the inertia of the sheet. What the tool feels of the sheet's flexibility comes from this
system: a reduced ("driving-point") model of a flexible sheet. At every plant step it finds
the point s of the sheet under the tool centre point and holds the plate there with:

* a normal spring-damper pulling point s to its unloaded height h(s), with the local
  stiffness k(s) a point load meets there;
* a rotational spring-damper pulling the plate normal at s toward the unloaded sheet's
  normal there, with stiffness k(s)·ℓ² (ℓ = rotational_length);
* in-plane springs holding the plate origin and yaw to the support frame (fixturing or
  friction with the table), and the plate's weight carried at its centre of mass.

The unloaded sheet, and so h(s) and k(s):

* Resting on the table: flat, k(s) = table_stiffness everywhere.
* Held at one corner, lifted by H (keyframe `lift`): the sheet leaves the table along a line
  perpendicular to the diagonal through the held corner, at distance free_span D from it
  (3 mm polycarbonate is stiff enough to lift nearly straight: its heavy-elastica lift-off
  length exceeds the 0.57 m diagonal). With ξ the distance from that line toward the
  corner, the unloaded height is h = H·ξ/D (rounded across the line into the parabola
  tangent to the table over L = (8·EI/k_table)^(1/3), 0.118 m: the length a load spreads
  along a sheet on the compliant mount), and a point load at 0 < ξ < D meets the bending
  of a beam of span D (simply supported by the table line and the hand):

      1/k_hanging(ξ) = ξ²(D-ξ)²/(3·EI·D) + (ξ/D)²/k_hand + (1-ξ/D)²/k_table,

  until pushed down through the gap h onto the table, whose mount takes the further press:
  f(u) = k_hanging·min(u, h) + k_table·max(0, u - h) (the corner rounded over 1 mm), so
  that f and k are continuous in the tool's point, the deflection and the lift (see
  sheet). This is where the compliance gradient comes from: a tool circling on a sheet
  held at one corner meets soft bending on the lifted side and the table's stiffness where
  it pushes the sheet down onto it.

A curved part (drake_polish.part) lies on a fixture of its own shape: s is the point of its
curved surface under the tool, held to where it rests with k(s) = table_stiffness; such a
part is never lifted at a corner.

Keyframes (piecewise linear in time) move and tilt the support frame, scale every stiffness,
and lift the held corner: a scenario changes what the tool feels only through the support,
never by touching a sensor reading.

Input ports: body_poses (the plant's), plate_state (the plate's 13 positions and velocities),
    and with a drifting hand hand_random (the drift's draws, from a RandomSource).
Output ports: spatial_forces (to the plant's applied_spatial_force input),
    generalized_forces (the same, to the plant's applied_generalized_force input), support_state
    (SupportState): x y z of the support frame origin (m, world), roll pitch yaw of the
    support frame (rad, Drake's RollPitchYaw), k(s) at the tool (N/m), lift H (m), the
    deflection u (m), the sheet point s_x, s_y under the tool (m, plate frame).

Modules: config (the four configs), hand (the held corner's motion), schedule (the
keyframes and the support frame they place), sheet (the corner-held sheet's height,
stiffness and force), system (the LeafSystem).
"""

from drake_polish.systems.plate_support.config import (HandMotionConfig, PlateSupportConfig,
                                                       PushConfig, SupportKeyframe)
from drake_polish.systems.plate_support.hand import HandMotion, hand_draw_count
from drake_polish.systems.plate_support.schedule import (interpolate_keyframes, keyframe_table,
                                                         support_in_rest)
from drake_polish.systems.plate_support.sheet import hanging_sheet
from drake_polish.systems.plate_support.system import (SUPPORT_STATE_SIZE, PlateSupport,
                                                       SupportState)

__all__ = ["HandMotion", "HandMotionConfig", "PlateSupport", "PlateSupportConfig", "PushConfig",
           "SUPPORT_STATE_SIZE", "SupportKeyframe", "SupportState", "hand_draw_count",
           "hanging_sheet", "interpolate_keyframes", "keyframe_table", "support_in_rest"]
