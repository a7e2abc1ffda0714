"""Safety: one decision table maps every condition to an action, a
STATUSTEXT that fits MAVLink's 50 characters and a severity, in a documented
priority order."""

import itertools

import pytest

from companion.core.config import SafetyConfig
from companion.core.safety import (STATUSTEXT_MAX_CHARS, TABLE, Action, Reason, SafetyDecision, SafetyInputs,
                              Severity, decide, decision_for, should_announce)

CFG = SafetyConfig(telemetry_timeout_s=0.5, plan_timeout_s=1.0)
NOW = 100.0


def healthy(**kw) -> SafetyInputs:
    base = dict(now_s=NOW, telemetry_time_s=NOW - 0.05, plan_time_s=NOW - 0.1)
    base.update(kw)
    return SafetyInputs(**base)


# (condition, inputs, expected action, expected reason)
CASES = [
    ("all well", healthy(), Action.FOLLOW, Reason.NOMINAL),
    ("pilot switched mode", healthy(pilot_mode_change=True), Action.STOP_COMMANDING, Reason.PILOT_MODE_CHANGE),
    ("telemetry 0.6 s old", healthy(telemetry_time_s=NOW - 0.6), Action.HOLD, Reason.TELEMETRY_STALE),
    ("no telemetry yet", healthy(telemetry_time_s=None), Action.HOLD, Reason.TELEMETRY_STALE),
    ("outside the geofence", healthy(outside_geofence=True), Action.RETURN_INSIDE, Reason.OUTSIDE_GEOFENCE),
    ("boxed in", healthy(plan_error="StartBlocked"), Action.HOLD, Reason.BOXED_IN),
    ("no path", healthy(plan_error="NoPath"), Action.HOLD, Reason.NO_PATH),
    ("goal blocked, none near", healthy(plan_error="GoalBlocked"), Action.HOLD, Reason.NO_PATH),
    ("planner input invalid", healthy(plan_error="InvalidInput"), Action.HOLD, Reason.PLAN_INVALID),
    ("unexpected planning error", healthy(plan_error="ZeroDivisionError"), Action.HOLD, Reason.NO_PATH),
    ("no plan yet", healthy(plan_time_s=None), Action.HOLD, Reason.NO_PLAN),
    ("plan 1.5 s old", healthy(plan_time_s=NOW - 1.5), Action.HOLD, Reason.PLAN_STALE),
    ("animal walked up to the drone", healthy(start_escaped=True), Action.ESCAPE, Reason.ANIMAL_APPROACHING),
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
        d = decision_for(reason)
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
        ("pilot_mode_change", True, Reason.PILOT_MODE_CHANGE),
        ("telemetry_time_s", NOW - 5.0, Reason.TELEMETRY_STALE),
        ("outside_geofence", True, Reason.OUTSIDE_GEOFENCE),
        ("plan_error", "NoPath", Reason.NO_PATH),
        ("plan_time_s", NOW - 5.0, Reason.PLAN_STALE),
        ("start_escaped", True, Reason.ANIMAL_APPROACHING),
        ("goal_substituted", True, Reason.GOAL_IN_ZONE),
    ]
    for present in itertools.product([False, True], repeat=len(order)):
        fields = {name: value for (name, value, _), on in zip(order, present) if on}
        expected = next((reason for (_, _, reason), on in zip(order, present) if on), Reason.NOMINAL)
        assert decide(healthy(**fields), CFG).reason is expected, fields


def test_only_path_actions_stream_the_path_and_only_stop_commanding_goes_silent():
    assert {a for a in Action if a.sends_path} == {Action.ESCAPE, Action.WAIT, Action.FOLLOW}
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
