"""`companion plan`: solve a YAML scenario, or every problem of a MovingAI benchmark.

    companion plan SCENARIO.yaml [--png FILE] [--json]
    companion plan --map M.map --scen S.scen [--json]

A scenario (schema: companion.studies.plan_scenario) prints the path, waypoints, length,
clearance achieved per animal, expansions and time. A MovingAI scenario prints
one line per problem (with --json one JSON object per line with at least
`length`, `optimal` and `seconds`), then a summary; the exit code is 1 if any
length differs from the file's optimal length by more than 1e-6 relative.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import statistics
import sys
import time
from pathlib import Path
from typing import TextIO

from companion.core.errors import InvalidInput, PlanningError
from companion.core.search import astar
from companion.studies.movingai import from_cell, load_map, load_scen
from companion.studies.plan_picture import plan_canvas
from companion.studies.plan_scenario import load_plan_scenario
from companion.studies.plan_solver import PlanResult, solve

log = logging.getLogger(__name__)

HELP = "plan a path for a YAML scenario, or check a MovingAI benchmark (.map + .scen)"
EXIT_CODES = """exit codes:
  0  a path was found (every benchmark problem matched its optimal length)
  1  no path (start or goal blocked, no path), or a benchmark mismatch
  2  bad input: scenario, map, arguments
  130  interrupted (Ctrl-C)"""
RELATIVE_TOLERANCE = 1e-6


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", nargs="?", type=Path, help="scenario YAML (see companion.studies.plan_scenario)")
    parser.add_argument("--png", type=Path, metavar="FILE", help="draw the grid, keep-outs and path")
    parser.add_argument("--json", action="store_true", help="machine-readable output (JSON lines)")
    parser.add_argument("--species", type=Path, metavar="FILE", help="species table (default configs/species.yaml)")
    parser.add_argument("--map", type=Path, metavar="M.map", help="MovingAI map")
    parser.add_argument("--scen", type=Path, metavar="S.scen", help="MovingAI scenario of that map")


def run(args: argparse.Namespace, out: TextIO | None = None) -> int:
    out = out or sys.stdout
    benchmark = args.map is not None or args.scen is not None
    if benchmark and args.scenario is not None:
        raise InvalidInput("arguments", str(args.scenario), "give either SCENARIO.yaml or --map/--scen, not both")
    if benchmark:
        if args.map is None or args.scen is None:
            raise InvalidInput("arguments", "--map/--scen", "--map and --scen go together")
        if args.png is not None:
            raise InvalidInput("--png", str(args.png), "is only for a YAML scenario")
        return run_movingai(args.map, args.scen, as_json=args.json, out=out)
    if args.scenario is None:
        raise InvalidInput("arguments", None, "give SCENARIO.yaml, or --map M.map --scen S.scen")
    return run_scenario(args.scenario, png=args.png, as_json=args.json, species_file=args.species, out=out)


# ---- YAML scenarios -------------------------------------------------------------

def run_scenario(path: Path, *, png: Path | None = None, as_json: bool = False,
                 species_file: Path | None = None, out: TextIO) -> int:
    species = None
    if species_file is not None:
        from companion.configfiles.reader import load_species
        species = load_species(species_file)
    scenario = load_plan_scenario(path, species)
    result = solve(scenario, timer=time.perf_counter)
    if png is not None:
        plan_canvas(result).save(png)
    if as_json:
        print(json.dumps(result.to_dict()), file=out)
    else:
        print(describe(result), file=out)
        if png is not None:
            print(f"wrote {png}", file=out)
    return 0


def describe(result: PlanResult) -> str:
    """The human-readable report of one plan."""
    s, path = result.scenario, result.path
    g = s.grid
    lines = [
        f"scenario: {s.name} ({s.file})",
        f"grid: {g.rows} rows x {g.cols} cols of {g.cell_m:g} m; search {s.inflation.mode}, "
        f"footprint {s.inflation.footprint}" + (f", fixed n = {s.inflation.n}" if s.inflation.n is not None else ""),
        f"start (row, col) {s.start} -> goal {path.goal}",
    ]
    if path.start_escaped:
        lines.append("note: the start is inside a keep-out; the path first leads out to the nearest free cell")
    if path.goal_substituted:
        lines.append(f"note: the goal {s.goal} is inside a keep-out or unreachable; "
                     f"stopping at the nearest reachable free cell {path.goal}")
    lines.append(f"path: {len(path.cells)} cells, length {result.length_m:.3f} m "
                 f"(search cost {path.cost:.3f} cells), {result.expanded} cells expanded, "
                 f"{result.seconds * 1e6:.1f} µs")
    lines.append(f"waypoints: {len(result.waypoints)}, legs {result.waypoint_length_m:.3f} m")
    for (r, c), (n, e) in zip(result.waypoints.tolist(), result.waypoints_m.tolist()):
        lines.append(f"  cell ({r}, {c})  N {n:.2f} m  E {e:.2f} m")
    if result.clearances:
        lines.append("clearance per animal (from its position; 'legs' = straight flight between waypoints):")
        for animal, c in zip(s.animals, result.clearances):
            status = "ok" if min(c.path_m, c.waypoints_m) + 1e-9 >= c.required_m else "BELOW RADIUS"
            if not animal.inflated:
                status = "overflown (species allows it at this height)"
            lines.append(f"  {c.label}: needs {c.required_m:g} m (n = {animal.radius_cells}); "
                         f"path {c.path_m:.2f} m, legs {c.waypoints_m:.2f} m  {status}")
    return "\n".join(lines)


# ---- MovingAI benchmarks ----------------------------------------------------------

def run_movingai(map_path: Path, scen_path: Path, *, as_json: bool = False, out: TextIO) -> int:
    grid_map = load_map(map_path)
    problems = load_scen(scen_path, grid_map)
    seconds, mismatches, max_rel = [], 0, 0.0
    for p in problems:
        t0 = time.perf_counter()
        try:
            path = astar(grid_map.blocked, p.start, p.goal, mode="octile", escape=False)
            length: float | None = float(path.cost)
            expanded = path.expanded
        except PlanningError as exc:
            log.warning("problem %d: %s", p.index, exc)
            length, expanded = None, 0
        dt = time.perf_counter() - t0
        seconds.append(dt)
        if length is None:
            rel = math.inf
        else:
            rel = abs(length - p.optimal_length) / p.optimal_length if p.optimal_length > 0 else abs(length)
        ok = rel <= RELATIVE_TOLERANCE
        mismatches += not ok
        max_rel = max(max_rel, rel)
        sx, sy = from_cell(*p.start, grid_map.height)
        gx, gy = from_cell(*p.goal, grid_map.height)
        if as_json:
            print(json.dumps({"problem": p.index, "bucket": p.bucket, "start_xy": [sx, sy], "goal_xy": [gx, gy],
                              "length": length, "optimal": p.optimal_length, "seconds": dt,
                              "expanded": expanded, "ok": ok}), file=out)
        else:
            shown = "no path" if length is None else f"{length:.8f}"
            print(f"{p.index:4d}  ({sx},{sy})->({gx},{gy})  length {shown}  optimal {p.optimal_length:.8f}  "
                  f"{dt * 1e6:8.1f} µs  {'ok' if ok else 'MISMATCH'}", file=out)
    summary = {"summary": True, "map": grid_map.name, "problems": len(problems), "mismatches": mismatches,
               "max_relative_error": max_rel if math.isfinite(max_rel) else None,
               "total_seconds": sum(seconds),
               "median_seconds": statistics.median(seconds) if seconds else 0.0}
    if as_json:
        print(json.dumps(summary), file=out)
    else:
        print(f"{grid_map.name}: {len(problems)} problems, {mismatches} mismatches "
              f"(tolerance {RELATIVE_TOLERANCE:g} relative), median {summary['median_seconds'] * 1e6:.1f} µs, "
              f"total {summary['total_seconds'] * 1e3:.2f} ms", file=out)
    return 1 if mismatches else 0
