#!/usr/bin/env python3
"""Benchmark companion.core.search.astar against its peers on identical maps.

Maps: the MovingAI arena map (all 130 problems of its .scen, timed as one
batch), random obstacle fields at 20% and 35%, and open fields with 150 disk
"animals", at sizes 256^2 .. 2048^2; start and goal near opposite corners,
chosen in one 4-connected free component so every problem is solvable.

Peers, side by side:
  * C -O2     tools/bench/ref_astar.c, a plain C A* of our exact model, built
              here with `gcc -O2` and called through ctypes;
  * pyastar2d C++, a looser model (every move costs 1, corners may be cut),
              so its cost is not compared;
  * pathfind. python-pathfinding, pure Python, our model
              (DiagonalMovement.only_when_no_obstacle, octile heuristic); slow,
              so only on maps up to --pathfinding-max cells a side;
  * scipy     scipy.sparse.csgraph.dijkstra on our model's graph (graph build
              not timed; `limit` = the optimal cost, i.e. a goal-terminated
              Dijkstra, its best case), up to --scipy-max a side.
Exact-model peers must agree with us on cost (1e-6 relative) or the run fails.
Times are medians of --runs runs after one warm-up; "x" columns are peer/ours
(> 1 means we are faster), except "C/ours" is ours/C (target <= 1.5).

    .venv/bin/python tools/bench_search.py            # full run (a few minutes)
    .venv/bin/python tools/bench_search.py --quick    # smoke run (seconds)
"""

from __future__ import annotations

import argparse
import ctypes
import gc
import math
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from companion.core.search import astar  # noqa: E402

ARENA = ROOT.parent / "shared" / "data" / "movingai"
if not (ARENA / "arena.map").exists():
    ARENA = Path("/work/shared/data/movingai")
SQRT2 = math.sqrt(2.0)


# --- maps ----------------------------------------------------------------------

def read_movingai(path: Path) -> np.ndarray:
    """A MovingAI .map as blocked[y, x]: '.', 'G', 'S' passable."""
    lines = path.read_text().splitlines()
    height = int(lines[1].split()[1])
    return np.array([[ch not in ".GS" for ch in row] for row in lines[4:4 + height]], dtype=bool)


def arena_problems() -> tuple[np.ndarray, list[tuple[tuple[int, int], tuple[int, int], float]]]:
    blocked = read_movingai(ARENA / "arena.map")
    problems = []
    for line in (ARENA / "arena.map.scen").read_text().splitlines()[1:]:
        f = line.split("\t")
        sx, sy, gx, gy = map(int, f[4:8])
        problems.append(((sy, sx), (gy, gx), float(f[8])))
    return blocked, problems


def corner_cells(blocked: np.ndarray) -> tuple[tuple[int, int], tuple[int, int]]:
    """Free cells nearest the two opposite corners, in the largest 4-connected
    free component (a subset of our 8-connected no-corner-cutting graph)."""
    from scipy import ndimage
    labels, n = ndimage.label(~blocked)
    if n == 0:
        raise SystemExit("map has no free cell")
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    rows, cols = np.nonzero(labels == np.argmax(sizes))
    s = int(np.argmin(rows + cols))
    g = int(np.argmax(rows + cols))
    return (int(rows[s]), int(cols[s])), (int(rows[g]), int(cols[g]))


def random_field(n: int, density: float, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).random((n, n)) < density


def animal_field(n: int, animals: int, seed: int) -> np.ndarray:
    """An open field with disk keep-outs of random radius (a local stamp; the
    product's is companion.core.inflation)."""
    rng = np.random.default_rng(seed)
    blocked = np.zeros((n, n), dtype=bool)
    scale = n / 1024
    for _ in range(animals):
        r = max(1.0, rng.uniform(8, 30) * scale)
        cr, cc = rng.uniform(0, n, size=2)
        if min(math.hypot(cr, cc), math.hypot(n - cr, n - cc)) < r + 3:
            continue  # keep the corners (start, goal) free
        lo_r, hi_r = max(0, int(cr - r)), min(n, int(cr + r) + 2)
        lo_c, hi_c = max(0, int(cc - r)), min(n, int(cc + r) + 2)
        rr, cc_ = np.ogrid[lo_r:hi_r, lo_c:hi_c]
        blocked[lo_r:hi_r, lo_c:hi_c] |= (rr + 0.5 - cr) ** 2 + (cc_ + 0.5 - cc) ** 2 <= r * r
    return blocked


