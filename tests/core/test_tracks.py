"""The track table: every observation validated, counted when rejected,
expired on time, predicted at constant velocity with growing uncertainty."""

import math
from dataclasses import replace

import pytest

from companion.core.config import TracksConfig
from companion.core.messages import AnimalObservation, PositionFrame
from companion.core.tracks import REJECT_REASONS, Accepted, TrackRejected, TrackTable


def obs(t=0.0, track_id=1, north=100.0, east=50.0, **kw) -> AnimalObservation:
    kw.setdefault("species", "african_elephant")
    return AnimalObservation(time_s=t, track_id=track_id, north_m=north, east_m=east, down_m=0.0, **kw)


@pytest.fixture
def table() -> TrackTable:
    # No memory of lost tracks here: tests/core/test_track_memory.py has it.
    return TrackTable(TracksConfig(track_timeout_s=5.0, max_speed_m_s=20.0,
                                   species_max_speed_m_s={"african_elephant": 11.0},
                                   sigma_growth_m_s=0.5, lost_memory_s=0.0))


def test_first_report_is_accepted_as_new_and_then_as_an_update(table):
    # When an animal is first reported, it starts a new track
    assert table.update(obs(0.0), 0.0) == Accepted((0, 1), new=True)

    # And its next report updates that track
    assert table.update(obs(1.0, north=101.0), 1.0) == Accepted((0, 1), new=False)
    assert len(table) == 1

    # Then the table predicts from the latest report
    (a,) = table.predict(1.0)
    assert (a.north_m, a.east_m) == (101.0, 50.0)


def test_tracks_with_the_same_id_from_two_detectors_are_two_animals(table):
    # When two detectors report the same track id
    table.update(obs(source_component=100), 0.0)
    table.update(obs(source_component=192, north=300.0), 0.0)

    # Then the table holds two animals, one per detector
    assert table.keys() == [(100, 1), (192, 1)]


BAD = [
    ("non_finite", dict(north=math.nan)),
    ("non_finite", dict(v_east_m_s=math.inf)),
    ("non_finite", dict(position_sigma_m=math.nan)),
    ("non_finite", dict(alert_radius_override_m=math.nan)),
    ("unknown_frame", dict(frame=PositionFrame.GLOBAL_INT)),
    ("bad_confidence", dict(confidence=1.5)),
    ("bad_confidence", dict(confidence=-0.1)),
    ("bad_uncertainty", dict(position_sigma_m=-1.0)),
    ("bad_uncertainty", dict(velocity_sigma_m_s=-0.1)),
    ("bad_uncertainty", dict(position_sigma_m=1000.0)),
    ("bad_override", dict(alert_radius_override_m=-5.0)),
    ("bad_track_id", dict(track_id=-1)),
    ("out_of_range", dict(north=1e7)),
    ("implausible_speed", dict(v_north_m_s=12.0)),               # elephants: 11 m/s cap
    ("future", dict(t=10.0)),
    ("stale", dict(t=-6.0)),
]


@pytest.mark.parametrize("reason,fields", BAD, ids=[f"{r}-{sorted(f)[0]}" for r, f in BAD])
def test_bad_observation_is_rejected_counted_and_never_used(table, reason, fields):
    # When an observation is bad
    result = table.update(obs(**fields), 0.0)

    # Then it is rejected with its reason, counted once, and no track is made or predicted
    assert isinstance(result, TrackRejected) and result.reason == reason
    assert result.reason in REJECT_REASONS
    assert table.rejections == {reason: 1}
    assert len(table) == 0 and table.predict(0.0) == ()


def test_rejected_update_leaves_the_existing_track_untouched(table):
    # Given a track
    table.update(obs(0.0, north=100.0), 0.0)

    # When a report with NaN comes for it
    # Then it is rejected
    assert table.update(obs(1.0, north=math.nan), 1.0).reason == "non_finite"

    # And the track keeps its last good position
    (a,) = table.predict(1.0)
    assert a.north_m == 100.0


