"""The planner: grid + predicted keep-outs + A* + smoothing -> a Plan.

    planner = Planner.from_config(config, species_table)      # or Planner(config.planner, ...)
    plan = planner.plan(vehicle_ned, goal_ned, table.predict(now), now=now)
    plan.waypoints_ned        # K×3 NED metres, first row = the vehicle
    plan.start_escaped        # the first leg leads out of a zone
    plan.animal_approaching   # ... of an animal that came close or walks at the drone
    plan.goal_substituted     # the goal is inside a zone: the plan ends at the nearest safe cell
    plan.goal_clipped         # the goal lies beyond the window: the plan ends at the window's edge

Failures are raised, typed (companion.core.errors): NoPath (no free route),
StartBlocked (no free cell reachable at all), InvalidInput (NaN, bad shapes).
companion.core.safety maps each to an action. One exception: when the start is
inside a zone (an animal came at the drone) and the goal is cut off, the
plan still escapes and ends at the way out (goal_substituted and
goal_unreachable): getting out comes first.

The grid
--------
A window around the vehicle and the goal (companion.core.window); when it
holds no path, the widest window max_window_cells allows (walls of keep-outs
can reach past the margin where the way round them lies). Cells not wholly
inside the geofence are blocked, as are the static zones (circles, boxes).

Keep-outs
---------
Every animal (companion.core.prediction) blocks the discs of its swept keep-out:
species keep-out at the flight height (the lower of the vehicle's and the
goal's altitude) + sigma_scale × sigma + stopping distance at cruise speed
(v² / (2 a), a = the smaller of max_decel_m_s2 and guidance's max_accel_m_s2)
+ margin, with the configured footprint.
A disc of radius R blocks n = ceil(R / cell + GEOMETRY_PAD_CELLS) cells: the
animal sits anywhere in its cell and the path's straight legs run anywhere in
free cells, so the pad makes the continuous path, not just the cell centres,
keep R. With `cost_band` on, a Nav2-style exponential cost decays over
`cost_band_m` beyond the hard radius, so paths keep extra distance when it is
cheap (companion.core.inflation.cost_band); smoothing then takes a straight leg
only where it costs no more than the cells it replaces (companion.core.smoothing).

Escapes (the start inside a zone): the way out is the cheapest under the
plan's cost plus the caution rings of the animals the drone is not escaping
from, counted on top, so it turns away from another walker's path rather than
toward it. When the goal is inside a zone too, or cut off, the plan ends at
the way out: the drone waits there, where the next plans start free.
`animal_approaching` says whether the escape is from an animal coming at the
drone (prediction.approaching), not merely from the planner's buffers around
one that keeps its distance.

`classic: true` is the paper's classic A* (n = 0): each animal blocks only the
cell it stands in now, nothing is predicted or inflated; `paper_n: n` is the
paper's improved A*, the cross of n cells about that cell (companion.core.own_cells).

Off as shipped: `pass_behind` (a walker's discs block only a route there before
it has left, core.passing), `keep_route` (keep a free route, core.route_keeping).

Search: companion.core.search's A*, octile mode with its guided heuristic
(optimal under the cost layer; tools/bench_replan.py: 45k cells expanded
where plain octile expands 280k; ties may go another way than plain octile).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import NamedTuple

import numpy as np

from companion.core import inflation
from companion.core.config import CompanionConfig, GeofenceConfig, PlannerConfig, StaticZone
from companion.core.errors import InvalidInput, NoPath
from companion.core.grid import GridSpec, block_box, block_outside_box
from companion.core.own_cells import block_own_cells, paper_radius_cells
from companion.core.passing import reached_too_soon, route_behind, split
from companion.core.prediction import AnimalZone, Disc, SweepParams, animal_zones, approaching, sweep
from companion.core.ring_cost import ring_time_cost
from companion.core.route_keeping import kept_route, obstacle_points
from companion.core.route_memo import LastRoute
from companion.core.search import Path, astar, escape
from companion.core.species import SpeciesTable
from companion.core.tracks import PredictedAnimal
from companion.core.window import clip_goal, window
from companion.core.zone_limits import ring_brake_gap_m

log = logging.getLogger(__name__)

# Two cell diagonals' worth, rounded up (see the module docstring).
GEOMETRY_PAD_CELLS = 2.2


@dataclass(frozen=True, eq=False)
class Plan:
    time_s: float
    waypoints_ned: np.ndarray                 # K×3 (north, east, down) metres; row 0 = the vehicle
    cells: np.ndarray                         # N×2 (row, col): the search's cell path (a kept route aside)
    grid: GridSpec
    blocked: np.ndarray                       # the hard blocked grid (read-only), for drawing
    start_escaped: bool
    goal_substituted: bool
    goal_clipped: bool
    goal_ned: tuple[float, float, float]      # where the plan ends
    requested_goal_ned: tuple[float, float, float]
    length_m: float
    expanded: int
    zones: tuple[AnimalZone, ...]
    discs: tuple[Disc, ...]
    timings_ms: Mapping[str, float] = field(default_factory=dict)   # only with a Planner clock
    goal_unreachable: bool = False            # escaping, and no route to the goal: goal_substituted too
    animal_approaching: bool = False          # start_escaped from an animal coming at the drone

    @property
    def reaches_goal(self) -> bool:
        """True when following the plan arrives at the requested goal."""
        return not (self.goal_substituted or self.goal_clipped)


class _Searched(NamedTuple):
    """One window's search (Planner._search)."""
    blocked: np.ndarray
    path: Path
    unreachable: bool                  # escaping, and the goal cut off
    clipped: bool                      # the goal lies beyond the window
    start: tuple[int, int]             # the vehicle's cell
    inside: set[tuple[int, int]]       # keys of the zones whose discs hold the vehicle
    cost: np.ndarray | None            # the search's cost layer
    inflate_s: float                   # building the grid took this long (with a clock)


