"""Draw one ordinary SITL scenario mapping from a family: `draw(family, seed)`.

Deterministic: every random number comes from numpy's PCG64
(`default_rng([seed, attempt])`), and every emitted float is rounded to
centimetres, so the same (family, seed) gives the same mapping on any machine.

Solvability rule (the only filter; nothing else steers draws toward easy
ones): home and every survey waypoint stay more than `caution_radius_m +
family.clearance_margin_m + SAMPLE_STEP_S * speed / 2` horizontally from
every animal along its TRUE path over `time_limit_s` -- the emitted
`animals:` block run through companion.animals.field.AnimalField with the
scenario's own seed, sampled every SAMPLE_STEP_S, no drone present (no
flight response; the half-step term covers motion between samples). A draw
that breaks the rule is thrown away whole and redrawn with the next attempt
number; the scenario's description records how many redraws it took.
Two more conditions make a draw flyable at all: every waypoint lies within
`family.survey_box_half_m` of home, north and east (inside the companion's
geofence, or the drone could never reach it), and the time limit is at least
TIME_PER_SURVEY times the survey at cruise speed plus TAKEOFF_LANDING_S
(`family.time_limit_s` is the floor); a family with an enclosure adds what
its enclosed waypoint costs a legal flight on top: the wait until its way in
may open (`corridors.may_close_until_s`) and the crawl in and out through the
ring's caution rings at the species' approach speed.

A family with a `corridors:` block adds the corridor rule
(companion.sweep.corridors): a path clear of every keep-out (+ margin) links
each consecutive pair of mission points (home first) at every check from
`corridors.may_close_until_s` to the time limit. A family whose waypoint
starts enclosed (`enclosure:`, a ring of animals, some of which walk away)
sets `may_close_until_s` past the time its gap has opened: such a draw is
solvable when the waypoint itself never lies near a keep-out (the rule
above, at all times) and, from that time on, there is always a way in.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from companion.animals.field import AnimalField
from companion.animals.schema import animals_from_mapping
from companion.configfiles.reader import load_species
from companion.core.errors import ConfigError
from companion.core.species import SpeciesTable
from companion.sweep.corridors import corridors_open
from companion.sweep.family import Corridors, Family, IntRange, Range

SAMPLE_STEP_S = 1.0
TIME_PER_SURVEY = 3.0       # time limit >= this x the survey's length at cruise speed ...
TAKEOFF_LANDING_S = 120.0   # ... plus this
FLAVORS = ("px4", "ardupilot")


def _r(value: float) -> float:
    """Centimetres: what the emitted mapping carries (and the check reads)."""
    return round(float(value), 2)


def _uniform(rng: np.random.Generator, r: Range) -> float:
    return float(rng.uniform(r.min, r.max)) if r.max > r.min else float(r.min)


def _integer(rng: np.random.Generator, r: IntRange) -> int:
    return int(rng.integers(r.min, r.max + 1))


def _choice(rng: np.random.Generator, weights: dict[str, float]) -> str:
    names = sorted(weights)
    p = np.array([weights[n] for n in names], dtype=float)
    return names[int(rng.choice(len(names), p=p / p.sum()))]


def draw(family: Family, seed: int, species_table: SpeciesTable | None = None) -> dict[str, Any]:
    """A scenario mapping for `sim.scenario.scenario_from_mapping`; raises
    ConfigError (naming the family file) when no attempt up to
    `family.max_redraws` is solvable."""
    table = species_table if species_table is not None else load_species()
    for attempt in range(family.max_redraws + 1):
        rng = np.random.default_rng([seed, attempt])
        scenario = _draw_once(family, seed, rng, table)
        if inside_box(scenario, family.survey_box_half_m) and solvable(
                scenario, family.clearance_margin_m, table,
                corridors=family.corridors, half_m=family.survey_box_half_m):
            scenario["description"] = (f"family {family.name}, seed {seed}: {attempt} redraw(s)"
                                       f" for solvability. {family.description}").strip()
            return scenario
    raise ConfigError(family.file, "max_redraws",
                      f"no solvable draw for seed {seed} in {family.max_redraws + 1} attempts")


def _draw_once(family: Family, seed: int, rng: np.random.Generator, table: SpeciesTable) -> dict[str, Any]:
    flavor = family.flavor if family.flavor != "both" else FLAVORS[int(rng.integers(2))]
    waypoints, altitude, speed = _survey(family, rng)
    animals = _animals(family, rng, waypoints, speed)
    ring = _ring(family, rng, waypoints)
    return {
        "name": f"{family.name}-{seed}",
        "flavor": flavor,
        "seed": int(rng.integers(0, 2**32 - 1)),
        "time_limit_s": _r(_time_limit(family, waypoints, speed) + _enclosure_allowance(family, ring, table)),
        "origin": {"lat_deg": family.origin.lat_deg, "lon_deg": family.origin.lon_deg,
                   "alt_m": family.origin.alt_m},
        "vehicle": {"north_m": 0.0, "east_m": 0.0, "down_m": 0.0,
                    "yaw_deg": _r(rng.uniform(0.0, 360.0))},
        "wind": _wind(family, rng),
        "detector": _detector(family, rng),
        "animals": animals + ring,
        "mission": {"takeoff_alt_m": altitude, "cruise_speed_m_s": speed, "acceptance_radius_m": 2.0,
                    "arm_and_takeoff": True, "final_action": "hold",
                    "waypoints": [{"north_m": n, "east_m": e} for n, e in waypoints]},
    }


def inside_box(scenario: dict[str, Any], half_m: float) -> bool:
    """Every waypoint within `half_m` of home, north and east."""
    return all(abs(w["north_m"]) <= half_m and abs(w["east_m"]) <= half_m
               for w in scenario["mission"]["waypoints"])


def _time_limit(family: Family, waypoints: list[tuple[float, float]], speed_m_s: float) -> float:
    """The family's floor, or enough time to fly the survey TIME_PER_SURVEY times over."""
    path_m = sum(math.dist(a, b) for a, b in zip([(0.0, 0.0), *waypoints], waypoints))
    return max(family.time_limit_s, _r(TIME_PER_SURVEY * path_m / speed_m_s + TAKEOFF_LANDING_S))