def test_global_speed_cap_applies_to_species_without_their_own():
    # Given a speed cap for all species, and a species without its own
    table = TrackTable(TracksConfig(max_speed_m_s=20.0))

    # Then a giraffe under the cap is accepted, and one over it rejected
    assert isinstance(table.update(obs(species="giraffe", v_north_m_s=15.0), 0.0), Accepted)
    assert table.update(obs(track_id=2, species="giraffe", v_north_m_s=25.0), 0.0).reason == "implausible_speed"


def test_a_jump_faster_than_the_species_can_run_is_rejected(table):
    # Given an elephant's track, 1 m uncertain
    table.update(obs(0.0, north=100.0, position_sigma_m=1.0), 0.0)

    # When it moves 18 m in one second, within 11 m/s * 1 s + 3 * (1 + 1) m + 2 m slack = 19 m
    # Then the report is accepted
    assert isinstance(table.update(obs(1.0, north=118.0, position_sigma_m=1.0), 1.0), Accepted)

    # And a 22 m jump in the next second is rejected and counted
    assert table.update(obs(2.0, north=140.0, position_sigma_m=1.0), 2.0).reason == "implausible_jump"
    assert table.rejections == {"implausible_jump": 1}


def test_an_older_report_than_the_one_held_is_out_of_order(table):
    # Given a track last reported at 2 s
    table.update(obs(2.0), 2.0)

    # When a report timed 1.5 s arrives, it is out of order
    assert table.update(obs(1.5), 2.1).reason == "out_of_order"


def test_rejections_are_counted_per_reason(table):
    # When bad reports come, three of one kind and one of another
    for _ in range(3):
        table.update(obs(north=math.nan), 0.0)
    table.update(obs(confidence=2.0), 0.0)

    # Then each reason is counted apart
    assert table.rejections == {"non_finite": 3, "bad_confidence": 1}


def test_lost_flag_drops_the_track_at_once(table):
    # Given a track
    table.update(obs(0.0), 0.0)

    # When its detector says it is lost, the track is dropped at once
    assert table.update(obs(0.5, lost=True), 0.5) == Accepted((0, 1), dropped=True)
    assert len(table) == 0


def test_a_prediction_asked_again_at_the_same_time_follows_every_change_of_the_table(table):
    # Given a track predicted at t = 1 s
    table.update(obs(0.0), 0.0)
    (before,) = table.predict(1.0)

    # When it is reported again, a second track appears, and the first is lost, each at t = 1 s
    table.update(obs(1.0, north=102.0), 1.0)
    (moved,) = table.predict(1.0)
    table.update(obs(1.0, track_id=2, north=400.0), 1.0)
    both = table.predict(1.0)
    table.update(obs(1.0, lost=True), 1.0)

    # Then each answer at the same time is the table's as it is then
    assert (before.north_m, moved.north_m) == (100.0, 102.0)
    assert [a.north_m for a in both] == [102.0, 400.0]
    assert [a.north_m for a in table.predict(1.0)] == [400.0]
    assert table.expire(7.0) == [(0, 2)] and table.predict(1.0) == ()


def test_track_expires_after_track_timeout(table):
    # Given a track with a 5 s timeout
    table.update(obs(0.0), 0.0)

    # Then it is kept and predicted up to the timeout
    assert table.expire(5.0) == [] and len(table.predict(5.0)) == 1

    # And it is never predicted past it, and expires
    assert table.predict(5.1) == ()              # prediction never uses a timed-out track
    assert table.expire(5.1) == [(0, 1)]
    assert len(table) == 0


def test_a_report_after_the_timeout_starts_a_new_track_whether_or_not_expire_ran(table):
    # Given a track
    table.update(obs(0.0, north=100.0), 0.0)

    # When it is reported 6 s later (timeout 5 s), 200 m away
    # Then it starts a new track: there is no jump test against the dead track
    assert table.update(obs(6.0, north=300.0), 6.0) == Accepted((0, 1), new=True)
    assert table.rejections == {}


