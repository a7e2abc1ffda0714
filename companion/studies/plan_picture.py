"""One plan as a picture: obstacles, keep-outs, cost band, animals (named,
with their keep-out radius ringed), path and waypoints on the scenario's grid,
with metre axes, a scale bar and a north arrow (used by `companion plan
--png` and the paper's figures)."""

from __future__ import annotations

import numpy as np

from companion.reports import render
from companion.studies.plan_scenario import Animal
from companion.studies.plan_solver import PlanResult

RING_LABEL = "keep-out radius"


def animal_name(animal: Animal) -> str:
    """What the map writes beside an animal: its name, and its species row when it has one."""
    return f"{animal.label} ({animal.species})" if animal.species else animal.label


def plan_canvas(result: PlanResult, *, cell_px: int | None = None, title: str | None = None,
                tick_m: float | None = None) -> render.Canvas:
    """A picture of one plan; `tick_m` is the metre axes' step (default: the Canvas's)."""
    s = result.scenario
    if cell_px is None:
        cell_px = max(1, min(40, 800 // max(s.grid.rows, s.grid.cols)))
    canvas = render.Canvas(s.grid, cell_px, title=title or s.name).axes(tick_m)
    if result.cost is not None:
        canvas.shade(result.cost, render.COST, label="cost band")
    canvas.fill(result.keepout & ~s.obstacles, render.INFLATED, label="keep-out (inflated)")
    canvas.fill(s.obstacles, render.OBSTACLE, label="obstacle")
    animal_cells = np.zeros(s.grid.shape, dtype=bool)
    for a in s.animals:
        animal_cells[a.cell] = True
    canvas.fill(animal_cells, render.ANIMAL, label="animal" if s.animals else None)
    if cell_px < 10:                     # one cell is too small to see: mark the animal
        for a in s.animals:
            canvas.point_m(a.north_m, a.east_m, render.ANIMAL, radius_px=4)
    for a in (a for a in s.animals if a.radius_m > 0):
        canvas.circle_m(a.north_m, a.east_m, a.radius_m, render.CIRCLE, width=max(1, cell_px // 16),
                        label=RING_LABEL)
    canvas.path(result.cells, render.PATH, label=f"path {result.length_m:.2f} m")
    if len(result.waypoints) < len(result.cells):
        canvas.path(result.waypoints, render.PATH_ALT, width=max(1, cell_px // 14),
                    label=f"waypoint legs {result.waypoint_length_m:.2f} m")
    canvas.waypoints(result.waypoints, render.WAYPOINT, label="waypoints")
    canvas.marker(s.start, render.START, label="start")
    canvas.marker(result.path.goal, render.GOAL, label="goal")
    for a in s.animals:
        canvas.label_m(a.north_m, a.east_m, animal_name(a))
    return canvas.scale_bar().north_arrow()      # last: into the emptiest corners
