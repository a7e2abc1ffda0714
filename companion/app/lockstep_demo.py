"""`companion demo --lockstep`: fly a scenario with the companion in lockstep
(one process, real MAVLink bytes through an in-memory pipe,
companion.app.lockstep.fly) and write the demo report and map.

Progress goes to stderr (phase, waypoint k/N, closest approach so far vs
keep-out, sim time), the summary table to stdout. With a tlog to record
every packet in and out goes to F.tlog, the config the companion flew (the
scenario's mission in the base config) to F.config.yaml beside it, and the
last line is the `companion replay` command that regenerates every setpoint
(it names the base config file itself when that already is the flown one).
Returns 0 when the mission completed without a disturbance, 1 when it did
not complete or (not --classic) an animal was disturbed; bad input raises
a CompanionError (the CLI's exit code 2). Ctrl-C during the flight ends it
there: the tlog is closed, and the partial report (`"interrupted": true`),
map and summary (INTERRUPTED) are written as at the end; the exit code
follows the same rule (an interrupted mission did not complete: 1).
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import math
import sys
import time
from pathlib import Path

from companion.app.lockstep import EPOCH_S, companion_config, companion_time, fly
from companion.configfiles.loader import load_config
from companion.configfiles.reader import load_species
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
from sim.scenario import load_scenario

PROGRESS_EVERY_S = 2.0     # wall clock


def fly_lockstep(args: argparse.Namespace, record: Path | None) -> int:
    """`args`: companion demo's (scenario, flavor, config, report, png,
    classic, time_limit, verbose); `record`: the tlog, or None."""
    scenario = load_scenario(args.scenario)
    loaded = load_config(args.config) if args.config else None
    config = loaded.config if loaded else None
    species = loaded.species if loaded else load_species()
    monitor = FlightMonitor(species, sim_epoch_s=EPOCH_S)
    next_print = [time.monotonic() + PROGRESS_EVERY_S]

    def progress(world, node) -> None:
        monitor.observe(node, companion_time(world.now))
        if time.monotonic() >= next_print[0]:
            print(f"[lockstep] sim {world.now:6.1f} s | {monitor.progress_text()} | {_truth(world)}",
                  file=sys.stderr, flush=True)
            next_print[0] = time.monotonic() + PROGRESS_EVERY_S

    if record is not None:
        record.parent.mkdir(parents=True, exist_ok=True)
    with _errors_only_unless(getattr(args, "verbose", 0)):
        result = fly(scenario, args.flavor, config, species=species, classic=args.classic,
                     time_limit_s=args.time_limit, record_to=record, progress=progress,
                     timing_clock=time.perf_counter, interruptible=True)
    replay = {}
    if record is not None:
        replay = _replay_files(args, record, scenario, config)
    report = build_report(result.report, monitor.companion_part(), mode="lockstep",
                          interrupted=result.interrupted, scenario_file=str(args.scenario), classic=args.classic,
                          wall_time_s=round(result.wall_time_s, 2),
                          speed_x=round(result.sim_time_s / max(result.wall_time_s, 1e-9), 1), **replay)
    write_report(report, args.report)
    draw_map(report, args.png)
    print(summary_table(report))
    print(f"  report {args.report}, map {args.png}"
          f"  ({result.sim_time_s:.0f} s sim in {result.wall_time_s:.1f} s wall"
          f"{', interrupted' if result.interrupted else ''})")
    if replay:
        print(f"  tlog {record}; replay it (identical setpoints expected):\n    {replay['replay_command']}")
    return demo_exit_code(report, classic=args.classic)


@contextlib.contextmanager
def _errors_only_unless(verbose: int):
    """The progress line carries phase and safety state: without -v only
    errors are logged during the flight (as the subprocess this replaced
    did); the level is restored afterwards."""
    root = logging.getLogger()
    level = root.level
    if not verbose:
        root.setLevel(logging.ERROR)
    try:
        yield
    finally:
        root.setLevel(level)


def _replay_files(args, record: Path, scenario, base) -> dict:
    """Write the flown config beside the tlog; the replay command for both."""
    flown = companion_config(scenario, base, classic=args.classic)
    written = write_flown_config(flown, flown_config_path(record), tlog=record, scenario=args.scenario)
    # The base file itself when it already is the flown config (configs/default.yaml
    # carries the default scenario's mission): the command a user would guess.
    config_file = args.config if args.config is not None and flown == base else written
    return {"tlog": str(record), "flown_config": str(written),
            "replay_command": replay_command(record, config_file)}


def _truth(world) -> str:
    """Ground truth so far: the animal closest to its keep-out, disturbances."""
    closest = [c for c in world.judge.closest() if math.isfinite(c.min_horizontal_m)]
    if not closest:
        return f"truth: disturbances {len(world.judge.disturbances())}"
    c = min(closest, key=lambda c: c.min_horizontal_m - c.alert_radius_m)     # horizontal, as judged
    return (f"truth: {c.animal_id} {c.min_horizontal_m:.0f} m vs {c.alert_radius_m:.0f} m, "
            f"disturbances {len(world.judge.disturbances())}")
