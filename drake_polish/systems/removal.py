"""RemovalAccumulator: material removal by Preston's law from Drake's contact pressure field.

At every sample (ProcessConfig.sample_period), the hydroelastic contact surface between the
tool's face and the part (the plant's contact results, the surface its step computed, read
from the plant's cache rather than queried again; with point contact, where the plant
computes none, SceneGraph's query) gives
per face its polygon, normal and pressure p (the elastic pressure field at the face's
centroid). The sliding velocity at a point c of a face is the tool's velocity there against
the part's (both bodies' spatial velocities), plus the pad's own kinematic motion (rotary or
orbital; the friction torque a spinning pad would put on the wrist is not modelled), less
its component along the face normal. Preston's law then removes k_p·p·|v_t| of depth per
second there; core.preston deposits it on the part's grid, over the cells each face
covers (compiled by numba where it is installed: core.preston_kernel). The patch found at
a sample is carried over the sample period.

Input ports: contact_results, body_poses, body_spatial_velocities (the plant's),
query_object (SceneGraph's; read only when the plant's contact model is point contact).
Output port: removal_rate (2: the volume removed per second, m³/s, and the pressure field's
normal force, N) at the last sample.
State: the volume removed per grid cell (m³, row-major [ny, nx]), then the totals: volume
deposited, Σ k_p·p·A·|v_t(centroid)|·dt over the faces, ∫ F_n dt, the time in contact (s).
The map is read from the context after a run (`volumes`, `totals`).
"""

import dataclasses
import math
from typing import Optional, Tuple

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import HydroelasticContactRepresentation, QueryObject
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.plant import ContactModel, ContactResults
from pydrake.systems.framework import EventStatus

from drake_polish.cell import TOOL_FACE_SIDE
from drake_polish.core import preston_kernel
from drake_polish.core.preston import (TOOL_MOTIONS, PatchSampler, face_lattice,
                                       pad_velocity, patch_update)
from drake_polish.systems.dwell_config import DwellPlanConfig, TargetConfig
from drake_polish.errors import ConfigError, prefixed, require
from drake_polish.systems.timing import ProfiledLeafSystem

TOTALS = ("volume_m3", "face_volume_m3", "force_time_Ns", "contact_time_s")


@dataclasses.dataclass
class ToolMotionConfig:
    """The pad's own motion, added kinematically to the tool's (not simulated).

    Attributes:
        kind: "none", "rotary" (spinning about the tool axis) or "orbital" (the whole pad on
            a circle of radius `eccentricity`, as a random-orbit sander's pad, its spin left
            out).
        rpm (1/min): revolutions (or orbits) per minute (>= 0).
        eccentricity (m): the orbit's radius, orbital only.
    """
    kind: str = "none"
    rpm: float = 0.0
    eccentricity: float = 0.0025

    def validate(self):
        require(self.kind in TOOL_MOTIONS, "kind", self.kind,
                f"is not a tool motion (choose one of {', '.join(TOOL_MOTIONS)})")
        require(0 <= self.rpm < math.inf, "rpm", self.rpm, "must be a finite number >= 0")
        require(0 <= self.eccentricity < 0.02, "eccentricity", self.eccentricity,
                "must lie in [0, 0.02) m")
        return self


