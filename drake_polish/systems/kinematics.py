"""ToolKinematics: the paper's pose p and Jacobians J, Jn of a frame, from a MultibodyPlant."""

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import LeafSystem

from drake_polish.core.angles import angular_velocity_map, paper_angles_from_rotation
from drake_polish.systems.timing import timed


def paper_pose_and_jacobians(plant, context, frame_E, frame_B):
    """(p, J, Jn) of frame E relative to frame B at the plant context's configuration.

    p = [x y z α β γ]: position of E in B and the paper's angles, R_BE = Rx(α)Ry(β)Rz(γ).
    Jn: geometric Jacobian of E expressed in E, [linear; angular] (6 x nv).
    J: analytic Jacobian, ṗ = J q̇: J = [R_BE 0; 0 M⁻¹ R_BE] Jn (GetRobotJacobian).
    """
    X_BE = plant.CalcRelativeTransform(context, frame_B, frame_E)
    R = X_BE.rotation().matrix()
    angles = paper_angles_from_rotation(R)
    p = np.concatenate([X_BE.translation(), angles])
    # Drake's spatial velocity Jacobian is [angular; linear]; the paper's is [linear; angular].
    J_spatial_E = plant.CalcJacobianSpatialVelocity(
        context, JacobianWrtVariable.kV, frame_E, np.zeros(3), frame_B, frame_E)
    Jn = np.vstack([J_spatial_E[3:], J_spatial_E[:3]])
    J = np.vstack([R @ Jn[:3], np.linalg.solve(angular_velocity_map(angles[0], angles[1]),
                                               R @ Jn[3:])])
    return p, J, Jn


class ToolKinematics(LeafSystem):
    """Outputs the paper's p, J and Jn of the tool frame relative to the arm base.

    It owns a context of `arm_plant` (the arm with sensor and tool, base welded) and sets
    its positions from the measured joint angles.

    Input port: arm_state (2·nq: q, q̇).
    Output ports: pose (6), J (6·nv, row major), Jn (6·nv, row major). All computed from the
    input (no state, no delay).
    """

    def __init__(self, arm_plant, tool_frame_name="tcp", base_frame_name="base", timer=None):
        super().__init__()
        self._plant = arm_plant
        self._plant_context = arm_plant.CreateDefaultContext()
        self._frame_E = arm_plant.GetFrameByName(tool_frame_name)
        self._frame_B = arm_plant.GetFrameByName(base_frame_name)
        self._timer = timer
        nq, nv = arm_plant.num_positions(), arm_plant.num_velocities()
        self._nq = nq
        self._state_port = self.DeclareVectorInputPort("arm_state", nq + nv)
        self._cache_q = None
        self._cache = None
        self.DeclareVectorOutputPort("pose", 6, self._calc_pose)
        self.DeclareVectorOutputPort("J", 6 * nv, self._calc_J)
        self.DeclareVectorOutputPort("Jn", 6 * nv, self._calc_Jn)

    def evaluate(self, q):
        """(p, J, Jn) at joint angles q (cached on q; copies, safe to modify)."""
        q = np.asarray(q, dtype=float)
        if self._cache_q is None or not np.array_equal(q, self._cache_q):
            self._plant.SetPositions(self._plant_context, q)
            self._cache = paper_pose_and_jacobians(
                self._plant, self._plant_context, self._frame_E, self._frame_B)
            self._cache_q = q.copy()
        return tuple(a.copy() for a in self._cache)

    def _q(self, context):
        return self._state_port.Eval(context)[:self._nq]

    @timed
    def _calc_pose(self, context, output):
        output.SetFromVector(self.evaluate(self._q(context))[0])

    @timed
    def _calc_J(self, context, output):
        output.SetFromVector(self.evaluate(self._q(context))[1].reshape(-1))

    @timed
    def _calc_Jn(self, context, output):
        output.SetFromVector(self.evaluate(self._q(context))[2].reshape(-1))
