"""Is a config's mission one that may fly? Checked before anything flies.

* `check_mission_bounds(config, file)`: with the geofence enabled, every
  local waypoint lies inside its box and every altitude (a waypoint's, else
  the take-off altitude) within [altitude_min_m, altitude_max_m]; geodetic
  waypoints get only the altitude check here (their NED position needs the
  EKF origin; the planner still blocks outside the box). companion.core.config's
  `config_from_mapping` runs it on every config file read.
* `check_mission_flyable(config, file)`: that, and at least one waypoint: a
  mission of 0 waypoints never flies (`companion run`, `companion demo`).

A problem is a ConfigError naming `file`, the key (mission.waypoints[3],
mission.takeoff_alt_m) and the value.
"""

from __future__ import annotations

from companion.core.config import CompanionConfig
from companion.core.errors import ConfigError


def check_mission_bounds(config: CompanionConfig, file: str) -> None:
    fence = config.guidance.geofence
    if not fence.enabled:
        return
    mission = config.mission
    altitudes = f"[{fence.altitude_min_m:g}, {fence.altitude_max_m:g}] m (guidance.geofence altitude_min_m .. altitude_max_m)"
    if not fence.altitude_min_m <= mission.takeoff_alt_m <= fence.altitude_max_m:
        raise ConfigError(file, "mission.takeoff_alt_m",
                          f"{mission.takeoff_alt_m:g} m is outside the geofence's altitudes {altitudes}")
    for k, wp in enumerate(mission.waypoints):
        key = f"mission.waypoints[{k}]"
        if wp.north_m is not None and wp.east_m is not None and not (
                fence.north_min_m <= wp.north_m <= fence.north_max_m
                and fence.east_min_m <= wp.east_m <= fence.east_max_m):
            raise ConfigError(file, key, f"north_m {wp.north_m:g}, east_m {wp.east_m:g} is outside the geofence "
                              f"(north {fence.north_min_m:g} .. {fence.north_max_m:g} m, "
                              f"east {fence.east_min_m:g} .. {fence.east_max_m:g} m: guidance.geofence)")
        altitude = wp.altitude_m if wp.altitude_m is not None else mission.takeoff_alt_m
        if not fence.altitude_min_m <= altitude <= fence.altitude_max_m:
            raise ConfigError(file, f"{key}.altitude_m", f"{altitude:g} m is outside the geofence's altitudes "
                              f"{altitudes}")


def check_mission_flyable(config: CompanionConfig, file: str) -> None:
    if not config.mission.waypoints:
        raise ConfigError(file, "mission.waypoints", "no mission waypoints: a mission of 0 waypoints never "
                          "flies; list at least one ({north_m, east_m} or {lat_deg, lon_deg})")
    check_mission_bounds(config, file)
