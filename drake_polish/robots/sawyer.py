"""The bridge to a real Sawyer: Intera (ROS 1) over rosbridge, with roslibpy.

    pip install drake_polish[sawyer]
    drake-polish controller SCENARIO --sawyer HOST:9090 --wrench-topic /netft_data_<ip>

NOT RUN ON A ROBOT: this adapter is tested on recorded message shapes only (the dicts
roslibpy delivers). docs/bridge.md says what to check before it moves an arm.

SawyerLink stands in for the bridge's UdpLink in the controller process: what Intera and
the force sensor publish becomes the bridge's Drake messages (lcmt_panda_status,
lcmt_force_torque) on the controller's side, and its lcmt_panda_command becomes Intera's
joint command:

    /robot/joint_states (sensor_msgs/JointState)      -> POLISH_STATUS: right_j0..right_j6 by
                                                          name (head_pan, the gripper and any
                                                          other joint ignored)
    the NetFT WrenchStamped topic (netft_data_<ip>)    -> POLISH_WRENCH, in drake_polish's
                                                          convention (SensorMount)
    POLISH_COMMAND (lcmt_panda_command)                -> /robot/limb/right/joint_command
                                                          (intera_core_msgs/JointCommand,
                                                          mode VELOCITY_MODE = 2, names)
    at connection                                      -> /robot/limb/right/joint_command_timeout
                                                          (std_msgs/Float64) = 0.2 s

Times: a message's time is when this process received it (time.monotonic(), from the
link's start): the robot's and the sensor's clocks are not this machine's, so the
controller's watchdog (STALE_INPUT) measures the silence of each stream here, not the
sensor's own latency. roslibpy is imported only when a SawyerLink connects.
"""

import collections
import dataclasses
import json
import threading
import time
from typing import Sequence

import numpy as np
from drake import lcmt_force_torque, lcmt_panda_command, lcmt_panda_status

SAWYER_JOINTS = tuple(f"right_j{i}" for i in range(7))
VELOCITY_MODE = 2
JOINT_STATES_TOPIC = ("/robot/joint_states", "sensor_msgs/JointState")
JOINT_COMMAND_TOPIC = ("/robot/limb/right/joint_command", "intera_core_msgs/JointCommand")
COMMAND_TIMEOUT_TOPIC = ("/robot/limb/right/joint_command_timeout", "std_msgs/Float64")
WRENCH_TYPE = "geometry_msgs/WrenchStamped"
# The authors' polishing sensor (their netft node publishes netft_data_<ip> at 100 Hz and
# subtracts its first sample as the bias).
DEFAULT_WRENCH_TOPIC = "/netft_data_192_168_1_11"
DEFAULT_SENSOR_PERIOD = 0.01
DEFAULT_COMMAND_TIMEOUT = 0.2

# The bridge's channels (drake_polish.bridge.wire), named here so that this module imports
# nothing of the bridge (the controller process imports it, not the other way round).
STATUS, WRENCH, COMMAND = "POLISH_STATUS", "POLISH_WRENCH", "POLISH_COMMAND"
HELLO, INFO, BYE = "BRIDGE_HELLO", "BRIDGE_INFO", "BRIDGE_BYE"


@dataclasses.dataclass
class SensorMount:
    """How the sensor's reading becomes drake_polish's wrench: the wrench the environment
    applies to the tool, about the TCP, in the tool frame (a 15 N press reads Fz = -15 N).

    Attributes:
        R_TS: the sensor frame's axes in the tool frame (3x3, row-major list of 9).
        p_TS: the sensor frame's origin in the tool frame, from the TCP (m).
        sign: +1 if the sensor reports the wrench applied to its tool side (what the
            environment does to the tool), -1 if the one its tool side applies.
        torque_scale: the factor that makes the torques N·m (the authors' node: check it).
    The defaults (the identity, at the TCP, +1, 1) are a placeholder: a user measures them.
    """
    R_TS: Sequence[float] = (1, 0, 0, 0, 1, 0, 0, 0, 1)
    p_TS: Sequence[float] = (0.0, 0.0, 0.0)
    sign: float = 1.0
    torque_scale: float = 1.0

    def to_tool(self, force, torque) -> np.ndarray:
        R = np.asarray(self.R_TS, dtype=float).reshape(3, 3)
        f = R @ np.asarray(force, dtype=float)
        tau = R @ (np.asarray(torque, dtype=float) * self.torque_scale) \
            + np.cross(np.asarray(self.p_TS, dtype=float), f)
        return self.sign * np.concatenate([f, tau])


