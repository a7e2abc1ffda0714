"""The keep-outs as the autopilot's fence, and the rally points: pure geometry.

    zones = fence_zones(animals, species, static_zones, vehicle_ne, return_alt_m, config, group_link_m)
    items = fence_items(zones, origin)                     # MISSION_TYPE_FENCE items
    if zones_moved(uploaded, zones, config.move_threshold_m): upload again

* Each animal whose keep-out still holds at the return altitude
  (Species.blocks_at) becomes an exclusion circle of its keep-out radius +
  `fence_margin_m`; animals within `group_link_m` of each other share one
  circle (their union's bounding circle about the mean), so a herd costs one
  item. Species the return may overfly are left out (the return altitude
  clears them; a circle would stop the companion's own overflight).
* No circle is drawn nearer the vehicle than `vehicle_clearance_m`: it is
  shrunk, or left out when it would shrink away. A fence round the vehicle
  would be breached at once and the autopilot would take over (PX4 Hold,
  ArduPilot BRAKE): the companion, escaping an animal that came at it, would
  lose the vehicle to its own fence.
* Static zones of the config: circles as circles (no margin: they are drawn
  as meant), boxes as 4-vertex exclusion polygons; one the vehicle is in (or
  within the clearance of) is left out.
* MISSION_ITEM_INT positions: degE7 about the EKF origin, MAV_FRAME_GLOBAL_INT
  (both stacks take a global frame for fence items; z unused).
* Rally points: the mission's waypoints (and nothing else we could choose
  without knowing the ground) that lie beyond every animal's caution ring and
  the climb/descent stand-off by `rally_clearance_m`, outside every static zone,
  not at home (home is a candidate anyway), at most `max_rally_points`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from companion.core.config import StaticZone
from companion.core.frames import GeoOrigin
from companion.core.guard_config import AutopilotGuardConfig
from companion.core.protocol import (
    FRAME_GLOBAL_INT,
    FRAME_GLOBAL_RELATIVE_ALT_INT,
    MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION,
    MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION,
    MAV_CMD_NAV_RALLY_POINT,
    MissionItem,
)
from companion.core.species import SpeciesTable
from companion.core.tracks import PredictedAnimal

Point = tuple[float, float]
MIN_RADIUS_M = 1.0          # a circle shrunk below this by the vehicle clearance is left out
HOME_RALLY_M = 30.0         # a candidate this near home (or another rally point) adds nothing


@dataclass(frozen=True)
class FenceCircle:
    north_m: float
    east_m: float
    radius_m: float
    label: str = ""


@dataclass(frozen=True)
class FenceBox:
    vertices: tuple[Point, Point, Point, Point]
    label: str = ""


@dataclass(frozen=True)
class FenceZones:
    circles: tuple[FenceCircle, ...] = ()
    boxes: tuple[FenceBox, ...] = ()
    overflown: tuple[str, ...] = ()       # species left out: the return altitude clears them
    left_out_near_vehicle: int = 0

    @property
    def count(self) -> int:
        return len(self.circles) + len(self.boxes)


def fence_zones(animals: Sequence[PredictedAnimal], species: SpeciesTable, static_zones: Sequence[StaticZone],
                vehicle: Point, return_alt_m: float, home_down_m: float, config: AutopilotGuardConfig,
                group_link_m: float) -> FenceZones:
    """The exclusion zones to upload now (see the module docstring); `return_alt_m` is above home."""
    keep: list[tuple[PredictedAnimal, float]] = []
    overflown: set[str] = set()
    for a in animals:
        row = species.get(a.species, a.confidence)
        height_above = return_alt_m + a.down_m - home_down_m      # the return's height above the animal
        if not row.blocks_at(max(height_above, 0.0)):
            overflown.add(row.name)
            continue
        keep.append((a, (a.alert_radius_override_m or row.alert_radius_m) + config.fence_margin_m))
    circles, near = [], 0
    for group in _groups(keep, group_link_m):
        north = sum(a.north_m for a, _ in group) / len(group)
        east = sum(a.east_m for a, _ in group) / len(group)
        radius = max(math.hypot(a.north_m - north, a.east_m - east) + r for a, r in group)
        radius = min(radius, math.dist(vehicle, (north, east)) - config.vehicle_clearance_m)
        if radius < MIN_RADIUS_M:
            near += 1
            continue
        circles.append(FenceCircle(north, east, radius, ",".join(sorted({a.species for a, _ in group}))))
    circles.sort(key=lambda c: math.dist(vehicle, (c.north_m, c.east_m)))
    boxes = []
    for zone in static_zones:
        if _in_static(zone, vehicle, config.vehicle_clearance_m):
            near += 1                    # the vehicle is in it (or at its edge): a fence would take it over
        elif zone.is_box:
            assert zone.north_min_m is not None and zone.north_max_m is not None       # is_box: all four set
            assert zone.east_min_m is not None and zone.east_max_m is not None
            n0, n1, e0, e1 = zone.north_min_m, zone.north_max_m, zone.east_min_m, zone.east_max_m
            boxes.append(FenceBox(((n0, e0), (n0, e1), (n1, e1), (n1, e0)), zone.name))
        else:
            circles.insert(0, FenceCircle(zone.north_m, zone.east_m, zone.radius_m, zone.name))
    return FenceZones(tuple(circles[:config.max_fence_circles]), tuple(boxes), tuple(sorted(overflown)), near)


def zones_moved(before: FenceZones | None, after: FenceZones, threshold_m: float) -> bool:
    """Worth an upload: a zone came or went, or one moved or grew by more than `threshold_m`."""
    if before is None or len(before.circles) != len(after.circles) or before.boxes != after.boxes:
        return True
    left = list(before.circles)
    for c in after.circles:
        old = min(left, key=lambda o: math.hypot(o.north_m - c.north_m, o.east_m - c.east_m))
        left.remove(old)
        if math.hypot(old.north_m - c.north_m, old.east_m - c.east_m) > threshold_m or \
                abs(old.radius_m - c.radius_m) > threshold_m:
            return True
    return False


def fence_items(zones: FenceZones, origin: GeoOrigin) -> list[MissionItem]:
    items = [MissionItem(MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION, FRAME_GLOBAL_INT, param1=c.radius_m,
                         x=_e7(origin, c.north_m, c.east_m)[0], y=_e7(origin, c.north_m, c.east_m)[1])
             for c in zones.circles]
    for box in zones.boxes:
        for north, east in box.vertices:
            x, y = _e7(origin, north, east)
            items.append(MissionItem(MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION, FRAME_GLOBAL_INT,
                                     param1=float(len(box.vertices)), x=x, y=y))
    return items


def rally_points(candidates: Sequence[Point], animals: Sequence[PredictedAnimal], species: SpeciesTable,
                 static_zones: Sequence[StaticZone], home: Point, standoff_m: float,
                 config: AutopilotGuardConfig, limit: int) -> tuple[Point, ...]:
    """The candidates fit to land at now (see the module docstring), in their order."""
    chosen: list[Point] = []
    for p in candidates:
        if len(chosen) >= limit:
            break
        if math.dist(p, home) < HOME_RALLY_M or any(math.dist(p, q) < HOME_RALLY_M for q in chosen):
            continue
        if any(math.hypot(a.north_m - p[0], a.east_m - p[1])
               < max(_caution_m(species, a), standoff_m) + config.rally_clearance_m for a in animals):
            continue
        if any(_in_static(zone, p, config.rally_clearance_m) for zone in static_zones):
            continue
        chosen.append((round(p[0], 1), round(p[1], 1)))
    return tuple(chosen)


def rally_items(points: Sequence[Point], origin: GeoOrigin, altitude_m: float) -> list[MissionItem]:
    """MAV_CMD_NAV_RALLY_POINT items, altitude above home (MAV_FRAME_GLOBAL_RELATIVE_ALT_INT)."""
    return [MissionItem(MAV_CMD_NAV_RALLY_POINT, FRAME_GLOBAL_RELATIVE_ALT_INT, x=_e7(origin, n, e)[0],
                        y=_e7(origin, n, e)[1], z=float(altitude_m)) for n, e in points]


# ---- helpers -----------------------------------------------------------------
def _groups(keep: list[tuple[PredictedAnimal, float]], link_m: float) -> list[list[tuple[PredictedAnimal, float]]]:
    """Single-link clusters: animals within `link_m` of any member join the group."""
    groups: list[list[tuple[PredictedAnimal, float]]] = []
    for item in keep:
        a = item[0]
        near = [g for g in groups if any(math.hypot(a.north_m - b.north_m, a.east_m - b.east_m) <= link_m
                                         for b, _ in g)]
        merged = [item] + [x for g in near for x in g]
        groups = [g for g in groups if g not in near] + [merged]
    return groups


def _caution_m(species: SpeciesTable, a: PredictedAnimal) -> float:
    row = species.get(a.species, a.confidence)
    caution = row.caution_radius_m if row.caution_radius_m is not None else 2.0 * row.alert_radius_m
    return max(caution, a.alert_radius_override_m or 0.0)


def _in_static(zone: StaticZone, p: Point, margin_m: float) -> bool:
    if zone.is_box:
        assert zone.north_min_m is not None and zone.north_max_m is not None
        assert zone.east_min_m is not None and zone.east_max_m is not None
        return (zone.north_min_m - margin_m <= p[0] <= zone.north_max_m + margin_m
                and zone.east_min_m - margin_m <= p[1] <= zone.east_max_m + margin_m)
    return math.hypot(p[0] - zone.north_m, p[1] - zone.east_m) < zone.radius_m + margin_m


def _e7(origin: GeoOrigin, north: float, east: float) -> tuple[int, int]:
    lat, lon, _ = origin.to_geodetic(north, east, 0.0)
    return round(float(lat) * 1e7), round(float(lon) * 1e7)
