"""Overlays: animals placed along someone's flown log for `companion replay`.

Schema (anything else is an error naming the file and key)::

    name: "free text"               # optional
    description: "free text"        # optional
    log: arducopter_quad_flight_dronekit.tlog   # optional: the log it was made for
    seed: 1                         # animals' random walks and jitter (default 0)
    dt_s: 0.1                       # optional fixed step (default: the log's samples)
    species_file: ../species.yaml   # optional, relative to this file
    animals: [...]                  # the SITL scenario's animals: list
                                    # (companion.animals.schema.animals_from_mapping),
                                    # north_m / east_m in the LOG's local NED,
                                    # times in seconds since the log's first record
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from companion.animals.schema import animals_from_mapping
from companion.animals.specs import AnimalSpec
from companion.configfiles.mapping import MappingReader
from companion.core.species import SpeciesTable


@dataclass(frozen=True)
class Overlay:
    file: str
    name: str
    animals: tuple[AnimalSpec, ...]
    seed: int = 0
    dt_s: float | None = None
    log: str | None = None
    description: str = ""


def parse_overlay(data: Any, file: str, species: SpeciesTable) -> Overlay:
    """Validate a parsed overlay mapping; ConfigError(file, key, why) on any problem."""
    reader = MappingReader(data if data is not None else {}, file, "")
    name = reader.raw("name", Path(file).stem)
    description = reader.raw("description", "")
    for key, value in (("name", name), ("description", description)):
        if not isinstance(value, str):
            raise reader.error(key, f"must be text, got {value!r}")
    log_name = reader.raw("log", None)
    if log_name is not None and not isinstance(log_name, str):
        raise reader.error("log", f"must be a file name, got {log_name!r}")
    seed = reader.raw("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise reader.error("seed", f"must be an integer, got {seed!r}")
    dt_s = reader.raw("dt_s", None)
    if dt_s is not None and (isinstance(dt_s, bool) or not isinstance(dt_s, (int, float))
                             or not math.isfinite(dt_s) or dt_s <= 0):
        raise reader.error("dt_s", f"must be a step > 0 s, got {dt_s!r}")
    reader.raw("species_file", None)      # resolved by load_overlay before parsing
    animals = animals_from_mapping(reader.raw("animals", []), file, species)
    reader.done()
    return Overlay(file, name, tuple(animals), seed, None if dt_s is None else float(dt_s),
                   log_name, description)


def load_overlay(path: Path, species: SpeciesTable | None) -> tuple[Overlay, SpeciesTable]:
    """Read an overlay file and the species table it uses: its `species_file`,
    else `species`, else the repository's configs/species.yaml."""
    from companion.configfiles.reader import load_species, load_yaml, species_named_by  # the YAML shell
    data = load_yaml(path)
    if isinstance(data, Mapping) and data.get("species_file") is not None:
        species, _ = species_named_by(str(data["species_file"]), path)
    elif species is None:
        species = load_species()
    return parse_overlay(data, str(path), species), species
