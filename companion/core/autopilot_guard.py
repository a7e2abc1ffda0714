"""What the companion writes into the autopilot, per flavor: the one table.

While the companion flies, the autopilot's own failsafes are set so that a
companion that dies silently (SIGKILL, power, a hung process) leaves a
vehicle that keeps out of every keep-out on its own. companion.core.guard
carries this out through the parameter and mission protocols; every value
is read first and restored on a clean hand-back. `TABLE[flavor]` lists the
parameters; the fence and rally points are companion.core.fence_plan's.

PX4 (v1.14-v1.17):
* COM_OBL_RC_ACT = 5 Hold. The offboard-loss action is a mode fallback
  (commander/failsafe/failsafe.cpp checkModeFallback, fromOffboardLossActParam),
  applied at once after COM_OF_LOSS_T; 5 = Hold (NAVIGATION_STATE_AUTO_LOITER).
  The default 0 (Position) needs RC; without RC PX4 v1.17 takes NAV_RCL_ACT
  instead (failsafe.cpp: manual_control_signal_lost && manualControlFallbackAction),
  Return by default: straight home at RTL_RETURN_ALT, over whatever lies there.
* NAV_RCL_ACT = 1 Hold: the same fallback if COM_OBL_RC_ACT is refused or
  kept at 0-2, and a real RC loss (after RC was seen: _manual_control_lost_at_arming)
  holds rather than returning across the animals. Costs the pilot an RC-loss
  Return while the companion flies; restored at hand-back.
* GF_ACTION = 2 Hold (geofence_params: 0 None 1 Warning 2 Hold 3 Return ...):
  a breach of an uploaded exclusion zone holds (failsafe.cpp fromGfActParam,
  cannot be deferred; a failsafe Return, more severe, is not stopped by it).
  GF_PREDICT is left alone: "EXPERIMENTAL ... known for causing flyaways"
  (v1.14 geofence_params.c).
* RTL_TYPE = 0: Return goes to the closest of home and the rally ("safe")
  points, direct (docs.px4.io flight_modes_mc/return), so our rally points count.
* RTL_RETURN_ALT (m above home): raised above the lid of every species seen
  that may be overflown (return_altitude_m), never lowered; RTL_CONE_ANG = 0:
  the default 45 deg cone above the destination cuts the climb to the distance
  from it (navigator rtl.cpp calculate_return_alt_from_cone_half_angle), so a
  return that starts 50 m from home would cross at 50 m, under a gull's lid.

ArduPilot Copter (4.x):
* Companion loss: nothing to write. GUIDED holds the last position target
  with no timeout (GUID_TIMEOUT is for velocity / acceleration targets;
  ArduCopter/mode_guided.cpp). FS_GCS_ENABLE 7 "Brake or Land" would react to
  a silent companion only with SYSID_MYGCS set to the companion's system id --
  the vehicle's own id here -- and would then no longer watch the real GCS
  (255): the operator's link-loss failsafe traded for what GUIDED already
  does. Left alone (weighed in the README).
* FENCE_TYPE = 4 (inclusion/exclusion circles and polygons; AC_Fence.cpp
  bitmask 1 max alt, 2 circle about home, 4 zones, 8 min alt): only our zones
  when the fence was off, original | 4 when it was on (its FENCE_RADIUS 300 m
  circle about home would end a survey beyond it).
* FENCE_ACTION = 4 Brake or Land (ArduCopter/fence.cpp: BRAKE, LAND if BRAKE
  cannot run; more than 100 m out: LAND).
* FENCE_ENABLE = 1, written only once a fence with items is up: with nothing
  present the pre-arm check fails, "Fences enabled, but none selected".
* RALLY_LIMIT_KM = 0 (always the closest rally point: the limit is there
  for "a leftover rally point from a different airfield", AP_Rally.cpp; ours
  are this flight's) and RALLY_INCL_HOME = 1 (home stays a candidate).
* RTL_ALT (cm above home): as RTL_RETURN_ALT.
* OA_TYPE is read, never written: ArduPilot makes its path planner at boot
  (AP_OAPathPlanner::init), and a new OA_TYPE without a reboot fails arming
  ("Dijkstra OA requires reboot"). At 2 (Dijkstra) or 3, RTL routes round our
  exclusion zones; otherwise the operator is told RTL flies straight.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from companion.core.species import Species

HOLD_PX4_OBL = 5         # COM_OBL_RC_ACT: 5 Hold
HOLD_PX4_RCL = 1         # NAV_RCL_ACT: 1 Hold
FENCE_TYPE_ZONES = 4     # FENCE_TYPE bit 2: inclusion/exclusion circles and polygons
FENCE_ACTION_BRAKE = 4   # FENCE_ACTION: 4 Brake or Land
OA_DIJKSTRA = (2, 3)     # OA_TYPE: 2 Dijkstra, 3 Dijkstra with BendyRuler


@dataclass(frozen=True)
class GuardParam:
    name: str
    value: float | None      # None: worked out from what is read (kind says how)
    feature: str             # the autopilot_guard config switch it belongs to
    kind: str = "fixed"      # fixed | return_alt | fence_type | after_fence | check
    scale: float = 1.0       # return_alt: the parameter's units per metre (ArduPilot RTL_ALT: cm)


TABLE: dict[str, tuple[GuardParam, ...]] = {
    "px4": (
        GuardParam("COM_OBL_RC_ACT", HOLD_PX4_OBL, "loss_action"),
        GuardParam("NAV_RCL_ACT", HOLD_PX4_RCL, "loss_action"),
        GuardParam("GF_ACTION", 2, "fence"),
        GuardParam("RTL_TYPE", 0, "rally"),
        GuardParam("RTL_RETURN_ALT", None, "return_altitude", "return_alt"),
        GuardParam("RTL_CONE_ANG", 0, "return_altitude"),
    ),
    "ardupilot": (
        GuardParam("FENCE_TYPE", None, "fence", "fence_type"),
        GuardParam("FENCE_ACTION", FENCE_ACTION_BRAKE, "fence"),
        GuardParam("FENCE_ENABLE", 1, "fence", "after_fence"),
        GuardParam("OA_TYPE", None, "fence", "check"),
        GuardParam("RALLY_LIMIT_KM", 0, "rally"),
        GuardParam("RALLY_INCL_HOME", 1, "rally"),
        GuardParam("RTL_ALT", None, "return_altitude", "return_alt", scale=100.0),
    ),
}


def params_for(flavor: str, features: Iterable[str]) -> tuple[GuardParam, ...]:
    on = set(features)
    return tuple(p for p in TABLE.get(flavor, ()) if p.feature in on)


def fence_type(original_type: float, fence_was_enabled: bool) -> float:
    """FENCE_TYPE to write: our zones, plus the fences already in use if it was on."""
    return float(int(original_type) | FENCE_TYPE_ZONES) if fence_was_enabled else float(FENCE_TYPE_ZONES)


def overflight_height_m(species: Species) -> float | None:
    """The height above the animal at and above which its keep-out no longer
    holds (Species.blocks_at is False), or None: never."""
    if species.sphere:
        return species.alert_radius_m
    if species.overflight_allowed and species.min_altitude_m is not None:
        return species.min_altitude_m
    return None


def return_altitude_m(seen: Iterable[Species], floor_m: float, cap_m: float,
                      margin_m: float) -> tuple[float, tuple[str, ...]]:
    """The return altitude above home for the species seen: above every lid that
    may be overflown (plus `margin_m`), never below `floor_m` (the autopilot's
    own value) nor above `cap_m`. Also the species whose lid the cap keeps it
    under (their keep-outs go into the fence instead). Flat ground assumed:
    animals at home's altitude."""
    altitude, capped = floor_m, []
    for species in seen:
        lid = overflight_height_m(species)
        if lid is None:
            continue
        if lid + margin_m > cap_m:
            capped.append(species.name)
        else:
            altitude = max(altitude, lid + margin_m)
    return altitude, tuple(sorted(set(capped)))
