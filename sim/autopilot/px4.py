"""PX4's flight logic: commander's modes, arming and failsafes for a multicopter without RC.

PX4 (docs.px4.io/main/en/flight_modes/offboard.md, .../config/safety.md,
.../advanced_config/prearm_arm_disarm.md; PX4-Autopilot src/modules/commander):
* custom_mode packs main mode in bits 16-23, sub mode in 24-31
  (src/modules/commander/px4_custom_mode.h).
* OFFBOARD needs the offboard signal: a setpoint received within COM_OF_LOSS_T
  (HealthAndArmingChecks/checks/offboardCheck.cpp); the v1.14-v1.16 docs add
  "PX4 enables offboard control only after receiving the signal for more than
  a second" -- SIM_OFB_WARM_T (default 1 s) emulates that stricter rule.
* Offboard loss: after COM_OF_LOSS_T without a setpoint the COM_OBL_RC_ACT
  failsafe runs; its 0-2 (Position/Altitude/Manual) need RC, and with no RC
  PX4 v1.17 takes the RC-loss action NAV_RCL_ACT instead (PR #26289): Return
  by default, at once: the COM_FAIL_ACT_T (5 s) hold-first delay is armed
  only for failsafes added through CHECK_FAILSAFE with user takeover
  allowed (commander/failsafe/framework.cpp checkFailsafe), and offboard
  loss is a mode fallback (failsafe.cpp checkModeFallback,
  fromOffboardLossActParam), so it never holds first. Real PX4 v1.17
  without RC went to RTL about 1 s after the companion's last setpoint.
* Arming is refused until the estimator has a position; auto-disarm after
  COM_DISARM_PRFLT (10 s) without takeoff and COM_DISARM_LAND (2 s) after
  landing (prearm_arm_disarm.md).
* NAV_TAKEOFF (navigator/takeoff.cpp, Takeoff::set_takeoff_position): param7
  is an AMSL altitude; NaN climbs MIS_TAKEOFF_ALT above the current altitude
  ("Using default takeoff altitude"); a target below the vehicle becomes its
  own altitude, "Already higher than takeoff altitude" (critical), and nothing
  climbs -- MAVProxy's `takeoff 15` is 15 m AMSL. The commander leaves Takeoff
  for Hold only once airborne (Commander.cpp: isArmed() && !landed &&
  mission_result.finished), so a vehicle left on the ground stays in Takeoff
  until COM_DISARM_PRFLT disarms it (PX4 v1.17 SIH: acked, no climb, disarmed).
* RTL (RTL_TYPE 0, docs.px4.io flight_modes_mc/return) climbs to RTL_RETURN_ALT
  (less within the cone of half-angle RTL_CONE_ANG, default 45 deg, above the destination),
  flies straight to the closest of home and the uploaded rally ("safe") points,
  lands, disarms. No routing around the geofence (PX4 main's RTLPlanner
  geofence avoidance, CONFIG_NAVIGATOR_GEOFENCE_AVOIDANCE, is not modelled):
  the geofence action catches a breach on the way.
* Geofence (navigator_main.cpp geofence_breach_check, every 200 ms, GF_PREDICT
  off): inside an uploaded exclusion zone is a breach, and GF_ACTION runs
  (0 none, 1 warning, 2 Hold, 3 Return, 4 Terminate, 5 Land) as a failsafe
  that cannot be deferred (failsafe.cpp fromGfActParam) -- once per breach;
  a mode change clears it. The failsafe framework keeps the most severe
  active action (Hold < Return < Land < Terminate), so a breach during a
  failsafe Return does not stop it; during a Return the user chose, it does.
"""

from __future__ import annotations

import math

from sim.autopilot.modes import (
    ACCEPTED,
    DENIED,
    SEVERITY_CRITICAL,
    SEVERITY_INFO,
    TAKEOFF_REACHED_M,
    TEMPORARILY_REJECTED,
    Decision,
    FlightLogic,
    Mode,
    hold_at,
)
from sim.autopilot.params import ParamStore
from sim.physics.control_target import ControlTarget
from sim.physics.dynamics import QuadState


