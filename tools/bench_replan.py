"""Benchmark a full companion replan: predict + inflate + search + smooth.

    .venv/bin/python tools/bench_replan.py                 # 50 tracks, 1000 x 1000 cells of 1 m
    .venv/bin/python tools/bench_replan.py --runs 300 --cost-band --tracks 50
    .venv/bin/python tools/bench_replan.py --clock cpu      # CPU time: robust on a shared machine

The scene: a 900 m survey line (the vehicle at its west end, the goal at its
east end) on a 1000 x 1000 window, with 50 animal tracks: an elephant herd
walking south across the line (swept ~240 m ahead: the path goes round
behind it), giraffes and impala in loose groups to the south, geese to the
north and low-confidence (unknown) detections along the south edge. Every run
advances the clock by 1 / replan_hz and re-predicts the table, as the node
does; the vehicle moves along the previous plan. Prints p50 / p99 / max per
stage in milliseconds. The issue's target: full replan p99 <= 20 ms.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import numpy as np

from companion.configfiles.reader import load_species
from companion.core.config import CompanionConfig, PlannerConfig
from companion.core.guidance import Guidance, VehicleState
from companion.core.messages import AnimalObservation
from companion.core.planner import Planner
from companion.core.tracks import TrackTable


def scene(tracks: int, seed: int) -> list[AnimalObservation]:
    rng = np.random.default_rng(seed)
    out: list[AnimalObservation] = []

    def add(species, n, e, vn=0.0, ve=0.0, conf=0.9):
        out.append(AnimalObservation(0.0, len(out), species, float(n), float(e), 0.0, vn, ve,
                                     position_sigma_m=3.0, velocity_sigma_m_s=0.3, confidence=conf,
                                     source_component=100))

    groups = [  # (share of the tracks, species, centre, spread, velocity, confidence)
        (0.30, "african_elephant", (100, 450), 15, (-1.2, 0.0), 0.9),   # walking across the line
        (0.15, "giraffe", (-250, 720), 20, (0.0, 0.0), 0.9),
        (0.20, "impala", (-380, 170), 20, (0.2, 0.1), 0.9),
        (0.15, "geese", (720, 300), 10, (0.0, 0.0), 0.9),
        (0.20, "unknown", None, 0, (0.0, 0.0), 0.3),
    ]
    for share, species, centre, spread, (vn, ve), conf in groups:
        for _ in range(max(1, round(share * tracks))):
            if len(out) >= tracks:
                break
            if centre is None:   # scattered low-confidence singles along the south edge
                n, e = rng.uniform(-490, -400), rng.uniform(0, 900)
            else:
                n, e = np.asarray(centre) + rng.normal(0, spread, 2)
            add(species, n, e, vn, ve, conf)
    while len(out) < tracks:
        add("impala", -350 + rng.normal(0, 20), 170 + rng.normal(0, 20), 0.4, 0.2)
    return out


def percentiles(values: list[float]) -> str:
    a = np.asarray(values)
    return f"p50 {np.percentile(a, 50):7.2f}  p99 {np.percentile(a, 99):7.2f}  max {a.max():7.2f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--tracks", type=int, default=50)
    ap.add_argument("--cell-m", type=float, default=1.0)
    ap.add_argument("--cost-band", action="store_true", help="add the Nav2-style cost band")
    ap.add_argument("--classic", action="store_true", help="n = 0: animals block only their cell")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--clock", choices=("wall", "cpu"), default="wall",
                    help="cpu: this process's CPU time (robust when other jobs share the cores)")
    args = ap.parse_args()

    base = CompanionConfig()
    cells = 1000
    planner_cfg: PlannerConfig = replace(base.planner, cell_m=args.cell_m, max_window_cells=cells,
                                         window_margin_m=cells * args.cell_m / 2,
                                         cost_band=args.cost_band, classic=args.classic)
    config = replace(base, planner=planner_cfg)
    species = load_species()
    clock = time.perf_counter if args.clock == "wall" else time.process_time
    planner = Planner.from_config(config, species, clock=clock)
    guidance = Guidance.from_config(config)
    table = TrackTable(config.tracks)
    observations = scene(args.tracks, args.seed)
    for obs in observations:
        table.update(obs, 0.0)

    dt = 1.0 / config.planner.replan_hz
    vehicle = VehicleState(0.0, 0.0, 0.0, -40.0)
    goal = (0.0, 900.0, -40.0)
    stages: dict[str, list[float]] = {}
    expanded, shape = [], None
    for k in range(args.runs):
        now = k * dt
        # Fresh detections every cycle, as a 10 Hz detector would send them.
        for obs in observations:
            table.update(replace(obs, time_s=now, north_m=obs.north_m + obs.v_north_m_s * now,
                                 east_m=obs.east_m + obs.v_east_m_s * now), now)
        plan = planner.plan((vehicle.north_m, vehicle.east_m, vehicle.down_m), goal, table.predict(now), now=now)
        for name, ms in plan.timings_ms.items():
            stages.setdefault(name, []).append(ms)
        expanded.append(plan.expanded)
        shape = plan.grid.shape
        sp = guidance.follow(plan, vehicle, now).setpoint
        vehicle = VehicleState(now, vehicle.north_m + sp.v_north_m_s * dt, vehicle.east_m + sp.v_east_m_s * dt,
                               vehicle.down_m)

    print(f"full replan, {args.tracks} tracks, grid {shape[0]}x{shape[1]} cells of {args.cell_m} m, "
          f"{args.runs} runs, {args.clock} clock, cost band {'on' if args.cost_band else 'off'}"
          f"{', classic' if args.classic else ''}")
    for name in ("predict", "inflate", "search", "smooth", "total"):
        print(f"  {name:8s} ms  {percentiles(stages[name])}")
    print(f"  expanded cells: median {int(np.median(expanded))}, max {max(expanded)}")


if __name__ == "__main__":
    main()
