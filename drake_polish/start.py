"""Where the tool starts relative to the part: the start check, and a start computed by IK.

A run starts off contact, the approach lowering the tool along its axis. Two starts cannot
work and are refused before anything is built: a tool that already intersects the part
(the run would start pressed far beyond any limit) and one so far above it that the
approach would take longer than `station.start.max_clearance` allows. And a user who moves
or tilts the part need not find joint angles: `station.start.clearance` computes q_initial
(InverseKinematics from the given q_initial) that places the tool that far above the part's
surface point below it, perpendicular to the surface.

Frames: W the work cell's world, B the arm's base (the arm plant's world), S the part's
frame at t = 0 (the unloaded plate's top face, or a curved part's apex: z up out of the
surface), T the TCP (z out of the tool's face, into the part). On a curved part
(drake_polish.part.Surface) heights and the tilt are taken along the surface's own normal.
"""

import dataclasses
import functools
from typing import List, Optional, Tuple

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.solvers import Solve

from drake_polish.cell import (PLATE_THICKNESS, TCP_FRAME, TOOL_FACE_SIDE, MakeArmPlant,
                               part_rest_in_base)
from drake_polish.errors import StartError, require
from drake_polish.systems.plate_support import PlateSupportConfig, support_in_rest


@dataclasses.dataclass
class StartConfig:
    """How the run starts (station.start; checked before every run).

    Attributes:
        clearance (m): if set, q_initial is computed: the tool perpendicular to the part's
            surface at t = 0, this far above the surface point below the TCP at the given
            q_initial (Drake's InverseKinematics, the solution closest to q_initial). None:
            q_initial as given.
        max_clearance (m): the start check refuses a tool whose face starts farther than
            this above the part: at the approach's 5 mm/s, 0.05 m takes 10 s.
    """
    clearance: Optional[float] = None
    max_clearance: float = 0.05

    def validate(self):
        require(self.max_clearance > 0, "max_clearance", self.max_clearance, "must be > 0 m")
        if self.clearance is not None:
            require(0 < self.clearance <= self.max_clearance, "clearance", self.clearance,
                    f"must lie in (0, max_clearance = {self.max_clearance:g}] m")
        return self


@dataclasses.dataclass
class StartGeometry:
    """The tool against the part's surface at t = 0 (lengths in m, along the surface normal).

    Attributes:
        lowest: height of the face's lowest corner above the surface (< 0: inside the part).
        tcp: height of the TCP above the surface.
        s_xy: the TCP's in-plane coordinates in the surface frame (m).
        tilt_deg: angle between the tool's axis and the surface's inward normal (degrees).
        over_part: whether the TCP lies over the part (within its half size).
    """
    lowest: float
    tcp: float
    s_xy: Tuple[float, float]
    tilt_deg: float
    over_part: bool


@functools.lru_cache(maxsize=1)
def _arm():
    plant = MakeArmPlant()
    return plant, plant.GetFrameByName(TCP_FRAME)


def surface_at_start(support: PlateSupportConfig,
                     height: float = PLATE_THICKNESS) -> Optional[RigidTransform]:
    """X_BS at t = 0 (the part frame, `height` above the table at rest), or None when the
    part does not lie flat then (a corner lifted: the surface under the tool is the hanging
    sheet, which this check does not model)."""
    first = support.first_keyframe()
    if first.lift > 0:
        return None
    return part_rest_in_base(height) @ support_in_rest(first.offset, np.radians(first.rpy_deg),
                                               support.pivot)


def tcp_pose(q) -> RigidTransform:
    """X_BT at joint angles q."""
    plant, tcp = _arm()
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, np.asarray(q, dtype=float))
    return tcp.CalcPoseInWorld(context)


def start_geometry(q, support: PlateSupportConfig, surface=None,
                   height: float = PLATE_THICKNESS) -> Optional[StartGeometry]:
    """The tool at joint angles q against the part's surface at t = 0 (None: not flat).
    surface: a curved part's (drake_polish.part.Surface; None: the flat plate), its frame
    `height` above the table at rest."""
    X_BS = surface_at_start(support, height)
    if X_BS is None:
        return None
    X_BT = tcp_pose(q)
    R_BS = X_BS.rotation().matrix()
    z_S, p_S = R_BS[:, 2], X_BS.translation()
    half = TOOL_FACE_SIDE / 2
    corners = [X_BT @ np.array([x, y, 0.0]) for x in (-half, half) for y in (-half, half)]
    p_ST = R_BS.T @ (X_BT.translation() - p_S)
    axis = X_BT.rotation().matrix()[:, 2]
    if surface is None:
        heights = [float(z_S @ (c - p_S)) for c in corners]
        tcp_height = float(p_ST[2])
    else:
        heights = [surface.height_above(R_BS.T @ (c - p_S))[0] for c in corners]
        tcp_height, n_S = surface.height_above(p_ST)
        z_S = R_BS @ np.array(n_S)
    tilt = float(np.degrees(np.arccos(np.clip(-axis @ z_S, -1.0, 1.0))))
    return StartGeometry(lowest=min(heights), tcp=tcp_height,
                         s_xy=(float(p_ST[0]), float(p_ST[1])), tilt_deg=tilt,
                         over_part=bool(max(abs(p_ST[0]), abs(p_ST[1])) <= support.half_size))


