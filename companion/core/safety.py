"""Safety: the one place that maps each condition to an action and a message.

    decision = decide(SafetyInputs(now_s=now, telemetry_time_s=last_position_s, ...), config.safety)
    if should_announce(previous, decision): send STATUSTEXT(decision.severity, decision.text)

    stop = decision_for(Reason.PILOT_MODE_CHANGE, mode="POSCTL")     # an event the node saw

TABLE maps every reason to (action, text, severity). Two kinds of condition
lead there. Events end the companion's flight for good, whatever else holds,
so they outrank everything; the node looks them up with `decision_for` when
it sees one:

====  ====================  ====================  =========  ================================
 #    reason                action                hands to   event
====  ====================  ====================  =========  ================================
 -    pilot_mode_change     STOP_COMMANDING       -          the pilot (or an autopilot
                                                             failsafe) has taken over:
                                                             anything we send fights them;
                                                             never switch back by ourselves
 -    vehicle_disarmed      STOP_COMMANDING       -          the vehicle disarmed while we
                                                             commanded
 -    arm_timed_out         STOP_COMMANDING       -          arming did not happen in time
                                                             (on the ground)
 -    takeoff_timed_out     STOP_COMMANDING       hold       the climb did not reach its
                                                             altitude
 -    shutting_down         STOP_COMMANDING       hold       the daemon is stopping (SIGTERM,
                                                             SIGINT, the end, a fatal error)
====  ====================  ====================  =========  ================================

"hands to" (HAND_OVERS) is the autopilot mode a stop leaves an airborne
vehicle in, when the companion was commanding: `hold`, which
companion.core.flavor maps per flavor to a mode that keeps position and
altitude with no pilot (PX4 AUTO.LOITER, ArduPilot BRAKE). Without it a
PX4 takes its offboard-loss failsafe (RTL, straight over the animals) and
an ArduPilot LOITER follows an absent throttle stick down.

`decide` is a pure decision table over the state at one moment. The
conditions, in priority order (the first that holds wins; the order says
which danger dominates):

====  ====================  ====================  ===========================================
 #    reason                action                why this rank
====  ====================  ====================  ===========================================
 1    telemetry_stale       HOLD                  no position newer than telemetry_timeout_s
                                                  (or none yet): every other check is blind;
                                                  stop path setpoints, hold the last position
 2    outside_geofence      RETURN_INSIDE         the fence is never to be exceeded: head for
                                                  the nearest point inside (Guidance.clamp)
 3    boxed_in              HOLD                  StartBlocked: no free cell reachable at all
 4    no_path               HOLD                  NoPath, GoalBlocked, any other PlanningError:
                                                  no route around the keep-outs
 5    plan_invalid          HOLD                  the planner rejected its input (InvalidInput)
                                                  or failed unexpectedly (PlannerCrashed)
 6    no_plan               HOLD                  no plan yet
 7    plan_stale            HOLD                  the last plan is older than plan_timeout_s
 8    keepout_at_stake      FLEE                  an animal closes faster than the drone may
                                                  back away inside its caution ring: the
                                                  keep-out outranks the ring's speed rule;
                                                  follow the plan at cruise speed
                                                  (companion.core.emergency; counted apart)
 9    animal_approaching    ESCAPE                an animal came at the drone: it is inside
                                                  the animal's keep-out (+ sigmas, margin) or
                                                  the animal walks toward it, and the plan
                                                  leads out of its zone (Plan.animal_approaching):
                                                  follow the escape leg, the shortest way out
                                                  off other walkers' paths, at the ring's speed.
                                                  Merely inside the planner's buffers round an
                                                  animal keeping its distance is no approach:
                                                  the plan's lead-out is followed as 10 or 11
10    goal_in_zone          WAIT                  the goal is inside a keep-out: fly to the
                                                  nearest safe point, hold there, continue
                                                  when it clears (the next plans say so)
11    nominal               FOLLOW                follow the plan
====  ====================  ====================  ===========================================

Planning failures arrive as their classes (companion.core.errors) and map
through PLAN_ERRORS along the class hierarchy, most specific first.

HOLD means: keep streaming setpoints (PX4 leaves OFFBOARD without them) but
only a position hold, never the path. Texts fit MAVLink's STATUSTEXT (50
characters); severities are MAV_SEVERITY values.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from companion.core.config import SafetyConfig
from companion.core.errors import GoalBlocked, InvalidInput, NoPath, PlannerCrashed, PlanningError, StartBlocked

# STATUSTEXT (#253) text is char[50], "without null termination character"
# (common.xml; mavlink_msg_statustext.h MAVLINK_MSG_STATUSTEXT_FIELD_TEXT_LEN 50;
# pymavlink 2.4.50 array_lengths [0, 50, 0, 0]). Severity is MAV_SEVERITY (RFC 5424).
STATUSTEXT_MAX_CHARS = 50


class Severity(enum.IntEnum):
    """MAV_SEVERITY (common.xml)."""
    EMERGENCY = 0
    ALERT = 1
    CRITICAL = 2
    ERROR = 3
    WARNING = 4
    NOTICE = 5
    INFO = 6
    DEBUG = 7


class Action(str, enum.Enum):
    STOP_COMMANDING = "stop_commanding"   # send no setpoints or mode commands at all
    HOLD = "hold"                         # stream a position hold, not the path
    RETURN_INSIDE = "return_inside"       # stream a setpoint clamped into the geofence
    FLEE = "flee"                         # follow the plan at cruise: a keep-out is at stake
    ESCAPE = "escape"                     # follow the plan: it leads out of the zone first
    WAIT = "wait"                         # follow the plan to the safe point and hold there
    FOLLOW = "follow"                     # follow the plan

    @property
    def sends_path(self) -> bool:
        """Does this action stream the plan's path setpoints?"""
        return self in (Action.FLEE, Action.ESCAPE, Action.WAIT, Action.FOLLOW)

    @property
    def sends_setpoints(self) -> bool:
        return self is not Action.STOP_COMMANDING


