"""The controller process: MakePolishingController alone, at its period, against a station
(or a robot) over the bridge.

    drake-polish controller SCENARIO --station 127.0.0.1:PORT
    python -m drake_polish.bridge.controller_side SCENARIO --station 127.0.0.1:PORT

It imports none of the simulator (no drake_polish.scenario, station, part, start,
toolpath, diagram, experiments): the scenario file is read as plain data and only the
sections the controller needs are typed and checked (controller, reference, supervisor,
faults). What the simulator knows comes from the other side: q_initial is the first arm
state received (as on a robot); the sensor period, the duration and the station's plant
step come in the station's INFO reply.

The process diagram (Drake's LCM systems on an in-process memq bus):

    LcmSubscriberSystem(POLISH_STATUS) -> PandaStatusReceiver -> [q; q̇] -> arm_state
    WrenchPlayback(POLISH_WRENCH) -> wrench         (both into MakePolishingController)
    qdot_command -> BridgeGate -> PandaCommandSender -> LcmPublisherSystem(POLISH_COMMAND)
    controller.status, gate.status -> StatusOverlay -> status

The loop, one iteration per control tick k at wall time t0 + k·T (pacing.Pacer): drain
the socket into the bus without blocking, hand the bus's messages to the subscribers, check
the watchdogs, play the new wrench samples back one per sensor period, advance the diagram
to k·T and do the tick's update (Simulator.AdvancePendingEvents), publish the command
(forced) and send it, then the tick's logged values (POLISH_CONTROLLER_LOG).

Watchdogs: a wrench or an arm state older than `stale_timeout` (100 ms: five periods) at a
tick latches STALE_INPUT; `max_late` late ticks in a row (a tick starting more than T/4
after its deadline) latch OVERRUN; the station's COMMAND_TIMEOUT event is latched too.
Latched, the process stops advancing its diagram's Context (every integrator, filter and
adaptive gain keeps the value it had: none winds up), sends zero velocity (the gate), and
ends: at once for OVERRUN and COMMAND_TIMEOUT, after LINGER of zeros for STALE_INPUT.
"""

import argparse
import dataclasses
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import List, Optional

import numpy as np
from drake import lcmt_panda_command, lcmt_panda_status
from pydrake.common import RandomGenerator
from pydrake.manipulation import PandaCommandSender, PandaControlMode, PandaStatusReceiver
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, TriggerType
from pydrake.systems.lcm import LcmPublisherSystem, LcmSubscriberSystem
from pydrake.systems.primitives import Multiplexer

from drake_polish.bridge import wire
from drake_polish.bridge.args import DEFAULT_MAX_LATE, DEFAULT_PHASE, add_controller_arguments
from drake_polish.bridge.inject import SendFaults, parse_faults
from drake_polish.bridge.messages import decode_status, forward, log_message, memq_bus
from drake_polish.bridge.pacing import Pacer, raise_priority
from drake_polish.bridge.stats import StreamStats
from drake_polish.bridge.systems import BridgeGate, StatusOverlay, WrenchPlayback
from drake_polish.cell import MakeArmPlant, arm_joints
from drake_polish.config_io import data_kind, read_scenario_data, typed_from_data
from drake_polish.controller import (LOGGED_OUTPUTS, ControllerConfig,
                                     MakePolishingController, PolishingControllerConfig)
from drake_polish.errors import (ConfigError, DrakePolishError, ScenarioError, UsageError,
                                 join_key, prefixed)
from drake_polish.model_paths import scenarios_dir
from drake_polish.systems.reference import PLANNED_SHAPES, ReferencePathConfig
from drake_polish.systems.sensor_faults import FaultsConfig
from drake_polish.systems.supervisor import AbortReason, SupervisorConfig, SupervisorStatus
from drake_polish.systems.timing import TickTimer

# Watchdogs and pacing (s).
STALE_TIMEOUT = 0.1
LINGER = 0.3              # zeros sent after STALE_INPUT before the process ends
PHASE = DEFAULT_PHASE
HELLO_INTERVAL = 0.1


@dataclasses.dataclass
class ControllerScenario:
    """What the controller process reads of a scenario file (plain data but these four
    sections, typed and checked).

    Attributes:
        name, seed, duration: the scenario's.
        controller, reference, supervisor, faults: its typed sections.
        plant_time_step: station.plant.time_step if the file sets it (s), else None.
        source: the file.
    """
    name: str
    seed: int
    duration: float
    controller: ControllerConfig
    reference: ReferencePathConfig
    supervisor: SupervisorConfig
    faults: FaultsConfig
    plant_time_step: Optional[float]
    source: str


