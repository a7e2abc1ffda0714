"""The ground-truth judge: did the flight disturb any animal?

Called every physics step with the drone's true position and velocity and the
animals' true positions -- never with what the companion believes. It records

* a **disturbance** each time the drone *enters* an animal's keep-out volume,
  decided by `Species.disturbs(horizontal_m, height_above_m)` (a cylinder of
  the alert radius up to the minimum altitude, or a sphere for legal floors
  written "in any direction"; configs/species.yaml);
* **protocol events** inside the animal's caution ring (`caution_radius_m`,
  2x the radius or the alert distance, research/wildlife-approach.md §6(a)):
  `too_fast` when the drone's 3-D ground-relative speed (norm of its NED
  velocity; climbs count too) exceeds the species' max approach speed, and
  `descending` when the species forbids descent and the sink rate exceeds
  0.2 m/s (the table notes: "no descending segment (sink rate > 0.2 m/s)").
  The ring is a vertical cylinder with no lid (a sphere for sphere species):
  the species caps speed on overflight transects too. An episode that stops
  and restarts within `merge_gap_s` is one event, so a speed hovering around
  the limit does not count as dozens;
* per animal, the minimum 3-D and horizontal distances and when they occurred.

Vectorised over animals: a full evaluation is a handful of numpy operations,
and only animals inside their caution cylinder get the exact per-animal test.
While the drone is outside every caution ring by a margin, nothing can happen
before it closes that margin, so the full evaluation runs only every
`max_quiet_s` (0.1 s) there, or sooner if the margin divided by
`max_closing_speed_m_s` is shorter. Events stay exact to the physics step;
far-away minimum distances are sampled at 10 Hz, which for a straight pass at
closing speed v and distance d under-reads the minimum by at most
(v * 0.1 s)^2 / (8 d): millimetres outside a caution ring.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from companion.core.errors import InvalidInput

log = logging.getLogger(__name__)

SINK_RATE_LIMIT_M_S = 0.2   # research/wildlife-approach.md §6(a), notes on the table
TOO_FAST = "too_fast"
DESCENDING = "descending"


@dataclass(frozen=True)
class Disturbance:
    """The drone entered an animal's keep-out at `t_s` (values at entry)."""
    t_s: float
    animal_id: str
    species: str
    distance_m: float           # 3-D drone <-> animal
    horizontal_m: float
    height_above_m: float       # drone height above the animal
    alert_radius_m: float
    min_altitude_m: float | None
    exit_t_s: float | None      # when it left the keep-out (None: still inside)
    min_distance_m: float       # closest 3-D distance during the incursion
    drone_ned: tuple[float, float, float]     # where the drone entered (m, for maps)
    animal_ned: tuple[float, float, float]    # where the animal was then


@dataclass(frozen=True)
class ProtocolEvent:
    """A protocol breach inside an animal's caution ring, from `t_s` to `end_t_s`."""
    kind: str                   # TOO_FAST (3-D speed) or DESCENDING (sink rate)
    t_s: float
    end_t_s: float | None       # None: still going on
    animal_id: str
    species: str
    horizontal_m: float         # at the start
    distance_m: float           # 3-D, at the start
    value: float                # speed or sink rate at the start (m/s)
    peak_value: float           # the worst value during the episode (m/s)
    limit: float                # the species' cap (m/s)


@dataclass(frozen=True)
class ClosestApproach:
    """One animal's closest approaches over the whole flight."""
    animal_id: str
    species: str
    alert_radius_m: float
    min_altitude_m: float | None
    caution_radius_m: float
    sphere: bool
    min_distance_m: float
    min_distance_t_s: float | None
    min_horizontal_m: float
    min_horizontal_t_s: float | None
    animal_at_min_horizontal_ned: tuple[float, float, float] | None   # None: never judged
    disturbances: int


