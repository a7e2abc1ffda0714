"""Flight-mode machinery shared by both autopilot flavors, as pure state machines.

The flavors' flight logic (sim.autopilot.px4 `Px4Logic`, sim.autopilot.ardupilot
`ArduCopterLogic`) decides what the vehicle does: which requests (arm, mode
change, takeoff, land, return) are accepted and why not, when a failsafe
fires, when the vehicle disarms by itself, and what each mode flies (a
sim.physics.controller `ControlTarget`, None = motors idle). This module holds what
they share: the MAVLink enum values they answer with, the flavor-neutral
`Mode`, a request's `Decision`, the `Carrot` the auto modes fly, and
`FlightLogic` (arming state, home, landed detection, RTL and landing
profiles, STATUSTEXT out). All take `now` (seconds since sim boot) and the
vehicle's `QuadState`; they never read a clock and know nothing of MAVLink
bytes (sim.autopilot.autopilot translates).
"""

from __future__ import annotations

import enum
import logging
import math
from dataclasses import dataclass

from sim.autopilot.geofence import Geofence
from sim.autopilot.params import ParamStore
from sim.physics.control_target import ControlTarget
from sim.physics.dynamics import QuadState

log = logging.getLogger(__name__)


# MAV_RESULT (common.xml)
ACCEPTED, TEMPORARILY_REJECTED, DENIED, UNSUPPORTED, FAILED = 0, 1, 2, 3, 4
# MAV_SEVERITY
SEVERITY_CRITICAL, SEVERITY_WARNING, SEVERITY_NOTICE, SEVERITY_INFO = 2, 4, 5, 6
# MAV_LANDED_STATE
LANDED_ON_GROUND, LANDED_IN_AIR, LANDED_TAKEOFF, LANDED_LANDING = 1, 2, 3, 4
# MAV_STATE
STATE_BOOT, STATE_STANDBY, STATE_ACTIVE, STATE_CRITICAL = 1, 3, 4, 5
# MAV_MODE_FLAG
FLAG_CUSTOM_MODE_ENABLED, FLAG_GUIDED_ENABLED, FLAG_STABILIZE_ENABLED = 1, 8, 16
FLAG_MANUAL_INPUT_ENABLED, FLAG_SAFETY_ARMED, FLAG_AUTO_ENABLED = 64, 128, 4

TAKEOFF_REACHED_M = 0.3      # altitude error that counts as "takeoff altitude reached"
ARRIVED_M = 1.0              # horizontal error that counts as "home reached" in RTL
AIRBORNE_M = 0.5             # above the ground and not touching it = has taken off


class Mode(enum.Enum):
    """Flavor-neutral flight modes; each flavor maps them to its own numbers."""
    MANUAL = "manual"
    STABILIZE = "stabilize"
    ALTCTL = "altctl"
    POSCTL = "posctl"
    OFFBOARD = "offboard"       # PX4 only
    GUIDED = "guided"           # ArduPilot only
    HOLD = "hold"               # PX4 AUTO_LOITER (Hold), ArduPilot LOITER
    TAKEOFF = "takeoff"         # PX4 AUTO_TAKEOFF
    LAND = "land"
    RTL = "rtl"
    BRAKE = "brake"             # ArduPilot only


def has_position(t: ControlTarget) -> bool:
    return t.north_m is not None or t.east_m is not None or t.down_m is not None


def has_velocity(t: ControlTarget) -> bool:
    return t.v_north_m_s is not None or t.v_east_m_s is not None or t.v_down_m_s is not None


def has_acceleration(t: ControlTarget) -> bool:
    return t.a_north_m_s2 is not None or t.a_east_m_s2 is not None or t.a_down_m_s2 is not None


@dataclass(frozen=True)
class Decision:
    """The answer to a request: a MAV_RESULT and, when refused, the operator's reason."""
    result: int
    reason: str | None = None

    @property
    def accepted(self) -> bool:
        return self.result == ACCEPTED


def hold_at(state: QuadState, yaw_rad: float | None = None) -> ControlTarget:
    return ControlTarget(state.north_m, state.east_m, state.down_m, 0.0, 0.0, 0.0,
                         yaw_rad=state.yaw_rad if yaw_rad is None else yaw_rad)


class Carrot:
    """A position that walks toward a goal at a bounded speed: the auto modes'
    smooth setpoint (the role of PX4's FlightTaskAuto trajectory)."""

    def __init__(self, north_m: float, east_m: float, down_m: float):
        self.north_m, self.east_m, self.down_m = north_m, east_m, down_m
        self.v = (0.0, 0.0, 0.0)

    def advance(self, goal: tuple[float, float, float], speed_xy: float,
                speed_up: float, speed_down: float, dt: float) -> None:
        dn, de = goal[0] - self.north_m, goal[1] - self.east_m
        dist = math.hypot(dn, de)
        step = speed_xy * dt
        if dist <= step or dist == 0.0:
            self.north_m, self.east_m = goal[0], goal[1]
            vn = ve = 0.0
        else:
            self.north_m += dn / dist * step
            self.east_m += de / dist * step
            vn, ve = dn / dist * speed_xy, de / dist * speed_xy
        dd = goal[2] - self.down_m
        rate = speed_down if dd > 0 else speed_up
        if abs(dd) <= rate * dt:
            self.down_m = goal[2]
            vd = 0.0
        else:
            self.down_m += math.copysign(rate * dt, dd)
            vd = math.copysign(rate, dd)
        self.v = (vn, ve, vd)

    def target(self, yaw_rad: float) -> ControlTarget:
        return ControlTarget(self.north_m, self.east_m, self.down_m, *self.v, yaw_rad=yaw_rad)


