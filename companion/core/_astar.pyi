"""Types of the compiled A* kernel (_astar.c). Cells are flat indices
(row * cols + col); paths are bytes of int64 (row, col) pairs. Inputs are
trusted: companion.core.search and companion.core.smoothing validate them."""

import numpy as np

def astar(blocked: np.ndarray, cost: np.ndarray | None, rows: int, cols: int, start: int, goal: int,
          diag: float, heuristic: int, guide_shift: int = 3) -> tuple[bytes | None, float, int]:
    """(path bytes or None when unreachable, path cost, cells expanded). cost:
    float64 or float32; heuristic 3: octile raised by the guide on
    2**guide_shift-cell squares."""

def nearest(blocked: np.ndarray, cost: np.ndarray | None, rows: int, cols: int, start: int, target: int,
            diag: float) -> tuple[int, int]:
    """(the reachable free cell nearest to target, cells expanded)."""

def escape(blocked: np.ndarray, cost: np.ndarray | None, rows: int, cols: int, start: int,
           diag: float) -> tuple[bytes, float, int] | None:
    """(path bytes out of blocked cells, cost, expanded); None when no cell is free."""

def line_free(blocked: np.ndarray, rows: int, cols: int, r0: int, c0: int, r1: int, c1: int) -> bool: ...

def prune(blocked: np.ndarray, rows: int, cols: int, cells: np.ndarray, first: int,
          cost: np.ndarray | None = None) -> bytes: ...

def release() -> None:
    """Free the reused search workspace."""