# --- peers -----------------------------------------------------------------------

class CPeer:
    """tools/bench/ref_astar.c compiled with gcc -O2 into a temp dir."""

    def __init__(self) -> None:
        self.dir = tempfile.mkdtemp(prefix="bench_search_")
        so = Path(self.dir) / "ref_astar.so"
        subprocess.run(["gcc", "-O2", "-shared", "-fPIC", "-o", str(so),
                        str(ROOT / "tools" / "bench" / "ref_astar.c")], check=True)
        self.lib = ctypes.CDLL(str(so))
        self.lib.ref_astar.restype = ctypes.c_double
        self.lib.ref_astar.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int, ctypes.c_int,
                                       ctypes.c_int, ctypes.c_double,
                                       ctypes.POINTER(ctypes.c_longlong), ctypes.c_void_p,
                                       ctypes.POINTER(ctypes.c_int)]
        self.path = np.empty(0, dtype=np.int32)

    def close(self) -> None:
        shutil.rmtree(self.dir, ignore_errors=True)

    def prepare(self, blocked: np.ndarray):
        blocked = np.ascontiguousarray(blocked)
        rows, cols = blocked.shape
        if self.path.size < blocked.size:
            self.path = np.empty(blocked.size, dtype=np.int32)
        expanded, length = ctypes.c_longlong(), ctypes.c_int()
        ptr, path_ptr = blocked.ctypes.data, self.path.ctypes.data

        def run(start, goal):
            cost = self.lib.ref_astar(ptr, rows, cols, start[0] * cols + start[1],
                                      goal[0] * cols + goal[1], SQRT2, ctypes.byref(expanded),
                                      path_ptr, ctypes.byref(length))
            return cost, expanded.value
        run.keep = blocked  # the buffer must outlive the closure
        return run


def pyastar2d_prepare(blocked: np.ndarray):
    import pyastar2d
    weights = np.where(blocked, np.inf, 1.0).astype(np.float32)

    def run(start, goal):
        path = pyastar2d.astar_path(weights, start, goal, allow_diagonal=True)
        steps = np.abs(np.diff(path, axis=0)).sum(axis=1)  # its path, measured in our metric
        return float(np.sum(np.where(steps == 2, SQRT2, 1.0))), None
    return run


def pathfinding_prepare(blocked: np.ndarray):
    from pathfinding.core.diagonal_movement import DiagonalMovement
    from pathfinding.core.grid import Grid
    from pathfinding.finder.a_star import AStarFinder
    grid = Grid(matrix=(~blocked).astype(np.int8))
    finder = AStarFinder(diagonal_movement=DiagonalMovement.only_when_no_obstacle,
                         time_limit=math.inf)

    def run(start, goal):
        grid.cleanup()
        path, _ = finder.find_path(grid.node(start[1], start[0]), grid.node(goal[1], goal[0]), grid)
        total = 0.0
        for a, b in zip(path[:-1], path[1:]):
            total += SQRT2 if (a.x != b.x and a.y != b.y) else 1.0
        return total, None
    return run


def model_graph(blocked: np.ndarray):
    """Our model as a sparse directed graph over all cells (scipy)."""
    from scipy.sparse import csr_matrix
    rows, cols = blocked.shape
    free = ~blocked
    idx = np.arange(rows * cols).reshape(rows, cols)
    src, dst, w = [], [], []
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            if dr == 0 and dc == 0:
                continue
            r0, r1 = max(0, -dr), rows - max(0, dr)
            c0, c1 = max(0, -dc), cols - max(0, dc)
            ok = free[r0:r1, c0:c1] & free[r0 + dr:r1 + dr, c0 + dc:c1 + dc]
            if dr and dc:
                ok &= free[r0 + dr:r1 + dr, c0:c1] & free[r0:r1, c0 + dc:c1 + dc]
            src.append(idx[r0:r1, c0:c1][ok])
            dst.append(idx[r0 + dr:r1 + dr, c0 + dc:c1 + dc][ok])
            w.append(np.full(int(ok.sum()), SQRT2 if dr and dc else 1.0))
    n = rows * cols
    return csr_matrix((np.concatenate(w), (np.concatenate(src), np.concatenate(dst))), shape=(n, n))


