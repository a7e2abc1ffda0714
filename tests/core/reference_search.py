"""A small, obviously correct pure-Python model of companion.core.search, for tests.

Same model, written for reading rather than speed: 8 neighbours, straight
length 1, diagonal length `diag`, a diagonal move only when both orthogonal
neighbours are free, a move into cell c costs length * (1 + cost[c]).
The A* orders its open list by (f, -float32(g), row-major index) with heapq,
skips an entry whose key no longer matches its cell's current g, and never
reopens a closed cell: the tie-breaking rule companion.core.search documents, so
both return the same path, not just the same length.
"""

from __future__ import annotations

import heapq
import math
import struct
from dataclasses import dataclass

SQRT2 = math.sqrt(2.0)
MODES = {"octile": (SQRT2, "octile"), "paper": (1.4, "manhattan")}


def moves(blocked, r, c, diag, through_blocked=False):
    """(row, col, length) of every legal move out of (r, c)."""
    rows, cols = len(blocked), len(blocked[0])

    def free(rr, cc):
        return 0 <= rr < rows and 0 <= cc < cols and (through_blocked or not blocked[rr][cc])

    out = []
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            if (dr, dc) == (0, 0) or not free(r + dr, c + dc):
                continue
            if dr and dc:
                if not through_blocked and not (free(r + dr, c) and free(r, c + dc)):
                    continue  # would cut a corner
                out.append((r + dr, c + dc, diag))
            else:
                out.append((r + dr, c + dc, 1.0))
    return out


def step_cost(length, cost, r, c):
    return length * (1.0 + (0.0 if cost is None else float(cost[r][c])))


def f32(x):
    """x rounded to the nearest float32 (the kernel's g tie-break precision)."""
    return struct.unpack("f", struct.pack("f", x))[0]


def heuristic(kind, r, c, goal, diag):
    dr, dc = abs(r - goal[0]), abs(c - goal[1])
    if kind == "manhattan":
        return float(dr + dc)
    if kind == "zero":
        return 0.0
    mx, mn = max(dr, dc), min(dr, dc)
    return mx + (diag - 1.0) * mn


def dijkstra(blocked, start, diag=SQRT2, cost=None, through_blocked=False):
    """Shortest path cost from start to every reachable cell: {cell: cost}."""
    dist = {start: 0.0}
    heap = [(0.0, start)]
    done = set()
    while heap:
        d, (r, c) = heapq.heappop(heap)
        if (r, c) in done:
            continue
        done.add((r, c))
        for nr, nc, length in moves(blocked, r, c, diag, through_blocked):
            nd = d + step_cost(length, cost, nr, nc)
            if nd < dist.get((nr, nc), math.inf):
                dist[(nr, nc)] = nd
                heapq.heappush(heap, (nd, (nr, nc)))
    return dist


@dataclass
class Result:
    cells: list
    cost: float
    expanded: int


def astar(blocked, start, goal, diag=SQRT2, kind="octile", cost=None):
    """The paper's A* with our tie-breaking; None when the goal is unreachable."""
    cols = len(blocked[0])
    g = {start: 0.0}
    parent = {start: None}
    closed = set()

    def key(cell):
        return (g[cell] + heuristic(kind, *cell, goal, diag), -f32(g[cell]), cell[0] * cols + cell[1])

    heap = [key(start) + (start,)]
    expanded = 0
    while heap:
        *entry, cell = heapq.heappop(heap)
        if cell in closed or tuple(entry) != key(cell):
            continue  # closed, or stale: the cell was reached more cheaply since
        closed.add(cell)
        expanded += 1
        if cell == goal:
            path = []
            while cell is not None:
                path.append(cell)
                cell = parent[cell]
            return Result(path[::-1], g[goal], expanded)
        for nr, nc, length in moves(blocked, *cell, diag):
            nxt = (nr, nc)
            if nxt in closed:
                continue
            ng = g[cell] + step_cost(length, cost, nr, nc)
            if ng < g.get(nxt, math.inf):
                g[nxt] = ng
                parent[nxt] = cell
                heapq.heappush(heap, key(nxt) + (nxt,))
    return None


def escape_cell(blocked, start, diag=SQRT2, cost=None):
    """(cell, cost) of the free cell nearest to a blocked start when moving
    through anything; ties: lower row-major index. None if no free cell."""
    dist = dijkstra(blocked, start, diag, cost, through_blocked=True)
    free = [(d, cell) for cell, d in dist.items() if not blocked[cell[0]][cell[1]]]
    if not free:
        return None
    d, cell = min(free)
    return cell, d


def nearest_reachable(blocked, start, target, diag=SQRT2, cost=None):
    """The free cell reachable from start nearest to target (Euclidean; ties:
    lower path cost, then row-major)."""
    dist = dijkstra(blocked, start, diag, cost)
    def key(cell):
        return ((cell[0] - target[0]) ** 2 + (cell[1] - target[1]) ** 2, dist[cell], cell)
    return min(dist, key=key)