class Judge:
    """Ground-truth disturbance and protocol accounting for a set of animals.

    `ids` and `species` are in the same order as the rows of the positions
    passed to `step` (AnimalField.ids / .species); `species_table` is a
    companion.core.species.SpeciesTable."""

    def __init__(self, ids: Sequence[str], species: Sequence[str], species_table,
                 sink_rate_limit_m_s: float = SINK_RATE_LIMIT_M_S,
                 speed_tolerance_m_s: float = 0.0, merge_gap_s: float = 0.5,
                 max_closing_speed_m_s: float = 50.0, max_quiet_s: float = 0.1) -> None:
        if len(ids) != len(species):
            raise InvalidInput("species", species, f"needs one entry per animal id ({len(ids)})")
        self.ids = tuple(ids)
        self.species_names = tuple(species)
        self._rows = [species_table.get(name) for name in species]
        n = len(self.ids)
        self._caution_m = np.array([r.caution_radius_m for r in self._rows])
        # A necessary condition for both shapes (cylinder and sphere): h < radius.
        self._alert2 = [r.alert_radius_m ** 2 for r in self._rows]
        self._caution2 = self._caution_m ** 2
        self._max_closing = float(max_closing_speed_m_s)
        self._max_quiet_s = float(max_quiet_s)
        self._quiet_until_s = -np.inf
        self._sink_limit = float(sink_rate_limit_m_s)
        self._speed_tol = float(speed_tolerance_m_s)
        self._speed_cap = [r.max_approach_speed_m_s + self._speed_tol for r in self._rows]
        self._merge_gap_s = float(merge_gap_s)
        self._drone = np.zeros(3)
        self._diff = np.zeros((n, 3))
        self._sq = np.zeros((n, 3))
        self._sq_n, self._sq_e, self._sq_d = self._sq[:, 0], self._sq[:, 1], self._sq[:, 2]
        # Squared horizontal (row 0) and 3-D (row 1) distances side by side, with
        # their minima, so one numpy call updates both (views: _h2, _d2, _min_h2, ...).
        self._hd2 = np.zeros((2, n))
        self._h2, self._d2 = self._hd2[0], self._hd2[1]
        self._mask = np.zeros(n, dtype=bool)
        self._mask2 = np.zeros((2, n), dtype=bool)
        self._min_hd2 = np.full((2, n), np.inf)
        self._min_hd2_t = np.full((2, n), np.nan)
        self._min_h2, self._min_d2 = self._min_hd2[0], self._min_hd2[1]
        self._min_h2_t, self._min_d2_t = self._min_hd2_t[0], self._min_hd2_t[1]
        # Where each animal was at its closest horizontal approach (the map's keep-out ring).
        self._at_min_h = np.full((n, 3), np.nan)
        self._h_closer = self._mask2[0][:, None]
        # per animal, what the near-animal loop needs, in one tuple
        self._near_info = [(self._alert2[i], r, self._speed_cap[i], r.forbid_descent, r.sphere,
                            r.caution_radius_m, (i, TOO_FAST), (i, DESCENDING))
                           for i, r in enumerate(self._rows)]
        self._count = [0] * n
        self._events: list[dict] = []                 # disturbances, in order
        self._open: dict[int, dict] = {}              # animal index -> open disturbance
        self._protocol: list[dict] = []
        self._open_protocol: dict[tuple[int, str], dict] = {}
        self._last_protocol: dict[tuple[int, str], dict] = {}
        self.steps = 0
        self.t_s: float | None = None

    @property
    def caution_radii_m(self) -> np.ndarray:
        """Each animal's caution-ring radius, in the order of `ids`."""
        return self._caution_m.copy()

    @classmethod
    def for_field(cls, field, species_table, **kwargs) -> Judge:
        """A judge for every animal of a companion.animals.field.AnimalField."""
        return cls(field.ids, field.species, species_table, **kwargs)

    def step(self, t_s: float, drone_ned: Sequence[float], drone_vel_ned: Sequence[float],
             animal_ned) -> None:
        """Judge one instant: the drone at `drone_ned` moving at `drone_vel_ned`,
        the animals at rows of `animal_ned` (N, 3), or a function returning
        them (e.g. AnimalField.positions), called only if this step is judged."""
        self.steps += 1
        self.t_s = t_s
        if t_s < self._quiet_until_s or not self.ids:
            return
        if callable(animal_ned):
            animal_ned = animal_ned()
        diff, sq, h2, mask, drone = self._diff, self._sq, self._h2, self._mask, self._drone
        drone[0], drone[1], drone[2] = drone_ned[0], drone_ned[1], drone_ned[2]
        # diff[:, 2] = animal down - drone down = the drone's height above the animal.
        np.subtract(animal_ned, drone, out=diff)
        np.multiply(diff, diff, out=sq)
        np.add(self._sq_n, self._sq_e, out=h2)
        np.add(h2, self._sq_d, out=self._d2)
        hd2, min_hd2, mask2 = self._hd2, self._min_hd2, self._mask2
        np.less(hd2, min_hd2, out=mask2)
        np.putmask(self._min_hd2_t, mask2, t_s)
        np.copyto(self._at_min_h, animal_ned, where=self._h_closer)
        np.minimum(min_hd2, hd2, out=min_hd2)
        np.less(h2, self._caution2, out=mask)
        near = mask.nonzero()[0].tolist()
        if near or self._open or self._open_protocol:
            self._judge_near(t_s, near, drone_vel_ned)
        if not near:
            margin_m = float(np.min(np.sqrt(h2) - self._caution_m))
            self._quiet_until_s = t_s + min(margin_m / self._max_closing, self._max_quiet_s)

    def _judge_near(self, t_s: float, near: list[int], vel: Sequence[float]) -> None:
        vn, ve, vd = float(vel[0]), float(vel[1]), float(vel[2])
        speed = math.sqrt(vn * vn + ve * ve + vd * vd)
        sinking_now = vd > self._sink_limit
        inside_now: list[int] = []
        breach_now: list[tuple[int, str]] = []       # each key at most once per step
        d2, diff, info = self._d2, self._diff, self._near_info
        h2 = self._h2.tolist() if near else ()
        open_protocol = self._open_protocol
        sqrt = math.sqrt
        for i in near:
            hh = h2[i]
            alert2, row, cap, forbid_descent, sphere, caution_m, fast_key, descent_key = info[i]
            inside = hh < alert2 and row.disturbs(sqrt(hh), diff.item(i, 2))
            too_fast = speed > cap
            sinking = sinking_now and forbid_descent
            if not (inside or too_fast or sinking):
                continue                                  # the common case: slow, level, outside
            dist = None
            if inside:
                dist = sqrt(d2.item(i))
                inside_now.append(i)
                self._inside(t_s, i, row, dist, sqrt(hh), diff.item(i, 2))
            if sphere:
                if dist is None:
                    dist = sqrt(d2.item(i))
                if dist >= caution_m:
                    continue
            # An episode already open only needs its peak (most steps near an animal).
            if too_fast:
                breach_now.append(fast_key)
                event = open_protocol.get(fast_key)
                if event is None:
                    self._breach(t_s, i, TOO_FAST, speed, row.max_approach_speed_m_s, sqrt(hh),
                                 sqrt(d2.item(i)) if dist is None else dist)
                elif speed > event["peak_value"]:
                    event["peak_value"] = speed
            if sinking:
                breach_now.append(descent_key)
                event = open_protocol.get(descent_key)
                if event is None:
                    self._breach(t_s, i, DESCENDING, vd, self._sink_limit, sqrt(hh),
                                 sqrt(d2.item(i)) if dist is None else dist)
                elif vd > event["peak_value"]:
                    event["peak_value"] = vd
        if self._open:
            for i in [i for i in self._open if i not in inside_now]:
                self._open.pop(i)["exit_t_s"] = t_s
        # Every key in breach_now is open, so equal sizes mean nothing ended.
        if open_protocol and len(open_protocol) != len(breach_now):
            ended = set(breach_now)
            for key in [k for k in open_protocol if k not in ended]:
                open_protocol.pop(key)["end_t_s"] = t_s

    def _inside(self, t_s: float, i: int, row, dist: float, h: float, height: float) -> None:
        event = self._open.get(i)
        if event is None:
            drone = self._drone
            event = dict(t_s=t_s, animal_id=self.ids[i], species=self.species_names[i],
                         distance_m=dist, horizontal_m=h, height_above_m=height,
                         alert_radius_m=row.alert_radius_m, min_altitude_m=row.min_altitude_m,
                         exit_t_s=None, min_distance_m=dist,
                         drone_ned=_point(drone), animal_ned=_point(drone + self._diff[i]))
            self._open[i] = event
            self._events.append(event)
            self._count[i] += 1
            log.info("t=%.2f s: DISTURBANCE of %s (%s): %.1f m (horizontal %.1f m, %.1f m above)",
                     t_s, self.ids[i], self.species_names[i], dist, h, height)
        elif dist < event["min_distance_m"]:
            event["min_distance_m"] = dist

    def _breach(self, t_s: float, i: int, kind: str, value: float, limit: float, h: float, dist: float) -> None:
        key = (i, kind)
        event = self._open_protocol.get(key)
        if event is None:
            last = self._last_protocol.get(key)
            if last is not None and last["end_t_s"] is not None and t_s - last["end_t_s"] <= self._merge_gap_s:
                event = last                          # the same episode, briefly interrupted
                event["end_t_s"] = None
            else:
                event = dict(kind=kind, t_s=t_s, end_t_s=None, animal_id=self.ids[i],
                             species=self.species_names[i], horizontal_m=h, distance_m=dist,
                             value=value, peak_value=value, limit=limit)
                self._protocol.append(event)
                self._last_protocol[key] = event
                log.info("t=%.2f s: protocol event %s near %s: %.2f m/s > %.2f m/s at %.1f m",
                         t_s, kind, self.ids[i], value, limit, h)
            self._open_protocol[key] = event
        event["peak_value"] = max(event["peak_value"], value)

    # results ---------------------------------------------------------------
    def disturbances(self) -> tuple[Disturbance, ...]:
        return tuple(Disturbance(**e) for e in self._events)

    def protocol_events(self) -> tuple[ProtocolEvent, ...]:
        return tuple(ProtocolEvent(**e) for e in self._protocol)

    def closest(self) -> tuple[ClosestApproach, ...]:
        out = []
        for i, row in enumerate(self._rows):
            d2, h2 = float(self._min_d2[i]), float(self._min_h2[i])
            t_d, t_h = float(self._min_d2_t[i]), float(self._min_h2_t[i])
            at = self._at_min_h[i]
            out.append(ClosestApproach(
                animal_id=self.ids[i], species=self.species_names[i],
                alert_radius_m=row.alert_radius_m, min_altitude_m=row.min_altitude_m,
                caution_radius_m=row.caution_radius_m, sphere=row.sphere,
                min_distance_m=math.sqrt(d2), min_distance_t_s=None if math.isnan(t_d) else t_d,
                min_horizontal_m=math.sqrt(h2), min_horizontal_t_s=None if math.isnan(t_h) else t_h,
                animal_at_min_horizontal_ned=None if math.isnan(at[0]) else _point(at),
                disturbances=self._count[i]))
        return tuple(out)


def _point(ned) -> tuple[float, float, float]:
    """A NED point rounded to the centimetre (plain floats, for the report)."""
    return (round(float(ned[0]), 2), round(float(ned[1]), 2), round(float(ned[2]), 2))
