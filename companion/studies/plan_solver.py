"""Solving a `companion plan` scenario (companion.studies.plan_scenario):
inflate its animals, search, prune, and measure the result.

No file or clock access of its own: pass `timer=time.perf_counter` to
`solve` to have the planning timed.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from companion.core import inflation
from companion.core.search import Path as SearchPath
from companion.core.search import astar
from companion.core.smoothing import prune
from companion.studies.plan_scenario import PlanScenario


@dataclass(frozen=True)
class AnimalClearance:
    label: str
    required_m: float             # the radius the keep-out was built from
    path_m: float                 # nearest path cell centre to the animal
    waypoints_m: float            # nearest point of the straight legs between waypoints
    path_cells: float             # nearest path cell, in cells from the animal's cell


@dataclass(frozen=True, eq=False)
class PlanResult:
    scenario: PlanScenario
    path: SearchPath
    blocked: np.ndarray           # obstacles | inflated animals: what the search saw
    keepout: np.ndarray           # inflated animal cells only
    cost: np.ndarray | None       # the cost band, when on
    waypoints: np.ndarray         # K×2 (row, col)
    waypoints_m: np.ndarray       # K×2 (north_m, east_m) of the waypoint cell centres
    length_m: float               # Euclidean length of the cell path
    waypoint_length_m: float      # length of the straight legs between waypoints
    clearances: tuple[AnimalClearance, ...]
    expanded: int
    seconds: float                # inflation + search + pruning, 0.0 when untimed

    @property
    def cells(self) -> np.ndarray:
        return self.path.cells

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able summary (what `companion plan --json` prints)."""
        return {
            "scenario": self.scenario.name,
            "mode": self.scenario.inflation.mode,
            "footprint": self.scenario.inflation.footprint,
            "start": list(self.scenario.start),
            "goal": list(self.path.goal),
            "start_escaped": self.path.start_escaped,
            "goal_substituted": self.path.goal_substituted,
            "cells": self.path.cells.tolist(),
            "waypoints": self.waypoints.tolist(),
            "waypoints_m": [[round(n, 3), round(e, 3)] for n, e in self.waypoints_m.tolist()],
            "length_m": round(self.length_m, 6),
            "waypoint_length_m": round(self.waypoint_length_m, 6),
            "cost": round(float(self.path.cost), 6),
            "expanded": int(self.expanded),
            "seconds": self.seconds,
            "clearance": [
                {"animal": c.label, "required_m": c.required_m, "path_m": round(c.path_m, 3),
                 "waypoints_m": round(c.waypoints_m, 3), "path_cells": round(c.path_cells, 3)}
                for c in self.clearances],
        }


def keepout_mask(scenario: PlanScenario) -> np.ndarray:
    """Cells blocked by the inflated animals (without static obstacles)."""
    live = [a for a in scenario.animals if a.inflated]
    centres = np.array([a.cell for a in live], dtype=np.int64).reshape(-1, 2)
    radii = np.array([a.radius_cells for a in live], dtype=np.int64)
    return inflation.stamp(scenario.grid.shape, centres, radii, scenario.inflation.footprint)


@dataclass(frozen=True, eq=False)
class GridPlan:
    """What planning itself produces (the part that is timed)."""
    keepout: np.ndarray
    blocked: np.ndarray
    cost: np.ndarray | None
    path: SearchPath
    waypoints: np.ndarray


def plan(scenario: PlanScenario) -> GridPlan:
    """Inflate the animals, search, prune. Raises PlanningError subclasses."""
    settings = scenario.inflation
    keepout = keepout_mask(scenario)
    blocked = keepout | scenario.obstacles
    cost = None
    if settings.band_m > 0 and settings.band_weight > 0:
        live = [a for a in scenario.animals if a.inflated]
        cost = inflation.cost_band(scenario.grid.shape,
                                   np.array([a.cell for a in live], dtype=np.int64).reshape(-1, 2),
                                   np.array([a.radius_cells for a in live], dtype=np.int64),
                                   settings.band_m / scenario.grid.cell_m, settings.band_weight)
    path = astar(blocked, scenario.start, scenario.goal, mode=settings.mode, cost=cost)
    return GridPlan(keepout, blocked, cost, path, prune(blocked, path.cells, cost))


def solve(scenario: PlanScenario, timer: Callable[[], float] | None = None) -> PlanResult:
    """Plan and measure the result (length, clearance per animal). `seconds`
    covers plan() only (inflation + search + pruning), when a timer is given."""
    t0 = timer() if timer else 0.0
    p = plan(scenario)
    seconds = (timer() - t0) if timer else 0.0
    keepout, blocked, cost, path, waypoints = p.keepout, p.blocked, p.cost, p.path, p.waypoints

    grid = scenario.grid
    cells_m = grid.cells_to_world(path.cells)
    waypoints_m = grid.cells_to_world(waypoints)
    length_m = float(np.hypot(*np.diff(cells_m, axis=0).T).sum()) if len(cells_m) > 1 else 0.0
    wp_length_m = float(np.hypot(*np.diff(waypoints_m, axis=0).T).sum()) if len(waypoints_m) > 1 else 0.0
    clearances = []
    if scenario.animals:
        positions = np.array([(a.north_m, a.east_m) for a in scenario.animals])
        centres = np.array([a.cell for a in scenario.animals], dtype=np.int64)
        by_cell = inflation.clearance_cells(path.cells, centres)
        # From each animal's true position: to the nearest path cell centre, and
        # to the straight legs the vehicle will fly between waypoints.
        by_centre = np.sqrt(((cells_m[None, :, :] - positions[:, None, :]) ** 2).sum(axis=2)).min(axis=1)
        by_leg = inflation.polyline_clearance(waypoints_m, positions)
        for a, pc, pm, lm in zip(scenario.animals, by_cell, by_centre, by_leg):
            clearances.append(AnimalClearance(a.label, a.radius_m, float(pm), float(lm), float(pc)))
    return PlanResult(scenario, path, blocked, keepout, cost, waypoints, waypoints_m, length_m,
                      wp_length_m, tuple(clearances), path.expanded, seconds)
