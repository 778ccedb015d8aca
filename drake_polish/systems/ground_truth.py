"""GroundTruth: what the simulator knows and the controller does not, for the metrics."""

import numpy as np
from pydrake.common.containers import namedview
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem

CONTACT_FORCE_N = 0.05
GROUND_TRUTH_FIELDS = (
    "tcp_in_plate_x", "tcp_in_plate_y", "tcp_in_plate_z",
    "tool_axis_in_plate_x", "tool_axis_in_plate_y", "tool_axis_in_plate_z",
    "tilt_deg", "contact", "contact_normal_force",
    "plate_x", "plate_y", "plate_z", "plate_qw", "plate_qx", "plate_qy", "plate_qz",
)
# The `truth` vector by name; over a log (fields x samples) each field is a row.
GroundTruthView = namedview("GroundTruth", GROUND_TRUTH_FIELDS)


class GroundTruth(LeafSystem):
    """The tool relative to the plate, from the plant's true poses, and the true contact.

    Output port `truth` (16, GroundTruthView): the TCP in the plate frame (m); the tool axis z_T in the plate
    frame; the tilt (deg) = the angle between the tool axis and the plate's inward normal
    (-z_P), 0 when the tool is perpendicular; contact (1 if the noise-free, unfiltered
    sensor force exceeds 0.05 N); that force's normal component (N, the press on the
    plate); the plate's pose in the world (position, quaternion).
    The contact force comes from the sensor's exact reading rather than the plant's contact
    results: reading those between steps would run the contact solver once more per tick.
    """

    def __init__(self, plant, tcp_frame, plate_body):
        super().__init__()
        self._tool_index = tcp_frame.body().index()
        self._X_ToolTcp = tcp_frame.GetFixedPoseInBodyFrame()
        self._plate_index = plate_body.index()
        self._poses = self.DeclareAbstractInputPort(
            "body_poses", AbstractValue.Make([RigidTransform()]))
        self._wrench_true = self.DeclareVectorInputPort("wrench_true", 6)
        self.DeclareVectorOutputPort("truth", len(GROUND_TRUTH_FIELDS), self._calc)

    def _calc(self, context, output):
        poses = self._poses.Eval(context)
        X_WP = poses[self._plate_index]
        X_PT = X_WP.inverse() @ poses[self._tool_index] @ self._X_ToolTcp
        z_T = X_PT.rotation().matrix()[:, 2]
        tilt = np.degrees(np.arccos(np.clip(-z_T[2], -1.0, 1.0)))
        # The force on the tool from the plate, in the world, along the plate's normal.
        f_T = self._wrench_true.Eval(context)[:3]
        R_WT = poses[self._tool_index].rotation().matrix() @ self._X_ToolTcp.rotation().matrix()
        normal_force = -float((R_WT @ f_T) @ X_WP.rotation().matrix()[:, 2])
        contact = 1.0 if np.linalg.norm(f_T) > CONTACT_FORCE_N else 0.0
        q = X_WP.rotation().ToQuaternion()
        output.SetFromVector(np.concatenate([
            X_PT.translation(), z_T, [tilt, contact, normal_force], X_WP.translation(),
            [q.w(), q.x(), q.y(), q.z()]]))
