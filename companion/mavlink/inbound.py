"""Received MAVLink messages -> the plain values the companion's core uses.

Each translator returns a value (companion.core.telemetry,
companion.core.messages) or a `Rejected(reason)`: a corrupt or hostile
field costs that one message. `translate(msg)` picks the translator by
message type.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, TypeAlias, cast

from companion.core.frames import GeoOrigin
from companion.core.messages import AnimalObservation, InboundValue, PositionFrame
from companion.core.species import normalize_name
from companion.core.state import NedState
from companion.core.telemetry import (
    MAV_AUTOPILOT_ARDUPILOTMEGA,
    MAV_AUTOPILOT_PX4,
    MAV_MODE_FLAG_SAFETY_ARMED,
    Attitude,
    CommandAck,
    ExtendedSysState,
    GlobalOrigin,
    GlobalPosition,
    Heartbeat,
    HomePosition,
    LandedState,
    Rejected,
    StatusText,
    px4_modes,
)
from companion.mavlink import dialect
from companion.mavlink.protocol_codec import TRANSLATORS as PROTOCOL_TRANSLATORS

MAX_ANIMAL_SPEED_M_S = 40.0         # faster than any land animal (cheetah ~ 30 m/s)
UNKNOWN_SPECIES = "unknown"          # configs/species.yaml's precautionary row
_NAME_CHARS = frozenset("abcdefghijklmnopqrstuvwxyz0123456789_")

# What translating one message gives: its value, or why it was rejected.
Translated: TypeAlias = InboundValue | Rejected


def all_finite(*values: float) -> bool:
    for v in values:            # a loop, not all(generator): every telemetry message passes here
        if not math.isfinite(v):
            return False
    return True


# ---- ANIMAL_TRACK -> AnimalObservation ------------------------------------

def animal_track_to_observation(msg: dialect.MAVLink_animal_track_message,
                                origin: GeoOrigin | None = None, *, received_time_s: float = 0.0,
                                max_speed_m_s: float = MAX_ANIMAL_SPEED_M_S,
                                ) -> AnimalObservation | Rejected:
    """ANIMAL_TRACK -> AnimalObservation in LOCAL_NED, or Rejected(reason).

    time_s is the message's time_usec in seconds (the sender's clock: UNIX
    time for a real detector), or `received_time_s` when time_usec is 0.
    GLOBAL_INT positions are projected about `origin` (the EKF origin).
    """
    # A garbled species name must not make the animal invisible: it becomes
    # "unknown", which the species table maps to its most cautious row.
    species = normalize_name(msg.species)
    if not species or not all(ch in _NAME_CHARS for ch in species):
        species = UNKNOWN_SPECIES
    floats = {name: getattr(msg, name) for name in
              ("x", "y", "z", "alt", "vx", "vy", "vz", "pos_std", "vel_std", "confidence", "alert_radius")}
    bad = [name for name, v in floats.items() if not math.isfinite(v)]
    if bad:
        return Rejected(f"non-finite {', '.join(bad)}")
    if not 0.0 <= msg.confidence <= 1.0:
        return Rejected(f"confidence {msg.confidence} outside 0..1")
    for name in ("pos_std", "vel_std", "alert_radius"):
        if floats[name] < 0:
            return Rejected(f"negative {name} {floats[name]}")
    speed = math.hypot(msg.vx, msg.vy, msg.vz)
    if speed > max_speed_m_s:
        return Rejected(f"speed {speed:.1f} m/s above {max_speed_m_s} m/s")
    if msg.frame == PositionFrame.LOCAL_NED:
        north, east, down = msg.x, msg.y, msg.z
    elif msg.frame == PositionFrame.GLOBAL_INT:
        if origin is None:
            return Rejected("GLOBAL_INT track but no geo origin known yet")
        if abs(msg.lat) > 900_000_000 or abs(msg.lon) > 1_800_000_000:
            return Rejected(f"lat/lon {msg.lat}, {msg.lon} degE7 out of range")
        north, east, down = origin.to_ned(msg.lat * 1e-7, msg.lon * 1e-7, msg.alt)
    else:
        return Rejected(f"unknown frame {msg.frame} (want LOCAL_NED=1 or GLOBAL_INT=5)")
    time_s = msg.time_usec * 1e-6 if msg.time_usec else received_time_s
    return AnimalObservation(
        time_s=time_s, track_id=msg.track_id, species=species,
        north_m=float(north), east_m=float(east), down_m=float(down),
        v_north_m_s=msg.vx, v_east_m_s=msg.vy, v_down_m_s=msg.vz,
        position_sigma_m=msg.pos_std, velocity_sigma_m_s=msg.vel_std, confidence=msg.confidence,
        alert_radius_override_m=msg.alert_radius if msg.alert_radius > 0 else None,
        lost=bool(msg.flags & dialect.ANIMAL_TRACK_FLAGS_LOST),
        frame=PositionFrame.LOCAL_NED, source_component=msg.get_srcComponent())


# ---- telemetry -> values --------------------------------------------------

def heartbeat_from(msg: dialect.MAVLink_heartbeat_message) -> Heartbeat:
    px4_main = px4_sub = copter = None
    if msg.autopilot == MAV_AUTOPILOT_PX4:
        px4_main, px4_sub = px4_modes(msg.custom_mode)
    elif msg.autopilot == MAV_AUTOPILOT_ARDUPILOTMEGA:
        copter = msg.custom_mode
    return Heartbeat(
        system_id=msg.get_srcSystem(), component_id=msg.get_srcComponent(),
        autopilot=msg.autopilot, vehicle_type=msg.type, base_mode=msg.base_mode,
        custom_mode=msg.custom_mode, system_status=msg.system_status,
        armed=bool(msg.base_mode & MAV_MODE_FLAG_SAFETY_ARMED),
        px4_main_mode=px4_main, px4_sub_mode=px4_sub, copter_mode=copter)


def local_position_from(msg: dialect.MAVLink_local_position_ned_message) -> NedState | Rejected:
    values = (msg.x, msg.y, msg.z, msg.vx, msg.vy, msg.vz)
    if not all_finite(*values):
        return Rejected("non-finite LOCAL_POSITION_NED")
    return NedState(msg.time_boot_ms / 1000.0, *values)


def global_position_from(msg: dialect.MAVLink_global_position_int_message) -> GlobalPosition:
    return GlobalPosition(msg.time_boot_ms / 1000.0, msg.lat * 1e-7, msg.lon * 1e-7,
                          msg.alt / 1000.0, msg.relative_alt / 1000.0,
                          msg.vx / 100.0, msg.vy / 100.0, msg.vz / 100.0)


def attitude_from(msg: dialect.MAVLink_attitude_message) -> Attitude | Rejected:
    values = (msg.roll, msg.pitch, msg.yaw, msg.yawspeed)
    if not all_finite(*values):
        return Rejected("non-finite ATTITUDE")
    return Attitude(msg.time_boot_ms / 1000.0, *values)


def extended_sys_state_from(msg: dialect.MAVLink_extended_sys_state_message) -> ExtendedSysState:
    try:
        landed = LandedState(msg.landed_state)
    except ValueError:
        landed = LandedState.UNDEFINED
    return ExtendedSysState(landed, msg.vtol_state)


def _lat_lon_out_of_range(kind: str, lat_e7: int, lon_e7: int) -> Rejected | None:
    """A corrupt or hostile origin must not become the frame every track and
    waypoint is projected about: |lat| <= 90 deg, |lon| <= 180 deg (degE7)."""
    if abs(lat_e7) > 900_000_000 or abs(lon_e7) > 1_800_000_000:
        return Rejected(f"{kind} lat/lon {lat_e7}, {lon_e7} degE7 out of range "
                        "(|lat| <= 90, |lon| <= 180 degrees)")
    return None


def global_origin_from(msg: dialect.MAVLink_gps_global_origin_message) -> GlobalOrigin | Rejected:
    if msg.latitude == 0 and msg.longitude == 0:
        return Rejected("GPS_GLOBAL_ORIGIN at 0, 0: origin not set")
    bad = _lat_lon_out_of_range("GPS_GLOBAL_ORIGIN", msg.latitude, msg.longitude)
    if bad is not None:
        return bad
    return GlobalOrigin(GeoOrigin(msg.latitude * 1e-7, msg.longitude * 1e-7, msg.altitude / 1000.0))


def home_position_from(msg: dialect.MAVLink_home_position_message) -> HomePosition | Rejected:
    if not all_finite(msg.x, msg.y, msg.z):
        return Rejected("non-finite HOME_POSITION x/y/z")
    bad = _lat_lon_out_of_range("HOME_POSITION", msg.latitude, msg.longitude)
    if bad is not None:
        return bad
    home = GeoOrigin(msg.latitude * 1e-7, msg.longitude * 1e-7, msg.altitude / 1000.0)
    return HomePosition(home, msg.x, msg.y, msg.z)


def command_ack_from(msg: dialect.MAVLink_command_ack_message) -> CommandAck:
    return CommandAck(msg.command, msg.result, msg.target_system, msg.target_component,
                      msg.progress, msg.result_param2)


def statustext_from(msg: dialect.MAVLink_statustext_message) -> StatusText:
    return StatusText(msg.severity, msg.text, msg.id, msg.chunk_seq)


# By message name; the name fixes the message class each translator takes.
_TRANSLATORS: dict[str, Callable[[Any], Translated]] = {
    "HEARTBEAT": heartbeat_from,
    "LOCAL_POSITION_NED": local_position_from,
    "GLOBAL_POSITION_INT": global_position_from,
    "ATTITUDE": attitude_from,
    "EXTENDED_SYS_STATE": extended_sys_state_from,
    "GPS_GLOBAL_ORIGIN": global_origin_from,
    "HOME_POSITION": home_position_from,
    "COMMAND_ACK": command_ack_from,
    "STATUSTEXT": statustext_from,
    **PROTOCOL_TRANSLATORS,          # PARAM_VALUE, MISSION_* (companion.mavlink.protocol_codec)
}


def translated_message_ids() -> frozenset[int]:
    """The ids `translate` gives a value for; every other message is None to the core."""
    names = {"ANIMAL_TRACK", *_TRANSLATORS}
    return frozenset(mid for mid, cls in dialect.mavlink_map.items() if cls.msgname in names)


def translate(msg: dialect.MAVLink_message, origin: GeoOrigin | None = None, *,
              received_time_s: float = 0.0) -> Translated | None:
    """Any message -> its value, a Rejected, or None if the core has no use for it."""
    kind = msg.get_type()
    if kind == "ANIMAL_TRACK":
        track = cast(dialect.MAVLink_animal_track_message, msg)     # the name fixes the class
        return animal_track_to_observation(track, origin, received_time_s=received_time_s)
    translator = _TRANSLATORS.get(kind)
    return None if translator is None else translator(msg)
