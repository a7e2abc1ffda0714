"""Line-of-sight pruning of a cell path into waypoints.

``line_is_free(blocked, a, b)`` walks the straight segment between the
centres of cells a and b exactly (a supercover traversal in integer
arithmetic, not sampling): every cell the segment touches must be free, and
where the segment passes exactly through a grid corner, all four cells around
that corner count — the same rule as the search's ban on corner cutting, so
every legal 8-neighbour step of a path is itself a free line.

``prune(blocked, cells)`` keeps the first and last cell and, from each kept
cell, the furthest later cell still in line of sight, so the straight legs
between consecutive waypoints never touch a blocked cell. With the search's
cost layer (``prune(blocked, cells, cost)``) a cell is in sight only if the
straight leg to it costs no more than the stretch of path it replaces, each
priced exactly (its length in every cell times 1 + that cell's cost): a
shortcut never buys length with time in a caution ring. (A rule of "no cell
costlier than the path's costliest" let a path that starts just inside a ring
cut straight through the whole ring: 230 m at the ring's 1.4 m/s.) A path that starts
inside blocked cells (companion.core.search's escape) keeps its escape part cell by
cell up to the first free cell: no line through blocked cells is free.
"""

from __future__ import annotations

import numpy as np

from companion.core import _astar
from companion.core.errors import InvalidInput
from companion.core.search import validate_cell, validate_cost, validate_grid

__all__ = ["line_is_free", "prune"]


def line_is_free(blocked: np.ndarray, a: tuple[int, int], b: tuple[int, int]) -> bool:
    """True when the segment between the centres of cells a and b (row, col)
    touches no blocked cell (a and b included)."""
    blocked = validate_grid(blocked)
    rows, cols = blocked.shape
    r0, c0 = validate_cell("a", a, rows, cols)
    r1, c1 = validate_cell("b", b, rows, cols)
    return _astar.line_free(blocked, rows, cols, r0, c0, r1, c1)


def prune(blocked: np.ndarray, cells: np.ndarray, cost: np.ndarray | None = None) -> np.ndarray:
    """Waypoints (K x 2 int64, read-only) of the cell path ``cells`` (N x 2
    (row, col), e.g. ``Path.cells``). A step of ``cells`` that is not itself a
    free line (not a legal path) is kept as it is rather than skipped.
    ``cost``: the search's cost layer (non-negative, the grid's shape)."""
    blocked = validate_grid(blocked)
    rows, cols = blocked.shape
    if cost is not None:
        cost = validate_cost(cost, blocked.shape)
    arr = np.asarray(cells)
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.dtype.kind not in "iu":
        raise InvalidInput("cells", f"array of dtype {arr.dtype} and shape {arr.shape}",
                           "must be an (N, 2) integer array of (row, col)")
    if len(arr) == 0:
        return np.empty((0, 2), dtype=np.int64)
    arr = np.ascontiguousarray(arr, dtype=np.int64)
    outside = (arr[:, 0] < 0) | (arr[:, 0] >= rows) | (arr[:, 1] < 0) | (arr[:, 1] >= cols)
    if outside.any():
        k = int(np.argmax(outside))
        raise InvalidInput("cells", f"cells[{k}] = {tuple(arr[k].tolist())}",
                           f"outside the grid of {rows} rows x {cols} cols")
    inside = blocked[arr[:, 0], arr[:, 1]]
    first = int(np.argmin(inside)) if inside[0] else 0  # first free cell (escape)
    if inside.all():
        first = len(arr) - 1
    return np.frombuffer(_astar.prune(blocked, rows, cols, arr, first, cost), dtype=np.int64).reshape(-1, 2)
