"""`companion demo`: the whole system on one machine, no hardware.

    companion demo [--scenario S.yaml] [--flavor px4|ardupilot] [--report out.json]
                   [--png out.png] [--classic] [--lockstep | --udp] [--speed K]
                   [--config C.yaml] [--time-limit S] [--record F.tlog | --no-record]

Two ways to fly, the same node and the same MAVLink bytes:

* `--udp` (the default): two processes over UDP loopback, as on a vehicle:
  the SITL (`python -m sim`, a subprocess sending to a free local port at
  up to K x real time, default 8) and the companion (companion.runtime.daemon.Daemon in
  this process, the daemon `companion run` starts). The default scenario
  (~640 s of flight) takes about 95 s on an idle machine.
* `--lockstep`: the SITL and the companion stepped together in this process
  through an in-memory byte pipe (companion.app.lockstep_demo): as fast as
  the CPU allows (~35 s), deterministic, no wall-clock deadlines.

Over UDP the two processes share one clock, the SITL's (sim.clock_file,
like a simulator's clock under ROS's use_sim_time), and the SITL paces
itself (`sim --pace-companion HZ`, sim.pacing): it waits while the companion's
setpoint is overdue and slows down rather than bursting when it is itself
descheduled, so K x is a ceiling. A busy machine then makes the demo
slower, never a false failure: before this, four busy loops on 2 cores
starved the stream (11-18 Hz) until PX4's offboard-loss failsafe fired.
The report's `realtime` and the summary's "pace" line say what was
achieved (`tools/loaded_demo.py` runs it beside busy loops). Latency stays
real and reported (planning latency, loop latency: wall clock); `companion
run` on a vehicle never shares a clock, and a companion silent for a
second of wall time is let go, so the SITL's failsafes still fire.

It flies configs/scenarios/default.yaml unless told otherwise (the
scenario's mission replaces the config's), shows progress on stderr (phase,
waypoint k/N, closest approach so far vs keep-out, time), writes the JSON
report (companion.reports.demo_report: the SITL's ground truth plus the companion's
part) and the map PNG, and prints a summary table. `--classic` plans with
n = 0 (the paper's classic A*): animals get disturbed, which is the paper's
point. Exit code 0 when the mission completed and no animal was disturbed,
1 when it did not complete or (except with --classic, expected to disturb)
an animal was disturbed, 2 for bad input. Ctrl-C mid-flight (either way)
ends the flight there: the report (`"interrupted": true`), map and tlog are
written as at the end, the summary says INTERRUPTED, and the exit code
follows the same rule (the mission did not complete: 1); over UDP the SITL
gets the Ctrl-C too (one process group) and writes its report on the way out.

Every MAVLink packet in and out is recorded to `--record F.tlog` (default
demo.tlog beside the report: out/demo.tlog), either way: lockstep records
through companion.app.lockstep.fly(record_to=...), and over UDP the daemon's own
recorder writes into F's directory and the file is renamed to F when the
run ends. The config the companion flew goes beside it (F.config.yaml), and
the last line printed is the command that replays the flight through the
companion's core and checks that every setpoint comes out identical:

    companion replay out/demo.tlog --config configs/default.yaml
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import logging
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from companion.app.lockstep_demo import fly_lockstep
from companion.configfiles.loader import load_config
from companion.configfiles.paths import default_config_path
from companion.configfiles.reader import load_yaml
from companion.core.config import CompanionConfig, MissionConfig, config_from_mapping
from companion.core.errors import ConfigError, InvalidInput
from companion.core.mission_check import check_mission_flyable
from companion.reports.demo_map import draw_map
from companion.reports.demo_report import (
    build_report,
    demo_exit_code,
    flown_config_path,
    replay_command,
    summary_table,
    write_flown_config,
    write_report,
)
from companion.reports.flight_monitor import FlightMonitor
from companion.runtime.daemon import Daemon
from sim import clock_file

log = logging.getLogger(__name__)

HELP = "fly the demo scenario (SITL + companion over UDP loopback, or --lockstep in one process): progress, report, map"
EXIT_CODES = """exit codes:
  0  the mission completed and no animal was disturbed
  1  the mission did not complete, or an animal was disturbed (not with --classic:
     the n = 0 baseline is expected to disturb; then only completion counts).
     Ctrl-C mid-flight ends it there, writes the partial report ("interrupted": true),
     map and tlog, and exits by this rule: an interrupted mission did not complete
  2  bad input: scenario, config, arguments
  130  Ctrl-C before the flight began or while its results were being written"""
ROOT = Path(__file__).resolve().parents[2]
DEFAULT_SCENARIO = ROOT / "configs" / "scenarios" / "default.yaml"
DEFAULT_SPEED = 8.0           # x real time over UDP (see the module docstring)
PROGRESS_EVERY_S = 2.0         # wall clock
SIM_START_TIMEOUT_S = 20.0     # wall clock: the SITL process must speak by then
SIM_STOP_TIMEOUT_S = 10.0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scenario", type=Path, default=DEFAULT_SCENARIO, help="SITL scenario YAML "
                        "(default configs/scenarios/default.yaml); its mission is flown")
    parser.add_argument("--flavor", choices=("px4", "ardupilot"), help="autopilot flavor (default: the scenario's)")
    parser.add_argument("--config", type=Path, default=default_config_path(), help="companion config "
                        "(default configs/default.yaml); the scenario's mission replaces its mission")
    parser.add_argument("--report", type=Path, default=Path("out/demo_report.json"),
                        help="JSON report (default out/demo_report.json)")
    parser.add_argument("--png", type=Path, default=Path("out/demo_map.png"), help="map PNG (default out/demo_map.png)")
    parser.add_argument("--classic", action="store_true", help="plan with n = 0 (classic A*, no keep-outs)")
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--lockstep", dest="udp", action="store_false",
                      help="one process, SITL and companion stepped together")
    mode.add_argument("--udp", dest="udp", action="store_true",
                      help="two processes over UDP loopback: `python -m sim` and the companion daemon "
                           "(the default)")
    parser.set_defaults(udp=True)
    parser.add_argument("--speed", type=float, default=DEFAULT_SPEED, metavar="K",
                        help=f"--udp: run SITL and companion at K x real time (default {DEFAULT_SPEED:g}); "
                             "lockstep runs as fast as it can")
    parser.add_argument("--time-limit", type=float, metavar="S", help="sim seconds (default: the scenario's)")
    record = parser.add_mutually_exclusive_group()
    record.add_argument("--record", type=Path, metavar="F.tlog",
                        help="record every packet in and out (default: demo.tlog beside the report); "
                             "the flown config goes to F.config.yaml")
    record.add_argument("--no-record", action="store_true", help="record nothing")


def record_path(args: argparse.Namespace) -> Path | None:
    """The demo's tlog: --record, else demo.tlog beside the report."""
    if getattr(args, "no_record", False):
        return None
    record = getattr(args, "record", None)
    return record if record is not None else args.report.parent / "demo.tlog"