SECTIONS = (("controller", ControllerConfig), ("reference", ReferencePathConfig),
            ("supervisor", SupervisorConfig), ("faults", FaultsConfig))


def resolve_scenario_file(name) -> Path:
    """A scenario path as given, or the name of a shipped one (UsageError if neither)."""
    path = Path(str(name))
    if path.is_file():
        return path
    for candidate in (scenarios_dir() / str(name), scenarios_dir() / f"{name}.yaml"):
        if candidate.is_file():
            return candidate
    shipped = sorted(p.stem for p in scenarios_dir().glob("*.yaml"))
    raise UsageError(f"no such scenario file (shipped scenarios: {', '.join(shipped)})",
                     file=str(name))


def load_controller_scenario(path) -> ControllerScenario:
    """Reads the controller's sections of a polishing scenario file (ScenarioError naming
    the file and the key, e.g. controller.period, if one cannot be used). Planned reference
    shapes are refused: their path is planned over the part, which is the simulator's."""
    path = Path(path)
    source = str(path)
    data = read_scenario_data(path)
    kind = data_kind(data, source)
    if kind != "polishing":
        raise ScenarioError(f"{kind!r} is not a polishing scenario", file=source, key="kind",
                            value=kind)
    typed = {}
    for key, schema in SECTIONS:
        section = data.get(key) or {}
        try:
            typed[key] = typed_from_data(section, schema, source)
        except ScenarioError as error:
            raise ScenarioError(error.reason, file=source, key=join_key(key, error.key),
                                value=error.value) from error
        try:
            with prefixed(key):
                if key == "controller":
                    typed[key].validate(len(arm_joints(MakeArmPlant())))
                else:
                    typed[key].validate()
        except ConfigError as error:
            raise ScenarioError(error.reason, file=source, key=error.key,
                                value=error.value) from error
    shape = typed["reference"].shape
    if shape in PLANNED_SHAPES:
        raise ScenarioError(f"shape {shape} is planned over the part by the simulator "
                            f"(drake_polish.toolpath): the controller process runs the "
                            f"circle and the point only", file=source, key="reference.shape",
                            value=shape)
    step = ((data.get("station") or {}).get("plant") or {}).get("time_step")
    duration = data.get("duration", 20.0)
    seed = data.get("seed", 0)
    if not (isinstance(duration, (int, float)) and duration > 0 and math.isfinite(duration)):
        raise ScenarioError(f"{duration!r} must be a finite number > 0 s", file=source,
                            key="duration", value=duration)
    if not (isinstance(seed, int) and 0 <= seed < 2 ** 32):
        raise ScenarioError(f"{seed!r} must be a whole number in [0, 2^32)", file=source,
                            key="seed", value=seed)
    return ControllerScenario(name=str(data.get("name", path.stem)), seed=seed,
                              duration=float(duration), plant_time_step=step, source=source,
                              **typed)


def check_rates(scenario: ControllerScenario, sensor_period: float):
    """The control period against the sensor's, and the filter's cutoff against its rate
    (ScenarioError naming the key)."""
    Ts = scenario.controller.period
    ratio = Ts / sensor_period
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise ScenarioError(f"{Ts!r} is not a whole multiple of the sensor period "
                            f"{sensor_period:g} s", file=scenario.source,
                            key="controller.period", value=Ts)
    cutoff = scenario.controller.sensor_filter.cutoff_hz
    if not 0 < cutoff < 0.5 / sensor_period:
        raise ScenarioError(f"{cutoff!r} must lie in (0, {0.5 / sensor_period:g}) Hz, below "
                            f"the Nyquist frequency of the sensor's {sensor_period:g} s "
                            f"period", file=scenario.source,
                            key="controller.sensor_filter.cutoff_hz", value=cutoff)


@dataclasses.dataclass
class ControllerProcessDiagram:
    """The controller process's diagram and handles to its parts."""
    diagram: object
    controller: object
    status_subscriber: object
    playback: WrenchPlayback
    gate: BridgeGate
    publisher: object
    overlay: object


