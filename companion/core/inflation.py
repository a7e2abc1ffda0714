"""Growing obstacles and animals into keep-out cells.

The paper (§3.5, Figs. 5-6) expands an animal's cell by n cells "to the top,
bottom, left and right": the `cross` footprint (n = 1 adds 4 cells, n = 2 adds
8). A cross does not keep the distance on the diagonals, so the default here
is `disk` (every cell whose centre is within n cells of the animal's cell
centre, Euclidean); `diamond` (|dr| + |dc| <= n) sits between the two.

Every footprint is, row by row, one contiguous run of cells, so masks are
stored as half-widths per row offset: that makes dense dilation a handful of
shifted ORs instead of one per footprint cell.

Pure: numpy and a compiled rasteriser (companion.core._discs), no clock, no I/O.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable, Sequence
from typing import Any, TypeAlias, cast

import numpy as np

from companion.core import _discs
from companion.core.errors import InvalidInput

Centers: TypeAlias = np.ndarray | Sequence[Sequence[int]]      # N (row, col) cells
Radii: TypeAlias = np.ndarray | Sequence[int] | int            # one per centre, or one for all

FOOTPRINTS = ("cross", "diamond", "disk")
# ceil(radius / cell) must not gain a cell from float noise (3.0000000001 -> 3).
_EPS = 1e-9
# Above this many blocked cells, dense row-run dilation beats stamping each one.
_SPARSE_LIMIT = 2048


def radius_to_cells(radius_m: float, cell_m: float) -> int:
    """n = ceil(radius / cell): the number of cells a keep-out radius spans."""
    if not (isinstance(radius_m, (int, float, np.number)) and math.isfinite(radius_m) and radius_m >= 0):
        raise InvalidInput("radius_m", radius_m, "must be a finite number >= 0")
    if not (isinstance(cell_m, (int, float, np.number)) and math.isfinite(cell_m) and cell_m > 0):
        raise InvalidInput("cell_m", cell_m, "must be a finite number > 0")
    return max(0, math.ceil(radius_m / cell_m - _EPS))


def _check_n(n: object, name: str = "radius_cells") -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise InvalidInput(name, n, "must be an integer >= 0")
    return int(n)


def _check_footprint(footprint: str) -> str:
    if footprint not in FOOTPRINTS:
        raise InvalidInput("footprint", footprint, f"must be one of {FOOTPRINTS}")
    return footprint


@functools.lru_cache(maxsize=512)
def _half_widths(n: int, footprint: str) -> tuple[int, ...]:
    """For row offsets dr = -n..n, the footprint covers columns -w..w (w = -1: none)."""
    widths = []
    for dr in range(-n, n + 1):
        if footprint == "cross":
            w = n if dr == 0 else 0
        elif footprint == "diamond":
            w = n - abs(dr)
        else:  # disk: dr² + dc² <= n², in exact integer arithmetic
            w = math.isqrt(n * n - dr * dr)
        widths.append(w)
    return tuple(widths)


@functools.lru_cache(maxsize=512)
def _mask(n: int, footprint: str) -> np.ndarray:
    mask = np.zeros((2 * n + 1, 2 * n + 1), dtype=bool)
    for i, w in enumerate(_half_widths(n, footprint)):
        mask[i, n - w:n + w + 1] = True
    mask.setflags(write=False)
    return mask


def footprint_mask(n: int, footprint: str = "disk") -> np.ndarray:
    """The (2n+1)×(2n+1) boolean footprint centred on [n, n] (read-only)."""
    return _mask(_check_n(n, "n"), _check_footprint(footprint))


def footprint_offsets(n: int, footprint: str = "disk") -> np.ndarray:
    """K×2 int (dr, dc) offsets the footprint covers, (0, 0) included, row-major."""
    n = _check_n(n, "n")
    return np.argwhere(footprint_mask(n, footprint)) - n


def inflate(blocked: np.ndarray, radius_cells: int, footprint: str = "disk") -> np.ndarray:
    """A new bool array: every True cell of `blocked` grown by the footprint
    (clipped at the border). n = 0 returns a copy."""
    blocked = _check_grid(blocked)
    n = _check_n(radius_cells)
    _check_footprint(footprint)
    if n == 0:
        return blocked.copy()
    cells = np.argwhere(blocked)
    if len(cells) <= _SPARSE_LIMIT:
        return stamp(blocked.shape, cells, np.full(len(cells), n), footprint, out=blocked.copy())
    return _dilate_dense(blocked, n, footprint)


def stamp(shape: tuple[int, int], centers: Centers, radii_cells: Radii,
          footprint: str = "disk", out: np.ndarray | None = None) -> np.ndarray:
    """Mark each centre (row, col) grown by its own radius (in cells) as blocked.

    Centres may lie off the grid (the part of the footprint on the grid is
    still stamped). `out`, if given, is ORed into and returned; else a new array."""
    rows, cols = _check_shape(shape)
    _check_footprint(footprint)
    centers = _check_centers(centers)
    radii = _check_radii(radii_cells, len(centers))
    if out is None:
        out = np.zeros((rows, cols), dtype=bool)
    elif out.shape != (rows, cols) or out.dtype != bool:
        raise InvalidInput("out", getattr(out, "shape", out), f"must be a bool array of shape {(rows, cols)}")
    _paint(out, centers, radii, footprint, 1.0)
    return out


def paint(out: np.ndarray, centers: Centers, radii_cells: Radii, value: float,
          footprint: str = "disk") -> np.ndarray:
    """Set every cell of a float32 layer that the footprints cover (each centre
    grown by its own radius in cells, centres may lie off the grid) to `value`;
    cells outside keep theirs. Returns `out`."""
    if not (isinstance(out, np.ndarray) and out.ndim == 2 and out.dtype == np.float32):
        raise InvalidInput("out", getattr(out, "shape", out), "must be a 2-D float32 array")
    if not (isinstance(value, (int, float, np.number)) and math.isfinite(value)):
        raise InvalidInput("value", value, "must be a finite number")
    _check_footprint(footprint)
    centers = _check_centers(centers)
    radii = _check_radii(radii_cells, len(centers))
    _paint(out, centers, radii, footprint, float(value))
    return out


def _paint(out: np.ndarray, centers: np.ndarray, radii: np.ndarray, footprint: str, value: float) -> None:
    """The union of the footprints, row by row in the compiled rasteriser
    (companion.core._discs): the same cells as ORing _mask(n) at each centre."""
    if not len(centers):
        return
    target = out if out.flags.c_contiguous else np.ascontiguousarray(out)
    _discs.paint(target, target.shape[0], target.shape[1], np.ascontiguousarray(centers, dtype=np.int64),
                 np.ascontiguousarray(radii, dtype=np.int64), FOOTPRINTS.index(footprint), value)
    if target is not out:
        out[...] = target


def cost_band(shape: tuple[int, int], centers: Centers, radii_cells: Radii,
              band_cells: float, weight: float) -> np.ndarray:
    """A float32 soft-cost layer around each animal: `weight` at (and inside) the
    hard radius, decaying exponentially to ~0 at radius + band, 0 beyond.

    This is Nav2's inflation-layer cost (ros-navigation/navigation2,
    nav2_costmap_2d/include/nav2_costmap_2d/inflation_layer.hpp, computeCost:
    factor = exp(-1.0 * cost_scaling_factor * (distance - inscribed_radius)),
    cost = (INSCRIBED_INFLATED_OBSTACLE - 1) * factor), with `weight` in place
    of 252 and the scaling factor chosen so the cost has fallen to 1 % of
    `weight` at the band's edge (Nav2 has no cut-off of its own beyond the
    inflation radius). Overlapping animals take the maximum, as in Nav2."""
    rows, cols = _check_shape(shape)
    centers = _check_centers(centers)
    radii = _check_radii(radii_cells, len(centers))
    for name, value in (("band_cells", band_cells), ("weight", weight)):
        if not (isinstance(value, (int, float, np.number)) and math.isfinite(value) and value >= 0):
            raise InvalidInput(name, value, "must be a finite number >= 0")
    out = np.zeros((rows, cols), dtype=np.float32)
    if band_cells <= 0 or weight <= 0:
        return out
    scaling = math.log(100.0) / band_cells
    for (r, c), n in zip(centers.tolist(), radii.tolist()):
        reach = int(math.floor(n + band_cells))
        r0, r1 = max(r - reach, 0), min(r + reach + 1, rows)
        c0, c1 = max(c - reach, 0), min(c + reach + 1, cols)
        if r0 >= r1 or c0 >= c1:
            continue
        dr = np.arange(r0, r1)[:, None] - r
        dc = np.arange(c0, c1)[None, :] - c
        d = np.sqrt(dr * dr + dc * dc)
        cost = weight * np.exp(-scaling * np.clip(d - n, 0.0, None))
        cost[d > n + band_cells] = 0.0
        window = out[r0:r1, c0:c1]
        np.maximum(window, cost.astype(np.float32), out=window)
    return out


def clearance_cells(cells: np.ndarray, centers: Centers) -> np.ndarray:
    """For each animal centre, the smallest Euclidean distance (in cells) from it
    to any cell of the path. Empty path -> +inf."""
    centers = _check_centers(centers).astype(float)
    cells = np.asarray(cells, dtype=float).reshape(-1, 2)
    if len(cells) == 0 or len(centers) == 0:
        return np.full(len(centers), math.inf)
    diff = cells[None, :, :] - centers[:, None, :]
    nearest: np.ndarray = np.sqrt((diff ** 2).sum(axis=2)).min(axis=1)
    return nearest


def path_clearance(cells: np.ndarray, centers: Centers,
                   cell_m: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """(cells, metres): per animal centre, the achieved clearance of a cell path,
    measured between cell centres."""
    if not (math.isfinite(cell_m) and cell_m > 0):
        raise InvalidInput("cell_m", cell_m, "must be a finite number > 0")
    in_cells = clearance_cells(cells, centers)
    return in_cells, in_cells * cell_m


def polyline_clearance(points: np.ndarray, centers: np.ndarray) -> np.ndarray:
    """For each centre, the smallest distance to the polyline through `points`
    (segments, not just vertices). Units are those of the inputs (cells or metres)."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    centers = np.asarray(centers, dtype=float).reshape(-1, 2)
    if len(points) == 0 or len(centers) == 0:
        return np.full(len(centers), math.inf)
    if len(points) == 1:
        to_point: np.ndarray = np.sqrt(((centers - points[0]) ** 2).sum(axis=1))
        return to_point
    a, b = points[:-1], points[1:]                      # S segments
    ab = b - a
    length2 = (ab ** 2).sum(axis=1)
    ap = centers[:, None, :] - a[None, :, :]            # C×S×2
    t = np.where(length2 > 0, (ap * ab[None]).sum(axis=2) / np.where(length2 > 0, length2, 1), 0.0)
    t = np.clip(t, 0.0, 1.0)
    nearest = a[None] + t[:, :, None] * ab[None]
    to_polyline: np.ndarray = np.sqrt(((centers[:, None, :] - nearest) ** 2).sum(axis=2)).min(axis=1)
    return to_polyline


