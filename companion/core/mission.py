"""Mission progress: survey waypoints in local NED, which one is next, and
when it counts as reached. Pure; the node owns one per flight."""

from __future__ import annotations

import math
from dataclasses import dataclass

from companion.core.config import MissionConfig
from companion.core.errors import InvalidInput
from companion.core.frames import GeoOrigin


@dataclass(frozen=True)
class Goal:
    north_m: float
    east_m: float
    down_m: float
    label: str

    def horizontal_distance_m(self, north_m: float, east_m: float) -> float:
        return math.hypot(self.north_m - north_m, self.east_m - east_m)


def resolve_goals(mission: MissionConfig, origin: GeoOrigin | None,
                  home_ned: tuple[float, float, float] | None = None) -> tuple[Goal, ...]:
    """The mission's waypoints as local NED goals at their altitude (metres
    above the EKF origin; default the take-off altitude). Geodetic waypoints
    need the origin (GPS_GLOBAL_ORIGIN or HOME); `rtl` appends the launch
    point, because we fly home ourselves around the animals instead of
    trusting the autopilot's straight-line return."""
    goals = []
    for i, wp in enumerate(mission.waypoints):
        altitude = wp.altitude_m if wp.altitude_m is not None else mission.takeoff_alt_m
        # Waypoint.__post_init__ made sure exactly one pair, north/east or lat/lon, is set.
        if wp.north_m is not None and wp.east_m is not None:
            north, east = wp.north_m, wp.east_m
        else:
            if origin is None:
                raise InvalidInput(f"mission.waypoints[{i}]", (wp.lat_deg, wp.lon_deg),
                                   "a lat/lon waypoint needs the EKF origin, which is not known yet")
            assert wp.lat_deg is not None and wp.lon_deg is not None
            north, east, _ = origin.to_ned(wp.lat_deg, wp.lon_deg)
        goals.append(Goal(float(north), float(east), -float(altitude), f"waypoint {i + 1}"))
    if mission.final_action == "rtl" and home_ned is not None:
        goals.append(Goal(home_ned[0], home_ned[1], -mission.takeoff_alt_m, "home"))
    return tuple(goals)


class MissionProgress:
    """Which goal is next. A goal is reached within `acceptance_radius_m`
    horizontally and `vertical_tolerance_m` vertically."""

    def __init__(self, goals: tuple[Goal, ...], acceptance_radius_m: float,
                 vertical_tolerance_m: float = 2.0) -> None:
        self.goals = goals
        self.acceptance_radius_m = acceptance_radius_m
        self.vertical_tolerance_m = vertical_tolerance_m
        self.index = 0

    @property
    def current(self) -> Goal | None:
        return self.goals[self.index] if self.index < len(self.goals) else None

    @property
    def done(self) -> bool:
        return self.index >= len(self.goals)

    def update(self, north_m: float, east_m: float, down_m: float) -> Goal | None:
        """Advance past the current goal if the vehicle is at it; returns the goal reached."""
        goal = self.current
        if goal is None:
            return None
        if (goal.horizontal_distance_m(north_m, east_m) <= self.acceptance_radius_m
                and abs(goal.down_m - down_m) <= self.vertical_tolerance_m):
            self.index += 1
            return goal
        return None
