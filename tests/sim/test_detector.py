"""The emulated detector: range, rate, noise, latency, dropouts, lost tracks, false tracks."""

import numpy as np
import pytest

from companion.animals.field import AnimalField
from companion.animals.specs import AnimalSpec, WaypointWalk
from companion.core.errors import InvalidInput
from sim.detector import Detector, DetectorParams

DT = 0.01
HOVER = (0.0, 0.0, -40.0)


def params(**kw):
    base = dict(range_m=400.0, rate_hz=10.0, position_sigma_m=0.0, velocity_sigma_m_s=0.0,
                latency_s=0.0, dropout_probability=0.0, lost_timeout_s=1.0)
    base.update(kw)
    return DetectorParams(**base)


def run(detector, field, until_s, drone=HOVER, t0=0.0):
    """Step field + detector every DT; return [(release time, observation)]."""
    out = []
    for k in range(int(round(t0 / DT)), int(round(until_s / DT)) + 1):
        t = k * DT
        field.advance(t, drone)
        out += [(t, obs) for obs in detector.update(t, drone, field)]
    return out


def still(north=100.0, east=0.0):
    return AnimalField([AnimalSpec("g", "giraffe", north, east)])


def test_reports_come_at_the_scan_rate_with_species_confidence_and_sigma():
    # When a 5 Hz detector watches a giraffe standing in range for 10 s
    reports = run(Detector(params(rate_hz=5.0, position_sigma_m=4.0, species_confidence=0.8)), still(), 10.0)

    # Then it reports at every scan, with the species' confidence and its sigma, always the same track
    assert len(reports) == 51                              # t = 0, 0.2, ..., 10.0
    obs = reports[7][1]
    assert obs.species == "giraffe" and obs.confidence == 0.8 and obs.position_sigma_m == 4.0
    assert obs.track_id == reports[0][1].track_id and not obs.lost


def test_position_and_velocity_noise_match_their_sigmas():
    # Given a detector with 5 m position and 0.5 m/s velocity noise
    detector = Detector(params(position_sigma_m=5.0, velocity_sigma_m_s=0.5), seed=2)

    # When it watches a standing giraffe for five minutes
    errors = np.array([(o.north_m - 100.0, o.east_m, o.v_north_m_s, o.v_east_m_s, o.down_m)
                       for _, o in run(detector, still(), 300.0)])

    # Then its errors have those spreads around the truth, and none vertically for an animal on the ground
    assert len(errors) == 3001
    assert errors[:, 0].std() == pytest.approx(5.0, rel=0.06)
    assert errors[:, 1].std() == pytest.approx(5.0, rel=0.06)
    assert abs(errors[:, 0].mean()) < 0.3 and abs(errors[:, 1].mean()) < 0.3
    assert errors[:, 2].std() == pytest.approx(0.5, rel=0.06)
    assert np.all(errors[:, 4] == 0.0)                     # on the ground: no vertical noise


def test_the_same_seed_gives_the_same_reports_and_another_seed_does_not():
    # Given a noisy detector with dropouts and false tracks, built from a seed
    def reports(seed):
        d = Detector(params(position_sigma_m=3.0, dropout_probability=0.2, false_track_rate_hz=0.5), seed=seed)
        return [o for _, o in run(d, still(), 20.0)]

    # Then the same seed reports the same, and another seed does not
    assert reports(4) == reports(4)
    assert reports(4) != reports(5)


def test_latency_delays_each_report_and_it_describes_the_animal_as_it_was():
    # Given an elephant walking east at 2 m/s
    walk = WaypointWalk(((100.0, 300.0),), speed_m_s=2.0)
    field = AnimalField([AnimalSpec("e", "african_elephant", 100.0, 0.0, motion=walk)])

    # When a detector with half a second of latency watches it for 10 s
    reports = run(Detector(params(rate_hz=4.0, latency_s=0.5)), field, 10.0)

    # Then each report arrives half a second after its scan and places the animal where it was then
    assert reports[0][0] == pytest.approx(0.5)             # the t = 0 scan, half a second late
    for released, obs in reports:
        assert released - obs.time_s == pytest.approx(0.5, abs=1e-9)
        assert obs.east_m == pytest.approx(2.0 * obs.time_s, abs=1e-9)   # where it was at time_s
        assert obs.v_east_m_s == pytest.approx(2.0)
    assert len(reports) == 39                              # scans 0 .. 9.5 s released by 10 s