def MakeControllerProcessDiagram(scenario: ControllerScenario, q_initial, sensor_period: float,
                                 lcm) -> ControllerProcessDiagram:
    """The controller and its LCM wiring (see the module docstring)."""
    config = PolishingControllerConfig(
        controller=scenario.controller, reference=scenario.reference,
        supervisor=scenario.supervisor, faults=scenario.faults,
        q_initial=[float(q) for q in q_initial], sensor_period=sensor_period)
    builder = DiagramBuilder()
    controller = builder.AddSystem(MakePolishingController(config))
    n = len(q_initial)
    subscriber = builder.AddNamedSystem("status_subscriber", LcmSubscriberSystem.Make(
        wire.STATUS, lcmt_panda_status, lcm, use_cpp_serializer=True))
    receiver = builder.AddNamedSystem("status_receiver", PandaStatusReceiver(n))
    builder.Connect(subscriber.get_output_port(), receiver.get_input_port())
    arm_state = builder.AddNamedSystem("arm_state", Multiplexer([n, n]))
    builder.Connect(receiver.GetOutputPort("position_measured"), arm_state.get_input_port(0))
    builder.Connect(receiver.GetOutputPort("velocity_measured"), arm_state.get_input_port(1))
    builder.Connect(arm_state.get_output_port(), controller.GetInputPort("arm_state"))
    playback = builder.AddNamedSystem("wrench_playback", WrenchPlayback(
        lcm, wire.WRENCH, sensor_period))
    builder.Connect(playback.get_output_port(), controller.GetInputPort("wrench"))
    gate = builder.AddNamedSystem("bridge_gate", BridgeGate(n))
    builder.Connect(controller.GetOutputPort("qdot_command"), gate.GetInputPort("command"))
    sender = builder.AddNamedSystem("command_sender", PandaCommandSender(
        n, PandaControlMode.kVelocity))
    builder.Connect(gate.GetOutputPort("command_gated"), sender.get_input_port())
    publisher = builder.AddNamedSystem("command_publisher", LcmPublisherSystem.Make(
        wire.COMMAND, lcmt_panda_command, lcm, use_cpp_serializer=True,
        publish_triggers={TriggerType.kForced}))
    builder.Connect(sender.get_output_port(), publisher.get_input_port())
    overlay = builder.AddNamedSystem("status_overlay", StatusOverlay())
    builder.Connect(controller.GetOutputPort("status"), overlay.GetInputPort("supervisor_status"))
    builder.Connect(gate.GetOutputPort("status"), overlay.GetInputPort("gate_status"))
    builder.ExportOutput(overlay.get_output_port(), "status")
    builder.ExportOutput(gate.GetOutputPort("command_gated"), "qdot_command")
    diagram = builder.Build()
    diagram.set_name("controller_process")
    return ControllerProcessDiagram(diagram, controller, subscriber, playback, gate,
                                    publisher, overlay)


class HandshakeError(DrakePolishError):
    """No station answered (or it answered nonsense)."""


def _handshake(link: wire.UdpLink, wait: float):
    """HELLO until the station's INFO and a first arm state come: (info, q)."""
    deadline = time.monotonic() + wait
    info, q, last_hello = None, None, -math.inf
    while time.monotonic() < deadline:
        if time.monotonic() - last_hello >= HELLO_INTERVAL:
            link.send_control(wire.HELLO, {"pid": os.getpid()})
            last_hello = time.monotonic()
        for d in link.poll():
            if d.channel == wire.INFO:
                info = wire.read_control(d.payload)
            elif d.channel == wire.STATUS:
                q = decode_status(d.payload)[1]
            elif d.channel == wire.BYE:
                raise HandshakeError("the station ended before the run started")
        if info is not None and q is not None:
            return info, q
        time.sleep(0.002)
    raise HandshakeError(f"no station answered at {link.peer[0]}:{link.peer[1]} within "
                         f"{wait:g} s (is `drake-polish station ... --serve` running?)")


@dataclasses.dataclass
class ControllerOptions:
    """How the controller process runs (the `controller` command's flags)."""
    station: str = "127.0.0.1:7700"
    duration: Optional[float] = None
    inject: List[str] = dataclasses.field(default_factory=list)
    max_late: int = DEFAULT_MAX_LATE
    wait: float = 30.0
    report: Optional[str] = None
    phase: float = PHASE


