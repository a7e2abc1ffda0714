"""A small, obviously correct pure-Python model of companion.core.search, for tests.

Same model, written for reading rather than speed: 8 neighbours, straight
length 1, diagonal length `diag`, a diagonal move only when both orthogonal
neighbours are free, a move into cell c costs length * (1 + cost[c]).
The A* orders its open list by (f, -float32(g), row-major index) with heapq,
skips an entry whose key no longer matches its cell's current g, and never
reopens a closed cell: the tie-breaking rule companion.core.search documents, so
both return the same path, not just the same length. `Guide` is the search's
guided heuristic (companion.core.search, "The guide"), built step by step with
the kernel's floating-point operations in the kernel's order.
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


def heuristic(kind, r, c, goal, diag, guide=None):
    dr, dc = abs(r - goal[0]), abs(c - goal[1])
    if kind == "manhattan":
        return float(dr + dc)
    if kind == "zero":
        return 0.0
    mx, mn = max(dr, dc), min(dr, dc)
    octile = mx + (diag - 1.0) * mn
    if kind == "guided" and guide.active:
        return guide.h(r, c, octile)
    return octile


KAPPA = 1.0 - 2.0 ** -30
TOLERANCE = 1e-10
INF = math.inf


def octile_of(dr, dc, dm1):
    return dr + dm1 * dc if dr > dc else dc + dm1 * dr


def centre_interval(a, b, c, d, bw, diag=SQRT2):
    """The centre values that keep the gradient of each of the square's four
    triangles (corners a = (0, 0), b = (1, 0), c = (0, 1), d = (1, 1), side
    bw / W) inside the octile dual ball of radius W: (lo, hi), empty if lo > hi."""
    lo, hi = -INF, INF
    for p0, p1 in ((a, c), (a, b), (b, d), (c, d)):
        mid = 0.5 * (p0 + p1)
        rad = 0.5 * bw * min(diag - abs(p1 - p0) / bw, 1.0)
        lo, hi = max(lo, mid - rad), min(hi, mid + rad)
    return lo, hi


class Guide:
    """The coarse guide for a search to `goal`: see companion.core.search."""

    def __init__(self, blocked, cost, goal, diag=SQRT2, shift=3):
        rows, cols = len(blocked), len(blocked[0])
        self.B = B = 1 << shift
        half = B // 2
        self.nqr, self.nqc = nqr, nqc = (rows - 1 + half) // B + 1, (cols - 1 + half) // B + 1
        nnr, nnc = nqr + 1, nqc + 1

        def window(k, n):
            """The cells within one cell of square k's side: k B - B/2 - 1 .. k B + B/2."""
            return range(max(0, (k - 1) * B + half - 1), min(n - 1, k * B + half) + 1)

        # squares: 1 + the cheapest free cell in the window (a move touching the square ends there)
        W = [[INF] * nqc for _ in range(nqr)]
        for q in range(nqr):
            for p in range(nqc):
                low = min((0.0 if cost is None else float(cost[r][c])
                           for r in window(q, rows) for c in window(p, cols) if not blocked[r][c]),
                          default=INF)
                W[q][p] = 1.0 + low

        def w_sq(q, p):
            return W[q][p] if 0 <= q < nqr and 0 <= p < nqc else INF

        # the lattice Dijkstra from the goal square's corners
        dm1 = diag - 1.0
        qg, pg = (goal[0] + half) // B, (goal[1] + half) // B
        wg = W[qg][pg]
        D = {}
        heap = []
        for i in (qg, qg + 1):
            for j in (pg, pg + 1):
                yr, yc = float(i * B - half) - 0.5, float(j * B - half) - 0.5
                D[i, j] = wg * octile_of(abs(yr - goal[0]), abs(yc - goal[1]), dm1)
                heapq.heappush(heap, (D[i, j], (i, j)))
        done = set()
        while heap:
            d, (i, j) = heapq.heappop(heap)
            if (i, j) in done or d > D[i, j]:
                continue
            done.add((i, j))
            for di, dj in ((0, 1), (0, -1), (1, 0), (-1, 0), (1, 1), (1, -1), (-1, 1), (-1, -1)):
                ni, nj = i + di, j + dj
                if not (0 <= ni < nnr and 0 <= nj < nnc) or (ni, nj) in done:
                    continue
                if di == 0:
                    w = float(B) * min(w_sq(i - 1, min(j, nj)), w_sq(i, min(j, nj)))
                elif dj == 0:
                    w = float(B) * min(w_sq(min(i, ni), j - 1), w_sq(min(i, ni), j))
                else:
                    w = diag * (float(B) * w_sq(min(i, ni), min(j, nj)))
                if w == INF:
                    continue
                nd = d + w
                if nd < D.get((ni, nj), INF):
                    D[ni, nj] = nd
                    heapq.heappush(heap, (nd, (ni, nj)))
        # the squares: corners and the largest centre that keeps every triangle's slope
        self.squares = {}
        self.active = True
        for q in range(nqr):
            for p in range(nqc):
                a, b = D.get((q, p), INF), D.get((q + 1, p), INF)
                c, d = D.get((q, p + 1), INF), D.get((q + 1, p + 1), INF)
                if INF in (W[q][p], a, b, c, d):
                    continue          # no free cell, or cut off from the goal: h = inf
                bw = float(B) * W[q][p]
                lo, hi = centre_interval(a, b, c, d, bw, diag)
                if lo > hi:
                    if lo - hi > TOLERANCE * bw:
                        self.active = False
                        return
                    hi = 0.5 * (lo + hi)
                self.squares[q, p] = (a, b, c, d, hi)
        self.i_goal = self.potential(*goal)

    def potential(self, r, c):
        """I at the centre of cell (r, c): linear on the square's 4 triangles."""
        B, half = self.B, self.B // 2
        square = self.squares.get(((r + half) // B, (c + half) // B))
        if square is None:
            return INF
        a, b, cc, d, m = square
        inv = 1.0 / B
        fu = float((r + half) & (B - 1)) * inv + 0.5 * inv
        fv = float((c + half) & (B - 1)) * inv + 0.5 * inv
        if fu <= fv and fu <= 1.0 - fv:
            return a + fv * (cc - a) + fu * (2.0 * m - a - cc)
        if fv <= fu and fv <= 1.0 - fu:
            return a + fu * (b - a) + fv * (2.0 * m - a - b)
        if fu >= fv:
            return b + fv * (d - b) + (1.0 - fu) * (2.0 * m - b - d)
        return cc + fu * (d - cc) + (1.0 - fv) * (2.0 * m - cc - d)

    def h(self, r, c, octile):
        v = KAPPA * (self.potential(r, c) - self.i_goal)
        return v if v > octile else octile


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


def astar(blocked, start, goal, diag=SQRT2, kind="octile", cost=None, shift=3):
    """The paper's A* with our tie-breaking; None when the goal is unreachable.
    kind "guided": the octile heuristic raised by Guide (2**shift-cell squares);
    a cell whose h is inf is never opened."""
    cols = len(blocked[0])
    g = {start: 0.0}
    parent = {start: None}
    closed = set()
    guide = Guide(blocked, cost, goal, diag, shift) if kind == "guided" else None
    h = {}

    def h_of(cell):
        if cell not in h:
            h[cell] = heuristic(kind, *cell, goal, diag, guide)
        return h[cell]

    def key(cell):
        return (g[cell] + h_of(cell), -f32(g[cell]), cell[0] * cols + cell[1])

    if h_of(start) == INF:
        return None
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
                if h_of(nxt) == INF:
                    continue      # the guide: it cannot reach the goal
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
