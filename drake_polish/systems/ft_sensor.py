"""ForceTorqueSensor: the wrist F/T reading from the reaction force of the sensor's weld;
SensorStream: that reading as the sensor's driver streams it, sampled and held at its rate."""

import dataclasses

from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce

from drake_polish.errors import require
from drake_polish.systems.timing import ProfiledLeafSystem


@dataclasses.dataclass
class ForceTorqueSensorConfig:
    """The simulated wrist force/torque sensor (an ATI Nano25-like transducer).

    Attributes:
        compensate_tool_weight: subtract the tool's own weight (as a sensor tared before
            contact does, but exactly at every orientation).
        force_noise_std (N): standard deviation of white noise on Fx, Fy, Fz per sample of
            period noise_sample_period, added before the 73 Hz filter. 0.03 N is of the
            order of a Nano25's resolution at its lowest calibration.
        torque_noise_std (N·m): the same for Fα, Fβ, Fγ.
        noise_sample_period (s): the sample period the two standard deviations are given at.
            The station samples the noise at its plant step h (or at the stream's period,
            with a stream) with the same spectral density, std·sqrt(noise_sample_period /
            h), so that what passes the filter does not depend on the step.
        stream_rate_hz (Hz): the rate at which the sensor's driver delivers readings (the
            authors' netft_rdt_driver: 100 Hz); 0 = a reading at every plant step. With a
            rate, the station samples the (noisy) reading at t = 0, 1/rate, 2/rate, ... and
            holds it (SensorStream) into the controller's filter, with its time stamp.
    Readings are not clipped to the sensor's range; the supervisor's force_range and
    torque_range (SupervisorConfig, the Nano25 SI-25-0.25's by default) stop the robot.
    """
    compensate_tool_weight: bool = True
    force_noise_std: float = 0.03
    torque_noise_std: float = 3e-4
    noise_sample_period: float = 0.002
    stream_rate_hz: float = 0.0

    def validate(self):
        require(self.stream_rate_hz >= 0 and self.stream_rate_hz < float("inf"),
                "stream_rate_hz", self.stream_rate_hz, "must be >= 0 Hz (0: no stream)")
        require(self.force_noise_std >= 0, "force_noise_std", self.force_noise_std,
                "must be >= 0 N")
        require(self.torque_noise_std >= 0, "torque_noise_std", self.torque_noise_std,
                "must be >= 0 N·m")
        require(self.noise_sample_period > 0, "noise_sample_period", self.noise_sample_period,
                "must be > 0 s")
        return self

    def noise_std_at(self, time_step: float):
        """Per-sample standard deviations [force x3, torque x3] at sample period time_step."""
        scale = (self.noise_sample_period / time_step) ** 0.5
        return [self.force_noise_std * scale] * 3 + [self.torque_noise_std * scale] * 3


