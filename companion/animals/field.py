"""Animal motion models: the animal world the SITL stand-in simulates and
replay overlays place along a flown trajectory.

Pure and clock-free, like PX4's PositionControl: `AnimalField.advance(t_s,
drone_ned)` moves the state to `t_s`; nothing here reads a clock.

Every animal moves on a piecewise-linear trajectory: between *events*
(waypoint reached, random-walk heading change, herd jitter update, start or
end of a flight response) its velocity is constant, so the position at any
time is `base + velocity * t` -- one vectorised multiply-add for the whole
field. Events are rare (seconds apart) and are processed exactly at their own
time, so the trajectory does not depend on the step size. That keeps 20
animals at 250 Hz at a few microseconds per step (tools/bench_animals.py).

Every moving thing is a *group*: a centre that follows a motion model and
members at fixed offsets with a small bounded jitter. A lone animal is a group
of one with zero offset and no jitter; a herd shares one centre, and its
members may be different species.

"Flee when disturbed" is a modifier: when the drone is inside an animal's
trigger cylinder (its species' alert radius, below its minimum altitude) the
whole group runs directly away from the drone at the flee speed for the flee
duration, then its motion model resumes from where it ended up.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from companion.animals.motion import AnimalGroup
from companion.animals.specs import AnimalSpec, Herd, check_finite
from companion.core.errors import InvalidInput

log = logging.getLogger(__name__)

INF = math.inf
# Animals look around this often; a flight response starts at the first check
# after the drone entered the trigger volume (a reaction time, not a bug).
DEFAULT_REACTION_INTERVAL_S = 0.1


@dataclass(frozen=True)
class AnimalState:
    """Where one animal is and how it moves at the field's current time."""
    id: str
    species: str
    north_m: float
    east_m: float
    down_m: float
    v_north_m_s: float
    v_east_m_s: float
    fleeing: bool


