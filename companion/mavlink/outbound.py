"""Values -> MAVLink messages to send: setpoints, commands, our heartbeat,
operator text, and ANIMAL_TRACK (what a detector sends).

Builders return message objects for `Codec.encode` and raise InvalidInput
for values the companion itself got wrong (non-finite numbers, too-long
text): those are bugs to surface, not packets to send.
"""

from __future__ import annotations

import math
from typing import TypeAlias

from companion.core.errors import InvalidInput
from companion.core.frames import GeoOrigin
from companion.core.messages import AnimalObservation, PositionFrame, Setpoint
from companion.core.telemetry import (
    MAV_AUTOPILOT_INVALID,
    MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
    MAV_TYPE_ONBOARD_CONTROLLER,
)
from companion.mavlink import dialect
from companion.mavlink.inbound import all_finite

# POSITION_TARGET_TYPEMASK (common.xml, message 84): bits say what to IGNORE.
# X/Y/Z 1/2/4, VX/VY/VZ 8/16/32, AX/AY/AZ 64/128/256, FORCE_SET 512,
# YAW 1024, YAW_RATE 2048. Position-only = 3576, as in the ArduPilot wiki
# (copter-commands-in-guided-mode) and PX4 offboard docs.
TYPEMASK_VX_IGNORE = 8
TYPEMASK_VY_IGNORE = 16
TYPEMASK_VZ_IGNORE = 32
TYPEMASK_ACCEL_IGNORE = 64 | 128 | 256
TYPEMASK_YAW_IGNORE = 1024
TYPEMASK_YAW_RATE_IGNORE = 2048

CommandLong: TypeAlias = dialect.MAVLink_command_long_message


# ---- AnimalObservation -> ANIMAL_TRACK ------------------------------------

def observation_to_animal_track(obs: AnimalObservation, *, frame: PositionFrame | None = None,
                                origin: GeoOrigin | None = None,
                                coasted: bool = False) -> dialect.MAVLink_animal_track_message:
    """AnimalObservation -> ANIMAL_TRACK (what a detector sends).

    `frame` defaults to the observation's own. A LOCAL_NED observation sent
    as GLOBAL_INT is projected about `origin`; a GLOBAL_INT observation
    carries lat/lon degrees in north_m/east_m and AMSL altitude in down_m.
    """
    frame = PositionFrame(obs.frame if frame is None else frame)
    values = (obs.time_s, obs.north_m, obs.east_m, obs.down_m, obs.v_north_m_s, obs.v_east_m_s,
              obs.v_down_m_s, obs.position_sigma_m, obs.velocity_sigma_m_s, obs.confidence)
    if not all_finite(*values) or obs.time_s < 0:
        raise InvalidInput("observation", obs, "needs finite values and time_s >= 0")
    species = obs.species.encode("ascii")
    if len(species) > 24:
        raise InvalidInput("species", obs.species, "longer than 24 characters")
    x = y = z = alt = 0.0
    lat = lon = 0
    if frame == PositionFrame.LOCAL_NED:
        if obs.frame != PositionFrame.LOCAL_NED:
            raise InvalidInput("frame", frame, "cannot send a GLOBAL_INT observation as LOCAL_NED")
        x, y, z = obs.north_m, obs.east_m, obs.down_m
    elif obs.frame == PositionFrame.GLOBAL_INT:
        lat, lon, alt = round(obs.north_m * 1e7), round(obs.east_m * 1e7), obs.down_m
    else:
        if origin is None:
            raise InvalidInput("origin", None, "needed to send a LOCAL_NED observation as GLOBAL_INT")
        lat_deg, lon_deg, alt = origin.to_geodetic(obs.north_m, obs.east_m, obs.down_m)
        lat, lon = round(float(lat_deg) * 1e7), round(float(lon_deg) * 1e7)
    flags = (dialect.ANIMAL_TRACK_FLAGS_LOST if obs.lost else 0) | \
            (dialect.ANIMAL_TRACK_FLAGS_COASTED if coasted else 0)
    return dialect.MAVLink_animal_track_message(
        round(obs.time_s * 1e6), obs.track_id, species, int(frame), x, y, z, lat, lon, float(alt),
        obs.v_north_m_s, obs.v_east_m_s, obs.v_down_m_s, obs.position_sigma_m,
        obs.velocity_sigma_m_s, obs.confidence, obs.alert_radius_override_m or 0.0, flags)


# ---- Setpoint -> SET_POSITION_TARGET_LOCAL_NED ----------------------------

def setpoint_type_mask(sp: Setpoint) -> int:
    """Ignore bits for `sp`: position always used, acceleration never,
    each velocity axis / yaw / yaw rate ignored when it is None."""
    mask = TYPEMASK_ACCEL_IGNORE
    mask |= TYPEMASK_VX_IGNORE if sp.v_north_m_s is None else 0
    mask |= TYPEMASK_VY_IGNORE if sp.v_east_m_s is None else 0
    mask |= TYPEMASK_VZ_IGNORE if sp.v_down_m_s is None else 0
    mask |= TYPEMASK_YAW_IGNORE if sp.yaw_rad is None else 0
    mask |= TYPEMASK_YAW_RATE_IGNORE if sp.yaw_rate_rad_s is None else 0
    return mask


