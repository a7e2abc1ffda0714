"""What a scenario says about its animals: frozen, validated specs.

An AnimalSpec is one animal: where it starts and how it moves (`Static`,
`WaypointWalk`, `RandomWalk` inside `Bounds`, or membership of a `Herd` whose
centre follows one of those), plus an optional `Flee` response to the drone.
companion.animals.schema builds these from a scenario file;
companion.animals.field.AnimalField moves them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from companion.core.errors import InvalidInput


def check_finite(name: str, value: float, minimum: float | None = None, positive: bool = False) -> float:
    """`value` as a float, or InvalidInput naming `name` (NaN, inf, bool, out of range)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InvalidInput(name, value, "must be a finite number")
    if positive and value <= 0:
        raise InvalidInput(name, value, "must be > 0")
    if minimum is not None and value < minimum:
        raise InvalidInput(name, value, f"must be >= {minimum:g}")
    return float(value)


@dataclass(frozen=True)
class Static:
    """The animal (or group centre) stays where it starts."""


@dataclass(frozen=True)
class WaypointWalk:
    """Walk at `speed_m_s` to each (north_m, east_m) in turn, starting at
    `start_time_s`; at the end stop, or with `loop` start again at the first
    waypoint (list the start point last to walk a closed circuit)."""
    waypoints: tuple[tuple[float, float], ...]
    speed_m_s: float
    loop: bool = False
    start_time_s: float = 0.0

    def __post_init__(self) -> None:
        if not self.waypoints:
            raise InvalidInput("waypoints", self.waypoints, "needs at least one waypoint")
        points = tuple((check_finite("waypoints", float(n)), check_finite("waypoints", float(e)))
                       for n, e in self.waypoints)
        object.__setattr__(self, "waypoints", points)
        check_finite("speed_m_s", self.speed_m_s, minimum=0.0)
        check_finite("start_time_s", self.start_time_s, minimum=0.0)


@dataclass(frozen=True)
class Bounds:
    """A north/east box (metres) a random walk never leaves."""
    north_min_m: float
    north_max_m: float
    east_min_m: float
    east_max_m: float

    def __post_init__(self) -> None:
        for name in ("north_min_m", "north_max_m", "east_min_m", "east_max_m"):
            check_finite(name, getattr(self, name))
        if self.north_max_m <= self.north_min_m:
            raise InvalidInput("north_max_m", self.north_max_m, "must be > north_min_m")
        if self.east_max_m <= self.east_min_m:
            raise InvalidInput("east_max_m", self.east_max_m, "must be > east_min_m")

    def contains(self, north_m: float, east_m: float, slack_m: float = 1e-6) -> bool:
        return (self.north_min_m - slack_m <= north_m <= self.north_max_m + slack_m
                and self.east_min_m - slack_m <= east_m <= self.east_max_m + slack_m)


@dataclass(frozen=True)
class RandomWalk:
    """Seeded random walk: constant speed, the heading turns by at most
    `turn_rate_deg_s` per second, a new heading every `segment_s`; never leaves
    `bounds` (at a wall it turns back toward the middle of the box)."""
    speed_m_s: float
    bounds: Bounds
    turn_rate_deg_s: float = 30.0
    segment_s: float = 2.0

    def __post_init__(self) -> None:
        check_finite("speed_m_s", self.speed_m_s, minimum=0.0)
        check_finite("turn_rate_deg_s", self.turn_rate_deg_s, minimum=0.0)
        check_finite("segment_s", self.segment_s, positive=True)


CentreMotion = Static | WaypointWalk | RandomWalk


@dataclass(frozen=True)
class Herd:
    """Membership of a herd: the herd's centre starts at (centre_north_m,
    centre_east_m) and follows `centre_motion`; this member sits at the fixed
    offset plus a jitter that wanders inside a disc of `jitter_m`, re-aimed every
    `jitter_period_s`. Every member of one herd carries the same herd fields."""
    herd_id: str
    centre_north_m: float
    centre_east_m: float
    centre_motion: CentreMotion
    offset_north_m: float
    offset_east_m: float
    jitter_m: float = 1.0
    jitter_period_s: float = 5.0

    def __post_init__(self) -> None:
        for name in ("centre_north_m", "centre_east_m", "offset_north_m", "offset_east_m"):
            check_finite(name, getattr(self, name))
        check_finite("jitter_m", self.jitter_m, minimum=0.0)
        check_finite("jitter_period_s", self.jitter_period_s, positive=True)

    def group_key(self) -> tuple:
        """What every member of one herd must share."""
        return (self.centre_north_m, self.centre_east_m, self.centre_motion,
                self.jitter_m, self.jitter_period_s)


Motion = Static | WaypointWalk | RandomWalk | Herd


@dataclass(frozen=True)
class Flee:
    """Flight response: inside `radius_m` horizontally and below `min_altitude_m`
    above the animal (None: at any height), run directly away from the drone at
    `speed_m_s` for `duration_s`, then resume. animals_from_mapping fills the
    trigger from the species table (its alert radius and minimum altitude)."""
    speed_m_s: float
    duration_s: float
    radius_m: float
    min_altitude_m: float | None = None

    def __post_init__(self) -> None:
        check_finite("speed_m_s", self.speed_m_s, minimum=0.0)
        check_finite("duration_s", self.duration_s, positive=True)
        check_finite("radius_m", self.radius_m, minimum=0.0)
        if self.min_altitude_m is not None:
            check_finite("min_altitude_m", self.min_altitude_m, minimum=0.0)


@dataclass(frozen=True)
class AnimalSpec:
    """One animal of a scenario: where it starts (ground at `down_m`) and how it moves."""
    id: str
    species: str
    north_m: float
    east_m: float
    down_m: float = 0.0
    motion: Motion = field(default_factory=Static)
    flee: Flee | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.id, str) or not self.id.strip():
            raise InvalidInput("id", self.id, "must be a non-empty string")
        if not isinstance(self.species, str) or not self.species.strip():
            raise InvalidInput("species", self.species, "must be a non-empty string")
        for name in ("north_m", "east_m", "down_m"):
            object.__setattr__(self, name, check_finite(name, getattr(self, name)))
        if isinstance(self.motion, Herd):
            m = self.motion
            if (abs(m.centre_north_m + m.offset_north_m - self.north_m) > 1e-6
                    or abs(m.centre_east_m + m.offset_east_m - self.east_m) > 1e-6):
                raise InvalidInput("north_m/east_m", (self.north_m, self.east_m),
                                   "a herd member starts at the herd centre plus its offset")
        centre = self.motion.centre_motion if isinstance(self.motion, Herd) else self.motion
        if isinstance(centre, RandomWalk):
            start = ((self.motion.centre_north_m, self.motion.centre_east_m)
                     if isinstance(self.motion, Herd) else (self.north_m, self.east_m))
            if not centre.bounds.contains(*start):
                raise InvalidInput("bounds", centre.bounds, f"the start {start} is outside the bounds")

