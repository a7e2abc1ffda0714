"""companion.reports.incidents: failsafes, holds and stops from the SITL's
failsafes and the companion's event records, each with when, where and why."""

from companion.core.events import NodeEvent
from companion.core.safety import Reason
from companion.core.state import NedState
from companion.reports.incidents import event_record, incident_lines, incidents

WHERE = {"north_m": 3.0, "east_m": 40.0, "alt_m": 20.0}


def said(t, text, reason=None, source="companion"):
    return {"time_s": t, "text": text, "source": source, "reason": reason, "sim_time_s": t, "position": WHERE}


def failsafe(t, statustext="Failsafe: offboard control lost, rtl"):
    return {"t_s": t, "what": "offboard control lost", "mode": "rtl", "statustext": statustext, "position": WHERE}


def test_a_node_event_is_recorded_with_the_autopilot_clock_and_the_position_as_north_east_alt():
    # Given the companion's stop, said 0.25 s after a position stamped 40.0 s on the autopilot's clock
    event = NodeEvent(1000.5, "Mode AUTO.LOITER: companion stopped", Reason.PILOT_MODE_CHANGE,
                      NedState(40.0, 3.0, 40.0, -20.0), 0.25)

    # When it is recorded, Then it keeps the reason, the autopilot's clock at the stop and north/east/alt
    assert event_record(event, 1000.0) == {
        "time_s": 0.5, "text": "Mode AUTO.LOITER: companion stopped", "source": "companion",
        "reason": "pilot_mode_change", "sim_time_s": 40.25, "position": WHERE}
    # And in lockstep, where the node's clock is the sim's plus an epoch, the sim time is exact
    assert event_record(event, 1000.0, sim_epoch_s=960.0)["sim_time_s"] == 40.5


def test_a_failsafe_after_the_companion_stopped_of_its_own_accord_names_that_reason():
    # Given the companion shutting down at 50 s, and PX4's offboard-loss failsafe 1 s later
    events = [said(50.0, "Companion shutting down: stopped", "shutting_down")]

    # When the incidents are listed, Then the failsafe names the companion's stop as its cause
    stop, fs = incidents([failsafe(51.0)], events)
    assert (stop["kind"], fs["kind"]) == ("stop", "failsafe")
    assert fs["companion_reason"] == "shutting_down"
    assert fs["what"] == "offboard control lost -> rtl" and fs["position"] == WHERE


def test_a_stop_that_answers_the_autopilots_failsafe_is_not_its_cause():
    # Given PX4's failsafe at 41 s and the companion's stop when it saw the mode change, at the same instant
    events = [said(41.0, "Failsafe: offboard control lost, rtl", source="autopilot"),
              said(41.0, "Mode AUTO.LOITER: companion stopped", "pilot_mode_change")]

    # When the incidents are listed
    fs, stop = incidents([failsafe(41.0)], events)

    # Then the failsafe comes first and has no companion reason; the stop carries the autopilot's words
    assert (fs["kind"], fs["companion_reason"]) == ("failsafe", None)
    assert stop["autopilot_text"] == "Failsafe: offboard control lost, rtl"


def test_holds_last_until_the_next_decision_and_hear_only_the_autopilot_just_before():
    # Given the autopilot saying something 5 s and 1 s before a hold, then the path clearing 2.5 s later
    events = [said(10.0, "Takeoff detected", source="autopilot"),
              said(14.0, "Home position set", source="autopilot"),
              said(15.0, "No path around animals: holding", "no_path"),
              said(17.5, "Path clear: following mission", "nominal")]

    # When the incidents are listed
    (hold,) = incidents([], events)

    # Then the hold lasted until the next decision, and came with what the autopilot said 1 s before only
    assert (hold["kind"], hold["companion_reason"], hold["duration_s"]) == ("hold", "no_path", 2.5)
    assert hold["autopilot_text"] == "Home position set"


def test_each_incident_is_one_summary_line_with_when_where_what_and_why():
    # Given a failsafe
    (fs,) = incidents([failsafe(41.0)], [])

    # When it is written for the summary table, Then one line says when, what, where and why
    (line,) = incident_lines([fs])
    assert line == ('    t    41.0 s  failsafe  N     3.0 E    40.0 alt  20.0 m  offboard control lost -> rtl; '
                    'autopilot: "Failsafe: offboard control lost, rtl"')
