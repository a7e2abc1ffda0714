"""Map furniture for companion.reports.render's Canvas: metre axes around the map,
and a scale bar and north arrow in its corners.

The Canvas decides the layout and the default tick step and bar length
(1-2-5 steps: `nice_step`, `nice_floor`); this module draws them, given a
`MapView` (the grid, pixels per cell, font and ink). Corner items go, by
default, to the corner where the map drawn so far is emptiest, so they
cover as little as possible.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from companion.core.grid import GridSpec

Color = tuple[int, int, int]
CORNERS = ("upper right", "upper left", "lower left", "lower right")
TICK_PX = 5
_WHITE = (255, 255, 255)
_BOX_EDGE = (160, 160, 160)


def metres_label(value: float, step: float) -> str:
    """`value` with as many decimals as `step` needs; never "-0"."""
    decimals = max(0, -math.floor(math.log10(step) + 1e-9)) if step < 1 else 0
    text = f"{value:.{decimals}f}"
    return "0" if text.strip("-0.") == "" else text


def nice_step(span: float, max_ticks: int) -> float:
    """The smallest 1, 2 or 5 x 10^k that cuts `span` into at most `max_ticks` steps."""
    if not (span > 0 and math.isfinite(span)):
        return 1.0
    raw = span / max(1, max_ticks)
    power = 10.0 ** math.floor(math.log10(raw))
    for m in (1.0, 2.0, 5.0, 10.0):
        if m * power >= raw * (1 - 1e-9):
            return m * power
    return 10.0 * power


def nice_floor(value: float) -> float:
    """The largest 1, 2 or 5 x 10^k not above `value` (a scale bar's length)."""
    if not (value > 0 and math.isfinite(value)):
        return 1.0
    power = 10.0 ** math.floor(math.log10(value))
    for m in (5.0, 2.0, 1.0):
        if m * power <= value * (1 + 1e-9):
            return m * power
    return power


@dataclass(frozen=True)
class MapView:
    """What furniture needs to know about a north-up map of one grid."""
    grid: GridSpec
    cell_px: int
    font: ImageFont.ImageFont
    ink: Color

    @property
    def map_size_px(self) -> tuple[int, int]:
        return self.grid.cols * self.cell_px, self.grid.rows * self.cell_px

    def world_px(self, north_m: float, east_m: float) -> tuple[float, float]:
        """Pixel (x, y) of a NED point inside the map area."""
        col = (east_m - self.grid.origin_east_m) / self.grid.cell_m
        row = (north_m - self.grid.origin_north_m) / self.grid.cell_m
        return col * self.cell_px, (self.grid.rows - row) * self.cell_px

    def text_height(self) -> int:
        box = self.font.getbbox("Ag")
        return int(box[3] - box[1]) + 2


@dataclass(frozen=True)
class Axes:
    """Metre ticks every `step_m`: north up the left edge, east along the
    bottom, with faint metre grid lines inside the map when `grid`."""
    step_m: float
    north_label: str
    east_label: str
    grid: bool

    def ticks(self, view: MapView) -> tuple[list[tuple[float, str]], list[tuple[float, str]]]:
        """(north ticks, east ticks): (metres, label) inside the map's extent."""
        g = view.grid
        step = self.step_m

        def along(lo: float, n: int) -> list[tuple[float, str]]:
            hi = lo + n * g.cell_m
            k0, k1 = math.ceil(lo / step - 1e-9), math.floor(hi / step + 1e-9)
            return [(k * step, metres_label(k * step, step)) for k in range(k0, k1 + 1)]
        return along(g.origin_north_m, g.rows), along(g.origin_east_m, g.cols)

    def margins(self, view: MapView, pad: int) -> tuple[int, int, int, int]:
        """Space (left, top, right, bottom) the tick labels and axis titles need."""
        font = view.font
        h = view.text_height()
        north, east = self.ticks(view)
        label_w = max((font.getlength(text) for _, text in north), default=0)
        last_w = font.getlength(east[-1][1]) if east else 0
        left = max(pad, int(TICK_PX + 4 + label_w + 6), int(font.getlength(self.north_label)) // 2 + 6)
        top = pad + h + h // 2 + 6          # the north axis title sits above the map's top tick label
        right = max(pad, int(last_w / 2) + 6)
        bottom = pad + TICK_PX + 2 * h + 10                 # tick labels, then the east axis title
        return left, top, right, bottom

    def draw_metre_lines(self, d: ImageDraw.ImageDraw, view: MapView, color: Color) -> None:
        """Grid lines at every tick, on the map-sized picture."""
        map_w, map_h = view.map_size_px
        north, east = self.ticks(view)
        for n, _ in north:
            _, y = view.world_px(n, view.grid.origin_east_m)
            d.line((0, y, map_w, y), fill=color)
        for e, _ in east:
            x, _ = view.world_px(view.grid.origin_north_m, e)
            d.line((x, 0, x, map_h), fill=color)

    def draw(self, d: ImageDraw.ImageDraw, view: MapView, origin: tuple[int, int]) -> None:
        """Ticks, tick labels and axis titles around a map pasted at `origin`."""
        ox, oy = origin
        map_w, map_h = view.map_size_px
        h = view.text_height()
        ink, font = view.ink, view.font
        north, east = self.ticks(view)
        for n, text in north:
            _, y = view.world_px(n, view.grid.origin_east_m)
            d.line((ox - 1 - TICK_PX, oy + y, ox - 1, oy + y), fill=ink)
            if y < map_h - h:          # the bottom-left corner is the east labels'
                d.text((ox - TICK_PX - 4, oy + y), text, fill=ink, font=font, anchor="rm")
        for e, text in east:
            x, _ = view.world_px(view.grid.origin_north_m, e)
            d.line((ox + x, oy + map_h, ox + x, oy + map_h + TICK_PX), fill=ink)
            d.text((ox + x, oy + map_h + TICK_PX + 2), text, fill=ink, font=font, anchor="mt")
        d.text((ox, oy - h // 2 - 4), self.north_label, fill=ink, font=font, anchor="mb")
        d.text((ox + map_w / 2, oy + map_h + TICK_PX + h + 8), self.east_label, fill=ink,
               font=font, anchor="mt")


@dataclass(frozen=True)
class ScaleBar:
    """A black-and-white bar `length_m` long, labelled, in `corner` (or "auto")."""
    length_m: float
    corner: str

    def bar_px(self, view: MapView) -> tuple[float, float]:
        """(bar length in px, in metres)."""
        px_per_m = view.cell_px / view.grid.cell_m
        return self.length_m * px_per_m, self.length_m

    def size_px(self, view: MapView) -> tuple[int, int]:
        return int(self.bar_px(view)[0]) + 20, view.text_height() + 22

    def draw(self, d: ImageDraw.ImageDraw, view: MapView, x0: float, y0: float, w: float, h: float) -> None:
        bar_px, length_m = self.bar_px(view)
        th = view.text_height()
        left, y = x0 + 10, y0 + th + 10
        d.text((left + bar_px / 2, y0 + 4), f"{metres_label(length_m, length_m)} m", fill=view.ink,
               font=view.font, anchor="mt")
        # Two halves, black and white, as on a printed map.
        half = bar_px / 2
        d.rectangle((left, y, left + half, y + 6), fill=view.ink, outline=view.ink)
        d.rectangle((left + half, y, left + bar_px, y + 6), fill=_WHITE, outline=view.ink)


@dataclass(frozen=True)
class NorthArrow:
    """An arrow marked N pointing up (the map is north up) in `corner` (or "auto")."""
    corner: str

    def size_px(self, view: MapView) -> tuple[int, int]:
        h = view.text_height()
        return max(34, h + 16), 2 * h + 38

    def draw(self, d: ImageDraw.ImageDraw, view: MapView, x0: float, y0: float, w: float, h: float) -> None:
        th = view.text_height()
        cx = x0 + w / 2
        d.text((cx, y0 + 4), "N", fill=view.ink, font=view.font, anchor="mt")
        tip, base = y0 + th + 8, y0 + h - 6
        half = max(6.0, w / 2 - 6)
        d.polygon([(cx, tip), (cx + half, base), (cx, base - (base - tip) * 0.3)], fill=view.ink)
        d.polygon([(cx, tip), (cx - half, base), (cx, base - (base - tip) * 0.3)], fill=_WHITE,
                  outline=view.ink)


CornerItem = ScaleBar | NorthArrow


def check_corner(corner: str) -> str:
    if corner != "auto" and corner not in CORNERS:
        raise ValueError(f"corner must be 'auto' or one of {', '.join(CORNERS)}, got {corner!r}")
    return corner


def corner_box(view: MapView, corner: str, size: tuple[int, int]) -> tuple[int, int]:
    """Top-left pixel of a box of `size` in `corner` of the map."""
    map_w, map_h = view.map_size_px
    w, h = size
    margin = 6
    x0 = margin if "left" in corner else map_w - w - margin
    y0 = margin if "upper" in corner else map_h - h - margin
    return x0, y0


def emptiest_corner(raster: Image.Image, view: MapView, size: tuple[int, int], taken: set[str],
                    background: Color) -> str:
    """The free corner whose box covers the fewest drawn pixels (ties: CORNERS order)."""
    pixels = np.asarray(raster)
    drawn = (pixels != np.array(background, dtype=np.uint8)).any(axis=2)
    best, best_count = None, None
    for corner in CORNERS:
        if corner in taken:
            continue
        x0, y0 = corner_box(view, corner, size)
        box = drawn[max(0, y0):max(0, y0 + size[1]), max(0, x0):max(0, x0 + size[0])]
        count = int(box.sum())
        if best_count is None or count < best_count:
            best, best_count = corner, count
    return best or CORNERS[0]


def draw_corner_items(raster: Image.Image, d: ImageDraw.ImageDraw, items: list[CornerItem], view: MapView,
                      background: Color) -> list[tuple[int, int, int, int]]:
    """Place every item (fixed corners first, then "auto" ones in the emptiest
    free corner of `raster`) and draw it in a white box on the map; returns
    the boxes (left, top, right, bottom), which names on the map keep clear of."""
    taken: set[str] = {f.corner for f in items if f.corner != "auto"}
    placed: list[tuple[CornerItem, str]] = []
    for item in items:
        corner = item.corner
        if corner == "auto":
            corner = emptiest_corner(raster, view, item.size_px(view), taken, background)
        taken.add(corner)
        placed.append((item, corner))
    boxes = []
    for item, corner in placed:
        w, h = item.size_px(view)
        x0, y0 = corner_box(view, corner, (w, h))
        d.rectangle((x0, y0, x0 + w - 1, y0 + h - 1), fill=_WHITE, outline=_BOX_EDGE)
        item.draw(d, view, x0, y0, w, h)
        boxes.append((x0, y0, x0 + w, y0 + h))
    return boxes
