"""ArduPilot Copter's flight logic: modes, arming and auto-disarm for a companion-driven
flight without RC.

ArduPilot Copter (ardupilot.org/copter/docs/flight-modes.html,
ardupilot.org/dev/docs/copter-commands-in-guided-mode.html, ArduCopter/*.cpp):
* custom_mode is the mode number: STABILIZE 0, GUIDED 4, LOITER 5, RTL 6,
  LAND 9, BRAKE 17 (ArduCopter/mode.h).
* Arming needs a position estimate ("PreArm: Need Position Estimate") - the EKF
  origin - SIM_EKF_READY_T after boot; modes needing GPS are refused before.
* MAV_CMD_NAV_TAKEOFF only armed, landed, in GUIDED (ArduCopter/takeoff.cpp).
* Auto-disarm when landed and not taken off for DISARM_DELAY (10 s); LAND
  disarms at touchdown.
* LOITER flies the pilot's sticks: with no RC the throttle is at its bottom
  (SITL's RC3 1000), so it descends at PILOT_SPEED_DN (0: PILOT_SPEED_UP,
  250 cm/s) and lands where it is, as real Copter 4.7 SITL did (35 m at
  2.5 m/s after a companion's hand-over; ArduCopter/mode_loiter.cpp,
  get_pilot_desired_climb_rate). BRAKE ignores the sticks: zero velocity,
  zero climb rate, held until another mode is chosen (ArduCopter/mode_brake.cpp).
* GUIDED holds the last position target; velocity/acceleration targets stop
  after GUID_TIMEOUT (3 s) (ArduCopter/Parameters.cpp); an invalid target makes
  it stop and hold where it is (GCS_Mavlink.cpp: mode_guided.init(true)).
* Fences, rally points and OA Dijkstra: sim.autopilot.ardupilot_fence.
"""

from __future__ import annotations

import math

from sim.autopilot.ardupilot_fence import CopterFence
from sim.autopilot.modes import (
    ACCEPTED,
    FAILED,
    FLAG_CUSTOM_MODE_ENABLED,
    FLAG_GUIDED_ENABLED,
    FLAG_MANUAL_INPUT_ENABLED,
    FLAG_SAFETY_ARMED,
    FLAG_STABILIZE_ENABLED,
    SEVERITY_INFO,
    TAKEOFF_REACHED_M,
    Carrot,
    Decision,
    FlightLogic,
    Mode,
    has_position,
    hold_at,
)
from sim.autopilot.params import ParamStore
from sim.physics.control_target import ControlTarget
from sim.physics.dynamics import QuadState