class Px4Logic(FlightLogic):
    """PX4 v1.14+ commander behaviour for a multicopter without RC."""
    DISARM_REFUSED = Decision(DENIED, "Disarming denied: not landed")
    DISARMED_TEXT = "Disarmed by external command"

    flavor = "px4"
    # main, sub (px4_custom_mode.h)
    MODE_NUMBERS = {
        Mode.MANUAL: (1, 0), Mode.ALTCTL: (2, 0), Mode.POSCTL: (3, 0), Mode.OFFBOARD: (6, 0),
        Mode.STABILIZE: (7, 0), Mode.TAKEOFF: (4, 2), Mode.HOLD: (4, 3), Mode.RTL: (4, 5),
        Mode.LAND: (4, 6),
    }
    NEEDS_POSITION = frozenset({Mode.POSCTL, Mode.OFFBOARD, Mode.TAKEOFF, Mode.HOLD, Mode.RTL,
                                Mode.LAND})
    NEEDS_RC = frozenset({Mode.MANUAL, Mode.ALTCTL, Mode.POSCTL, Mode.STABILIZE})
    armable_modes = frozenset({Mode.POSCTL, Mode.OFFBOARD, Mode.TAKEOFF, Mode.HOLD})
    # COM_OBL_RC_ACT / NAV_RCL_ACT values -> mode (None = disarm / terminate)
    OBL_ACTIONS = {0: Mode.POSCTL, 1: Mode.ALTCTL, 2: Mode.MANUAL, 3: Mode.RTL, 4: Mode.LAND,
                   5: Mode.HOLD, 6: "terminate", 7: "disarm"}
    RCL_ACTIONS = {0: Mode.HOLD, 1: Mode.HOLD, 2: Mode.RTL, 3: Mode.LAND, 5: "terminate", 6: "disarm"}
    GF_ACTIONS = {0: None, 1: "warn", 2: Mode.HOLD, 3: Mode.RTL, 4: "terminate", 5: Mode.LAND}
    SEVERITY = {Mode.HOLD: 1, Mode.RTL: 2, Mode.LAND: 3, "disarm": 4, "terminate": 5}   # failsafe.h Action order
    FENCE_CHECK_S = 0.2             # navigator GEOFENCE_CHECK_INTERVAL_US

    def __init__(self, params: ParamStore):
        super().__init__(params, Mode.HOLD)
        self.last_setpoint_s: float | None = None
        self.stream_since_s: float | None = None
        self.offboard_target: ControlTarget | None = None
        self._taking_off = False
        self._takeoff_down_m = 0.0
        self._rtl_phase = "climb"
        self._rtl_phase_since = 0.0
        self.terminated = False
        self._failsafe_mode: Mode | None = None      # the mode a failsafe put us in (until a mode change)
        self._fence_breached = False
        self._next_fence_check_s = 0.0

    @staticmethod
    def pack_custom_mode(main: int, sub: int) -> int:
        return (main << 16) | (sub << 24)

    def custom_mode(self) -> int:
        main, sub = self.MODE_NUMBERS[self.mode]
        return self.pack_custom_mode(main, sub)

    def mode_from_numbers(self, main: int, sub: int) -> Mode | None:
        for mode, (m, s) in self.MODE_NUMBERS.items():
            if m == main and (s == sub or (main != 4 and sub == 0)):
                return mode
        if main == 4 and sub == 0:
            return None
        return None

    # --- offboard signal --------------------------------------------------------------
    def offboard_signal(self, now: float) -> bool:
        return self.last_setpoint_s is not None and \
            now - self.last_setpoint_s <= self.params["COM_OF_LOSS_T"]

    def external_setpoint(self, now: float, target: ControlTarget) -> None:
        """A valid SET_POSITION_TARGET_*: proof of life in any mode, flown only in OFFBOARD."""
        # A stream is unbroken while setpoints come at >= 2 Hz (offboard.md "proof of life").
        if self.last_setpoint_s is None or now - self.last_setpoint_s > 0.5:
            self.stream_since_s = now
        self.last_setpoint_s = now
        if self.mode == Mode.OFFBOARD:
            self.offboard_target = target
        elif self.offboard_target is None:
            self.offboard_target = target

    # --- requests ----------------------------------------------------------------------
    def arm(self, now: float, state: QuadState, force: bool = False) -> Decision:
        if self.armed:
            return Decision(ACCEPTED)
        if not force:
            if not self.estimator_ready(now):
                return Decision(TEMPORARILY_REJECTED,
                                "Arming denied: estimator not ready (no position yet)")
            if self.mode not in self.armable_modes:
                return Decision(TEMPORARILY_REJECTED,
                                f"Arming denied: not possible in {self.mode.value} mode")
            if self.mode == Mode.OFFBOARD and not self.offboard_signal(now):
                return Decision(TEMPORARILY_REJECTED, "Arming denied: no offboard signal")
        self._do_arm(now, state)
        self.say(SEVERITY_INFO, "Armed by external command")
        return Decision(ACCEPTED)

    def set_mode(self, now: float, state: QuadState, mode: Mode | None) -> Decision:
        if mode is None or mode not in self.MODE_NUMBERS:
            return Decision(DENIED, "Unsupported mode")
        if mode in self.NEEDS_POSITION and not self.estimator_ready(now):
            return Decision(TEMPORARILY_REJECTED, f"Switching to {mode.value} is currently not "
                            "possible: no position")
        if mode in self.NEEDS_RC:
            return Decision(TEMPORARILY_REJECTED,
                            f"Switching to {mode.value} is currently not possible: no RC")
        if mode == Mode.OFFBOARD:
            if not self.offboard_signal(now):
                return Decision(TEMPORARILY_REJECTED,
                                "Switching to Offboard is currently not possible: no setpoints")
            since = now if self.stream_since_s is None else self.stream_since_s
            if now - since < self.params["SIM_OFB_WARM_T"]:
                return Decision(TEMPORARILY_REJECTED,
                                "Switching to Offboard is currently not possible: stream too short")
        self._switch(now, state, mode)
        self._failsafe_mode = None          # the user's mode now
        return Decision(ACCEPTED)

    def takeoff(self, now: float, state: QuadState, altitude_amsl_m: float,
                home_amsl_m: float) -> Decision:
        if not self.estimator_ready(now):
            return Decision(TEMPORARILY_REJECTED, "Takeoff denied: no position")
        if math.isfinite(altitude_amsl_m):
            home_down = self.home_ned[2] if self.home_ned else state.down_m
            target_down = home_down - (altitude_amsl_m - home_amsl_m)
        else:
            target_down = state.down_m - self.params["MIS_TAKEOFF_ALT"]
            self.say(SEVERITY_INFO, f"Using default takeoff altitude: {self.params['MIS_TAKEOFF_ALT']:.1f} m")
        if target_down > state.down_m:
            target_down = state.down_m                      # PX4 does not go down
            self.say(SEVERITY_CRITICAL, "Already higher than takeoff altitude")
        self._switch(now, state, Mode.TAKEOFF)
        self._takeoff_down_m = target_down
        return Decision(ACCEPTED)

    def land(self, now: float, state: QuadState) -> Decision:
        return self.set_mode(now, state, Mode.LAND)

    def rtl(self, now: float, state: QuadState) -> Decision:
        return self.set_mode(now, state, Mode.RTL)

    def reposition(self, now: float, state: QuadState, north_m: float, east_m: float, down_m: float,
                   yaw_rad: float | None = None) -> Decision:
        """MAV_CMD_DO_REPOSITION: Hold mode, flying to (and then holding) a new point."""
        if not self.armed or self._landed(state):
            return Decision(TEMPORARILY_REJECTED, "Reposition denied: not flying")
        self._switch(now, state, Mode.HOLD)
        self._hold_goal = (north_m, east_m, down_m)
        if yaw_rad is not None:
            self._hold_target = hold_at(state, yaw_rad)
        return Decision(ACCEPTED)

    def _switch(self, now: float, state: QuadState, mode: Mode) -> None:
        self._last_now = now
        self._enter(mode, state)
        self._taking_off = mode == Mode.TAKEOFF

    # --- failsafe ----------------------------------------------------------------------
    def _resolve_offboard_loss_action(self):
        action = self.OBL_ACTIONS.get(int(self.params["COM_OBL_RC_ACT"]), Mode.RTL)
        if action in self.NEEDS_RC:     # no RC in the sim: the RC-loss action runs
            action = self.RCL_ACTIONS.get(int(self.params["NAV_RCL_ACT"]), Mode.RTL)
        return action

    def _trigger_failsafe(self, now: float, state: QuadState, what: str, action) -> None:
        name = action.value if isinstance(action, Mode) else action
        text = f"Failsafe: {what}, {name}"      # fits STATUSTEXT
        self.failsafes.append((now, f"{what}: {name}", text))
        self.say(SEVERITY_CRITICAL, text)
        self._apply_failsafe(now, state, action)

    def _apply_failsafe(self, now: float, state: QuadState, action) -> None:
        if action == "disarm":
            self._do_disarm(now, "Disarmed by failsafe")
        elif action == "terminate":
            self.terminated = True
            self._do_disarm(now, "Flight termination")
        else:
            self._switch(now, state, action)
            self._failsafe_mode = action

    # --- the periodic update -----------------------------------------------------------
    def update(self, now: float, state: QuadState, dt: float) -> ControlTarget | None:
        self._last_now = now
        if self.estimator_ready(now) and self.home_ned is None:
            self._set_home(state)
        self._track_landing(now, state)
        if self.mode == Mode.OFFBOARD and not self.offboard_signal(now):
            self._trigger_failsafe(now, state, "offboard control lost",
                                   self._resolve_offboard_loss_action())
        if now >= self._next_fence_check_s:
            self._next_fence_check_s = now + self.FENCE_CHECK_S
            self._check_geofence(now, state)
        self._auto_disarm(now, state)
        if not self.armed:
            return None
        return self._fly(now, state, dt)

    def _check_geofence(self, now: float, state: QuadState) -> None:
        breached = self.armed and not self._landed(state) and self.fence.breach_m(state.north_m, state.east_m) > 0
        new, self._fence_breached = breached and not self._fence_breached, breached
        action = self.GF_ACTIONS.get(int(self.params["GF_ACTION"]), "warn")
        if not new or action is None:
            return
        if action == "warn":
            self.say(SEVERITY_CRITICAL, "Geofence violated")
            return
        current = self._failsafe_mode if self._failsafe_mode == self.mode else None
        if current is not None and self.SEVERITY.get(current, 0) >= self.SEVERITY[action]:
            self.say(SEVERITY_CRITICAL, "Geofence violated")      # a more severe failsafe stays in charge
            return
        self._trigger_failsafe(now, state, "geofence breached", action)

    def return_destination(self, state: QuadState) -> tuple[float, float]:
        return self.nearest_rally_or_home(state)            # RTL_TYPE 0: home or the closest safe point

    def return_altitude_m(self, state: QuadState, return_alt_m: float, dest: tuple[float, float]) -> float:
        """RTL_RETURN_ALT, cut by the cone of half-angle RTL_CONE_ANG above the destination
        (navigator/rtl.cpp calculate_return_alt_from_cone_half_angle): nearer than the cone's
        edge the climb is only distance / tan(angle), at least 2 x NAV_ACC_RAD (2 m); 0 = no cone."""
        cone_deg = self.params["RTL_CONE_ANG"]
        if cone_deg <= 0:
            return return_alt_m
        distance = math.hypot(state.north_m - dest[0], state.east_m - dest[1])
        cone_alt = distance / math.tan(math.radians(min(max(cone_deg, 1.0), 89.0)))
        return min(return_alt_m, max(cone_alt, 2.0 * 2.0))

    def _auto_disarm(self, now: float, state: QuadState) -> None:
        if not self.armed or self.landed_since_s is None:
            return
        if not self.has_taken_off:
            limit = self.params["COM_DISARM_PRFLT"]
            if limit >= 0 and now - self.arm_time_s >= limit and not self._taking_off_now(state):
                self._do_disarm(now, "Disarmed by auto preflight disarming")
        else:
            limit = self.params["COM_DISARM_LAND"]
            if limit >= 0 and now - self.landed_since_s >= limit:
                self._do_disarm(now, "Disarmed by landing")

    def _taking_off_now(self, state: QuadState) -> bool:
        return self.mode == Mode.TAKEOFF and self._carrot is not None and \
            self._carrot.down_m < state.down_m - 0.05

    def _fly(self, now: float, state: QuadState, dt: float) -> ControlTarget | None:
        p = self.params
        mode = self.mode
        if mode == Mode.OFFBOARD:
            return self.offboard_target
        if mode == Mode.TAKEOFF:
            if self._landed(state) and self._takeoff_down_m > state.down_m - TAKEOFF_REACHED_M:
                return None     # nothing to climb to: idle on the ground, still in Takeoff
            carrot = self._carrot
            carrot.advance((carrot.north_m, carrot.east_m, self._takeoff_down_m), 0.0,
                           p["MPC_TKO_SPEED"], p["MPC_Z_VEL_MAX_DN"], dt)
            if abs(state.down_m - self._takeoff_down_m) < TAKEOFF_REACHED_M and not self._landed(state):
                self.say(SEVERITY_INFO, "Takeoff complete, holding")
                self._switch(now, state, Mode.HOLD)
                self._hold_target = ControlTarget(carrot.north_m, carrot.east_m, self._takeoff_down_m,
                                                 0.0, 0.0, 0.0, yaw_rad=self._hold_target.yaw_rad)
                return self._hold_target
            return carrot.target(self._hold_target.yaw_rad)
        if mode == Mode.LAND:
            if self._landed(state):
                return None
            return self._descend(state, dt, self._hold_target.north_m, self._hold_target.east_m,
                                 p["MPC_LAND_SPEED"], p["MPC_Z_VEL_MAX_DN"])
        if mode == Mode.RTL:
            if self._rtl_phase == "land" and self._landed(state):
                return None
            return self._fly_home(now, state, dt, p["RTL_RETURN_ALT"], p["MPC_XY_CRUISE"],
                                  p["MPC_Z_VEL_MAX_UP"], p["MPC_Z_VEL_MAX_DN"], p["MPC_LAND_SPEED"],
                                  max(p["RTL_LAND_DELAY"], 0.0))
        # HOLD, POSCTL (sticks centred): hold where the mode started; on the ground stay there
        if self._landed(state) and not self.has_taken_off:
            return None
        if mode == Mode.HOLD and self._hold_goal is not None:    # a DO_REPOSITION in progress
            self._carrot.advance(self._hold_goal, p["MPC_XY_CRUISE"], p["MPC_Z_VEL_MAX_UP"],
                                 p["MPC_Z_VEL_MAX_DN"], dt)
            return self._carrot.target(self._hold_target.yaw_rad)
        return self._hold_target
