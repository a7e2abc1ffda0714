"""Wilson intervals against known values, and the per-(family, config) summary."""

from __future__ import annotations

import pytest

from companion.sweep.stats import summarize, summary_markdown, wilson


def test_zero_of_a_thousand_gives_the_rule_of_three_like_upper_bound():
    interval = wilson(0, 1000)
    assert interval.low == 0.0
    assert interval.high == pytest.approx(0.0038, abs=5e-5)


def test_half_of_ten():
    interval = wilson(5, 10)
    assert interval.low == pytest.approx(0.2366, abs=1e-4)
    assert interval.high == pytest.approx(0.7634, abs=1e-4)


def test_all_of_n_reaches_one_and_nothing_flown_is_uninformative():
    assert wilson(20, 20).high == 1.0
    assert wilson(20, 20).low == pytest.approx(0.8389, abs=1e-4)
    assert (wilson(0, 0).low, wilson(0, 0).high) == (0.0, 1.0)


def test_k_outside_zero_to_n_is_refused():
    with pytest.raises(ValueError):
        wilson(11, 10)


def _record(config, completed, disturbances, protocol_events, flight_time_s):
    return {"family": "f", "seed": 0, "config": config, "completed": completed, "disturbances": disturbances,
            "protocol_events": protocol_events, "flight_time_s": flight_time_s,
            "mission_time_s": flight_time_s / 2 if completed else None}


def test_summary_per_family_and_config():
    # Given two "ours" flights (one disturbed, 1800 s of flight, 3 protocol events) and one "classic"
    records = [_record("ours", True, 0, 1, 600.0), _record("ours", False, 2, 2, 1200.0),
               _record("classic", True, 0, 0, 300.0)]
    # When summarised
    rows = {r.config: r for r in summarize(records)}
    # Then each config has its own row with rates and intervals
    ours = rows["ours"]
    assert (ours.flights, ours.completed, ours.disturbed_flights) == (2, 1, 1)
    assert ours.disturbances_per_flight == 1.0
    assert ours.protocol_events_per_flight_hour == pytest.approx(6.0)
    assert ours.median_flight_time_s == 900.0
    assert ours.median_mission_time_s == 300.0          # only the completed flight's time to complete
    assert ours.completion == wilson(1, 2)
    assert rows["classic"].disturbed == wilson(0, 1)
    assert "| f | ours | 2 | 1 |" in summary_markdown(list(rows.values()))


def test_breaches_leave_out_keepout_emergencies_and_time_is_paired_with_classic():
    # Given ours and classic on the same two seeds; ours broke the protocol twice, once in an emergency
    ours = [dict(_record("ours", True, 0, 2, 1800.0), seed=1, protocol_too_fast=2, protocol_emergency=1,
                 keepout_emergencies=1, decision_changes=30),
            dict(_record("ours", True, 0, 0, 1800.0), seed=2)]
    classic = [dict(_record("classic", True, 0, 0, 1200.0), seed=1),
               dict(_record("classic", False, 0, 0, 1200.0), seed=2)]
    # When summarised
    rows = {r.config: r for r in summarize(ours + classic)}
    # Then one breach in an hour of flight counts (10 per 10 flight-h), the emergency is counted apart
    assert rows["ours"].breaches_per_10_flight_hours == pytest.approx(10.0)
    assert rows["ours"].keepout_emergencies == 1
    assert rows["ours"].decision_changes_per_minute == pytest.approx(0.5)
    # And the time ratio uses only the seed both completed: 900 s / 600 s
    assert rows["ours"].time_vs_classic == pytest.approx(1.5)
