"""The tool's pad: the face rigid (the paper's aluminium block, the default) or a compliant pad.

The paper's tool is a rigid 43 × 43 × 10 mm block (models/end_effector/polishing_tool.sdf):
against a part that is not flat on the scale of the face (a panel's waves a millimetre deep
under a 43 mm face), it bears on the crests and leaves the troughs untouched, whatever the
press. A polishing pad is soft (a foam or felt backing under the abrasive) and follows such
a surface. `station.tool.pad_modulus` makes the block's collision geometry a compliant
hydroelastic body of that modulus (Drake's hydroelastic contact between two compliant
bodies: the contact surface lies where their pressure fields are equal), so that the pad
and the part share the deformation.

What the modulus means: Drake's pressure field in a compliant box rises from 0 at its
surface to the modulus at its innermost points, here 5 mm inside the 10 mm block, so a
press p (Pa) sinks the pad about 5 mm · p / E into itself: at 15 N on the 43 mm face (8.1
kPa), 1.0 mm at E = 40 kPa (a pad of the part's 270 kPa would sink 0.15 mm; the part
itself, its compliant box 20 mm deep, about 0.3 mm: models/scene/plate.sdf). It is a
stand-in for a pad's compliance, not a foam's material constant.

The field is E · min(depth, distance to a side) / 5 mm: it falls to 0 at the block's sides
as well, so the pad's rim gives over about its sink, and parallel passes must overlap by
about that much (the footprint `drake-polish tif` measures). The rim also carries less: sunk
δ, the pad carries pad_press(E, δ) = E/h · (L²δ − 2Lδ² + 4δ³/3) on the face of side L, at
most 0.785 · E · L² when sunk through to its middle (δ = h). drake_polish.scenario.polishing
refuses a press above that, and warns where the pad sinks most of the way.

Drake builds a compliant box's mesh from the box alone (its pressure field exact), so there
is no resolution to set.
"""

import dataclasses
import math
from typing import Optional

from pydrake.geometry import (AddCompliantHydroelasticProperties, AddContactMaterial,
                              ProximityProperties, RoleAssign)

from drake_polish.cell import TOOL_FACE_SIDE
from drake_polish.errors import require

PAD_HALF_DEPTH = 0.005  # m: the 10 mm block's innermost points, where the field reaches E
# Drake's compliant box ignores a resolution hint; one is required all the same.
_RESOLUTION_HINT = 0.005


@dataclasses.dataclass
class ToolConfig:
    """The tool's contact (a scenario's `station.tool:`).

    Attributes:
        pad_modulus (Pa): the pad's hydroelastic modulus; None: the rigid face (the paper's
            tool). A soft polishing pad: tens of kPa (40 kPa sinks about 1 mm at 15 N;
            docs/parts.md, "A compliant pad").
        pad_dissipation (s/m): the pad's Hunt-Crossley dissipation (the part's is 20).
    """
    pad_modulus: Optional[float] = None
    pad_dissipation: float = 20.0

    def validate(self):
        if self.pad_modulus is not None:
            require(not isinstance(self.pad_modulus, bool)
                    and 0 < self.pad_modulus < math.inf, "pad_modulus", self.pad_modulus,
                    "must be a finite number > 0 Pa (or null: the rigid face)")
        require(not isinstance(self.pad_dissipation, bool)
                and 0 <= self.pad_dissipation < math.inf, "pad_dissipation",
                self.pad_dissipation, "must be a finite number >= 0 s/m")
        return self


def pad_press(modulus: float, sink: float, side: float = TOOL_FACE_SIDE) -> float:
    """The press (N) a pad of `modulus` (Pa) carries sunk `sink` (m, at most its half depth)
    flat into a rigid part: Drake's field E · min(depth, distance to a side) / h integrated
    over the square face of `side` (m)."""
    h, d = PAD_HALF_DEPTH, min(max(sink, 0.0), PAD_HALF_DEPTH)
    return modulus / h * (side ** 2 * d - 2.0 * side * d ** 2 + 4.0 * d ** 3 / 3.0)


def pad_sink(modulus: float, press: float, side: float = TOOL_FACE_SIDE) -> float:
    """The sink (m) at which a pad carries `press` (N) flat (pad_press inverted); inf where
    it cannot, sunk through to its middle."""
    if press >= pad_press(modulus, PAD_HALF_DEPTH, side):
        return math.inf
    lo, hi = 0.0, PAD_HALF_DEPTH
    for _ in range(60):  # bisection: pad_press rises with the sink
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if pad_press(modulus, mid, side) < press else (lo, mid)
    return 0.5 * (lo + hi)


def apply_tool_pad(plant, scene_graph, tool_body, config: ToolConfig) -> None:
    """Makes the tool's collision geometry a compliant pad (config.pad_modulus), in place of
    the rigid face its model declares; without a modulus, leaves it as it is. Before the
    diagram's context is made."""
    if config.pad_modulus is None:
        return
    inspector = scene_graph.model_inspector()
    for geometry in plant.GetCollisionGeometriesForBody(tool_body):
        # The model's friction kept (the same abrasive on the pad).
        friction = inspector.GetProximityProperties(geometry).GetProperty(
            "material", "coulomb_friction")
        properties = ProximityProperties()
        AddContactMaterial(dissipation=config.pad_dissipation, friction=friction,
                           properties=properties)
        AddCompliantHydroelasticProperties(resolution_hint=_RESOLUTION_HINT,
                                           hydroelastic_modulus=config.pad_modulus,
                                           properties=properties)
        scene_graph.AssignRole(plant.get_source_id(), geometry, properties, RoleAssign.kReplace)
