"""The schema of a scenario family (`configs/families/*.yaml`): ranges that
companion.sweep.generate draws ordinary SITL scenarios from.

    name: crossing_herds              # optional, default: the file's stem
    description: "..."
    origin: {lat_deg: -19.28, lon_deg: 23.43, alt_m: 945}
    time_limit_s: 600
    flavor: both                      # px4 | ardupilot | both
    survey:   {leg_length_m: {min: 600, max: 900}, legs: {min: 2, max: 3},
               leg_spacing_m: {...}, altitude_m: {...}, cruise_speed_m_s: {...}}
    species:  {african_elephant: 2, giraffe: 1}        # name: weight
    herds:    {count: {min: 1, max: 3}, size: {min: 1, max: 5}, spread_m: 15,
               mix_within_herd: 0.0}   # P(a member's species is drawn on its own)
    motion:   {static: 1, waypoints: 2, random_walk: 1, charging: 0}   # weights
    speeds:   {walk_m_s: {...}, charge_m_s: {...}}
    placement: {offset_from_path_m: {...}, crossing_half_width_m: {...},
                charge_start_m: {...}, random_walk_half_box_m: 60,
                random_walk_segment_s: 2,                # optional: how often a walker turns
                along_leg_fraction: {min: 0, max: 1}}    # where along a leg a group starts
    detector: {position_sigma_m: {...}, latency_s: {...}, dropout_probability: {...},
               false_track_rate_hz: {...}}               # optional, default none
    enclosure: {ring_radius_m: {...}, members: {...}, gap_members: {...},    # optional
                leave_after_s: {...}, leave_m: {...}}
    corridors: {step_s: 10, cell_m: 10, may_close_until_s: 0}              # optional
    wind:     {speed_m_s: {...}, gust_sigma_m_s: {...}}
    clearance_margin_m: 20
    max_redraws: 200
    grid_cell_m: 10                   # optional: the planner's cell for this family (the paper's coarse grids)

Every problem is a ConfigError naming the file and the dotted key.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from companion.animals.schema import SPECIES_NAME_MAX_CHARS
from companion.configfiles.mapping import MappingReader
from companion.configfiles.reader import load_species, load_yaml
from companion.core.dataclass_mapping import build_dataclass
from companion.core.errors import ConfigError, InvalidInput
from companion.core.species import SpeciesTable

MOTION_MODELS = ("static", "waypoints", "random_walk", "charging")


def families_dir() -> Path:
    """The repository's configs/families directory."""
    return Path(__file__).resolve().parents[2] / "configs" / "families"


@dataclass(frozen=True)
class Range:
    """A closed interval [min, max] drawn uniformly (min == max: a constant)."""
    min: float
    max: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.min) and math.isfinite(self.max)):
            raise InvalidInput("min", (self.min, self.max), "both bounds finite")
        if self.max < self.min:
            raise InvalidInput("max", self.max, f"must be >= min ({self.min:g})")


@dataclass(frozen=True)
class IntRange:
    """A closed integer interval [min, max], both >= 1."""
    min: int
    max: int

    def __post_init__(self) -> None:
        if self.min < 1:
            raise InvalidInput("min", self.min, "must be >= 1")
        if self.max < self.min:
            raise InvalidInput("max", self.max, f"must be >= min ({self.min})")


def _non_negative(name: str, r: Range) -> None:
    if r.min < 0:
        raise InvalidInput(f"{name}.min", r.min, "must be >= 0")


def _positive(name: str, r: Range) -> None:
    if r.min <= 0:
        raise InvalidInput(f"{name}.min", r.min, "must be > 0")


@dataclass(frozen=True)
class Origin:
    lat_deg: float
    lon_deg: float
    alt_m: float = 0.0


@dataclass(frozen=True)
class Survey:
    """A lawnmower from home: `legs` parallel legs `leg_spacing_m` apart."""
    leg_length_m: Range
    legs: IntRange
    leg_spacing_m: Range
    altitude_m: Range
    cruise_speed_m_s: Range

    def __post_init__(self) -> None:
        for name in ("leg_length_m", "leg_spacing_m", "altitude_m", "cruise_speed_m_s"):
            _positive(name, getattr(self, name))


