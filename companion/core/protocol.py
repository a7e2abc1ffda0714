"""Plain values of the MAVLink parameter and mission protocols.

The codec (companion.mavlink.protocol_codec) turns PARAM_VALUE, MISSION_*
messages into the inbound values here and the outbound ones back into
messages; companion.core.param_client and companion.core.mission_client
speak only these. Enum values are common.xml's, kept here so the core can
compare without the generated dialect:

* Parameter protocol (mavlink.io/en/services/parameter.html): PARAM_REQUEST_READ
  by name (param_index -1) is answered by PARAM_VALUE; PARAM_SET is echoed by
  a PARAM_VALUE with the value the autopilot now holds. `raw` is the
  param_value float as sent: PX4 packs INT32 parameters bytewise into it,
  ArduPilot casts (MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE / _C_CAST;
  param_client.encode / decode).
* Mission protocol (mavlink.io/en/services/mission.html) for the FENCE (1) and
  RALLY (2) mission types: upload MISSION_COUNT -> MISSION_REQUEST_INT(seq) ->
  MISSION_ITEM_INT(seq) ... -> MISSION_ACK; download MISSION_REQUEST_LIST ->
  MISSION_COUNT -> MISSION_REQUEST_INT / MISSION_ITEM_INT ... -> our MISSION_ACK;
  MISSION_CLEAR_ALL -> MISSION_ACK. Positions are degE7 in x / y with a
  global frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TypeAlias

# MAV_PARAM_TYPE (common.xml)
PARAM_TYPE_INT32 = 6
PARAM_TYPE_REAL32 = 9

# MAV_MISSION_TYPE
MISSION_TYPE_FENCE = 1
MISSION_TYPE_RALLY = 2
MISSION_TYPE_NAMES = {0: "mission", MISSION_TYPE_FENCE: "fence", MISSION_TYPE_RALLY: "rally"}

# MAV_MISSION_RESULT
MISSION_ACCEPTED = 0
MISSION_ERROR = 1
MISSION_UNSUPPORTED_FRAME = 2
MISSION_UNSUPPORTED = 3
MISSION_NO_SPACE = 4
MISSION_INVALID_PARAM1 = 6
MISSION_INVALID_SEQUENCE = 13
MISSION_DENIED = 14
MISSION_OPERATION_CANCELLED = 15

# MAV_CMD mission items of the FENCE and RALLY types
MAV_CMD_NAV_FENCE_RETURN_POINT = 5000
MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION = 5001
MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION = 5002   # param1: vertex count
MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION = 5003
MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION = 5004           # param1: radius, m
MAV_CMD_NAV_RALLY_POINT = 5100

# MAV_FRAME for items with a global position (degE7 x / y)
FRAME_GLOBAL_INT = 5
FRAME_GLOBAL_RELATIVE_ALT_INT = 6


@dataclass(frozen=True)
class MissionItem:
    """One MISSION_ITEM_INT's content: command, frame, params 1-4, x / y (degE7), z (m)."""
    command: int
    frame: int = FRAME_GLOBAL_RELATIVE_ALT_INT
    param1: float = 0.0
    param2: float = 0.0
    param3: float = 0.0
    param4: float = 0.0
    x: int = 0
    y: int = 0
    z: float = 0.0


# ---- in: what the autopilot sent ------------------------------------------
@dataclass(frozen=True)
class ParamValue:
    name: str
    raw: float              # param_value as sent (see the module docstring)
    param_type: int
    index: int = -1
    count: int = 0


@dataclass(frozen=True)
class MissionRequestIn:
    """MISSION_REQUEST_INT (or the deprecated MISSION_REQUEST): send item `seq`."""
    seq: int
    mission_type: int
    target: tuple[int, int]


@dataclass(frozen=True)
class MissionAckIn:
    result: int             # MAV_MISSION_RESULT
    mission_type: int
    target: tuple[int, int]


@dataclass(frozen=True)
class MissionCountIn:
    count: int
    mission_type: int
    target: tuple[int, int]


@dataclass(frozen=True)
class MissionItemIn:
    seq: int
    item: MissionItem
    mission_type: int
    target: tuple[int, int]


# ---- out: what the companion sends ----------------------------------------
@dataclass(frozen=True)
class ParamRead:
    name: str


@dataclass(frozen=True)
class ParamSet:
    name: str
    raw: float
    param_type: int


@dataclass(frozen=True)
class MissionCountOut:
    count: int
    mission_type: int


@dataclass(frozen=True)
class MissionItemOut:
    seq: int
    item: MissionItem
    mission_type: int


@dataclass(frozen=True)
class MissionRequestListOut:
    mission_type: int


@dataclass(frozen=True)
class MissionRequestOut:
    seq: int
    mission_type: int


@dataclass(frozen=True)
class MissionClearOut:
    mission_type: int


@dataclass(frozen=True)
class MissionAckOut:
    result: int
    mission_type: int


ProtocolIn: TypeAlias = ParamValue | MissionRequestIn | MissionAckIn | MissionCountIn | MissionItemIn
MissionOut: TypeAlias = (MissionCountOut | MissionItemOut | MissionRequestListOut | MissionRequestOut
                         | MissionClearOut | MissionAckOut)
ProtocolOut: TypeAlias = ParamRead | ParamSet | MissionOut
PROTOCOL_IN = (ParamValue, MissionRequestIn, MissionAckIn, MissionCountIn, MissionItemIn)
PROTOCOL_OUT = (ParamRead, ParamSet, MissionCountOut, MissionItemOut, MissionRequestListOut, MissionRequestOut,
                MissionClearOut, MissionAckOut)