def run_controller(scenario: ControllerScenario, options: ControllerOptions,
                   stream=sys.stderr, link=None) -> dict:
    """Runs the controller process to its end; returns its report (bridge.json's
    controller part) and writes it to options.report if given. link: what to talk over
    (default a UdpLink to options.station; drake_polish.robots.sawyer.SawyerLink for a
    Sawyer)."""
    faults = SendFaults(parse_faults(options.inject), "controller", scenario.seed + 1)
    if link is None:
        host, port = wire.parse_address(options.station)
        link = wire.UdpLink((host, 0), peer=(host, port), send_filter=faults.decide)
    try:
        return _run(scenario, options, faults, link, stream)
    finally:
        link.close()


def _run(scenario, options, faults, link, stream) -> dict:
    info, q_initial = _handshake(link, options.wait)
    sensor_period = float(info["sensor_period"])
    if scenario.plant_time_step is not None and \
            abs(float(scenario.plant_time_step) - sensor_period) > 1e-12:
        print(f"controller: the station's sensor period {sensor_period:g} s differs from "
              f"the file's station.plant.time_step {scenario.plant_time_step}: using the "
              f"station's", file=stream)
    check_rates(scenario, sensor_period)
    duration = float(info.get("duration", scenario.duration))
    if options.duration is not None:
        duration = min(duration, options.duration)
    lcm = memq_bus()
    forward(lcm, (wire.COMMAND, wire.CONTROLLER_LOG), link.send)
    built = MakeControllerProcessDiagram(scenario, q_initial, sensor_period, lcm)
    simulator = Simulator(built.diagram)
    context = simulator.get_mutable_context()
    built.diagram.SetRandomContext(context, RandomGenerator(scenario.seed))
    controller_context = built.controller.GetMyContextFromRoot(context)
    subscriber_context = built.status_subscriber.GetMyMutableContextFromRoot(context)
    gate_context = built.gate.GetMyMutableContextFromRoot(context)
    publisher_context = built.publisher.GetMyContextFromRoot(context)
    status_port = built.diagram.GetOutputPort("status")
    command_port = built.diagram.GetOutputPort("qdot_command")
    logged_ports = [(name, built.controller.GetOutputPort(name)) for name in LOGGED_OUTPUTS]
    T = scenario.controller.period
    timer = TickTimer(T)

    # Start: forget the handshake's samples, ask the station to start its clock, and take
    # the first arm state after that as tick 0's.
    link.poll()
    scheduling = raise_priority()
    link.send_control(wire.START, {"pid": os.getpid()})
    first, pending = _first_status(link, options.wait)
    # The diagram's clock is the station's, shifted by a whole number of periods (none with
    # drake-polish station, whose clock starts at START); tick 0 is due PHASE after the
    # samples of its time arrive (the first one received says when that is: the kernel's
    # receive time, which does not depend on when this process got to read it).
    t_first = decode_status(first.payload)[0]
    t_offset = math.floor(t_first / T + 1e-9) * T
    built.playback.time_offset = t_offset
    streams = {wire.STATUS: StreamStats("status"), wire.WRENCH: StreamStats("wrench")}
    newest = {wire.STATUS: 0.0}
    pacer = Pacer(first.arrived - (t_first - t_offset) + options.phase, T,
                  tolerance=T / 4)
    ticks = int(round(duration / T))
    events, tick_work, status_on_time, status_ages = [], [], 0, []
    frozen_at, frozen_reason, station_ended = None, None, False
    t_stop = duration
    supervisor_abort = None
    k = 0
    with timer.installed():
        while k <= ticks:
            pacer.wait()
            woke = time.monotonic()
            t = k * T
            faults.at(t)
            datagrams = pending + link.poll()
            pending = []
            for d in datagrams:
                if d.channel in wire.CONTROL:
                    if d.channel == wire.BYE:
                        station_ended = True
                    elif d.channel == wire.EVENT:
                        event = wire.read_control(d.payload)
                        events.append(dict(event, side="station"))
                        if event.get("reason") == AbortReason.COMMAND_TIMEOUT.name and \
                                frozen_at is None:
                            built.gate.latch(gate_context, AbortReason.COMMAND_TIMEOUT, t)
                            frozen_at, frozen_reason = t, AbortReason.COMMAND_TIMEOUT
                    continue
                if d.channel in streams:
                    streams[d.channel].add(d.seq, d.sent, d.arrived, d.read)
                if d.channel == wire.STATUS:
                    newest[wire.STATUS] = max(newest[wire.STATUS],
                                              decode_status(d.payload)[0] - t_offset)
                lcm.Publish(d.channel, d.payload)
            lcm.HandleSubscriptions(0)
            built.status_subscriber.ExecuteForcedEvents(subscriber_context)
            status_ages.append(t - newest[wire.STATUS])
            if abs(newest[wire.STATUS] - t) < 1e-9:
                status_on_time += 1
            # The watchdogs (the first to fire latches; the diagram is frozen from then on).
            if frozen_at is None:
                ages = {"status": t - newest[wire.STATUS],
                        "wrench": t - max(built.playback.newest_time, 0.0)}
                stale = {name: age for name, age in ages.items() if age > STALE_TIMEOUT + 1e-9}
                if stale:
                    frozen_at, frozen_reason = t, AbortReason.STALE_INPUT
                    events.append({"side": "controller", "reason": "STALE_INPUT", "t": t,
                                   "age_s": stale})
                elif pacer.lateness.late_in_a_row >= options.max_late:
                    frozen_at, frozen_reason = t, AbortReason.OVERRUN
                    events.append({"side": "controller", "reason": "OVERRUN", "t": t,
                                   "late_in_a_row": pacer.lateness.late_in_a_row})
                if frozen_at is not None:
                    built.gate.latch(gate_context, frozen_reason, t)
            if frozen_at is None:
                built.playback.schedule(t)
                if k == 0:
                    simulator.Initialize()
                else:
                    simulator.AdvanceTo(t)
            # The tick's logged values are those before its update, as a VectorLogSink samples
            # them in one process (and the status shows a watchdog latched now).
            values = {name: port.Eval(controller_context).copy() for name, port in logged_ports}
            values["qdot_command"] = command_port.Eval(context).copy()
            values["status"] = status_port.Eval(context).copy()
            if frozen_at is None:
                simulator.AdvancePendingEvents()
            # The command after the tick's update (zeros once a watchdog latched).
            built.publisher.ForcedPublish(publisher_context)
            lcm.HandleSubscriptions(0)
            tick_work.append(time.monotonic() - woke)
            lcm.Publish(wire.CONTROLLER_LOG, log_message(t + t_offset, values).encode())
            lcm.HandleSubscriptions(0)
            status = SupervisorStatus(status_port.Eval(context))
            if supervisor_abort is None and status.aborted and frozen_at is None:
                supervisor_abort = float(status.t_abort)
                t_stop = min(duration, supervisor_abort + scenario.supervisor.stop_duration + 0.2)
                ticks = min(ticks, int(math.ceil(t_stop / T - 1e-9)))
            if station_ended:
                break
            if frozen_at is not None and (frozen_reason != AbortReason.STALE_INPUT
                                          or t - frozen_at >= LINGER - 1e-9):
                break
            pacer.next()
            k += 1
    link.send_control(wire.BYE, {"t": k * T})
    final = SupervisorStatus(status_port.Eval(context))
    reason = AbortReason(int(final.reason)) if final.aborted else AbortReason.NONE
    report = {
        "side": "controller",
        "pid": os.getpid(),
        "status": ("stopped" if frozen_reason is not None else
                   "aborted" if final.aborted else
                   "station_ended" if station_ended and k < ticks else "completed"),
        "reason": reason.name,
        "reason_message": reason.message,
        "t_abort": float(final.t_abort) if final.aborted else None,
        "t_end": k * T,
        "ticks": k + 1 if not station_ended else k,
        "period_s": T,
        "sensor_period_s": sensor_period,
        "phase_ms": options.phase * 1e3,
        "scheduling": scheduling,
        "q_initial": [float(v) for v in q_initial],
        "time_offset_s": t_offset,
        "status_on_time_fraction": status_on_time / max(1, k + 1),
        "status_age_ms": _summary_ms(status_ages, (1, 50, 99)),
        "deadlines": pacer.lateness.summary(),
        "tick_work_ms": _summary_ms(tick_work),
        "controller_tick_us_median": timer.median_us(),
        "max_late": options.max_late,
        "stale_timeout_s": STALE_TIMEOUT,
        "received": {s.name: s.summary() for s in streams.values()},
        "wrench_playback": built.playback.counters(),
        "link": link.counters(),
        "watchdog_events": events,
        "faults": [f.spec() for f in faults.faults],
    }
    if options.report:
        Path(options.report).write_text(json.dumps(report, indent=2) + "\n")
    return report