def arm_state_from_joint_states(message: dict, joints: Sequence[str] = SAWYER_JOINTS):
    """(q, q̇) in `joints` order from a sensor_msgs/JointState dict, or None when the
    message lacks one of them (Intera also publishes the head and the gripper)."""
    names = list(message.get("name") or [])
    positions = list(message.get("position") or [])
    velocities = list(message.get("velocity") or [])
    index = {name: i for i, name in enumerate(names)}
    if any(j not in index for j in joints):
        return None
    rows = [index[j] for j in joints]
    if max(rows) >= len(positions) or max(rows) >= len(velocities):
        return None
    return (np.array([positions[i] for i in rows], dtype=float),
            np.array([velocities[i] for i in rows], dtype=float))


def wrench_from_stamped(message: dict, mount: SensorMount = SensorMount()) -> np.ndarray:
    """drake_polish's wrench [Fx Fy Fz Tx Ty Tz] from a geometry_msgs/WrenchStamped dict."""
    wrench = message["wrench"]
    force = [wrench["force"][k] for k in "xyz"]
    torque = [wrench["torque"][k] for k in "xyz"]
    return mount.to_tool(force, torque)


def joint_command(qdot, joints: Sequence[str] = SAWYER_JOINTS) -> dict:
    """An intera_core_msgs/JointCommand dict: VELOCITY_MODE, by name."""
    qdot = [float(v) for v in qdot]
    if len(qdot) != len(joints) or not all(np.isfinite(qdot)):
        raise ValueError(f"a joint command needs {len(joints)} finite velocities, got {qdot}")
    return {"mode": VELOCITY_MODE, "names": list(joints), "position": [], "velocity": qdot,
            "acceleration": [], "effort": []}


def status_message(t: float, q, qdot) -> bytes:
    """lcmt_panda_status (encoded) of the arm state at t (s)."""
    m = lcmt_panda_status()
    m.utime = int(round(t * 1e6))
    m.num_joints = len(q)
    zeros = [0.0] * len(q)
    m.joint_position, m.joint_velocity = [float(v) for v in q], [float(v) for v in qdot]
    for name in ("joint_position_desired", "joint_velocity_desired",
                 "joint_acceleration_desired", "joint_torque", "joint_torque_desired",
                 "joint_torque_external"):
        setattr(m, name, zeros)
    return m.encode()


def force_torque_message(t: float, wrench) -> bytes:
    m = lcmt_force_torque()
    m.timestamp = int(round(t * 1e6))
    m.fx, m.fy, m.fz, m.tx, m.ty, m.tz = (float(v) for v in wrench)
    return m.encode()


@dataclasses.dataclass
class Received:
    """What SawyerLink.poll returns (the fields of the bridge's wire.Datagram)."""
    channel: str
    payload: bytes
    seq: int
    sent: float
    arrived: float
    read: float


