"""What the companion did during a flight, as its node saw it: for the demo's
progress line, report and map.

    monitor = FlightMonitor(species)
    ...after every tick: monitor.observe(node, now)
    monitor.progress_text(now)     # phase, waypoint k/N, closest approach so far
    monitor.companion_part()       # JSON-ready: latency, setpoint rate, safety events, events, map data

It only reads the node (phase, mission, tracks, plan, last setpoint, events:
what the companion and the autopilot said, when and where, as
companion.reports.incidents.event_record keeps them) and never changes it. Times in the output are seconds since the first
observation. Wall-clock planning times come from Plan.timings_ms, filled when
the shell gives the planner a clock (companion.runtime.daemon does, and so does
`companion demo --lockstep`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from companion.core.node import Node, Phase
from companion.core.safety import TABLE as SAFETY_TABLE
from companion.core.species import SpeciesTable
from companion.reports.incidents import event_record

CLOSEST_EVERY_S = 0.2        # closest-approach bookkeeping (0.2 s at 5 m/s: 1 m)


@dataclass
class _TrackView:
    species: str
    alert_radius_m: float
    points: list = field(default_factory=list)         # [t, north, east]
    min_horizontal_m: float = math.inf
    min_time_s: float | None = None
    at_closest_ne: tuple[float, float] | None = None
    last_sample_s: float = -math.inf


class FlightMonitor:
    def __init__(self, species: SpeciesTable, *, sample_s: float = 1.0, track_sample_s: float = 2.0,
                 path_every_s: float = 5.0, max_paths: int = 300, sim_epoch_s: float | None = None) -> None:
        """`sim_epoch_s`: the node's clock is the sim's plus this (lockstep),
        so events carry their exact sim time."""
        self.species = species
        self.sim_epoch_s = sim_epoch_s
        self.sample_s = sample_s
        self.track_sample_s = track_sample_s
        self.path_every_s = path_every_s
        self.max_paths = max_paths
        self.t0: float | None = None
        self.now_s = 0.0
        self.phase = "wait_autopilot"
        self.mission_complete = False
        self.vehicle: list[list[float]] = []
        self.tracks: dict[str, _TrackView] = {}
        self.plans: list[list[list[float]]] = []
        self.plan_ms: list[float] = []
        self.plans_seen = 0
        self.setpoints = 0
        self.mission_start_s: float | None = None
        self.mission_end_s: float | None = None
        self.safety_events: list[dict] = []
        self.events: list[dict] = []
        self.waypoints: list[list[float]] = []
        self.waypoint_index = 0
        self._next_vehicle_s = -math.inf
        self._next_closest_s = -math.inf
        self._next_path_s = -math.inf
        self._last_plan = None
        self._last_setpoint = None
        self._events_seen = 0
        self._counters: dict = {}
        self._rejections: dict = {}

    # ---- in --------------------------------------------------------------
    def observe(self, node: Node, now: float) -> None:
        if self.t0 is None:
            self.t0 = now
        t = now - self.t0
        self.now_s = t
        phase = node.phase
        self.phase = phase.value
        if node.mission is not None and node.mission.done:
            self.mission_complete = True      # every waypoint reached (then hold, or land)
        if phase is Phase.MISSION and self.mission_start_s is None:
            self.mission_start_s = t
        if phase is not Phase.MISSION and self.mission_start_s is not None and self.mission_end_s is None:
            self.mission_end_s = t
        if node.mission is not None:
            if not self.waypoints:
                self.waypoints = [[g.north_m, g.east_m, g.down_m] for g in node.mission.goals]
            self.waypoint_index = node.mission.index
        sp = node.last_setpoint
        if sp is not None and sp is not self._last_setpoint and phase is Phase.MISSION:
            self.setpoints += 1
        self._last_setpoint = sp
        self._observe_plan(node, t)
        self._observe_events(node)
        position = node.position
        if position is not None and t >= self._next_vehicle_s:
            self.vehicle.append([round(t, 2), round(position.north_m, 2), round(position.east_m, 2),
                                 round(position.down_m, 2)])
            self._next_vehicle_s = t + self.sample_s
        if t >= self._next_closest_s:
            self._observe_tracks(node, now, t)
            self._next_closest_s = t + CLOSEST_EVERY_S
        self._counters = dict(node.counters)
        self._rejections = dict(node.tracks.rejections)

    def _observe_plan(self, node: Node, t: float) -> None:
        plan = node.navigator.plan
        if plan is None or plan is self._last_plan:
            return
        self._last_plan = plan
        self.plans_seen += 1
        total = plan.timings_ms.get("total") if plan.timings_ms else None
        if total is not None:
            self.plan_ms.append(float(total))
        if t >= self._next_path_s and len(self.plans) < self.max_paths:
            self.plans.append([[round(float(n), 1), round(float(e), 1)] for n, e, _d in plan.waypoints_ned])
            self._next_path_s = t + self.path_every_s

    def _observe_events(self, node: Node) -> None:
        assert self.t0 is not None                  # set by observe() first
        for event in node.events[self._events_seen:]:
            item = event_record(event, self.t0, self.sim_epoch_s)
            self.events.append(item)
            # The navigator's announced decisions; the stops (STOP_COMMANDING) stay plain events.
            if event.reason is not None and SAFETY_TABLE[event.reason][0].sends_setpoints:
                self.safety_events.append(item)
        self._events_seen = len(node.events)

    def _observe_tracks(self, node: Node, now: float, t: float) -> None:
        position = node.position
        for animal in node.tracks.predict(now):
            key = f"{animal.key[0]}:{animal.key[1]}"
            view = self.tracks.get(key)
            if view is None:
                radius = animal.alert_radius_override_m or self.species.get(animal.species).alert_radius_m
                view = self.tracks[key] = _TrackView(animal.species, float(radius))
            if t - view.last_sample_s >= self.track_sample_s:
                view.points.append([round(t, 2), round(animal.north_m, 1), round(animal.east_m, 1)])
                view.last_sample_s = t
            if position is not None and node.phase is not Phase.WAIT_AUTOPILOT:
                d = math.hypot(position.north_m - animal.north_m, position.east_m - animal.east_m)
                if d < view.min_horizontal_m:
                    view.min_horizontal_m = d
                    view.min_time_s = round(t, 2)
                    view.at_closest_ne = (round(animal.north_m, 1), round(animal.east_m, 1))

    # ---- out -------------------------------------------------------------
    def closest(self) -> tuple[str, _TrackView] | None:
        """The track that came closest relative to its keep-out."""
        seen = [(k, v) for k, v in self.tracks.items() if math.isfinite(v.min_horizontal_m)]
        if not seen:
            return None
        return min(seen, key=lambda kv: kv[1].min_horizontal_m - kv[1].alert_radius_m)

    def setpoint_rate_hz(self) -> float | None:
        if self.mission_start_s is None:
            return None
        end = self.mission_end_s if self.mission_end_s is not None else self.now_s
        span = end - self.mission_start_s
        return self.setpoints / span if span > 1.0 else None

    def progress_text(self) -> str:
        parts = [f"t {self.now_s:6.1f} s", f"{self.phase:<14}"]
        if self.waypoints:
            shown = min(self.waypoint_index + 1, len(self.waypoints))
            parts.append(f"waypoint {shown}/{len(self.waypoints)}")
        best = self.closest()
        if best is not None:
            _key, v = best
            parts.append(f"closest {v.min_horizontal_m:5.0f} m vs keep-out {v.alert_radius_m:.0f} m ({v.species})")
        parts.append(f"tracks {len(self.tracks)}")
        if self.safety_events:
            parts.append(f"last safety: {self.safety_events[-1]['reason']}")
        return " | ".join(parts)

    def companion_part(self) -> dict:
        """The companion's half of the demo report (JSON-ready)."""
        return {
            "mission_complete": self.mission_complete,
            "phase": self.phase,
            "waypoints_reached": self.waypoint_index,
            "waypoints_total": len(self.waypoints),
            "plans": self.plans_seen,
            "planning_latency_ms": percentiles(self.plan_ms),
            "setpoints_in_mission": self.setpoints,
            "setpoint_rate_hz": _round(self.setpoint_rate_hz()),
            "safety_events": list(self.safety_events),
            "events": list(self.events),
            "counters": dict(self._counters),
            "track_rejections": dict(self._rejections),
            "tracks": [{"track": key, "species": v.species, "alert_radius_m": v.alert_radius_m,
                        "min_horizontal_m": _round(v.min_horizontal_m), "min_time_s": v.min_time_s}
                       for key, v in sorted(self.tracks.items())],
            "map": {
                "vehicle_columns": ["t_s", "north_m", "east_m", "down_m"],
                "vehicle": list(self.vehicle),
                "waypoints": list(self.waypoints),
                "tracks": {key: {"species": v.species, "alert_radius_m": v.alert_radius_m,
                                 "at_closest_ne": v.at_closest_ne, "points": v.points}
                           for key, v in sorted(self.tracks.items())},
                "plans": list(self.plans),
            },
        }


def percentiles(values: list[float]) -> dict:
    """p50 / p99 / max / count of `values` (nearest rank), None when empty."""
    if not values:
        return {"p50": None, "p99": None, "max": None, "count": 0}
    ordered = sorted(values)

    def rank(q: float) -> float:
        return ordered[min(len(ordered) - 1, max(0, math.ceil(q * len(ordered)) - 1))]
    return {"p50": round(rank(0.50), 3), "p99": round(rank(0.99), 3), "max": round(ordered[-1], 3),
            "count": len(ordered)}


def _round(value: float | None, digits: int = 2) -> float | None:
    return None if value is None or not math.isfinite(value) else round(value, digits)
