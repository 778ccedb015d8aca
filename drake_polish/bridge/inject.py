"""Fault injection on the bridge (`--inject`, repeatable), to test the watchdogs.

    drop:STREAM:FRACTION     drop that fraction of the stream's datagrams (seeded draws)
    delay:STREAM:SECONDS     hold every datagram of the stream that long before sending it
    stop:STREAM:T            send nothing more on the stream from run time T (s)
    kill:PROCESS:T           the process kills itself (SIGKILL: no clean-up, no last words)
                             at run time T (s)
    stall:PROCESS:T:SECONDS  the process's loop sleeps that long once, at run time T (s): a
                             hiccup
    slow:PROCESS:T:SECONDS   from run time T on, every iteration of the loop takes that much
                             longer (s): a process that cannot keep its period (for the
                             overrun watchdog)

STREAM: status, wrench (the station sends them), command, log (the controller sends them).
PROCESS: station, controller. Run time: the station's simulated time, the controller's
diagram time (the same clock, started by the handshake). Each process applies the faults
of what it sends and of itself; `run --split` hands every fault to both.
"""

import dataclasses
import os
import random
import signal
import time
from typing import List, Optional, Sequence

from drake_polish.bridge.wire import STREAMS
from drake_polish.errors import UsageError

KINDS = ("drop", "delay", "stop", "kill", "stall", "slow")
PROCESSES = ("station", "controller")
TIMED = ("stall", "slow")     # the kinds with a time and a duration
SENDER = {"status": "station", "wrench": "station", "command": "controller",
          "log": "controller"}


@dataclasses.dataclass(frozen=True)
class Fault:
    """One injected fault (see the module docstring)."""
    kind: str
    target: str
    value: float
    duration: float = 0.0

    @property
    def process(self) -> str:
        """The process that applies it."""
        return SENDER[self.target] if self.target in SENDER else self.target

    @property
    def channel(self) -> Optional[str]:
        return STREAMS.get(self.target)

    def spec(self) -> str:
        tail = f":{self.duration:g}" if self.kind in TIMED else ""
        return f"{self.kind}:{self.target}:{self.value:g}{tail}"


def parse_fault(text: str) -> Fault:
    """A Fault from its spec (UsageError naming --inject if it is not one)."""
    parts = str(text).split(":")

    def bad(reason):
        return UsageError(f"{text!r} {reason} (e.g. drop:wrench:0.1, delay:status:0.05, "
                          f"stop:wrench:5, kill:controller:3, stall:controller:2:0.2, "
                          f"slow:controller:2:0.025)",
                          key="--inject", value=text)
    if len(parts) < 3 or parts[0] not in KINDS:
        raise bad(f"is not KIND:TARGET:VALUE with KIND one of {', '.join(KINDS)}")
    kind, target = parts[0], parts[1]
    targets = PROCESSES if kind in ("kill",) + TIMED else tuple(STREAMS)
    if target not in targets:
        raise bad(f"targets {target!r}: {kind} takes one of {', '.join(targets)}")
    if len(parts) != (4 if kind in TIMED else 3):
        raise bad("has the wrong number of fields")
    try:
        numbers = [float(p) for p in parts[2:]]
    except ValueError:
        raise bad("has a value that is not a number") from None
    value = numbers[0]
    if kind == "drop" and not 0 <= value <= 1:
        raise bad("drops a fraction that is not in [0, 1]")
    if any(not (v >= 0 and v < float("inf")) for v in numbers):
        raise bad("needs finite values >= 0")
    return Fault(kind, target, value, numbers[1] if kind in TIMED else 0.0)


def parse_faults(texts: Sequence[str]) -> List[Fault]:
    return [parse_fault(t) for t in texts or ()]


class SendFaults:
    """The faults one process applies to what it sends and to itself.

    decide(channel, now) is the UdpLink's send filter; `run_time` is set by the loop
    every iteration (s)."""

    def __init__(self, faults: Sequence[Fault], process: str, seed: int = 0):
        self.faults = [f for f in faults if f.process == process]
        self.process = process
        self.run_time = 0.0
        self._random = random.Random(seed)
        self._stalled = set()

    def decide(self, channel: str, now: float) -> Optional[float]:
        delay = 0.0
        for fault in self.faults:
            if fault.channel != channel:
                continue
            if fault.kind == "stop" and self.run_time >= fault.value:
                return None
            if fault.kind == "drop" and self._random.random() < fault.value:
                return None
            if fault.kind == "delay":
                delay += fault.value
        return delay

    def kill_due(self) -> bool:
        return any(f.kind == "kill" and self.run_time >= f.value for f in self.faults)

    def at(self, t: float):
        """The loop is at run time t: a due kill kills this process (SIGKILL, no clean-up)
        and a due stall or slowing sleeps here."""
        self.run_time = t
        if self.kill_due():
            os.kill(os.getpid(), signal.SIGKILL)
        stall = self.stall_due()
        if stall:
            time.sleep(stall)

    def stall_due(self) -> float:
        """Seconds to sleep now (0: none): each stall once, each slowing every time."""
        total = 0.0
        for fault in self.faults:
            if fault.kind == "stall" and fault not in self._stalled \
                    and self.run_time >= fault.value:
                self._stalled.add(fault)
                total += fault.duration
            elif fault.kind == "slow" and self.run_time >= fault.value:
                total += fault.duration
        return total
