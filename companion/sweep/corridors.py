"""The corridor half of a family's solvability rule (companion.sweep.generate):
a keep-out-free path links every consecutive pair of mission points.

    corridors_open(points, keep_out_m, paths, sample_step_s, half_m, corridors) -> bool

At every `corridors.step_s` from `corridors.may_close_until_s` to the end of
`paths` (the animals' TRUE paths, sampled every `sample_step_s`), on a
`corridors.cell_m` grid over the box of +-`half_m` about home, a cell is
blocked when any part of it lies within an animal's keep-out radius +
the family's clearance margin + the farthest that animal moves in half a
check step (so a path free at one check is free for half a step either
side). A* (companion.core.search, 8-connected, no corner cutting) must then
find a path between each consecutive pair of points. Paths may differ from
check to check: the drone can wait and re-route, it needs a way at every
moment, not one way for the whole flight. Conservative: a keep-out with a
safe height above it is still treated as a wall.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from companion.core.errors import PlanningError
from companion.core.search import astar
from companion.sweep.family import Corridors


def corridors_open(points: Sequence[tuple[float, float]], keep_out_m: np.ndarray, paths: np.ndarray,
                   sample_step_s: float, half_m: float, corridors: Corridors) -> bool:
    """The module docstring's rule; `keep_out_m` per animal (keep-out +
    margin), `paths` of shape (T, N, 2) north/east."""
    if paths.shape[1] == 0 or len(points) < 2:
        return True
    cell = corridors.cell_m
    size = int(math.ceil(2 * half_m / cell))
    cells = [(_index(n, half_m, cell, size), _index(e, half_m, cell, size)) for n, e in points]
    stride = max(1, int(round(corridors.step_s / sample_step_s)))
    per_sample_m = np.linalg.norm(np.diff(paths, axis=0), axis=-1).max(axis=0) if len(paths) > 1 else 0.0
    # Half a check step of motion either side, and half a cell's diagonal (any part of the cell).
    reach = keep_out_m + per_sample_m * stride / 2 + cell * math.sqrt(0.5)
    centres = -half_m + (np.arange(size) + 0.5) * cell
    first = int(math.ceil(corridors.may_close_until_s / sample_step_s))
    for k in range(first, len(paths), stride):
        blocked = _blocked(paths[k], reach, centres, half_m, cell)
        if not all(_connected(blocked, a, b) for a, b in zip(cells, cells[1:])):
            return False
    return True


def _index(value_m: float, half_m: float, cell_m: float, size: int) -> int:
    return min(max(int((value_m + half_m) // cell_m), 0), size - 1)


def _blocked(positions: np.ndarray, reach_m: np.ndarray, centres: np.ndarray, half_m: float,
             cell_m: float) -> np.ndarray:
    """Cells whose centre lies within each animal's reach."""
    size = len(centres)
    out = np.zeros((size, size), dtype=bool)
    for (north, east), r in zip(positions.tolist(), reach_m.tolist()):
        r0, r1 = _window(north, r, half_m, cell_m, size)
        c0, c1 = _window(east, r, half_m, cell_m, size)
        if r0 >= r1 or c0 >= c1:
            continue
        dn = (centres[r0:r1] - north)[:, None]
        de = (centres[c0:c1] - east)[None, :]
        out[r0:r1, c0:c1] |= dn * dn + de * de <= r * r
    return out


def _window(centre_m: float, reach_m: float, half_m: float, cell_m: float, size: int) -> tuple[int, int]:
    lo = int(math.floor((centre_m - reach_m + half_m) / cell_m))
    hi = int(math.ceil((centre_m + reach_m + half_m) / cell_m)) + 1
    return max(lo, 0), min(hi, size)


def _connected(blocked: np.ndarray, a: tuple[int, int], b: tuple[int, int]) -> bool:
    if a == b:
        return not blocked[a]
    try:
        astar(blocked, a, b, escape=False)
    except PlanningError:       # StartBlocked, GoalBlocked, NoPath
        return False
    return True