def run(args: argparse.Namespace) -> int:
    # Fail fast, naming file and key, whichever way it flies: the scenario's
    # mission (the one flown) inside the config's geofence, and not empty.
    info = scenario_info(args.scenario)
    base = load_config(args.config).config
    check_mission_flyable(dataclasses.replace(base, mission=info.mission), str(args.scenario))
    record = record_path(args)
    if record is not None and record.suffix != ".tlog":
        raise InvalidInput("--record", str(record), "must name a .tlog file")
    if args.udp:
        return run_udp(args)
    return run_lockstep(args)


# ---- one process ---------------------------------------------------------------

def run_lockstep(args: argparse.Namespace) -> int:
    return fly_lockstep(args, record_path(args))


# ---- two processes over UDP -------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class ScenarioInfo:
    flavor: str
    time_limit_s: float
    mission: MissionConfig


def scenario_info(path: Path) -> ScenarioInfo:
    """What the companion needs from a SITL scenario file (the SITL validates
    the rest): its flavor, time limit and mission (the companion's own
    MissionConfig schema, so errors name the file and key)."""
    data = load_yaml(path)
    if not isinstance(data, dict):
        raise ConfigError(str(path), "", "a scenario must be a mapping")
    if "mission" not in data:
        raise ConfigError(str(path), "mission", "the demo needs the scenario's mission block")
    mission = config_from_mapping({"mission": data["mission"]}, file=str(path)).mission
    flavor = data.get("flavor", "px4")
    if flavor not in ("px4", "ardupilot"):
        raise ConfigError(str(path), "flavor", f"must be px4 or ardupilot, got {flavor!r}")
    limit = data.get("time_limit_s", 900)
    if isinstance(limit, bool) or not isinstance(limit, (int, float)) or not limit > 0:
        raise ConfigError(str(path), "time_limit_s", f"must be a number > 0, got {limit!r}")
    return ScenarioInfo(flavor, float(limit), mission)


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def run_udp(args: argparse.Namespace) -> int:
    if not (args.speed > 0 and args.speed <= 50):
        raise InvalidInput("--speed", args.speed, "must be in (0, 50] (both processes keep up to ~10-20x)")
    info = scenario_info(args.scenario)
    loaded = load_config(args.config)
    base, species = loaded.config, loaded.species
    if not getattr(args, "verbose", 0):
        # The progress line carries phase and safety state; -v shows every log line.
        logging.getLogger("companion").setLevel(logging.ERROR)
    record = record_path(args)
    config = _flight_config(base, info.mission, classic=args.classic, recording=record is not None)
    flavor = args.flavor or info.flavor
    limit_s = args.time_limit if args.time_limit is not None else info.time_limit_s
    port = free_udp_port()
    args.report.parent.mkdir(parents=True, exist_ok=True)
    log_dir = None
    if record is not None:
        record.parent.mkdir(parents=True, exist_ok=True)
        log_dir = str(record.parent)
    monitor = FlightMonitor(species)
    state = {"next_print": time.monotonic() + PROGRESS_EVERY_S, "next_poll": 0.0, "sim": None}

    def observer(node, now) -> None:
        monitor.observe(node, now)
        wall = time.monotonic()
        if wall >= state["next_print"]:
            print(f"[demo udp {args.speed:g}x] {monitor.progress_text()}", file=sys.stderr, flush=True)
            state["next_print"] = wall + PROGRESS_EVERY_S
        if wall >= state["next_poll"]:
            state["next_poll"] = wall + 0.5
            sim = state["sim"]
            if sim is not None and sim.poll() is not None and not daemon.interrupted:   # Ctrl-C: both stop
                log.error("the SITL process exited (code %s)", sim.returncode)
                daemon.request_stop()
            if node.heartbeat is None and wall - started > SIM_START_TIMEOUT_S:
                log.error("no autopilot HEARTBEAT within %.0f s", SIM_START_TIMEOUT_S)
                daemon.request_stop()

    with tempfile.TemporaryDirectory(prefix="demo-clock-") as clock_dir:
        # One clock for both processes, the SITL's (sim.clock_file), and the
        # SITL waits for a companion that falls behind: a busy machine slows
        # the demo down instead of failing it.
        clock_path = Path(clock_dir) / "sim.clock"
        clock_file.create(clock_path, time.time_ns() // 1000)
        clock = clock_file.SimClock(clock_path, args.speed)
        # The companion listens first, so the SITL's first packets are not lost.
        daemon = Daemon(config, species, autopilot=f"udpin:127.0.0.1:{port}", detectors=(),
                        log_dir=log_dir, clock=clock, observer=observer, exit_when_done=True,
                        signing_key=loaded.signing_key)
        cmd = [sys.executable, "-m", "sim", "--scenario", str(args.scenario), "--flavor", flavor,
               "--speed", f"{args.speed:g}", "--endpoint", f"udpout:127.0.0.1:{port}",
               "--duration", f"{limit_s:g}", "--log-level", "WARNING",
               "--pace-companion", f"{config.stream.setpoint_rate_hz:g}", "--clock-file", str(clock_path)]
        started = time.monotonic()
        flown = _fly_with_sitl(daemon, cmd, state, limit_s, lambda sim_pid: banner(
            flavor, args.speed, port, sim_pid=sim_pid, companion_pid=os.getpid(), record=record))
        wall_s = time.monotonic() - started
        clock.close()
    replay = _keep_recording(daemon, record, config, base, args)
    report = build_report(flown.ground_truth, monitor.companion_part(), interrupted=flown.interrupted,
                          mode="udp", speed_x=args.speed,
                          scenario_file=str(args.scenario), classic=args.classic, wall_time_s=round(wall_s, 2),
                          udp_port=port, loop_latency_ms=_latency_ms(daemon), **replay)
    write_report(report, args.report)
    draw_map(report, args.png)
    print(summary_table(report))
    print(f"  report {args.report}, map {args.png}  ({wall_s:.1f} s wall"
          f"{', interrupted' if flown.interrupted else ''})")
    if replay:
        print(f"  tlog {record}; replay it (identical setpoints expected):\n    {replay['replay_command']}")
    return demo_exit_code(report, classic=args.classic)


@dataclasses.dataclass(frozen=True)
class SitlFlight:
    ground_truth: dict      # the SITL's report ({} when Ctrl-C left none)
    interrupted: bool       # Ctrl-C (SIGINT) ended the flight early


def _fly_with_sitl(daemon: Daemon, cmd: list[str], state: dict, limit_s: float,
                   announce: Callable[[int], str]) -> SitlFlight:
    """Start the SITL (`cmd` plus its report path; `announce(its pid)` the
    line printed then), run the daemon against
    it, stop it and read its report. Ctrl-C reaches both processes (one
    process group): the daemon stops cleanly on its SIGINT handler (or here,
    outside its window), the SITL writes its report on its own."""
    interrupted = False
    with tempfile.TemporaryDirectory(prefix="demo-sim-") as tmp:
        sim_report = Path(tmp) / "sim_report.json"
        sim_log = Path(tmp) / "sim.log"
        cmd = [*cmd, "--report", str(sim_report)]
        with open(sim_log, "wb") as sim_err:
            sim = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=sim_err)
            state["sim"] = sim
            print(announce(sim.pid), file=sys.stderr)
            try:
                daemon.run(duration_s=limit_s + 30.0)
            except KeyboardInterrupt:         # outside the daemon's own SIGINT handler
                daemon.shutdown()
                interrupted = True
            finally:
                interrupted = _stop(sim) or interrupted
        interrupted = interrupted or daemon.interrupted
        if not sim_report.exists():
            if interrupted:
                return SitlFlight({}, True)
            text = sim_log.read_text(errors="replace").strip()
            raise InvalidInput("sim", " ".join(cmd), f"the SITL wrote no report: {text[-500:] or 'no output'}")
        return SitlFlight(json.loads(sim_report.read_text()), interrupted)


