"""The planning window: which grid a plan searches, and where a goal beyond it is aimed.

    grid = window(vehicle_ned, goal_ned, config.planner, geofence)
    wide = window(vehicle_ned, goal_ned, config.planner, geofence, widest=True)
    goal_ne, clipped = clip_goal(grid, vehicle_ne, goal_ne)

A window of `cell_m` cells around the vehicle and the goal, padded by
`window_margin_m` (`widest`: by as much as fits), clipped to the geofence box (one blocked cell of border
kept) and at most `max_window_cells` a side, its origin snapped to whole
cells so successive plans share one lattice. The vehicle is always on it,
even outside the fence (it escapes inward).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from companion.core.config import GeofenceConfig, PlannerConfig
from companion.core.grid import GridSpec


def window(vehicle: Sequence[float], goal: Sequence[float], cfg: PlannerConfig,
           fence: GeofenceConfig | None, widest: bool = False) -> GridSpec:
    """The grid for a plan from `vehicle` to `goal` (NED metres; see the module docstring)."""
    cell = cfg.cell_m
    max_len = cfg.max_window_cells * cell
    margin = max_len if widest else cfg.window_margin_m
    axes = []
    for axis, (fence_lo, fence_hi) in enumerate(_fence_ranges(fence)):
        v, g = vehicle[axis], goal[axis]
        lo, hi = min(v, g) - margin, max(v, g) + margin
        # Nothing outside the fence is usable; keep one blocked cell of it as a border.
        lo, hi = max(lo, fence_lo - cell), min(hi, fence_hi + cell)
        # The vehicle is always on the grid (even outside the fence: it escapes inward).
        lo, hi = min(lo, v - 2 * cell), max(hi, v + 2 * cell)
        if hi - lo > max_len:
            span = abs(g - v)
            if span + 4 * cell <= max_len:
                # Both fit: shrink the margins evenly.
                lo = min(v, g) - (max_len - span) / 2
            else:
                # The goal is too far: look ahead from the vehicle, keep a little behind it.
                behind = min(margin, 0.1 * max_len)
                lo = v - behind if g >= v else v + behind - max_len
                lo = max(lo, v - max_len + 2 * cell)
            hi = lo + max_len
        lo = math.floor(lo / cell) * cell
        n = min(cfg.max_window_cells, max(1, math.ceil((hi - lo) / cell - 1e-9)))
        axes.append((lo, n))
    (north0, rows), (east0, cols) = axes
    return GridSpec(north0, east0, cell, rows, cols)


def _fence_ranges(f: GeofenceConfig | None) -> tuple[tuple[float, float], tuple[float, float]]:
    if f is None:
        return (-math.inf, math.inf), (-math.inf, math.inf)
    return (f.north_min_m, f.north_max_m), (f.east_min_m, f.east_max_m)


def clip_goal(grid: GridSpec, vehicle_ne: tuple[float, float],
              goal_ne: tuple[float, float]) -> tuple[tuple[float, float], bool]:
    """The goal, or where the straight line to it leaves the window (half a cell inside)."""
    if grid.contains_point(*goal_ne):
        return goal_ne, False
    inset = 0.5 * grid.cell_m
    lo_n, lo_e = grid.origin_north_m + inset, grid.origin_east_m + inset
    hi_n = grid.origin_north_m + grid.rows * grid.cell_m - inset
    hi_e = grid.origin_east_m + grid.cols * grid.cell_m - inset
    vn, ve = vehicle_ne
    dn, de = goal_ne[0] - vn, goal_ne[1] - ve
    t = 1.0
    for start, delta, lo, hi in ((vn, dn, lo_n, hi_n), (ve, de, lo_e, hi_e)):
        if delta > 0:
            t = min(t, (hi - start) / delta)
        elif delta < 0:
            t = min(t, (lo - start) / delta)
    t = max(t, 0.0)
    n = min(max(vn + t * dn, lo_n), hi_n)
    e = min(max(ve + t * de, lo_e), hi_e)
    return (n, e), True