class Reason(str, enum.Enum):
    PILOT_MODE_CHANGE = "pilot_mode_change"
    VEHICLE_DISARMED = "vehicle_disarmed"
    ARM_TIMED_OUT = "arm_timed_out"
    TAKEOFF_TIMED_OUT = "takeoff_timed_out"
    SHUTTING_DOWN = "shutting_down"
    TELEMETRY_STALE = "telemetry_stale"
    OUTSIDE_GEOFENCE = "outside_geofence"
    BOXED_IN = "boxed_in"
    NO_PATH = "no_path"
    PLAN_INVALID = "plan_invalid"
    NO_PLAN = "no_plan"
    PLAN_STALE = "plan_stale"
    KEEPOUT_AT_STAKE = "keepout_at_stake"
    ANIMAL_APPROACHING = "animal_approaching"
    GOAL_IN_ZONE = "goal_in_zone"
    NOMINAL = "nominal"


@dataclass(frozen=True)
class SafetyDecision:
    action: Action
    reason: Reason
    text: str
    severity: Severity
    hand_over: str | None = None      # the final action a stop leaves the vehicle in (HAND_OVERS)

    def __post_init__(self) -> None:
        if len(self.text.encode("utf-8")) > STATUSTEXT_MAX_CHARS:
            raise ValueError(f"STATUSTEXT longer than {STATUSTEXT_MAX_CHARS} bytes: {self.text!r}")


# The table: reason -> (action, text, severity). Order of checks is in decide().
# A text may name a detail of the event ({mode}); decision_for fills it in.
TABLE: dict[Reason, tuple[Action, str, Severity]] = {
    Reason.PILOT_MODE_CHANGE: (Action.STOP_COMMANDING, "Mode {mode}: companion stopped", Severity.CRITICAL),
    Reason.VEHICLE_DISARMED: (Action.STOP_COMMANDING, "Vehicle disarmed: companion stopped", Severity.CRITICAL),
    Reason.ARM_TIMED_OUT: (Action.STOP_COMMANDING, "Companion: could not arm, giving up", Severity.CRITICAL),
    Reason.TAKEOFF_TIMED_OUT: (Action.STOP_COMMANDING, "Companion: take-off timed out, stopped", Severity.CRITICAL),
    Reason.SHUTTING_DOWN: (Action.STOP_COMMANDING, "Companion shutting down: stopped", Severity.CRITICAL),
    Reason.TELEMETRY_STALE: (Action.HOLD, "Telemetry lost: holding position", Severity.CRITICAL),
    Reason.OUTSIDE_GEOFENCE: (Action.RETURN_INSIDE, "Outside geofence: returning inside", Severity.CRITICAL),
    Reason.BOXED_IN: (Action.HOLD, "Boxed in by animal zones: holding", Severity.ERROR),
    Reason.NO_PATH: (Action.HOLD, "No path around animals: holding", Severity.ERROR),
    Reason.PLAN_INVALID: (Action.HOLD, "Planner failed: holding", Severity.ERROR),
    Reason.NO_PLAN: (Action.HOLD, "Waiting for a plan: holding", Severity.NOTICE),
    Reason.PLAN_STALE: (Action.HOLD, "Plan out of date: holding", Severity.WARNING),
    Reason.KEEPOUT_AT_STAKE: (Action.FLEE, "Keep-out at stake: leaving at speed", Severity.ALERT),
    Reason.ANIMAL_APPROACHING: (Action.ESCAPE, "Animal approaching: moving away", Severity.WARNING),
    Reason.GOAL_IN_ZONE: (Action.WAIT, "Goal in animal zone: waiting at safe point", Severity.NOTICE),
    Reason.NOMINAL: (Action.FOLLOW, "Path clear: following mission", Severity.INFO),
}

