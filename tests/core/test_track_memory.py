"""Lost tracks are remembered standing where they were, for a while, so that
turning away from an animal at the detector's range does not make its route
look free (companion.core.track_memory)."""

import pytest

from companion.core.config import TracksConfig
from companion.core.messages import AnimalObservation
from companion.core.tracks import TrackTable


def obs(t=0.0, track_id=1, north=100.0, east=50.0, **kw) -> AnimalObservation:
    kw.setdefault("species", "african_elephant")
    return AnimalObservation(time_s=t, track_id=track_id, north_m=north, east_m=east, down_m=0.0, **kw)


@pytest.fixture
def table() -> TrackTable:
    return TrackTable(TracksConfig(track_timeout_s=5.0, sigma_growth_m_s=0.5, velocity_smoothing_s=0.0,
                                   lost_memory_s=60.0))


def test_a_lost_animal_stays_where_it_was_for_the_memory_and_is_then_gone(table):
    # Given an elephant walking north at 2 m/s, planned around
    table.update(obs(0.0, v_north_m_s=2.0, position_sigma_m=2.0), 0.0)
    table.mark_planned(0.0)

    # When the detector loses it at t = 4 s
    table.update(obs(4.0, north=108.0, v_north_m_s=2.0, lost=True), 4.0)

    # Then it is still predicted, standing where the track put it then, as sure as it was then
    assert table.material_change(4.0) == "track 1 velocity changed 2.0 m/s"      # it stands now
    (kept,) = table.predict(40.0)
    assert (kept.key, kept.north_m, kept.east_m, kept.speed_m_s) == ((0, 1), 108.0, 50.0, 0.0)
    assert kept.sigma_m == pytest.approx(2.0 + 0.5 * 4.0) and kept.sigma_growth_m_s == 0.0
    assert len(table) == 0                                   # it is no live track

    # And it is forgotten once the memory (60 s) is over
    table.mark_planned(64.0)
    assert table.predict(64.1) == ()
    assert table.material_change(64.1) == "track 1 gone"


def test_a_track_that_times_out_is_remembered_too_and_its_next_report_takes_over(table):
    # Given a standing elephant whose reports stop (timeout 5 s)
    table.update(obs(0.0), 0.0)
    assert table.expire(6.0) == [(0, 1)]

    # Then it is still predicted where it stood
    assert [(a.key, a.north_m) for a in table.predict(30.0)] == [((0, 1), 100.0)]

    # And when the same track is reported again, 8 m on, the report is the only answer
    table.update(obs(31.0, north=108.0), 31.0)
    assert [(a.key, a.north_m) for a in table.predict(31.0)] == [((0, 1), 108.0)]


def test_a_new_track_where_a_lost_animal_stood_ends_its_memory_and_one_farther_off_does_not(table):
    # Given two standing elephants 300 m apart, both lost
    table.update(obs(0.0, track_id=1, north=100.0), 0.0)
    table.update(obs(0.0, track_id=2, north=400.0), 0.0)
    table.update(obs(1.0, track_id=1, lost=True), 1.0)
    table.update(obs(1.0, track_id=2, north=400.0, lost=True), 1.0)

    # When the detector finds an animal 20 m from the first under a new id,
    # and one 100 m from the second
    table.update(obs(5.0, track_id=7, north=120.0), 5.0)
    table.update(obs(5.0, track_id=8, north=500.0), 5.0)

    # Then the first is that new track now; the second is still remembered beside its neighbour
    assert [(a.track_id, a.north_m) for a in table.predict(5.0)] == [(2, 400.0), (7, 120.0), (8, 500.0)]


def test_a_doubtful_detection_is_not_remembered(table):
    # Given a detection the classifier doubts (confidence 0.3: a phantom, often) and a sure one
    table.update(obs(0.0, track_id=1, confidence=0.3), 0.0)
    table.update(obs(0.0, track_id=2, north=400.0, confidence=0.9), 0.0)

    # When both are lost
    table.update(obs(1.0, track_id=1, lost=True), 1.0)
    table.update(obs(1.0, track_id=2, north=400.0, lost=True), 1.0)

    # Then only the sure one is remembered
    assert [a.track_id for a in table.predict(2.0)] == [2]


def test_without_a_memory_a_lost_track_is_forgotten_at_once():
    # Given a table with no memory of lost tracks
    table = TrackTable(TracksConfig(track_timeout_s=5.0, lost_memory_s=0.0))
    table.update(obs(0.0), 0.0)

    # When the track is lost
    table.update(obs(1.0, lost=True), 1.0)

    # Then nothing is predicted
    assert table.predict(1.0) == ()
