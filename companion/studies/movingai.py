"""MovingAI grid benchmark files (.map / .scen), converted to our convention.

MovingAI (N. Sturtevant, "Benchmarks for Grid-Based Pathfinding", IEEE TCIAIG
4(2), 2012; format notes in shared/data/movingai/README.md) writes maps as
text rows from the TOP, and problems as (x = column, y = row from the top),
0-based. Our grids (companion.core.grid) count rows from the SOUTH: row 0 is the
bottom line of the file. This module is the one place that flips:

    row = height - 1 - y        col = x

Passable terrain: '.', 'G', 'S'. Blocked: '@', 'O', 'T', 'W' (water is
impassable in the octile benchmark model used here, as the README says).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from companion.core.errors import ConfigError

PASSABLE = frozenset(".GS")
BLOCKED = frozenset("@OTW")


@dataclass(frozen=True)
class MovingAIMap:
    name: str
    blocked: np.ndarray          # [row, col], row 0 = the file's last map line (south)

    @property
    def height(self) -> int:
        return int(self.blocked.shape[0])

    @property
    def width(self) -> int:
        return int(self.blocked.shape[1])


@dataclass(frozen=True)
class Problem:
    """One .scen line: start and goal already in our (row, col)."""
    index: int                    # 0-based problem number in the file
    bucket: int
    map_name: str
    width: int
    height: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float


def to_cell(x: int, y: int, height: int) -> tuple[int, int]:
    """MovingAI (x, y from the top-left) -> our (row from the bottom, col)."""
    return height - 1 - y, x


def from_cell(row: int, col: int, height: int) -> tuple[int, int]:
    """Our (row, col) -> MovingAI (x, y)."""
    return col, height - 1 - row


def parse_map(text: str, file: str = "<map>") -> MovingAIMap:
    lines = text.splitlines()
    header: dict[str, str] = {}
    i = 0
    while i < len(lines) and lines[i].strip().lower() != "map":
        parts = lines[i].split()
        if parts:
            if len(parts) != 2:
                raise ConfigError(file, f"line {i + 1}", f"bad header line {lines[i]!r}")
            header[parts[0].lower()] = parts[1]
        i += 1
    if i == len(lines):
        raise ConfigError(file, "map", "no 'map' line: not a MovingAI map")
    for key in ("type", "height", "width"):
        if key not in header:
            raise ConfigError(file, key, "missing header")
    if header["type"] != "octile":
        raise ConfigError(file, "type", f"only 'octile' maps are supported, got {header['type']!r}")
    try:
        height, width = int(header["height"]), int(header["width"])
    except ValueError:
        raise ConfigError(file, "height/width", "must be integers") from None
    if height <= 0 or width <= 0:
        raise ConfigError(file, "height/width", f"must be positive, got {height}x{width}")
    rows = [line.rstrip("\r\n") for line in lines[i + 1:i + 1 + height]]
    if len(rows) != height:
        raise ConfigError(file, "map", f"expected {height} rows, found {len(rows)}")
    blocked = np.zeros((height, width), dtype=bool)
    for y, line in enumerate(rows):
        if len(line) != width:
            raise ConfigError(file, f"line {i + 2 + y}", f"expected {width} characters, found {len(line)}")
        bad = set(line) - PASSABLE - BLOCKED
        if bad:
            raise ConfigError(file, f"line {i + 2 + y}", f"unknown terrain {''.join(sorted(bad))!r}")
        blocked[height - 1 - y] = [ch in BLOCKED for ch in line]
    return MovingAIMap(Path(file).name, blocked)


def parse_scen(text: str, file: str = "<scen>") -> list[Problem]:
    lines = text.splitlines()
    if not lines or not lines[0].lower().startswith("version"):
        raise ConfigError(file, "line 1", "expected 'version 1'")
    problems = []
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        parts = line.split("\t") if "\t" in line else line.split()
        if len(parts) != 9:
            raise ConfigError(file, f"line {number}", f"expected 9 fields, found {len(parts)}")
        try:
            bucket, width, height, sx, sy, gx, gy = (int(parts[k]) for k in (0, 2, 3, 4, 5, 6, 7))
            optimal = float(parts[8])
        except ValueError:
            raise ConfigError(file, f"line {number}", f"non-numeric field in {line!r}") from None
        if not math.isfinite(optimal) or optimal < 0:
            raise ConfigError(file, f"line {number}", f"bad optimal length {parts[8]!r}")
        for name, x, y in (("start", sx, sy), ("goal", gx, gy)):
            if not (0 <= x < width and 0 <= y < height):
                raise ConfigError(file, f"line {number}", f"{name} ({x}, {y}) outside {width}x{height}")
        problems.append(Problem(len(problems), bucket, parts[1], width, height,
                                to_cell(sx, sy, height), to_cell(gx, gy, height), optimal))
    return problems


def _read(path: str | Path) -> str:
    try:
        return Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(str(path), "", f"cannot read: {exc}") from None


def load_map(path: str | Path) -> MovingAIMap:
    return parse_map(_read(path), str(path))


def load_scen(path: str | Path, for_map: MovingAIMap | None = None) -> list[Problem]:
    """Problems of a .scen file; with `for_map`, each must match its size."""
    problems = parse_scen(_read(path), str(path))
    if for_map is not None:
        for p in problems:
            if (p.width, p.height) != (for_map.width, for_map.height):
                raise ConfigError(str(path), f"problem {p.index}",
                                  f"is for a {p.width}x{p.height} map, but {for_map.name} is "
                                  f"{for_map.width}x{for_map.height}")
    return problems
