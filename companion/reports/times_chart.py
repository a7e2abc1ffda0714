"""A PNG of flight-time distributions: every flight's time to complete, per family and config.

    times_chart([FlightTime("charging", "ours", 412.0, True), ...], "out/times.png", title="...")

One row per family, one strip per config: a dot per flight at its time to
complete the survey, a hollow ring at its whole flight time where it did not
complete (the time limit, or a stop), and a bar at the median of the
completed ones; the axis is shared, so families compare at a glance. Colours
are the rates chart's (companion.reports.rates_chart). Pillow only.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from PIL import Image, ImageDraw, ImageFont

from companion.reports.rates_chart import config_colour

STRIP_PX, GROUP_GAP_PX, LABEL_PX, AXIS_PX, MARGIN_PX = 14, 10, 130, 640, 16


@dataclass(frozen=True)
class FlightTime:
    group: str              # the scenario family
    config: str
    time_s: float           # to complete the survey, or the whole flight when it did not
    completed: bool


def times_chart(times: Sequence[FlightTime], path: str | Path, title: str = "") -> Path:
    """Draw the strips and save the PNG; returns its path."""
    font = ImageFont.load_default()
    groups = sorted({t.group for t in times})
    configs = sorted({t.config for t in times}, key=lambda c: (c != "ours", c != "classic", c))
    group_px = len(configs) * STRIP_PX + GROUP_GAP_PX
    top = MARGIN_PX + 36
    bottom = top + len(groups) * group_px
    image = Image.new("RGB", (LABEL_PX + AXIS_PX + 2 * MARGIN_PX, bottom + 60), "white")
    d = ImageDraw.Draw(image)
    d.text((MARGIN_PX, MARGIN_PX), title, fill="black", font=font)
    span_s = _nice_ceiling(max((t.time_s for t in times), default=1.0))
    _axis(d, font, span_s, top, bottom)
    for g, group in enumerate(groups):
        d.text((MARGIN_PX, top + g * group_px + 2), group, fill="black", font=font)
        for c, config in enumerate(configs):
            y = top + g * group_px + c * STRIP_PX + STRIP_PX // 2
            colour = config_colour(config, configs)
            mine = [t for t in times if t.group == group and t.config == config]
            for t in mine:
                x = LABEL_PX + AXIS_PX * t.time_s / span_s
                box = (x - 3, y - 3, x + 3, y + 3)
                if t.completed:
                    d.ellipse(box, fill=colour)
                else:
                    d.ellipse(box, outline=colour)
            done = [t.time_s for t in mine if t.completed]
            if done:
                x = LABEL_PX + AXIS_PX * statistics.median(done) / span_s
                d.line((x, y - 6, x, y + 6), fill="black", width=2)
    _legend(d, font, configs, MARGIN_PX, bottom + 34)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    image.save(out)
    return out


def _nice_ceiling(value_s: float) -> float:
    """The axis end: the next 1, 2, 2.5 or 5 x 10^k seconds at or above the longest flight."""
    exponent = 10 ** math.floor(math.log10(max(value_s, 1.0)))
    return next(m * exponent for m in (1, 2, 2.5, 5, 10) if m * exponent >= value_s)


def _axis(d: ImageDraw.ImageDraw, font: ImageFont.ImageFont, span_s: float, top: int, bottom: int) -> None:
    d.text((LABEL_PX, top - 18), "time to complete the survey (s)", fill="black", font=font)
    for k in range(11):
        x = LABEL_PX + AXIS_PX * k / 10
        d.line((x, top, x, bottom), fill=(225, 225, 225))
        d.text((x - 10, bottom + 4), f"{span_s * k / 10:.0f}", fill="black", font=font)
    d.line((LABEL_PX, bottom, LABEL_PX + AXIS_PX, bottom), fill="black")


def _legend(d: ImageDraw.ImageDraw, font: ImageFont.ImageFont, configs: list[str], x: int, y: int) -> None:
    for config in configs:
        d.ellipse((x, y + 2, x + 8, y + 10), fill=config_colour(config, configs))
        d.text((x + 12, y), config, fill="black", font=font)
        x += 20 + 8 * len(config)
    d.text((x + 8, y), "dot: completed; ring: not completed (its flight time); bar: median of the completed",
           fill="black", font=font)
