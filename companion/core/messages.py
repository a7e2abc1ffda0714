"""Plain values that cross the MAVLink boundary.

The codec (companion.mavlink.codec) turns MAVLink messages into these and
back; everything inward of it (tracks, planner, guidance, node) and the sim's
detector speak only these. Units are in the names; time is seconds.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import TypeAlias

from companion.core.protocol import ProtocolIn, ProtocolOut
from companion.core.state import NedState
from companion.core.telemetry import (
    Attitude,
    CommandAck,
    ExtendedSysState,
    GlobalOrigin,
    GlobalPosition,
    Heartbeat,
    HomePosition,
    StatusText,
)


class PositionFrame(enum.IntEnum):
    """Frames an ANIMAL_TRACK position may use (MAVLink MAV_FRAME values)."""
    LOCAL_NED = 1          # MAV_FRAME_LOCAL_NED: metres about the EKF origin
    GLOBAL_INT = 5         # MAV_FRAME_GLOBAL_INT: lat/lon degE7, alt AMSL metres


@dataclass(frozen=True)
class AnimalObservation:
    """One detector report of one tracked animal (the ANIMAL_TRACK message).

    In LOCAL_NED, north/east/down are metres about the EKF origin. In
    GLOBAL_INT, north_m/east_m carry latitude/longitude in degrees and down_m
    the altitude AMSL (metres, up positive) until the codec, which knows the
    origin, converts them; the core only ever sees LOCAL_NED observations.
    """
    time_s: float                  # when the animal was where it says (sender's clock)
    track_id: int
    species: str
    north_m: float
    east_m: float
    down_m: float
    v_north_m_s: float = 0.0
    v_east_m_s: float = 0.0
    v_down_m_s: float = 0.0
    position_sigma_m: float = 0.0  # 1-sigma horizontal position uncertainty
    velocity_sigma_m_s: float = 0.0
    confidence: float = 1.0        # 0..1, classifier confidence in `species`
    alert_radius_override_m: float | None = None
    lost: bool = False             # the detector has lost this track: drop it
    frame: PositionFrame = PositionFrame.LOCAL_NED
    source_component: int = 0      # MAVLink component that sent it (0 = unknown)

    def at_time(self, time_s: float) -> AnimalObservation:
        """The same report stamped `time_s` (dataclasses.replace, without its
        per-field introspection: every detector report goes through this)."""
        return AnimalObservation(time_s, self.track_id, self.species, self.north_m, self.east_m, self.down_m,
                                 self.v_north_m_s, self.v_east_m_s, self.v_down_m_s, self.position_sigma_m,
                                 self.velocity_sigma_m_s, self.confidence, self.alert_radius_override_m,
                                 self.lost, self.frame, self.source_component)


@dataclass(frozen=True)
class Setpoint:
    """A position setpoint for SET_POSITION_TARGET_LOCAL_NED (MAV_FRAME_LOCAL_NED).

    Velocity and yaw are feed-forward / targets; a field set to None is not
    controlled, and the codec sets the matching type_mask ignore bit (and
    still sends a finite number, because older PX4 drops messages with NaN).
    """
    time_s: float
    north_m: float
    east_m: float
    down_m: float
    v_north_m_s: float | None = None
    v_east_m_s: float | None = None
    v_down_m_s: float | None = None
    yaw_rad: float | None = None
    yaw_rate_rad_s: float | None = None


@dataclass(frozen=True)
class Command:
    """A COMMAND_LONG the companion asks the autopilot to run (MAV_CMD id and
    up to seven params; missing ones are 0)."""
    command: int
    params: tuple[float, ...] = ()
    target_component: int = 1


@dataclass(frozen=True)
class OperatorText:
    """A STATUSTEXT for the operator (MAV_SEVERITY; at most 50 characters)."""
    severity: int
    text: str


@dataclass(frozen=True)
class OwnHeartbeat:
    """The companion's own HEARTBEAT (MAV_TYPE_ONBOARD_CONTROLLER); MAV_STATE."""
    system_status: int


# What the codec's translators (companion.mavlink.inbound) give the node.
InboundValue: TypeAlias = (AnimalObservation | Heartbeat | NedState | GlobalPosition | Attitude
                           | ExtendedSysState | GlobalOrigin | HomePosition | CommandAck | StatusText | ProtocolIn)

# What the node (companion.core.node) gives the bridge to send.
NodeOutput: TypeAlias = Setpoint | Command | OperatorText | OwnHeartbeat | ProtocolOut