def _culprit(q, support: PlateSupportConfig, computed: bool):
    """The key a user most likely has to change (relative to the station's config): the
    part's first keyframe if it moves or tilts the part, else the joint angles (or the
    computed start)."""
    first = support.first_keyframe()
    if any(first.offset) or any(first.rpy_deg):
        index = support.keyframes.index(first)
        return (f"plate_support.keyframes[{index}]",
                {"offset": list(first.offset), "rpy_deg": list(first.rpy_deg)})
    return ("start.clearance", None) if computed else ("q_initial", list(q))


def check_start(q, support: PlateSupportConfig, start: StartConfig, approach_speed: float,
                computed: bool = False, surface=None,
                height: float = PLATE_THICKNESS) -> Optional[StartGeometry]:
    """Raises StartError for a start that cannot work; returns the geometry (None: the part
    does not lie flat at t = 0, nothing checked). surface, height: as start_geometry's."""
    geometry = start_geometry(q, support, surface, height)
    if geometry is None:
        return None
    key, value = _culprit(q, support, computed)
    if not geometry.over_part:
        raise StartError(
            f"puts the tool beside the part at the start: the TCP is at ({geometry.s_xy[0]:.3f}, "
            f"{geometry.s_xy[1]:.3f}) m in the part's frame, beyond its half size "
            f"{support.half_size:g} m", key=key, value=value)
    if geometry.lowest < 0:
        where = "above" if geometry.tcp >= 0 else "below"
        raise StartError(
            f"puts the tool {-geometry.lowest * 1e3:.1f} mm into the part at the start (the "
            f"lowest corner of its face below the surface; the TCP {abs(geometry.tcp) * 1e3:.1f}"
            f" mm {where} it, tilted {geometry.tilt_deg:.1f} deg): move the part down or the "
            f"tool up, or set station.start.clearance", key=key, value=value)
    if geometry.lowest > start.max_clearance:
        seconds = (f", {geometry.lowest / approach_speed:.0f} s at the approach's "
                   f"{approach_speed * 1e3:g} mm/s" if approach_speed > 0 else "")
        raise StartError(
            f"starts the tool {geometry.lowest * 1e3:.1f} mm above the part{seconds}: more "
            f"than station.start.max_clearance = {start.max_clearance * 1e3:g} mm; lower the "
            f"tool or set station.start.clearance", key=key, value=value)
    return geometry


def surface_point_below(X_BS: RigidTransform, p_B, surface=None):
    """(foot, normal) in the base frame: the part's surface point below p_B along the
    part's z and the surface's outward normal there."""
    R_BS = X_BS.rotation().matrix()
    z_S, p_S = R_BS[:, 2], X_BS.translation()
    p_B = np.asarray(p_B, dtype=float)
    if surface is None:
        return p_B - z_S * float(z_S @ (p_B - p_S)), z_S
    p = R_BS.T @ (p_B - p_S)
    x, y = surface.clamp(p[0], p[1])
    return (p_S + R_BS @ np.array([p[0], p[1], surface.height(x, y)]),
            R_BS @ np.array(surface.normal(x, y)))


@functools.lru_cache(maxsize=64)
def _solve_start(q0: Tuple[float, ...], X_BS_matrix: Tuple[float, ...], clearance: float,
                 surface=None):
    plant, tcp = _arm()
    X_BS = RigidTransform(np.array(X_BS_matrix).reshape(4, 4))
    # The surface point below the TCP, and the normal the tool is to stand on there.
    foot, z_S = surface_point_below(X_BS, tcp_pose(q0).translation(), surface)
    q = solve_tool_pose(q0, foot + clearance * z_S, -z_S)
    return None if q is None else tuple(q)


