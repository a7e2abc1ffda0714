"""The SITL's JSON flight report, from ground truth.

The world feeds it every physics step (`sample`), the autopilot appends the
failsafes it triggered (`failsafe`), and the judge (sim.judge.Judge) supplies
disturbances, protocol events and closest approaches. `to_dict()` is plain
JSON-ready data; `write(path)` writes it.

Top-level keys (counts first, so the companion's demo report can merge them):
`disturbances` / `protocol_events` / `failsafes` (counts), `flight_time_s`,
`sim_time_s`, `animals` (per animal: minimum 3-D and horizontal distance vs
its alert radius, and where the animal was at its closest horizontal
approach), `events` (`disturbances`: when, where the drone entered and where
the animal was; `protocol`; `failsafes`: when, what, the mode taken, the
autopilot's STATUSTEXT and the drone's position, alt_m = -down_m),
`path` (distance flown, max altitude, bounding box, take-off time, landing
time: the last touchdown, only when the vehicle ended on the ground and
disarmed after flying, else None; decimated track).
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from sim.judge import Judge

REPORT_VERSION = 1


class ReportBuilder:
    """Accumulates the vehicle path and failsafes; builds the report with a judge.

    `track_interval_s` is the spacing of the decimated track; when it would
    exceed `max_track_points` the track is thinned to every other point and the
    interval doubled, so a long flight stays plottable and small."""

    def __init__(self, judge: Judge, scenario: str = "", flavor: str = "", seed: int | None = None,
                 track_interval_s: float = 1.0, max_track_points: int = 2000) -> None:
        self.judge = judge
        self.scenario, self.flavor, self.seed = scenario, flavor, seed
        self._interval_s = float(track_interval_s)
        self._max_points = max(int(max_track_points), 2)
        self._failsafes: list[dict[str, Any]] = []
        self._notes: list[dict[str, Any]] = []
        self._track: list[list[float]] = []
        self._next_track_s = -math.inf
        self._last: tuple[float, float, float, float] | None = None
        self._start_t_s: float | None = None
        self._distance_m = 0.0
        self._airborne_s = 0.0
        self._takeoff_t_s: float | None = None
        self._touchdown_t_s: float | None = None     # the last touchdown after flying
        self._was_airborne = False
        self._landed = False                          # on the ground and disarmed after flying
        self._max_alt_m = -math.inf
        self._box = [math.inf, -math.inf, math.inf, -math.inf]   # north min/max, east min/max

    def sample(self, t_s: float, drone_ned: Sequence[float], airborne: bool, armed: bool | None = None) -> None:
        """One physics step of the vehicle's true state (`airborne`: not on
        the ground; `armed`: the autopilot's, None when not known: then
        armed exactly while airborne). The flight has landed once the vehicle
        is on the ground and disarmed after having flown; a touchdown while
        still armed, or a take-off after it, is not a landing."""
        n, e, d = float(drone_ned[0]), float(drone_ned[1]), float(drone_ned[2])
        last = self._last
        if last is None:
            self._start_t_s = t_s
        else:
            if self._was_airborne:
                self._airborne_s += t_s - last[0]
            self._distance_m += math.sqrt((n - last[1]) ** 2 + (e - last[2]) ** 2 + (d - last[3]) ** 2)
        if airborne and not self._was_airborne and self._takeoff_t_s is None:
            self._takeoff_t_s = t_s
        if self._was_airborne and not airborne:
            self._touchdown_t_s = t_s
        if airborne:
            self._touchdown_t_s = None
        self._landed = (self._touchdown_t_s is not None and not airborne
                        and not (airborne if armed is None else armed))
        self._was_airborne = bool(airborne)
        self._last = (t_s, n, e, d)
        if -d > self._max_alt_m:
            self._max_alt_m = -d
        box = self._box
        if n < box[0]:
            box[0] = n
        if n > box[1]:
            box[1] = n
        if e < box[2]:
            box[2] = e
        if e > box[3]:
            box[3] = e
        if t_s >= self._next_track_s:
            self._track.append([round(t_s, 3), round(n, 2), round(e, 2), round(d, 2)])
            self._next_track_s = t_s + self._interval_s
            if len(self._track) > self._max_points:
                self._track = self._track[::2]
                self._interval_s *= 2

    def failsafe(self, t_s: float, what: str, mode: str | None = None, *, statustext: str = "",
                 drone_ned: Sequence[float] | None = None) -> None:
        """The autopilot triggered a failsafe (e.g. what="offboard control lost",
        mode="rtl"), saying `statustext`, with the drone at `drone_ned`."""
        where = None if drone_ned is None else {
            "north_m": round(float(drone_ned[0]), 2) + 0.0, "east_m": round(float(drone_ned[1]), 2) + 0.0,
            "alt_m": round(-float(drone_ned[2]), 2) + 0.0}   # + 0.0: no "-0.0"
        self._failsafes.append({"t_s": round(float(t_s), 3), "what": str(what), "mode": mode,
                                "statustext": str(statustext), "position": where})

    def note(self, t_s: float, text: str) -> None:
        """Anything else worth a line in the report (mode changes, STATUSTEXT)."""
        self._notes.append({"t_s": round(float(t_s), 3), "text": str(text)})

    @property
    def flight_time_s(self) -> float:
        return self._airborne_s

    def to_dict(self) -> dict[str, Any]:
        disturbances = self.judge.disturbances()
        protocol = self.judge.protocol_events()
        last = self._last
        path: dict[str, Any] = {
            "distance_flown_m": round(self._distance_m, 2),
            "max_altitude_m": _num(self._max_alt_m),
            "bounding_box": None if last is None else {
                "north_min_m": _num(self._box[0]), "north_max_m": _num(self._box[1]),
                "east_min_m": _num(self._box[2]), "east_max_m": _num(self._box[3])},
            "takeoff_t_s": self._takeoff_t_s,
            "landing_t_s": self._touchdown_t_s if self._landed else None,     # None: never landed
            "track_interval_s": self._interval_s,
            "track_columns": ["t_s", "north_m", "east_m", "down_m"],
            "track": list(self._track) + ([[round(last[0], 3), round(last[1], 2), round(last[2], 2),
                                            round(last[3], 2)]]
                                          if last is not None and self._track and self._track[-1][0] < round(last[0], 3)
                                          else []),
        }
        animals = []
        for c in self.judge.closest():
            animals.append({
                "id": c.animal_id, "species": c.species,
                "alert_radius_m": c.alert_radius_m, "min_altitude_m": c.min_altitude_m,
                "caution_radius_m": c.caution_radius_m, "sphere": c.sphere,
                "min_distance_m": _num(c.min_distance_m), "min_distance_t_s": c.min_distance_t_s,
                "min_horizontal_m": _num(c.min_horizontal_m), "min_horizontal_t_s": c.min_horizontal_t_s,
                "animal_at_min_horizontal_ned": c.animal_at_min_horizontal_ned,
                "margin_m": _num(c.min_distance_m - c.alert_radius_m),
                "disturbances": c.disturbances,
            })
        return {
            "report_version": REPORT_VERSION,
            "scenario": self.scenario,
            "flavor": self.flavor,
            "seed": self.seed,
            "sim_time_s": None if last is None or self._start_t_s is None else round(last[0] - self._start_t_s, 3),
            "flight_time_s": round(self._airborne_s, 3),
            "disturbances": len(disturbances),
            "protocol_events": len(protocol),
            "failsafes": len(self._failsafes),
            "animals": animals,
            "events": {
                "disturbances": [_clean(dataclasses.asdict(e)) for e in disturbances],
                "protocol": [_clean(dataclasses.asdict(e)) for e in protocol],
                "failsafes": list(self._failsafes),
                "notes": list(self._notes),
            },
            "path": path,
        }

    def write(self, path: str | Path) -> Path:
        """Write the report as JSON (strict: no NaN or Infinity)."""
        path = Path(path)
        path.write_text(json.dumps(self.to_dict(), indent=2, allow_nan=False) + "\n", encoding="utf-8")
        return path


def _num(value: float) -> float | None:
    """JSON has no infinity: an unknown/unbounded value is null."""
    return round(value, 3) if math.isfinite(value) else None


def _clean(d: dict[str, Any]) -> dict[str, Any]:
    return {k: (_num(v) if isinstance(v, float) else v) for k, v in d.items()}
