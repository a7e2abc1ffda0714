"""`companion run`: the daemon on the companion computer.

    companion run --config configs/default.yaml --mavlink udpin:0.0.0.0:14540
                  [--detector CONN ...] [--log-dir DIR] [--duration S]

Logs go to stderr, one line each with the level name and no colour
(configs/companion.service is a sample systemd unit). When stderr is the
journal (systemd.exec(5): $JOURNAL_STREAM holds the device:inode of that
stream), each line also starts with its sd-daemon(3) priority prefix (<6>
info, <4> warning, ...), which the journal strips and records as the
entry's priority (SyslogLevelPrefix=, default true), so `journalctl -p
warning` shows the warnings.
SIGTERM / SIGINT stop it cleanly: it stops commanding (asking the autopilot
to hold if it was flying the mission), says so by STATUSTEXT, closes the
links and flushes the .tlog. A bad config fails before any link is opened,
with the file and the key named (companion.cli.main turns the ConfigError into
one line and exit code 2); that includes a missing or malformed MAVLink 2
signing key (`link.signing_key_file`, relative to the config file), a mission
without waypoints or with one outside the geofence, and a malformed
connection string (`--mavlink`, `--detector`, `link.*`: companion.core.connection)
or a port already in use (a LinkError naming the string).

`--speed K` is for testing against the SITL run as `sim --speed K`: the
companion's clock runs K times faster so its rates and timeouts stay right in
sim time. Never use it on a real vehicle.
"""

from __future__ import annotations

import argparse
import logging
import os
from pathlib import Path

from companion.configfiles.loader import load_config
from companion.configfiles.paths import default_config_path
from companion.core.connection import parse_connection
from companion.core.errors import InvalidInput
from companion.core.mission_check import check_mission_flyable
from companion.runtime.daemon import Daemon

log = logging.getLogger(__name__)

HELP = "run the companion daemon against an autopilot (PX4 or ArduPilot) over MAVLink"
EXIT_CODES = """exit codes:
  0  stopped with the mission completed, or before any mission began (an idle service)
  1  a mission was started and not completed (the pilot took over, a stop,
     Ctrl-C or --duration came mid-survey; Ctrl-C and SIGTERM stop cleanly)
  2  bad input: config (file and key named), connection string, port in use, arguments
  130  Ctrl-C before the daemon was running (loading the config, opening links)"""
LEVELS = ("DEBUG", "INFO", "WARNING", "ERROR")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", type=Path, default=default_config_path(), metavar="FILE",
                        help="companion config YAML (default: the repository's configs/default.yaml)")
    parser.add_argument("--mavlink", metavar="CONN",
                        help="autopilot link, a pymavlink connection string such as udpin:0.0.0.0:14540, "
                             "udpout:HOST:PORT, tcp:HOST:PORT or /dev/ttyAMA0,921600 "
                             "(default: the config's link.autopilot)")
    parser.add_argument("--detector", action="append", default=[], metavar="CONN",
                        help="an extra link on which a detector sends ANIMAL_TRACK; repeatable "
                             "(adds to the config's link.detectors)")
    parser.add_argument("--log-dir", metavar="DIR",
                        help="directory for the run's .tlog (default: the config's recording.log_dir)")
    parser.add_argument("--duration", type=float, metavar="S", help="stop after S seconds")
    parser.add_argument("--exit-when-done", action="store_true",
                        help="exit once the mission is over and the vehicle has landed")
    parser.add_argument("--log-level", choices=LEVELS, default="INFO", help="log threshold (default INFO)")
    parser.add_argument("--speed", type=float, default=1.0, metavar="K",
                        help="SITL testing only: run the companion's clock K x faster, matching `sim --speed K`")


# sd-daemon(3) / syslog(3) priorities for logging levels.
_PRIORITY = {logging.CRITICAL: 2, logging.ERROR: 3, logging.WARNING: 4, logging.INFO: 6, logging.DEBUG: 7}


class JournalFormatter(logging.Formatter):
    """`<priority>LEVEL name: message`; continuation lines of a multi-line
    record (a traceback) carry the prefix too, so the journal keeps them."""

    def format(self, record: logging.LogRecord) -> str:
        prefix = f"<{_PRIORITY.get(record.levelno, 6 if record.levelno < logging.WARNING else 3)}>"
        return "\n".join(prefix + line for line in super().format(record).splitlines())


def stderr_is_journal(env=os.environ) -> bool:
    """Is our stderr the journal stream systemd connected (not merely inherited)?"""
    expected = env.get("JOURNAL_STREAM", "")
    try:
        st = os.fstat(2)
    except OSError:
        return False
    return expected == f"{st.st_dev}:{st.st_ino}"


def configure_logging(level: str) -> None:
    root = logging.getLogger()
    root.setLevel(level)
    if stderr_is_journal():
        for handler in root.handlers:
            handler.setFormatter(JournalFormatter("%(levelname)s %(name)s: %(message)s"))


def run(args: argparse.Namespace) -> int:
    configure_logging(args.log_level)
    if args.duration is not None and not args.duration > 0:
        raise InvalidInput("--duration", args.duration, "must be > 0 seconds")
    if not (args.speed > 0 and args.speed < 1000):
        raise InvalidInput("--speed", args.speed, "must be in (0, 1000)")
    loaded = load_config(args.config)
    config, species = loaded.config, loaded.species
    check_mission_flyable(config, str(args.config))
    for conn in ([] if args.mavlink is None else [args.mavlink]) + list(args.detector):
        parse_connection(conn)                  # '' is refused, not silently the config's link
    log.info("config %s: mission of %d waypoints, %s at the end, %s", args.config,
             len(config.mission.waypoints), config.mission.final_action,
             "arming and taking off itself" if config.mission.arm_and_takeoff
             else "waiting for the pilot to engage")
    if args.speed != 1.0:
        log.warning("clock running at %gx (SITL testing only)", args.speed)
    detectors = tuple(config.link.detectors) + tuple(args.detector)
    daemon = Daemon(config, species, autopilot=args.mavlink or config.link.autopilot, detectors=detectors,
                    log_dir=args.log_dir, speed=args.speed, exit_when_done=args.exit_when_done,
                    signing_key=loaded.signing_key)
    code = daemon.run(args.duration)
    latencies = sorted(daemon.step_latency_s)
    if latencies:
        log.info("loop passes: %d, latency p50 %.2f ms, p99 %.2f ms", len(latencies),
                 1e3 * latencies[len(latencies) // 2], 1e3 * latencies[min(len(latencies) - 1,
                                                                          int(0.99 * len(latencies)))])
    return code