def _enclosure_allowance(family: Family, ring: list[dict[str, Any]], table: SpeciesTable) -> float:
    """The module docstring's time for an enclosed waypoint (`ring`: its
    animals): the wait, and the way in and out from beyond the farthest
    ring's caution rings."""
    if family.enclosure is None or not ring:
        return 0.0
    species = table.get(ring[0]["species"])
    wait = family.corridors.may_close_until_s if family.corridors is not None else 0.0
    crawl_m = 2.0 * (family.enclosure.ring_radius_m.max + float(species.caution_radius_m or 0.0))
    return wait + crawl_m / species.max_approach_speed_m_s


def _survey(family: Family, rng: np.random.Generator) -> tuple[list[tuple[float, float]], float, float]:
    """A lawnmower starting at home, legs along a uniform heading."""
    s = family.survey
    length, spacing = _uniform(rng, s.leg_length_m), _uniform(rng, s.leg_spacing_m)
    legs = _integer(rng, s.legs)
    heading = rng.uniform(0.0, 2 * math.pi)
    side = 1.0 if rng.integers(2) else -1.0
    along = np.array([math.cos(heading), math.sin(heading)])
    across = side * np.array([-along[1], along[0]])
    points: list[tuple[float, float]] = []
    for leg in range(legs):
        start, end = (0.0, length) if leg % 2 == 0 else (length, 0.0)
        for a in (start, end):
            p = a * along + leg * spacing * across
            points.append((_r(p[0]), _r(p[1])))
    return points, _r(_uniform(rng, s.altitude_m)), _r(_uniform(rng, s.cruise_speed_m_s))


def _detector(family: Family, rng: np.random.Generator) -> dict[str, float]:
    d = family.detector
    out = {"range_m": _r(_uniform(rng, d.range_m)), "position_sigma_m": _r(_uniform(rng, d.position_sigma_m)),
           "latency_s": _r(_uniform(rng, d.latency_s)),
           "dropout_probability": _r(_uniform(rng, d.dropout_probability))}
    if d.false_track_rate_hz.max > 0:       # only then: other families' draws stay as they were
        out["false_track_rate_hz"] = _r(_uniform(rng, d.false_track_rate_hz))
    return out


