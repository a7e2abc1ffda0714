"""A mission may fly only when it has waypoints and every one of them (and
its altitude) is inside the geofence; the error names file, key and value."""

import pytest

from companion.core.config import CompanionConfig, GeofenceConfig, GuidanceConfig, MissionConfig, Waypoint
from companion.core.errors import ConfigError
from companion.core.mission_check import check_mission_bounds, check_mission_flyable

FENCE = GeofenceConfig(north_min_m=-100, north_max_m=100, east_min_m=-50, east_max_m=500,
                       altitude_min_m=10, altitude_max_m=60)


def config(*waypoints: Waypoint, takeoff_alt_m=40.0, fence=FENCE) -> CompanionConfig:
    return CompanionConfig(guidance=GuidanceConfig(geofence=fence),
                           mission=MissionConfig(takeoff_alt_m=takeoff_alt_m, waypoints=waypoints))


def test_waypoints_inside_the_fence_and_on_its_edges_pass():
    check_mission_flyable(config(Waypoint(north_m=0, east_m=0), Waypoint(north_m=100, east_m=500),
                                 Waypoint(north_m=-100, east_m=-50, altitude_m=60)), "c.yaml")


@pytest.mark.parametrize("waypoint, key, value", [
    (Waypoint(north_m=101, east_m=0), "mission.waypoints[1]", "north_m 101"),
    (Waypoint(north_m=-101, east_m=0), "mission.waypoints[1]", "north_m -101"),
    (Waypoint(north_m=0, east_m=501), "mission.waypoints[1]", "east_m 501"),
    (Waypoint(north_m=0, east_m=-51), "mission.waypoints[1]", "east_m -51"),
    (Waypoint(north_m=0, east_m=0, altitude_m=61), "mission.waypoints[1].altitude_m", "61 m"),
    (Waypoint(north_m=0, east_m=0, altitude_m=5), "mission.waypoints[1].altitude_m", "5 m"),
    (Waypoint(lat_deg=-19.0, lon_deg=23.0, altitude_m=80), "mission.waypoints[1].altitude_m", "80 m"),
])
def test_a_waypoint_outside_the_fence_is_named_by_key_and_value(waypoint, key, value):
    with pytest.raises(ConfigError) as err:
        check_mission_bounds(config(Waypoint(north_m=0, east_m=0), waypoint), "c.yaml")
    assert (err.value.file, err.value.key) == ("c.yaml", key) and value in err.value.why
    assert "geofence" in err.value.why


def test_a_take_off_altitude_outside_the_fence_is_named():
    with pytest.raises(ConfigError) as err:
        check_mission_bounds(config(Waypoint(north_m=0, east_m=0), takeoff_alt_m=90), "c.yaml")
    assert err.value.key == "mission.takeoff_alt_m" and "90 m" in err.value.why


def test_a_disabled_fence_bounds_nothing():
    check_mission_bounds(config(Waypoint(north_m=5000, east_m=0, altitude_m=500),
                                fence=GeofenceConfig(enabled=False)), "c.yaml")


def test_a_mission_of_no_waypoints_never_flies():
    check_mission_bounds(config(), "c.yaml")             # loads (replay and plan read its tables) ...
    with pytest.raises(ConfigError) as err:               # ... but is not flown
        check_mission_flyable(config(), "c.yaml")
    assert (err.value.file, err.value.key) == ("c.yaml", "mission.waypoints")
    assert "no mission waypoints" in err.value.why