class ForceTorqueSensor(ProfiledLeafSystem):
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
        self._weight_W = tuple((self._tool_mass * plant.gravity_field().gravity_vector()).tolist())
        X_TcpTool = self._X_ToolTcp.inverse()
        X_TcpJc = X_TcpTool @ self._X_ToolJc
        self._R_TcpJc = X_TcpJc.rotation().matrix().tolist()
        self._R_TcpTool = X_TcpTool.rotation().matrix().tolist()
        self._p_JcTcp_Tcp = tuple((-X_TcpJc.translation()).tolist())
        self._p_TcpCom_Tcp = tuple((X_TcpTool @ tool.default_com()).tolist())
        self._reaction_port = self.DeclareAbstractInputPort(
            "reaction_forces", AbstractValue.Make([SpatialForce()]))
        self._poses_port = self.DeclareAbstractInputPort(
            "body_poses", AbstractValue.Make([RigidTransform()]))
        self.DeclareVectorOutputPort("wrench", 6, self._calc_wrench,
                                     {self.all_input_ports_ticket()})

    def _calc_wrench(self, context, output):
        # Plain float arithmetic: this runs at every plant step (numpy's per-call cost on
        # 3-vectors would dominate).
        c = self._reaction_port.Eval(context)[self._joint_index].get_coeffs().tolist()
        tau, f = c[:3], c[3:]
        R = self._R_TcpJc
        # Re-express in the TCP frame and shift the moment from Jc to the TCP:
        # τ_Tcp = τ_Jc - p_JcTcp × f.
        f_T = [R[0][0] * f[0] + R[0][1] * f[1] + R[0][2] * f[2],
               R[1][0] * f[0] + R[1][1] * f[1] + R[1][2] * f[2],
               R[2][0] * f[0] + R[2][1] * f[1] + R[2][2] * f[2]]
        t_T = [R[0][0] * tau[0] + R[0][1] * tau[1] + R[0][2] * tau[2],
               R[1][0] * tau[0] + R[1][1] * tau[1] + R[1][2] * tau[2],
               R[2][0] * tau[0] + R[2][1] * tau[1] + R[2][2] * tau[2]]
        px, py, pz = self._p_JcTcp_Tcp
        t_T = [t_T[0] - (py * f_T[2] - pz * f_T[1]),
               t_T[1] - (pz * f_T[0] - px * f_T[2]),
               t_T[2] - (px * f_T[1] - py * f_T[0])]
        if self._tool_mass > 0:
            # The tool's weight at its COM, in the TCP frame, moment about the TCP:
            # w_Tcp = R_TcpTool · R_ToolW · (m g).
            X = self._poses_port.Eval(context)[self._tool_index].GetAsMatrix34().tolist()
            gx, gy, gz = self._weight_W
            g = [X[0][i] * gx + X[1][i] * gy + X[2][i] * gz for i in range(3)]
            Q = self._R_TcpTool
            w = [Q[i][0] * g[0] + Q[i][1] * g[1] + Q[i][2] * g[2] for i in range(3)]
            rx, ry, rz = self._p_TcpCom_Tcp
            f_T = [f_T[0] + w[0], f_T[1] + w[1], f_T[2] + w[2]]
            t_T = [t_T[0] + ry * w[2] - rz * w[1], t_T[1] + rz * w[0] - rx * w[2],
                   t_T[2] + rx * w[1] - ry * w[0]]
        output.SetFromVector([-f_T[0], -f_T[1], -f_T[2], -t_T[0], -t_T[1], -t_T[2]])


class SensorStream(ProfiledLeafSystem):
    """The sensor's stream: the reading sampled every `period` seconds (from t = 0) and held.

    Input port: wrench (6). Output ports: wrench (6), the newest streamed sample;
    wrench_stamp (1), the time it was taken (s). A discrete update at each sample time
    reads the input as it stands before that time's other updates, as a driver delivers a
    sample taken just before the loop reads it. The state starts at the reading at t = 0
    (an initialization event), stamped 0.
    """

    def __init__(self, period: float):
        super().__init__()
        require(period > 0, "stream period", period, "must be > 0 s")
        self._input = self.DeclareVectorInputPort("wrench", 6)
        self._state = self.DeclareDiscreteState(7)
        self.DeclarePeriodicDiscreteUpdateEvent(period, period, self._sample)
        self.DeclareInitializationDiscreteUpdateEvent(self._sample)
        self.DeclareVectorOutputPort("wrench", 6, self._calc_wrench,
                                     {self.discrete_state_ticket(self._state)})
        self.DeclareVectorOutputPort("wrench_stamp", 1, self._calc_stamp,
                                     {self.discrete_state_ticket(self._state)})

    def _sample(self, context, discrete_state):
        x = discrete_state.get_mutable_vector(self._state)
        x.SetAtIndex(6, context.get_time())
        for i, value in enumerate(self._input.Eval(context)):
            x.SetAtIndex(i, value)

    def _calc_wrench(self, context, output):
        output.SetFromVector(context.get_discrete_state(self._state).value()[:6])

    def _calc_stamp(self, context, output):
        output.SetFromVector(context.get_discrete_state(self._state).value()[6:])
