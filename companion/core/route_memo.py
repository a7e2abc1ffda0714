"""The planner's memo of its last search: a replan on the same grid, cost
layers, start and goal gets the same route without searching again.

    memo = LastRoute()
    path, unreachable = memo.route((blocked, cost, escape_cost, start_cell, goal_cell, mode), search)
    corners = memo.corners()        # smoothing.prune of that route, worked out once

A quarter of the 10 Hz replans of tools/bench_lockstep.py's flight see the
same cells as the one before (the tracks report at a few Hz, the vehicle
stays in its cell for several replans). Search and smoothing read nothing
but the key, so the answer is the one they would give: the arrays are
compared value for value (the cost layers only ever enter as 1 + cost, so
not even a -0.0 for a 0.0 could make a difference), and a search that
raises (NoPath) leaves the memo as it was. The path's `expanded` is the
search's that found it.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from companion.core import smoothing
from companion.core.search import Path

RouteKey = tuple[np.ndarray, np.ndarray | None, np.ndarray | None, tuple[int, int], tuple[int, int], str]


class LastRoute:
    """The last route (path, goal cut off) and its key: (blocked, cost,
    escape_cost, start cell, goal cell, mode); its corners once asked for."""

    def __init__(self) -> None:
        self._key: RouteKey | None = None
        self._route: tuple[Path, bool] | None = None
        self._corners: np.ndarray | None = None

    def route(self, key: RouteKey, search: Callable[..., tuple[Path, bool]]) -> tuple[Path, bool]:
        """`search(*key)`'s (path, goal cut off), or the last one's when its key is equal."""
        if self._route is None or not self.same_key(key):
            found = search(*key)            # raises: the memo stays as it was
            self._key, self._route, self._corners = key, found, None
        return self._route

    def corners(self) -> np.ndarray:
        """smoothing.prune of the last route on its grid and cost layer."""
        if self._corners is None:
            assert self._key is not None and self._route is not None, "no route yet"
            self._corners = smoothing.prune(self._key[0], self._route[0].cells, self._key[1])
        return self._corners

    def same_key(self, key: RouteKey) -> bool:
        last = self._key
        return last is not None and last[3:] == key[3:] and all(map(_same, last[:3], key[:3]))


def _same(a: np.ndarray | None, b: np.ndarray | None) -> bool:
    if a is None or b is None:
        return a is b
    return a.dtype == b.dtype and a.shape == b.shape and bool(np.array_equal(a, b))
