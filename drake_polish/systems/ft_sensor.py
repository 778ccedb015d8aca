"""ForceTorqueSensor: the wrist F/T reading from the reaction force of the sensor's weld."""

import dataclasses

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce
from pydrake.systems.framework import LeafSystem


@dataclasses.dataclass
class ForceTorqueSensorConfig:
    """The simulated wrist force/torque sensor (an ATI Nano25-like transducer).

    Attributes:
        compensate_tool_weight: subtract the tool's own weight (as a sensor tared before
            contact does, but exactly at every orientation).
        force_noise_std: standard deviation of white noise on Fx, Fy, Fz (N), added at the
            plant rate before the 73 Hz filter. 0.03 N is of the order of a Nano25's
            resolution at its lowest calibration.
        torque_noise_std: the same for Fα, Fβ, Fγ (N·m).
        force_range: |Fx|, |Fy|, |Fz| limits of the calibration (N): Nano25 SI-25-0.25.
        torque_range: |Tx|, |Ty|, |Tz| limits (N·m). Readings are not clipped; the
            supervisor treats a reading beyond range as a fault.
    """
    compensate_tool_weight: bool = True
    force_noise_std: float = 0.03
    torque_noise_std: float = 3e-4
    force_range: list = dataclasses.field(default_factory=lambda: [25.0, 25.0, 100.0])
    torque_range: list = dataclasses.field(default_factory=lambda: [0.25, 0.25, 0.25])


class ForceTorqueSensor(LeafSystem):
    """The wrench F = [Fx Fy Fz Fα Fβ Fγ] that the environment applies to the tool.

    Sign convention: F is the wrench exerted on the tool by everything but the sensor
    (contact, in practice), about the tool centre point (TCP) and expressed in the tool
    frame T, whose z axis points out of the tool face into the work. Pressing the tool on
    a surface therefore reads Fz < 0 (a 15 N press reads Fz = -15 N, the paper's
    Fz,ref = -15 N), and tilting the tool about its +x axis into the surface reads Fα < 0.

    It is computed from the reaction force of the weld between the sensor and the tool,
    F_sensor_on_tool, as F = -(F_sensor_on_tool + W_tool) where W_tool is the tool's
    weight (when compensated): the tool's own inertia remains in the reading, as on a
    real sensor.

    Input ports: reaction_forces (the plant's), body_poses (the plant's).
    Output port: wrench (6).
    """

    def __init__(self, plant, weld_joint, tcp_frame, config=ForceTorqueSensorConfig()):
        super().__init__()
        self._config = config
        self._joint_index = int(weld_joint.index())
        tool = weld_joint.child_body()
        self._tool_index = tool.index()
        self._X_ToolJc = weld_joint.frame_on_child().GetFixedPoseInBodyFrame()
        self._X_ToolTcp = tcp_frame.GetFixedPoseInBodyFrame()
        if tcp_frame.body().index() != tool.index():
            raise ValueError("the TCP frame must be attached to the tool body")
        self._tool_mass = tool.default_mass() if config.compensate_tool_weight else 0.0
        self._p_ToolCom = tool.default_com()
        self._gravity_W = plant.gravity_field().gravity_vector()
        self._reaction_port = self.DeclareAbstractInputPort(
            "reaction_forces", AbstractValue.Make([SpatialForce()]))
        self._poses_port = self.DeclareAbstractInputPort(
            "body_poses", AbstractValue.Make([RigidTransform()]))
        self.DeclareVectorOutputPort("wrench", 6, self._calc_wrench)

    def _calc_wrench(self, context, output):
        reactions = self._reaction_port.Eval(context)
        X_WTool = self._poses_port.Eval(context)[self._tool_index]
        # Reaction on the tool at Jc, expressed in Jc; re-express in the tool frame.
        F_Jc_Jc = reactions[self._joint_index]
        R_ToolJc = self._X_ToolJc.rotation()
        F_ToolJc_Tool = SpatialForce(R_ToolJc @ F_Jc_Jc.rotational(),
                                     R_ToolJc @ F_Jc_Jc.translational())
        F_Tcp_Tool = F_ToolJc_Tool.Shift(self._X_ToolTcp.translation()
                                         - self._X_ToolJc.translation())
        torque = np.array(F_Tcp_Tool.rotational())
        force = np.array(F_Tcp_Tool.translational())
        if self._tool_mass > 0:
            # The weight at the COM, shifted to the TCP, in the tool frame.
            w_Tool = X_WTool.rotation().inverse() @ (self._tool_mass * self._gravity_W)
            r = self._p_ToolCom - self._X_ToolTcp.translation()
            force = force + w_Tool
            torque = torque + np.cross(r, w_Tool)
        R_TcpTool = self._X_ToolTcp.rotation().inverse()
        output.SetFromVector(-np.concatenate([R_TcpTool @ force, R_TcpTool @ torque]))
