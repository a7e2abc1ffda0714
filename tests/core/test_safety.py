"""Safety: one decision table maps every condition to an action, a
STATUSTEXT that fits MAVLink's 50 characters and a severity, in a documented
priority order; planning failures map by class."""

import itertools

import pytest

from companion.core.config import SafetyConfig
from companion.core.errors import GoalBlocked, InvalidInput, NoPath, PlannerCrashed, PlanningError, StartBlocked
from companion.core.safety import (
    PLAN_ERRORS,
    STATUSTEXT_MAX_CHARS,
    TABLE,
    Action,
    Reason,
    SafetyDecision,
    SafetyInputs,
    Severity,
    decide,
    decision_for,
    plan_error_reason,
    should_announce,
)

CFG = SafetyConfig(telemetry_timeout_s=0.5, plan_timeout_s=1.0)
NOW = 100.0


def healthy(**kw) -> SafetyInputs:
    base = dict(now_s=NOW, telemetry_time_s=NOW - 0.05, plan_time_s=NOW - 0.1)
    base.update(kw)
    return SafetyInputs(**base)


# (condition, inputs, expected action, expected reason)
CASES = [
    ("all well", healthy(), Action.FOLLOW, Reason.NOMINAL),
    ("telemetry 0.6 s old", healthy(telemetry_time_s=NOW - 0.6), Action.HOLD, Reason.TELEMETRY_STALE),
    ("no telemetry yet", healthy(telemetry_time_s=None), Action.HOLD, Reason.TELEMETRY_STALE),
    ("outside the geofence", healthy(outside_geofence=True), Action.RETURN_INSIDE, Reason.OUTSIDE_GEOFENCE),
    ("boxed in", healthy(plan_error=StartBlocked), Action.HOLD, Reason.BOXED_IN),
    ("no path", healthy(plan_error=NoPath), Action.HOLD, Reason.NO_PATH),
    ("goal blocked, none near", healthy(plan_error=GoalBlocked), Action.HOLD, Reason.NO_PATH),
    ("planner input invalid", healthy(plan_error=InvalidInput), Action.HOLD, Reason.PLAN_INVALID),
    ("planner crashed", healthy(plan_error=PlannerCrashed), Action.HOLD, Reason.PLAN_INVALID),
    ("no plan yet", healthy(plan_time_s=None), Action.HOLD, Reason.NO_PLAN),
    ("plan 1.5 s old", healthy(plan_time_s=NOW - 1.5), Action.HOLD, Reason.PLAN_STALE),
    ("an animal gains on the drone", healthy(keepout_at_stake=True), Action.FLEE, Reason.KEEPOUT_AT_STAKE),
    ("animal walked up to the drone", healthy(animal_approaching=True), Action.ESCAPE, Reason.ANIMAL_APPROACHING),
    ("goal inside a zone", healthy(goal_substituted=True), Action.WAIT, Reason.GOAL_IN_ZONE),
]


@pytest.mark.parametrize("condition,inputs,action,reason", CASES, ids=[c[0] for c in CASES])
def test_each_condition_maps_to_its_action_and_reason(condition, inputs, action, reason):
    decision = decide(inputs, CFG)
    assert (decision.action, decision.reason) == (action, reason)
    assert decision.text and len(decision.text.encode()) <= STATUSTEXT_MAX_CHARS


def test_every_reason_has_a_short_statustext_and_a_mavlink_severity():
    assert set(TABLE) == set(Reason)
    for reason in Reason:
        d = decision_for(reason, mode="POSCTL")
        assert 0 < len(d.text.encode()) <= 50
        assert d.severity in Severity
    assert decision_for(Reason.TELEMETRY_STALE).severity <= Severity.CRITICAL
    assert decision_for(Reason.NOMINAL).severity == Severity.INFO


def test_telemetry_exactly_at_the_timeout_is_still_fresh():
    assert decide(healthy(telemetry_time_s=NOW - 0.5), CFG).reason is Reason.NOMINAL


def test_timeouts_come_from_config():
    strict = SafetyConfig(telemetry_timeout_s=0.1)
    assert decide(healthy(telemetry_time_s=NOW - 0.2), strict).reason is Reason.TELEMETRY_STALE


def test_priority_order_holds_for_every_combination_of_conditions():
    """Enumerate all 2^7 combinations: the highest-ranked condition present wins."""
    order = [
        ("telemetry_time_s", NOW - 5.0, Reason.TELEMETRY_STALE),
        ("outside_geofence", True, Reason.OUTSIDE_GEOFENCE),
        ("plan_error", NoPath, Reason.NO_PATH),
        ("plan_time_s", NOW - 5.0, Reason.PLAN_STALE),
        ("keepout_at_stake", True, Reason.KEEPOUT_AT_STAKE),
        ("animal_approaching", True, Reason.ANIMAL_APPROACHING),
        ("goal_substituted", True, Reason.GOAL_IN_ZONE),
    ]
    for present in itertools.product([False, True], repeat=len(order)):
        fields = {name: value for (name, value, _), on in zip(order, present) if on}
        expected = next((reason for (_, _, reason), on in zip(order, present) if on), Reason.NOMINAL)
        assert decide(healthy(**fields), CFG).reason is expected, fields


