"""What differs between PX4 and ArduPilot Copter, for the node.

Each flavor answers: is the autopilot in the mode we command in, which
commands engage / take off / finish, and which telemetry to ask for. The node
judges every mode change by the next HEARTBEAT, never by a COMMAND_ACK: real
PX4 acks DO_SET_MODE twice (the MAVLink layer's ACCEPTED, then the
commander's answer), so an ACK says little.

Contracts (research/mission-anchors.md §1–2, with their sources):
* PX4 OFFBOARD = custom main mode 6, requested with MAV_CMD_DO_SET_MODE
  (1, 6, 0); PX4 enables it only after > 1 s of setpoints (docs.px4.io
  v1.16 flight_modes/offboard), so the stream runs before the request.
  HOLD = (4, 3), LAND = (4, 6), RTL = (4, 5) (px4_custom_mode.h).
* Hand-overs (`final`): the mode the vehicle is left in when the companion
  stops commanding, one table per flavor (_PX4_FINAL, _COPTER_FINAL). `hold`
  must keep position and altitude with no pilot at the sticks: PX4
  AUTO.LOITER (Hold: hovers where it is, at its altitude; docs.px4.io
  flight_modes_mc/hold); ArduPilot BRAKE, not LOITER: LOITER
  flies the pilot's throttle stick, and with no RC it descended 35 m and
  landed under the drone on real Copter 4.7 SITL, where BRAKE holds zero
  velocity and zero climb rate and takes no pilot input
  (ArduCopter/mode_brake.cpp, ardupilot.org/copter/docs/brake-mode.html).
* ArduPilot Copter GUIDED = 4, LOITER 5, RTL 6, LAND 9, BRAKE 17; NAV_TAKEOFF only
  when armed in GUIDED, straight after arming (DISARM_DELAY 10 s);
  position targets are relative to the EKF origin (ardupilot.org dev docs,
  copter-commands-in-guided-mode).
"""

from __future__ import annotations

from companion.core.messages import Command
from companion.core.telemetry import CopterMode, Heartbeat, Px4AutoSubMode, Px4MainMode

# MAV_CMD and message ids (common.xml).
MAV_CMD_NAV_TAKEOFF = 22
MAV_CMD_DO_SET_MODE = 176
MAV_CMD_COMPONENT_ARM_DISARM = 400
MAV_CMD_SET_MESSAGE_INTERVAL = 511
MAV_CMD_REQUEST_MESSAGE = 512
MSG_ATTITUDE = 30
MSG_LOCAL_POSITION_NED = 32
MSG_GPS_GLOBAL_ORIGIN = 49
MSG_HOME_POSITION = 242
MAV_MODE_FLAG_CUSTOM_MODE_ENABLED = 1

# Telemetry the node needs, and how often (Hz). ArduPilot streams nothing
# until asked; PX4 may refuse on its API port, where it already streams.
STREAMS_HZ = ((MSG_LOCAL_POSITION_NED, 30.0), (MSG_ATTITUDE, 10.0))


class Flavor:
    """The interface; Px4 and ArduCopter implement it."""
    name = ""
    command_mode = ""     # the mode the companion commands in, as a pilot selects it

    def in_command_mode(self, hb: Heartbeat) -> bool:
        raise NotImplementedError

    def mode_name(self, hb: Heartbeat) -> str:
        raise NotImplementedError

    def engage(self) -> Command:
        raise NotImplementedError

    def final(self, action: str) -> Command:
        raise NotImplementedError

    def in_final_mode(self, hb: Heartbeat, action: str) -> bool:
        raise NotImplementedError

    @property
    def streams_before_engage(self) -> bool:
        """PX4 must see setpoints before it accepts OFFBOARD."""
        return False

    @property
    def takeoff_by_command(self) -> bool:
        """ArduPilot climbs with NAV_TAKEOFF; PX4 climbs on our setpoints."""
        return False

    def arm(self) -> Command:
        return Command(MAV_CMD_COMPONENT_ARM_DISARM, (1.0,))

    def takeoff(self, altitude_m: float) -> Command:
        nan = float("nan")
        return Command(MAV_CMD_NAV_TAKEOFF, (0.0, 0.0, 0.0, nan, nan, nan, altitude_m))

    def stream_requests(self) -> list[Command]:
        return [Command(MAV_CMD_SET_MESSAGE_INTERVAL, (float(msg), 1e6 / hz)) for msg, hz in STREAMS_HZ]

    def origin_requests(self) -> list[Command]:
        return [Command(MAV_CMD_REQUEST_MESSAGE, (float(MSG_HOME_POSITION),)),
                Command(MAV_CMD_REQUEST_MESSAGE, (float(MSG_GPS_GLOBAL_ORIGIN),))]


_PX4_FINAL = {"hold": Px4AutoSubMode.LOITER, "land": Px4AutoSubMode.LAND, "rtl": Px4AutoSubMode.RTL}
_PX4_NAMES = {(Px4MainMode.AUTO, sub): sub.name for sub in Px4AutoSubMode}


class Px4(Flavor):
    name = "px4"
    command_mode = "OFFBOARD"

    def in_command_mode(self, hb: Heartbeat) -> bool:
        return hb.px4_main_mode == Px4MainMode.OFFBOARD

    def mode_name(self, hb: Heartbeat) -> str:
        main, sub = hb.px4_main_mode, hb.px4_sub_mode
        if main == Px4MainMode.AUTO and sub is not None and sub in Px4AutoSubMode._value2member_map_:
            return f"AUTO.{Px4AutoSubMode(sub).name}"
        if main is not None and main in Px4MainMode._value2member_map_:
            return Px4MainMode(main).name
        return f"main {main}"

    def engage(self) -> Command:
        return _set_mode(Px4MainMode.OFFBOARD, 0)

    def final(self, action: str) -> Command:
        return _set_mode(Px4MainMode.AUTO, _PX4_FINAL[action])

    def in_final_mode(self, hb: Heartbeat, action: str) -> bool:
        return hb.px4_main_mode == Px4MainMode.AUTO and hb.px4_sub_mode == _PX4_FINAL[action]

    @property
    def streams_before_engage(self) -> bool:
        return True


_COPTER_FINAL = {"hold": CopterMode.BRAKE, "land": CopterMode.LAND, "rtl": CopterMode.RTL}


class ArduCopter(Flavor):
    name = "ardupilot"
    command_mode = "GUIDED"

    def in_command_mode(self, hb: Heartbeat) -> bool:
        return hb.copter_mode == CopterMode.GUIDED

    def mode_name(self, hb: Heartbeat) -> str:
        mode = hb.copter_mode
        if mode is not None and mode in CopterMode._value2member_map_:
            return CopterMode(mode).name
        return f"mode {mode}"

    def engage(self) -> Command:
        return _set_mode(CopterMode.GUIDED)

    def final(self, action: str) -> Command:
        return _set_mode(_COPTER_FINAL[action])

    def in_final_mode(self, hb: Heartbeat, action: str) -> bool:
        return hb.copter_mode == _COPTER_FINAL[action]

    @property
    def takeoff_by_command(self) -> bool:
        return True


def _set_mode(main: int, sub: int | None = None) -> Command:
    params = (float(MAV_MODE_FLAG_CUSTOM_MODE_ENABLED), float(main))
    return Command(MAV_CMD_DO_SET_MODE, params + ((float(sub),) if sub is not None else ()))


def flavor_for(hb: Heartbeat) -> Flavor | None:
    """The flavor of an autopilot HEARTBEAT, or None if we don't fly it."""
    if hb.is_px4:
        return Px4()
    if hb.is_ardupilot:
        return ArduCopter()
    return None
