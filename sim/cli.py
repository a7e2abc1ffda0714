"""`sim`: the SITL stand-in as a process.

    sim [--scenario S.yaml] [--flavor px4|ardupilot] [--speed K]
        [--endpoint CONN ...] [--report FILE] [--duration S] [--param NAME=VALUE ...]
        [--pace-companion HZ] [--clock-file FILE]

Defaults: configs/scenarios/default.yaml, the scenario's flavor, real time,
udpout:127.0.0.1:14540 (companion, PX4 'onboard' streams) and
udpout:127.0.0.1:14550 (ground station), until Ctrl-C / SIGTERM or the
scenario's time limit. On exit it writes the JSON report to --report (if
given) and prints a one-line summary. Exit code 0, 1 when an animal was
disturbed, 2 for bad input (EXIT_CODES). MAVLink time_boot_ms is sim time; the
detector's ANIMAL_TRACK time_usec is UNIX time (start wall clock + sim time),
as wildlife.xml defines it. With --clock-file the sim time of every step is
published there (sim.clock_file) and the epoch is the file's; with
--pace-companion HZ --speed is a ceiling (sim.server: the SITL waits for a
companion that falls behind). The report's "realtime" says what pace was
achieved.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import sys
import time

from companion.core.errors import CompanionError, InvalidInput
from sim.clock_file import ClockPublisher
from sim.scenario import default_scenario_path, load_scenario
from sim.server import DEFAULT_ENDPOINTS, SimServer, parse_endpoint
from sim.world import World

log = logging.getLogger("sim")


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="sim", description="Python SITL stand-in speaking MAVLink "
                                "like PX4 or ArduPilot Copter, with animals and a disturbance judge.",
                                epilog=EXIT_CODES, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenario", default=str(default_scenario_path()), help="scenario YAML")
    p.add_argument("--flavor", choices=("px4", "ardupilot"), help="autopilot flavor (default: the scenario's)")
    p.add_argument("--speed", type=float, default=1.0, help="K x real time (sim timestamps stay in sim time)")
    p.add_argument("--endpoint", action="append", metavar="CONN",
                   help="udpout:HOST:PORT or udpin:HOST:PORT[,onboard|,normal]; repeatable "
                        f"(default: {' '.join(DEFAULT_ENDPOINTS)})")
    p.add_argument("--report", metavar="FILE", help="write the JSON report here on exit")
    p.add_argument("--duration", type=float, metavar="S", help="stop after S seconds of sim time "
                   "(default: the scenario's time_limit_s)")
    p.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                   help="override an autopilot parameter, e.g. COM_OBL_RC_ACT=5")
    p.add_argument("--pace-companion", type=float, metavar="HZ",
                   help="wait for a companion streaming setpoints at HZ when its next one is overdue, and slow "
                        "down rather than burst when descheduled: --speed becomes a ceiling (`companion demo`)")
    p.add_argument("--clock-file", metavar="FILE", help="publish sim time into this clock file (made by "
                   "sim.clock_file.create; its epoch is the detector's) for a companion to read")
    p.add_argument("--log-level", default="INFO", choices=("DEBUG", "INFO", "WARNING", "ERROR"))
    return p


def _params(items: list[str]) -> dict[str, float]:
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep:
            raise ValueError(f"--param {item!r}: expected NAME=VALUE")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            raise ValueError(f"--param {item!r}: {value!r} is not a number") from None
        if not math.isfinite(out[name.strip()]):
            raise ValueError(f"--param {item!r}: {value!r} is not a finite number")
    return out


EXIT_CODES = """exit codes:
  0  ran to the end (duration, time limit or SIGTERM) and no animal was disturbed
  1  the judge saw an animal disturbed (the report says which, when and how close)
  2  bad input: scenario, endpoint, port in use, --speed, --duration, --pace-companion, --param"""
MAX_SPEED = 1000.0     # x real time: beyond this no loop keeps up, and nothing needs it


def check_numbers(args: argparse.Namespace) -> None:
    """--speed in (0, MAX_SPEED], --duration finite and > 0; InvalidInput naming the option."""
    if not (math.isfinite(args.speed) and 0 < args.speed <= MAX_SPEED):
        raise InvalidInput("--speed", args.speed, f"must be a number in (0, {MAX_SPEED:g}] (x real time)")
    if args.duration is not None and not (math.isfinite(args.duration) and args.duration > 0):
        raise InvalidInput("--duration", args.duration, "must be a number of sim seconds > 0")
    if args.pace_companion is not None and not (math.isfinite(args.pace_companion) and args.pace_companion > 0):
        raise InvalidInput("--pace-companion", args.pace_companion, "must be the companion's setpoint rate in Hz, > 0")


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        check_numbers(args)
    except InvalidInput as err:
        print(f"sim: {err}", file=sys.stderr)
        return 2
    logging.basicConfig(level=args.log_level, stream=sys.stderr,
                        format="%(asctime)s %(levelname)s %(name)s: %(message)s")
    try:
        scenario = load_scenario(args.scenario)
        endpoints = [parse_endpoint(text) for text in (args.endpoint or DEFAULT_ENDPOINTS)]
        # ANIMAL_TRACK.time_usec is UNIX time (wildlife.xml): the detector's clock
        # is the wall clock at start plus sim time (time_boot_ms stays sim time)
        publisher = ClockPublisher(args.clock_file) if args.clock_file else None
        world = World.from_scenario(scenario, args.flavor, param_overrides=_params(args.param),
                                    epoch_s=publisher.epoch_s if publisher else time.time())
        duration = args.duration if args.duration is not None else scenario.time_limit_s
        server = SimServer(world, endpoints, speed=args.speed, duration_s=duration,
                           pace_companion_hz=args.pace_companion,
                           publish=publisher.publish if publisher else None)
    except (CompanionError, ValueError, KeyError, OSError) as err:
        print(f"sim: {err}", file=sys.stderr)
        return 2
    server.install_signal_handlers()
    server.run()
    report = world.report_dict()
    if args.report:
        world.write_report(args.report, extra={"realtime": server.realtime()})
        log.info("report written to %s", args.report)
    summary = {key: report.get(key) for key in ("disturbances", "protocol_events", "failsafes",
                                                 "flight_time_s", "sim_time_s")}
    print(json.dumps(summary))
    return 1 if report.get("disturbances") else 0


if __name__ == "__main__":
    sys.exit(main())