def _dilate_dense(blocked: np.ndarray, n: int, footprint: str) -> np.ndarray:
    """Row-run dilation: for each distinct half-width w, dilate along columns
    once; then OR that into every row offset that uses w."""
    rows, cols = blocked.shape
    out = blocked.copy()
    widths = _half_widths(n, footprint)
    by_width: dict[int, list[int]] = {}
    for i, w in enumerate(widths):
        by_width.setdefault(w, []).append(i - n)
    for w, offsets in by_width.items():
        horizontal = _dilate_columns(blocked, w)
        for dr in offsets:
            # out[r] |= horizontal[r + dr]  (an obstacle at row r+dr reaches row r)
            if dr >= 0:
                if dr < rows:
                    out[:rows - dr] |= horizontal[dr:]
            elif -dr < rows:
                out[-dr:] |= horizontal[:rows + dr]
    return out


def _dilate_columns(a: np.ndarray, w: int) -> np.ndarray:
    """Each cell True if any of columns c-w..c+w is True (van Herk-style
    doubling: O(log w) shifted ORs instead of 2w+1)."""
    if w <= 0:
        return a.copy()
    rows, cols = a.shape
    length = 2 * w + 1
    # Padded column p holds original column p - w, so the window starting at
    # padded column c (c..c+2w) is original c-w..c+w.
    run = np.zeros((rows, cols + 2 * w), dtype=bool)
    run[:, w:w + cols] = a
    span = 1                     # run[:, c] = any(padded[:, c : c + span])
    while span * 2 <= length:
        run[:, :-span] |= run[:, span:].copy()
        span *= 2
    if span < length:
        # any over c..c+length-1 = run over c..c+span-1 OR run over the last span cells
        run[:, :-(length - span)] |= run[:, length - span:].copy()
    return run[:, :cols].copy()


