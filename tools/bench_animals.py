#!/usr/bin/env python3
"""Per-physics-step cost of the SITL's animal world: AnimalField.advance +
positions(), Judge.step and Detector.update, with 20 animals at 250 Hz.

The animals are the default scenario's 16 (a walking elephant herd with
flight responses, static giraffes, random-walking impala and geese) plus 4
static extras; the drone flies the survey line (east at 5 m/s, 40 m) so it
spends time inside the elephants' and giraffes' caution rings, then returns.

    .venv/bin/python tools/bench_animals.py            # 10 simulated minutes
    .venv/bin/python tools/bench_animals.py --minutes 2
"""

from __future__ import annotations

import argparse
import time

from companion.animals.field import AnimalField
from companion.animals.specs import AnimalSpec
from companion.configfiles.reader import load_species
from sim.detector import Detector
from sim.judge import Judge
from sim.scenario import default_scenario_path, load_scenario


def drone_at(t: float) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """Out along the survey line and back (position, velocity)."""
    leg = 800.0 / 5.0
    phase = t % (2 * leg)
    if phase < leg:
        return (0.0, 5.0 * phase, -40.0), (0.0, 5.0, 0.0)
    return (0.0, 800.0 - 5.0 * (phase - leg), -40.0), (0.0, -5.0, 0.0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--minutes", type=float, default=10.0, help="simulated minutes (default 10)")
    ap.add_argument("--rate-hz", type=float, default=250.0, help="physics rate (default 250)")
    args = ap.parse_args()

    table = load_species()
    scenario = load_scenario(default_scenario_path(), table)
    specs = list(scenario.animals) + [AnimalSpec(f"extra-{k}", "impala", -500.0, 100.0 * k) for k in range(4)]
    field = AnimalField(specs, seed=scenario.seed)
    judge = Judge.for_field(field, table)
    detector = Detector(scenario.detector, seed=scenario.seed)
    dt = 1.0 / args.rate_hz
    steps = int(args.minutes * 60.0 * args.rate_hz)
    tracks = [drone_at(k * dt) for k in range(steps)]

    spent = {"animals": 0.0, "judge": 0.0, "detector": 0.0}
    clock = time.perf_counter
    reports = 0
    for k in range(steps):
        t = k * dt
        pos, vel = tracks[k]
        t0 = clock()
        field.advance(t, pos)
        animals = field.positions()
        t1 = clock()
        judge.step(t, pos, vel, animals)
        t2 = clock()
        reports += len(detector.update(t, pos, field))
        t3 = clock()
        spent["animals"] += t1 - t0
        spent["judge"] += t2 - t1
        spent["detector"] += t3 - t2

    print(f"{len(specs)} animals, {args.rate_hz:g} Hz, {args.minutes:g} simulated minutes ({steps} steps)")
    total = 0.0
    for name, seconds in spent.items():
        total += seconds
        print(f"  {name:9s} {seconds / steps * 1e6:6.2f} us/step")
    print(f"  {'total':9s} {total / steps * 1e6:6.2f} us/step"
          f"  ({steps * dt / total:,.0f}x real time for these three alone)")
    print(f"  {len(judge.disturbances())} disturbances, {len(judge.protocol_events())} protocol events,"
          f" {reports} detector reports")


if __name__ == "__main__":
    main()
