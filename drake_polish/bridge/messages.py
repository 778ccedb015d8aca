"""The bridge's messages: Drake's LCM types, and the memq bus each process runs.

    POLISH_STATUS          lcmt_panda_status   the arm's q and q̇ (joint_position,
                                               joint_velocity), utime = the sample's time
    POLISH_WRENCH          lcmt_force_torque   the raw wrist wrench (ForceTorqueSensor's
                                               convention: on the tool, about the TCP, in
                                               the tool frame), timestamp = its time (µs)
    POLISH_COMMAND         lcmt_panda_command  the joint velocity command (joint_velocity),
                                               utime = the controller tick that computed it
    POLISH_CONTROLLER_LOG  lcmt_drake_signal   the controller's logged outputs at a tick,
                                               coord "port[i]"

Times are the station's simulated time (the controller's diagram runs on the same clock
from the handshake on), in microseconds.
"""

from typing import Dict, Iterable, Tuple

import numpy as np
from drake import (lcmt_drake_signal, lcmt_force_torque, lcmt_panda_command,
                   lcmt_panda_status)
from pydrake.lcm import DrakeLcm


def utime(t: float) -> int:
    """Seconds -> the messages' microseconds."""
    return int(round(t * 1e6))


def seconds(microseconds: int) -> float:
    return microseconds * 1e-6


def memq_bus() -> DrakeLcm:
    """The process's own LCM bus (in-process: DRAKE_ALLOW_NETWORK=none allows it)."""
    return DrakeLcm("memq://")


def forward(lcm: DrakeLcm, channels: Iterable[str], send):
    """Every message published on `channels` of `lcm` goes to send(channel, bytes) (delivered
    when the process calls lcm.HandleSubscriptions)."""
    for channel in channels:
        lcm.Subscribe(channel, lambda data, channel=channel: send(channel, data))


def wrench_message(t: float, wrench) -> lcmt_force_torque:
    message = lcmt_force_torque()
    message.timestamp = utime(t)
    message.fx, message.fy, message.fz, message.tx, message.ty, message.tz = (
        float(v) for v in wrench)
    return message


def decode_wrench(data: bytes) -> Tuple[float, np.ndarray]:
    """(t, [fx fy fz tx ty tz]) of an encoded lcmt_force_torque."""
    m = lcmt_force_torque.decode(data)
    return seconds(m.timestamp), np.array([m.fx, m.fy, m.fz, m.tx, m.ty, m.tz])


def decode_status(data: bytes) -> Tuple[float, np.ndarray, np.ndarray]:
    """(t, q, q̇) of an encoded lcmt_panda_status."""
    m = lcmt_panda_status.decode(data)
    return (seconds(m.utime), np.asarray(m.joint_position, dtype=float),
            np.asarray(m.joint_velocity, dtype=float))


def decode_command(data: bytes) -> Tuple[float, np.ndarray]:
    """(t, q̇c) of an encoded lcmt_panda_command."""
    m = lcmt_panda_command.decode(data)
    return seconds(m.utime), np.asarray(m.joint_velocity, dtype=float)


def log_message(t: float, values: Dict[str, np.ndarray]) -> lcmt_drake_signal:
    """The controller's logged outputs at time t as one lcmt_drake_signal."""
    message = lcmt_drake_signal()
    message.timestamp = utime(t)
    coord, val = [], []
    for name, value in values.items():
        value = np.atleast_1d(np.asarray(value, dtype=float))
        coord += [f"{name}[{i}]" for i in range(value.size)]
        val += value.tolist()
    message.dim = len(val)
    message.coord = coord
    message.val = val
    return message


def decode_log(data: bytes) -> Tuple[float, Dict[str, np.ndarray]]:
    """(t, {port: values}) of an encoded log message."""
    m = lcmt_drake_signal.decode(data)
    values: Dict[str, list] = {}
    for name, v in zip(m.coord, m.val):
        port = name.rpartition("[")[0]
        values.setdefault(port, []).append(v)
    return seconds(m.timestamp), {k: np.asarray(v) for k, v in values.items()}