def _check_grid(blocked: object) -> np.ndarray:
    if not isinstance(blocked, np.ndarray) or blocked.ndim != 2 or blocked.dtype != bool:
        raise InvalidInput("blocked", getattr(blocked, "shape", blocked), "must be a 2-D numpy bool array")
    return blocked


def _check_shape(shape: object) -> tuple[int, int]:
    try:
        rows, cols = (int(v) for v in cast(Iterable[Any], shape))   # any pair int() takes
    except (TypeError, ValueError):
        raise InvalidInput("shape", shape, "must be (rows, cols)") from None
    if rows <= 0 or cols <= 0:
        raise InvalidInput("shape", shape, "must be positive")
    return rows, cols


def _check_centers(centers: object) -> np.ndarray:
    arr = np.asarray(centers)
    if arr.size == 0:
        return np.zeros((0, 2), dtype=np.int64)
    if arr.ndim != 2 or arr.shape[1] != 2 or not np.issubdtype(arr.dtype, np.integer):
        raise InvalidInput("centers", getattr(centers, "shape", centers), "must be N×2 integer (row, col)")
    return arr.astype(np.int64, copy=False)


def _check_radii(radii: object, count: int) -> np.ndarray:
    arr = np.asarray(radii)
    if arr.ndim == 0:
        arr = np.full(count, arr)
    if arr.shape != (count,) or (count and not np.issubdtype(arr.dtype, np.integer)) or (arr < 0).any():
        raise InvalidInput("radii_cells", radii, f"must be {count} integers >= 0 (one per centre)")
    return arr.astype(np.int64, copy=False)