def banner(flavor: str, speed: float, port: int, *, sim_pid: int, companion_pid: int,
           record: Path | None) -> str:
    """The UDP demo's first line: each process with its own pid (the SITL is
    the subprocess, the companion this process)."""
    return (f"demo: SITL ({flavor}, {speed:g}x, pid {sim_pid}) -> udp 127.0.0.1:{port} -> companion "
            f"(pid {companion_pid}); recording to {record or 'nothing'}")


def _flight_config(base: CompanionConfig, mission: MissionConfig, *, classic: bool,
                   recording: bool) -> CompanionConfig:
    """The config the demo flies: `base` with the scenario's mission, n = 0
    planning when `classic`, and no recording when none is wanted."""
    config = dataclasses.replace(base, mission=mission)
    if classic:
        config = dataclasses.replace(config, planner=dataclasses.replace(config.planner, classic=True))
    if not recording:
        config = dataclasses.replace(config, recording=dataclasses.replace(config.recording, enabled=False))
    return config


def _keep_recording(daemon: Daemon, record: Path | None, config: CompanionConfig, base: CompanionConfig,
                    args: argparse.Namespace) -> dict:
    """Move the daemon's .tlog to `record`, write the flown config beside it,
    and return the report's replay keys (none without a recording)."""
    if record is None or daemon.recorder is None or not daemon.recorder.path.exists():
        return {}
    os.replace(daemon.recorder.path, record)     # the daemon names its log by start time
    written = write_flown_config(config, flown_config_path(record), tlog=record, scenario=args.scenario)
    return {"tlog": str(record), "flown_config": str(written),
            "replay_command": replay_command(record, args.config if config == base else written)}


def _stop(proc: subprocess.Popen) -> bool:
    """SIGTERM the SITL (it writes its report on the way out), then wait.
    True when Ctrl-C came meanwhile (the SITL is then killed)."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
    try:
        proc.wait(SIM_STOP_TIMEOUT_S)
    except (subprocess.TimeoutExpired, KeyboardInterrupt) as exc:
        proc.kill()
        proc.wait()
        return isinstance(exc, KeyboardInterrupt)
    return False


def _latency_ms(daemon: Daemon) -> dict:
    from companion.reports.flight_monitor import percentiles
    return percentiles([1e3 * s for s in daemon.step_latency_s])
