"""One moving group of animals: a centre on a piecewise-linear path plus
members at fixed offsets with a small bounded jitter.

Between *events* (waypoint reached, random-walk heading change, herd jitter
update, start or end of a flight response) the group's velocity is constant,
so companion.animals.field.AnimalField can store every member as `base + velocity
* t`. Events are processed exactly at their own time, so the trajectory does
not depend on the step size. A lone animal is a group of one with zero offset
and no jitter. Pure and clock-free: every method takes the time `t`.
"""

from __future__ import annotations

import math

import numpy as np

from companion.animals.specs import Bounds, CentreMotion, Flee, RandomWalk, WaypointWalk

INF = math.inf
_EPS_S = 1e-9


def _ray_exit_s(n: float, e: float, vn: float, ve: float, b: Bounds) -> float:
    """Time until a point inside `b` moving at (vn, ve) reaches its edge."""
    t = INF
    if vn > 0:
        t = min(t, (b.north_max_m - n) / vn)
    elif vn < 0:
        t = min(t, (b.north_min_m - n) / vn)
    if ve > 0:
        t = min(t, (b.east_max_m - e) / ve)
    elif ve < 0:
        t = min(t, (b.east_min_m - e) / ve)
    return max(t, 0.0)


class AnimalGroup:
    """A centre on a piecewise-linear path plus members at offsets with jitter.

    The centre is (n0, e0) at time t0 moving at (vn, ve). `next_event_s` is
    the earliest time something changes; `on_event` handles it exactly then."""

    def __init__(self, indices: list[int], motion: CentreMotion, centre: tuple[float, float],
                 offsets: np.ndarray, jitter_m: float, jitter_period_s: float,
                 flee: Flee | None, rng: np.random.Generator) -> None:
        self.indices = np.asarray(indices, dtype=np.intp)
        self.motion = motion
        self.rng = rng
        self.n0, self.e0 = centre
        self.t0 = 0.0
        self.vn = self.ve = 0.0
        self.offsets = offsets
        self.jitter_m = jitter_m
        self.jitter_period_s = jitter_period_s
        self.jitter = np.zeros_like(offsets)       # at jitter_t0
        self.jitter_v = np.zeros_like(offsets)
        self.jitter_t0 = 0.0
        self.next_jitter_s = 0.0 if jitter_m > 0 else INF
        self.flee = flee
        self.fleeing = False
        self.next_move_s = 0.0
        self.target = 0                              # waypoint index
        self.heading = float(rng.uniform(-math.pi, math.pi))
        self.next_event_s = 0.0

    # centre kinematics ------------------------------------------------------
    def centre_at(self, t: float) -> tuple[float, float]:
        dt = t - self.t0
        return self.n0 + self.vn * dt, self.e0 + self.ve * dt

    def _set_centre_velocity(self, t: float, vn: float, ve: float, at=None) -> None:
        self.n0, self.e0 = at if at is not None else self.centre_at(t)
        self.t0, self.vn, self.ve = t, vn, ve

    # motion models ----------------------------------------------------------
    def _plan(self, t: float) -> None:
        """Choose the centre's next straight segment at time t (not fleeing)."""
        m = self.motion
        if isinstance(m, WaypointWalk):
            self._plan_waypoint(t, m)
        elif isinstance(m, RandomWalk):
            self._plan_random(t, m)
        else:
            self._set_centre_velocity(t, 0.0, 0.0)
            self.next_move_s = INF

    def _plan_waypoint(self, t: float, m: WaypointWalk) -> None:
        if t < m.start_time_s - _EPS_S:
            self._set_centre_velocity(t, 0.0, 0.0)
            self.next_move_s = m.start_time_s
            return
        n, e = self.centre_at(t)
        for _ in range(len(m.waypoints) + 1):
            if self.target >= len(m.waypoints) or m.speed_m_s == 0.0:
                self._set_centre_velocity(t, 0.0, 0.0, at=(n, e))
                self.next_move_s = INF
                return
            tn, te = m.waypoints[self.target]
            dist = math.hypot(tn - n, te - e)
            if dist > 1e-6:
                speed = m.speed_m_s
                self._set_centre_velocity(t, speed * (tn - n) / dist, speed * (te - e) / dist, at=(n, e))
                self.next_move_s = t + dist / speed
                return
            self._next_waypoint(m)
        self._set_centre_velocity(t, 0.0, 0.0, at=(n, e))   # a loop of identical points
        self.next_move_s = INF

    def _next_waypoint(self, m: WaypointWalk) -> None:
        self.target += 1
        if self.target >= len(m.waypoints) and m.loop:
            self.target = 0

    def _plan_random(self, t: float, m: RandomWalk) -> None:
        n, e = self.centre_at(t)
        b = m.bounds
        if m.speed_m_s == 0.0:
            self._set_centre_velocity(t, 0.0, 0.0, at=(n, e))
            self.next_move_s = INF
            return
        if not b.contains(n, e):
            # Back from a flight response outside the box: walk toward its middle
            # (never past it, so a small box cannot be overshot).
            mid_n, mid_e = (b.north_min_m + b.north_max_m) / 2, (b.east_min_m + b.east_max_m) / 2
            self.heading = math.atan2(mid_e - e, mid_n - n)
            duration = max(min(m.segment_s, math.hypot(mid_n - n, mid_e - e) / m.speed_m_s), 1e-3)
        else:
            n = min(max(n, b.north_min_m), b.north_max_m)
            e = min(max(e, b.east_min_m), b.east_max_m)
            max_turn = math.radians(m.turn_rate_deg_s) * m.segment_s
            heading = self.heading + float(self.rng.uniform(-max_turn, max_turn))
            exit_s = _ray_exit_s(n, e, math.cos(heading), math.sin(heading), b) / m.speed_m_s
            if exit_s < m.segment_s / 4:
                # At a wall: turn back toward the middle of the box, with some spread.
                to_mid = math.atan2((b.east_min_m + b.east_max_m) / 2 - e,
                                    (b.north_min_m + b.north_max_m) / 2 - n)
                heading = to_mid + float(self.rng.uniform(-math.pi / 6, math.pi / 6))
                exit_s = _ray_exit_s(n, e, math.cos(heading), math.sin(heading), b) / m.speed_m_s
                if exit_s < m.segment_s / 4:
                    heading = to_mid
                    exit_s = _ray_exit_s(n, e, math.cos(heading), math.sin(heading), b) / m.speed_m_s
            self.heading = heading
            duration = max(min(m.segment_s, exit_s), 1e-3)
        self._set_centre_velocity(t, m.speed_m_s * math.cos(self.heading),
                                  m.speed_m_s * math.sin(self.heading), at=(n, e))
        self.next_move_s = t + duration

    def _arrive(self, t: float) -> None:
        """The centre's current segment ended at t."""
        m = self.motion
        if self.fleeing:
            self.fleeing = False                     # flight response over: resume
            self._plan(t)
            return
        if isinstance(m, WaypointWalk) and t >= m.start_time_s - _EPS_S and self.target < len(m.waypoints):
            if self.vn != 0.0 or self.ve != 0.0:
                # Snap onto the waypoint so rounding never accumulates.
                self._set_centre_velocity(t, 0.0, 0.0, at=m.waypoints[self.target])
                self._next_waypoint(m)
        self._plan(t)

    def start_flee(self, t: float, drone_north_m: float, drone_east_m: float) -> None:
        n, e = self.centre_at(t)
        dn, de = n - drone_north_m, e - drone_east_m
        dist = math.hypot(dn, de)
        if dist < 1e-6:
            angle = float(self.rng.uniform(-math.pi, math.pi))
            dn, de, dist = math.cos(angle), math.sin(angle), 1.0
        speed = self.flee.speed_m_s
        self._set_centre_velocity(t, speed * dn / dist, speed * de / dist, at=(n, e))
        self.fleeing = True
        self.next_move_s = t + self.flee.duration_s

    # jitter -------------------------------------------------------------------
    def jitter_at(self, t: float) -> np.ndarray:
        return self.jitter + self.jitter_v * (t - self.jitter_t0)

    def _rejitter(self, t: float) -> None:
        now = self.jitter_at(t)
        k = len(self.offsets)
        radius = self.jitter_m * np.sqrt(self.rng.uniform(0.0, 1.0, k))
        angle = self.rng.uniform(-math.pi, math.pi, k)
        target = np.stack([radius * np.cos(angle), radius * np.sin(angle)], axis=1)
        self.jitter, self.jitter_t0 = now, t
        # Straight to a point inside the disc: the jitter stays inside it (convex).
        self.jitter_v = (target - now) / self.jitter_period_s
        self.next_jitter_s = t + self.jitter_period_s

    # events ---------------------------------------------------------------------
    def on_event(self, t: float) -> None:
        if self.next_move_s <= t + _EPS_S:
            self._arrive(t)
        if self.next_jitter_s <= t + _EPS_S:
            self._rejitter(t)
        self.next_event_s = min(self.next_move_s, self.next_jitter_s)

    def write(self, t: float, base: np.ndarray, vel: np.ndarray) -> None:
        """Store the members' trajectories as position = base + vel * t."""
        cn, ce = self.centre_at(t)
        pos = self.offsets + self.jitter_at(t)
        pos[:, 0] += cn
        pos[:, 1] += ce
        v = self.jitter_v.copy()
        v[:, 0] += self.vn
        v[:, 1] += self.ve
        idx = self.indices
        vel[idx, 0:2] = v
        base[idx, 0:2] = pos - v * t
