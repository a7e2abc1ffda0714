"""Keep-out zones of moving animals: who blocks how much, and where they sweep.

Two steps, both pure:

    zones = animal_zones(animals, species_table, flight_down_m=-40.0, group_link_m=30.0)
    discs = sweep(zones, SweepParams(...), now, vehicle_ne=(n, e))

`animal_zones` resolves each predicted animal (companion.core.tracks) to its
species row and applies the approach protocol's per-animal rules
(research/wildlife-approach.md §6(b)):

* the horizontal keep-out at the flight height: `Species.blocks_at(height
  above the animal)` says whether it applies at all (overflight above the
  species' minimum altitude only where the row allows it); a sphere (legal
  "any direction" floors) keeps sqrt(R² - h²) horizontally at height h;
  an ANIMAL_TRACK alert-radius override can only widen the species radius;
* groups (§6(b)7): animals within `group_link_m` of each other (transitively:
  a herd is one group) share the most sensitive member's keep-out, caution
  ring, speed cap and descent rule.

`sweep` turns every blocking zone into discs (metres) covering the region
the animal can reach over the horizon while the drone could be near it:

* the animal moves at constant velocity from `now` to `now + horizon_s`
  or, when it is really walking and `max_horizon_s` allows, for as long as
  the drone would need to cross its caution ring at the approach speed
  (`sweep_horizon_s`): a drone that tries to pass in front of a walking herd
  at 2 m/s is near it for minutes, and must not be led into a race along
  the herd's front;
  discs sit along that track at a spacing of at most half the radius, and
  each is padded so that the discs' union covers the exact swept capsule;
* radius = keep-out + sigma_scale × sigma(t) + stopping distance + margin,
  with sigma growing over `horizon_s` (companion.core.tracks) and no further
  (the long sweep is about where the animal goes; replanning at 10 Hz keeps
  the uncertainty fresh);
* a meandering animal (companion.core.roaming: its history shows it walked
  to and fro) is swept over `horizon_s` only, plus one disc over the area it
  roamed in, grown by the radius below: bounded by what its track supports,
  not a line along whichever way it faced;
* a disc at time t is dropped when the drone, from `vehicle_ne`, cannot
  reach it before the animal has moved on — at `drone_speed_m_s` up to the
  animal's caution ring and at most its max approach speed inside it (the
  guidance's own limits): cells only reachable later are covered by the
  later discs. The current position's disc is always kept.

`approaching` says whether an animal whose zone the drone is inside is
coming at it (companion.core.safety's animal_approaching): the drone is
inside its keep-out as it is now (keep-out + sigmas + margin), or the animal
walks toward the drone. A drone merely inside the planner's buffers around
an animal that keeps its distance (the uncertainty grown over the horizon,
the stopping distance) is not being approached.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from companion.core.errors import InvalidInput
from companion.core.roaming import Roam
from companion.core.species import Species, SpeciesTable
from companion.core.state import NedState
from companion.core.tracks import PredictedAnimal

MAX_SWEEP_INTERVALS = 64
# An animal is walking (for the long sweep) only above this speed and above
# MOVING_SIGMAS of its velocity uncertainty: a standing animal's velocity noise
# must not sweep a long band in a random direction.
MIN_MOVING_SPEED_M_S = 0.2
MOVING_SIGMAS = 2.0


@dataclass(frozen=True, kw_only=True)
class AnimalZone(NedState):
    """One animal's keep-out as the planner and guidance see it.

    Position and sigma are at `time_s`; `at(t)` extrapolates. The protocol
    numbers (keepout_m, caution_m, max_approach_speed_m_s, forbid_descent) are
    the group's most sensitive member's. `keepout_m` is the bare horizontal
    keep-out at the flight height (0 when `blocks` is False)."""
    key: tuple[int, int]
    species: str
    group: int
    sigma_m: float
    sigma_growth_m_s: float
    blocks: bool
    keepout_m: float
    caution_m: float
    max_approach_speed_m_s: float
    forbid_descent: bool
    velocity_sigma_m_s: float = 0.0
    roam: Roam | None = None        # meandering (core.roaming): swept over horizon_s only, plus its roamed area

    @property
    def track_id(self) -> int:
        return self.key[1]

    def position_at(self, t: float) -> tuple[float, float]:
        dt = t - self.time_s
        return self.north_m + self.v_north_m_s * dt, self.east_m + self.v_east_m_s * dt

    def sigma_at(self, t: float) -> float:
        return self.sigma_m + self.sigma_growth_m_s * abs(t - self.time_s)

    def distance_m(self, north_m: float, east_m: float, t: float) -> float:
        """Horizontal distance from a point to the animal's predicted position at t."""
        n, e = self.position_at(t)
        return math.hypot(north_m - n, east_m - e)


