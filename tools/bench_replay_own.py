"""Benchmark `companion replay` of our own flight: the whole core re-run.

    .venv/bin/python tools/bench_replay_own.py                  # record 600 s of the default scenario, replay it
    .venv/bin/python tools/bench_replay_own.py --tlog F.tlog    # replay an existing lockstep recording
    .venv/bin/python tools/bench_replay_own.py --keep /tmp/own.tlog --stages --profile

Records a lockstep flight (companion.app.lockstep.fly, PX4 flavor, default config
with the scenario's mission; about a minute of CPU for 600 s of flight)
into a temporary directory, then times `companion.replay.rerun.replay_own`
over it with the same config: every inbound packet fed to a fresh node,
every outbound tick regenerated and compared. The issue's target: >= 50x
real time (a 10-minute flight in < 12 s). Prints wall and CPU time (on a
shared machine the CPU figure is the fair one). `--stages` adds where the
CPU time goes (reading the tlog, planning, guidance, the rest) from plain
accumulators; `--profile` a cProfile of one more replay (its overhead
inflates the Python-heavy stages).
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import tempfile
import time
from pathlib import Path

from companion.app.lockstep import companion_config, fly
from companion.core.config import CompanionConfig
from companion.replay.rerun import replay_own
from sim.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent
TARGET_X = 50.0

# Stage -> functions whose cumulative time it is (file suffix, function name).
STAGES = {
    "read tlog (frame + decode)": [("companion/mavlink/tlog.py", "records")],
    "planning (Planner.plan)": [("companion/core/planner.py", "plan")],
    "guidance (follow/hold)": [("companion/core/guidance.py", "follow"), ("companion/core/guidance.py", "hold")],
    "node.handle (inbound)": [("companion/mavlink/bridge.py", "receive_message")],
    "node.tick (all of it)": [("companion/mavlink/bridge.py", "tick")],
    "compare": [("companion/replay/rerun.py", "_compare"), ("companion/replay/rerun.py", "_divergence")],
}


def record(path: Path, scenario_path: Path, time_limit_s: float, flavor: str) -> float:
    scenario = load_scenario(scenario_path)
    started = time.perf_counter()
    result = fly(scenario, flavor, None, record_to=path, time_limit_s=time_limit_s)
    wall = time.perf_counter() - started
    print(f"recorded {result.sim_time_s:.0f} s of flight ({flavor}) in {wall:.1f} s wall: {path} "
          f"({path.stat().st_size / 1e6:.1f} MB), plans {result.node.navigator.plans_made}, "
          f"phase {result.node.phase.value}")
    return wall


def stage_times(stats: pstats.Stats) -> dict[str, float]:
    out = {}
    for stage, wanted in STAGES.items():
        total = 0.0
        for (file, _line, name), (_cc, _nc, _tt, cumulative, _callers) in stats.stats.items():
            if any(file.endswith(suffix) and name == fn for suffix, fn in wanted):
                total += cumulative
        out[stage] = total
    return out


def timed_stages(path: Path, config: CompanionConfig) -> dict[str, float]:
    """CPU seconds per stage of one replay, without a profiler's overhead: the
    tlog read, the planner and guidance calls are wrapped with accumulators."""
    from companion.core import guidance, planner
    from companion.mavlink import tlog
    spent = {"read tlog": 0.0, "planning (Planner.plan)": 0.0, "guidance (follow/hold)": 0.0}
    originals = []

    def wrap(owner, name, stage, generator=False):
        original = getattr(owner, name)
        originals.append((owner, name, original))

        def timed(*a, **k):
            started = time.process_time()
            try:
                return original(*a, **k)
            finally:
                spent[stage] += time.process_time() - started

        def timed_gen(*a, **k):
            iterator = original(*a, **k)
            while True:
                started = time.process_time()
                try:
                    item = next(iterator)
                except StopIteration:
                    spent[stage] += time.process_time() - started
                    return
                spent[stage] += time.process_time() - started
                yield item
        setattr(owner, name, timed_gen if generator else timed)

    wrap(tlog.TlogReader, "records", "read tlog", generator=True)
    wrap(planner.Planner, "plan", "planning (Planner.plan)")
    wrap(guidance.Guidance, "follow", "guidance (follow/hold)")
    wrap(guidance.Guidance, "hold", "guidance (follow/hold)")
    try:
        started = time.process_time()
        replay_own(path, config, None)
        total = time.process_time() - started
    finally:
        for owner, name, original in originals:
            setattr(owner, name, original)
    spent["everything else (decode/handle/node/compare)"] = total - sum(spent.values())
    spent["total"] = total
    return spent


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tlog", type=Path, help="replay this lockstep recording instead of recording one")
    parser.add_argument("--keep", type=Path, help="record to this path (kept) instead of a temporary file")
    parser.add_argument("--scenario", type=Path, default=ROOT / "configs/scenarios/default.yaml")
    parser.add_argument("--flavor", default="px4", choices=("px4", "ardupilot"))
    parser.add_argument("--time-limit", type=float, default=600.0, help="seconds of flight to record")
    parser.add_argument("--runs", type=int, default=1, help="replays to time (the best counts)")
    parser.add_argument("--stages", action="store_true", help="CPU time per stage of one more replay")
    parser.add_argument("--profile", action="store_true", help="cProfile one more replay and print the stages")
    args = parser.parse_args()

    config = companion_config(load_scenario(args.scenario), CompanionConfig())
    with tempfile.TemporaryDirectory() as tmp:
        path = args.tlog
        if path is None:
            path = args.keep or Path(tmp) / "own.tlog"
            if path.exists():
                path.unlink()
            record(path, args.scenario, args.time_limit, args.flavor)
        best = best_cpu = None
        for _ in range(max(1, args.runs)):
            started, started_cpu = time.perf_counter(), time.process_time()
            result = replay_own(path, config, None)
            wall, cpu = time.perf_counter() - started, time.process_time() - started_cpu
            best = wall if best is None else min(best, wall)
            best_cpu = cpu if best_cpu is None else min(best_cpu, cpu)
        flight_s = float(result.details["log_duration_s"])
        ratio = flight_s / best
        # On a shared machine the CPU time is the fairer figure (wall time
        # includes waiting for a core).
        print(f"replay: {flight_s:.0f} s of flight in {best:.2f} s wall = {ratio:.0f}x real time, "
              f"{best_cpu:.2f} s CPU = {flight_s / best_cpu:.0f}x "
              f"(target >= {TARGET_X:.0f}x, i.e. < {flight_s / TARGET_X:.1f} s): "
              f"{'PASS' if ratio >= TARGET_X else 'MISS'} (wall)")
        print(f"  {result.details['records']} records, {result.details['inbound_messages']} inbound, "
              f"{result.details['outbound_ticks']} ticks, {result.details['plans_made']} plans; "
              f"setpoints {result.regenerated_setpoints} regenerated vs {result.recorded_setpoints} recorded: "
              f"{'identical' if result.identical else 'DIFFERENT'}")
        for line in result.differences[:5]:
            print(f"    {line}")
        if args.stages:
            spent = timed_stages(path, config)
            print("stages (CPU seconds of one replay):")
            for stage, seconds in spent.items():
                print(f"  {stage:<46} {seconds:6.2f} s  {100 * seconds / spent['total']:5.1f} %")
        if args.profile:
            profiler = cProfile.Profile()
            profiler.enable()
            replay_own(path, config, None)
            profiler.disable()
            stats = pstats.Stats(profiler)
            total = stats.total_tt
            print(f"profile (one replay, {total:.2f} s under cProfile; stages overlap: tick contains planning and guidance):")
            for stage, seconds in stage_times(stats).items():
                print(f"  {stage:<28} {seconds:6.2f} s  {100 * seconds / total:5.1f} %")
            stats.sort_stats("tottime").print_stats(12)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