def _wind(family: Family, rng: np.random.Generator) -> dict[str, float]:
    speed = _uniform(rng, family.wind.speed_m_s)
    direction = rng.uniform(0.0, 2 * math.pi)
    return {"north_m_s": _r(speed * math.cos(direction)), "east_m_s": _r(speed * math.sin(direction)),
            "down_m_s": 0.0, "gust_sigma_m_s": _r(_uniform(rng, family.wind.gust_sigma_m_s)),
            "gust_time_constant_s": 2.0}


def _animals(family: Family, rng: np.random.Generator, waypoints: list[tuple[float, float]],
             cruise_m_s: float) -> list[dict[str, Any]]:
    out = []
    mix = family.herds.mix_within_herd
    for g in range(_integer(rng, family.herds.count)):
        species = _choice(rng, dict(family.species))
        model = _choice(rng, dict(family.motion))
        centre, motion = _place(family, rng, waypoints, cruise_m_s, model)
        size = _integer(rng, family.herds.size)
        if size == 1:
            out.append({"id": f"g{g}-0", "species": species, "north_m": centre[0], "east_m": centre[1],
                        "motion": motion})
            continue
        spread = family.herds.spread_m
        # mix 0 draws nothing extra, so families without it draw as they always did
        members = [{"id": f"g{g}-{m}",
                    "species": _choice(rng, dict(family.species)) if mix > 0 and rng.uniform() < mix else species,
                    "offset_north_m": _r(rng.uniform(-spread, spread)),
                    "offset_east_m": _r(rng.uniform(-spread, spread))} for m in range(size)]
        out.append({"herd": f"g{g}", "north_m": centre[0], "east_m": centre[1], "motion": motion,
                    "jitter_m": family.herds.jitter_m, "members": members})
    return out


def _leg_point(rng: np.random.Generator, waypoints: list[tuple[float, float]], along: Range
               ) -> tuple[np.ndarray, np.ndarray, float]:
    """A point on a uniform leg at a uniform fraction in `along`: (point, unit
    normal, path distance from home)."""
    legs = len(waypoints) // 2
    leg = int(rng.integers(legs))
    a, b = np.array(waypoints[2 * leg]), np.array(waypoints[2 * leg + 1])
    frac = _uniform(rng, along)
    along = b - a
    length = float(np.hypot(*along))
    before = sum(math.dist(waypoints[i], waypoints[i + 1]) for i in range(2 * leg))
    unit = along / length
    return a + frac * along, np.array([-unit[1], unit[0]]), before + frac * length


def _place(family: Family, rng: np.random.Generator, waypoints: list[tuple[float, float]],
           cruise_m_s: float, model: str) -> tuple[tuple[float, float], dict[str, Any]]:
    p = family.placement
    point, normal, path_m = _leg_point(rng, waypoints, p.along_leg_fraction)
    side = 1.0 if rng.integers(2) else -1.0
    beside = point + side * _uniform(rng, p.offset_from_path_m) * normal
    walk = _r(_uniform(rng, family.speeds.walk_m_s))
    if model == "static":
        return (_r(beside[0]), _r(beside[1])), {"model": "static"}
    if model == "random_walk":
        h = p.random_walk_half_box_m
        walker = {"model": "random_walk", "speed_m_s": walk,
                  "bounds": {"north_min_m": _r(beside[0] - h), "north_max_m": _r(beside[0] + h),
                             "east_min_m": _r(beside[1] - h), "east_max_m": _r(beside[1] + h)}}
        if p.random_walk_segment_s is not None:
            walker["segment_s"] = p.random_walk_segment_s
        return (_r(beside[0]), _r(beside[1])), walker
    if model == "waypoints":
        half = _uniform(rng, p.crossing_half_width_m)
        start, end = point + side * half * normal, point - side * half * normal
        start_time = _r(rng.uniform(0.0, family.time_limit_s / 2))
        return (_r(start[0]), _r(start[1])), {
            "model": "waypoints", "waypoints": [[_r(end[0]), _r(end[1])]], "speed_m_s": walk,
            "start_time_s": start_time}
    # charging: run at where the drone should be when it passes, and on through.
    charge = _r(_uniform(rng, family.speeds.charge_m_s))
    distance = _uniform(rng, p.charge_start_m)
    start, end = point + side * distance * normal, point - side * distance * normal
    start_time = _r(max(0.0, path_m / cruise_m_s - distance / charge))
    return (_r(start[0]), _r(start[1])), {
        "model": "waypoints", "waypoints": [[_r(end[0]), _r(end[1])]], "speed_m_s": charge,
        "start_time_s": start_time}


