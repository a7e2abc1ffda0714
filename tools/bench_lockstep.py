"""Benchmark: a whole lockstep flight (SITL + companion in one process) against real time.

Flies configs/scenarios/default.yaml (the demo: a 700 m survey across an
elephant herd's path, out and back, take-off and landing) with
companion.app.lockstep.fly, both flavors, and optionally one sweep family
draw (`--family crossing_herds --seed 3`, flown as `companion sweep` flies
it). Prints sim seconds per CPU second of this process (the x-real-time
factor of one core; CPU time, so other processes on a shared machine matter
less) and a digest of each flight:

* `setpoints`: a SHA-256 of every setpoint the node streamed, with the sim
  time it went out (`repr` of each field: bit-exact), and of every other
  node output (commands, STATUSTEXT);
* `report`: a SHA-256 of the judge's report (disturbances, protocol events,
  path, animals, failsafes, the companion's counters and events) without its
  wall-clock fields.

An optimisation that changes no behaviour leaves both unchanged; one that
changes only how bytes travel (`--direct`: the lockstep runner hands
the node its translated values without encoding and decoding MAVLink) leaves
the setpoints and the report unchanged too (the wire byte counters aside).

    .venv/bin/python tools/bench_lockstep.py [--flavor px4|ardupilot|both]
        [--family NAME --seed N] [--repeat 1] [--profile] [--direct]

Target: >= 50x real time per core (issue 10 item 6). Reached at af07962,
`--direct --repeat 2` back to back with 27bc091 (the tree before them) on a
2-core machine with other flights on the other core, medians of 3
alternating runs: px4 56.6x (27bc091: 51.7x), both flavors 59.3x (51.2x);
the same changes on 2a2c938 (before the lost-track memory) gave px4 63.3x
against 49.3x, and af07962 alone beside a sweep 63.3x. Noise is +-15 %, so
one run can still come out near 50x. What it took, each change digest-
neutral: the goal substitute's flood (`_astar.nearest`, 7 % of a flight: a
Dijkstra over the whole reachable area) became a breadth-first pass with a
Dijkstra only on ties (4.4 -> 0.9 ms a call); the planner keeps its last
search (a quarter of the 10 Hz replans find the same grid, cost layers,
start and goal, and reuse route and corners); the guide's lattice Dijkstra
queues each node once (-10 % of the guide); np.unique out of the grouping
and ring-cost paths; material_change without a PredictedAnimal per track;
guidance's projection in plain floats. Where the time goes now (py-spy, px4
flight): Planner.plan 36 % (the compiled A* 13 %, about 45 % of it building
the guide; the cost layers 7.7 %, zones and sweep 7 %), SITL World.step 25 %
(judge 4.8 %, telemetry streams 5.2 %), Node.tick 12 % (Guidance.follow 8.6
%), receiving 8.8 %, frozen dataclasses' __init__ 5.6 %.
"""

from __future__ import annotations

import argparse
import cProfile
import hashlib
import json
import logging
import pstats
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from companion.app import lockstep  # noqa: E402
from companion.configfiles.loader import load_config  # noqa: E402
from companion.configfiles.paths import default_config_path  # noqa: E402
from sim.scenario import load_scenario, scenario_from_mapping  # noqa: E402

DEFAULT_SCENARIO = ROOT / "configs" / "scenarios" / "default.yaml"
TARGET_X = 50.0


class Digest:
    """Every node output in order, with the sim time of its pass.

    The flight only keeps (now, outputs) pairs; `finish` hashes them after
    the CPU clock stopped, so the factor measures the flight, not the
    digest's repr and SHA-256 (the outputs are frozen dataclasses)."""

    def __init__(self) -> None:
        self.setpoints = hashlib.sha256()
        self.count = 0
        self._passes: list = []

    def wrap(self, node) -> None:
        tick = node.tick
        keep = self._passes.append

        def recorded(now: float):
            out = tick(now)
            if out:
                keep((now, tuple(out)))
            return out
        node.tick = recorded

    def finish(self) -> None:
        for now, out in self._passes:
            for item in out:
                self.setpoints.update(f"{now!r} {item!r}\n".encode())
                self.count += 1
        self._passes = []


def report_digest(report: dict) -> str:
    data = dict(report)
    data.pop("wall_time_s", None)
    return hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()[:16]