def test_prediction_is_constant_velocity_with_uncertainty_growing_with_age(table):
    # Given a track moving south-east at a known velocity, 3 m uncertain
    table.update(obs(0.0, north=100.0, east=0.0, v_north_m_s=-1.0, v_east_m_s=2.0,
                     position_sigma_m=3.0, velocity_sigma_m_s=0.2), 0.0)

    # When it is predicted 4 s ahead
    (a,) = table.predict(4.0)

    # Then it has moved at constant velocity
    assert (a.north_m, a.east_m) == pytest.approx((96.0, 8.0))

    # And its uncertainty grows by max(velocity sigma 0.2, configured 0.5) m/s
    assert a.sigma_m == pytest.approx(3.0 + 0.5 * 4.0)
    assert a.age_s == pytest.approx(4.0)
    assert a.at(6.0).sigma_m == pytest.approx(3.0 + 0.5 * 6.0)


def test_velocity_uncertainty_above_the_floor_sets_the_growth(table):
    # Given a track whose velocity is 2 m/s uncertain, above the 0.5 m/s floor
    table.update(obs(0.0, position_sigma_m=1.0, velocity_sigma_m_s=2.0), 0.0)

    # When it is predicted 2 s ahead
    (a,) = table.predict(2.0)

    # Then its uncertainty grows at 2 m/s
    assert a.sigma_m == pytest.approx(5.0)


def test_zero_alert_radius_means_no_override(table):
    # When one report has an alert radius override of zero and another of 180 m
    table.update(obs(alert_radius_override_m=0.0), 0.0)
    table.update(obs(track_id=2, alert_radius_override_m=180.0), 0.0)

    # Then zero means no override, and 180 m is kept
    first, second = table.predict(0.0)
    assert first.alert_radius_override_m is None and second.alert_radius_override_m == 180.0


def test_an_absurd_alert_radius_override_is_rejected_not_planned_around(table):
    """One broken detector report must not block the whole map (or exhaust memory)."""
    # When a report has an absurd alert radius override
    result = table.update(obs(alert_radius_override_m=1e9), 0.0)

    # Then it is rejected and counted, and no track is made
    assert isinstance(result, TrackRejected) and result.reason == "bad_override"
    assert len(table) == 0 and table.rejections == {"bad_override": 1}


class TestMaterialChange:
    def test_any_track_before_the_first_plan_is_material(self, table):
        # Given nothing planned yet, and no track: nothing to change
        assert table.material_change(0.0) is None

        # When a first track comes
        table.update(obs(0.0), 0.0)

        # Then it is a material change
        assert table.material_change(0.0)

    def test_nothing_changed_is_not_material(self, table):
        # Given a track that was planned around
        table.update(obs(0.0, v_north_m_s=1.0), 0.0)
        table.mark_planned(0.0)

        # When the animal walks exactly as predicted
        table.update(obs(2.0, north=102.0, v_north_m_s=1.0), 2.0)

        # Then nothing has changed materially
        assert table.material_change(2.0) is None

    def test_new_track_is_material(self, table):
        # Given a track that was planned around
        table.update(obs(0.0), 0.0)
        table.mark_planned(0.0)

        # When another animal is reported
        table.update(obs(0.5, track_id=2), 0.5)

        # Then that new track is a material change
        assert table.material_change(0.5) == "new track 2"

    def test_lost_track_is_material(self, table):
        # Given a track that was planned around
        table.update(obs(0.0), 0.0)
        table.mark_planned(0.0)

        # When it is lost
        table.update(obs(0.5, lost=True), 0.5)

        # Then that is a material change
        assert table.material_change(0.5) == "track 1 gone"

    def test_moving_more_than_the_threshold_off_the_prediction_is_material(self, table):
        # Given a still animal that was planned around
        table.update(obs(0.0, north=100.0), 0.0)
        table.mark_planned(0.0)

        # When it moves 4 m, that is not material
        table.update(obs(1.0, north=104.0), 1.0)
        assert table.material_change(1.0) is None            # 4 m <= 5 m

        # And when it is 6 m off, beyond the 5 m threshold, it is
        table.update(obs(2.0, north=106.0), 2.0)
        assert table.material_change(2.0) == "track 1 moved 6.0 m"

    def test_velocity_change_beyond_the_threshold_is_material(self, table):
        # Given a still animal that was planned around
        table.update(obs(0.0, v_north_m_s=0.0), 0.0)
        table.mark_planned(0.0)

        # When it starts walking at 1.5 m/s
        table.update(obs(0.1, v_north_m_s=1.5), 0.1)

        # Then that is a material change
        assert table.material_change(0.1) == "track 1 velocity changed 1.5 m/s"

    def test_thresholds_come_from_config(self):
        # Given a move threshold of 1 m
        table = TrackTable(replace(TracksConfig(), replan_move_m=1.0))
        table.update(obs(0.0, north=100.0), 0.0)
        table.mark_planned(0.0)

        # When a still animal moves 1.5 m
        table.update(obs(1.0, north=101.5), 1.0)

        # Then that is a material change
        assert table.material_change(1.0) == "track 1 moved 1.5 m"