def test_only_path_actions_stream_the_path_and_only_stop_commanding_goes_silent():
    assert {a for a in Action if a.sends_path} == {Action.FLEE, Action.ESCAPE, Action.WAIT, Action.FOLLOW}
    assert {a for a in Action if not a.sends_setpoints} == {Action.STOP_COMMANDING}
    # Telemetry loss stops path setpoints but keeps a hold streaming.
    stale = decide(healthy(telemetry_time_s=None), CFG).action
    assert not stale.sends_path and stale.sends_setpoints


def test_announce_on_change_of_reason_only():
    nominal, lost = decision_for(Reason.NOMINAL), decision_for(Reason.TELEMETRY_STALE)
    assert not should_announce(None, nominal)
    assert should_announce(None, lost)
    assert not should_announce(lost, lost)
    assert should_announce(lost, nominal)             # "Path clear" after a hold


def test_a_statustext_longer_than_mavlink_allows_cannot_be_built():
    with pytest.raises(ValueError, match="STATUSTEXT"):
        SafetyDecision(Action.HOLD, Reason.NO_PATH, "x" * 51, Severity.ERROR)


# ---- planning failures, by class ---------------------------------------------
# What each planning failure of companion.core.errors means to the operator. A
# new PlanningError subclass fails test_every_planning_failure_class_has_its_own_row
# until it has a row in PLAN_ERRORS and an expectation here.
PLAN_ERROR_EXPECTED = {
    PlanningError: Reason.NO_PATH,
    StartBlocked: Reason.BOXED_IN,
    GoalBlocked: Reason.NO_PATH,
    NoPath: Reason.NO_PATH,
    PlannerCrashed: Reason.PLAN_INVALID,
    InvalidInput: Reason.PLAN_INVALID,
}


def _package_subclasses(cls: type) -> set[type]:
    """`cls` and every subclass of it the companion package defines (classes
    a test makes up are not the package's)."""
    found = {cls}
    for sub in cls.__subclasses__():
        found |= _package_subclasses(sub)
    return {c for c in found if c.__module__.startswith("companion.")}


def test_every_planning_failure_class_has_its_own_row():
    planning_failures = _package_subclasses(PlanningError) | {InvalidInput}
    assert planning_failures == set(PLAN_ERROR_EXPECTED), "a planning failure without an expected reason"
    assert planning_failures == set(PLAN_ERRORS), "a planning failure without its own row in PLAN_ERRORS"


@pytest.mark.parametrize("error,reason", PLAN_ERROR_EXPECTED.items(), ids=lambda v: getattr(v, "__name__", v))
def test_each_planning_failure_class_maps_to_its_reason_and_holds(error, reason):
    decision = decide(healthy(plan_error=error), CFG)
    assert (decision.reason, decision.action) == (reason, Action.HOLD)


def test_a_planning_failure_without_a_row_maps_as_its_nearest_parent():
    # Given a failure class the table has never heard of, below NoPath
    class CorridorClosed(NoPath):
        pass

    # When safety sees it
    decision = decide(healthy(plan_error=CorridorClosed), CFG)

    # Then it maps as NoPath does, by class, not by name
    assert decision.reason is Reason.NO_PATH and plan_error_reason(CorridorClosed) is Reason.NO_PATH


def test_something_that_is_not_a_planning_failure_is_refused_not_guessed():
    with pytest.raises(TypeError, match="ZeroDivisionError"):
        plan_error_reason(ZeroDivisionError)


# ---- stops -------------------------------------------------------------------
STOPS = [Reason.PILOT_MODE_CHANGE, Reason.VEHICLE_DISARMED, Reason.ARM_TIMED_OUT, Reason.TAKEOFF_TIMED_OUT,
         Reason.SHUTTING_DOWN]


@pytest.mark.parametrize("reason", STOPS, ids=lambda r: r.value)
def test_every_stop_stops_commanding_critically(reason):
    decision = decision_for(reason, mode="POSCTL")
    assert decision.action is Action.STOP_COMMANDING and decision.severity is Severity.CRITICAL


def test_only_the_stops_stop_commanding():
    assert {r for r, (action, _text, _sev) in TABLE.items() if action is Action.STOP_COMMANDING} == set(STOPS)


def test_pilot_takeover_names_the_mode_the_pilot_took():
    assert decision_for(Reason.PILOT_MODE_CHANGE, mode="AUTO.RTL").text == "Mode AUTO.RTL: companion stopped"


def test_a_mode_name_too_long_for_statustext_is_cut_not_refused():
    text = decision_for(Reason.PILOT_MODE_CHANGE, mode="X" * 60).text
    assert text == ("Mode " + "X" * 60)[:STATUSTEXT_MAX_CHARS]
