"""Scenario files (`configs/scenarios/*.yaml`): the world the SITL flies in.

    name: default                    # optional, default: the file's stem
    description: "..."               # optional
    flavor: px4                      # px4 | ardupilot (the --flavor default)
    seed: 1                          # animals and detector noise
    time_limit_s: 900                # how long `sim`/`demo` run at most
    origin: {lat_deg: -19.2, lon_deg: 23.5, alt_m: 950}   # the EKF origin / home
    vehicle: {north_m: 0, east_m: 0, down_m: 0, yaw_deg: 90}
    wind: {north_m_s: 2, east_m_s: 0, down_m_s: 0, gust_sigma_m_s: 0.5, gust_time_constant_s: 2}
    detector: {range_m: 400, rate_hz: 5, ...}     # sim.detector.DetectorParams fields
    animals: [...]                   # companion.animals.schema.animals_from_mapping
    mission: {...}                   # the companion's mission block (companion.core.config.MissionConfig)

Every section but `origin` is optional. Every problem is a ConfigError naming
the file and the dotted key; unknown keys are rejected (typos are errors).
The `mission` block is validated with the companion's own MissionConfig
schema, so a scenario can never carry a mission the companion cannot fly.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from companion.animals.schema import animals_from_mapping
from companion.animals.specs import AnimalSpec
from companion.configfiles.mapping import MappingReader
from companion.configfiles.reader import load_species, load_yaml
from companion.core.config import MissionConfig, config_from_mapping
from companion.core.errors import ConfigError, InvalidInput
from companion.core.frames import GeoOrigin
from sim.detector import DetectorParams

FLAVORS = ("px4", "ardupilot")


def scenarios_dir() -> Path:
    """The repository's configs/scenarios directory."""
    return Path(__file__).resolve().parents[1] / "configs" / "scenarios"


def default_scenario_path() -> Path:
    return scenarios_dir() / "default.yaml"


@dataclass(frozen=True)
class VehicleStart:
    """Where the vehicle sits at boot (local NED metres about the origin)."""
    north_m: float = 0.0
    east_m: float = 0.0
    down_m: float = 0.0
    yaw_deg: float = 0.0


@dataclass(frozen=True)
class Wind:
    """Steady wind (the air's velocity, NED m/s) plus gusts: a first-order
    Gauss-Markov process per axis with standard deviation `gust_sigma_m_s` and
    correlation time `gust_time_constant_s` (0 sigma = no gusts)."""
    north_m_s: float = 0.0
    east_m_s: float = 0.0
    down_m_s: float = 0.0
    gust_sigma_m_s: float = 0.0
    gust_time_constant_s: float = 2.0


@dataclass(frozen=True)
class Scenario:
    name: str
    file: str
    origin: GeoOrigin
    vehicle: VehicleStart
    wind: Wind
    detector: DetectorParams
    animals: tuple[AnimalSpec, ...]
    mission: MissionConfig | None = None
    flavor: str = "px4"
    seed: int = 0
    time_limit_s: float = 900.0
    description: str = ""


_TOP = ("name", "description", "flavor", "seed", "time_limit_s", "origin", "vehicle", "wind",
        "detector", "animals", "mission")


def load_scenario(path: str | Path, species_table=None) -> Scenario:
    """Read and validate a scenario file (species from configs/species.yaml
    unless a companion.core.species.SpeciesTable is given)."""
    path = Path(path)
    table = species_table if species_table is not None else load_species()
    return scenario_from_mapping(load_yaml(path), file=str(path), species_table=table,
                                 default_name=path.stem)


def scenario_from_mapping(data: Any, file: str = "<scenario>", species_table=None,
                          default_name: str = "scenario") -> Scenario:
    """Validate an already parsed scenario mapping."""
    if species_table is None:
        species_table = load_species()
    top = MappingReader(data, file, "")
    for key in top.data:
        if key not in _TOP:
            raise ConfigError(file, str(key), f"unknown key (expected one of {sorted(_TOP)})")
    name = top.string("name", default_name)
    description = top.raw("description", "")
    if not isinstance(description, str):
        raise top.error("description", f"must be a string, got {description!r}")
    flavor = top.string("flavor", "px4", choices=FLAVORS)
    seed = top.integer("seed", 0, minimum=0, maximum=2**32 - 1)
    time_limit = top.number("time_limit_s", 900.0, positive=True)

    o = top.child("origin")
    origin = GeoOrigin(o.number("lat_deg", minimum=-90, maximum=90),
                       o.number("lon_deg", minimum=-180, maximum=180), o.number("alt_m", 0.0))
    o.done()
    vehicle = _plain(VehicleStart, top.child("vehicle", {}))
    wind = _plain(Wind, top.child("wind", {}), non_negative=("gust_sigma_m_s",),
                  positive=("gust_time_constant_s",))
    detector = _detector(top.child("detector", {}))
    animals = tuple(animals_from_mapping(top.raw("animals", []), file, species_table))
    mission = _mission(top.raw("mission", None), file)
    return Scenario(name, file, origin, vehicle, wind, detector, animals, mission,
                    flavor, seed, time_limit, description)


def _plain(cls: type, reader: MappingReader, non_negative: tuple[str, ...] = (),
           positive: tuple[str, ...] = ()) -> Any:
    """A dataclass whose fields are all numbers with defaults."""
    kwargs = {}
    for f in dataclasses.fields(cls):
        kwargs[f.name] = reader.number(f.name, f.default, minimum=0.0 if f.name in non_negative else None,
                                       positive=f.name in positive)
    reader.done()
    return cls(**kwargs)


def _detector(reader: MappingReader) -> DetectorParams:
    kwargs: dict[str, Any] = {}
    for f in dataclasses.fields(DetectorParams):
        if not reader.has(f.name):
            reader.raw(f.name, None)
            continue
        if f.name == "enabled":
            kwargs[f.name] = reader.boolean(f.name)
        elif f.name == "component_id":
            kwargs[f.name] = reader.integer(f.name, minimum=1, maximum=255)
        else:
            kwargs[f.name] = reader.number(f.name, minimum=0.0)
    reader.done()
    try:
        return DetectorParams(**kwargs)
    except InvalidInput as exc:
        raise reader.error(exc.name, f"{exc.why}, got {exc.value!r}") from None


def _mission(data: Any, file: str) -> MissionConfig | None:
    if data is None:
        return None
    # The companion's own schema: errors come back as `mission.<key>` in this file.
    return config_from_mapping({"mission": data}, file=file).mission


def home_clearance_m(scenario: Scenario) -> float:
    """Horizontal distance from the vehicle start to the nearest animal at t = 0."""
    v = scenario.vehicle
    return min((math.hypot(a.north_m - v.north_m, a.east_m - v.east_m) for a in scenario.animals),
               default=math.inf)
