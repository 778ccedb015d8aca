"""The station process: MakePolishingStation alone, paced at wall-clock time, serving one
controller over the bridge.

The process diagram (Drake's LCM systems on an in-process memq bus):

    LcmSubscriberSystem(POLISH_COMMAND) -> PandaCommandReceiver -> BridgeGate
        -> station.qdot_command
    station.arm_state -> PandaStatusSender -> LcmPublisherSystem(POLISH_STATUS, every h)
    station.wrench -> ForceTorqueSender -> LcmPublisherSystem(POLISH_WRENCH, every h)
    station.body_poses, wrench_true -> GroundTruth; loggers at the control period

The loop's period is the plant step h (2.5 ms): each iteration, at wall time t0 + j·h,
sends the samples of time j·h (measured in the previous iteration, so never before their
time: a sensor's samples leave when they are taken), drains the socket, hands the command
received to the subscriber (its forced update: the command counts from this step on),
checks the watchdog, and steps the plant from j·h to (j+1)·h. So every wrench sample goes
out at the sensor's rate, as it is taken, and a command is applied from the first plant step
that starts after it arrived: the one-process diagram's one step of delay when it arrives
within a step. A longer loop period (several steps per iteration) would batch the samples
and delay the commands by up to that period; a shorter one does not exist (the plant is
discrete at h).

Watchdog: no command received for COMMAND_TIMEOUT (100 ms, five control periods: the
first counted from the start) latches the gate: zero joint velocity from that step on,
COMMAND_TIMEOUT in the station's status (logged as bridge_status) and sent to the
controller as an EVENT; the station then runs LINGER more (the arm coming to rest, in the
log) and ends.
"""

import dataclasses
import json
import math
import os
import sys
import time
from typing import Dict, List, Optional

import numpy as np
from drake import lcmt_force_torque, lcmt_panda_command, lcmt_panda_status
from pydrake.common import RandomGenerator
from pydrake.manipulation import PandaCommandReceiver, PandaControlMode, PandaStatusSender
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder, TriggerType
from pydrake.systems.lcm import LcmPublisherSystem, LcmSubscriberSystem
from pydrake.systems.primitives import ConstantVectorSource, Demultiplexer, LogVectorOutput

from drake_polish.bridge import wire
from drake_polish.bridge.inject import SendFaults, parse_faults
from drake_polish.bridge.messages import decode_command, decode_log, forward, memq_bus
from drake_polish.bridge.pacing import Pacer, raise_priority
from drake_polish.bridge.stats import StreamStats
from drake_polish.bridge.systems import BridgeGate, ForceTorqueSender
from drake_polish.cell import BASE_FRAME, PLATE_MODEL, TCP_FRAME
from drake_polish.diagram import STATION_SIGNALS
from drake_polish.scenario import PolishingScenario, PreparedScenario
from drake_polish.station import MakePolishingStation
from drake_polish.systems.ground_truth import GroundTruth
from drake_polish.systems.supervisor import AbortReason

COMMAND_TIMEOUT = 0.1
LINGER = 0.5            # run on after the watchdog fired, the arm coming to rest (s)
END_WAIT = 0.05         # at the end, wait this long for the controller's last tick (s)


@dataclasses.dataclass
class StationOptions:
    """How the station process runs (the `station` command's flags)."""
    serve: str = "127.0.0.1:7700"
    duration: Optional[float] = None
    inject: List[str] = dataclasses.field(default_factory=list)
    wait: float = 60.0


@dataclasses.dataclass
class StationProcessDiagram:
    diagram: object
    station: object
    plant: object
    gate: BridgeGate
    command_subscriber: object
    publishers: list
    loggers: Dict[str, object]