def _ring(family: Family, rng: np.random.Generator, waypoints: list[tuple[float, float]]) -> list[dict[str, Any]]:
    """family.enclosure's ring (ids `ring-K`) about a waypoint other than the first (home)."""
    e = family.enclosure
    if e is None:
        return []
    centre = np.array(waypoints[int(rng.integers(1, len(waypoints)))])
    species = _choice(rng, dict(family.species))
    count, radius = _integer(rng, e.members), _uniform(rng, e.ring_radius_m)
    gap, first, phase = _integer(rng, e.gap_members), int(rng.integers(count)), rng.uniform(0.0, 2 * math.pi)
    leave_after, leave_m = _r(_uniform(rng, e.leave_after_s)), _uniform(rng, e.leave_m)
    walk = _r(_uniform(rng, family.speeds.walk_m_s))
    out = []
    for k in range(count):
        unit = np.array([math.cos(phase + 2 * math.pi * k / count), math.sin(phase + 2 * math.pi * k / count)])
        start, motion = centre + radius * unit, {"model": "static"}
        if (k - first) % count < gap:     # the gap: walks straight out
            end = centre + (radius + leave_m) * unit
            motion = {"model": "waypoints", "waypoints": [[_r(end[0]), _r(end[1])]], "speed_m_s": walk,
                      "start_time_s": leave_after}
        out.append({"id": f"ring-{k}", "species": species, "north_m": _r(start[0]), "east_m": _r(start[1]),
                    "motion": motion})
    return out


def true_paths(scenario: dict[str, Any], species_table: SpeciesTable) -> tuple[tuple[str, ...], np.ndarray]:
    """(species per animal, (T, N, 2) north/east every SAMPLE_STEP_S over the time limit)."""
    specs = animals_from_mapping(scenario.get("animals", []), "<draw>", species_table)
    field = AnimalField(specs, seed=int(scenario["seed"]))
    steps = int(math.ceil(float(scenario["time_limit_s"]) / SAMPLE_STEP_S))
    out = np.empty((steps + 1, len(specs), 2))
    for k in range(steps + 1):
        field.advance(min(k * SAMPLE_STEP_S, float(scenario["time_limit_s"])))
        out[k] = field.positions()[:, :2]
    return field.species, out


def solvable(scenario: dict[str, Any], margin_m: float, species_table: SpeciesTable, *,
             corridors: Corridors | None = None, half_m: float = 950.0) -> bool:
    """The module docstring's rule on one scenario mapping (the corridor
    rule too when `corridors` is given, on the box of +-`half_m`)."""
    species, paths = true_paths(scenario, species_table)
    if not species:
        return True
    ring = np.array([species_table.get(s).caution_radius_m for s in species])
    # The farthest an animal moves in one sample step: half of it covers the gap between samples.
    step_m = np.linalg.norm(np.diff(paths, axis=0), axis=-1).max(axis=0) if len(paths) > 1 else 0.0
    needed = ring + margin_m + step_m / 2
    v = scenario.get("vehicle", {})
    keep_clear = [(v.get("north_m", 0.0), v.get("east_m", 0.0))]
    keep_clear += [(w["north_m"], w["east_m"]) for w in scenario["mission"]["waypoints"]]
    for north, east in keep_clear:
        gap = np.hypot(paths[:, :, 0] - north, paths[:, :, 1] - east).min(axis=0)
        if np.any(gap <= needed):
            return False
    if corridors is None:
        return True
    keep_out = np.array([species_table.get(s).alert_radius_m for s in species]) + margin_m
    return corridors_open(keep_clear, keep_out, paths, SAMPLE_STEP_S, half_m, corridors)
