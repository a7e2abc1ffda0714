"""Guidance: a plan and the vehicle's state -> one position/velocity setpoint.

    guidance = Guidance.from_config(config)
    out = guidance.follow(plan, VehicleState.from_local_position(lp), now)
    send(out.setpoint)                   # out.arrived / out.waiting for the mission logic
    send(guidance.hold(vehicle, now))    # when companion.core.safety says hold

Following a path
----------------
* The vehicle is projected onto the plan's polyline. The *carrot* is the
  point `lookahead_m` further along; the velocity feed-forward points from
  the vehicle at the carrot (pure pursuit), and the position setpoint is the
  point on the path `speed × lead_time_s` ahead of the projection. The motion
  is carried by the feed-forward (PX4 and ArduPilot add gain × position error
  to it), so the position error stays small and the achieved speed stays near
  the commanded one: the speed cap holds on the vehicle (a far target alone
  is flown at WPNAV_SPEED / MPC_XY_CRUISE). ArduPilot GUIDED takes position +
  velocity in one SET_POSITION_TARGET_LOCAL_NED (ardupilot.org/dev/docs/copter-
  commands-in-guided-mode.html); PX4 offboard treats that velocity as the
  controller's feed-forward (mavlink/MAVSDK#1532). The SITL does the same.
* Speed = the smallest of: cruise; max_speed_m_s; a braking curve to the
  path's end (v = sqrt(2 a d)); inside or approaching any animal's caution
  ring, approach_speed_fraction × its (group's) max approach speed (the
  fraction leaves room for tracking error and gusts), with a braking curve
  so the vehicle is already that slow where the path enters the ring
  (companion.core.zone_limits: a route round the ring is flown at cruise) — a cap on
  the 3-D speed, climbs included, that stays in force for ring_memory_s
  after the vehicle was last inside a ring (a track dropped for a moment
  must not let it speed up beside the animal); and a closing-speed limit
  toward each keep-out so the vehicle could stop before its edge.
* Inside a ring the position setpoint stays within (cap - feed-forward) /
  POSITION_GAIN_PER_S of the vehicle (at least the lead): the autopilot adds
  gain x position error to the feed-forward, and a safe point 2-3 m off, sent
  alone, flew a hovering drone to 2.005 m/s in a 2 m/s ring (demo, busy host).
* The commanded horizontal velocity turns at most max_accel_m_s2 (a replan
  that flicks the path's direction must not jerk the vehicle into an
  overshoot), and is then cut to this tick's speed limit, so the limit
  always holds.
* Altitude (research/wildlife-approach.md §6(b)2, 4): climbs and descents
  only when every animal is at least `standoff_m` away horizontally; inside
  any caution ring, never descend (the table's forbid_descent is true for
  every seeded species; the rule holds for all). Otherwise the altitude is
  held: the one the vehicle had when the restriction began (raised only by a
  climb toward the plan where climbing is allowed), never the measured one
  — a setpoint at the measured altitude keeps every upward wobble (real PX4,
  waiting in a ring: 30 -> 40 m in 200 s). Holding it lets the autopilot
  take a gust's wobble back out; guidance itself commands no descent. Vertical
  speed is limited by max_climb_m_s / max_descent_m_s.
* Yaw: `along_track` (the velocity's heading) or `toward_animal` (the
  nearest predicted animal, e.g. to keep it in the camera), turned at most
  max_yaw_rate_deg_s (default 45°/s, as PX4's auto-mode yaw-rate limit
  MPC_YAWRAUTO_MAX, formerly MC_YAWRAUTO_MAX = 45).

Every setpoint leaving this module goes through `clamp`: inside the geofence
box (a velocity pointing out of the box at its wall is zeroed), horizontal
and total speed <= max_speed_m_s, vertical speed within the climb/descent
limits. No clock and no I/O: `now` is an argument. The instance remembers
its last command (stamped with that `now`), so use one per vehicle and call
`reset()` when someone else takes over.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from companion.core.config import CompanionConfig, GuidanceConfig
from companion.core.errors import InvalidInput
from companion.core.messages import Setpoint
from companion.core.polyline import point_at, project
from companion.core.prediction import AnimalZone
from companion.core.setpoint_clamp import clamp_setpoint
from companion.core.state import NedState
from companion.core.zone_limits import ZoneLimits, zone_limits

if TYPE_CHECKING:   # the planner is guidance's input, not a dependency
    from companion.core.planner import Plan

# Below this horizontal speed the heading of the velocity is noise: keep the yaw.
_MIN_YAW_SPEED_M_S = 0.3
# A last command older than this is forgotten (the stream stopped; start afresh).
_TURN_MEMORY_S = 0.5
# Velocity per metre of position error the autopilot adds: the larger default of PX4's MPC_XY_P
# (0.95, mc_pos_control) and ArduCopter's PSC_POSXY_P (1.0, AC_PosControl.cpp POSCONTROL_POS_XY_P).
POSITION_GAIN_PER_S = 1.0


@dataclass(frozen=True)
class VehicleState(NedState):
    """The vehicle's NedState with its heading, when known."""
    yaw_rad: float | None = None

    @classmethod
    def from_local_position(cls, lp: NedState, yaw_rad: float | None = None) -> VehicleState:
        """From LOCAL_POSITION_NED's NedState and ATTITUDE's yaw."""
        return cls(lp.time_s, lp.north_m, lp.east_m, lp.down_m,
                   lp.v_north_m_s, lp.v_east_m_s, lp.v_down_m_s, yaw_rad)


