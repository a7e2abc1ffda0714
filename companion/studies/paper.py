"""The paper, reproduced: its 14x10 map planned with n = 0, 1, 2.

Writes figures in the style of the paper's Figs. 8-10 (grid, obstacles,
inflated cells, path; start yellow, goal green) as fig8_n0.png, fig9_n1.png
and fig10_n2.png, each with two panels: the paper's model (cross footprint,
diagonal 1.4, Manhattan heuristic) and ours (disk footprint, octile). The
axes are in metres: the map's cells are 1 m from 0, so the paper's column x
(row y) lies between the ticks x - 1 and x (y - 1 and y). Prints a
table in the style of its Table 1: our median time per plan next to the
paper's MATLAB seconds.

    companion paper [--out DIR] [--runs N]
    companion demo                      (for now the same, writing to out/)

The paper's own obstacle layout is not available; the scenario file
(configs/plans/paper_14x10.yaml) says so and is our design.
"""

from __future__ import annotations

import argparse
import logging
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

from companion.reports import render
from companion.studies.plan_picture import plan_canvas
from companion.studies.plan_scenario import PlanScenario, load_plan_scenario
from companion.studies.plan_solver import PlanResult, plan, solve

log = logging.getLogger(__name__)

HELP = "reproduce the paper's Figs. 8-10 and Table 1 (n = 0, 1, 2 on its 14x10 map)"
EXIT_CODES = """exit codes:
  0  reproduced (figures written, table printed)
  1  a plan failed (no path on the paper's map)
  2  bad input: arguments
  130  interrupted (Ctrl-C)"""
PAPER_SCENARIO = Path(__file__).resolve().parents[2] / "configs" / "plans" / "paper_14x10.yaml"
PAPER_SECONDS = {0: 3.687, 1: 4.566, 2: 7.829}        # Table 1 (MATLAB 2023a)
FIGURES = {0: "fig8_n0.png", 1: "fig9_n1.png", 2: "fig10_n2.png"}
MODELS = (("paper", "cross", "paper model: cross, diagonal 1.4, Manhattan h"),
          ("octile", "disk", "ours: disk, diagonal sqrt 2, octile h"))


@dataclass(frozen=True)
class Row:
    n: int
    paper_model_s: float        # median seconds per plan, the paper's model
    our_model_s: float          # median seconds per plan, our model
    paper_s: float              # the paper's Table 1
    paper_length_m: float
    our_length_m: float


def variants(base: PlanScenario, n: int) -> list[tuple[str, PlanScenario]]:
    return [(label, base.with_inflation(n=n, mode=mode, footprint=footprint))
            for mode, footprint, label in MODELS]


def median_seconds(scenario: PlanScenario, runs: int, timer: Callable[[], float]) -> float:
    """Median wall time of one plan (inflation + search + pruning)."""
    plan(scenario)  # warm caches
    times = []
    for _ in range(runs):
        t0 = timer()
        plan(scenario)
        times.append(timer() - t0)
    return statistics.median(times)


def figure(results: list[tuple[str, PlanResult]], n: int, cell_px: int = 36):
    panels = []
    for label, result in results:
        canvas = plan_canvas(result, cell_px=cell_px, tick_m=1.0, title=f"n = {n} - {label}")
        panels.append(canvas.image())
    return render.side_by_side(panels)


def reproduce(out_dir: Path, *, runs: int = 2000, scenario_path: Path = PAPER_SCENARIO,
              timer: Callable[[], float] = time.perf_counter) -> list[Row]:
    base = load_plan_scenario(scenario_path)
    rows = []
    for n in (0, 1, 2):
        results = [(label, solve(s)) for label, s in variants(base, n)]
        render.save_image(figure(results, n), out_dir / FIGURES[n])
        (_, paper_s), (_, ours_s) = variants(base, n)
        rows.append(Row(n, median_seconds(paper_s, runs, timer), median_seconds(ours_s, runs, timer),
                        PAPER_SECONDS[n], results[0][1].length_m, results[1][1].length_m))
    return rows


def table(rows: list[Row]) -> str:
    lines = ["Table 1 (paper) next to ours: time to generate the path on the 14x10 map",
             f"{'n':>2} | {'paper model':>12} | {'our model':>10} | {'paper (MATLAB)':>14} | "
             f"{'speed-up':>9} | {'length paper/ours (m)':>21}",
             f"{'':>2} | {'µs median':>12} | {'µs median':>10} | {'s':>14} | {'x':>9} |"]
    for r in rows:
        lines.append(f"{r.n:>2} | {r.paper_model_s * 1e6:12.1f} | {r.our_model_s * 1e6:10.1f} | "
                     f"{r.paper_s:14.3f} | {r.paper_s / r.paper_model_s:9.0f} | "
                     f"{r.paper_length_m:10.3f} / {r.our_length_m:.3f}")
    lines.append("speed-up = the paper's seconds / our time for the paper's model (one plan: "
                 "inflation + A* + waypoint pruning; median of many runs)")
    return "\n".join(lines)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, default=Path("out"), metavar="DIR",
                        help="where the PNG figures go (default: out/)")
    parser.add_argument("--runs", type=int, default=2000, help="timed plans per n and model (default 2000)")
    parser.add_argument("--scenario", type=Path, default=PAPER_SCENARIO, help=argparse.SUPPRESS)


def run(args: argparse.Namespace, out: TextIO | None = None) -> int:
    out = out or sys.stdout
    if args.runs < 1:
        from companion.core.errors import InvalidInput
        raise InvalidInput("--runs", args.runs, "must be >= 1")
    rows = reproduce(args.out, runs=args.runs, scenario_path=args.scenario)
    print(table(rows), file=out)
    for n in (0, 1, 2):
        print(f"wrote {args.out / FIGURES[n]}", file=out)
    return 0