@dataclasses.dataclass
class ProcessConfig:
    """What the surface gets (a scenario's `process:`): material removal by Preston's law.

    Attributes:
        preston_coefficient (m²/N): k_p: 1.362e-9 is the value mr_sim's sanding example uses
            for a 3.5-inch orbital sander at 15 N (mr_sim, github.com/CameronDevine/mr_sim).
            It is not a property of polycarbonate: a coefficient is calibrated per pad,
            abrasive and material, by a spot or single-stroke test (depth / (p·v·t));
            removal.npz records the one its depths were computed with.
        grid (m): the removal map's cell (part frame x, y); at most the tool's width.
        region_margin (m): the region the figures are taken over, from the part's edge;
            None: a planned path's target region (the part inside its margin less half the
            tool's width), else the whole part.
        sample_period (s): how often the contact patch is sampled, carried in between: a
            whole multiple of the plant step; None = the control period (the convergence
            check in docs/removal.md chose it).
        tool_motion: the pad's own motion (ToolMotionConfig).
        target: the removal wanted over the region (TargetConfig), which the run's
            figures are compared with; None: none.
        plan: a profile along the path solved to give the target (DwellPlanConfig); None:
            the scenario's constant force and feed.
    """
    preston_coefficient: float = 1.362e-9
    grid: float = 0.002
    region_margin: Optional[float] = None
    sample_period: Optional[float] = None
    tool_motion: ToolMotionConfig = dataclasses.field(default_factory=ToolMotionConfig)
    target: Optional[TargetConfig] = None
    plan: Optional[DwellPlanConfig] = None

    def validate(self, tool_side: float = TOOL_FACE_SIDE):
        require(0 <= self.preston_coefficient < math.inf, "preston_coefficient",
                self.preston_coefficient, "must be a finite number >= 0 (m²/N)")
        require(0 < self.grid <= tool_side, "grid", self.grid,
                f"must lie in (0, {tool_side:g}] m (no coarser than the tool's {tool_side:g} m "
                f"face)")
        if self.region_margin is not None:
            require(math.isfinite(self.region_margin) and self.region_margin >= 0,
                    "region_margin", self.region_margin, "must be a finite number >= 0 m")
        if self.sample_period is not None:
            require(0 < self.sample_period < math.inf, "sample_period", self.sample_period,
                    "must be a finite number > 0 s")
        with prefixed("tool_motion"):
            self.tool_motion.validate()
        for name in ("target", "plan"):
            if getattr(self, name) is not None:
                with prefixed(name):
                    getattr(self, name).validate()
        return self


@dataclasses.dataclass
class RemovalGrid:
    """The map's cells over the part frame: corner (x0, y0), cell side, counts, and each
    cell's area on the surface (m², the part's x, y cell over the surface's n_z there)."""
    x0: float
    y0: float
    cell: float
    nx: int
    ny: int
    surface_area: np.ndarray

    @property
    def x_m(self) -> np.ndarray:
        return self.x0 + (np.arange(self.nx) + 0.5) * self.cell

    @property
    def y_m(self) -> np.ndarray:
        return self.y0 + (np.arange(self.ny) + 0.5) * self.cell


def removal_grid(bounds, cell: float, surface=None) -> RemovalGrid:
    """Cells of side `cell` over the rectangle bounds (x0, x1, y0, y1) of the part frame."""
    x0, x1, y0, y1 = bounds
    nx, ny = (max(1, int(math.ceil((b - a) / cell - 1e-9))) for a, b in ((x0, x1), (y0, y1)))
    area = np.full((ny, nx), cell * cell)
    if surface is not None:
        xs, ys = x0 + (np.arange(nx) + 0.5) * cell, y0 + (np.arange(ny) + 0.5) * cell
        nz = np.array([[surface.normal(*surface.clamp(x, y))[2] for x in xs] for y in ys])
        area = area / nz
    return RemovalGrid(float(x0), float(y0), float(cell), nx, ny, area)