class SawyerLink:
    """The controller process's link to a Sawyer over rosbridge (the interface of the
    bridge's UdpLink: poll, send, send_control, flush, counters, close, peer).

    Args:
        host, port: the rosbridge server (rosbridge_server's websocket, 9090 by default).
        wrench_topic: the sensor's WrenchStamped topic.
        mount: how its reading becomes drake_polish's wrench.
        sensor_period: the sensor's period (s): the controller's filter runs at it.
        duration: how long a run lasts (s), told to the controller as the station would.
        command_timeout: Intera's joint_command_timeout (s): the robot holds its position
            that long after the last command.
        ros: a connected roslibpy.Ros (tests pass a stand-in); None: connect.
    """

    def __init__(self, host: str, port: int = 9090, wrench_topic: str = DEFAULT_WRENCH_TOPIC,
                 mount: SensorMount = SensorMount(), sensor_period: float = DEFAULT_SENSOR_PERIOD,
                 duration: float = 60.0, command_timeout: float = DEFAULT_COMMAND_TIMEOUT,
                 ros=None, clock=time.monotonic):
        self.peer = (host, port)
        self.mount = mount
        self.sensor_period = sensor_period
        self.duration = duration
        self.clock = clock
        self._start = clock()
        self._lock = threading.Lock()
        self._inbox = collections.deque()
        self._seq = collections.Counter()
        self.sent = collections.Counter()
        self.ignored = collections.Counter()
        self._have = set()
        self._hello = False
        if ros is None:
            import roslibpy  # the [sawyer] extra
            ros = roslibpy.Ros(host=host, port=port)
            ros.run()
        self._ros = ros
        self._topic = self._make_topic(*JOINT_COMMAND_TOPIC)
        self._make_topic(*COMMAND_TIMEOUT_TOPIC).publish(self._message({"data": command_timeout}))
        self._make_topic(*JOINT_STATES_TOPIC).subscribe(self.on_joint_states)
        self._make_topic(wrench_topic, WRENCH_TYPE).subscribe(self.on_wrench)

    def _make_topic(self, name, message_type):
        if hasattr(self._ros, "topic"):       # a test's stand-in
            return self._ros.topic(name, message_type)
        import roslibpy
        return roslibpy.Topic(self._ros, name, message_type)

    def _message(self, data: dict):
        if hasattr(self._ros, "topic"):
            return data
        import roslibpy
        return roslibpy.Message(data)

    def _now(self) -> float:
        return self.clock() - self._start

    def _push(self, channel: str, payload: bytes):
        now = self.clock()
        with self._lock:
            seq = self._seq[channel]
            self._seq[channel] += 1
            self._inbox.append(Received(channel, payload, seq, now, now, now))
            self._have.add(channel)

    # roslibpy calls these on its own thread.
    def on_joint_states(self, message: dict):
        state = arm_state_from_joint_states(message)
        if state is None:
            self.ignored["joint_states"] += 1
            return
        self._push(STATUS, status_message(self._now(), *state))

    def on_wrench(self, message: dict):
        self._push(WRENCH, force_torque_message(self._now(), wrench_from_stamped(
            message, self.mount)))

    def poll(self, limit: int = 100000):
        out = []
        with self._lock:
            while self._inbox and len(out) < limit:
                item = self._inbox.popleft()
                item.read = self.clock()
                out.append(item)
            ready = {STATUS, WRENCH} <= self._have
        if self._hello and ready:
            # The handshake as a station answers it: the sensor's period and the run's length.
            self._hello = False
            now = self.clock()
            out.insert(0, Received(INFO, json.dumps({
                "scenario": "sawyer", "sensor_period": self.sensor_period,
                "status_period": None, "duration": self.duration}).encode(), 0, now, now, now))
        return out

    def send(self, channel: str, payload: bytes):
        if channel != COMMAND:
            self.ignored[channel] += 1   # the controller's log stays on its side
            return
        message = lcmt_panda_command.decode(payload)
        self._topic.publish(self._message(joint_command(message.joint_velocity)))
        self.sent[channel] += 1

    def send_control(self, channel: str, payload: dict):
        if channel == HELLO:
            self._hello = True
        elif channel == BYE:
            self._topic.publish(self._message(joint_command([0.0] * len(SAWYER_JOINTS))))

    def flush(self):
        pass

    def counters(self) -> dict:
        return {"sent": dict(self.sent), "ignored": dict(self.ignored),
                "transport": "rosbridge (roslibpy)"}

    def close(self):
        if hasattr(self._ros, "terminate"):
            self._ros.terminate()
