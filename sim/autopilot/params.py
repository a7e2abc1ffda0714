"""The stand-in autopilot's parameters, per flavor, as the PARAM protocol sees them.

Names, defaults and meanings follow the real firmware so a client that reads or
sets a parameter on PX4 or ArduPilot finds it here with the same effect:

* PX4: `PX4/PX4-Autopilot:src/modules/commander/commander_params.c`
  (COM_OF_LOSS_T 1.0 s, COM_OBL_RC_ACT 0 = Position, COM_DISARM_PRFLT 10 s,
  COM_DISARM_LAND 2 s, COM_FAIL_ACT_T 5 s), navigator params (NAV_RCL_ACT 2 =
  Return, MIS_TAKEOFF_ALT 2.5 m, RTL_RETURN_ALT 60 m, RTL_DESCEND_ALT 30 m,
  RTL_TYPE 0, RTL_CONE_ANG 45, GF_ACTION 2 = Hold: geofence_params.yaml),
  mc_pos_control params (MPC_XY_VEL_MAX 12, MPC_Z_VEL_MAX_UP 3, MPC_Z_VEL_MAX_DN 1.5,
  MPC_LAND_SPEED 0.7); docs.px4.io/main/en/advanced_config/parameter_reference.
* ArduPilot Copter: `ArduPilot/ardupilot:ArduCopter/Parameters.cpp`
  (DISARM_DELAY 10 s, GUID_TIMEOUT 3 s, RTL_ALT 1500 cm, LAND_SPEED 50 cm/s,
  WPNAV_SPEED 1000 cm/s, WPNAV_SPEED_UP 250 cm/s, WPNAV_SPEED_DN 150 cm/s,
  FS_GCS_ENABLE 0), libraries/AC_Fence/AC_Fence.cpp (FENCE_ENABLE 0, FENCE_TYPE 7,
  FENCE_ACTION 1, FENCE_ALT_MAX 100 m, FENCE_RADIUS 300 m, FENCE_MARGIN 2 m),
  libraries/AC_Avoidance/AP_OAPathPlanner.cpp (OA_TYPE 0, OA_MARGIN_MAX 5 m),
  libraries/AP_Rally/AP_Rally.cpp (RALLY_LIMIT_KM 0.3, RALLY_INCL_HOME 1).

`SIM_*` parameters belong to the stand-in itself (how fast its estimator
settles, which documented quirks to emulate); real autopilots do not have them.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

log = logging.getLogger(__name__)

# MAV_PARAM_TYPE values (common.xml)
PARAM_TYPE_INT32 = 6
PARAM_TYPE_REAL32 = 9


@dataclass(frozen=True)
class ParamSpec:
    name: str
    default: float
    param_type: int = PARAM_TYPE_REAL32
    min_value: float = -math.inf
    max_value: float = math.inf
    doc: str = ""


def _f(name, default, lo=-math.inf, hi=math.inf, doc=""):
    return ParamSpec(name, float(default), PARAM_TYPE_REAL32, lo, hi, doc)


def _i(name, default, lo=-2**31, hi=2**31 - 1, doc=""):
    return ParamSpec(name, float(default), PARAM_TYPE_INT32, lo, hi, doc)


PX4_PARAMS: tuple[ParamSpec, ...] = (
    _f("COM_OF_LOSS_T", 1.0, 0.0, 60.0, "offboard loss timeout, s"),
    _i("COM_OBL_RC_ACT", 0, 0, 7,
       "offboard loss action: 0 Position 1 Altitude 2 Manual 3 Return 4 Land 5 Hold "
       "6 Terminate 7 Disarm; 0-2 need RC, so without RC the RC-loss action "
       "NAV_RCL_ACT runs (PX4 PR #26289, v1.17)"),
    _i("NAV_RCL_ACT", 2, 0, 6, "RC loss action: 1 Hold 2 Return 3 Land 5 Terminate 6 Disarm"),
    _f("COM_FAIL_ACT_T", 5.0, 0.0, 25.0, "failsafe: hold this long before the action, s (never for offboard loss)"),
    _f("COM_DISARM_PRFLT", 10.0, -1.0, 20.0, "auto-disarm if no takeoff after arming, s (<0 off)"),
    _f("COM_DISARM_LAND", 2.0, -1.0, 20.0, "auto-disarm after landing, s (<0 off)"),
    _f("MIS_TAKEOFF_ALT", 2.5, 0.0, 80.0, "takeoff altitude above home, m"),
    _f("RTL_RETURN_ALT", 60.0, 0.0, 150.0, "return altitude above home, m"),
    _f("RTL_DESCEND_ALT", 30.0, 2.0, 500.0, "RTL: slow descent below this altitude, m"),
    _f("RTL_LAND_DELAY", 0.0, -1.0, 300.0, "RTL: hover at descend altitude before landing, s"),
    _i("RTL_CONE_ANG", 45, 0, 90, "return altitude cone half-angle above the destination, deg (0: always "
       "RTL_RETURN_ALT; rtl_params)"),
    _i("RTL_TYPE", 0, 0, 3, "return type: 0 closest of home and the rally (safe) points, direct "
       "(docs.px4.io flight_modes_mc/return; 1-3 are not flown by the stand-in)"),
    _i("GF_ACTION", 2, 0, 5, "geofence breach action: 0 None 1 Warning 2 Hold 3 Return 4 Terminate 5 Land "
       "(navigator/geofence_params, default Hold since v1.14)"),
    _f("MPC_XY_VEL_MAX", 12.0, 0.0, 20.0, "max horizontal speed, m/s"),
    _f("MPC_XY_CRUISE", 5.0, 3.0, 20.0, "auto-mode horizontal speed, m/s"),
    _f("MPC_Z_VEL_MAX_UP", 3.0, 0.5, 8.0, "max climb rate, m/s"),
    _f("MPC_Z_VEL_MAX_DN", 1.5, 0.5, 4.0, "max descent rate, m/s"),
    _f("MPC_LAND_SPEED", 0.7, 0.6, 4.0, "landing descent rate, m/s"),
    _f("MPC_TKO_SPEED", 1.5, 1.0, 5.0, "takeoff climb rate, m/s"),
    _i("MAV_SYS_ID", 1, 1, 250, "MAVLink system id"),
    _f("SIM_EKF_READY_T", 5.0, 0.0, 120.0,
       "stand-in: seconds after boot until the estimator has a position (arming refused before)"),
    _f("SIM_OFB_WARM_T", 1.0, 0.0, 10.0,
       "stand-in: setpoints must have streamed this long before OFFBOARD is accepted "
       "(docs.px4.io v1.16 offboard: 'only after receiving the signal for more than a second')"),
    _i("SIM_SETMODE_ACKS", 1, 1, 2,
       "stand-in: COMMAND_ACKs per DO_SET_MODE: 1 = the commander's (what mavlink_receiver.cpp "
       "does), 2 = an extra ACCEPTED from the MAVLink layer first"),
)

ARDUPILOT_PARAMS: tuple[ParamSpec, ...] = (
    _f("DISARM_DELAY", 10.0, 0.0, 127.0, "auto-disarm when landed this long, s (0 off)"),
    _f("GUID_TIMEOUT", 3.0, 0.1, 5.0, "guided velocity/accel target timeout, s"),
    _f("RTL_ALT", 1500.0, 200.0, 300000.0, "RTL altitude above home, cm"),
    _f("RTL_ALT_FINAL", 0.0, 0.0, 1000.0, "RTL final altitude, cm (0 = land)"),
    _f("RTL_LOIT_TIME", 5000.0, 0.0, 60000.0, "RTL loiter over home before landing, ms"),
    _f("LAND_SPEED", 50.0, 30.0, 200.0, "final landing descent rate, cm/s"),
    _f("LAND_SPEED_HIGH", 0.0, 0.0, 500.0, "landing descent rate above LAND_ALT_LOW, cm/s (0 = WPNAV_SPEED_DN)"),
    _f("WPNAV_SPEED", 1000.0, 20.0, 2000.0, "horizontal auto speed, cm/s"),
    _f("WPNAV_SPEED_UP", 250.0, 10.0, 1000.0, "auto climb rate, cm/s"),
    _f("WPNAV_SPEED_DN", 150.0, 10.0, 500.0, "auto descent rate, cm/s"),
    _f("PILOT_SPEED_UP", 250.0, 50.0, 500.0, "pilot climb rate, cm/s"),
    _f("PILOT_SPEED_DN", 0.0, 0.0, 500.0, "pilot descent rate, cm/s (0 = PILOT_SPEED_UP)"),
    _i("SYSID_THISMAV", 1, 1, 255, "MAVLink system id"),
    _i("SYSID_MYGCS", 255, 1, 255, "the GCS whose HEARTBEATs the GCS failsafe watches"),
    _i("FS_GCS_ENABLE", 0, 0, 7, "GCS failsafe: 0 off 1 RTL 3 SmartRTL/RTL 4 SmartRTL/Land 5 Land 7 Brake/Land "
       "(not flown by the stand-in)"),
    _i("FENCE_ENABLE", 0, 0, 1, "fence on (libraries/AC_Fence/AC_Fence.cpp)"),
    _i("FENCE_TYPE", 7, 0, 15, "bitmask: 1 max altitude, 2 circle about home, 4 inclusion/exclusion "
       "circles and polygons, 8 min altitude"),
    _i("FENCE_ACTION", 1, 0, 5, "breach: 0 report 1 RTL or Land 2 Land 3 SmartRTL/RTL/Land 4 Brake or Land "
       "5 SmartRTL or Land"),
    _f("FENCE_ALT_MAX", 100.0, 10.0, 1000.0, "max altitude fence above home, m"),
    _f("FENCE_RADIUS", 300.0, 30.0, 10000.0, "circle fence about home, m"),
    _f("FENCE_MARGIN", 2.0, 1.0, 10.0, "distance to keep from a fence, m"),
    _i("OA_TYPE", 0, 0, 3, "path planning: 0 off 1 BendyRuler 2 Dijkstra 3 both; read at boot "
       "(AP_OAPathPlanner::init), a change needs a reboot: 'PreArm: Dijkstra OA requires reboot'"),
    _f("OA_MARGIN_MAX", 5.0, 0.1, 100.0, "OA: distance to keep from fences and stay-out zones, m"),
    _f("RALLY_LIMIT_KM", 0.3, 0.0, 100.0, "rally points farther than this are ignored when home is closer, km "
       "(0: always the closest; libraries/AP_Rally/AP_Rally.cpp, Copter default 0.3)"),
    _i("RALLY_INCL_HOME", 1, 0, 1, "home counts as a rally point for RTL"),
    _f("SIM_EKF_READY_T", 5.0, 0.0, 120.0,
       "stand-in: seconds after boot until the EKF origin is set (real SITL ~40 s)"),
)


class ParamStore:
    """The live parameter table of one autopilot: ordered, typed, bounded."""

    def __init__(self, specs: tuple[ParamSpec, ...], overrides: dict[str, float] | None = None):
        self._specs = {spec.name: spec for spec in specs}
        self._order = [spec.name for spec in specs]
        self._values = {spec.name: spec.default for spec in specs}
        for name, value in (overrides or {}).items():
            if not self.set(name, value):
                raise KeyError(f"unknown or out-of-range parameter {name}={value!r}")

    def __len__(self) -> int:
        return len(self._order)

    def __contains__(self, name: str) -> bool:
        return name in self._specs

    def __getitem__(self, name: str) -> float:
        return self._values[name]

    def names(self) -> list[str]:
        return list(self._order)

    def index_of(self, name: str) -> int:
        return self._order.index(name)

    def name_at(self, index: int) -> str | None:
        return self._order[index] if 0 <= index < len(self._order) else None

    def spec(self, name: str) -> ParamSpec:
        return self._specs[name]

    def set(self, name: str, value: float) -> bool:
        """Set a parameter; False (and unchanged) if unknown, non-finite or out of range."""
        spec = self._specs.get(name)
        if spec is None:
            return False
        try:
            value = float(value)
        except (TypeError, ValueError):
            return False
        if not math.isfinite(value) or not spec.min_value <= value <= spec.max_value:
            log.info("rejected %s=%r (range %s..%s)", name, value, spec.min_value, spec.max_value)
            return False
        if spec.param_type == PARAM_TYPE_INT32:
            value = float(round(value))
        self._values[name] = value
        return True


def params_for(flavor: str, overrides: dict[str, float] | None = None) -> ParamStore:
    """The parameter table for 'px4' or 'ardupilot', with scenario overrides applied."""
    if flavor == "px4":
        return ParamStore(PX4_PARAMS, overrides)
    if flavor == "ardupilot":
        return ParamStore(ARDUPILOT_PARAMS, overrides)
    raise ValueError(f"unknown autopilot flavor {flavor!r} (px4 or ardupilot)")