def _first_status(link, wait):
    """The first arm state after START, and everything received with it (in order)."""
    deadline = time.monotonic() + wait
    while time.monotonic() < deadline:
        received = link.poll()
        for i, d in enumerate(received):
            if d.channel == wire.STATUS:
                return d, received[i:]
            if d.channel == wire.BYE:
                raise HandshakeError("the station ended before the run started")
        time.sleep(0.0001)
    raise HandshakeError(f"the station did not start within {wait:g} s")


def _summary_ms(values, points=(50, 99)):
    values = np.asarray(values)
    out = {f"p{p}": float(np.percentile(values, p) * 1e3) if values.size else None
           for p in points}
    out["max"] = float(values.max() * 1e3) if values.size else None
    return out


# ---------------------------------------------------------------------------------------
# The command line (`drake-polish controller`, or `python -m drake_polish.bridge.controller_side`
# which loads nothing of the simulator, not even the CLI module).

# Exit status of a controller stopped by a watchdog (STALE_INPUT, OVERRUN, COMMAND_TIMEOUT).
EXIT_WATCHDOG = 3


def controller_main(args, stream=sys.stderr) -> int:
    """The `controller` command: runs, prints one line, returns the exit status."""
    if args.max_late < 1:
        raise UsageError(f"{args.max_late} must be a whole number >= 1", key="--max-late",
                         value=args.max_late)
    if args.duration is not None and not (args.duration > 0 and math.isfinite(args.duration)):
        raise UsageError(f"{args.duration} must be a finite number > 0 s", key="--duration",
                         value=args.duration)
    if not (args.wait > 0 and math.isfinite(args.wait)):
        raise UsageError(f"{args.wait} must be a finite number > 0 s", key="--wait",
                         value=args.wait)
    if not (0 <= args.phase_ms < 1e3 and math.isfinite(args.phase_ms)):
        raise UsageError(f"{args.phase_ms} must be a number of ms in [0, 1000)",
                         key="--phase-ms", value=args.phase_ms)
    parse_faults(args.inject)
    if (args.station is None) == (args.sawyer is None):
        raise UsageError("give one of --station HOST:PORT (drake-polish station) and "
                         "--sawyer HOST:PORT (a Sawyer's rosbridge)", key="--station")
    if args.station is None and args.inject:
        raise UsageError("--inject is the UDP bridge's (--station)", key="--inject")
    if args.station is not None and (args.wrench_topic or args.sensor_period):
        raise UsageError("--wrench-topic and --sensor-period go with --sawyer",
                         key="--wrench-topic" if args.wrench_topic else "--sensor-period")
    address = args.station or args.sawyer
    key = "--station" if args.station else "--sawyer"
    try:
        host, port = wire.parse_address(address)
    except ValueError as e:
        raise UsageError(str(e), key=key, value=address) from e
    scenario = load_controller_scenario(resolve_scenario_file(args.scenario))
    options = ControllerOptions(
        station=address, duration=args.duration, inject=list(args.inject),
        max_late=args.max_late, wait=args.wait, report=args.report,
        phase=args.phase_ms * 1e-3)
    link = None
    if args.sawyer:
        from drake_polish.robots import sawyer
        period = args.sensor_period or sawyer.DEFAULT_SENSOR_PERIOD
        if not (period > 0 and math.isfinite(period)):
            raise UsageError(f"{period} must be a finite number > 0 s", key="--sensor-period",
                             value=period)
        check_rates(scenario, period)
        try:
            link = sawyer.SawyerLink(host, port, args.wrench_topic or sawyer.DEFAULT_WRENCH_TOPIC,
                                     sensor_period=period,
                                     duration=args.duration or scenario.duration)
        except ImportError as e:
            raise UsageError(f"--sawyer needs roslibpy: pip install drake_polish[sawyer] ({e})",
                             key="--sawyer") from e
    report = run_controller(scenario, options, stream, link)
    deadlines = report["deadlines"]["lateness_ms"]
    print(f"controller: {report['status']}"
          + (f" ({report['reason']}: {report['reason_message']})" if report["reason"] != "NONE"
             else "")
          + f" at t = {report['t_end']:.2f} s; lateness p99 {deadlines['p99']:.2f} ms",
          file=stream)
    return EXIT_WATCHDOG if report["status"] == "stopped" else 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m drake_polish.bridge.controller_side",
        description="The polishing controller alone, against a station or a robot.")
    add_controller_arguments(parser)
    args = parser.parse_args(argv)
    try:
        return controller_main(args)
    except DrakePolishError as e:
        print(f"drake-polish controller: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