class RemovalAccumulator(ProfiledLeafSystem):
    """Accumulates the removal map (see the module docstring)."""

    def __init__(self, plant, tool_body, part_body, tcp_frame, grid: RemovalGrid,
                 config: ProcessConfig, sample_period: float):
        super().__init__()
        self._config = config.validate()
        if not sample_period > 0:
            raise ConfigError("must be > 0 s", key="sample_period", value=sample_period)
        self._grid = grid
        self._k = float(config.preston_coefficient)
        self._motion = config.tool_motion
        self._tool_index, self._part_index = tool_body.index(), part_body.index()
        self._X_ToolTcp = tcp_frame.GetFixedPoseInBodyFrame()
        self._tool_ids = set(plant.GetCollisionGeometriesForBody(tool_body))
        self._part_ids = set(plant.GetCollisionGeometriesForBody(part_body))
        self._dt = float(sample_period)
        # The face's lattice (TCP frame x, y), half a cell apart: what the patch is sampled at.
        self._corner = np.array([grid.x0, grid.y0])
        self._fans = {}  # the patch's fans by its faces' data (_triangles)
        self._sampler = PatchSampler(face_lattice(TOOL_FACE_SIDE, 0.5 * grid.cell))
        self._contact = self.DeclareAbstractInputPort("contact_results",
                                                      AbstractValue.Make(ContactResults()))
        self._query = self.DeclareAbstractInputPort("query_object",
                                                    AbstractValue.Make(QueryObject()))
        self._from_plant = plant.get_contact_model() != ContactModel.kPoint
        self._poses = self.DeclareAbstractInputPort(
            "body_poses", AbstractValue.Make([RigidTransform()]))
        self._velocities = self.DeclareAbstractInputPort(
            "body_spatial_velocities", AbstractValue.Make([SpatialVelocity()]))
        size = grid.nx * grid.ny
        self._state = self.DeclareDiscreteState(np.zeros(size + len(TOTALS) + 2))
        self._size = size
        self.DeclarePeriodicDiscreteUpdateEvent(sample_period, 0.0, self._update)
        self.DeclareVectorOutputPort("removal_rate", 2, self._calc_rate, {self.xd_ticket()})

    @property
    def grid(self) -> RemovalGrid:
        return self._grid

    def volumes(self, context) -> np.ndarray:
        """The volume removed per cell so far (m³, [ny, nx])."""
        x = context.get_discrete_state(self._state).get_value()
        return x[:self._size].reshape(self._grid.ny, self._grid.nx).copy()

    def totals(self, context) -> dict:
        x = context.get_discrete_state(self._state).get_value()
        return dict(zip(TOTALS, (float(v) for v in x[self._size:self._size + len(TOTALS)])))

    def _calc_rate(self, context, output):
        output.SetFromVector(context.get_discrete_state(self._state).get_value()[-2:])

    def _patch(self, context) -> Optional[Tuple]:
        """(triangles [t, 3, 3] world, the pressure at their corners [t, 3]) of the
        tool-part contact surface, or None without contact."""
        if self._from_plant:
            results = self._contact.Eval(context)
            surfaces = [results.hydroelastic_contact_info(i).contact_surface()
                        for i in range(results.num_hydroelastic_contacts())]
        else:
            surfaces, _ = self._query.Eval(context).ComputeContactSurfacesWithFallback(
                HydroelasticContactRepresentation.kPolygon)
        for surface in surfaces:
            ids = {surface.id_M(), surface.id_N()}
            if ids & self._tool_ids and ids & self._part_ids:
                return _triangles(surface, self._fans)
        return None

    def _update(self, context, discrete_state):
        # Updated in place: the update's state starts as a copy of the context's, and the
        # map is large (a 1 mm grid over the plate: 160,000 cells).
        x = discrete_state.get_mutable_value(self._state)
        patch = self._patch(context)
        if patch is None:
            x[-2:] = 0.0
            return EventStatus.Succeeded()
        triangles, tri_pressure = patch
        poses = self._poses.Eval(context)
        X_WT = poses[self._tool_index] @ self._X_ToolTcp
        R_WT, p_WT = X_WT.rotation().matrix(), X_WT.translation()
        # The corners in the TCP frame: the face's plane is its x, y.
        local = (triangles - p_WT) @ R_WT
        affine = self._affine_map(poses, self._velocities.Eval(context), X_WT,
                                  context.get_time())
        # Sampled at the face's lattice and deposited: compiled where numba is, else in
        # numpy (core.preston.patch_update, the reference; the same map to rounding).
        update = (preston_kernel.patch_update if preston_kernel.available()
                  else patch_update)
        total, force, face_volume = update(
            local, tri_pressure, affine, self._k * self._dt, self._sampler,
            self._sampler.lattice.pitch / self._grid.cell,
            x[:self._size].reshape(self._grid.ny, self._grid.nx))
        face_volume *= self._k
        totals = x[self._size:self._size + len(TOTALS)]
        totals += [total, face_volume * self._dt, force * self._dt, self._dt]
        x[-2:] = [total / self._dt, force]
        return EventStatus.Succeeded()

    def _affine_map(self, poses, velocities, X_WT, t) -> np.ndarray:
        """[4, 5]: a point r of the TCP frame (m), as the row [r, 1] times it, gives its cell
        in the map (part frame x, y in cells) and its velocity against the part in the TCP
        frame (m/s, the pad's own motion added): both are affine in the point."""
        X_WP = poses[self._part_index]
        R_WT, p_WT = X_WT.rotation().matrix(), X_WT.translation()
        # The tool's velocity against the part's at the TCP's origin, and their relative
        # angular velocity: v(r) = v0 + w x r (TCP frame), v0 + r·W with W = [w]ᵀ.
        V_tool = velocities[self._tool_index]
        V_part = velocities[self._part_index]
        v0 = (V_tool.Shift(p_WT - poses[self._tool_index].translation()).translational()
              - V_part.Shift(p_WT - X_WP.translation()).translational()) @ R_WT
        wx, wy, wz = (V_tool.rotational() - V_part.rotational()) @ R_WT
        out = np.empty((4, 5))
        out[:3, 2:] = ((0.0, wz, -wy), (-wz, 0.0, wx), (wy, -wx, 0.0))
        out[3, 2:] = v0
        if self._motion.kind != "none" and self._motion.rpm > 0:
            # The pad's velocity, affine in r: at the origin and along each axis.
            pad = pad_velocity(self._motion.kind, self._motion.rpm, self._motion.eccentricity,
                               t, np.vstack([np.zeros(3), np.eye(3)]))
            out[:3, 2:] += pad[1:] - pad[0]
            out[3, 2:] += pad[0]
        # The cell: (p_P - corner) / cell, p_P = p_PT + r·R_PTᵀ.
        X_PT = X_WP.InvertAndCompose(X_WT)
        grid = self._grid
        out[:3, :2] = X_PT.rotation().matrix()[:2].T
        out[3, :2] = X_PT.translation()[:2] - self._corner
        out[:, :2] /= grid.cell
        return out


