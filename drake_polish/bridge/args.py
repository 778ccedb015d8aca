"""The `station` and `controller` commands' flags (argparse only: building the command
line loads neither side)."""

DEFAULT_MAX_LATE = 5
# The controller's ticks start this long after the station's samples of the same time
# arrive (s): the samples of tick k are in when it starts.
DEFAULT_PHASE = 0.0005


def add_station_arguments(parser):
    parser.add_argument("scenario", metavar="SCENARIO",
                        help="a scenario file or the name of a shipped one")
    parser.add_argument("--serve", required=True, metavar="HOST:PORT",
                        help="the address to serve the controller on (port 0: any free one, "
                             "printed)")
    parser.add_argument("--duration", type=float, metavar="S",
                        help="simulated seconds (default: the scenario's)")
    parser.add_argument("--inject", action="append", default=[], metavar="FAULT",
                        help="inject a fault on what this process sends or on itself: "
                             "drop:wrench:0.1, delay:status:0.05, stop:wrench:T, "
                             "kill:station:T, stall:station:T:S, slow:station:T:S (repeatable)")
    parser.add_argument("--wait", type=float, default=60.0, metavar="S",
                        help="how long to wait for a controller (default 60 s)")
    parser.add_argument("--out", metavar="DIR",
                        help="write the run's results folder (metrics, log, plots, "
                             "bridge.json of this side) to DIR")
    parser.add_argument("--force", action="store_true",
                        help="replace an earlier run's results folder (never anything else)")
    parser.add_argument("--log", metavar="FILE", help="write this side's raw log and "
                                                      "measurements (.npz) to FILE")


def add_controller_arguments(parser):
    parser.add_argument("scenario", metavar="SCENARIO",
                        help="a scenario file or the name of a shipped one")
    parser.add_argument("--station", metavar="HOST:PORT",
                        help="the station's address (drake-polish station --serve)")
    parser.add_argument("--sawyer", metavar="HOST:PORT",
                        help="instead of a station, a Sawyer's rosbridge server (the [sawyer] "
                             "extra; never run on a robot: read docs/bridge.md first)")
    parser.add_argument("--wrench-topic", metavar="TOPIC",
                        help="with --sawyer, the force sensor's WrenchStamped topic (default "
                             "the authors' /netft_data_192_168_1_11)")
    parser.add_argument("--sensor-period", type=float, metavar="S",
                        help="with --sawyer, the force sensor's period (default 0.01 s)")
    parser.add_argument("--duration", type=float, metavar="S",
                        help="stop sooner than the station's duration")
    parser.add_argument("--inject", action="append", default=[], metavar="FAULT",
                        help="inject a fault on what this process sends or on itself: "
                             "drop:command:0.1, delay:log:0.05, stop:command:T, "
                             "kill:controller:T, stall:controller:T:S, "
                             "slow:controller:T:S (repeatable)")
    parser.add_argument("--max-late", type=int, default=DEFAULT_MAX_LATE, metavar="K",
                        help=f"late ticks in a row that stop the controller with OVERRUN "
                             f"(default {DEFAULT_MAX_LATE})")
    parser.add_argument("--wait", type=float, default=30.0, metavar="S",
                        help="how long to wait for the station (default 30 s)")
    parser.add_argument("--report", metavar="FILE",
                        help="write this side's measurements (JSON) to FILE")
    parser.add_argument("--phase-ms", type=float, default=DEFAULT_PHASE * 1e3, metavar="MS",
                        help=f"how long after the station's samples a tick starts "
                             f"(default {DEFAULT_PHASE * 1e3:g} ms)")