def test_a_noisy_walkers_velocity_is_averaged_and_its_sigma_shrinks():
    # Given a detector reporting a 1.5 m/s walker with 0.6 m/s velocity noise at 3 Hz
    import numpy as np
    rng = np.random.default_rng(7)
    table = TrackTable(TracksConfig(velocity_smoothing_s=4.0))
    for k in range(60):
        t = k / 3.0
        vn, ve = -1.5 + rng.normal(0, 0.6), rng.normal(0, 0.6)
        table.update(obs(t, north=300.0 - 1.5 * t, east=0.0, v_north_m_s=vn, v_east_m_s=ve,
                         position_sigma_m=2.0, velocity_sigma_m_s=0.6), t)

    # Then the track's velocity is within a few tenths of the truth, and says so
    (a,) = table.predict(20.0)
    assert math.hypot(a.v_north_m_s + 1.5, a.v_east_m_s) < 0.35
    assert a.velocity_sigma_m_s < 0.25


def test_a_resting_animals_velocity_noise_never_restarts_its_average():
    # Given a resting animal reported at 5 Hz for ten minutes with 0.3 m/s velocity noise
    import numpy as np
    rng = np.random.default_rng(2)
    table = TrackTable(TracksConfig())
    speeds = []
    for k in range(3000):
        t = k / 5.0
        table.update(obs(t, north=100.0 + rng.normal(0, 2.0), east=rng.normal(0, 2.0),
                         v_north_m_s=rng.normal(0, 0.3), v_east_m_s=rng.normal(0, 0.3),
                         position_sigma_m=2.0, velocity_sigma_m_s=0.3), t)
        (a,) = table.predict(t)
        speeds.append(a.speed_m_s)

    # Then once averaged its estimate never jumps to one noisy report's velocity: it never looks walking
    assert max(speeds[50:]) < 0.2


def test_a_charge_is_seen_at_its_first_report_not_averaged_away():
    # Given an animal standing still, reported with 0.3 m/s velocity noise
    table = TrackTable(TracksConfig(velocity_smoothing_s=4.0))
    for k in range(10):
        table.update(obs(k * 0.5, v_north_m_s=0.0, velocity_sigma_m_s=0.3), k * 0.5)

    # When it charges at 6 m/s
    table.update(obs(5.0, v_north_m_s=-6.0, velocity_sigma_m_s=0.3), 5.0)

    # Then the track's velocity is the charge's, at once
    (a,) = table.predict(5.0)
    assert a.v_north_m_s == -6.0
