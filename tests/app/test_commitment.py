"""Commitment on the sweep's hard patterns (issue: competent planning, item 3):
a family draw that once made the drone flip between its options for the
whole flight, flown in lockstep exactly as `companion sweep` flies it."""

from companion.sweep.family import families_dir
from companion.sweep.flight import fly_one


def test_among_dense_walkers_the_drone_keeps_its_decision():
    # Given the dense-walker draw that once flipped between holding, escaping and
    # following 404 times in 2515 s and never finished (seed 7; 38 times in its first 600 s)
    family = str(families_dir() / "dense_walkers.yaml")

    # When its first 600 s are flown with our planner
    flight = fly_one(family, 7, "ours", time_limit_s=600.0)

    # Then nobody is disturbed, nothing breaks the approach protocol, and the
    # safety decision changes twice a minute at most
    assert flight["disturbances"] == 0
    assert flight["protocol_too_fast"] == 0 and flight["protocol_descending"] == 0
    assert flight["decision_changes"] / (flight["flight_time_s"] / 60.0) <= 2.0