class AnimalField:
    """All animals of a scenario, stepped together.

    `advance(t_s, drone_ned)` moves to absolute time `t_s` (never backwards);
    `positions()` / `velocities()` are (N, 3) NED arrays in `ids` order
    (read-only views, valid until the next advance); `states()` the same as
    dataclasses. Deterministic for a seed: each group draws from its own
    generator, so adding a step or a query never changes another animal."""

    def __init__(self, specs: Sequence[AnimalSpec], seed: int = 0,
                 reaction_interval_s: float = DEFAULT_REACTION_INTERVAL_S) -> None:
        specs = list(specs)
        ids = [s.id for s in specs]
        dup = {i for i in ids if ids.count(i) > 1}
        if dup:
            raise InvalidInput("id", sorted(dup), "animal ids must be unique")
        check_finite("reaction_interval_s", reaction_interval_s, positive=True)
        self.specs = tuple(specs)
        self.ids = tuple(ids)
        self.species = tuple(s.species for s in specs)
        n = len(specs)
        self._t = 0.0
        self._base = np.zeros((n, 3))
        self._vel = np.zeros((n, 3))
        self._pos = np.zeros((n, 3))
        self._base[:, 2] = [s.down_m for s in specs]
        self._pos_view = self._pos.view()
        self._pos_view.flags.writeable = False
        self._vel_view = self._vel.view()
        self._vel_view.flags.writeable = False
        self._pos_t = None
        self._groups = self._build_groups(specs, seed)
        self._group_of = np.zeros(n, dtype=np.intp)
        for g_index, group in enumerate(self._groups):
            self._group_of[group.indices] = g_index
        # Flee triggers as arrays: r^2 = -1 never triggers; lid inf = no lid.
        self._flee_r2 = np.array([s.flee.radius_m ** 2 if s.flee else -1.0 for s in specs])
        self._flee_lid = np.array([INF if not s.flee or s.flee.min_altitude_m is None
                                   else s.flee.min_altitude_m for s in specs])
        self._has_flee = bool(np.any(self._flee_r2 >= 0))
        self._reaction_interval_s = reaction_interval_s
        self._next_check_s = 0.0
        for group in self._groups:
            group.on_event(0.0)
            group.write(0.0, self._base, self._vel)
        self._next_event_s = min((g.next_event_s for g in self._groups), default=INF)

    @staticmethod
    def _build_groups(specs: list[AnimalSpec], seed: int) -> list[AnimalGroup]:
        herds: dict[str, list[int]] = {}
        order: list[tuple[str, object]] = []
        for i, spec in enumerate(specs):
            if isinstance(spec.motion, Herd):
                key = spec.motion.herd_id
                if key not in herds:
                    herds[key] = []
                    order.append(("herd", key))
                herds[key].append(i)
            else:
                order.append(("one", i))
        groups = []
        for g_index, (kind, key) in enumerate(order):
            rng = np.random.default_rng([int(seed) & 0xFFFFFFFF, g_index])
            if kind == "one":
                spec = specs[key]
                groups.append(AnimalGroup([key], spec.motion, (spec.north_m, spec.east_m),
                                     np.zeros((1, 2)), 0.0, 1.0, spec.flee, rng))
                continue
            members = herds[key]
            first = specs[members[0]].motion
            flees = {(specs[i].flee.speed_m_s, specs[i].flee.duration_s) if specs[i].flee else None
                     for i in members}
            for i in members:
                if specs[i].motion.group_key() != first.group_key():
                    raise InvalidInput("herd", key, f"member {specs[i].id!r} disagrees on the herd's centre or motion")
            if len(flees) > 1:
                raise InvalidInput("herd", key, "members must share one flee speed and duration")
            offsets = np.array([[specs[i].motion.offset_north_m, specs[i].motion.offset_east_m]
                                for i in members], dtype=float)
            flee = next((specs[i].flee for i in members if specs[i].flee), None)
            groups.append(AnimalGroup(members, first.centre_motion, (first.centre_north_m, first.centre_east_m),
                                 offsets, first.jitter_m, first.jitter_period_s, flee, rng))
        return groups

    @property
    def t_s(self) -> float:
        return self._t

    def __len__(self) -> int:
        return len(self.ids)

    def advance(self, t_s: float, drone_ned: Sequence[float] | None = None) -> None:
        """Move every animal to time `t_s`; `drone_ned` (north, east, down) lets
        animals with a flight response react to the drone."""
        if not self._t <= t_s < INF:
            raise InvalidInput("t_s", t_s, f"must be finite and >= the field's time {self._t}")
        self._t = t_s
        if self._next_event_s <= t_s:
            self._run_events(t_s)
        if self._has_flee and drone_ned is not None and t_s >= self._next_check_s:
            self._next_check_s = t_s + self._reaction_interval_s
            self._check_flee(t_s, drone_ned)

    def step(self, dt_s: float, drone_ned: Sequence[float] | None = None) -> None:
        """advance() by `dt_s` seconds."""
        self.advance(self._t + check_finite("dt_s", dt_s, minimum=0.0), drone_ned)

    def _run_events(self, t_s: float) -> None:
        # In time order, each at its own time, so results do not depend on dt.
        while True:
            group = min(self._groups, key=lambda g: g.next_event_s)
            if group.next_event_s > t_s:
                break
            at = group.next_event_s
            group.on_event(at)
            group.write(at, self._base, self._vel)
        self._next_event_s = min(g.next_event_s for g in self._groups)
        self._pos_t = None

    def _check_flee(self, t_s: float, drone_ned: Sequence[float]) -> None:
        pos = self.positions()
        dn, de, dd = float(drone_ned[0]), float(drone_ned[1]), float(drone_ned[2])
        h2 = (pos[:, 0] - dn) ** 2 + (pos[:, 1] - de) ** 2
        hit = (h2 < self._flee_r2) & ((pos[:, 2] - dd) < self._flee_lid)
        if not hit.any():
            return
        for g_index in sorted(set(self._group_of[hit].tolist())):
            group = self._groups[g_index]
            if not group.fleeing:
                log.debug("t=%.2f s: animals %s flee the drone", t_s,
                          [self.ids[i] for i in group.indices])
            group.start_flee(t_s, dn, de)        # re-aimed at every check while close
            group.next_event_s = min(group.next_move_s, group.next_jitter_s)
            group.write(t_s, self._base, self._vel)
        self._next_event_s = min(g.next_event_s for g in self._groups)
        self._pos_t = None

    def positions(self) -> np.ndarray:
        """(N, 3) north, east, down in metres at the current time (read-only)."""
        if self._pos_t != self._t:
            np.multiply(self._vel, self._t, out=self._pos)
            self._pos += self._base
            self._pos_t = self._t
        return self._pos_view

    def velocities(self) -> np.ndarray:
        """(N, 3) NED velocities in m/s at the current time (read-only)."""
        return self._vel_view

    def fleeing(self) -> tuple[bool, ...]:
        flags = [g.fleeing for g in self._groups]
        return tuple(flags[g] for g in self._group_of.tolist())

    def states(self) -> list[AnimalState]:
        pos, vel, flee = self.positions(), self._vel, self.fleeing()
        return [AnimalState(self.ids[i], self.species[i], float(pos[i, 0]), float(pos[i, 1]),
                            float(pos[i, 2]), float(vel[i, 0]), float(vel[i, 1]), flee[i])
                for i in range(len(self.ids))]