@dataclass(frozen=True)
class Herds:
    """How many groups, how many animals each, scattered within `spread_m`."""
    count: IntRange
    size: IntRange
    spread_m: float = 15.0
    jitter_m: float = 1.0
    mix_within_herd: float = 0.0     # each member: this probability its species is drawn on its own

    def __post_init__(self) -> None:
        for name in ("spread_m", "jitter_m"):
            if getattr(self, name) < 0:
                raise InvalidInput(name, getattr(self, name), "must be >= 0")
        if not 0 <= self.mix_within_herd <= 1:
            raise InvalidInput("mix_within_herd", self.mix_within_herd, "must be in [0, 1]")


@dataclass(frozen=True)
class Speeds:
    walk_m_s: Range
    charge_m_s: Range

    def __post_init__(self) -> None:
        _non_negative("walk_m_s", self.walk_m_s)
        _positive("charge_m_s", self.charge_m_s)


@dataclass(frozen=True)
class Placement:
    """Where a group starts: beside a random point of a random leg, at a
    perpendicular `offset_from_path_m` (either side; 0 = on the path), the
    point at a uniform `along_leg_fraction` of the leg (0 = its start)."""
    offset_from_path_m: Range
    crossing_half_width_m: Range = Range(150.0, 300.0)
    charge_start_m: Range = Range(300.0, 500.0)
    random_walk_half_box_m: float = 60.0
    along_leg_fraction: Range = Range(0.0, 1.0)
    random_walk_segment_s: float | None = None     # a walker's heading changes this often (None: the model's 2 s)

    def __post_init__(self) -> None:
        _non_negative("offset_from_path_m", self.offset_from_path_m)
        _positive("crossing_half_width_m", self.crossing_half_width_m)
        _positive("charge_start_m", self.charge_start_m)
        if not self.random_walk_half_box_m > 0:
            raise InvalidInput("random_walk_half_box_m", self.random_walk_half_box_m, "must be > 0")
        if self.random_walk_segment_s is not None and not self.random_walk_segment_s > 0:
            raise InvalidInput("random_walk_segment_s", self.random_walk_segment_s, "must be > 0")
        _non_negative("along_leg_fraction", self.along_leg_fraction)
        if self.along_leg_fraction.max > 1:
            raise InvalidInput("along_leg_fraction.max", self.along_leg_fraction.max, "must be <= 1")


@dataclass(frozen=True)
class DetectorRanges:
    position_sigma_m: Range
    latency_s: Range
    dropout_probability: Range
    range_m: Range = Range(400.0, 400.0)
    false_track_rate_hz: Range = Range(0.0, 0.0)     # sim.detector's phantom tracks (Poisson rate)

    def __post_init__(self) -> None:
        for name in ("position_sigma_m", "latency_s", "dropout_probability", "false_track_rate_hz"):
            _non_negative(name, getattr(self, name))
        _positive("range_m", self.range_m)
        if self.dropout_probability.max > 1:
            raise InvalidInput("dropout_probability.max", self.dropout_probability.max, "must be <= 1")


@dataclass(frozen=True)
class WindRanges:
    """Steady wind of `speed_m_s` from a uniform direction, plus gusts."""
    speed_m_s: Range
    gust_sigma_m_s: Range = Range(0.0, 0.0)

    def __post_init__(self) -> None:
        _non_negative("speed_m_s", self.speed_m_s)
        _non_negative("gust_sigma_m_s", self.gust_sigma_m_s)


@dataclass(frozen=True)
class Enclosure:
    """A ring of `members` animals (one species, drawn from `species`) at
    `ring_radius_m` around one survey waypoint (not home); after
    `leave_after_s`, `gap_members` adjacent ones walk `leave_m` straight out
    (at the family's walk speed): a gap opens. The others stay put."""
    ring_radius_m: Range
    members: IntRange
    gap_members: IntRange
    leave_after_s: Range
    leave_m: Range

    def __post_init__(self) -> None:
        for name in ("ring_radius_m", "leave_m"):
            _positive(name, getattr(self, name))
        _non_negative("leave_after_s", self.leave_after_s)
        if self.gap_members.max >= self.members.min:
            raise InvalidInput("gap_members.max", self.gap_members.max,
                               f"must be below members.min ({self.members.min}): a ring keeps some members")


