"""Plain telemetry values the codec produces from autopilot messages.

These are what the companion's pure core consumes; nothing here knows about
pymavlink. Times are seconds on the sender's clock (the autopilot's boot
clock for `time_boot_ms` fields). Mode numbers are checked against:

* PX4 `src/modules/commander/px4_custom_mode.h`: `union px4_custom_mode
  { struct { uint16_t reserved; uint8_t main_mode; uint8_t sub_mode; };
  uint32_t data; }` -> on the little-endian wire custom_mode =
  main << 16 | sub << 24. Main modes MANUAL 1 .. OFFBOARD 6 .. STABILIZED 7;
  AUTO sub modes READY 1, TAKEOFF 2, LOITER 3 (Hold), MISSION 4, RTL 5, LAND 6.
* ArduPilot Copter mode numbers: pymavlink `mavutil.mode_mapping_acm`
  (STABILIZE 0, ALT_HOLD 2, AUTO 3, GUIDED 4, LOITER 5, RTL 6, LAND 9,
  POSHOLD 16, BRAKE 17, SMART_RTL 21).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from companion.core.frames import GeoOrigin

# MAVLink enum values we use (minimal.xml / common.xml), kept here so the core
# can compare without importing the generated dialect.
MAV_AUTOPILOT_GENERIC = 0
MAV_AUTOPILOT_ARDUPILOTMEGA = 3
MAV_AUTOPILOT_PX4 = 12
MAV_AUTOPILOT_INVALID = 8       # "No valid autopilot, e.g. a GCS or other MAVLink component"
MAV_TYPE_QUADROTOR = 2
MAV_TYPE_ONBOARD_CONTROLLER = 18
MAV_MODE_FLAG_CUSTOM_MODE_ENABLED = 1
MAV_MODE_FLAG_SAFETY_ARMED = 128
MAV_COMP_ID_AUTOPILOT1 = 1
MAV_COMP_ID_ONBOARD_COMPUTER = 191


class Px4MainMode(enum.IntEnum):
    MANUAL = 1
    ALTCTL = 2
    POSCTL = 3
    AUTO = 4
    ACRO = 5
    OFFBOARD = 6
    STABILIZED = 7
    RATTITUDE = 8
    SIMPLE = 9
    TERMINATION = 10


class Px4AutoSubMode(enum.IntEnum):
    READY = 1
    TAKEOFF = 2
    LOITER = 3      # shown as "Hold" in QGroundControl
    MISSION = 4
    RTL = 5
    LAND = 6
    FOLLOW_TARGET = 8
    PRECLAND = 9
    VTOL_TAKEOFF = 10


class CopterMode(enum.IntEnum):
    """ArduPilot Copter custom_mode numbers."""
    STABILIZE = 0
    ACRO = 1
    ALT_HOLD = 2
    AUTO = 3
    GUIDED = 4
    LOITER = 5
    RTL = 6
    CIRCLE = 7
    LAND = 9
    DRIFT = 11
    POSHOLD = 16
    BRAKE = 17
    SMART_RTL = 21


class LandedState(enum.IntEnum):
    """MAV_LANDED_STATE (common.xml)."""
    UNDEFINED = 0
    ON_GROUND = 1
    IN_AIR = 2
    TAKEOFF = 3
    LANDING = 4


def px4_custom_mode(main: int, sub: int = 0) -> int:
    """HEARTBEAT/SET_MODE custom_mode for a PX4 main/sub mode pair."""
    return ((int(main) & 0xFF) << 16) | ((int(sub) & 0xFF) << 24)


def px4_modes(custom_mode: int) -> tuple[int, int]:
    """(main, sub) from a PX4 custom_mode."""
    return (custom_mode >> 16) & 0xFF, (custom_mode >> 24) & 0xFF


@dataclass(frozen=True)
class Rejected:
    """A message that failed validation; the caller counts it and logs `reason`."""
    reason: str


@dataclass(frozen=True)
class Heartbeat:
    system_id: int
    component_id: int
    autopilot: int                  # MAV_AUTOPILOT
    vehicle_type: int               # MAV_TYPE
    base_mode: int
    custom_mode: int
    system_status: int              # MAV_STATE
    armed: bool
    px4_main_mode: int | None = None    # set when autopilot is PX4
    px4_sub_mode: int | None = None
    copter_mode: int | None = None      # ArduPilot custom_mode, set when autopilot is ArduPilot

    @property
    def is_px4(self) -> bool:
        return self.autopilot == MAV_AUTOPILOT_PX4

    @property
    def is_ardupilot(self) -> bool:
        return self.autopilot == MAV_AUTOPILOT_ARDUPILOTMEGA

    @property
    def is_autopilot(self) -> bool:
        return self.autopilot != MAV_AUTOPILOT_INVALID


@dataclass(frozen=True)
class GlobalPosition:
    """GLOBAL_POSITION_INT: WGS84 degrees, AMSL and relative-to-home altitude."""
    time_s: float
    lat_deg: float
    lon_deg: float
    alt_m: float
    relative_alt_m: float
    v_north_m_s: float
    v_east_m_s: float
    v_down_m_s: float


@dataclass(frozen=True)
class Attitude:
    time_s: float
    roll_rad: float
    pitch_rad: float
    yaw_rad: float
    yaw_rate_rad_s: float


@dataclass(frozen=True)
class ExtendedSysState:
    landed_state: LandedState
    vtol_state: int


@dataclass(frozen=True)
class GlobalOrigin:
    """GPS_GLOBAL_ORIGIN: where LOCAL_NED (0, 0, 0) is."""
    origin: GeoOrigin


@dataclass(frozen=True)
class HomePosition:
    """HOME_POSITION: home geodetic and its position in LOCAL_NED."""
    home: GeoOrigin
    north_m: float
    east_m: float
    down_m: float

    def ekf_origin(self) -> GeoOrigin:
        """The LOCAL_NED origin implied by home and home's local position.

        Projects back about home rather than about the (unknown) origin: the
        error is far below a metre for the few-km offsets autopilots produce.
        """
        lat, lon, alt = self.home.to_geodetic(-self.north_m, -self.east_m, -self.down_m)
        return GeoOrigin(float(lat), float(lon), float(alt))


@dataclass(frozen=True)
class CommandAck:
    command: int
    result: int                     # MAV_RESULT
    target_system: int
    target_component: int
    progress: int = 0
    result_param2: int = 0


@dataclass(frozen=True)
class StatusText:
    severity: int                   # MAV_SEVERITY (0 emergency .. 7 debug)
    text: str
    id: int = 0                     # non-zero: chunks of one long message share it
    chunk_seq: int = 0
