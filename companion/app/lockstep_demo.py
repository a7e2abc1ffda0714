"""`python -m companion.app.lockstep_demo`: fly a scenario with the companion in lockstep
(one process, real MAVLink bytes through an in-memory pipe) and write the
demo report and map. `companion demo --lockstep` runs this as a subprocess,
because the companion package never imports sim.

    python -m companion.app.lockstep_demo [--scenario S.yaml] [--flavor px4|ardupilot]
        [--config C.yaml] [--report out.json] [--png out.png] [--classic]
        [--time-limit S] [--record flight.tlog]

Progress goes to stderr (phase, waypoint k/N, closest approach so far vs
keep-out, sim time), the summary table to stdout. With `--record F.tlog`
every packet in and out goes to F.tlog, the config the companion flew (the
scenario's mission in the base config) to F.config.yaml beside it, and the
last line is the `companion replay` command that regenerates every setpoint
(it names the base config file itself when that already is the flown one). Exit code 0 when the
mission completed, 1 when it did not, 2 on bad input.
"""

from __future__ import annotations

import argparse
import logging
import math
import sys
import time
from pathlib import Path

from companion.configfiles.loader import load_config
from companion.configfiles.reader import load_species
from companion.reports.demo_report import (build_report, draw_map, flown_config_path, replay_command, summary_table,
                                   write_flown_config, write_report)
from companion.core.errors import CompanionError
from companion.reports.flight_monitor import FlightMonitor
from companion.app.lockstep import companion_config, companion_time, fly
from sim.scenario import default_scenario_path, load_scenario

log = logging.getLogger("companion.app.lockstep_demo")

PROGRESS_EVERY_S = 2.0     # wall clock


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m companion.app.lockstep_demo",
                                description="Fly a scenario with the companion in lockstep and report.")
    p.add_argument("--scenario", type=Path, default=default_scenario_path(), help="scenario YAML")
    p.add_argument("--flavor", choices=("px4", "ardupilot"), help="autopilot flavor (default: the scenario's)")
    p.add_argument("--config", type=Path, help="companion config YAML (default: built-in defaults); "
                   "the scenario's mission replaces the config's")
    p.add_argument("--report", type=Path, default=Path("out/demo_report.json"), help="JSON report")
    p.add_argument("--png", type=Path, default=Path("out/demo_map.png"), help="map PNG")
    p.add_argument("--no-png", action="store_true", help="skip the map")
    p.add_argument("--classic", action="store_true", help="plan with n = 0 (classic A*)")
    p.add_argument("--time-limit", type=float, metavar="S", help="sim seconds (default: the scenario's)")
    p.add_argument("--record", type=Path, metavar="TLOG", help="record every packet to this .tlog")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.add_argument("--log-level", default="ERROR", choices=("DEBUG", "INFO", "WARNING", "ERROR"))
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=args.log_level, stream=sys.stderr, format="%(levelname)s %(name)s: %(message)s")
    try:
        scenario = load_scenario(args.scenario)
        loaded = load_config(args.config) if args.config else None
        config = loaded.config if loaded else None
        species = loaded.species if loaded else load_species()
    except CompanionError as err:
        print(f"companion.app.lockstep_demo: {err}", file=sys.stderr)
        return 2
    monitor = FlightMonitor(species)
    wall0 = time.monotonic()
    next_print = [wall0 + PROGRESS_EVERY_S]
    clocked = []

    def hook(_world, node) -> None:
        if not clocked:      # wall-clock timings on every plan (the plan never reads them)
            node.navigator.planner.clock = time.perf_counter
            clocked.append(True)

    def progress(world, node) -> None:
        monitor.observe(node, companion_time(world.now))
        if not args.quiet and time.monotonic() >= next_print[0]:
            print(f"[lockstep] sim {world.now:6.1f} s | {monitor.progress_text()} | {_truth(world)}",
                  file=sys.stderr, flush=True)
            next_print[0] = time.monotonic() + PROGRESS_EVERY_S

    if args.record is not None:
        args.record.parent.mkdir(parents=True, exist_ok=True)
    result = fly(scenario, args.flavor, config, classic=args.classic, time_limit_s=args.time_limit,
                 record_to=args.record, world_hook=hook, progress=progress)
    replay = {}
    if args.record is not None:
        replay = _replay_files(args, scenario, config)
    report = build_report(result.report, monitor.companion_part(), mode="lockstep",
                          scenario_file=str(args.scenario), classic=args.classic,
                          wall_time_s=round(result.wall_time_s, 2),
                          speed_x=round(result.sim_time_s / max(result.wall_time_s, 1e-9), 1), **replay)
    write_report(report, args.report)
    if not args.no_png:
        draw_map(report, args.png)
    print(summary_table(report))
    print(f"  report {args.report}" + ("" if args.no_png else f", map {args.png}")
          + f"  ({result.sim_time_s:.0f} s sim in {result.wall_time_s:.1f} s wall)")
    if replay:
        print(f"  tlog {args.record}; replay it (identical setpoints expected):\n    {replay['replay_command']}")
    return 0 if report["mission_complete"] else 1


def _replay_files(args, scenario, base) -> dict:
    """Write the flown config beside the tlog; the replay command for both."""
    flown = companion_config(scenario, base, classic=args.classic)
    written = write_flown_config(flown, flown_config_path(args.record), tlog=args.record, scenario=args.scenario)
    # The base file itself when it already is the flown config (configs/default.yaml
    # carries the default scenario's mission): the command a user would guess.
    config_file = args.config if args.config is not None and flown == base else written
    return {"tlog": str(args.record), "flown_config": str(written),
            "replay_command": replay_command(args.record, config_file)}


def _truth(world) -> str:
    """Ground truth so far: the animal closest to its keep-out, disturbances."""
    closest = [c for c in world.judge.closest() if math.isfinite(c.min_distance_m)]
    if not closest:
        return f"truth: disturbances {len(world.judge.disturbances())}"
    c = min(closest, key=lambda c: c.min_distance_m - c.alert_radius_m)
    return (f"truth: {c.animal_id} {c.min_distance_m:.0f} m vs {c.alert_radius_m:.0f} m, "
            f"disturbances {len(world.judge.disturbances())}")


if __name__ == "__main__":
    sys.exit(main())