@dataclass(frozen=True)
class GuidanceOutput:
    setpoint: Setpoint
    speed_limit_m_s: float        # horizontal speed allowed here
    limited_by: str               # cruise | max_speed | path_end | caution_ring | keep_out
    distance_to_end_m: float      # along the path, from the vehicle's projection
    at_end: bool                  # within the acceptance radius of the plan's end
    arrived: bool                 # at_end and the plan ends at the requested goal
    waiting: bool                 # at_end but the plan stops short (goal in a zone / beyond the window)
    altitude_held: bool           # an altitude change was withheld because animals are near
    nearest_animal_m: float       # horizontal, to the nearest predicted animal (inf: none)


class Guidance:
    """Turns plans into setpoints. Holds a little state, all stamped with
    the caller's `now`: the last horizontal velocity and yaw it commanded (to
    limit how fast the command turns), when it was last inside a caution
    ring (ring_memory_s) and the altitude it holds near animals.

    `ring_buffer_m` and `sigma_scale` widen each caution ring for the
    braking curve and the no-descent rule (ring + buffer + sigma_scale ×
    the track's sigma), so noise in a track's position cannot put the
    vehicle inside the true ring at speed."""

    def __init__(self, config: GuidanceConfig, *, standoff_m: float = 100.0,
                 cruise_speed_m_s: float | None = None, acceptance_radius_m: float | None = None,
                 ring_buffer_m: float = 0.0, sigma_scale: float = 0.0) -> None:
        self.config = config
        self.standoff_m = standoff_m
        self.cruise_speed_m_s = min(cruise_speed_m_s or config.cruise_speed_m_s, config.max_speed_m_s)
        self.acceptance_radius_m = acceptance_radius_m or config.acceptance_radius_m
        self.ring_buffer_m = ring_buffer_m
        self.sigma_scale = sigma_scale
        self._last: tuple[float, float, float] | None = None   # (time_s, v_north, v_east) commanded
        self._last_yaw: tuple[float, float] | None = None       # (time_s, yaw_rad) commanded
        self._ring: tuple[float, float] | None = None           # (time_s, cap) last inside a caution ring
        self._held_down: float | None = None                    # the altitude held near animals (NED down)
        # _polyline's memo: (the read-only waypoints, (their points, cumulative lengths))
        self._path: tuple[np.ndarray | None, tuple[np.ndarray, np.ndarray]] = (None, (np.zeros((0, 2)), np.zeros(0)))

    @classmethod
    def from_config(cls, config: CompanionConfig) -> Guidance:
        return cls(config.guidance, standoff_m=config.safety.climb_descent_standoff_m,
                   cruise_speed_m_s=config.cruise_speed_m_s, acceptance_radius_m=config.acceptance_radius_m,
                   ring_buffer_m=config.planner.margin_m, sigma_scale=config.planner.sigma_scale)

    def reset(self) -> None:
        """Forget the last command (e.g. after the pilot took over)."""
        self._last = None
        self._last_yaw = None
        self._ring = None
        self._held_down = None

    # --- following ---------------------------------------------------------------

    def follow(self, plan: Plan, vehicle: VehicleState, now: float,
               zones: Sequence[AnimalZone] | None = None, *, ring_caps: bool = True) -> GuidanceOutput:
        """The setpoint that follows `plan` from `vehicle`; `zones` default
        to the plan's own. `ring_caps=False` (a keep-out at stake,
        companion.core.emergency) lifts the caution rings' speed caps; the
        keep-out braking and the altitude rules stay."""
        _check_vehicle(vehicle)
        cfg = self.config
        zones = plan.zones if zones is None else zones
        waypoints = np.asarray(plan.waypoints_ned, dtype=float)
        pts, cum = self._polyline(waypoints)
        here = np.array([vehicle.north_m, vehicle.east_m])
        s0 = project(pts, cum, here)
        total = float(cum[-1])
        remaining = max(total - s0, 0.0)
        end = pts[-1]
        dist_end = float(np.hypot(*(end - here)))
        at_end = dist_end <= self.acceptance_radius_m

        speed, why = self._path_speed(remaining)
        carrot = point_at(pts, cum, min(s0 + cfg.lookahead_m, total))
        direction = carrot - here
        norm = float(np.hypot(*direction))
        direction = direction / norm if norm > 1e-9 else np.zeros(2)

        ahead = np.vstack((point_at(pts, cum, s0), pts[cum > s0]))
        near = zone_limits(zones, vehicle, direction, ahead, now, speed, why, cfg,
                           ring_buffer_m=self.ring_buffer_m, sigma_scale=self.sigma_scale, ring_caps=ring_caps)
        speed, why, in_caution_ring, ring_cap = self._remember_ring(near, now, ring_caps)
        nearest = near.nearest_m

        if at_end and remaining <= self.acceptance_radius_m:
            speed = 0.0
        lead = min(speed * cfg.lead_time_s, remaining)
        target = point_at(pts, cum, min(s0 + lead, total)) if speed > 0 else (end if at_end else here)
        velocity = self._turn_limited(direction * speed, speed, now)

        down, v_down, held = self._altitude(vehicle, float(waypoints[-1, 2]), nearest, in_caution_ring)
        total = math.hypot(speed, v_down)
        if total > ring_cap:
            scale = ring_cap / total
            velocity, v_down = velocity * scale, v_down * scale
            down = vehicle.down_m + (down - vehicle.down_m) * scale
        if ring_cap < math.inf:
            target = _near_vehicle(target, here, ring_cap - float(np.hypot(*velocity)), lead)
        yaw = self._yaw_limited(self._yaw(vehicle, velocity, zones, now), now)
        setpoint = Setpoint(now, float(target[0]), float(target[1]), down,
                            float(velocity[0]), float(velocity[1]), v_down, yaw)
        reaches = bool(getattr(plan, "reaches_goal", True))
        return GuidanceOutput(self.clamp(setpoint), speed, why, remaining, at_end,
                              at_end and reaches, at_end and not reaches, held, nearest)

    def _polyline(self, waypoints: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The path's horizontal points and cumulative lengths, worked out once
        per plan (setpoints outnumber plans): kept while the same read-only
        waypoints come back."""
        if waypoints is self._path[0]:
            return self._path[1]
        pts = waypoints[:, :2]
        cum = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T)))) if len(pts) > 1 else np.zeros(1)
        self._path = (waypoints if not waypoints.flags.writeable else None, (pts, cum))
        return pts, cum

    def _path_speed(self, remaining_m: float) -> tuple[float, str]:
        """Cruise, within max_speed_m_s and the braking curve to the path's end."""
        cfg = self.config
        speed, why = self.cruise_speed_m_s, "cruise"
        if cfg.max_speed_m_s < speed:
            speed, why = cfg.max_speed_m_s, "max_speed"
        brake = math.sqrt(2.0 * cfg.max_accel_m_s2 * remaining_m)
        if brake < speed:
            speed, why = brake, "path_end"
        return speed, why

    def _remember_ring(self, near: ZoneLimits, now: float, ring_caps: bool) -> tuple[float, str, bool, float]:
        """(speed, why, in_caution_ring, ring_cap) with the ring memory applied.

        A ring stays in force for ring_memory_s: a track the detector drops for a
        moment (dropout, LOST) must not let the vehicle speed up next to the animal."""
        speed, why = near.speed_m_s, near.why
        in_caution_ring, ring_cap = near.in_caution_ring, near.ring_cap_m_s
        if in_caution_ring:
            self._ring = (now, near.inside_cap_m_s)
        elif ring_caps and self._ring is not None and 0.0 <= now - self._ring[0] <= self.config.ring_memory_s:
            in_caution_ring = True
            ring_cap = min(ring_cap, self._ring[1])
            if self._ring[1] < speed:
                speed, why = self._ring[1], "caution_ring"
        return speed, why, in_caution_ring, ring_cap

    def hold(self, vehicle: VehicleState, now: float, *, point_ned: Sequence[float] | None = None) -> Setpoint:
        """Hold still: at `point_ned` (default the vehicle's position), zero
        velocity, the current yaw."""
        _check_vehicle(vehicle)
        self._last = (now, 0.0, 0.0)
        self._last_yaw = None if vehicle.yaw_rad is None else (now, vehicle.yaw_rad)
        n, e, d = (vehicle.north_m, vehicle.east_m, vehicle.down_m) if point_ned is None else point_ned
        return self.clamp(Setpoint(now, float(n), float(e), float(d), 0.0, 0.0, 0.0, vehicle.yaw_rad))

    def clamp(self, sp: Setpoint) -> Setpoint:
        """The setpoint inside the geofence and the speed limits (companion.core.setpoint_clamp)."""
        return clamp_setpoint(self.config, sp)

    # --- parts -------------------------------------------------------------------

    def _turn_limited(self, wanted: np.ndarray, speed: float, now: float) -> np.ndarray:
        """Change the commanded velocity by at most max_accel × dt since the
        last command (replans that flick the path's direction would make the
        vehicle overshoot), then never exceed this tick's speed limit."""
        last, self._last = self._last, None
        out = wanted
        if last is not None and 0.0 < now - last[0] <= _TURN_MEMORY_S:
            step = np.array([wanted[0] - last[1], wanted[1] - last[2]])
            room = self.config.max_accel_m_s2 * (now - last[0])
            size = float(np.hypot(*step))
            if size > room:
                out = np.array([last[1], last[2]]) + step * (room / size)
        size = float(np.hypot(*out))
        if size > speed:
            out = out * (speed / size) if size > 0 else out
        self._last = (now, float(out[0]), float(out[1]))
        return out

    def _altitude(self, vehicle: VehicleState, target_down: float, nearest_m: float,
                  in_caution_ring: bool) -> tuple[float, float, bool]:
        """(down, v_down, held): the plan's altitude away from animals, else
        the held one (module docstring)."""
        climb_ok = nearest_m >= self.standoff_m
        if climb_ok and not in_caution_ring:
            self._held_down = None
            return (*self._toward(vehicle.down_m, target_down), False)
        hold = vehicle.down_m if self._held_down is None else self._held_down
        if climb_ok and target_down < hold:
            down, v_down = self._toward(vehicle.down_m, target_down)
            self._held_down = min(hold, down)        # a climb raises the held altitude, a sag never lowers it
            return down, v_down, False
        self._held_down = hold
        return hold, 0.0, abs(target_down - hold) > self.config.altitude_tolerance_m

    def _toward(self, down_m: float, target_down: float) -> tuple[float, float]:
        """(down, v_down) from `down_m` toward `target_down` within the climb
        and descent rates, braking into the target."""
        cfg = self.config
        delta = target_down - down_m          # > 0: descend
        if abs(delta) <= cfg.altitude_tolerance_m:
            return target_down, 0.0
        limit = cfg.max_descent_m_s if delta > 0 else cfg.max_climb_m_s
        rate = min(limit, math.sqrt(2.0 * cfg.max_accel_m_s2 * abs(delta)))
        v_down = math.copysign(rate, delta)
        step = v_down * max(cfg.lead_time_s, 0.0)
        return down_m + (step if abs(step) < abs(delta) else delta), v_down

    def _yaw_limited(self, wanted: float | None, now: float) -> float | None:
        """Turn the yaw command at most max_yaw_rate_deg_s: a reversal must not
        flip the heading 180° at once (the attitude loop would saturate the
        motors and the velocity would swing)."""
        last, self._last_yaw = self._last_yaw, None
        if wanted is None:
            return None
        out = wanted
        if last is not None and 0.0 < now - last[0] <= _TURN_MEMORY_S:
            step = math.remainder(wanted - last[1], 2.0 * math.pi)
            room = math.radians(self.config.max_yaw_rate_deg_s) * (now - last[0])
            if abs(step) > room:
                out = math.remainder(last[1] + math.copysign(room, step), 2.0 * math.pi)
        self._last_yaw = (now, out)
        return out

    def _yaw(self, vehicle: VehicleState, velocity: np.ndarray, zones: Sequence[AnimalZone],
             now: float) -> float | None:
        if self.config.yaw_mode == "toward_animal" and zones:
            best = min(zones, key=lambda z: z.distance_m(vehicle.north_m, vehicle.east_m, now))
            an, ae = best.position_at(now)
            if math.hypot(an - vehicle.north_m, ae - vehicle.east_m) > 1e-6:
                return math.atan2(ae - vehicle.east_m, an - vehicle.north_m)
        if math.hypot(*velocity) >= _MIN_YAW_SPEED_M_S:
            return math.atan2(float(velocity[1]), float(velocity[0]))
        return vehicle.yaw_rad


def _near_vehicle(target: np.ndarray, here: np.ndarray, headroom_m_s: float, lead_m: float) -> np.ndarray:
    """The target no farther from the vehicle than its position error adds `headroom_m_s`."""
    offset = target - here
    reach, size = max(headroom_m_s / POSITION_GAIN_PER_S, lead_m), float(np.hypot(*offset))
    return target if size <= reach else here + offset * (reach / size)


def _check_vehicle(vehicle: VehicleState) -> None:
    values = (vehicle.north_m, vehicle.east_m, vehicle.down_m)
    if not all(math.isfinite(v) for v in values):
        raise InvalidInput("vehicle", values, "position must be finite")