class ArduCopterLogic(CopterFence, FlightLogic):
    """ArduPilot Copter 4.x behaviour for a companion-driven flight without RC."""
    DISARM_REFUSED = Decision(FAILED, "Disarm: not landed")
    DISARMED_TEXT = "Disarming motors"

    flavor = "ardupilot"
    MODE_NUMBERS = {Mode.STABILIZE: 0, Mode.GUIDED: 4, Mode.HOLD: 5, Mode.RTL: 6, Mode.LAND: 9,
                    Mode.BRAKE: 17}
    NEEDS_POSITION = frozenset({Mode.GUIDED, Mode.HOLD, Mode.RTL, Mode.BRAKE})
    armable_modes = frozenset({Mode.STABILIZE, Mode.GUIDED, Mode.HOLD})

    def __init__(self, params: ParamStore):
        super().__init__(params, Mode.STABILIZE)
        self.guided_target: ControlTarget | None = None
        self.guided_target_s = 0.0
        self._taking_off = False
        self._takeoff_down_m = 0.0
        self._rtl_phase = "climb"
        self._rtl_phase_since = 0.0
        self._origin_announced = False
        self._init_fence()

    def custom_mode(self) -> int:
        return self.MODE_NUMBERS[self.mode]

    def mode_from_number(self, number: int) -> Mode | None:
        for mode, n in self.MODE_NUMBERS.items():
            if n == number:
                return mode
        return None

    def base_mode(self) -> int:
        # ArduCopter/GCS_Mavlink.cpp base_mode(): stabilize always, guided in auto-ish modes
        flags = FLAG_CUSTOM_MODE_ENABLED | FLAG_STABILIZE_ENABLED
        if self.mode in (Mode.GUIDED, Mode.HOLD, Mode.RTL, Mode.BRAKE):
            flags |= FLAG_GUIDED_ENABLED
        if self.mode == Mode.STABILIZE:
            flags |= FLAG_MANUAL_INPUT_ENABLED
        if self.armed:
            flags |= FLAG_SAFETY_ARMED
        return flags

    def arm(self, now: float, state: QuadState, force: bool = False) -> Decision:
        if self.armed:
            return Decision(ACCEPTED)
        if not force:
            if not self.estimator_ready(now):
                return Decision(FAILED, "PreArm: Need Position Estimate")
            if self.mode not in self.armable_modes:
                return Decision(FAILED, "Arm: Mode not armable")
            fence_failure = self.fence_prearm_failure(state)
            if fence_failure is not None:
                return Decision(FAILED, fence_failure)
        self._do_arm(now, state)
        self._taking_off = False
        self.guided_target = None
        self.say(SEVERITY_INFO, "Arming motors")
        return Decision(ACCEPTED)

    def set_mode(self, now: float, state: QuadState, mode: Mode | None) -> Decision:
        if mode is None or mode not in self.MODE_NUMBERS:
            return Decision(FAILED, "Flight mode change failed: unknown mode")
        if mode in self.NEEDS_POSITION and not self.estimator_ready(now):
            return Decision(FAILED, f"Flight mode change failed: {mode.value} requires position")
        self._switch(now, state, mode)
        return Decision(ACCEPTED)

    def takeoff(self, now: float, state: QuadState, height_m: float) -> Decision:
        # ArduCopter/takeoff.cpp do_user_takeoff_U_m: armed, landed, GUIDED, above current alt
        if self.mode != Mode.GUIDED:
            return Decision(FAILED, "Takeoff: only in GUIDED")
        if not self.armed:
            return Decision(FAILED, "Takeoff: vehicle not armed")
        if not self._landed(state) or self.has_taken_off:
            return Decision(FAILED, "Takeoff: already flying")
        if not math.isfinite(height_m) or height_m <= 0.0:
            return Decision(FAILED, "Takeoff: bad altitude")
        home_down = self.home_ned[2] if self.home_ned else state.down_m
        self._taking_off = True
        self._takeoff_down_m = home_down - height_m
        self._carrot = Carrot(state.north_m, state.east_m, state.down_m)
        self.guided_target = None
        return Decision(ACCEPTED)

    def land(self, now: float, state: QuadState) -> Decision:
        return self.set_mode(now, state, Mode.LAND)

    def rtl(self, now: float, state: QuadState) -> Decision:
        return self.set_mode(now, state, Mode.RTL)

    def external_setpoint(self, now: float, target: ControlTarget | None) -> None:
        """A SET_POSITION_TARGET_* already turned into LOCAL_NED; None = invalid: stop here."""
        if self.mode != Mode.GUIDED:
            return      # GCS_Mavlink.cpp: "exit if vehicle is not in Guided mode"
        if target is not None and self.target_outside_fence(target.north_m, target.east_m):
            self.fence_refused_targets += 1
            return      # ModeGuided::set_destination: outside the fence, refused (the last target stays)
        self.guided_target = target
        self.guided_target_s = now

    def _switch(self, now: float, state: QuadState, mode: Mode) -> None:
        self._last_now = now
        self._enter(mode, state)
        self._taking_off = False
        self.guided_target = None

    def update(self, now: float, state: QuadState, dt: float) -> ControlTarget | None:
        self._last_now = now
        if self.estimator_ready(now) and not self._origin_announced:
            self._origin_announced = True
            self.origin_set = True
            self._set_home(state)
            self.say(SEVERITY_INFO, "EKF3 IMU0 origin set")
        self._track_landing(now, state)
        self.check_fence(now, state)
        self._auto_disarm(now, state)
        if not self.armed:
            return None
        return self._fly(now, state, dt)

    def _auto_disarm(self, now: float, state: QuadState) -> None:
        if not self.armed or self.landed_since_s is None:
            return
        if self.mode == Mode.LAND or (self.mode == Mode.RTL and self._rtl_phase == "land"):
            if self.has_taken_off and now - self.landed_since_s >= 1.0:
                self._do_disarm(now, "Disarming motors: landed")
            return
        delay = self.params["DISARM_DELAY"]
        if delay > 0 and not self._taking_off and now - max(self.landed_since_s, self.arm_time_s) >= delay:
            self._do_disarm(now, "Auto disarmed")

    def _fly(self, now: float, state: QuadState, dt: float) -> ControlTarget | None:
        p = self.params
        mode = self.mode
        speed_xy = p["WPNAV_SPEED"] / 100.0
        speed_up, speed_down = p["WPNAV_SPEED_UP"] / 100.0, p["WPNAV_SPEED_DN"] / 100.0
        land_speed = p["LAND_SPEED"] / 100.0
        if mode == Mode.STABILIZE:
            return None     # no pilot throttle without RC: motors at idle
        if mode == Mode.GUIDED:
            if self._taking_off:
                carrot = self._carrot
                carrot.advance((carrot.north_m, carrot.east_m, self._takeoff_down_m), 0.0,
                               speed_up, speed_down, dt)
                if abs(state.down_m - self._takeoff_down_m) < TAKEOFF_REACHED_M:
                    self._taking_off = False
                    self._hold_target = ControlTarget(carrot.north_m, carrot.east_m,
                                                     self._takeoff_down_m, 0.0, 0.0, 0.0,
                                                     yaw_rad=self._hold_target.yaw_rad)
                    return self._hold_target
                return carrot.target(self._hold_target.yaw_rad)
            if self._landed(state) and not self.has_taken_off:
                return None     # landed in GUIDED: waits for NAV_TAKEOFF
            target = self.guided_target
            if target is None:
                return self._hold_target
            if not has_position(target) and now - self.guided_target_s > p["GUID_TIMEOUT"]:
                # velocity / acceleration target timed out: stop and hold here
                self.guided_target = None
                self._hold_target = hold_at(state)
                return self._hold_target
            return target
        if mode == Mode.LAND:
            if self._landed(state):
                return None
            fast = p["LAND_SPEED_HIGH"] / 100.0 or speed_down
            return self._descend(state, dt, self._hold_target.north_m, self._hold_target.east_m,
                                 land_speed, fast)
        if mode == Mode.RTL:
            if self._rtl_phase == "land" and self._landed(state):
                return None
            return self._fly_home(now, state, dt, p["RTL_ALT"] / 100.0, speed_xy, speed_up,
                                  speed_down, land_speed, p["RTL_LOIT_TIME"] / 1000.0)
        if self._landed(state) and (mode == Mode.HOLD or not self.has_taken_off):
            return None
        if mode == Mode.HOLD:       # LOITER, throttle stick at the bottom: down where it is
            pilot_down = (p["PILOT_SPEED_DN"] or p["PILOT_SPEED_UP"]) / 100.0
            return self._descend(state, dt, self._hold_target.north_m, self._hold_target.east_m,
                                 pilot_down, pilot_down)
        return self._hold_target    # BRAKE: stop and hold where the mode started
