"""A* on a bare boolean grid: the planning core's search.

``astar(blocked, start, goal)`` plans an 8-connected path of cells on a 2-D
numpy bool array (True = blocked), indexed ``[row, col]``.

Model
-----
* Moves go to the 8 neighbours; a diagonal move needs both orthogonal
  neighbours free (no corner cutting), so a path never squeezes between two
  blocked cells that touch at a corner.
* ``mode="octile"`` (default): straight moves cost 1, diagonal sqrt(2); the
  octile heuristic ``max(dr, dc) + (sqrt(2) - 1) * min(dr, dc)`` is admissible
  and consistent, so ``Path.cost`` is the optimal length.
* ``mode="paper"``: the paper's exact model (§3.3): diagonal moves cost 1.4
  and the heuristic is Manhattan, ``h = D * (|dr| + |dc|)`` with D = 1. That
  heuristic is NOT admissible on an 8-connected grid (it overestimates
  diagonal distances), so paper-mode paths can be longer than optimal — as in
  the paper. Closed cells are never reopened (§3.4).
* ``cost`` (optional, float array of the grid's shape, >= 0): a move into cell
  c costs ``step_length * (1 + cost[c])``. Since every move costs at least its
  length, the octile heuristic stays admissible. Use it for a Nav2-style decay
  band around the hard keep-out.
* ``guided=True`` (octile mode only; the planner's choice): the octile
  heuristic raised by a coarse guide that knows walls and the cost layer, so
  the search no longer floods a pocket the goal lies behind, or a cost layer
  the straight line ignores (see "The guide" below). Still consistent, so
  ``Path.cost`` is still the optimal cost; among equally cheap paths it may
  pick another one than the plain octile search, by the same tie-breaking
  rule with its own h.

Tie-breaking (deterministic): the open list is ordered by f = g + h, then
larger g (prefer the cell further along; g compared after rounding to
float32), then lower row-major index ``row * cols + col``. That is a total
order, so the result is independent of implementation details;
tests/reference_search.py reproduces it exactly.

The guide
---------
A Dijkstra on a lattice of squares B = 2**GUIDE_SHIFT = 8 cells a side
gives a function I with a bound on its slope, and h = max(octile,
kappa * (I(cell) - I(goal))), kappa = 1 - 2**-30. Consistency is all A*
needs (h(goal) = 0 then makes it admissible), and it holds when, for every
move x -> y, h(x) - h(y) <= length * (1 + cost[y]):

* lattice node (i, j) sits at cell coordinates (i B - B/2 - 1/2,
  j B - B/2 - 1/2); the square between four nodes gets W = the min of
  1 + cost over the free cells within one cell of it (inf if there are
  none). A move whose segment touches the square ends in such a cell (no
  point of the segment is more than one cell from its end), so it costs at
  least W per unit of length;
* I is linear on the 4 triangles that the square's centre cuts it into, and
  its gradient there lies in the octile dual ball of radius W
  (|gx| <= W, |gy| <= W, |gx| + |gy| <= sqrt(2) W): a straight move then
  changes I by at most W, a diagonal one by at most sqrt(2) W, each at most
  the move's cost. The corner values come from a Dijkstra on the lattice
  from the goal's square (axis edges B W, diagonals sqrt(2) B W, W the
  cheaper square beside the edge; no edge through squares without free
  cells), so they are Lipschitz along every edge; each square's centre value
  is then the largest that keeps all four triangles' gradients in the ball.
  One exists whenever the corners are Lipschitz along the square's edges
  and diagonals (the four intervals it must lie in meet pairwise;
  tests/core/test_search.py samples it); the kernel checks, and falls back
  to the plain octile heuristic should rounding ever say otherwise. kappa
  leaves room for rounding;
* the lattice connects every square a free path to the goal passes through:
  a cell in a square it cannot reach cannot reach the goal, gets h = inf and
  is never opened (a start there is NoPath at once).

The guide sees walls and cost regions wider than about a square and a cell
(thinner ones it ignores: it stays a lower bound). It costs a pass over the
grid and a Dijkstra on (cells / 64) nodes, about 1.5 ms on 1000 x 1000
cells, and cut the median expansions of tools/bench_replan.py from 280k to
45k (squares of 4 cells: 36k, but a 5 ms build; of 16: 68k).
tests/reference_search.py builds the guide in plain Python and checks the
kernel's paths against it, tie-breaks included.

Awkward cases (``escape=True``, the default)
--------------------------------------------
* Start blocked: the path first leads out along the shortest way (through
  blocked cells, all 8 moves allowed) to the nearest free cell, then on to
  the goal; ``start_escaped`` is True.
* Goal blocked: the path ends at the free cell reachable from the (escaped)
  start that is nearest to the goal by Euclidean cell distance (ties: lower
  path cost, then row-major order); ``goal_substituted`` is True and
  ``Path.goal`` is the cell reached.
* Goal free but unreachable: ``NoPath``.
* ``escape_cost`` (optional, like ``cost``) prices the way out instead of
  ``cost``: the planner counts other animals' caution rings there, so the
  shortest way out does not lead toward another walker.
* ``escape(blocked, start)`` is the way out alone, ending at the exit cell
  (``goal_substituted``): where the planner waits when the goal is cut off.
* With ``escape=False`` a blocked start or goal raises ``StartBlocked`` /
  ``GoalBlocked``; so does a grid where no free cell can be reached at all.
* Bad arguments raise ``InvalidInput`` naming the argument and value.

The kernel (companion.core._astar, C) reuses one workspace between calls and holds
the GIL while it runs.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Iterable
from dataclasses import dataclass
from typing import SupportsIndex, cast

import numpy as np

from companion.core import _astar
from companion.core.errors import GoalBlocked, InvalidInput, NoPath, StartBlocked

__all__ = ["Path", "astar", "escape", "MODES", "validate_grid", "validate_cell"]

_MAX_CELLS = 2**31 - 1
_H_OCTILE = 0
_H_MANHATTAN = 1
_H_GUIDED = 3
GUIDE_SHIFT = 3          # the guide's squares are 2**3 = 8 cells a side

# mode -> (diagonal step length, kernel heuristic)
MODES: dict[str, tuple[float, int]] = {
    "octile": (math.sqrt(2.0), _H_OCTILE),
    "paper": (1.4, _H_MANHATTAN),
}


@dataclass(frozen=True, eq=False)
class Path:
    """A planned path. ``cells`` is an (N, 2) int64 array of (row, col) from
    start to ``goal`` inclusive (read-only); ``cost`` its length under the
    mode's move costs and the cost layer; ``expanded`` the number of cells the
    searches closed (escape included; a goal substitution counts the cells
    reachable from the start, which it looks through)."""

    cells: np.ndarray
    cost: float
    expanded: int
    start_escaped: bool
    goal_substituted: bool
    goal: tuple[int, int]


def _cells(data: bytes) -> np.ndarray:
    return np.frombuffer(data, dtype=np.int64).reshape(-1, 2)


def _index(name: str, value: object, item: object) -> int:
    if type(item) is int:
        return item
    if isinstance(item, (bool, np.bool_)):
        raise InvalidInput(name, value, "must be a (row, col) pair of integers, not booleans")
    try:
        return operator.index(cast(SupportsIndex, item))    # TypeError below when it is not
    except TypeError:
        raise InvalidInput(name, value, "must be a (row, col) pair of integers") from None


def validate_cell(name: str, value: object, rows: int, cols: int) -> tuple[int, int]:
    """``value`` as an in-grid (row, col) pair of ints, else InvalidInput(name)."""
    try:
        row, col = cast(Iterable[object], value)     # TypeError / ValueError below when it is not
    except (TypeError, ValueError):
        raise InvalidInput(name, value, "must be a (row, col) pair of integers") from None
    r = _index(name, value, row)
    c = _index(name, value, col)
    if not (0 <= r < rows and 0 <= c < cols):
        raise InvalidInput(name, value, f"outside the grid of {rows} rows x {cols} cols")
    return r, c


def validate_grid(blocked: object) -> np.ndarray:
    """``blocked`` as a C-contiguous 2-D bool array (copied only when it is a
    non-contiguous view), else InvalidInput("blocked")."""
    if not isinstance(blocked, np.ndarray):
        raise InvalidInput("blocked", type(blocked).__name__, "must be a 2-D numpy bool array")
    if blocked.dtype != np.bool_:
        raise InvalidInput("blocked", f"array of dtype {blocked.dtype}", "must have dtype bool")
    if blocked.ndim != 2 or blocked.shape[0] == 0 or blocked.shape[1] == 0:
        raise InvalidInput("blocked", f"array of shape {blocked.shape}", "must be 2-D and non-empty")
    if blocked.size > _MAX_CELLS:
        raise InvalidInput("blocked", f"array of shape {blocked.shape}",
                           f"more than {_MAX_CELLS} cells (the kernel's 32-bit cell index)")
    if not blocked.flags.c_contiguous:
        blocked = np.ascontiguousarray(blocked)
    return blocked


def validate_cost(cost: object, shape: tuple[int, int]) -> np.ndarray:
    """The layer as the kernel reads it: float32 as it is (each value is the same
    double either way), anything else real as float64; finite and >= 0."""
    if not isinstance(cost, np.ndarray):
        raise InvalidInput("cost", type(cost).__name__, "must be a numpy float array or None")
    if cost.shape != shape:
        raise InvalidInput("cost", f"array of shape {cost.shape}", f"must have the grid's shape {shape}")
    if cost.dtype.kind not in "iuf":
        raise InvalidInput("cost", f"array of dtype {cost.dtype}", "must be a real-valued array")
    layer: np.ndarray = np.ascontiguousarray(cost, dtype=np.float32 if cost.dtype == np.float32 else np.float64)
    # min and max see NaN (every comparison with it is False) and +-inf: two reductions, no mask
    if not (float(layer.min()) >= 0.0 and float(layer.max()) < math.inf):
        ok = np.isfinite(layer) & (layer >= 0.0)
        r, c = np.unravel_index(int(np.argmin(ok)), shape)
        raise InvalidInput("cost", f"cost[{r}, {c}] = {layer[r, c]}", "every cell must be finite and >= 0")
    return layer


def astar(blocked: np.ndarray, start: tuple[int, int], goal: tuple[int, int], *,
          mode: str = "octile", cost: np.ndarray | None = None, escape: bool = True,
          escape_cost: np.ndarray | None = None, guided: bool = False) -> Path:
    """Plan from ``start`` to ``goal`` (both (row, col)) on ``blocked``; see the
    module docstring for the model, tie-breaking, the guide and the awkward cases."""
    blocked = validate_grid(blocked)
    rows, cols = blocked.shape
    diag, heuristic = _mode(mode)
    if guided:
        if heuristic != _H_OCTILE:
            raise InvalidInput("guided", guided, f"needs mode 'octile', not {mode!r}")
        heuristic = _H_GUIDED
    s = validate_cell("start", start, rows, cols)
    g = validate_cell("goal", goal, rows, cols)
    if cost is not None:
        cost = validate_cost(cost, (rows, cols))

    escaped = substituted = False
    prefix = None
    prefix_cost = 0.0
    expanded = 0
    if blocked[s]:
        if not escape:
            raise StartBlocked(s)
        way_out = _way_out(blocked, s, diag, cost if escape_cost is None else validate_cost(escape_cost, (rows, cols)))
        prefix, prefix_cost, expanded = way_out.cells, way_out.cost, way_out.expanded
        s = way_out.goal
        escaped = True
    if blocked[g]:
        if not escape:
            raise GoalBlocked(g)
        best, n = _astar.nearest(blocked, cost, rows, cols, s[0] * cols + s[1],
                                 g[0] * cols + g[1], diag)
        expanded += n
        g = divmod(best, cols)
        substituted = True

    data, length, n = _astar.astar(blocked, cost, rows, cols, s[0] * cols + s[1],
                                   g[0] * cols + g[1], diag, heuristic, GUIDE_SHIFT)
    expanded += n
    if data is None:
        raise NoPath(s, g, expanded)  # s: the escaped start when the start was blocked
    cells = _cells(data)
    if prefix is not None:
        cells = np.concatenate((prefix, cells[1:]))
        cells.flags.writeable = False
        length += prefix_cost
    return Path(cells, length, expanded, escaped, substituted, g)


def escape(blocked: np.ndarray, start: tuple[int, int], *, mode: str = "octile",
           cost: np.ndarray | None = None) -> Path:
    """The way out of the blocked cells from ``start`` alone (module docstring),
    ending at its exit; a free start is its own exit."""
    blocked = validate_grid(blocked)
    rows, cols = blocked.shape
    s = validate_cell("start", start, rows, cols)
    if not blocked[s]:
        here = np.array([s], dtype=np.int64)
        here.flags.writeable = False
        return Path(here, 0.0, 0, False, True, s)
    return _way_out(blocked, s, _mode(mode)[0], None if cost is None else validate_cost(cost, (rows, cols)))


def _mode(mode: str) -> tuple[float, int]:
    try:
        return MODES[mode]
    except (KeyError, TypeError):
        raise InvalidInput("mode", mode, f"must be one of {sorted(MODES)}") from None


def _way_out(blocked: np.ndarray, s: tuple[int, int], diag: float, cost: np.ndarray | None) -> Path:
    """The kernel's cheapest way from blocked ``s`` to the first free cell."""
    cols = blocked.shape[1]
    out = _astar.escape(blocked, cost, blocked.shape[0], cols, s[0] * cols + s[1], diag)
    if out is None:
        raise StartBlocked(s, "start cell is blocked and the grid has no free cell")
    data, length, expanded = out
    cells = _cells(data)
    return Path(cells, length, expanded, True, True, (int(cells[-1, 0]), int(cells[-1, 1])))
