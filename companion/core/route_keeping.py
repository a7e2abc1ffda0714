"""Commitment: a replan keeps the route being flown while it stays free and about as quick.

    kept = remaining_route(previous_waypoints_ne, vehicle_ne)         # None: off it, or nothing left
    if kept is not None and route_is_free(grid, blocked, kept) and not same_way_round(kept, new_route, centres) \
            and worth_keeping(route_time_m(grid, cost, kept), route_time_m(grid, cost, new_route)):
        fly kept

Two ways round a herd often cost within a few per cent of each other, and
which one is cheaper flips with every track update while the herd walks: a
drone that takes each replan's best route turns back and forth between them
(crossing_herds seed 25: 603 s and 11 decision changes, 400 s and 3 with
the route kept; mixed_groups seed 22: 1114 s, 950 s). So the route in hand is kept
while every leg of it from the vehicle on is a free line on the new grid
(the same test smoothing gives every leg it makes, companion.core.smoothing)
and it costs at most KEEP_FRACTION more than the new best plus KEEP_M: a
route that gets blocked, or that a change made clearly worse, is given up at
once. Only a new route that goes another way round some animal (the loop
of the two winds round a blocking disc's or static zone's centre) has to
beat the kept one by that much; one that goes the same way round refines it
and is taken at once (keeping every refinement cost 1-3.5 % on flights that
never dithered). Costs are the search's (length × (1 + cost layer), metres
at cruise, so the caution rings' slow flight counts), sampled every quarter
cell along both routes alike. Off as shipped (planner.keep_route): README, "Passing behind".
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from companion.core import smoothing
from companion.core.config import StaticZone
from companion.core.grid import GridSpec
from companion.core.polyline import point_at, project
from companion.core.prediction import Disc

KEEP_FRACTION = 0.03
KEEP_M = 10.0
OFF_ROUTE_M = 10.0        # farther from the route than this (tracking, a gust): plan afresh


def remaining_route(route_ne: np.ndarray, vehicle_ne: tuple[float, float]) -> np.ndarray | None:
    """The vehicle, then the route's corners still ahead of its projection
    onto the route (K×2 north, east); None when it is off the route or at its end."""
    pts = np.asarray(route_ne, dtype=float)
    if len(pts) < 2:
        return None
    here = np.array(vehicle_ne, dtype=float)
    cum = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))))
    s0 = project(pts, cum, here)
    ahead = pts[cum > s0 + 1e-6]
    if len(ahead) == 0:
        return None
    if float(np.hypot(*(point_at(pts, cum, s0) - here))) > OFF_ROUTE_M:
        return None
    return np.vstack((here, ahead))


def route_is_free(grid: GridSpec, blocked: np.ndarray, route_ne: np.ndarray) -> bool:
    """Every leg a free line between the cells of its ends, all on the grid."""
    cells = []
    for n, e in np.asarray(route_ne, dtype=float).tolist():
        if not grid.contains_point(n, e):
            return False
        cells.append(grid.world_to_cell(n, e))
    return all(smoothing.line_is_free(blocked, a, b) for a, b in zip(cells[:-1], cells[1:]))


def route_time_m(grid: GridSpec, cost: np.ndarray | None, route_ne: np.ndarray) -> float:
    """The route's cost under the search's model: length × (1 + cost) of the
    cell under each quarter-cell step (module docstring)."""
    pts = np.asarray(route_ne, dtype=float)
    total = 0.0
    for a, b in zip(pts[:-1], pts[1:]):
        length = float(math.hypot(*(b - a)))
        if length <= 0.0:
            continue
        if cost is None:
            total += length
            continue
        steps = max(1, math.ceil(4.0 * length / grid.cell_m))
        mid = a + np.outer((np.arange(steps) + 0.5) / steps, b - a)
        rows = np.clip(np.floor((mid[:, 0] - grid.origin_north_m) / grid.cell_m).astype(np.int64), 0, grid.rows - 1)
        cols = np.clip(np.floor((mid[:, 1] - grid.origin_east_m) / grid.cell_m).astype(np.int64), 0, grid.cols - 1)
        total += length / steps * float((1.0 + cost[rows, cols].astype(float)).sum())
    return total


def worth_keeping(kept_m: float, new_m: float) -> bool:
    """Is the route in hand within the hysteresis of the new best?"""
    return kept_m <= new_m * (1.0 + KEEP_FRACTION) + KEEP_M


def obstacle_points(discs: Sequence[Disc], static_zones: Sequence[StaticZone]) -> np.ndarray:
    """N×2 centres of what a route goes round: the blocking discs, the static zones."""
    points = [(d.north_m, d.east_m) for d in discs]
    for z in static_zones:
        if z.is_box:
            assert z.north_min_m is not None and z.north_max_m is not None
            assert z.east_min_m is not None and z.east_max_m is not None
            points.append(((z.north_min_m + z.north_max_m) / 2, (z.east_min_m + z.east_max_m) / 2))
        else:
            points.append((z.north_m, z.east_m))
    return np.array(points, dtype=float).reshape(-1, 2)


def same_way_round(a_ne: np.ndarray, b_ne: np.ndarray, obstacles_ne: np.ndarray) -> bool:
    """Do two routes between the same ends pass every obstacle (N×2 points)
    on the same side: does the loop of `a` and `b` backwards wind round none?"""
    if len(obstacles_ne) == 0:
        return True
    loop = np.vstack((a_ne, np.asarray(b_ne)[::-1], np.asarray(a_ne)[:1]))
    x0, y0, x1, y1 = (loop[:-1, 0:1], loop[:-1, 1:2], loop[1:, 0:1], loop[1:, 1:2])   # edges × 1
    px, py = np.asarray(obstacles_ne, dtype=float).T                                  # points
    left = (x1 - x0) * (py - y0) - (px - x0) * (y1 - y0)
    up = (y0 <= py) & (py < y1) & (left > 0)
    down = (y1 <= py) & (py < y0) & (left < 0)
    return not np.any(up.sum(axis=0) - down.sum(axis=0))


def kept_route(previous_ne: np.ndarray, vehicle_ne: tuple[float, float], grid: GridSpec, blocked: np.ndarray,
               cost: np.ndarray | None, new_ne: np.ndarray, passes: Callable[[np.ndarray], bool],
               obstacles_ne: np.ndarray) -> np.ndarray | None:
    """The rest of the previous route (vehicle first) if it is still worth
    flying instead of `new_ne` (module docstring); `passes`: the planner's
    other checks of a route (companion.core.passing); `obstacles_ne`: what
    it goes round (obstacle_points). None: take the new one."""
    kept = remaining_route(previous_ne, vehicle_ne)
    if kept is None or not route_is_free(grid, blocked, kept) or not passes(kept):
        return None
    if same_way_round(kept, new_ne, obstacles_ne):
        return None                     # a refinement of the same way round: take it at once
    return kept if worth_keeping(route_time_m(grid, cost, kept), route_time_m(grid, cost, new_ne)) else None
