"""Benchmark: the lockstep SITL's speed-up over real time.

One vehicle + 20 animals (a moving herd across the flight line, a random-walk
group and static animals; the judge and detector work on all of them),
physics at 250 Hz, the PX4 flavor with its default 'onboard' streams encoded
to bytes (HEARTBEAT, ATTITUDE 100 Hz, GLOBAL_POSITION_INT 50 Hz,
LOCAL_POSITION_NED 30 Hz, ...), plus a ground-station link, while a lockstep
client arms the vehicle, streams SET_POSITION_TARGET_LOCAL_NED at 20 Hz and
flies an out-and-back leg in OFFBOARD. Every byte the sim sends is encoded
and framed (what the sim costs); the client decodes it only with `--decode`
(a companion's cost, not the sim's: the lockstep tests pay it in the node).

    .venv/bin/python tools/bench_sim.py [--route clear|through] [--repeat 3]
        [--sim-seconds 120] [--decode] [--profile] [--digest]

Prints sim seconds per CPU second and per wall second (target: >= 100x on
one core). `--digest` also prints a SHA-256 of every byte the sim sent and of
its report: an optimisation that changes no behaviour leaves it unchanged.
"""

from __future__ import annotations

import argparse
import cProfile
import hashlib
import json
import pstats
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from companion.mavlink import dialect as d  # noqa: E402
from companion.mavlink.codec import Codec  # noqa: E402
from sim.scenario import scenario_from_mapping  # noqa: E402
from sim.world import World  # noqa: E402


