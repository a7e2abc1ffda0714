"""How close did a flown trajectory come to each animal of an overlay?

Steps an AnimalField along the trajectory (at its own sample times, or at a
fixed dt with the drone position interpolated), so animals that walk, or flee
when the drone comes inside their trigger, move exactly as the SITL would move
them; then, vectorised over (steps x animals), computes per animal the
minimum 3-D and horizontal distance, the time of closest approach, and the
disturbance events judged by the rule of `Species.disturbs` (the ground truth
the simulated judge uses), vectorised.

Sample-based: between two samples the drone is assumed not to dive into a
keep-out and out again. Use a fixed `dt_s` finer than the time the drone takes
to cross the smallest alert radius when that matters.

Pure: numpy and companion modules, time only as data.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from companion.animals.field import AnimalField
from companion.animals.specs import AnimalSpec
from companion.core.errors import InvalidInput
from companion.core.species import Species, SpeciesTable
from companion.logs.trajectory import Trajectory

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class DisturbanceEvent:
    """A run of consecutive steps with the drone inside one animal's keep-out."""
    start_s: float
    end_s: float
    min_distance_3d_m: float
    min_horizontal_m: float
    steps: int

    @property
    def duration_s(self) -> float:
        return self.end_s - self.start_s


@dataclass(frozen=True)
class AnimalExposure:
    animal_id: str
    species: str                      # the overlay's name
    profile: str                      # the species row used (the "unknown" row for unknown names)
    alert_radius_m: float
    min_altitude_m: float | None
    min_distance_3d_m: float
    min_horizontal_m: float
    time_of_closest_s: float          # time of the minimum 3-D distance
    drone_at_closest_ned: tuple[float, float, float]
    animal_at_closest_ned: tuple[float, float, float]
    height_above_at_closest_m: float  # drone height above the animal then
    events: tuple[DisturbanceEvent, ...]

    @property
    def disturbed(self) -> bool:
        return bool(self.events)

    @property
    def margin_m(self) -> float:
        """Minimum 3-D distance minus the alert radius (negative: came inside it)."""
        return self.min_distance_3d_m - self.alert_radius_m

    @property
    def time_inside_s(self) -> float:
        return float(sum(e.duration_s for e in self.events))


@dataclass(frozen=True)
class ExposureReport:
    animals: tuple[AnimalExposure, ...]
    time_s: np.ndarray                # (steps,) times the field was evaluated at
    drone_ned: np.ndarray             # (steps, 3)
    animal_ned: np.ndarray            # (steps, animals, 3)
    dt_s: float | None                # None: the trajectory's own sample times

    @property
    def disturbed(self) -> tuple[AnimalExposure, ...]:
        return tuple(a for a in self.animals if a.disturbed)


def step_times(trajectory: Trajectory, dt_s: float | None = None) -> np.ndarray:
    """The times to evaluate: the trajectory's samples, or a fixed grid over its
    span (always including the last sample)."""
    if dt_s is None:
        return np.asarray(trajectory.time_s, dtype=float)
    if not (isinstance(dt_s, (int, float)) and math.isfinite(dt_s) and dt_s > 0):
        raise InvalidInput("dt_s", dt_s, "must be a finite step > 0 s")
    t0, t1 = float(trajectory.time_s[0]), float(trajectory.time_s[-1])
    times = t0 + dt_s * np.arange(int(math.floor((t1 - t0) / dt_s)) + 1)
    if times[-1] < t1:
        times = np.append(times, t1)
    return times


