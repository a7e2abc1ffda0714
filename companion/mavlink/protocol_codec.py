"""PARAM_* and MISSION_* messages <-> the plain values of companion.core.protocol.

Translators (`TRANSLATORS`, used by companion.mavlink.inbound.translate) never
raise: a bad field is a `Rejected(reason)`. `to_message` builds the message
for an outbound value, addressed to the bound autopilot. Mission items go as
MISSION_ITEM_INT (MISSION_ITEM is deprecated; mavlink.io mission protocol);
the deprecated MISSION_REQUEST is read as a MISSION_REQUEST_INT.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from companion.core.protocol import (
    MissionAckIn,
    MissionAckOut,
    MissionClearOut,
    MissionCountIn,
    MissionCountOut,
    MissionItem,
    MissionItemIn,
    MissionItemOut,
    MissionRequestIn,
    MissionRequestListOut,
    MissionRequestOut,
    ParamRead,
    ParamSet,
    ParamValue,
    ProtocolIn,
    ProtocolOut,
)
from companion.core.telemetry import Rejected
from companion.mavlink import dialect

PARAM_ID_CHARS = 16                  # PARAM_SET / PARAM_VALUE param_id: char[16]


def _name(raw: Any) -> str:
    if isinstance(raw, bytes):
        raw = raw.decode("ascii", "replace")
    return str(raw).split("\x00", 1)[0]


def _target(msg: Any) -> tuple[int, int]:
    return int(msg.target_system), int(msg.target_component)


def _mission_type(msg: Any) -> int:
    return int(getattr(msg, "mission_type", 0) or 0)     # a MAVLink 2 extension: 0 when absent


def param_value_from(msg: dialect.MAVLink_param_value_message) -> ProtocolIn | Rejected:
    name = _name(msg.param_id)
    if not name:
        return Rejected("PARAM_VALUE without a name")
    if not math.isfinite(msg.param_value):
        return Rejected(f"PARAM_VALUE {name}: non-finite value")
    return ParamValue(name, float(msg.param_value), int(msg.param_type), int(msg.param_index), int(msg.param_count))


def mission_request_from(msg: dialect.MAVLink_mission_request_int_message) -> ProtocolIn:
    return MissionRequestIn(int(msg.seq), _mission_type(msg), _target(msg))


def mission_ack_from(msg: dialect.MAVLink_mission_ack_message) -> ProtocolIn:
    return MissionAckIn(int(msg.type), _mission_type(msg), _target(msg))


def mission_count_from(msg: dialect.MAVLink_mission_count_message) -> ProtocolIn:
    return MissionCountIn(int(msg.count), _mission_type(msg), _target(msg))


def mission_item_from(msg: dialect.MAVLink_mission_item_int_message) -> ProtocolIn | Rejected:
    params = (msg.param1, msg.param2, msg.param3, msg.param4, msg.z)
    if not all(math.isfinite(v) for v in params):
        return Rejected(f"MISSION_ITEM_INT {msg.seq}: non-finite param")
    item = MissionItem(int(msg.command), int(msg.frame), float(msg.param1), float(msg.param2),
                       float(msg.param3), float(msg.param4), int(msg.x), int(msg.y), float(msg.z))
    return MissionItemIn(int(msg.seq), item, _mission_type(msg), _target(msg))


TRANSLATORS: dict[str, Callable[[Any], ProtocolIn | Rejected]] = {
    "PARAM_VALUE": param_value_from,
    "MISSION_REQUEST_INT": mission_request_from,
    "MISSION_REQUEST": mission_request_from,
    "MISSION_ACK": mission_ack_from,
    "MISSION_COUNT": mission_count_from,
    "MISSION_ITEM_INT": mission_item_from,
}


def to_message(value: ProtocolOut, target_system: int, target_component: int) -> dialect.MAVLink_message:
    """The message that carries an outbound protocol value."""
    ts, tc = target_system, target_component
    if isinstance(value, ParamRead):
        return dialect.MAVLink_param_request_read_message(ts, tc, _param_id(value.name), -1)
    if isinstance(value, ParamSet):
        return dialect.MAVLink_param_set_message(ts, tc, _param_id(value.name), value.raw, value.param_type)
    if isinstance(value, MissionCountOut):
        return dialect.MAVLink_mission_count_message(ts, tc, value.count, value.mission_type)
    if isinstance(value, MissionItemOut):
        i = value.item
        return dialect.MAVLink_mission_item_int_message(ts, tc, value.seq, i.frame, i.command, 0, 1, i.param1,
                                                        i.param2, i.param3, i.param4, i.x, i.y, i.z,
                                                        value.mission_type)
    if isinstance(value, MissionRequestListOut):
        return dialect.MAVLink_mission_request_list_message(ts, tc, value.mission_type)
    if isinstance(value, MissionRequestOut):
        return dialect.MAVLink_mission_request_int_message(ts, tc, value.seq, value.mission_type)
    if isinstance(value, MissionClearOut):
        return dialect.MAVLink_mission_clear_all_message(ts, tc, value.mission_type)
    if isinstance(value, MissionAckOut):
        return dialect.MAVLink_mission_ack_message(ts, tc, value.result, value.mission_type)
    raise TypeError(f"no MAVLink form for {value!r}")


def _param_id(name: str) -> bytes:
    raw = name.encode("ascii")
    if len(raw) > PARAM_ID_CHARS:
        raise ValueError(f"parameter name {name!r} longer than {PARAM_ID_CHARS} characters")
    return raw
