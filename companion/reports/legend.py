"""The legend under a companion.reports.render Canvas: one entry per label,
in the order added, laid out in rows as wide as the picture."""

from __future__ import annotations

from dataclasses import dataclass

from PIL import ImageDraw, ImageFont

from companion.reports.map_furniture import Color

ENTRY_PAD_PX = 36       # swatch, gap and spacing around each entry's text
ROW_GAP_PX = 8


@dataclass(frozen=True)
class LegendItem:
    label: str
    color: Color
    kind: str  # "box" | "line" | "dot" | "ring" (a circle outline) | "cross" (an X)


class Legend:
    def __init__(self, font: ImageFont.ImageFont, ink: Color) -> None:
        self.items: list[LegendItem] = []
        self._font = font
        self._ink = ink

    def add(self, label: str | None, color: Color, kind: str) -> None:
        """Add an entry, unless it has no label or the label is there already."""
        if label and all(item.label != label for item in self.items):
            self.items.append(LegendItem(label, color, kind))

    def entry_width(self, item: LegendItem) -> int:
        return int(self._font.getlength(item.label)) + ENTRY_PAD_PX

    def rows(self, width: int) -> list[list[LegendItem]]:
        """The entries wrapped into rows that fit `width` pixels."""
        rows: list[list[LegendItem]] = []
        used = width
        for item in self.items:
            w = self.entry_width(item)
            if not rows or used + w > width - 8:
                rows.append([])
                used = 8
            rows[-1].append(item)
            used += w
        return rows

    @staticmethod
    def height(rows: list[list[LegendItem]], text_height: int) -> int:
        return len(rows) * (text_height + ROW_GAP_PX) + (6 if rows else 0)

    def draw(self, d: ImageDraw.ImageDraw, rows: list[list[LegendItem]], top: int, text_height: int) -> None:
        h = text_height
        y = top + 4
        for row in rows:
            x = 8
            for item in row:
                cy = y + h / 2
                if item.kind == "line":
                    d.line((x, cy, x + 22, cy), fill=item.color, width=3)
                elif item.kind == "dot":
                    d.ellipse((x + 6, cy - 5, x + 16, cy + 5), fill=item.color)
                elif item.kind == "ring":
                    d.ellipse((x + 4, cy - 7, x + 18, cy + 7), outline=item.color, width=2)
                elif item.kind == "cross":
                    d.line((x + 5, cy - 6, x + 17, cy + 6), fill=item.color, width=3)
                    d.line((x + 5, cy + 6, x + 17, cy - 6), fill=item.color, width=3)
                else:
                    d.rectangle((x + 2, cy - 7, x + 20, cy + 7), fill=item.color, outline=self._ink)
                d.text((x + 28, cy), item.label, fill=self._ink, font=self._font, anchor="lm")
                x += self.entry_width(item)
            y += h + ROW_GAP_PX