def setpoint_to_message(sp: Setpoint, target_system: int,
                        target_component: int = 1) -> dialect.MAVLink_set_position_target_local_ned_message:
    """SET_POSITION_TARGET_LOCAL_NED in MAV_FRAME_LOCAL_NED with finite numbers
    in every field: old PX4 dropped the whole message if any field was NaN
    (mavlink_receiver.cpp, values_finite check), so ignored fields carry 0."""
    fields = [sp.north_m, sp.east_m, sp.down_m, sp.v_north_m_s, sp.v_east_m_s, sp.v_down_m_s,
              sp.yaw_rad, sp.yaw_rate_rad_s]
    values = [0.0 if v is None else float(v) for v in fields]
    if not all_finite(*values, sp.time_s):
        raise InvalidInput("setpoint", sp, "non-finite value")
    n, e, d, vn, ve, vd, yaw, yaw_rate = values
    time_boot_ms = int(sp.time_s * 1000) & 0xFFFFFFFF
    return dialect.MAVLink_set_position_target_local_ned_message(
        time_boot_ms, target_system, target_component, dialect.MAV_FRAME_LOCAL_NED,
        setpoint_type_mask(sp), n, e, d, vn, ve, vd, 0.0, 0.0, 0.0, yaw, yaw_rate)


# ---- command builders -----------------------------------------------------

def command_long(target_system: int, target_component: int, command: int, *params: float,
                 confirmation: int = 0) -> CommandLong:
    """COMMAND_LONG with up to 7 params (missing ones are 0)."""
    if len(params) > 7:
        raise InvalidInput("params", params, "COMMAND_LONG has 7 params")
    p = [float(v) for v in params] + [0.0] * (7 - len(params))
    return dialect.MAVLink_command_long_message(target_system, target_component, command,
                                                confirmation, *p)


def set_message_interval(target_system: int, target_component: int, message_id: int,
                         rate_hz: float) -> CommandLong:
    """MAV_CMD_SET_MESSAGE_INTERVAL (511): param1 message id, param2 interval
    in us; -1 disables (common.xml). rate_hz 0 disables the stream."""
    if rate_hz < 0 or not math.isfinite(rate_hz):
        raise InvalidInput("rate_hz", rate_hz, "must be >= 0")
    interval_us = -1.0 if rate_hz == 0 else 1e6 / rate_hz
    return command_long(target_system, target_component, dialect.MAV_CMD_SET_MESSAGE_INTERVAL,
                        message_id, interval_us)


def request_message(target_system: int, target_component: int, message_id: int) -> CommandLong:
    """MAV_CMD_REQUEST_MESSAGE (512): one instance of `message_id`."""
    return command_long(target_system, target_component, dialect.MAV_CMD_REQUEST_MESSAGE, message_id)


def do_set_mode_px4(target_system: int, target_component: int, main: int, sub: int = 0) -> CommandLong:
    """MAV_CMD_DO_SET_MODE (176): param1 MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
    param2 custom main mode, param3 sub mode (common.xml; PX4
    mavlink_receiver.cpp maps SET_MODE to the same params; pymavlink
    set_mode_px4 sends (1, 6, 0) for OFFBOARD)."""
    return command_long(target_system, target_component, dialect.MAV_CMD_DO_SET_MODE,
                        MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, main, sub)


def do_set_mode_ardupilot(target_system: int, target_component: int, custom_mode: int) -> CommandLong:
    """MAV_CMD_DO_SET_MODE with param2 the Copter mode number (as pymavlink's
    set_mode_apm sends it)."""
    return command_long(target_system, target_component, dialect.MAV_CMD_DO_SET_MODE,
                        MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, custom_mode)


def arm(target_system: int, target_component: int = 1, *, force: bool = False) -> CommandLong:
    """MAV_CMD_COMPONENT_ARM_DISARM (400): param1 1, param2 21196 forces."""
    return command_long(target_system, target_component, dialect.MAV_CMD_COMPONENT_ARM_DISARM,
                        1, 21196 if force else 0)


def disarm(target_system: int, target_component: int = 1, *, force: bool = False) -> CommandLong:
    return command_long(target_system, target_component, dialect.MAV_CMD_COMPONENT_ARM_DISARM,
                        0, 21196 if force else 0)


def nav_takeoff(target_system: int, target_component: int, altitude_m: float) -> CommandLong:
    """MAV_CMD_NAV_TAKEOFF (22), altitude in param7.

    The flavors read param7 differently: ArduPilot Copter as metres above
    home, PX4 multicopter as AMSL metres (PX4 issue #4705; summary table in
    mavlink/mavlink PR #2516). Yaw/lat/lon (params 4-6) are NaN = "current",
    as common.xml documents for yaw and PX4 uses for position.
    """
    if not math.isfinite(altitude_m):
        raise InvalidInput("altitude_m", altitude_m, "must be finite")
    nan = math.nan
    return command_long(target_system, target_component, dialect.MAV_CMD_NAV_TAKEOFF,
                        0, 0, 0, nan, nan, nan, altitude_m)


def heartbeat_onboard_controller(
        system_status: int = dialect.MAV_STATE_ACTIVE) -> dialect.MAVLink_heartbeat_message:
    """Our own HEARTBEAT: MAV_TYPE_ONBOARD_CONTROLLER, MAV_AUTOPILOT_INVALID
    ("no valid autopilot, e.g. a GCS or other MAVLink component", minimal.xml)."""
    return dialect.MAVLink_heartbeat_message(MAV_TYPE_ONBOARD_CONTROLLER, MAV_AUTOPILOT_INVALID,
                                             0, 0, system_status, 3)


def statustext(text: str,
               severity: int = dialect.MAV_SEVERITY_INFO) -> dialect.MAVLink_statustext_message:
    """STATUSTEXT for the operator (50 characters max; longer text is cut)."""
    raw = text.encode("ascii", errors="replace")[:50]
    return dialect.MAVLink_statustext_message(severity, raw, 0, 0)