def solve_tool_pose(q_guess, p_BT, z_B, x_B=None) -> Optional[List[float]]:
    """Joint angles (within the joint limits) that put the TCP at p_BT with the tool's axis
    along z_B (base frame), and with x_B its x axis too (the tool's turn about its axis;
    None: free), the solution closest to q_guess (InverseKinematics); None if there is
    none."""
    plant, tcp = _arm()
    target = np.asarray(p_BT, dtype=float)
    ik = InverseKinematics(plant)
    q = ik.q()
    ik.AddPositionConstraint(tcp, np.zeros(3), plant.world_frame(), target - 1e-6,
                             target + 1e-6)
    z = np.asarray(z_B, dtype=float)
    if x_B is None:
        ik.AddAngleBetweenVectorsConstraint(plant.world_frame(), z, tcp,
                                            np.array([0.0, 0.0, 1.0]), 0.0, 1e-6)
    else:
        z = z / np.linalg.norm(z)
        x = np.asarray(x_B, dtype=float) - z * float(z @ np.asarray(x_B, dtype=float))
        x = x / np.linalg.norm(x)
        R_BT = RotationMatrix(np.column_stack([x, np.cross(z, x), z]))
        ik.AddOrientationConstraint(plant.world_frame(), R_BT, tcp, RotationMatrix(), 1e-6)
    prog = ik.get_mutable_prog()
    q_start = np.asarray(q_guess, dtype=float)
    prog.AddQuadraticErrorCost(np.eye(len(q_start)), q_start, q)
    prog.SetInitialGuess(q, q_start)
    result = Solve(prog)
    if not result.is_success():
        return None
    return [float(x) for x in result.GetSolution(q)]


def _start_surface(support: PlateSupportConfig, height: float, clearance: float):
    """surface_at_start's frame, or a StartError where a lifted corner leaves none."""
    X_BS = surface_at_start(support, height)
    if X_BS is None:
        raise StartError("cannot place the tool above a part whose corner is lifted at the "
                         "start (the first keyframe's lift > 0)", key="start.clearance",
                         value=clearance)
    return X_BS


def solve_start(q0, support: PlateSupportConfig, clearance: float, surface=None,
                height: float = PLATE_THICKNESS) -> List[float]:
    """q_initial with the tool `clearance` above the surface point below it at q0,
    perpendicular to the surface (InverseKinematics, the solution closest to q0).
    surface, height: as start_geometry's."""
    X_BS = _start_surface(support, height, clearance)
    q = _solve_start(tuple(float(x) for x in q0),
                     tuple(X_BS.GetAsMatrix4().ravel().tolist()), float(clearance), surface)
    if q is None:
        raise StartError(f"found no joint angles that place the tool {clearance * 1e3:g} mm "
                         f"above the part, perpendicular to it, from station.q_initial",
                         key="start.clearance", value=clearance)
    return list(q)


@functools.lru_cache(maxsize=64)
def _solve_start_at(q0: Tuple[float, ...], X_BS_matrix: Tuple[float, ...], clearance: float,
                    xy: Tuple[float, float], surface=None):
    X_BS = RigidTransform(np.array(X_BS_matrix).reshape(4, 4))
    R_BS, p_S = X_BS.rotation().matrix(), X_BS.translation()
    x, y = xy if surface is None else surface.clamp(*xy)
    z = 0.0 if surface is None else surface.height(x, y)
    n_S = np.array([0.0, 0.0, 1.0]) if surface is None else np.array(surface.normal(x, y))
    foot, n_B = p_S + R_BS @ np.array([x, y, z]), R_BS @ n_S
    # The tool's turn about its axis kept as at q0: the face the path was planned for.
    x_B = tcp_pose(q0).rotation().matrix()[:, 0]
    q = solve_tool_pose(q0, foot + clearance * n_B, -n_B, x_B)
    return None if q is None else tuple(q)


def solve_start_at(q0, support: PlateSupportConfig, clearance: float, xy, surface=None,
                   height: float = PLATE_THICKNESS) -> List[float]:
    """q_initial with the tool `clearance` above the part's surface point at part-frame
    x, y = `xy` (m), perpendicular to the surface, turned about its axis as at q0
    (InverseKinematics, the solution closest to q0): the start at a path's engagement point.
    surface, height: as start_geometry's."""
    X_BS = _start_surface(support, height, clearance)
    q = _solve_start_at(tuple(float(v) for v in q0),
                        tuple(X_BS.GetAsMatrix4().ravel().tolist()), float(clearance),
                        (float(xy[0]), float(xy[1])), surface)
    if q is None:
        raise StartError(f"found no joint angles that place the tool {clearance * 1e3:g} mm "
                         f"above the part at ({xy[0]:.3f}, {xy[1]:.3f}) m in its frame, "
                         f"perpendicular to it, from station.q_initial",
                         key="start.clearance", value=clearance)
    return list(q)


__all__ = ["StartConfig", "StartGeometry", "start_geometry", "check_start", "solve_start",
           "solve_start_at", "solve_tool_pose", "surface_at_start", "surface_point_below",
           "tcp_pose"]
