#!/usr/bin/env python3
"""Replay speed: trajectory extraction + disturbance check, in multiples of
real time (target >= 200x on the 1377 s dronekit tlog, i.e. < 6.9 s).

Each repeat reads the log from scratch (companion.logs.read_trajectory)
and steps the overlay's animals along it (companion.replay.exposure), the work
`companion replay LOG --scenario OVERLAY` does before printing. "Real time"
is the log's span, first to last record.

    .venv/bin/python tools/bench_replay.py                 # dronekit tlog, on-path overlay
    .venv/bin/python tools/bench_replay.py LOG --scenario OVERLAY.yaml --dt 0.1
    .venv/bin/python tools/bench_replay.py --profile       # where the time goes (cProfile)
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import statistics
import sys
import time
from pathlib import Path

from companion.logs import read_trajectory
from companion.replay.exposure import compute_exposure
from companion.replay.overlay import load_overlay

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_LOG = ROOT.parent / "shared" / "data" / "logs" / "arducopter_quad_flight_dronekit.tlog"
DEFAULT_OVERLAY = ROOT / "configs" / "overlays" / "dronekit_on_path.yaml"
TARGET_X = 200.0


def once(log: Path, overlay, species, dt_s):
    started = time.perf_counter()
    trajectory = read_trajectory(log)
    read_s = time.perf_counter() - started
    report = compute_exposure(trajectory, overlay.animals, species, seed=overlay.seed,
                              dt_s=dt_s if dt_s is not None else overlay.dt_s)
    total_s = time.perf_counter() - started
    return trajectory, report, read_s, total_s - read_s


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("log", nargs="?", type=Path, default=DEFAULT_LOG)
    ap.add_argument("--scenario", type=Path, default=DEFAULT_OVERLAY, help="overlay YAML")
    ap.add_argument("--dt", type=float, help="fixed step (default: the overlay's, else the log's samples)")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--profile", action="store_true", help="print the top functions of one run")
    args = ap.parse_args()

    overlay, species = load_overlay(args.scenario, None)
    once(args.log, overlay, species, args.dt)          # warm imports and caches
    reads, checks = [], []
    for _ in range(args.repeats):
        trajectory, report, read_s, check_s = once(args.log, overlay, species, args.dt)
        reads.append(read_s)
        checks.append(check_s)
    span = trajectory.stats.log_duration_s
    read_s, check_s = statistics.median(reads), statistics.median(checks)
    total = read_s + check_s
    print(f"log: {args.log.name}: {span:.1f} s of flight log, {trajectory.stats.packets} records, "
          f"{len(trajectory)} position samples ({trajectory.source})")
    print(f"overlay: {overlay.name}, {len(overlay.animals)} animals, {report.time_s.size} steps, "
          f"{len(report.disturbed)} disturbed")
    print(f"median of {args.repeats}: extraction {read_s * 1e3:.0f} ms + disturbance check "
          f"{check_s * 1e3:.1f} ms = {total * 1e3:.0f} ms -> {span / total:.0f}x real time "
          f"(target >= {TARGET_X:.0f}x: {'met' if span / total >= TARGET_X else 'NOT met'})")
    if args.profile:
        profiler = cProfile.Profile()
        profiler.enable()
        once(args.log, overlay, species, args.dt)
        profiler.disable()
        pstats.Stats(profiler, stream=sys.stdout).sort_stats("cumulative").print_stats(18)
    return 0 if span / total >= TARGET_X else 1


if __name__ == "__main__":
    raise SystemExit(main())