def MakeStationProcessDiagram(scenario: PolishingScenario, prepared: PreparedScenario,
                              lcm) -> StationProcessDiagram:
    """The station and its LCM wiring (see the module docstring)."""
    h = scenario.station.plant.time_step
    T = scenario.controller.period
    builder = DiagramBuilder()
    # The station first: the random sources draw their seeds in the same order as in
    # MakePolishingDiagram, so that the noise is the one-process run's.
    station = builder.AddSystem(MakePolishingStation(
        scenario.station, None, 1.0 / scenario.recording_fps, prepared.station))
    plant = station.GetSubsystemByName("plant")
    n = len(prepared.q_initial)
    arm = builder.AddNamedSystem("arm_state_split", Demultiplexer([n, n]))
    builder.Connect(station.GetOutputPort("arm_state"), arm.get_input_port())

    subscriber = builder.AddNamedSystem("command_subscriber", LcmSubscriberSystem.Make(
        wire.COMMAND, lcmt_panda_command, lcm, use_cpp_serializer=True))
    receiver = builder.AddNamedSystem("command_receiver", PandaCommandReceiver(
        n, PandaControlMode.kVelocity))
    builder.Connect(subscriber.get_output_port(), receiver.GetInputPort("lcmt_panda_command"))
    builder.Connect(arm.get_output_port(0), receiver.GetInputPort("position_measured"))
    gate = builder.AddNamedSystem("bridge_gate", BridgeGate(n))
    builder.Connect(receiver.get_output_port(), gate.GetInputPort("command"))
    builder.Connect(gate.GetOutputPort("command_gated"), station.GetInputPort("qdot_command"))

    triggers = {TriggerType.kPeriodic, TriggerType.kForced}
    sender = builder.AddNamedSystem("status_sender", PandaStatusSender(n))
    zeros = builder.AddNamedSystem("unmeasured", ConstantVectorSource(np.zeros(n)))
    for name in ("position_commanded", "velocity_commanded", "acceleration_commanded",
                 "torque_commanded", "torque_measured", "torque_external"):
        builder.Connect(zeros.get_output_port(), sender.GetInputPort(name))
    builder.Connect(arm.get_output_port(0), sender.GetInputPort("position_measured"))
    builder.Connect(arm.get_output_port(1), sender.GetInputPort("velocity_measured"))
    status_publisher = builder.AddNamedSystem("status_publisher", LcmPublisherSystem.Make(
        wire.STATUS, lcmt_panda_status, lcm, publish_period=h, use_cpp_serializer=True,
        publish_triggers=triggers))
    builder.Connect(sender.get_output_port(), status_publisher.get_input_port())
    ft = builder.AddNamedSystem("wrench_sender", ForceTorqueSender())
    builder.Connect(station.GetOutputPort("wrench"), ft.get_input_port())
    wrench_publisher = builder.AddNamedSystem("wrench_publisher", LcmPublisherSystem.Make(
        wire.WRENCH, lcmt_force_torque, lcm, publish_period=h, publish_triggers=triggers))
    builder.Connect(ft.get_output_port(), wrench_publisher.get_input_port())

    truth = builder.AddNamedSystem("ground_truth", GroundTruth(
        plant, plant.GetFrameByName(TCP_FRAME), plant.GetBodyByName(PLATE_MODEL),
        prepared.station.surface))
    builder.Connect(station.GetOutputPort("body_poses"), truth.GetInputPort("body_poses"))
    builder.Connect(station.GetOutputPort("wrench_true"), truth.GetInputPort("wrench_true"))
    ports = {name: station.GetOutputPort(port) for name, port in STATION_SIGNALS.items()}
    ports["truth"] = truth.GetOutputPort("truth")
    # What the station applied (the gate's output), and its watchdog's status.
    ports["qdot_applied"] = gate.GetOutputPort("command_gated")
    ports["bridge_status"] = gate.GetOutputPort("status")
    loggers = {}
    for name, port in ports.items():
        loggers[name] = LogVectorOutput(port, builder, T)
        loggers[name].set_name(f"log_{name}")
    diagram = builder.Build()
    diagram.set_name("station_process")
    return StationProcessDiagram(diagram, station, plant, gate, subscriber,
                                 [status_publisher, wrench_publisher], loggers)


@dataclasses.dataclass
class StationOutcome:
    """What the station process produced.

    Attributes:
        times, log: its loggers' samples (station signals, truth, qdot_applied,
            bridge_status), by log name.
        controller_times, controller_log: the controller's logged outputs received
            (POLISH_CONTROLLER_LOG), by port name (rows x messages), at their tick times.
        report: the station's side of bridge.json.
        X_W_base, X_W_part: the arm base's and the part's poses in the world (4x4).
    """
    times: np.ndarray
    log: Dict[str, np.ndarray]
    controller_times: np.ndarray
    controller_log: Dict[str, np.ndarray]
    report: dict
    X_W_base: np.ndarray
    X_W_part: np.ndarray

    def save(self, path):
        arrays = {"times": self.times, "controller_times": self.controller_times,
                  "X_W_base": self.X_W_base, "X_W_part": self.X_W_part,
                  "report": np.frombuffer(json.dumps(self.report).encode(), dtype=np.uint8)}
        arrays.update({f"station/{k}": v for k, v in self.log.items()})
        arrays.update({f"controller/{k}": v for k, v in self.controller_log.items()})
        np.savez_compressed(path, **arrays)

    @staticmethod
    def load(path) -> "StationOutcome":
        with np.load(path) as data:
            log = {k.split("/", 1)[1]: data[k] for k in data.files if k.startswith("station/")}
            controller = {k.split("/", 1)[1]: data[k] for k in data.files
                          if k.startswith("controller/")}
            return StationOutcome(data["times"], log, data["controller_times"], controller,
                                  json.loads(data["report"].tobytes().decode()),
                                  data["X_W_base"], data["X_W_part"])