def scipy_prepare(blocked: np.ndarray, limit: float):
    from scipy.sparse.csgraph import dijkstra
    graph = model_graph(blocked)
    cols = blocked.shape[1]

    def run(start, goal):
        dist = dijkstra(graph, directed=True, indices=start[0] * cols + start[1],
                        limit=limit * (1 + 1e-9))
        return float(dist[goal[0] * cols + goal[1]]), None
    return run


def ours_prepare(blocked: np.ndarray):
    def run(start, goal):
        p = astar(blocked, start, goal)
        return p.cost, p.expanded
    return run


# --- timing --------------------------------------------------------------------------

def timed(runners: dict, problems, runs: dict) -> tuple[dict, dict]:
    """Median seconds of solving every problem once, per peer, over runs[peer]
    runs, the peers interleaved run by run so that load from other processes
    hits them alike; plus each peer's results (cost, expanded) of its last run."""
    out = {k: [run(s, g) for s, g in problems] for k, run in runners.items()}  # warm-up
    times = {k: [] for k in runners}
    gc.disable()
    try:
        for i in range(max(runs.values())):
            for k, run in runners.items():
                if i >= runs[k]:
                    continue
                t0 = time.perf_counter()
                out[k] = [run(s, g) for s, g in problems]
                times[k].append(time.perf_counter() - t0)
    finally:
        gc.enable()
    return {k: statistics.median(v) for k, v in times.items()}, out


def agree(a: float, b: float) -> bool:
    return abs(a - b) <= 1e-6 * max(1.0, abs(a))


def bench_map(name, blocked, problems, args, cpeer, optimal=None):
    """One table row; raises SystemExit when an exact-model peer disagrees."""
    side = max(blocked.shape)
    row = {"map": name, "size": f"{blocked.shape[0]}x{blocked.shape[1]}"}
    # peer -> (prepare, exact model?, runs, enabled?)
    peers = {"ours": (lambda: ours_prepare(blocked), True, args.runs, True),
             "C -O2": (lambda: cpeer.prepare(blocked), True, args.runs, True),
             "pyastar2d": (lambda: pyastar2d_prepare(blocked), False, args.runs, True),
             "pathfind.": (lambda: pathfinding_prepare(blocked), True, args.slow_runs,
                           side <= args.pathfinding_max),
             "scipy": (None, True, args.slow_runs, side <= args.scipy_max)}
    ours_costs = [astar(blocked, s, g).cost for s, g in problems]
    runners = {}
    for peer, (prepare, _, _, enabled) in peers.items():
        if enabled:
            runners[peer] = (scipy_prepare(blocked, max(ours_costs)) if peer == "scipy"
                             else prepare())
    times, results = timed(runners, problems, {k: peers[k][2] for k in runners})
    costs = [c for c, _ in results["ours"]]
    row["cost"] = sum(costs)
    row["expanded"] = sum(e for _, e in results["ours"])
    row["C expanded"] = sum(e for _, e in results["C -O2"])
    failures = []
    if optimal is not None:
        failures += [f"{name}: ours {c} != optimal {o}" for c, o in zip(costs, optimal) if not agree(c, o)]
    for peer, (_, exact, _, _) in peers.items():
        row[peer] = times.get(peer)
        if exact and peer in results:
            failures += [f"{name}: {peer} cost {pc} != ours {c}"
                         for (pc, _), c in zip(results[peer], costs) if not agree(pc, c)]
    if failures:
        raise SystemExit("cost disagreement:\n  " + "\n  ".join(failures[:10]))
    return row


