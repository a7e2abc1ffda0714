"""Names next to points on a companion.reports.render Canvas (animals, by
name and species), placed so that no name covers another name, a named
point or the map's furniture.

Each label tries spots around its point, nearest first (right, left, above,
below, then the diagonals, then the same farther out); the first spot inside
the map that overlaps nothing already placed wins. A label that had to move
out gets a thin leader line to its point; one with no free spot at all goes
to its first spot, so a name is never lost. Labels are placed in the order
they were added.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from PIL import ImageDraw, ImageFont

from companion.reports.map_furniture import Color

Box = tuple[float, float, float, float]      # left, top, right, bottom (px)
GAP_PX = 4            # between a named point's area and its label
RINGS = 5             # how far out a label may move, in label heights
HALO_PX = 2           # the white outline that keeps text readable over lines
_WHITE = (255, 255, 255)
_LEADER = (110, 110, 110)


@dataclass(frozen=True)
class MapLabel:
    x: float           # the named point, in map pixels
    y: float
    text: str
    color: Color
    clear_px: float    # the half-size of the area kept clear around the point (its mark)


def overlaps(a: Box, b: Box) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def candidate_boxes(x: float, y: float, w: float, h: float, clear_px: float) -> list[Box]:
    """Spots for a w x h label beside (x, y) and its clear area, nearest first."""
    boxes = []
    for ring in range(RINGS):
        g = clear_px + GAP_PX + ring * (h + 2)
        for dx, dy in ((1, 0), (-1, 0), (0, -1), (0, 1), (1, -1), (-1, -1), (1, 1), (-1, 1)):
            left = x + g if dx > 0 else x - g - w if dx < 0 else x - w / 2
            top = y - g - h if dy < 0 else y + g if dy > 0 else y - h / 2
            boxes.append((left, top, left + w, top + h))
    return boxes


def place(labels: Iterable[MapLabel], sizes: Iterable[tuple[float, float]], map_size: tuple[int, int],
          keep_clear: Iterable[Box] = ()) -> list[tuple[Box, bool]]:
    """For each label, (its box, whether it needs a leader line to its point)."""
    labels = list(labels)
    map_w, map_h = map_size
    taken = list(keep_clear) + [(lb.x - lb.clear_px, lb.y - lb.clear_px, lb.x + lb.clear_px, lb.y + lb.clear_px)
                                for lb in labels]
    placed = []
    for label, (w, h) in zip(labels, sizes):
        boxes = candidate_boxes(label.x, label.y, w, h, label.clear_px)
        inside = [b for b in boxes if b[0] >= 0 and b[1] >= 0 and b[2] <= map_w and b[3] <= map_h]
        free = next((k for k, b in enumerate(boxes) if b in inside and not any(overlaps(b, t) for t in taken)),
                    None)
        box = boxes[free] if free is not None else (inside or boxes)[0]
        # Only the first ring touches its point: farther spots need a line back to it.
        placed.append((box, free is not None and free >= 8))
        taken.append(box)
    return placed


def draw_labels(d: ImageDraw.ImageDraw, labels: list[MapLabel], font: ImageFont.ImageFont,
                map_size: tuple[int, int], keep_clear: Iterable[Box] = ()) -> None:
    """Place and draw every label on the map-sized picture."""
    sizes = []
    for label in labels:
        left, top, right, bottom = font.getbbox(label.text, stroke_width=HALO_PX)
        sizes.append((right - left, bottom - top))
    for label, (box, leader) in zip(labels, place(labels, sizes, map_size, keep_clear)):
        if leader:
            d.line((label.x, label.y, min(max(label.x, box[0]), box[2]), min(max(label.y, box[1]), box[3])),
                   fill=_LEADER, width=1)
        d.text(((box[0] + box[2]) / 2, (box[1] + box[3]) / 2), label.text, fill=label.color, font=font,
               anchor="mm", stroke_width=HALO_PX, stroke_fill=_WHITE)