def run_station(scenario: PolishingScenario, prepared: PreparedScenario,
                options: StationOptions, stream=sys.stdout) -> StationOutcome:
    """Serves one controller for one run (see the module docstring); prints
    `station: serving on HOST:PORT` on `stream` when it listens."""
    faults = SendFaults(parse_faults(options.inject), "station", scenario.seed + 2)
    host, port = wire.parse_address(options.serve)
    link = wire.UdpLink((host, port), send_filter=faults.decide)
    try:
        return _serve(scenario, prepared, options, faults, link, stream)
    finally:
        link.close()


def _serve(scenario, prepared, options, faults, link, stream) -> StationOutcome:
    h = scenario.station.plant.time_step
    duration = scenario.duration if options.duration is None else options.duration
    lcm = memq_bus()
    forward(lcm, (wire.STATUS, wire.WRENCH), link.send)
    built = MakeStationProcessDiagram(scenario, prepared, lcm)
    simulator = Simulator(built.diagram)
    ApplySimulatorConfig(scenario.simulator, simulator)
    simulator.set_target_realtime_rate(0.0)   # the loop paces it
    context = simulator.get_mutable_context()
    built.diagram.SetRandomContext(context, RandomGenerator(scenario.seed))
    subscriber_context = built.command_subscriber.GetMyMutableContextFromRoot(context)
    gate_context = built.gate.GetMyMutableContextFromRoot(context)
    publisher_contexts = [(p, p.GetMyContextFromRoot(context)) for p in built.publishers]
    simulator.Initialize()
    host, port = link.address
    print(f"station: serving on {host}:{port}", file=stream, flush=True)

    def publish_now():
        for publisher, publisher_context in publisher_contexts:
            publisher.ForcedPublish(publisher_context)
        lcm.HandleSubscriptions(0)

    # The handshake: every HELLO gets the station's INFO and its samples at t = 0; the
    # clock starts at START.
    info = {"scenario": scenario.name, "sensor_period": h, "status_period": h,
            "duration": duration, "num_joints": len(prepared.q_initial), "pid": os.getpid()}
    deadline = time.monotonic() + options.wait
    lcm.HandleSubscriptions(0)   # drop the initialization's publishes: no peer yet
    started = False
    while not started:
        if time.monotonic() > deadline:
            raise TimeoutError(f"no controller came within {options.wait:g} s")
        for d in link.poll():
            if d.channel == wire.HELLO:
                link.send_control(wire.INFO, info)
                publish_now()
            elif d.channel == wire.START:
                started = True
        time.sleep(0.001)

    scheduling = raise_priority(realtime=False)
    streams = {wire.COMMAND: StreamStats("command"), wire.CONTROLLER_LOG: StreamStats("log")}
    controller_log: Dict[float, dict] = {}
    command_delays, events = [], []
    pacer = Pacer(time.monotonic(), h, tolerance=h / 2)
    last_command = pacer.start
    latched_at, ended_by, t_last_command = None, None, None
    t_bye = math.inf
    steps = int(round(duration / h))
    pending_commands = []
    j = 0
    while True:
        if j > 0:
            pacer.wait()
        t = j * h
        faults.at(t)
        if j == 0:
            publish_now()          # the samples at t = 0, now that the clock runs
        datagrams = link.poll()
        for d in datagrams:
            if d.channel in wire.CONTROL:
                if d.channel == wire.BYE:
                    # The controller's last tick: run to its time (a late station may not
                    # be there yet), then end.
                    t_bye = min(t_bye, float(wire.read_control(d.payload).get("t", t)))
                continue
            if d.channel in streams:
                streams[d.channel].add(d.seq, d.sent, d.arrived, d.read)
            if d.channel == wire.COMMAND:
                last_command = max(last_command, d.arrived)
                t_command = decode_command(d.payload)[0]
                pending_commands.append(t_command)
                t_last_command = t_command
                lcm.Publish(d.channel, d.payload)
            elif d.channel == wire.CONTROLLER_LOG:
                t_log, values = decode_log(d.payload)
                controller_log[round(t_log, 6)] = values
        lcm.HandleSubscriptions(0)  # sends this step's samples; hands over the commands
        built.command_subscriber.ExecuteForcedEvents(subscriber_context)
        # Each command counts from the step that starts now (its delay in plant time).
        command_delays += [t - tc for tc in pending_commands]
        pending_commands = []
        if latched_at is None and time.monotonic() - last_command > COMMAND_TIMEOUT:
            latched_at = t
            built.gate.latch(gate_context, AbortReason.COMMAND_TIMEOUT, t)
            since = (time.monotonic() - last_command)
            events.append({"side": "station", "reason": "COMMAND_TIMEOUT", "t": t,
                           "silent_s": since, "last_command_t": t_last_command})
            link.send_control(wire.EVENT, events[-1])
        if t >= t_bye - 1e-9:
            ended_by = "controller"
        if j >= steps or ended_by is not None or (
                latched_at is not None and t - latched_at >= LINGER - 1e-9):
            break
        simulator.AdvanceTo((j + 1) * h)
        pacer.next()
        j += 1
    if ended_by is None:
        ended_by = "watchdog" if latched_at is not None else "duration"
        # The controller's tick at the last time: its log comes a moment after.
        wait_until = time.monotonic() + END_WAIT
        while time.monotonic() < wait_until and ended_by == "duration":
            for d in link.poll():
                if d.channel == wire.CONTROLLER_LOG:
                    streams[d.channel].add(d.seq, d.sent, d.arrived, d.read)
                    t_log, values = decode_log(d.payload)
                    controller_log[round(t_log, 6)] = values
                elif d.channel == wire.BYE:
                    wait_until = 0
            time.sleep(0.0005)
    link.send_control(wire.BYE, {"t": j * h})
    outcome = _outcome(built, context, controller_log, streams, command_delays, events,
                       pacer, link, faults, j * h, ended_by, latched_at, h)
    outcome.report["scheduling"] = scheduling
    return outcome