def paper_case(runs: int) -> list[str]:
    """The paper's 14x10 grid (start (3, 4), goal (10, 5) in its 1-based x/y),
    a small obstacle layout of ours, cross-inflated by n = 0, 1, 2."""
    base = np.zeros((10, 14), dtype=bool)
    for r, c in [(3, 6), (4, 6), (5, 6), (6, 6), (1, 10), (8, 3)]:
        base[r, c] = True
    start, goal = (3, 2), (4, 9)
    lines = []
    for n in (0, 1, 2):
        blocked = base.copy()
        for r, c in zip(*np.nonzero(base)):
            blocked[max(0, r - n):r + n + 1, c] = True
            blocked[r, max(0, c - n):c + n + 1] = True
        for mode in ("octile", "paper"):
            reps = 2000
            times = []
            for _ in range(runs):
                t0 = time.perf_counter()
                for _ in range(reps):
                    astar(blocked, start, goal, mode=mode)
                times.append((time.perf_counter() - t0) / reps)
            p = astar(blocked, start, goal, mode=mode)
            lines.append(f"  n={n} {mode:6s}: {statistics.median(times) * 1e6:6.1f} us/plan "
                         f"(cost {p.cost:.3f}, {p.expanded} expanded, start_escaped={p.start_escaped})")
    return lines


def fmt_ms(t):
    return "-" if t is None else f"{t * 1e3:9.2f}"


def fmt_x(num, den):
    return "-" if num is None or den is None else f"{num / den:7.2f}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="256^2 maps only, fewer runs of the slow peers")
    ap.add_argument("--runs", type=int, default=5, help="timed runs per peer (median reported)")
    ap.add_argument("--slow-runs", type=int, default=5, help="runs for pathfinding and scipy")
    ap.add_argument("--sizes", type=int, nargs="+", default=[256, 512, 1024, 2048])
    ap.add_argument("--pathfinding-max", type=int, default=512)
    ap.add_argument("--scipy-max", type=int, default=1024)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    if args.quick:
        args.sizes = [256]
        args.slow_runs = 3
        args.pathfinding_max = 256

    cpeer = CPeer()
    rows = []
    try:
        blocked, probs = arena_problems()
        rows.append(bench_map("arena x130", blocked, [(s, g) for s, g, _ in probs], args, cpeer,
                              optimal=[o for _, _, o in probs]))
        for n in args.sizes:
            for name, make in [("random 20%", lambda n=n: random_field(n, 0.20, args.seed)),
                               ("random 35%", lambda n=n: random_field(n, 0.35, args.seed)),
                               ("150 animals", lambda n=n: animal_field(n, 150, args.seed))]:
                blocked = make()
                s, g = corner_cells(blocked)
                rows.append(bench_map(name, blocked, [(s, g)], args, cpeer))
                print(f"  done {name} {n}^2", file=sys.stderr, flush=True)
    finally:
        cpeer.close()

    print(f"{'map':12s} {'size':>9s} {'cost':>10s} {'expanded':>9s} | {'ours ms':>9s} | "
          f"{'C-O2 ms':>9s} {'ours/C':>7s} | {'pyastar2d':>9s} {'x':>7s} | "
          f"{'pathfind.':>9s} {'x':>7s} | {'scipy ms':>9s} {'x':>7s}")
    for r in rows:
        print(f"{r['map']:12s} {r['size']:>9s} {r['cost']:10.3f} {r['expanded']:9d} | {fmt_ms(r['ours'])} | "
              f"{fmt_ms(r['C -O2'])} {fmt_x(r['ours'], r['C -O2'])} | "
              f"{fmt_ms(r['pyastar2d'])} {fmt_x(r['pyastar2d'], r['ours'])} | "
              f"{fmt_ms(r['pathfind.'])} {fmt_x(r['pathfind.'], r['ours'])} | "
              f"{fmt_ms(r['scipy'])} {fmt_x(r['scipy'], r['ours'])}")
    differ = [f"{r['map']} {r['size']}" for r in rows if r["expanded"] != r["C expanded"]]
    print(f"\nexpanded cells identical to the C peer (same model and order) on every map: "
          f"{not differ}" + (f" -- differ on: {', '.join(differ)}" if differ else ""))
    print("exact-model peers (C -O2, pathfinding, scipy) agree with our cost to 1e-6 relative; "
          "arena: all 130 at the .scen optimum")
    print(f"pathfinding only up to {args.pathfinding_max}^2, scipy up to {args.scipy_max}^2 "
          "(slow / memory); x = peer time / ours, ours/C = ours / C time")
    print("\npaper's 14x10 case, per plan (validation + search + Path):")
    print("\n".join(paper_case(5)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