@dataclass(frozen=True)
class SweepParams:
    horizon_s: float = 20.0
    sigma_scale: float = 2.0
    margin_m: float = 5.0
    stopping_m: float = 0.0          # v_cruise² / (2 a_max), computed by the planner
    drone_speed_m_s: float = 5.0     # to drop discs the drone cannot reach in time
    max_horizon_s: float = 0.0       # walking animals: swept while the drone could be near them, up to this

    def __post_init__(self) -> None:
        for name in ("horizon_s", "sigma_scale", "margin_m", "stopping_m", "max_horizon_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise InvalidInput(name, value, "must be a finite number >= 0")
        if not (math.isfinite(self.drone_speed_m_s) and self.drone_speed_m_s > 0):
            raise InvalidInput("drone_speed_m_s", self.drone_speed_m_s, "must be > 0")

    def radius_m(self, zone: AnimalZone, t: float) -> float:
        """The hard radius the planner keeps from the animal's position at t."""
        return zone.keepout_m + self.sigma_scale * zone.sigma_at(t) + self.stopping_m + self.margin_m


@dataclass(frozen=True)
class Disc:
    north_m: float
    east_m: float
    radius_m: float
    time_s: float
    key: tuple[int, int]
    until_s: float = math.inf        # the animal has left the disc by then (inf: it may stay; core.passing)
    grown_m: float = 0.0             # of radius_m, the uncertainty grown since now (sigma_scale × Δsigma)


def horizontal_keepout_m(species: Species, height_above_m: float, override_m: float | None = None) -> float:
    """The horizontal keep-out radius of one animal for a drone at this height
    above it; 0 when the species allows overflight at this height."""
    if not species.blocks_at(height_above_m):
        return 0.0
    radius = species.alert_radius_m
    if override_m is not None and override_m > radius:
        radius = override_m
    if species.sphere:
        radius = math.sqrt(max(radius * radius - height_above_m * height_above_m, 0.0))
    return radius


def groups_of(points_ne: np.ndarray, link_m: float) -> np.ndarray:
    """Group labels 0..G-1 for N×2 points: single linkage at `link_m`
    (a chain of animals each within link_m of the next is one group)."""
    n = len(points_ne)
    labels = np.arange(n)
    if n < 2 or link_m <= 0:
        return labels
    d2 = ((points_ne[:, None, :] - points_ne[None, :, :]) ** 2).sum(axis=2)
    close = d2 <= link_m * link_m
    # Label propagation to the smallest index in each connected component.
    while True:
        new = np.where(close, labels[None, :], n).min(axis=1)
        if np.array_equal(new, labels):
            break
        labels = new
    # Dense numbers in the order of the lowest indices (each its own label): np.unique's inverse.
    dense: np.ndarray = (np.cumsum(labels == np.arange(n)) - 1)[labels]
    return dense


def animal_zones(animals: Sequence[PredictedAnimal], species: SpeciesTable, *, flight_down_m: float,
                 group_link_m: float = 30.0) -> tuple[AnimalZone, ...]:
    """Resolve predicted animals to keep-out zones at the flight height
    (`flight_down_m`, NED down of the drone); see the module docstring."""
    if not math.isfinite(flight_down_m):
        raise InvalidInput("flight_down_m", flight_down_m, "must be finite")
    if not animals:
        return ()
    rows = [species.get(a.species, a.confidence) for a in animals]
    keepouts = [horizontal_keepout_m(row, a.down_m - flight_down_m, a.alert_radius_override_m)
                for row, a in zip(rows, animals)]
    labels = groups_of(np.array([[a.north_m, a.east_m] for a in animals], dtype=float), group_link_m).tolist()
    # The group's most sensitive member sets its numbers: (keep-out, caution, speed cap, no descent).
    group: dict[int, tuple[float, float, float, bool]] = {}
    for label, row, keepout in zip(labels, rows, keepouts):
        k, c, v, f = group.get(label, (0.0, 0.0, math.inf, False))
        assert row.caution_radius_m is not None     # Species.__post_init__ fills in the default
        group[label] = (max(k, keepout), max(c, row.caution_radius_m),
                        min(v, row.max_approach_speed_m_s), f or row.forbid_descent)
    zones = []
    for a, row, label in zip(animals, rows, labels):
        keepout, caution, speed, no_descent = group[label]
        zones.append(AnimalZone(
            a.time_s, a.north_m, a.east_m, a.down_m, a.v_north_m_s, a.v_east_m_s,
            key=a.key, species=row.name, group=label,
            sigma_m=a.sigma_m, sigma_growth_m_s=a.sigma_growth_m_s,
            blocks=keepout > 0, keepout_m=keepout, caution_m=caution,
            max_approach_speed_m_s=speed, forbid_descent=no_descent,
            velocity_sigma_m_s=a.velocity_sigma_m_s, roam=a.roam))
    return tuple(zones)


def sweep(zones: Sequence[AnimalZone], params: SweepParams, now: float,
          vehicle_ne: tuple[float, float] | None = None) -> tuple[Disc, ...]:
    """Discs (metres) whose union covers every blocking zone's swept keep-out
    from `now` to `now + horizon_s`; see the module docstring."""
    discs: list[Disc] = []
    for zone in zones:
        if zone.blocks:
            discs.extend(_zone_discs(zone, params, now, vehicle_ne))
    return tuple(discs)


def sweep_horizon_s(zone: AnimalZone, p: SweepParams) -> float:
    """How far ahead a zone is swept: `horizon_s`, or for an animal that is
    really walking (faster than MOVING_SIGMAS × its velocity sigma) as long
    as the drone needs to cross its caution ring at the approach speed —
    the drone is near it all that time (research §6(b)3: no interception) —
    capped at `max_horizon_s`."""
    speed = math.hypot(zone.v_north_m_s, zone.v_east_m_s)
    if p.max_horizon_s <= p.horizon_s or zone.roam is not None or not _faster_than_noise(zone, speed):
        return p.horizon_s
    return _near_s(zone, p)


def _near_s(zone: AnimalZone, p: SweepParams) -> float:
    """How long the drone could be near a zone: crossing its caution ring at
    the approach speed, within [horizon_s, max_horizon_s]."""
    crossing_s = 2.0 * zone.caution_m / min(zone.max_approach_speed_m_s, p.drone_speed_m_s)
    return min(max(p.horizon_s, crossing_s), max(p.max_horizon_s, p.horizon_s))


def approaching(zone: AnimalZone, north_m: float, east_m: float, now: float, p: SweepParams) -> bool:
    """Is this animal coming at a drone at (north_m, east_m)? Inside its
    keep-out as it is now, or walking toward the drone (module docstring)."""
    an, ae = zone.position_at(now)
    dn, de = north_m - an, east_m - ae
    d = math.hypot(dn, de)
    if d <= 1e-9 or d < zone.keepout_m + p.sigma_scale * zone.sigma_at(now) + p.margin_m:
        return True
    closing = (zone.v_north_m_s * dn + zone.v_east_m_s * de) / d
    return _faster_than_noise(zone, closing)


def _faster_than_noise(zone: AnimalZone, speed_m_s: float) -> bool:
    """Really moving at this speed: above MIN_MOVING_SPEED_M_S and MOVING_SIGMAS
    velocity sigmas (a standing animal's velocity noise is no walk)."""
    return speed_m_s > max(MIN_MOVING_SPEED_M_S, MOVING_SIGMAS * zone.velocity_sigma_m_s)


def _zone_discs(zone: AnimalZone, p: SweepParams, now: float,
                vehicle_ne: tuple[float, float] | None) -> list[Disc]:
    swept = _swept_discs(zone, p, now, vehicle_ne)
    speed = math.hypot(zone.v_north_m_s, zone.v_east_m_s)
    if zone.roam is not None and _faster_than_noise(zone, speed):
        # What its history supports, over as long as a walker would be swept (a standing
        # animal's jitter is no roaming: its one disc already covers it).
        roam = zone.roam
        reach = roam.reach_m(_near_s(zone, p), speed)
        swept.append(Disc(roam.north_m, roam.east_m, reach + p.radius_m(zone, now), now, zone.key))
    return swept


def _swept_discs(zone: AnimalZone, p: SweepParams, now: float,
                 vehicle_ne: tuple[float, float] | None) -> list[Disc]:
    horizon = sweep_horizon_s(zone, p)
    end = now + horizon
    sigma_end = now + p.horizon_s      # uncertainty grows over horizon_s only: we replan long before
    length = math.hypot(zone.v_north_m_s, zone.v_east_m_s) * horizon
    r_min = p.radius_m(zone, now)
    spacing_max = max(0.5 * r_min, 1.0)
    intervals = min(MAX_SWEEP_INTERVALS, math.ceil(length / spacing_max - 1e-9)) if length > 0 else 0
    if intervals == 0:
        n, e = zone.position_at(now)
        return [Disc(n, e, p.radius_m(zone, sigma_end), now, zone.key,
                     grown_m=p.sigma_scale * (zone.sigma_at(sigma_end) - zone.sigma_at(now)))]
    dt = horizon / intervals
    spacing = length / intervals
    out = []
    for k in range(intervals + 1):
        t = now + k * dt
        # Covers the animal's times [t - dt/2, t + dt/2] (all of the end for the last).
        sigma_t = min(end if k == intervals else t + dt / 2, sigma_end)
        radius = p.radius_m(zone, sigma_t)
        radius = math.sqrt(radius * radius + spacing * spacing / 4)   # cover the capsule between samples
        n, e = zone.position_at(t)
        if k > 0 and vehicle_ne is not None:
            gap = math.hypot(n - vehicle_ne[0], e - vehicle_ne[1]) - radius
            if _earliest_arrival_s(gap, radius, zone, p.drone_speed_m_s) > t + dt / 2 - now:
                continue
        out.append(Disc(n, e, radius, t, zone.key, math.inf if k == intervals else t + dt / 2,
                        p.sigma_scale * (zone.sigma_at(sigma_t) - zone.sigma_at(now))))
    return out


def _earliest_arrival_s(gap_m: float, radius_m: float, zone: AnimalZone, drone_speed_m_s: float) -> float:
    """A lower bound on when the drone can reach a disc `gap_m` away: at
    cruise speed to the zone's caution ring, then at most the species'
    approach speed inside it (guidance never flies faster there)."""
    if gap_m <= 0:
        return 0.0
    inside = min(gap_m, max(zone.caution_m - radius_m, 0.0))
    ring_speed = min(zone.max_approach_speed_m_s, drone_speed_m_s)
    return (gap_m - inside) / drone_speed_m_s + inside / ring_speed
