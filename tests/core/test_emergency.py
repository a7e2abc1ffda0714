"""Keep-out emergencies: an animal that closes faster than the drone may back
away inside its caution ring lifts the ring's speed cap, with hysteresis."""

import math

from companion.core.emergency import CLEAR_FACTOR, EmergencyLatch, FleeLimits, time_to_keepout_s
from companion.core.prediction import AnimalZone

LIMITS = FleeLimits(approach_speed_fraction=0.7, sigma_scale=2.0, margin_m=5.0)


def zone(north=150.0, v_north=0.0, keepout=100.0, approach=2.0, blocks=True, sigma=0.0):
    return AnimalZone(0.0, north, 0.0, 0.0, v_north, 0.0, key=(0, 1), species="african_elephant", group=0,
                      sigma_m=sigma, sigma_growth_m_s=0.0, blocks=blocks, keepout_m=keepout,
                      caution_m=2 * keepout, max_approach_speed_m_s=approach, forbid_descent=True)


def test_an_animal_walking_slower_than_the_drone_may_back_away_is_no_emergency():
    # An elephant 150 m north walks at the drone at 1.2 m/s; the drone may back away at 0.7 x 2 m/s
    assert time_to_keepout_s([zone(v_north=-1.2)], 0.0, 0.0, 0.0, LIMITS) == math.inf


def test_a_charging_animal_reaches_the_keepout_in_room_over_the_speed_it_gains():
    # A charge at 5 m/s from 150 m: room = 150 - (100 + 5) = 45 m, gain = 5 - 1.4 = 3.6 m/s
    t = time_to_keepout_s([zone(v_north=-5.0)], 0.0, 0.0, 0.0, LIMITS)
    assert math.isclose(t, 45.0 / 3.6)


def test_inside_the_keepout_is_an_emergency_now_and_overflown_species_never_are():
    assert time_to_keepout_s([zone(north=90.0)], 0.0, 0.0, 0.0, LIMITS) == 0.0
    assert time_to_keepout_s([zone(north=90.0, blocks=False)], 0.0, 0.0, 0.0, LIMITS) == math.inf


def test_the_latch_enters_below_the_threshold_and_leaves_only_well_above_it():
    # Given a latch that enters at 15 s
    latch = EmergencyLatch(enter_s=15.0)

    # When the time to the keep-out falls below 15 s, it is an emergency
    assert not latch.update(0.0, 16.0)
    assert latch.update(1.0, 14.0)

    # And it stays one while the time hovers around the threshold
    assert latch.update(2.0, 20.0)
    assert latch.update(3.0, CLEAR_FACTOR * 15.0)

    # Then it clears only beyond CLEAR_FACTOR x the threshold, and the episode is on record
    assert not latch.update(4.0, CLEAR_FACTOR * 15.0 + 1.0)
    assert latch.episodes == [(1.0, 3.0)]