@dataclass(frozen=True)
class Corridors:
    """Also require a keep-out-free path between consecutive mission points
    (companion.sweep.corridors), checked every `step_s` on a `cell_m` grid;
    before `may_close_until_s` a pair may be cut off (an enclosed waypoint)."""
    step_s: float = 10.0
    cell_m: float = 10.0
    may_close_until_s: float = 0.0

    def __post_init__(self) -> None:
        for name in ("step_s", "cell_m"):
            if not getattr(self, name) > 0:
                raise InvalidInput(name, getattr(self, name), "must be > 0")
        if self.may_close_until_s < 0:
            raise InvalidInput("may_close_until_s", self.may_close_until_s, "must be >= 0")


@dataclass(frozen=True)
class Family:
    name: str
    origin: Origin
    time_limit_s: float
    survey: Survey
    species: Mapping[str, float]
    herds: Herds
    motion: Mapping[str, float]
    speeds: Speeds
    placement: Placement
    detector: DetectorRanges
    wind: WindRanges
    flavor: Literal["px4", "ardupilot", "both"] = "both"
    description: str = ""
    clearance_margin_m: float = 20.0
    survey_box_half_m: float = 950.0     # waypoints within this of home, north and east (the default geofence is +-1000 m)
    max_redraws: int = 200
    enclosure: Enclosure | None = None
    corridors: Corridors | None = None
    grid_cell_m: float | None = None     # planner.cell_m for this family's flights (None: the config's)
    file: str = field(default="<family>", compare=False)

    def __post_init__(self) -> None:
        if not self.time_limit_s > 0:
            raise InvalidInput("time_limit_s", self.time_limit_s, "must be > 0")
        if self.clearance_margin_m < 0:
            raise InvalidInput("clearance_margin_m", self.clearance_margin_m, "must be >= 0")
        if not self.survey_box_half_m > 0:
            raise InvalidInput("survey_box_half_m", self.survey_box_half_m, "must be > 0")
        if self.max_redraws < 0:
            raise InvalidInput("max_redraws", self.max_redraws, "must be >= 0")
        if self.grid_cell_m is not None and not (math.isfinite(self.grid_cell_m) and self.grid_cell_m > 0):
            raise InvalidInput("grid_cell_m", self.grid_cell_m, "must be a finite number of metres > 0")
        if self.corridors is not None and not self.corridors.may_close_until_s < self.time_limit_s:
            raise InvalidInput("corridors.may_close_until_s", self.corridors.may_close_until_s,
                               f"must be below time_limit_s ({self.time_limit_s:g})")
        _check_weights("species", self.species)
        _check_weights("motion", self.motion)
        for model in self.motion:
            if model not in MOTION_MODELS:
                raise InvalidInput(f"motion.{model}", model, f"unknown motion model (one of {MOTION_MODELS})")


def _check_weights(name: str, weights: Mapping[str, float]) -> None:
    for key, w in weights.items():
        if w < 0:
            raise InvalidInput(f"{name}.{key}", w, "a weight must be >= 0")
    if not sum(weights.values()) > 0:
        raise InvalidInput(name, dict(weights), "needs at least one positive weight")


def family_from_mapping(data: Any, file: str = "<family>", species_table: SpeciesTable | None = None,
                        default_name: str = "family") -> Family:
    """Validate a parsed family mapping; species names are checked against
    `species_table` (configs/species.yaml unless given)."""
    table = species_table if species_table is not None else load_species()
    top = MappingReader(data, file, "")
    values = dict(top.data)
    values.setdefault("name", default_name)
    values["file"] = file
    family = build_dataclass(Family, values, file)
    for name in family.species:
        if name not in table:
            raise ConfigError(file, f"species.{name}",
                              f"unknown species {name!r} (known: {', '.join(table.names())})")
        if len(name) > SPECIES_NAME_MAX_CHARS:
            raise ConfigError(file, f"species.{name}",
                              f"longer than ANIMAL_TRACK's {SPECIES_NAME_MAX_CHARS} characters; use an alias")
    return family


def load_family(path: str | Path, species_table: SpeciesTable | None = None) -> Family:
    """Read and validate a family file."""
    path = Path(path)
    return family_from_mapping(load_yaml(path), file=str(path), species_table=species_table,
                               default_name=path.stem)