class Planner:
    """Plans one path at a time; holds no state between plans but its config
    and a memo of its last search (companion.core.route_memo: the same grid,
    cost layers, start and goal give the same route, not searched again).

    `clock` (e.g. time.perf_counter, injected by the shell or a benchmark)
    only fills Plan.timings_ms; the plan itself never depends on it."""

    def __init__(self, config: PlannerConfig, species: SpeciesTable, *,
                 geofence: GeofenceConfig | None = None, cruise_speed_m_s: float = 5.0,
                 decel_m_s2: float | None = None, clock: Callable[[], float] | None = None,
                 ring_speed_fraction: float = 1.0) -> None:
        if not (math.isfinite(cruise_speed_m_s) and cruise_speed_m_s > 0):
            raise InvalidInput("cruise_speed_m_s", cruise_speed_m_s, "must be > 0")
        self.config = config
        self.species = species
        self.geofence = geofence if geofence is not None and geofence.enabled else None
        self.cruise_speed_m_s = cruise_speed_m_s
        self.ring_speed_fraction = ring_speed_fraction     # guidance flies rings at this x approach speed
        self.clock = clock
        self._last_route = LastRoute()
        stopping_m = cruise_speed_m_s ** 2 / (2.0 * (decel_m_s2 or config.max_decel_m_s2))
        self.sweep_params = SweepParams(
            horizon_s=config.horizon_s, sigma_scale=config.sigma_scale, margin_m=config.margin_m, stopping_m=stopping_m,
            drone_speed_m_s=cruise_speed_m_s, max_horizon_s=config.max_horizon_s)
        # A ring needs guidance's braking gap, not the keep-out's stopping distance (core.ring_cost).
        self._ring_change_m = ring_brake_gap_m(cruise_speed_m_s, decel_m_s2 or config.max_decel_m_s2) - stopping_m

    @classmethod
    def from_config(cls, config: CompanionConfig, species: SpeciesTable,
                    clock: Callable[[], float] | None = None) -> Planner:
        # The vehicle brakes no harder than guidance commands it to.
        decel = min(config.planner.max_decel_m_s2, config.guidance.max_accel_m_s2)
        return cls(config.planner, species, geofence=config.guidance.geofence,
                   cruise_speed_m_s=config.cruise_speed_m_s, decel_m_s2=decel, clock=clock,
                   ring_speed_fraction=config.guidance.approach_speed_fraction)

    # --- the plan --------------------------------------------------------------

    def plan(self, vehicle_ned: Sequence[float], goal_ned: Sequence[float],
             predicted_animals: Sequence[PredictedAnimal] = (),
             static_zones: Sequence[StaticZone] = (), now: float = 0.0, hysteresis: bool = False,
             keep: Plan | None = None) -> Plan:
        """A path from the vehicle to the goal around every keep-out; see the
        module docstring. `static_zones` add to the configured ones.
        `hysteresis` (the navigator keeps it on for a while after an escape):
        the grid keeps `escape_margin_m` more than the zones, but only the
        zones themselves make an escape — the drone settles that far out,
        and an edge wobbling by less does not flip it to escaping again.
        `keep`: the plan being flown, kept while free and about as quick (core.route_keeping)."""
        tick = self.clock
        t0 = tick() if tick else 0.0
        vehicle = _point("vehicle_ned", vehicle_ned)
        goal = _point("goal_ned", goal_ned)
        if not math.isfinite(now):
            raise InvalidInput("now", now, "must be finite")
        cfg = self.config

        flight_down = max(vehicle[2], goal[2])        # the lower altitude is the cautious one
        zones = animal_zones(predicted_animals, self.species, flight_down_m=flight_down,
                             group_link_m=cfg.group_link_m)
        paper_n = paper_radius_cells(cfg)
        discs = () if paper_n is not None else sweep(zones, self.sweep_params, now, vehicle[:2])
        margin = cfg.escape_margin_m if hysteresis else 0.0
        t1 = tick() if tick else 0.0

        statics, every = (*cfg.static_zones, *static_zones), discs
        grid = window(vehicle, goal, cfg, self.geofence)
        try:
            found, discs = self._search_behind(grid, vehicle, goal, statics, zones, discs, margin, now)
        except NoPath:
            # Walls that reach past the window's margin (a ring of animals round
            # the goal) may leave a way round it: look as wide as the window goes.
            wide = window(vehicle, goal, cfg, self.geofence, widest=True)
            if wide == grid:
                raise
            grid = wide
            found, discs = self._search_behind(grid, vehicle, goal, statics, zones, discs, margin, now)
        blocked, path, inside = found.blocked, found.path, found.inside
        t3 = tick() if tick else 0.0

        # With the hysteresis band the grid says too much: ask the zones themselves.
        start_escaped = path.start_escaped and (bool(inside) if margin > 0 else bool(blocked[found.start]))
        coming = start_escaped and any(approaching(z, vehicle[0], vehicle[1], now, self.sweep_params)
                                       for z in zones if z.key in inside)
        ne = self._route_ne(grid, vehicle, goal, found)
        if cfg.keep_route and keep is not None and keep.reaches_goal and keep.requested_goal_ned == goal and not (
                start_escaped or blocked[found.start] or path.goal_substituted or found.clipped):
            chosen = {id(d) for d in discs}
            unblocked = [d for d in every if id(d) not in chosen]
            kept = kept_route(keep.waypoints_ned[:, :2], vehicle[:2], grid, blocked, found.cost, ne, lambda route: not
                              reached_too_soon(route, unblocked, now=now, cruise_speed_m_s=self.cruise_speed_m_s,
                                               pad_m=GEOMETRY_PAD_CELLS * grid.cell_m + margin),
                              obstacle_points(discs, statics))
            ne = ne if kept is None else kept
        down = np.full((len(ne), 1), goal[2])
        down[0, 0] = vehicle[2]
        waypoints = np.hstack((ne, down))
        waypoints.flags.writeable = False
        blocked.flags.writeable = False
        t4 = tick() if tick else 0.0

        end = waypoints[-1]
        timings = {}
        if tick:
            inflate = found.inflate_s
            timings = {"predict": 1e3 * (t1 - t0), "inflate": 1e3 * inflate, "search": 1e3 * (t3 - t1 - inflate),
                       "smooth": 1e3 * (t4 - t3), "total": 1e3 * (t4 - t0)}
        if start_escaped or path.goal_substituted:
            log.debug("plan at t=%.2f: start_escaped=%s goal_substituted=%s", now,
                      start_escaped, path.goal_substituted)
        return Plan(
            time_s=now, waypoints_ned=waypoints, cells=path.cells, grid=grid, blocked=blocked,
            start_escaped=start_escaped, goal_substituted=path.goal_substituted,
            goal_clipped=found.clipped, goal_ned=(float(end[0]), float(end[1]), float(goal[2])),
            requested_goal_ned=goal, length_m=_polyline_length(ne), expanded=path.expanded,
            zones=zones, discs=discs, timings_ms=timings, goal_unreachable=found.unreachable,
            animal_approaching=coming)

    def _search_behind(self, grid: GridSpec, vehicle: tuple[float, float, float], goal: tuple[float, float, float],
                       statics: Sequence[StaticZone], zones: Sequence[AnimalZone], discs: tuple[Disc, ...],
                       margin: float, now: float) -> tuple[_Searched, tuple[Disc, ...]]:
        """_search, behind walkers where the route passes after them (core.passing); and the discs it blocked.
        Every disc's caution ring keeps its slow-flight cost: passing behind a herd is flown inside its ring."""
        rings = self._rings(grid, discs, zones)

        def search(chosen: tuple[Disc, ...]) -> _Searched:
            return self._search(grid, vehicle, goal, statics, zones, chosen, margin, now, (discs, rings))

        always, passable = split(discs) if self.config.pass_behind else (discs, ())
        if not passable:
            return search(discs), discs
        return route_behind(search, lambda found: self._route_ne(grid, vehicle, goal, found), always, passable,
                            now=now, cruise_speed_m_s=self.cruise_speed_m_s,
                            pad_m=GEOMETRY_PAD_CELLS * grid.cell_m + margin)

    def _route_ne(self, grid: GridSpec, vehicle: tuple[float, float, float], goal: tuple[float, float, float],
                  found: _Searched) -> np.ndarray:
        """The last route's corners (north, east) as flown: from the vehicle, to the goal unless substituted or clipped."""
        ne = grid.cells_to_world(self._last_route.corners())
        ne[0] = vehicle[:2]
        if not (found.path.goal_substituted or found.clipped):
            ne = np.vstack((ne[:-1], goal[:2])) if len(ne) > 1 else np.vstack((ne, goal[:2]))
        return ne

    def _search(self, grid: GridSpec, vehicle: tuple[float, float, float], goal: tuple[float, float, float],
                statics: Sequence[StaticZone], zones: Sequence[AnimalZone], discs: tuple[Disc, ...], margin: float,
                now: float, rings: tuple[tuple[Disc, ...], np.ndarray | None]) -> _Searched:
        """The grid, its route and what the plan needs of them, on one window:
        `discs` block, `rings` (every disc, and its ring cost layer) slow."""
        tick = self.clock
        t0 = tick() if tick else 0.0
        blocked, cost = self._blocked(grid, statics, zones, _grown(discs, margin), now, rings[1])
        inflate_s = tick() - t0 if tick else 0.0
        start = grid.world_to_cell(vehicle[0], vehicle[1])
        goal_ne, clipped = clip_goal(grid, vehicle[:2], goal[:2])
        goal_cell = grid.world_to_cell(*goal_ne)
        inside = _discs_at(grid, discs, vehicle)
        escape_cost = self._escape_cost(grid, rings[0], zones, inside, cost) if blocked[start] else None
        path, unreachable = self._last_route.route((blocked, cost, escape_cost, start, goal_cell, self.config.mode),
                                                   _route)
        return _Searched(blocked, path, unreachable, clipped, start, inside, cost, inflate_s)

    def _escape_cost(self, grid: GridSpec, discs: Sequence[Disc], zones: Sequence[AnimalZone],
                     inside: set[tuple[int, int]], cost: np.ndarray | None) -> np.ndarray | None:
        """The way out's cost layer: the plan's, plus the caution rings of every
        animal the drone is not escaping from counted on top (overlapping rings
        count once in the plan), so the way out does not lead toward another
        walker's path (research §6(b)3)."""
        rings = self._ring_layer(grid, [d for d in discs if d.key not in inside], zones)
        if rings is None:
            return cost
        return rings if cost is None else cost + rings

    def _blocked(self, grid: GridSpec, static_zones: Sequence[StaticZone], zones: Sequence[AnimalZone],
                 discs: Sequence[Disc], now: float, rings: np.ndarray | None) -> tuple[np.ndarray, np.ndarray | None]:
        """The blocked grid (fence, static zones, animals) and the cost layer:
        the optional cost band and `rings`, whichever costs more."""
        cfg = self.config
        blocked = self._static_blocked(grid, static_zones)
        cost = None
        paper_n = paper_radius_cells(cfg)
        if paper_n is not None:
            block_own_cells(grid, blocked, zones, now, paper_n)
        elif discs:
            centers, radii = _disc_cells(grid, discs)
            inflation.stamp(grid.shape, centers, radii, cfg.footprint, out=blocked)
            if cfg.cost_band and cfg.cost_band_m > 0 and cfg.cost_band_weight > 0:
                cost = inflation.cost_band(grid.shape, centers, radii,
                                           cfg.cost_band_m / grid.cell_m, cfg.cost_band_weight)
        if rings is not None:
            cost = rings if cost is None else np.maximum(cost, rings)
        return blocked, cost

    def _rings(self, grid: GridSpec, discs: Sequence[Disc], zones: Sequence[AnimalZone]) -> np.ndarray | None:
        """The caution rings' slow flight (companion.core.ring_cost), if the search counts it."""
        if not (self.config.ring_speed_cost and discs) or paper_radius_cells(self.config) is not None:
            return None
        return self._ring_layer(grid, discs, zones)

    def _ring_layer(self, grid: GridSpec, discs: Sequence[Disc], zones: Sequence[AnimalZone]) -> np.ndarray | None:
        return ring_time_cost(grid, discs, zones, cruise_speed_m_s=self.cruise_speed_m_s, pad_cells=GEOMETRY_PAD_CELLS,
                              speed_fraction=self.ring_speed_fraction, radius_change_m=self._ring_change_m)

    def _static_blocked(self, grid: GridSpec, zones: Sequence[StaticZone]) -> np.ndarray:
        blocked = grid.empty()
        if self.geofence is not None:
            f = self.geofence
            block_outside_box(grid, blocked, f.north_min_m, f.north_max_m, f.east_min_m, f.east_max_m)
        circles = [z for z in zones if not z.is_box]
        for z in zones:
            n0, n1, e0, e1 = z.north_min_m, z.north_max_m, z.east_min_m, z.east_max_m
            if n0 is not None and n1 is not None and e0 is not None and e1 is not None:  # z.is_box
                block_box(grid, blocked, n0, n1, e0, e1)
        if circles:
            fake = [Disc(z.north_m, z.east_m, z.radius_m, 0.0, (-1, i)) for i, z in enumerate(circles)]
            centers, radii = _disc_cells(grid, fake)
            inflation.stamp(grid.shape, centers, radii, "disk", out=blocked)
        return blocked