def _outcome(built, context, controller_log, streams, command_delays, events, pacer, link,
             faults, t_end, ended_by, latched_at, h) -> StationOutcome:
    times, log = np.zeros(0), {}
    for name, logger in built.loggers.items():
        data = logger.FindLog(context)
        log[name] = data.data().copy()
        times = data.sample_times().copy()
    controller_times = np.array(sorted(controller_log))
    ports = sorted({p for values in controller_log.values() for p in values})
    controller = {}
    for port in ports:
        rows = [controller_log[t][port] for t in controller_times if port in controller_log[t]]
        if len(rows) == controller_times.size:
            controller[port] = np.array(rows).T
    delays = np.asarray(command_delays)
    plant = built.plant
    plant_context = plant.GetMyContextFromRoot(context)
    X_W_base = plant.GetFrameByName(BASE_FRAME).CalcPoseInWorld(plant_context).GetAsMatrix4()
    X_W_part = plant.GetBodyByName(PLATE_MODEL).EvalPoseInWorld(plant_context).GetAsMatrix4()
    report = {
        "side": "station", "pid": os.getpid(), "t_end": t_end, "ended_by": ended_by,
        "t_watchdog": latched_at, "loop_period_s": h,
        "deadlines": pacer.lateness.summary(),
        "received": {s.name: s.summary() for s in streams.values()},
        "command_delay_ms": {
            "p50": float(np.percentile(delays, 50) * 1e3) if delays.size else None,
            "p99": float(np.percentile(delays, 99) * 1e3) if delays.size else None,
            "max": float(delays.max() * 1e3) if delays.size else None,
            "one_process_ms": h * 1e3},
        "command_timeout_s": COMMAND_TIMEOUT,
        "link": link.counters(),
        "watchdog_events": events,
        "faults": [f.spec() for f in faults.faults],
    }
    return StationOutcome(times, log, controller_times, controller, report, X_W_base,
                          X_W_part)