def scenario():
    herd = [{"id": f"ele-{i}", "species": "african_elephant", "offset_north_m": 8.0 * (i % 4),
             "offset_east_m": 8.0 * (i // 4)} for i in range(10)]
    walkers = [{"id": f"imp-{i}", "species": "impala", "offset_north_m": 4.0 * i, "offset_east_m": 0.0}
               for i in range(5)]
    static = [{"id": f"gir-{i}", "species": "giraffe", "north_m": 250.0 + 20 * i, "east_m": 300.0}
              for i in range(5)]
    return scenario_from_mapping({
        "origin": {"lat_deg": -19.285, "lon_deg": 23.437, "alt_m": 945},
        "seed": 3,
        "wind": {"east_m_s": -2, "gust_sigma_m_s": 0.5, "gust_time_constant_s": 2},
        "detector": {"range_m": 400, "rate_hz": 5},
        "animals": [
            {"herd": "elephants", "north_m": 300, "east_m": 150, "members": herd,
             "motion": {"model": "waypoints", "waypoints": [[-300, 150]], "speed_m_s": 1.2}},
            {"herd": "impala", "north_m": -200, "east_m": 100, "members": walkers,
             "motion": {"model": "random_walk", "speed_m_s": 0.8, "turn_rate_deg_s": 20, "segment_s": 3,
                        "bounds": {"north_min_m": -300, "north_max_m": -100,
                                   "east_min_m": 0, "east_max_m": 200}}},
            *static,
        ],
    }, file="bench.yaml")


ROUTES = {
    # out and back across the herd's path and past the giraffes: the judge works hard
    "through": ((400.0, 300.0, -40.0), (0.0, 0.0, -40.0)),
    # out and back west, outside every caution ring: the judge's quiet path
    "clear": ((0.0, -400.0, -40.0), (0.0, 0.0, -40.0)),
}


def fly(world: World, sim_seconds: float, decode: bool = False, gcs: bool = True,
        route: str = "through", digest=None) -> dict:
    world.add_endpoint("companion", "onboard")
    world.add_endpoint("gcs", "normal")
    if not gcs:
        world.autopilot._links["gcs"].clear()     # the link exists but streams nothing
    tx, rx, gcs_rx = Codec(245, 191), Codec(245, 191), Codec(255, 190)
    received = {"companion": 0, "gcs": 0, "bytes": 0}
    next_sp, sp = 0.0, (0.0, 0.0, -40.0)

    def command(cmd, *params):
        p = list(params) + [0.0] * (7 - len(params))
        world.feed(tx.encode(d.MAVLink_command_long_message(1, 1, cmd, 0, *p)), "companion")

    while world.now < sim_seconds:
        now = world.now
        if 6.0 <= now < 6.004:
            command(d.MAV_CMD_COMPONENT_ARM_DISARM, 1)
        if 7.5 <= now < 7.504:
            command(d.MAV_CMD_DO_SET_MODE, 1, 6, 0)
        if now >= next_sp:
            if now >= 25.0:
                leg = int((now - 25.0) // 60.0) % 2
                sp = ROUTES[route][leg]
            world.feed(tx.encode(d.MAVLink_set_position_target_local_ned_message(
                int(now * 1000), 1, 1, d.MAV_FRAME_LOCAL_NED, 2552, *sp, 0, 0, 0, 0, 0, 0, 0, 0)),
                "companion")
            next_sp += 0.05
        world.step()
        out = world.drain()
        received["bytes"] += len(out["companion"]) + len(out.get("gcs", b""))
        if digest is not None:
            digest.update(out["companion"])
            digest.update(b"|")
            digest.update(out["gcs"])
        if decode:
            received["companion"] += len(rx.decode(out["companion"]))
            received["gcs"] += len(gcs_rx.decode(out["gcs"]))
    return received


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sim-seconds", type=float, default=120.0)
    parser.add_argument("--profile", action="store_true")
    parser.add_argument("--route", choices=sorted(ROUTES), default="through")
    parser.add_argument("--repeat", type=int, default=3,
                        help="runs; the best (least disturbed by other processes) is reported")
    parser.add_argument("--no-gcs", action="store_true", help="only the companion link streams "
                        "(what the lockstep tests use); default: the companion and a ground station")
    parser.add_argument("--decode", action="store_true",
                        help="also decode every byte in the lockstep client (a companion's cost, not the sim's)")
    parser.add_argument("--digest", action="store_true",
                        help="print a SHA-256 of the bytes sent and of the report (behaviour fingerprint)")
    args = parser.parse_args()
    best = None
    for _ in range(max(1, args.repeat)):
        world = World.from_scenario(scenario(), "px4", param_overrides={"SIM_EKF_READY_T": 5.0})
        assert len(world.animals) == 20
        profiler = cProfile.Profile() if args.profile else None
        digest = hashlib.sha256() if args.digest else None
        start, cpu_start = time.perf_counter(), time.process_time()
        if profiler:
            profiler.enable()
        received = fly(world, args.sim_seconds, args.decode, gcs=not args.no_gcs, route=args.route,
                       digest=digest)
        if profiler:
            profiler.disable()
        run = (time.process_time() - cpu_start, time.perf_counter() - start, world, received, profiler)
        if digest is not None:
            report = json.dumps(world.report_dict(), sort_keys=True, default=str).encode()
            print(f"digest: bytes={digest.hexdigest()[:16]} "
                  f"report={hashlib.sha256(report).hexdigest()[:16]} state={hash(world.state):x}")
        if best is None or run[0] < best[0]:
            best = run
    cpu, wall, world, received, profiler = best
    # CPU time is what one core spent on it; on a shared machine wall time also
    # counts the time other processes held the core.
    print(f"best of {max(1, args.repeat)}: route={args.route} flavor=px4 "
          f"animals={len(world.animals)} physics=250 Hz steps={world.steps} "
          f"sim={world.now:.1f} s wall={wall:.2f} s cpu={cpu:.2f} s "
          f"speed-up={world.now / wall:.0f}x wall, {world.now / cpu:.0f}x cpu "
          f"({1e6 * cpu / world.steps:.1f} us per step)")
    print(f"decoded by the client: companion={received['companion']} gcs={received['gcs']} "
          f"bytes encoded={received['bytes']} ({received['bytes'] / world.now:.0f} B/s) "
          f"mode={world.autopilot.logic.mode.value} "
          f"max_alt={world.report_dict()['path']['max_altitude_m']:.1f} m "
          f"north={world.state.north_m:.0f} east={world.state.east_m:.0f} "
          f"detector_reports={world.detector.reports if world.detector else 0} "
          f"disturbances={world.report_dict()['disturbances']}")
    if profiler:
        pstats.Stats(profiler).sort_stats("tottime").print_stats(20)
    return 0


if __name__ == "__main__":
    sys.exit(main())