# Stops that hand an airborne vehicle to the autopilot's own hold (see the docstring).
HAND_OVERS: dict[Reason, str] = {
    Reason.TAKEOFF_TIMED_OUT: "hold",
    Reason.SHUTTING_DOWN: "hold",
}

# Planning failure classes (companion.core.errors) -> reason. plan_error_reason
# walks a failure's class hierarchy, most specific first, so a PlanningError
# subclass without a row of its own still maps (as its parent does); the tests
# insist that each has its own row.
PLAN_ERRORS: dict[type[Exception], Reason] = {
    StartBlocked: Reason.BOXED_IN,
    GoalBlocked: Reason.NO_PATH,
    NoPath: Reason.NO_PATH,
    PlannerCrashed: Reason.PLAN_INVALID,      # the navigator caught an unexpected error
    PlanningError: Reason.NO_PATH,
    InvalidInput: Reason.PLAN_INVALID,
}

PlanError = type[PlanningError] | type[InvalidInput]


@dataclass(frozen=True)
class SafetyInputs:
    """What the node knows, as plain values (times on the node's clock).

    `plan_error` is the class of the last planning failure (None: the last
    attempt succeeded); `plan_time_s` is when the plan in use was made; the
    flags describe that plan; `keepout_at_stake` is the emergency latch's."""
    now_s: float
    telemetry_time_s: float | None = None
    outside_geofence: bool = False
    plan_time_s: float | None = None
    plan_error: PlanError | None = None
    animal_approaching: bool = False
    goal_substituted: bool = False
    keepout_at_stake: bool = False


def decide(inputs: SafetyInputs, config: SafetyConfig | None = None) -> SafetyDecision:
    """The action for this moment; see the table in the module docstring."""
    return decision_for(_reason(inputs, config or SafetyConfig()))


def decision_for(reason: Reason, **details: str) -> SafetyDecision:
    """The table's row for `reason`, its text filled in with `details`
    (mode= for PILOT_MODE_CHANGE). A filled-in text is cut to what STATUSTEXT
    holds: a long mode name must not keep the operator from hearing of a stop."""
    action, text, severity = TABLE[reason]
    return SafetyDecision(action, reason, text.format(**details)[:STATUSTEXT_MAX_CHARS], severity,
                          HAND_OVERS.get(reason))


def plan_error_reason(error: PlanError) -> Reason:
    """The reason for a planning failure: the row of its nearest class in PLAN_ERRORS."""
    for cls in error.__mro__:
        if cls in PLAN_ERRORS:
            return PLAN_ERRORS[cls]
    raise TypeError(f"{error.__name__} is not a planning failure (companion.core.errors)")


def _reason(i: SafetyInputs, cfg: SafetyConfig) -> Reason:
    if (i.telemetry_time_s is None or not math.isfinite(i.telemetry_time_s)
            or i.now_s - i.telemetry_time_s > cfg.telemetry_timeout_s):
        return Reason.TELEMETRY_STALE
    if i.outside_geofence:
        return Reason.OUTSIDE_GEOFENCE
    if i.plan_error is not None:
        return plan_error_reason(i.plan_error)
    if i.plan_time_s is None:
        return Reason.NO_PLAN
    if i.now_s - i.plan_time_s > cfg.plan_timeout_s:
        return Reason.PLAN_STALE
    if i.keepout_at_stake:
        return Reason.KEEPOUT_AT_STAKE
    if i.animal_approaching:
        return Reason.ANIMAL_APPROACHING
    if i.goal_substituted:
        return Reason.GOAL_IN_ZONE
    return Reason.NOMINAL


def should_announce(previous: SafetyDecision | None, current: SafetyDecision) -> bool:
    """Send a STATUSTEXT when the reason changes (not every tick); the first
    decision is announced unless it is nominal."""
    if previous is None:
        return current.reason is not Reason.NOMINAL
    return previous.reason is not current.reason
