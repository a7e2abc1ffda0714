"""The one grid convention of the project.

A grid covers a rectangle of the local NED plane. Cell (row, col) = (north
index, east index): row 0 is the southern-most row, col 0 the western-most
column, and the cell's south-west corner is at
``(origin_north_m + row * cell_m, origin_east_m + col * cell_m)``.
Arrays are indexed ``array[row, col]``. Pictures are drawn with north up, so
the renderer flips rows; nothing else does.

MovingAI maps count rows from the top: convert at the file boundary
(companion.studies.movingai), not here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from companion.core.errors import InvalidInput


@dataclass(frozen=True)
class GridSpec:
    origin_north_m: float
    origin_east_m: float
    cell_m: float
    rows: int
    cols: int

    def __post_init__(self) -> None:
        for name in ("origin_north_m", "origin_east_m", "cell_m"):
            value = getattr(self, name)
            if not math.isfinite(value):
                raise InvalidInput(name, value, "must be finite")
        if self.cell_m <= 0:
            raise InvalidInput("cell_m", self.cell_m, "must be > 0")
        for name in ("rows", "cols"):
            value = getattr(self, name)
            if not isinstance(value, (int, np.integer)) or value <= 0:
                raise InvalidInput(name, value, "must be a positive integer")

    @classmethod
    def centered(cls, center_north_m: float, center_east_m: float,
                 size_north_m: float, size_east_m: float, cell_m: float) -> GridSpec:
        """A grid of at least the given size whose centre is the given point."""
        rows = max(1, math.ceil(size_north_m / cell_m))
        cols = max(1, math.ceil(size_east_m / cell_m))
        return cls(center_north_m - rows * cell_m / 2, center_east_m - cols * cell_m / 2,
                   cell_m, rows, cols)

    @property
    def shape(self) -> tuple[int, int]:
        return (self.rows, self.cols)

    def contains_cell(self, row: int, col: int) -> bool:
        return 0 <= row < self.rows and 0 <= col < self.cols

    def contains_point(self, north_m: float, east_m: float) -> bool:
        row, col = self._fractional_cell(north_m, east_m)
        return 0 <= row < self.rows and 0 <= col < self.cols

    def world_to_cell(self, north_m: float, east_m: float) -> tuple[int, int]:
        """The cell containing a NED point; InvalidInput if it is off the grid."""
        if not (math.isfinite(north_m) and math.isfinite(east_m)):
            raise InvalidInput("point", (north_m, east_m), "must be finite")
        row, col = self._fractional_cell(north_m, east_m)
        r, c = math.floor(row), math.floor(col)
        if not self.contains_cell(r, c):
            raise InvalidInput("point", (north_m, east_m),
                               f"outside the grid ({self.rows}x{self.cols} cells of {self.cell_m} m "
                               f"from N{self.origin_north_m} E{self.origin_east_m})")
        return r, c

    def cell_to_world(self, row: float, col: float) -> tuple[float, float]:
        """The NED (north, east) of a cell's centre."""
        return (self.origin_north_m + (row + 0.5) * self.cell_m,
                self.origin_east_m + (col + 0.5) * self.cell_m)

    def cells_to_world(self, cells: np.ndarray) -> np.ndarray:
        """N×2 (row, col) -> N×2 (north, east) of the cell centres."""
        cells = np.asarray(cells, dtype=float).reshape(-1, 2)
        return np.column_stack((self.origin_north_m + (cells[:, 0] + 0.5) * self.cell_m,
                                self.origin_east_m + (cells[:, 1] + 0.5) * self.cell_m))

    def clamp_cell(self, row: int, col: int) -> tuple[int, int]:
        return min(max(row, 0), self.rows - 1), min(max(col, 0), self.cols - 1)

    def disc_cells(self, discs_m: np.ndarray, pad_cells: float) -> tuple[np.ndarray, np.ndarray]:
        """Integer centre cells (may be off the grid) and radii in cells
        (rounded up, + pad_cells) of N×3 discs (north_m, east_m, radius_m)."""
        rows = np.floor((discs_m[:, 0] - self.origin_north_m) / self.cell_m).astype(np.int64)
        cols = np.floor((discs_m[:, 1] - self.origin_east_m) / self.cell_m).astype(np.int64)
        radii = np.ceil(discs_m[:, 2] / self.cell_m + pad_cells).astype(np.int64)
        # Centres far off the grid only matter for their on-grid part; clip to keep ints small.
        limit = 10 * max(self.rows, self.cols) + int(radii.max(initial=0))
        return np.column_stack((np.clip(rows, -limit, limit), np.clip(cols, -limit, limit))), radii

    def empty(self) -> np.ndarray:
        """An all-free boolean occupancy array of this grid's shape."""
        return np.zeros(self.shape, dtype=bool)

    def _fractional_cell(self, north_m: float, east_m: float) -> tuple[float, float]:
        return ((north_m - self.origin_north_m) / self.cell_m,
                (east_m - self.origin_east_m) / self.cell_m)


def _cell_range(origin: float, cell: float, count: int, lo: float, hi: float) -> tuple[int, int]:
    """Index range [a, b) of cells that intersect [lo, hi]."""
    a = max(0, math.floor((lo - origin) / cell))
    b = min(count, math.ceil((hi - origin) / cell))
    return a, b


def block_box(grid: GridSpec, blocked: np.ndarray, n0: float, n1: float, e0: float, e1: float) -> None:
    """Block every cell that intersects the box (a static zone)."""
    r0, r1 = _cell_range(grid.origin_north_m, grid.cell_m, grid.rows, n0, n1)
    c0, c1 = _cell_range(grid.origin_east_m, grid.cell_m, grid.cols, e0, e1)
    if r0 < r1 and c0 < c1:
        blocked[r0:r1, c0:c1] = True


def block_outside_box(grid: GridSpec, blocked: np.ndarray, n0: float, n1: float, e0: float, e1: float) -> None:
    """Block every cell not wholly inside the box."""
    cell = grid.cell_m
    first_r = max(0, math.ceil((n0 - grid.origin_north_m) / cell - 1e-9))
    end_r = min(grid.rows, math.floor((n1 - grid.origin_north_m) / cell + 1e-9))
    first_c = max(0, math.ceil((e0 - grid.origin_east_m) / cell - 1e-9))
    end_c = min(grid.cols, math.floor((e1 - grid.origin_east_m) / cell + 1e-9))
    if not (first_r < end_r and first_c < end_c):
        blocked[:] = True
        return
    blocked[:first_r] = True
    blocked[end_r:] = True
    blocked[:, :first_c] = True
    blocked[:, end_c:] = True