def _triangles(surface, fans=None):
    """The polygon faces of a contact surface, fanned into triangles (world frame), with the
    pressure at each triangle's corners. fans: a dict the fans are kept in by the faces'
    data (consecutive samples often meet the same polygons)."""
    mesh = surface.poly_mesh_W()
    field = surface.poly_e_MN()
    count = mesh.num_vertices()
    # One pybind call per vertex is the cheapest access pydrake offers.
    vertices = np.array(list(map(mesh.vertex, range(count))))
    at_vertex = np.fromiter(map(field.EvaluateAtVertex, range(count)), float, count)
    data = mesh.face_data()
    key = tuple(data)
    corners = None if fans is None else fans.get(key)
    if corners is None:
        corners = _fan(data)
        if fans is not None:
            if len(fans) >= 256:
                fans.clear()
            fans[key] = corners
    return vertices[corners], at_vertex[corners]


def _fan(data) -> np.ndarray:
    """[t, 3] corner indices of the polygons of face_data (per polygon its vertex count,
    then its vertices), each fanned from its first vertex."""
    corners, i = [], 0
    while i < len(data):
        n = data[i]
        corners += [(data[i + 1], data[i + 1 + k], data[i + 2 + k]) for k in range(1, n - 1)]
        i += n + 1
    return np.array(corners, dtype=int).reshape(-1, 3)