def flight(name: str, flavor: str, family: str | None, seed: int, direct: bool):
    """(scenario, flavor, fly kwargs) of one benchmark flight."""
    if family is None:
        return load_scenario(DEFAULT_SCENARIO), flavor, {}
    from companion.sweep.family import families_dir, load_family
    from companion.sweep.flight import HOLD_AFTER_COMPLETE_S
    from companion.sweep.generate import draw
    loaded = load_config(default_config_path())
    fam = load_family(families_dir() / f"{family}.yaml", loaded.species)
    mapping = draw(fam, seed, loaded.species)
    scenario = scenario_from_mapping(mapping, file=fam.file, species_table=loaded.species)
    return scenario, mapping["flavor"] if flavor == "family" else flavor, {
        "config": loaded.config, "species": loaded.species, "time_limit_s": mapping["time_limit_s"],
        "hold_after_complete_s": HOLD_AFTER_COMPLETE_S}


def fly_once(scenario, flavor: str, kwargs: dict, direct: bool, profile: bool):
    digest = Digest()
    original = lockstep.Node

    class DigestNode(original):          # the node fly() builds, with its tick recorded
        def __init__(self, *a, **k):
            super().__init__(*a, **k)
            digest.wrap(self)

    lockstep.Node = DigestNode
    profiler = cProfile.Profile() if profile else None
    try:
        extra = {"direct": True} if direct else {}
        cpu = time.process_time()
        if profiler:
            profiler.enable()
        result = lockstep.fly(scenario, flavor, **kwargs, **extra)
        if profiler:
            profiler.disable()
        cpu = time.process_time() - cpu
    finally:
        lockstep.Node = original
    digest.finish()
    return result, cpu, digest, profiler


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--flavor", choices=("px4", "ardupilot", "both"), default="both")
    p.add_argument("--family", help="also fly one draw of configs/families/FAMILY.yaml (its own flavor)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--repeat", type=int, default=1, help="runs per flight; the least CPU time is reported")
    p.add_argument("--profile", action="store_true", help="cProfile the (last) flight: tottime and cumtime")
    p.add_argument("--direct", action="store_true",
                   help="lockstep without the MAVLink byte round-trip (fly(direct=True))")
    p.add_argument("--top", type=int, default=40)
    args = p.parse_args()
    logging.getLogger("companion").setLevel(logging.ERROR)      # as a sweep flight runs (sweep.flight)
    flights = [("default", f, None) for f in (("px4", "ardupilot") if args.flavor == "both" else (args.flavor,))]
    if args.family:
        flights.append((f"{args.family}#{args.seed}", "family", args.family))
    total_sim = total_cpu = 0.0
    profiler = None
    for name, flavor, family in flights:
        scenario, fl, kwargs = flight(name, flavor, family, args.seed, args.direct)
        best = None
        for _ in range(max(1, args.repeat)):
            result, cpu, digest, profiler = fly_once(scenario, fl, kwargs, args.direct, args.profile)
            if best is None or cpu < best[1]:
                best = (result, cpu, digest)
        result, cpu, digest = best
        total_sim += result.sim_time_s
        total_cpu += cpu
        rep = result.report
        print(f"{name:>22} {fl:<9} sim {result.sim_time_s:6.1f} s  cpu {cpu:6.2f} s  "
              f"{result.sim_time_s / cpu:5.1f}x real time  complete={result.mission_complete} "
              f"disturbances={rep['disturbances']} plans={rep['companion']['plans']} "
              f"outputs={digest.count} setpoints={digest.setpoints.hexdigest()[:16]} "
              f"report={report_digest(rep)}{' (direct)' if args.direct else ''}")
    factor = total_sim / total_cpu
    print(f"all: sim {total_sim:.1f} s in cpu {total_cpu:.2f} s = {factor:.1f}x real time per core "
          f"({'PASS' if factor >= TARGET_X else 'MISS'}, target >= {TARGET_X:g}x)")
    if profiler is not None:
        stats = pstats.Stats(profiler)
        stats.sort_stats("tottime").print_stats(args.top)
        stats.sort_stats("cumtime").print_stats(args.top)
    return 0


if __name__ == "__main__":
    sys.exit(main())