def test_dropouts_drop_about_that_fraction_of_reports():
    # Given a detector that drops 30 % of its scans
    detector = Detector(params(dropout_probability=0.3, lost_timeout_s=5.0), seed=8)

    # When it watches a standing giraffe for 200 s
    reports = run(detector, still(), 200.0)

    # Then about 30 % of the reports are missing, each counted, and the track is never lost
    scans = 2001
    assert len(reports) / scans == pytest.approx(0.7, abs=0.035)
    assert detector.dropped == scans - len(reports)
    assert len({o.track_id for _, o in reports}) == 1      # dropouts alone do not lose the track


def test_an_animal_out_of_range_gives_no_reports_then_one_lost_report():
    # Given an impala walking east from 300 m to 600 m at 5 m/s: it leaves the 400 m range at t = 20 s
    walk = WaypointWalk(((0.0, 600.0),), speed_m_s=5.0)
    field = AnimalField([AnimalSpec("w", "impala", 0.0, 300.0, motion=walk)])

    # When the detector watches it for a minute
    reports = run(Detector(params(range_m=400.0, lost_timeout_s=1.5)), field, 60.0, drone=(0.0, 0.0, 0.0))

    # Then it is reported while in range, and once the lost timeout passes, lost once at its last position
    live = [(t, o) for t, o in reports if not o.lost]
    lost = [(t, o) for t, o in reports if o.lost]
    assert max(o.time_s for _, o in live) == pytest.approx(20.0, abs=0.1)
    assert max(o.east_m for _, o in live) <= 400.0
    (t_lost, last) = lost[0]
    assert len(lost) == 1 and last.track_id == live[0][1].track_id
    assert 20.0 + 1.5 < t_lost <= 20.0 + 1.5 + 0.11
    assert last.east_m == pytest.approx(live[-1][1].east_m)   # last known position


def test_a_track_that_comes_back_after_being_lost_gets_a_new_id():
    # Given a giraffe at the edge of a 350 m range
    field = AnimalField([AnimalSpec("g", "giraffe", 0.0, 300.0)])
    detector = Detector(params(range_m=350.0, lost_timeout_s=1.0))

    # When the drone watches it, flies out of range long enough to lose it, and comes back
    first = run(detector, field, 5.0)
    gone = run(detector, field, 10.0, drone=(0.0, -200.0, -40.0), t0=5.0 + DT)   # 500 m away
    back = run(detector, field, 15.0, t0=10.0 + DT)

    # Then the track is reported lost once and comes back with the next id
    assert [o.lost for _, o in gone] == [True]
    assert {o.track_id for _, o in back} == {first[0][1].track_id + 1}


def test_range_is_slant_range():
    def field():
        return AnimalField([AnimalSpec("g", "giraffe", 0.0, 0.0)])
    # Straight overhead at 350 m: horizontally 0 m away, yet out of a 300 m range.
    assert run(Detector(params(range_m=300.0)), field(), 2.0, drone=(0.0, 0.0, -350.0)) == []
    # 250 m out at 150 m: 291.5 m slant, in range.
    assert len(run(Detector(params(range_m=300.0)), field(), 2.0, drone=(0.0, 250.0, -150.0))) == 21


def test_false_tracks_appear_within_range_with_low_confidence_and_end_lost():
    # Given nothing real within range and a detector making up a track each second on average
    field = AnimalField([AnimalSpec("g", "giraffe", 5000.0, 0.0)])     # nothing real in range
    detector = Detector(params(false_track_rate_hz=1.0, false_track_duration_s=2.0, position_sigma_m=1.0), seed=3)

    # When it watches for 200 s
    reports = [o for _, o in run(detector, field, 200.0)]

    # Then about 200 false tracks appear, all in range with low confidence, and all but the youngest end lost
    ids = {o.track_id for o in reports}
    assert 160 <= detector.false_tracks <= 240                         # Poisson(200)
    assert all(o.confidence == 0.3 for o in reports)
    assert all(np.hypot(o.north_m, o.east_m) <= 400.0 + 5.0 for o in reports)
    ended = {o.track_id for o in reports if o.lost}
    assert len(ids - ended) <= 2                                       # all but the youngest ended


def test_a_disabled_detector_reports_nothing():
    assert run(Detector(params(enabled=False)), still(), 5.0) == []


@pytest.mark.parametrize("field, value", [("dropout_probability", 1.5), ("rate_hz", 0.0),
                                          ("range_m", -1.0), ("latency_s", float("nan")),
                                          ("component_id", 0)])
def test_bad_parameters_are_rejected_by_name(field, value):
    with pytest.raises(InvalidInput) as err:
        DetectorParams(**{field: value})
    assert err.value.name == field
