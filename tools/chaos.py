"""Kill, stop and restart the companion at random moments: do the animals stay safe?

    python tools/chaos.py [--runs 6] [--seed 1] [--flavors px4,ardupilot]
                          [--scenarios default,approaching_animal] [--fly-on 300]

Each run flies a scenario in lockstep (companion.app.handover) with the
shipped config (configs/default.yaml: the autopilot guard on, resume: hold;
the scenario's mission replaces the config's), stops the
companion at a random moment of its flight as one of

* `kill`: SIGKILL, no shutdown at all (the autopilot's own failsafes act),
* `term`: SIGTERM, the clean stop (the hand-over to the autopilot's hold),
* `restart`: SIGKILL, then a new companion on the flying vehicle (resume: hold),

then flies on for `--fly-on` s of sim time and judges by ground truth:
disturbances after the stop, seconds descending inside a caution ring, and
how the vehicle ends. One row per run, then a summary per flavor. Exit code
0 when every run disturbed nobody and never descended inside a ring, else 1.
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import random
import sys
import time

from companion.app.handover import describe, restart_companion, stop_and_fly_on
from companion.app.lockstep import companion_config
from companion.configfiles.loader import load_config
from companion.configfiles.paths import default_config_path
from sim.scenario import load_scenario, scenarios_dir

HOWS = ("kill", "term", "restart")
EARLIEST_S = 30.0          # sim s: after the take-off has begun


def one_run(scenario, flavor: str, how: str, stop_at_s: float, fly_on_s: float, base, species) -> dict:
    config = companion_config(scenario, base)
    if how != "restart":
        outcome = stop_and_fly_on(scenario, flavor, config, stop_at_s=stop_at_s, how=how, fly_on_s=fly_on_s)
        return {"safe": outcome.safe, "disturbances": outcome.disturbances,
                "descent_s": outcome.descents_in_ring, "text": describe(outcome)}
    stopped = stop_and_fly_on(scenario, flavor, config, stop_at_s=stop_at_s, how="kill", fly_on_s=2.0)
    config = dataclasses.replace(config, mission=dataclasses.replace(config.mission, resume="hold"))
    again = restart_companion(stopped.world, config, species, run_s=fly_on_s)
    disturbances = stopped.disturbances + again.disturbances
    return {"safe": disturbances == 0 and stopped.descents_in_ring == 0, "disturbances": disturbances,
            "descent_s": stopped.descents_in_ring,
            "text": f"restart at {stop_at_s:.0f} s: new companion {again.phase}, modes {'>'.join(again.modes)}, "
                    f"{disturbances} disturbed, {'airborne' if again.airborne else 'down'}"}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--runs", type=int, default=6, help="runs per flavor and scenario")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--flavors", default="px4,ardupilot")
    p.add_argument("--scenarios", default="default,approaching_animal")
    p.add_argument("--fly-on", type=float, default=300.0, help="sim seconds flown after the stop")
    args = p.parse_args(argv)
    logging.disable(logging.WARNING)            # the companion's announcements, thousands of them
    rng = random.Random(args.seed)
    loaded = load_config(default_config_path())
    base, species = loaded.config, loaded.species
    totals: dict[str, list[dict]] = {}
    started = time.perf_counter()
    for name in args.scenarios.split(","):
        scenario = load_scenario(scenarios_dir() / f"{name}.yaml")
        for flavor in args.flavors.split(","):
            for _ in range(args.runs):
                how = rng.choice(HOWS)
                stop_at_s = round(rng.uniform(EARLIEST_S, scenario.time_limit_s * 0.6), 1)
                run = one_run(scenario, flavor, how, stop_at_s, args.fly_on, base, species)
                totals.setdefault(flavor, []).append(run)
                print(f"{name:<20} {flavor:<9} {'ok  ' if run['safe'] else 'FAIL'} {run['text']}", flush=True)
    print()
    for flavor, runs in totals.items():
        safe = sum(r["safe"] for r in runs)
        print(f"{flavor:<9} {safe}/{len(runs)} safe, {sum(r['disturbances'] for r in runs)} disturbances, "
              f"{sum(r['descent_s'] for r in runs):.1f} s descending inside a ring")
    print(f"({time.perf_counter() - started:.0f} s)")
    return 0 if all(r["safe"] for runs in totals.values() for r in runs) else 1


if __name__ == "__main__":
    sys.exit(main())