class FlightLogic:
    """What both flavors share: arming state, home, landed detection, messages out."""

    flavor = "generic"
    armable_modes: frozenset = frozenset()

    def __init__(self, params: ParamStore, boot_mode: Mode):
        self.params = params
        self.mode = boot_mode
        self.armed = False
        self.arm_time_s = 0.0
        self.has_taken_off = False      # since the last arming
        self.landed_since_s: float | None = None
        self.home_ned: tuple[float, float, float] | None = None
        self.home_yaw_rad = 0.0
        self.origin_set = False
        self.messages: list[tuple[int, str]] = []    # STATUSTEXT (severity, text) to send
        self.failsafes: list[tuple[float, str, str]] = []  # (time, what, STATUSTEXT) for the report
        self._last_now = 0.0
        self._hold_target: ControlTarget | None = None
        self._hold_goal: tuple[float, float, float] | None = None
        self._carrot: Carrot | None = None
        self.fence = Geofence()                          # the uploaded FENCE (sim.autopilot.mission_server)
        self.rally_ned: list[tuple[float, float]] = []   # the uploaded RALLY points, north/east
        self._rtl_dest: tuple[float, float] | None = None    # where this RTL goes (return_destination)
        self._rtl_path: list[tuple[float, float]] = []       # ... and through which points (return_path)

    # --- what the autopilot reports -------------------------------------------------
    def estimator_ready(self, now: float) -> bool:
        return now >= self.params["SIM_EKF_READY_T"]

    def custom_mode(self) -> int:
        raise NotImplementedError

    def base_mode(self) -> int:
        flags = FLAG_CUSTOM_MODE_ENABLED | FLAG_STABILIZE_ENABLED
        if self.mode not in (Mode.MANUAL, Mode.STABILIZE, Mode.ALTCTL):
            flags |= FLAG_GUIDED_ENABLED
        if self.armed:
            flags |= FLAG_SAFETY_ARMED
        return flags

    def system_status(self, now: float) -> int:
        if not self.estimator_ready(now):
            return STATE_BOOT if now < 1.0 else STATE_STANDBY
        return STATE_ACTIVE if self.armed else STATE_STANDBY

    def landed_state(self, state: QuadState) -> int:
        if not self.armed or self._landed(state):
            return LANDED_ON_GROUND
        if self.mode == Mode.LAND or (self.mode == Mode.RTL and self._rtl_phase == "land"):
            return LANDED_LANDING
        if self.mode == Mode.TAKEOFF or getattr(self, "_taking_off", False):
            return LANDED_TAKEOFF
        return LANDED_IN_AIR

    def say(self, severity: int, text: str) -> None:
        log.info("%s: %s", self.flavor, text)
        self.messages.append((severity, text[:50]))

    # --- shared helpers --------------------------------------------------------------
    def _landed(self, state: QuadState) -> bool:
        return state.on_ground

    def _set_home(self, state: QuadState) -> None:
        self.home_ned = (state.north_m, state.east_m, state.down_m)
        self.home_yaw_rad = state.yaw_rad

    def _enter(self, mode: Mode, state: QuadState) -> None:
        if mode != self.mode:
            log.info("%s mode %s -> %s", self.flavor, self.mode.value, mode.value)
        self.mode = mode
        self._hold_target = hold_at(state)
        self._hold_goal = None
        self._carrot = Carrot(state.north_m, state.east_m, state.down_m)
        self._rtl_phase = "climb"
        self._rtl_phase_since = self._last_now
        self._rtl_dest = None
        self._rtl_path = []

    def _do_arm(self, now: float, state: QuadState) -> None:
        self.armed = True
        self.arm_time_s = now
        self.has_taken_off = False
        self.landed_since_s = None
        self._set_home(state)   # both flavors set home on arming
        self._hold_target = hold_at(state)

    # The flavor's answer to a disarm on the ground it cannot grant, and its log text.
    DISARM_REFUSED: Decision
    DISARMED_TEXT: str

    def disarm(self, now: float, state: QuadState, force: bool = False) -> Decision:
        if not self.armed:
            return Decision(ACCEPTED)
        if not force and not self._landed(state):
            return self.DISARM_REFUSED
        self._do_disarm(now, self.DISARMED_TEXT)
        return Decision(ACCEPTED)

    def _do_disarm(self, now: float, why: str) -> None:
        if self.armed:
            self.armed = False
            self.say(SEVERITY_INFO, why)

    def _track_landing(self, now: float, state: QuadState) -> None:
        if not self.armed:
            self.landed_since_s = None
            return
        if not state.on_ground and self.home_ned is not None and \
                self.home_ned[2] - state.down_m > AIRBORNE_M:
            self.has_taken_off = True
        if self._landed(state):
            if self.landed_since_s is None:
                self.landed_since_s = now
        else:
            self.landed_since_s = None

    def _fly_home(self, now: float, state: QuadState, dt: float, return_alt_m: float,
                  speed_xy: float, speed_up: float, speed_down: float, land_speed: float,
                  loiter_s: float) -> ControlTarget | None:
        """RTL: climb to the return altitude (above home), fly to the destination
        (`return_destination`: home, or a rally point) along `return_path`, (loiter),
        descend and land there."""
        home = self.home_ned or (state.north_m, state.east_m, state.down_m)
        carrot = self._carrot
        if self._landed(state) and self.has_taken_off is False and self._rtl_phase == "climb":
            return None   # an RTL on the ground stays on the ground
        if self._rtl_dest is None:
            self._rtl_dest = self.return_destination(state)
        dest = self._rtl_dest
        if self._rtl_phase == "climb":
            goal_down = min(home[2] - self.return_altitude_m(state, return_alt_m, dest), carrot.down_m)
            carrot.advance((carrot.north_m, carrot.east_m, goal_down), 0.0, speed_up, speed_down, dt)
            if abs(state.down_m - goal_down) < 1.0:
                self._rtl_phase, self._rtl_phase_since = "return", now
                self._return_down = goal_down
                self._rtl_path = self.return_path((state.north_m, state.east_m), dest)
        elif self._rtl_phase == "return":
            if len(self._rtl_path) > 1 and (carrot.north_m, carrot.east_m) == self._rtl_path[0]:
                self._rtl_path.pop(0)
            via = self._rtl_path[0] if self._rtl_path else dest
            carrot.advance((via[0], via[1], self._return_down), speed_xy, speed_up, speed_down, dt)
            if math.hypot(state.north_m - dest[0], state.east_m - dest[1]) < ARRIVED_M:
                self._rtl_phase, self._rtl_phase_since = "loiter", now
        elif self._rtl_phase == "loiter":
            carrot.advance((dest[0], dest[1], self._return_down), speed_xy, speed_up, speed_down, dt)
            if now - self._rtl_phase_since >= loiter_s:
                self._rtl_phase, self._rtl_phase_since = "land", now
        if self._rtl_phase == "land":
            return self._descend(state, dt, dest[0], dest[1], land_speed, speed_down)
        return carrot.target(self._hold_target.yaw_rad if self._hold_target else state.yaw_rad)

    def return_destination(self, state: QuadState) -> tuple[float, float]:
        """Where RTL goes: home (each flavor may choose a rally point instead)."""
        home = self.home_ned or (state.north_m, state.east_m, state.down_m)
        return home[0], home[1]

    def return_altitude_m(self, state: QuadState, return_alt_m: float, dest: tuple[float, float]) -> float:
        """The altitude above home RTL climbs to (the flavor's parameter, unless it says otherwise)."""
        return return_alt_m

    def return_path(self, start: tuple[float, float], dest: tuple[float, float]) -> list[tuple[float, float]]:
        """The points RTL flies through to `dest` (straight by default)."""
        return [dest]

    def nearest_rally_or_home(self, state: QuadState, include_home: bool = True,
                              limit_m: float = math.inf) -> tuple[float, float]:
        """The closest rally point (horizontally), or home: when there is none,
        none within `limit_m`, or home is closer and counts (`include_home`).
        ArduPilot AP_Rally::calc_best_rally_or_home_location; PX4 RTL_TYPE 0."""
        home = FlightLogic.return_destination(self, state)
        here = (state.north_m, state.east_m)
        best = min(self.rally_ned, key=lambda p: math.dist(p, here), default=None)
        if best is None or math.dist(best, here) > limit_m:
            return home
        if include_home and math.dist(home, here) <= math.dist(best, here):
            return home
        return best

    def _descend(self, state: QuadState, dt: float, north_m: float, east_m: float,
                 land_speed: float, fast_speed: float) -> ControlTarget:
        """Land: hold the horizontal position, descend at the landing rate (faster high up)."""
        carrot = self._carrot
        height = (self.home_ned[2] if self.home_ned else 0.0) - state.down_m
        rate = fast_speed if height > 10.0 else land_speed
        # aim below the ground so the vehicle really touches down
        carrot.advance((north_m, east_m, carrot.down_m + 5.0), 2.0, rate, rate, dt)
        if carrot.down_m > state.down_m + 1.0:
            carrot.down_m = state.down_m + 1.0
        return ControlTarget(north_m, east_m, carrot.down_m, 0.0, 0.0, rate,
                            yaw_rad=self._hold_target.yaw_rad if self._hold_target else state.yaw_rad)
