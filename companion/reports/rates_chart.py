"""A PNG of rates with their 95 % intervals, one bar per (group, config), panels side by side.

    rates_chart([Panel("completion", [Rate("charging", "ours", 1.0, 0.61, 1.0), ...]), ...],
                "out/rates.png", title="sweep: 108 flights")

Each panel is a percentage axis (0-100 %) with, per group (a scenario
family), one bar per config and a whisker for its interval; configs keep one
colour across panels and the legend names them. Pillow only, like the maps.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from PIL import Image, ImageDraw, ImageFont

CONFIG_COLOURS = {"ours": (46, 125, 50), "classic": (198, 40, 40)}
OTHER_COLOURS = ((30, 90, 180), (120, 80, 160), (200, 120, 20))
BAR_PX, GROUP_GAP_PX, LABEL_PX, PANEL_PX, MARGIN_PX, PANEL_GAP_PX = 12, 10, 130, 300, 16, 48
TICKS = (0, 25, 50, 75, 100)


@dataclass(frozen=True)
class Rate:
    group: str
    config: str
    value: float            # 0..1
    low: float              # the interval, 0..1
    high: float


@dataclass(frozen=True)
class Panel:
    title: str
    rates: Sequence[Rate]


def config_colour(config: str, order: list[str]) -> tuple[int, int, int]:
    if config in CONFIG_COLOURS:
        return CONFIG_COLOURS[config]
    others = [c for c in order if c not in CONFIG_COLOURS]
    return OTHER_COLOURS[others.index(config) % len(OTHER_COLOURS)]


def rates_chart(panels: Sequence[Panel], path: str | Path, title: str = "") -> Path:
    """Draw the panels side by side and save the PNG; returns its path."""
    font = ImageFont.load_default()
    groups = sorted({r.group for p in panels for r in p.rates})
    configs = sorted({r.config for p in panels for r in p.rates}, key=lambda c: (c != "ours", c != "classic", c))
    group_px = len(configs) * BAR_PX + GROUP_GAP_PX
    top = MARGIN_PX + 36
    height = top + len(groups) * group_px + 60
    width = LABEL_PX + len(panels) * (PANEL_PX + PANEL_GAP_PX)
    image = Image.new("RGB", (width, height), "white")
    d = ImageDraw.Draw(image)
    d.text((MARGIN_PX, MARGIN_PX), title, fill="black", font=font)
    for g, group in enumerate(groups):
        d.text((MARGIN_PX, top + g * group_px + 2), group, fill="black", font=font)
    for k, panel in enumerate(panels):
        x0 = LABEL_PX + k * (PANEL_PX + PANEL_GAP_PX)
        _axis(d, font, panel.title, x0, top, top + len(groups) * group_px)
        for rate in panel.rates:
            y = top + groups.index(rate.group) * group_px + configs.index(rate.config) * BAR_PX
            colour = config_colour(rate.config, configs)
            d.rectangle((x0, y + 2, x0 + PANEL_PX * rate.value, y + BAR_PX - 2), fill=colour)
            lo, hi, mid = x0 + PANEL_PX * rate.low, x0 + PANEL_PX * rate.high, y + BAR_PX // 2
            d.line((lo, mid, hi, mid), fill="black")
            d.line((lo, mid - 3, lo, mid + 3), fill="black")
            d.line((hi, mid - 3, hi, mid + 3), fill="black")
    _legend(d, font, configs, MARGIN_PX, height - 24)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    image.save(out)
    return out


def _axis(d: ImageDraw.ImageDraw, font: ImageFont.ImageFont, title: str, x0: int, top: int, bottom: int) -> None:
    d.text((x0, top - 18), title, fill="black", font=font)
    for tick in TICKS:
        x = x0 + PANEL_PX * tick / 100
        d.line((x, top, x, bottom), fill=(225, 225, 225))
        d.text((x - 8, bottom + 4), f"{tick}%", fill="black", font=font)
    d.line((x0, bottom, x0 + PANEL_PX, bottom), fill="black")


def _legend(d: ImageDraw.ImageDraw, font: ImageFont.ImageFont, configs: list[str], x: int, y: int) -> None:
    for config in configs:
        d.rectangle((x, y, x + 12, y + 12), fill=config_colour(config, configs))
        d.text((x + 16, y), config, fill="black", font=font)
        x += 24 + 8 * len(config)
    d.text((x + 8, y), "whiskers: Wilson 95 % interval", fill="black", font=font)
