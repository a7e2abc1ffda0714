"""ArduPilot Copter's fence, rally points and OA Dijkstra, as a mixin of
sim.autopilot.ardupilot.ArduCopterLogic.

* Fences (libraries/AC_Fence/AC_Fence.cpp, ArduCopter/fence.cpp): with
  FENCE_ENABLE 1, FENCE_TYPE picks them (1 max altitude above home at
  FENCE_ALT_MAX, 2 a circle of FENCE_RADIUS about home, 4 the uploaded
  inclusion / exclusion circles and polygons). A new breach while armed:
  landed -> disarm; more than 100 m outside (AC_FENCE_GIVE_UP_DISTANCE) -> LAND;
  else FENCE_ACTION: 0 report only, 1 RTL or LAND, 2 LAND, 3 SmartRTL or RTL
  or LAND, 4 BRAKE or LAND, 5 SmartRTL or LAND (the stand-in has no SmartRTL:
  3 is RTL, 5 is LAND). It says "<fences> fence breached", and "Fence breach
  cleared" once out.
* Pre-arm (AC_Fence::pre_arm_check): "Fences enabled, but none selected" when
  FENCE_ENABLE is 1 and no configured fence is present (an uploaded-zone type
  with nothing uploaded counts as absent); "Vehicle breaching <fences>".
* GUIDED refuses a position target inside the fence
  (ModeGuided::set_destination: check_destination_within_fence); the last
  target stays.
* OA (libraries/AC_Avoidance/AP_OAPathPlanner.cpp): the path planner is made
  at boot for the OA_TYPE then (init()); a later OA_TYPE of 2 or 3 without a
  reboot fails the pre-arm check "Dijkstra OA requires reboot" and plans
  nothing. With Dijkstra running and the uploaded zones enabled, RTL
  (a wpnav mode: BendyRuler docs "only applicable in AUTO, GUIDED, and RTL")
  flies sim.autopilot.geofence.Geofence.path_around its destination, keeping
  OA_MARGIN_MAX. GUIDED position targets use the position controller, not
  wpnav (GUID_OPTIONS bit 6 off), so no OA there: the companion plans itself.
* RTL goes to the closest rally point, or home (AP_Rally: RALLY_INCL_HOME,
  RALLY_LIMIT_KM; sim.autopilot.modes.FlightLogic.nearest_rally_or_home).
"""

from __future__ import annotations

import math

from sim.autopilot.modes import SEVERITY_NOTICE, Mode
from sim.physics.dynamics import QuadState

TYPE_ALT_MAX, TYPE_CIRCLE, TYPE_POLYGON = 1, 2, 4
GIVE_UP_M = 100.0                    # AC_FENCE_GIVE_UP_DISTANCE
FENCE_NAMES = ((TYPE_ALT_MAX, "Max Alt"), (TYPE_CIRCLE, "Circle"), (TYPE_POLYGON, "Polygon"))


