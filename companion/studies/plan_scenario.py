"""`companion plan` scenarios: a YAML schema and its validation.

Schema (every key below; anything else is an error naming the file and key)::

    name: "free text"                   # optional
    coords: cells                       # how bare [a, b] points are read:
                                        #   cells  -> [row, col], 0-based, row 0 = south
                                        #   metres -> [north_m, east_m] in the local NED frame
                                        #   paper  -> [x, y]: the paper's 1-based x (east,
                                        #             column) and y (north, row), so
                                        #             [3, 4] is row 3, col 2
    grid:
      rows: 10                          # required, > 0
      cols: 14                          # required, > 0
      cell_m: 1.0                       # default 1.0
      origin_m: [0.0, 0.0]              # NED (north, east) of the grid's SW corner
    start: [3, 4]                       # a point (see below); required
    goal: [10, 5]                       # required
    obstacles:                          # static no-go cells, never inflated
      - cell: [5, 2]
      - cells: [[1, 1], [1, 2]]
      - rect: [[2, 7], [4, 9]]          # two opposite corners, inclusive; in metres:
                                        # every cell whose centre lies inside the box
    animals:
      - at: [6, 5]                      # required point
        species: african_elephant       # looked up in the species table, or
        radius_m: 2.0                   # an explicit horizontal radius (not both)
        confidence: 0.9                 # optional detection confidence (default 1)
        name: "E1"                      # optional label
    inflation:
      footprint: disk                   # disk (default) | diamond | cross (the paper's)
      mode: octile                      # octile (default, optimal) | paper (1.4 + Manhattan)
      n: null                           # a fixed n (cells) for every animal, overriding
                                        # its radius (which becomes n x cell_m): the paper's n
      margin_m: 0.0                     # added to every radius before ceil(r / cell)
      height_above_m: null              # flight height above the animals: a species
                                        # that allows overflight at this height is not
                                        # inflated (Species.blocks_at); null = never
      cost_band: false                  # true, or {band_m: 10, weight: 1.0}: Nav2-style
                                        # soft cost beyond the hard radius
    species_file: ../species.yaml       # optional, relative to this file

A point is a bare pair read per `coords`, or an explicit mapping
`{row: r, col: c}`, `{north_m: n, east_m: e}` or `{x: x, y: y}` (paper).
Metres are converted with the scenario's GridSpec (companion.core.grid).

`load_plan_scenario(path)` reads and validates a file; `parse_plan_scenario(data,
file, species)` validates an already parsed mapping. Solving one is
companion.studies.plan_solver's job.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from companion.core import inflation
from companion.core.errors import ConfigError, InvalidInput
from companion.core.grid import GridSpec
from companion.core.search import MODES
from companion.core.species import SpeciesTable

COORDS = ("cells", "metres", "paper")
_TOP = {"name", "coords", "grid", "start", "goal", "obstacles", "animals", "inflation", "species_file"}
_GRID = {"rows", "cols", "cell_m", "origin_m"}
_ANIMAL = {"at", "species", "radius_m", "confidence", "name"}
_INFLATION = {"footprint", "mode", "n", "margin_m", "height_above_m", "cost_band"}
_BAND = {"band_m", "weight"}
DEFAULT_BAND_M = 10.0
DEFAULT_BAND_WEIGHT = 1.0


@dataclass(frozen=True)
class Animal:
    label: str
    north_m: float
    east_m: float
    cell: tuple[int, int]
    radius_m: float               # the hard horizontal keep-out used (margin included)
    radius_cells: int             # after ceil(r / cell) or the fixed n
    species: str | None           # table row used, None for an explicit radius
    inflated: bool                # False when the species allows overflight at this height


@dataclass(frozen=True)
class InflationSettings:
    footprint: str = "disk"
    mode: str = "octile"
    n: int | None = None
    margin_m: float = 0.0
    height_above_m: float | None = None
    band_m: float = 0.0           # 0 = no cost band
    band_weight: float = 0.0


@dataclass(frozen=True, eq=False)
class PlanScenario:
    name: str
    file: str
    grid: GridSpec
    start: tuple[int, int]
    goal: tuple[int, int]
    obstacles: np.ndarray          # bool [row, col], static (not inflated)
    animals: tuple[Animal, ...]
    inflation: InflationSettings

    def with_inflation(self, **changes: Any) -> PlanScenario:
        """The same scenario with other inflation settings (e.g. n = 0, 1, 2);
        animal radii in cells follow a new fixed `n`."""
        settings = InflationSettings(**{**self.inflation.__dict__, **changes})
        animals = self.animals
        if "n" in changes and settings.n is not None:
            # A fixed n is the keep-out: the animal's radius becomes n cells.
            animals = tuple(Animal(a.label, a.north_m, a.east_m, a.cell, settings.n * self.grid.cell_m,
                                   settings.n, a.species, a.inflated) for a in self.animals)
        return PlanScenario(self.name, self.file, self.grid, self.start, self.goal, self.obstacles,
                            animals, settings)


# ---- loading --------------------------------------------------------------------

def load_plan_scenario(path: str | Path, species: SpeciesTable | None = None) -> PlanScenario:
    """Read and validate a scenario file (the species table: `species_file`
    in the scenario, else `species`, else the repository's configs/species.yaml)."""
    from companion.configfiles.reader import load_species, load_yaml, species_named_by  # the YAML shell

    path = Path(path)
    data = load_yaml(path)
    if isinstance(data, Mapping) and "species_file" in data:
        species, _ = species_named_by(data["species_file"], path)
    elif species is None and isinstance(data, Mapping) and data.get("animals"):
        species = load_species()
    return parse_plan_scenario(data, str(path), species)


def parse_plan_scenario(data: Any, file: str = "<scenario>", species: SpeciesTable | None = None) -> PlanScenario:
    """Validate a parsed scenario mapping; ConfigError(file, key, why) on any problem."""
    p = _Parser(file)
    top = p.mapping(data, "", _TOP, required=("grid", "start", "goal"))
    coords = top.get("coords", "cells")
    if coords not in COORDS:
        p.fail("coords", f"must be one of {COORDS}, got {coords!r}")
    g = p.mapping(top["grid"], "grid", _GRID, required=("rows", "cols"))
    rows = p.integer(g["rows"], "grid.rows", minimum=1)
    cols = p.integer(g["cols"], "grid.cols", minimum=1)
    cell_m = p.number(g.get("cell_m", 1.0), "grid.cell_m", positive=True)
    origin = g.get("origin_m", [0.0, 0.0])
    if not (isinstance(origin, list) and len(origin) == 2):
        p.fail("grid.origin_m", f"must be [north_m, east_m], got {origin!r}")
    origin_n = p.number(origin[0], "grid.origin_m[0]")
    origin_e = p.number(origin[1], "grid.origin_m[1]")
    grid = GridSpec(origin_n, origin_e, cell_m, rows, cols)
    p.grid, p.coords = grid, coords

    start = p.cell(top["start"], "start")
    goal = p.cell(top["goal"], "goal")

    obstacles = grid.empty()
    for i, item in enumerate(p.sequence(top.get("obstacles", []), "obstacles")):
        key = f"obstacles[{i}]"
        entry = p.mapping(item, key, {"cell", "cells", "rect"})
        if len(entry) != 1:
            p.fail(key, "must have exactly one of 'cell', 'cells', 'rect'")
        kind, value = next(iter(entry.items()))
        if kind == "cell":
            obstacles[p.cell(value, f"{key}.cell")] = True
        elif kind == "cells":
            for j, point in enumerate(p.sequence(value, f"{key}.cells")):
                obstacles[p.cell(point, f"{key}.cells[{j}]")] = True
        else:
            obstacles |= p.rect(value, f"{key}.rect")

    settings = _parse_inflation(p, top.get("inflation", {}))

    animals = []
    for i, item in enumerate(p.sequence(top.get("animals", []), "animals")):
        key = f"animals[{i}]"
        a = p.mapping(item, key, _ANIMAL, required=("at",))
        north_m, east_m, cell = p.position(a["at"], f"{key}.at")
        label = a.get("name", a.get("species", f"animal {i}"))
        if not isinstance(label, str):
            p.fail(f"{key}.name", f"must be text, got {label!r}")
        inflated = True
        if ("species" in a) == ("radius_m" in a):
            p.fail(key, "needs exactly one of 'species' or 'radius_m'")
        if "radius_m" in a:
            radius_m = p.number(a["radius_m"], f"{key}.radius_m", minimum=0.0)
            row_name = None
        else:
            name = a["species"]
            if not isinstance(name, str):
                p.fail(f"{key}.species", f"must be a species name, got {name!r}")
            if species is None:
                p.fail(f"{key}.species", "no species table loaded")
            if name not in species:
                p.fail(f"{key}.species", f"unknown species {name!r} (use one of the table's names, "
                                         f"or 'unknown' for the precautionary row)")
            confidence = p.number(a.get("confidence", 1.0), f"{key}.confidence", minimum=0.0)
            if confidence > 1:
                p.fail(f"{key}.confidence", f"must be in [0, 1], got {confidence}")
            row = species.get(name, confidence)
            radius_m, row_name = row.alert_radius_m, row.name
            if settings.height_above_m is not None:
                inflated = row.blocks_at(settings.height_above_m)
        radius_m += settings.margin_m
        if settings.n is not None:      # the paper's fixed n overrides every radius
            n, radius_m = settings.n, settings.n * cell_m
        else:
            n = inflation.radius_to_cells(radius_m, cell_m)
        animals.append(Animal(label, north_m, east_m, cell, radius_m, n, row_name, inflated))

    name = top.get("name", Path(file).stem)
    if not isinstance(name, str):
        p.fail("name", f"must be text, got {name!r}")
    return PlanScenario(name, file, grid, start, goal, obstacles, tuple(animals), settings)


def _parse_inflation(p: _Parser, data: Any) -> InflationSettings:
    s = p.mapping(data, "inflation", _INFLATION)
    footprint = s.get("footprint", "disk")
    if footprint not in inflation.FOOTPRINTS:
        p.fail("inflation.footprint", f"must be one of {inflation.FOOTPRINTS}, got {footprint!r}")
    mode = s.get("mode", "octile")
    if mode not in MODES:
        p.fail("inflation.mode", f"must be one of {sorted(MODES)}, got {mode!r}")
    n = s.get("n")
    n = None if n is None else p.integer(n, "inflation.n", minimum=0)
    margin = p.number(s.get("margin_m", 0.0), "inflation.margin_m", minimum=0.0)
    height = s.get("height_above_m")
    height = None if height is None else p.number(height, "inflation.height_above_m")
    band = s.get("cost_band", False)
    band_m = weight = 0.0
    if band is True:
        band_m, weight = DEFAULT_BAND_M, DEFAULT_BAND_WEIGHT
    elif isinstance(band, Mapping):
        b = p.mapping(band, "inflation.cost_band", _BAND)
        band_m = p.number(b.get("band_m", DEFAULT_BAND_M), "inflation.cost_band.band_m", minimum=0.0)
        weight = p.number(b.get("weight", DEFAULT_BAND_WEIGHT), "inflation.cost_band.weight", minimum=0.0)
    elif band is not False:
        p.fail("inflation.cost_band", f"must be true, false or {{band_m, weight}}, got {band!r}")
    return InflationSettings(footprint, mode, n, margin, height, band_m, weight)


class _Parser:
    """Type checks that raise ConfigError(file, key, why)."""

    def __init__(self, file: str) -> None:
        self.file = file
        self.grid: GridSpec | None = None
        self.coords = "cells"

    def fail(self, key: str, why: str) -> None:
        raise ConfigError(self.file, key, why)

    def mapping(self, value: Any, key: str, allowed: set[str], required: tuple[str, ...] = ()) -> dict:
        if not isinstance(value, Mapping):
            self.fail(key, f"must be a mapping, got {type(value).__name__}")
        for k in value:
            if k not in allowed:
                self.fail(f"{key}.{k}" if key else str(k), f"unknown key {k!r} (expected one of {sorted(allowed)})")
        for k in required:
            if k not in value:
                self.fail(f"{key}.{k}" if key else k, "missing (required)")
        return dict(value)

    def sequence(self, value: Any, key: str) -> list:
        if value is None:
            return []
        if not isinstance(value, list):
            self.fail(key, f"must be a list, got {type(value).__name__}")
        return value

    def number(self, value: Any, key: str, *, minimum: float | None = None, positive: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            self.fail(key, f"must be a finite number, got {value!r}")
        if positive and value <= 0:
            self.fail(key, f"must be > 0, got {value!r}")
        if minimum is not None and value < minimum:
            self.fail(key, f"must be >= {minimum}, got {value!r}")
        return float(value)

    def integer(self, value: Any, key: str, *, minimum: int | None = None) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(key, f"must be an integer, got {value!r}")
        if minimum is not None and value < minimum:
            self.fail(key, f"must be >= {minimum}, got {value!r}")
        return int(value)

    def _pair(self, value: Any, key: str) -> tuple[str, float, float]:
        """A point as (kind, a, b) with kind cells | metres | paper."""
        if isinstance(value, Mapping):
            keys = set(value)
            for kind, names in (("cells", ("row", "col")), ("metres", ("north_m", "east_m")),
                                ("paper", ("x", "y"))):
                if keys == set(names):
                    return kind, value[names[0]], value[names[1]]
            self.fail(key, f"must be {{row, col}}, {{north_m, east_m}} or {{x, y}}, got keys {sorted(keys)}")
        if not (isinstance(value, list) and len(value) == 2):
            self.fail(key, f"must be a pair [a, b] ({self.coords}) or a mapping, got {value!r}")
        return self.coords, value[0], value[1]

    def position(self, value: Any, key: str) -> tuple[float, float, tuple[int, int]]:
        """(north_m, east_m, cell) of a point; cell-given points sit at the cell centre."""
        kind, a, b = self._pair(value, key)
        assert self.grid is not None
        if kind == "metres":
            north_m, east_m = self.number(a, f"{key}[0]"), self.number(b, f"{key}[1]")
            try:
                cell = self.grid.world_to_cell(north_m, east_m)
            except InvalidInput as exc:
                self.fail(key, exc.why)
            return north_m, east_m, cell
        first, second = self.integer(a, f"{key}[0]"), self.integer(b, f"{key}[1]")
        row, col = (first, second) if kind == "cells" else (second - 1, first - 1)
        if not self.grid.contains_cell(row, col):
            shown = f"x={first}, y={second} (1-based)" if kind == "paper" else f"row={row}, col={col}"
            self.fail(key, f"{shown} is outside the {self.grid.rows}x{self.grid.cols} grid")
        north_m, east_m = self.grid.cell_to_world(row, col)
        return north_m, east_m, (row, col)

    def cell(self, value: Any, key: str) -> tuple[int, int]:
        return self.position(value, key)[2]

    def rect(self, value: Any, key: str) -> np.ndarray:
        if not (isinstance(value, list) and len(value) == 2):
            self.fail(key, f"must be two opposite corners [p, q], got {value!r}")
        assert self.grid is not None
        kinds = [self._pair(v, f"{key}[{i}]")[0] for i, v in enumerate(value)]
        mask = self.grid.empty()
        if kinds[0] == "metres" or kinds[1] == "metres":
            if kinds[0] != kinds[1]:
                self.fail(key, "both corners must use the same coordinates")
            (_, n0, e0), (_, n1, e1) = (self._pair(v, key) for v in value)
            n0, e0 = self.number(n0, f"{key}[0][0]"), self.number(e0, f"{key}[0][1]")
            n1, e1 = self.number(n1, f"{key}[1][0]"), self.number(e1, f"{key}[1][1]")
            centres = self.grid.cells_to_world(np.argwhere(~mask))
            inside = ((centres[:, 0] >= min(n0, n1)) & (centres[:, 0] <= max(n0, n1))
                      & (centres[:, 1] >= min(e0, e1)) & (centres[:, 1] <= max(e0, e1)))
            mask.reshape(-1)[inside] = True
            return mask
        (r0, c0), (r1, c1) = (self.cell(v, f"{key}[{i}]") for i, v in enumerate(value))
        mask[min(r0, r1):max(r0, r1) + 1, min(c0, c1):max(c0, c1) + 1] = True
        return mask
