"""PNG pictures of grids, keep-outs and paths (Pillow), north up.

A `Canvas` draws over one GridSpec. Raster layers (free / obstacle /
inflated / cost band) are painted per cell into a small RGB array, scaled up
once; vector items (grid lines, paths, waypoints, markers, circles in world
metres, labels) are drawn on top in the order they were added; a title band
and a legend frame the map. Nothing here is used by the planning core.

    canvas = Canvas(grid, cell_px=32, title="n = 1")
    canvas.fill(blocked, OBSTACLE, label="obstacle")
    canvas.fill(inflated & ~blocked, INFLATED, label="keep-out")
    canvas.path(cells, PATH, label="path")
    canvas.marker(start, START, label="start")
    canvas.circle_m(north_m, east_m, radius_m, CIRCLE, label="keep-out radius")
    canvas.cross_m(north_m, east_m, DISTURBANCE, label="disturbance")
    canvas.label_m(north_m, east_m, "elephant-1 (african_elephant)")
    canvas.axes().scale_bar().north_arrow()      # metre ticks, a scale bar, N
    canvas.save("fig.png")

`axes()` puts metre ticks (north on the left, east below) around the map
and faint metre grid lines inside it; `scale_bar()` and `north_arrow()` sit
in a corner of the map, by default the one where the map drawn so far is
emptiest, so they cover as little as possible. The Canvas picks their
default tick step and bar length (1-2-5 steps); companion.reports.map_furniture
draws them. The legend under the map is companion.reports.legend's; names
next to points (`label_m`) are placed last, clear of each other and of the
furniture, by companion.reports.map_labels.

Cell (row, col) is drawn with row 0 at the bottom (companion.core.grid): this is
the only place rows are flipped for display.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from companion.core.grid import GridSpec
from companion.reports.legend import Legend
from companion.reports.map_furniture import (
    Axes,
    Color,
    CornerItem,
    MapView,
    NorthArrow,
    ScaleBar,
    check_corner,
    draw_corner_items,
    nice_floor,
    nice_step,
)
from companion.reports.map_labels import MapLabel, draw_labels

log = logging.getLogger(__name__)

# A small palette close to the paper's figures (white free, black obstacles,
# grey expansion, yellow start, green goal) plus our own layers.
FREE: Color = (255, 255, 255)
OBSTACLE: Color = (20, 20, 20)
INFLATED: Color = (150, 150, 150)
ANIMAL: Color = (200, 60, 40)
COST: Color = (255, 170, 60)
PATH: Color = (30, 90, 220)
PATH_ALT: Color = (220, 40, 160)
WAYPOINT: Color = (10, 40, 120)
START: Color = (250, 210, 0)
GOAL: Color = (40, 170, 60)
CIRCLE: Color = (200, 60, 40)
DISTURBANCE: Color = (230, 0, 30)
GRID_LINE: Color = (200, 200, 200)
METRE_LINE: Color = (232, 232, 232)
TEXT: Color = (0, 0, 0)


def _font(size: int) -> ImageFont.ImageFont:
    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1 has one bitmap size
        return ImageFont.load_default()


class Canvas:
    """A north-up picture of one grid. Methods return self so calls chain."""

    def __init__(self, grid: GridSpec, cell_px: int = 24, *, title: str | None = None,
                 background: Color = FREE, grid_lines: bool | None = None, font_px: int | None = None) -> None:
        """`grid_lines` defaults to on when cells are at least 8 px; `font_px`
        sets the text size (default from cell_px, 11-18 px)."""
        if cell_px < 1:
            raise ValueError(f"cell_px must be >= 1, got {cell_px}")
        self.grid = grid
        self.cell_px = int(cell_px)
        self.title = title
        self.grid_lines = cell_px >= 8 if grid_lines is None else grid_lines
        self._raster = np.empty((grid.rows, grid.cols, 3), dtype=np.uint8)
        self._raster[:] = background
        self._vectors: list[Callable[[ImageDraw.ImageDraw], None]] = []
        self._background = background
        self._font = _font(int(font_px) if font_px else max(11, min(18, self.cell_px // 2 + 4)))
        self._legend = Legend(self._font, TEXT)
        self._labels: list[MapLabel] = []
        self._pad = 8
        self._origin = (self._pad, self._pad)
        self._view = MapView(grid, self.cell_px, self._font, TEXT)
        self._axes: Axes | None = None
        self._furniture: list[CornerItem] = []

    # ---- geometry -------------------------------------------------------------

    @property
    def map_size_px(self) -> tuple[int, int]:
        return self._view.map_size_px

    def cell_center_px(self, row: float, col: float) -> tuple[float, float]:
        """Pixel (x, y) of a cell centre inside the map area."""
        return ((col + 0.5) * self.cell_px, (self.grid.rows - row - 0.5) * self.cell_px)

    def world_px(self, north_m: float, east_m: float) -> tuple[float, float]:
        """Pixel (x, y) of a NED point inside the map area."""
        return self._view.world_px(north_m, east_m)

    # ---- raster layers --------------------------------------------------------

    def fill(self, mask: np.ndarray, color: Color, *, label: str | None = None) -> Canvas:
        """Paint every True cell of a [row, col] mask."""
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != self.grid.shape:
            raise ValueError(f"mask shape {mask.shape} != grid shape {self.grid.shape}")
        self._raster[mask] = color
        return self._add_legend(label, color, "box")

    def shade(self, values: np.ndarray, color: Color, *, vmax: float | None = None,
              label: str | None = None) -> Canvas:
        """Blend `color` into cells in proportion to values / vmax (a cost band)."""
        values = np.asarray(values, dtype=float)
        if values.shape != self.grid.shape:
            raise ValueError(f"values shape {values.shape} != grid shape {self.grid.shape}")
        top = float(vmax if vmax is not None else (values.max() if values.size else 0.0))
        if top <= 0:
            return self
        alpha = np.clip(values / top, 0.0, 1.0)[..., None]
        blended = self._raster * (1 - alpha) + np.array(color, dtype=float) * alpha
        self._raster[:] = blended.round().astype(np.uint8)
        return self._add_legend(label, color, "box")

    # ---- vector items ---------------------------------------------------------

    def path(self, cells: np.ndarray | Sequence, color: Color = PATH, *, width: int | None = None,
             label: str | None = None) -> Canvas:
        """A polyline through cell centres."""
        points = [self.cell_center_px(r, c) for r, c in np.asarray(cells, dtype=float).reshape(-1, 2)]
        return self._polyline(points, color, width, label)

    def path_m(self, points_ne: np.ndarray | Sequence, color: Color = PATH, *, width: int | None = None,
               label: str | None = None) -> Canvas:
        """A polyline through NED (north, east) points in metres."""
        points = [self.world_px(n, e) for n, e in np.asarray(points_ne, dtype=float).reshape(-1, 2)]
        return self._polyline(points, color, width, label)

    def waypoints(self, cells: np.ndarray | Sequence, color: Color = WAYPOINT, *,
                  radius_px: float | None = None, label: str | None = None) -> Canvas:
        """Dots at cell centres."""
        r = radius_px if radius_px is not None else max(3.5, self.cell_px * 0.18)
        centres = [self.cell_center_px(row, col) for row, col in np.asarray(cells, dtype=float).reshape(-1, 2)]

        def draw(d: ImageDraw.ImageDraw) -> None:
            for x, y in centres:
                x, y = self._offset(x, y)
                d.ellipse((x - r, y - r, x + r, y + r), fill=color, outline=(255, 255, 255))
        self._vectors.append(draw)
        return self._add_legend(label, color, "dot")

    def marker(self, cell: Sequence[int], color: Color, *, text: str | None = None,
               label: str | None = None) -> Canvas:
        """A filled square over one cell (start, goal), optionally lettered."""
        x, y = self.cell_center_px(*cell)
        half = max(5.0, self.cell_px * 0.42)   # stays visible on fine grids

        def draw(d: ImageDraw.ImageDraw) -> None:
            cx, cy = self._offset(x, y)
            d.rectangle((cx - half, cy - half, cx + half, cy + half), fill=color, outline=TEXT)
            if text:
                d.text((cx, cy), text, fill=TEXT, font=self._font, anchor="mm")
        self._vectors.append(draw)
        return self._add_legend(label, color, "box")

    def point_m(self, north_m: float, east_m: float, color: Color, *, radius_px: float = 4,
                label: str | None = None) -> Canvas:
        """A dot at a NED point."""
        x, y = self.world_px(north_m, east_m)

        def draw(d: ImageDraw.ImageDraw) -> None:
            cx, cy = self._offset(x, y)
            d.ellipse((cx - radius_px, cy - radius_px, cx + radius_px, cy + radius_px), fill=color)
        self._vectors.append(draw)
        return self._add_legend(label, color, "dot")

    def circle_m(self, north_m: float, east_m: float, radius_m: float, color: Color = CIRCLE, *,
                 width: int = 2, label: str | None = None) -> Canvas:
        """A circle outline of a radius in metres around a NED point."""
        x, y = self.world_px(north_m, east_m)
        r = radius_m / self.grid.cell_m * self.cell_px

        def draw(d: ImageDraw.ImageDraw) -> None:
            cx, cy = self._offset(x, y)
            d.ellipse((cx - r, cy - r, cx + r, cy + r), outline=color, width=width)
        self._vectors.append(draw)
        return self._add_legend(label, color, "ring")

    def cross_m(self, north_m: float, east_m: float, color: Color = DISTURBANCE, *, size_px: float = 8,
                label: str | None = None) -> Canvas:
        """An X at a NED point (where something happened), white-edged so it
        shows on any layer."""
        x, y = self.world_px(north_m, east_m)

        def draw(d: ImageDraw.ImageDraw) -> None:
            cx, cy = self._offset(x, y)
            for ink, w in ((FREE, 6), (color, 3)):
                d.line((cx - size_px, cy - size_px, cx + size_px, cy + size_px), fill=ink, width=w)
                d.line((cx - size_px, cy + size_px, cx + size_px, cy - size_px), fill=ink, width=w)
        self._vectors.append(draw)
        return self._add_legend(label, color, "cross")

    def label_m(self, north_m: float, east_m: float, text: str, color: Color = TEXT) -> Canvas:
        """A name beside a NED point, placed clear of the other names, the
        named points (a cell or a dot about each) and the furniture (drawn
        last, over everything)."""
        self._labels.append(MapLabel(*self.world_px(north_m, east_m), text, color, max(5.0, self.cell_px / 2)))
        return self

    def legend(self, label: str, color: Color, kind: str = "box") -> Canvas:
        """Add a legend entry without drawing anything."""
        return self._add_legend(label, color, kind)

    @property
    def legend_labels(self) -> list[str]:
        return [item.label for item in self._legend.items]

    # ---- map furniture ----------------------------------------------------------

    def axes(self, step_m: float | None = None, *, north_label: str = "north (m)",
             east_label: str = "east (m)", grid: bool = True) -> Canvas:
        """Metre ticks in the local NED frame: north up the left edge, east
        along the bottom, every `step_m` (default: a 1-2-5 step giving about
        8 ticks across the longer side), with faint metre grid lines under
        the vector items when `grid`."""
        if step_m is not None and not (step_m > 0 and math.isfinite(step_m)):
            raise ValueError(f"step_m must be a finite number > 0, got {step_m}")
        step = step_m if step_m is not None else self._default_tick_step()
        self._axes = Axes(step, north_label, east_label, grid)
        return self

    def scale_bar(self, length_m: float | None = None, *, corner: str = "auto") -> Canvas:
        """A scale bar of `length_m` (default: a 1-2-5 length about a quarter
        of the map's width) in a corner of the map."""
        if length_m is not None and not (length_m > 0 and math.isfinite(length_m)):
            raise ValueError(f"length_m must be a finite number > 0, got {length_m}")
        corner = check_corner(corner)
        if length_m is None:
            length_m = nice_floor(self.map_size_px[0] / 4 / (self.cell_px / self.grid.cell_m))
        self._furniture.append(ScaleBar(length_m, corner))
        return self

    def north_arrow(self, *, corner: str = "auto") -> Canvas:
        """An arrow marked N pointing up (the map is north up) in a corner."""
        self._furniture.append(NorthArrow(check_corner(corner)))
        return self

    # ---- output ---------------------------------------------------------------

    def image(self) -> Image.Image:
        map_w, map_h = self.map_size_px
        title_h = self._text_height() + 10 if self.title else 0
        left, top, right, bottom = self._margins()
        width = left + map_w + right
        legend_rows = self._legend.rows(width)
        legend_h = Legend.height(legend_rows, self._text_height())
        height = title_h + top + map_h + bottom + legend_h
        img = Image.new("RGB", (width, height), (255, 255, 255))
        raster = Image.fromarray(self._raster[::-1])   # row 0 at the bottom: north up
        if self.cell_px != 1:
            raster = raster.resize((map_w, map_h), Image.NEAREST)
        # Vectors are drawn on the map-sized picture first, so circles and
        # lines are clipped at the grid's edge.
        raster = raster.convert("RGB")
        self._origin = (0, 0)
        md = ImageDraw.Draw(raster)
        if self.grid_lines:
            self._draw_grid_lines(md)
        if self._axes is not None and self._axes.grid:
            self._axes.draw_metre_lines(md, self._view, METRE_LINE)
        for draw in self._vectors:
            draw(md)
        furniture = draw_corner_items(raster, md, self._furniture, self._view, self._background)
        draw_labels(md, self._labels, self._font, self.map_size_px, furniture)
        self._origin = (left, title_h + top)
        img.paste(raster, self._origin)
        d = ImageDraw.Draw(img)
        ox, oy = self._origin
        d.rectangle((ox - 1, oy - 1, ox + map_w, oy + map_h), outline=TEXT)
        if self._axes is not None:
            self._axes.draw(d, self._view, self._origin)
        if self.title:
            d.text((width / 2, 5), self.title, fill=TEXT, font=self._font, anchor="mt")
        self._legend.draw(d, legend_rows, title_h + top + map_h + bottom, self._text_height())
        return img

    def save(self, path: str | Path) -> Path:
        return save_image(self.image(), path)

    # ---- internals ------------------------------------------------------------

    def _polyline(self, points: list[tuple[float, float]], color: Color, width: int | None,
                  label: str | None) -> Canvas:
        w = width if width is not None else max(2, self.cell_px // 8)

        def draw(d: ImageDraw.ImageDraw) -> None:
            pts = [self._offset(x, y) for x, y in points]
            if len(pts) >= 2:
                d.line(pts, fill=color, width=w, joint="curve")
            elif pts:
                x, y = pts[0]
                d.ellipse((x - w, y - w, x + w, y + w), fill=color)
        self._vectors.append(draw)
        return self._add_legend(label, color, "line")

    def _offset(self, x: float, y: float) -> tuple[float, float]:
        ox, oy = self._origin
        return x + ox, y + oy

    def _add_legend(self, label: str | None, color: Color, kind: str) -> Canvas:
        self._legend.add(label, color, kind)
        return self

    def _text_height(self) -> int:
        return self._view.text_height()

    def _margins(self) -> tuple[int, int, int, int]:
        """Space around the map (left, top, right, bottom) below the title."""
        pad = self._pad
        if self._axes is None:
            return pad, pad, pad, pad
        return self._axes.margins(self._view, pad)

    def _default_tick_step(self) -> float:
        g = self.grid
        span = max(g.rows, g.cols) * g.cell_m
        # About one label per 90 px so labels never touch, at most 10.
        max_ticks = max(2, min(10, max(self.map_size_px) // 90))
        return nice_step(span, max_ticks)

    def _ticks(self) -> tuple[list[tuple[float, str]], list[tuple[float, str]]]:
        """(north ticks, east ticks): (metres, label) inside the map's extent."""
        return self._axes.ticks(self._view)

    def _scale_bar_px(self, item: ScaleBar) -> tuple[float, float]:
        """(bar length in px, in metres)."""
        return item.bar_px(self._view)

    def _draw_grid_lines(self, d: ImageDraw.ImageDraw) -> None:
        ox, oy = self._origin
        map_w, map_h = self.map_size_px
        for c in range(1, self.grid.cols):
            x = ox + c * self.cell_px
            d.line((x, oy, x, oy + map_h - 1), fill=GRID_LINE)
        for r in range(1, self.grid.rows):
            y = oy + r * self.cell_px
            d.line((ox, y, ox + map_w - 1, y), fill=GRID_LINE)


def side_by_side(images: Iterable[Image.Image], gap_px: int = 12,
                 background: Color = (255, 255, 255)) -> Image.Image:
    """Join pictures left to right, top-aligned."""
    images = list(images)
    if not images:
        raise ValueError("no images to join")
    width = sum(im.width for im in images) + gap_px * (len(images) - 1)
    height = max(im.height for im in images)
    out = Image.new("RGB", (width, height), background)
    x = 0
    for im in images:
        out.paste(im, (x, 0))
        x += im.width + gap_px
    return out


def save_image(image: Image.Image, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    image.save(path, format="PNG")
    log.info("wrote %s", path)
    return path
