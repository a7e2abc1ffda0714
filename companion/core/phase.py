"""The phases of a flight, as the node (companion.core.node) walks them.

Phases of a flight:

    WAIT_AUTOPILOT  no autopilot HEARTBEAT yet; only our own HEARTBEAT goes out
    WAIT_POSITION   bound to an autopilot; asking for telemetry until
                    LOCAL_POSITION_NED flows (ArduPilot sends it only once its
                    EKF origin is set)
    WAIT_PILOT      arm_and_takeoff is off: wait for the pilot to select
                    OFFBOARD / GUIDED (on PX4 our setpoints already flow, so
                    the switch is possible)
    ARMING          arm_and_takeoff: engage the command mode and arm
    TAKEOFF         climb to the take-off altitude above the launch point
    MISSION         fly the survey, replanning around animals
    HOLDING         the survey is done (final action `hold`): keep station at
                    the last waypoint, still escaping any animal that comes
    FINISHING       the survey is done (`land`, or `rtl` after flying home
                    around the animals): keep station until no animal is
                    within the descent stand-off, then ask for LAND
    DONE            LAND is in; we no longer command
    STOPPED         the pilot (or an autopilot failsafe) took another mode:
                    we stop commanding at once, say so, and never take over
                    again by ourselves (so too after a disarm, an arming or
                    take-off timeout, or shutdown: companion.core.safety words
                    every stop)
"""

from __future__ import annotations

import enum


class Phase(enum.Enum):
    WAIT_AUTOPILOT = "wait_autopilot"
    WAIT_POSITION = "wait_position"
    WAIT_PILOT = "wait_pilot"
    ARMING = "arming"
    TAKEOFF = "takeoff"
    MISSION = "mission"
    HOLDING = "holding"
    FINISHING = "finishing"
    DONE = "done"
    STOPPED = "stopped"


# The phases in which the companion sends setpoints.
COMMANDING = frozenset({Phase.TAKEOFF, Phase.MISSION, Phase.HOLDING, Phase.FINISHING})