class CopterFence:
    """Needs: params, fence, rally_ned, home_ned, armed, mode, say(), _landed(), _do_disarm(), set_mode()."""

    def _init_fence(self) -> None:
        self.oa_dijkstra = int(self.params["OA_TYPE"]) in (2, 3)      # made at boot only
        self._breaches = 0
        self.fence_refused_targets = 0

    # ---- what is enabled ---------------------------------------------------
    def _fences_on(self) -> int:
        """The bitmask of fences that are enabled and present."""
        if int(self.params["FENCE_ENABLE"]) != 1:
            return 0
        configured = int(self.params["FENCE_TYPE"])
        present = configured & (TYPE_ALT_MAX | TYPE_CIRCLE)
        if configured & TYPE_POLYGON and not self.fence.empty:
            present |= TYPE_POLYGON
        return present

    def _breached(self, state: QuadState) -> tuple[int, float]:
        """(bitmask of breached fences, the largest distance outside, m)."""
        on, home = self._fences_on(), self.home_ned or (0.0, 0.0, 0.0)
        breaches, worst = 0, 0.0
        if on & TYPE_ALT_MAX and home[2] - state.down_m >= self.params["FENCE_ALT_MAX"]:
            breaches, worst = breaches | TYPE_ALT_MAX, max(worst, home[2] - state.down_m - self.params["FENCE_ALT_MAX"])
        dist_home = math.hypot(state.north_m - home[0], state.east_m - home[1])
        if on & TYPE_CIRCLE and dist_home >= self.params["FENCE_RADIUS"]:
            breaches, worst = breaches | TYPE_CIRCLE, max(worst, dist_home - self.params["FENCE_RADIUS"])
        inside = self.fence.breach_m(state.north_m, state.east_m) if on & TYPE_POLYGON else 0.0
        if inside > 0:
            breaches, worst = breaches | TYPE_POLYGON, max(worst, inside)
        return breaches, worst

    # ---- checks -------------------------------------------------------------
    def fence_prearm_failure(self, state: QuadState) -> str | None:
        if int(self.params["OA_TYPE"]) in (2, 3) and not self.oa_dijkstra:
            return "PreArm: Dijkstra OA requires reboot"
        if int(self.params["FENCE_ENABLE"]) != 1:
            return None
        if not self._fences_on():
            return "PreArm: Fences enabled, but none selected"
        breaches, _ = self._breached(state)
        if breaches:
            return f"PreArm: Vehicle breaching {_names(breaches)}"
        return None

    def check_fence(self, now: float, state: QuadState) -> None:
        breaches, distance_m = self._breached(state)
        new = breaches & ~self._breaches
        cleared = self._breaches and not breaches
        self._breaches = breaches
        if cleared and not self._landed(state):
            self.say(SEVERITY_NOTICE, "Fence breach cleared")
        if not new or not self.armed:
            return
        self.say(SEVERITY_NOTICE, f"{_names(new)} breached")
        self.failsafes.append((now, "fence breached", f"{_names(new)} breached"))
        action = int(self.params["FENCE_ACTION"])
        if action == 0:
            return
        if self._landed(state):
            self._do_disarm(now, "Disarming motors: fence breach")
        elif distance_m > GIVE_UP_M or action in (2, 5):
            self.set_mode(now, state, Mode.LAND)
        elif action == 4:
            if not self.set_mode(now, state, Mode.BRAKE).accepted:
                self.set_mode(now, state, Mode.LAND)
        elif not self.set_mode(now, state, Mode.RTL).accepted:      # 1, 3
            self.set_mode(now, state, Mode.LAND)

    def target_outside_fence(self, north_m: float | None, east_m: float | None) -> bool:
        """ModeGuided::set_destination's check: a destination inside an exclusion zone is refused."""
        if north_m is None or east_m is None or not self._fences_on() & TYPE_POLYGON:
            return False
        return self.fence.breach_m(north_m, east_m) > 0

    # ---- RTL ----------------------------------------------------------------
    def return_destination(self, state: QuadState) -> tuple[float, float]:
        limit_km = self.params["RALLY_LIMIT_KM"]
        return self.nearest_rally_or_home(state, include_home=int(self.params["RALLY_INCL_HOME"]) == 1,
                                          limit_m=limit_km * 1000.0 if limit_km > 0 else math.inf)

    def return_path(self, start: tuple[float, float], dest: tuple[float, float]) -> list[tuple[float, float]]:
        if not self.oa_dijkstra or not self._fences_on() & TYPE_POLYGON:
            return [dest]
        return self.fence.path_around(start, dest, self.params["OA_MARGIN_MAX"])


def _names(breaches: int) -> str:
    names = [name for bit, name in FENCE_NAMES if breaches & bit]
    return (", ".join(names[:-1]) + " and " + names[-1] if len(names) > 1 else names[0]) + \
        (" fences" if len(names) > 1 else " fence")