def animal_tracks(specs: Sequence[AnimalSpec], times: np.ndarray, drone_ned: np.ndarray,
                  seed: int = 0, progress: Callable[[float], None] | None = None) -> np.ndarray:
    """(steps, animals, 3) positions with the field advanced to each time and
    told where the drone is (so flight responses happen)."""
    field = AnimalField(specs, seed=seed)
    out = np.empty((times.size, len(field), 3))
    report_every = max(1, times.size // 50)
    for k in range(times.size):
        field.advance(float(times[k]), drone_ned[k])
        out[k] = field.positions()
        if progress is not None and k % report_every == 0:
            progress(k / times.size)
    return out


def compute_exposure(trajectory: Trajectory, specs: Sequence[AnimalSpec], species: SpeciesTable,
                     seed: int = 0, dt_s: float | None = None,
                     progress: Callable[[float], None] | None = None) -> ExposureReport:
    """Per-animal closest approach and disturbances along `trajectory`.

    Animal time is log time (seconds since the log's first record, the
    trajectory's clock), starting at 0: an overlay animal that starts walking
    at start_time_s=500 starts 500 s into the log. `progress(fraction)` is
    called now and then while the animals are stepped."""
    specs = list(specs)
    times = step_times(trajectory, dt_s)
    if times[0] < 0:
        raise InvalidInput("trajectory.time_s", float(times[0]), "must start at >= 0 s (log time)")
    drone = trajectory.at(times)
    if not specs:
        return ExposureReport((), times, drone, np.empty((times.size, 0, 3)), dt_s)
    animals = animal_tracks(specs, times, drone, seed, progress)
    rows = [species.get(s.species) for s in specs]

    rel = drone[:, None, :] - animals                      # (steps, animals, 3)
    horizontal = np.hypot(rel[..., 0], rel[..., 1])
    height_above = -rel[..., 2]                            # NED: drone above the animal -> positive
    distance = np.hypot(horizontal, height_above)
    inside = _inside(horizontal, height_above, rows)
    max_gap_s = max_gap_for(times)

    results = []
    for i, (spec, row) in enumerate(zip(specs, rows)):
        k = int(np.argmin(distance[:, i]))
        results.append(AnimalExposure(
            animal_id=spec.id, species=spec.species, profile=row.name,
            alert_radius_m=row.alert_radius_m, min_altitude_m=row.min_altitude_m,
            min_distance_3d_m=float(distance[k, i]), min_horizontal_m=float(horizontal[:, i].min()),
            time_of_closest_s=float(times[k]),
            drone_at_closest_ned=tuple(float(v) for v in drone[k]),
            animal_at_closest_ned=tuple(float(v) for v in animals[k, i]),
            height_above_at_closest_m=float(height_above[k, i]),
            events=_events(inside[:, i], times, distance[:, i], horizontal[:, i], max_gap_s)))
    return ExposureReport(tuple(results), times, drone, animals, dt_s)


def _inside(horizontal: np.ndarray, height_above: np.ndarray, rows: Sequence[Species]) -> np.ndarray:
    """(steps, animals) bool: `Species.disturbs` evaluated for every step at once.

    The same rule, column by column: a sphere of the alert radius, or a
    cylinder of it whose lid is `min_altitude_m` above the animal (no lid when
    None); the boundary itself is outside. tests/test_exposure.py checks this
    agrees with Species.disturbs for every row of configs/species.yaml."""
    radius = np.array([r.alert_radius_m for r in rows])[None, :]
    lid = np.array([math.inf if r.min_altitude_m is None else r.min_altitude_m for r in rows])[None, :]
    sphere = np.array([r.sphere for r in rows])[None, :]
    cylinder = (horizontal < radius) & (height_above < lid)
    ball = np.hypot(horizontal, height_above) < radius
    return np.where(sphere, ball, cylinder)


def _events(inside: np.ndarray, times: np.ndarray, distance: np.ndarray,
            horizontal: np.ndarray, max_gap_s: float) -> tuple[DisturbanceEvent, ...]:
    """Runs of consecutive inside steps; a gap in the log longer than
    `max_gap_s` (the vehicle stopped logging position, e.g. disarmed) ends a run."""
    if not inside.any():
        return ()
    run = inside.astype(np.int8)
    edges = np.diff(np.concatenate(([0], run, [0])))
    starts, ends = list(np.nonzero(edges == 1)[0]), list(np.nonzero(edges == -1)[0])
    gaps = np.nonzero(np.diff(times) > max_gap_s)[0]      # a gap between k and k+1
    events = []
    for a, b in zip(starts, ends):
        cuts = [k + 1 for k in gaps if a <= k < b - 1]
        for lo, hi in zip([a] + cuts, cuts + [b]):
            events.append(DisturbanceEvent(float(times[lo]), float(times[hi - 1]),
                                           float(distance[lo:hi].min()), float(horizontal[lo:hi].min()),
                                           int(hi - lo)))
    return tuple(events)


def max_gap_for(times: np.ndarray) -> float:
    """What counts as a hole in the log: 5 x the median step, at least 2 s."""
    if times.size < 2:
        return math.inf
    return max(2.0, 5.0 * float(np.median(np.diff(times))))


__all__ = ["compute_exposure", "ExposureReport", "AnimalExposure", "DisturbanceEvent",
           "step_times", "animal_tracks", "max_gap_for"]