# --- helpers -------------------------------------------------------------------

def _point(name: str, value: Sequence[float]) -> tuple[float, float, float]:
    try:
        n, e, d = (float(v) for v in value)
    except (TypeError, ValueError):
        raise InvalidInput(name, value, "must be (north_m, east_m, down_m)") from None
    if not all(math.isfinite(v) for v in (n, e, d)):
        raise InvalidInput(name, value, "must be finite")
    return n, e, d


def _disc_cells(grid: GridSpec, discs: Sequence[Disc]) -> tuple[np.ndarray, np.ndarray]:
    """Integer centre cells (may be off the grid) and radii in cells of discs."""
    arr = np.array([[d.north_m, d.east_m, d.radius_m] for d in discs], dtype=float)
    return grid.disc_cells(arr, GEOMETRY_PAD_CELLS)


def _grown(discs: tuple[Disc, ...], margin_m: float) -> tuple[Disc, ...]:
    return tuple(replace(d, radius_m=d.radius_m + margin_m) for d in discs) if margin_m > 0 else discs


def _discs_at(grid: GridSpec, discs: Sequence[Disc], vehicle: tuple[float, float, float]) -> set[tuple[int, int]]:
    """The keys of the zones whose discs, as the grid stamps them (radius + pad), hold the vehicle."""
    pad = GEOMETRY_PAD_CELLS * grid.cell_m
    return {d.key for d in discs if math.hypot(vehicle[0] - d.north_m, vehicle[1] - d.east_m) < d.radius_m + pad}


def _route(blocked: np.ndarray, cost: np.ndarray | None, escape_cost: np.ndarray | None,
           start: tuple[int, int], goal_cell: tuple[int, int], mode: str) -> tuple[Path, bool]:
    """The search's path, and whether the goal was cut off."""
    if blocked[start] and blocked[goal_cell]:
        # Out, and wait there: the safe point nearest the goal may lie on the far side of the zone.
        return escape(blocked, start, mode=mode, cost=escape_cost), False
    try:
        # The guide's lower bound (companion.core.search) spares the flood in octile mode.
        return astar(blocked, start, goal_cell, mode=mode, cost=cost, escape_cost=escape_cost,
                     guided=mode == "octile"), False
    except NoPath:
        if not blocked[start]:
            raise                      # a free drone with no route holds (companion.core.safety)
    # An animal is at the drone and the goal is cut off: get out all the same, and wait there.
    return escape(blocked, start, mode=mode, cost=escape_cost), True


def _polyline_length(points: np.ndarray) -> float:
    if len(points) < 2:
        return 0.0
    return float(np.hypot(*np.diff(points, axis=0).T).sum())
