"""The one kinematic state in LOCAL_NED: where a body is and how it moves.

x north, y east, z down, metres and m/s about the autopilot's EKF origin
(MAVLink LOCAL_POSITION_NED), at `time_s` on the companion's clock.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class NedState:
    """Position and velocity in LOCAL_NED at `time_s` (LOCAL_POSITION_NED's fields)."""
    time_s: float
    north_m: float
    east_m: float
    down_m: float
    v_north_m_s: float = 0.0
    v_east_m_s: float = 0.0
    v_down_m_s: float = 0.0
