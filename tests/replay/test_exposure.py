"""companion.replay.exposure: closest approach and disturbances along a flown track."""

import math

import numpy as np
import pytest

from companion.animals.specs import AnimalSpec, Flee, WaypointWalk
from companion.configfiles.reader import load_species
from companion.core.errors import InvalidInput
from companion.core.species import Species, SpeciesTable
from companion.logs.trajectory import LogStats, Trajectory
from companion.replay.exposure import _inside, compute_exposure, step_times
from tests.shared_data import LOGS

STATS = LogStats(format="test", packets=0)


@pytest.fixture(scope="module")
def species():
    return load_species()


def pass_east(height_m=10.0, north_m=0.0, speed_m_s=5.0, duration_s=40.0, dt_s=0.5):
    """A straight pass eastward from east -100 m at constant height."""
    t = np.arange(0.0, duration_s + 1e-9, dt_s)
    return Trajectory(time_s=t, north_m=np.full_like(t, north_m), east_m=-100.0 + speed_m_s * t,
                      down_m=np.full_like(t, -height_m), source="test", stats=STATS)


def test_vectorised_keepout_agrees_with_species_disturbs_for_every_row(species):
    # Given every species row of configs/species.yaml (cylinders with and without a
    # lid, spheres), and offsets that include each radius and lid exactly
    rows = [species.get(name) for name in species.names()]
    horizontal = sorted({0.0, 1.0, 29.9, 30.0, 50.0, 99.9, 100.0, 150.0, 299.0, 305.0, 500.0, 700.0}
                        | {r.alert_radius_m for r in rows})
    height = sorted({-20.0, 0.0, 29.9, 30.0, 60.0, 100.0, 120.0, 305.0, 400.0}
                    | {r.min_altitude_m for r in rows if r.min_altitude_m is not None})
    h, z = (a.ravel() for a in np.meshgrid(horizontal, height))

    # When the vectorised keep-out test judges them all at once
    got = _inside(np.repeat(h[:, None], len(rows), axis=1), np.repeat(z[:, None], len(rows), axis=1), rows)

    # Then it agrees with each row's own rule everywhere
    want = np.array([[row.disturbs(float(hk), float(zk)) for row in rows] for hk, zk in zip(h, z)])
    assert np.array_equal(got, want)


def test_closest_approach_of_a_straight_pass_beside_a_resting_animal(species):
    # Given a koala (50 m below 30 m) 20 m north of an eastward pass at 10 m height:
    # its closest point is straight abeam, hypot(20, 10) away, at east 0 (t = 20 s)
    koala = AnimalSpec("k", "koala", north_m=20.0, east_m=0.0)

    # When the pass's exposure is computed
    x = compute_exposure(pass_east(), [koala], species).animals[0]

    # Then it measures that closest approach, and the margin to the koala's keep-out
    assert x.min_distance_3d_m == pytest.approx(math.hypot(20, 10))
    assert x.min_horizontal_m == pytest.approx(20.0)
    assert x.time_of_closest_s == pytest.approx(20.0)
    assert x.height_above_at_closest_m == pytest.approx(10.0)
    assert x.drone_at_closest_ned == pytest.approx((0.0, 0.0, -10.0))
    assert x.margin_m == pytest.approx(math.hypot(20, 10) - 50.0)


def test_a_pass_through_the_keepout_is_one_event_from_entry_to_exit(species):
    # Given a koala 20 m north of the pass: inside while hypot(20, east) < 50, i.e. |east| < 45.83 m;
    # east = -100 + 5 t, samples every 0.5 s: first inside at t = 11.0, last at 29.0
    koala = AnimalSpec("k", "koala", north_m=20.0, east_m=0.0)

    # When the pass's exposure is computed
    x = compute_exposure(pass_east(), [koala], species).animals[0]

    # Then the koala is disturbed once, from entry to exit
    assert x.disturbed
    (event,) = x.events
    assert (event.start_s, event.end_s) == (11.0, 29.0)
    assert event.steps == 37
    assert event.min_horizontal_m == pytest.approx(20.0)
    assert x.time_inside_s == pytest.approx(18.0)


def test_flying_above_the_lid_does_not_disturb(species):
    # Given a koala, whose keep-out holds below 30 m above it
    koala = AnimalSpec("k", "koala", north_m=0.0, east_m=0.0)

    # When the drone passes straight over at 35 m
    x = compute_exposure(pass_east(height_m=35.0), [koala], species).animals[0]

    # Then it is not disturbed
    assert x.min_horizontal_m == pytest.approx(0.0)
    assert not x.disturbed


def test_a_far_animal_is_never_disturbed(species):
    # Given a kangaroo 2 km off the pass
    far = AnimalSpec("far", "eastern_grey_kangaroo", north_m=2000.0, east_m=0.0)

    # When the pass's exposure is computed
    report = compute_exposure(pass_east(), [far], species)

    # Then it is not disturbed, and its distance is measured
    assert report.disturbed == ()
    assert report.animals[0].min_horizontal_m == pytest.approx(2000.0)


def test_an_unknown_species_name_is_judged_by_the_precautionary_row(species):
    # Given an animal of a species the table does not know, 120 m off the pass
    odd = AnimalSpec("x", "yeti", north_m=120.0, east_m=0.0)

    # When the pass's exposure is computed
    x = compute_exposure(pass_east(), [odd], species).animals[0]

    # Then it is judged by the precautionary row, and disturbed
    assert x.profile == "unknown" and x.alert_radius_m == 150.0
    assert x.disturbed


def test_a_hole_in_the_log_splits_an_event(species):
    # Given a drone hovering next to a koala, logged at 1 Hz but with nothing between
    # t = 4 and 60 s (more than 5 median steps: the log has a hole there)
    t = np.array([0.0, 1, 2, 3, 4, 60, 61, 62, 63])
    hover = Trajectory(time_s=t, north_m=np.zeros(9), east_m=np.full(9, 10.0), down_m=np.full(9, -5.0),
                       source="test", stats=STATS)

    # When the exposure is computed
    x = compute_exposure(hover, [AnimalSpec("k", "koala", 0.0, 0.0)], species).animals[0]

    # Then the disturbance is two events, not one across the hole
    assert [(e.start_s, e.end_s) for e in x.events] == [(0.0, 4.0), (60.0, 63.0)]
    assert x.time_inside_s == 7.0


def test_a_walking_animal_is_met_where_it_has_walked_to(species):
    # Given a koala walking south from north 200 m at 5 m/s: at t = 20 s it is at north 100,
    # where the drone (hovering at north 100, 10 m up) meets it
    t = np.arange(0.0, 40.01, 0.5)
    hover = Trajectory(time_s=t, north_m=np.full_like(t, 100.0), east_m=np.zeros_like(t),
                       down_m=np.full_like(t, -10.0), source="test", stats=STATS)
    walker = AnimalSpec("w", "koala", 200.0, 0.0, motion=WaypointWalk(((0.0, 0.0),), 5.0))

    # When the exposure is computed
    x = compute_exposure(hover, [walker], species).animals[0]

    # Then the closest approach is there and then
    assert x.time_of_closest_s == pytest.approx(20.0)
    assert x.min_distance_3d_m == pytest.approx(10.0)


def test_an_animal_that_flees_ends_up_farther_than_one_that_stays(species):
    # Given two koalas 20 m off the pass, one that stays and one that flees from drones
    koala = dict(species="koala", north_m=20.0, east_m=0.0)
    stays = AnimalSpec("stays", **koala)
    flees = AnimalSpec("flees", **koala, flee=Flee(speed_m_s=6.0, duration_s=30.0, radius_m=50.0,
                                                   min_altitude_m=30.0))

    # When the pass's exposure is computed
    report = compute_exposure(pass_east(), [stays, flees], species, seed=4)

    # Then the one that flees comes out more than 20 m farther, having moved away from the drone
    assert report.animals[1].min_distance_3d_m > report.animals[0].min_distance_3d_m + 20
    moved = report.animal_ned[-1, 1, :2] - report.animal_ned[0, 1, :2]
    assert moved[0] > 0                       # away from the drone, which passed to its south


def test_the_same_seed_gives_the_same_report(species):
    # Given a koala that flees from drones
    walker = AnimalSpec("r", "koala", 20.0, 0.0, flee=Flee(3.0, 10.0, 50.0, 30.0))

    # When exposure is computed twice with the same seed
    a = compute_exposure(pass_east(), [walker], species, seed=9)
    b = compute_exposure(pass_east(), [walker], species, seed=9)

    # Then the reports are the same
    assert np.array_equal(a.animal_ned, b.animal_ned) and a.animals == b.animals


def test_a_fixed_step_interpolates_the_track_and_keeps_its_last_sample():
    # When a track logged every 2.5 s is stepped every 0.3 s
    times = step_times(pass_east(duration_s=10.0, dt_s=2.5), dt_s=0.3)

    # Then the steps start and end with the track and are 0.3 s apart but the last
    assert times[0] == 0.0 and times[-1] == 10.0
    assert np.allclose(np.diff(times[:-1]), 0.3)


def test_a_fine_step_catches_a_keepout_the_log_samples_jump_over():
    # Given a 4 m sphere around an animal right under a pass sampled every 2 s at
    # 5 m/s (10 m apart, none within 4 m)
    table = SpeciesTable({"tiny": Species("tiny", alert_radius_m=4.0, min_altitude_m=4.0, sphere=True)})
    track = pass_east(height_m=1.0, duration_s=40.0, dt_s=2.0)
    animal = [AnimalSpec("a", "tiny", 0.0, 5.0)]

    # When exposure is computed at the log's samples, then the animal is invisible
    assert not compute_exposure(track, animal, table).animals[0].disturbed

    # And when it is computed every 0.1 s, then the disturbance is caught
    assert compute_exposure(track, animal, table, dt_s=0.1).animals[0].disturbed


@pytest.mark.parametrize("dt", [0.0, -1.0, math.nan, math.inf])
def test_a_bad_step_is_rejected(dt):
    with pytest.raises(InvalidInput, match="dt_s"):
        step_times(pass_east(), dt_s=dt)


def test_no_animals_is_an_empty_report(species):
    report = compute_exposure(pass_east(), [], species)
    assert report.animals == () and report.animal_ned.shape == (report.time_s.size, 0, 3)


LOG = LOGS / "arducopter_quad_flight_dronekit.tlog"


@pytest.mark.skipif(not LOG.is_file(), reason="real logs not present")
def test_on_a_real_flight_an_animal_on_the_path_is_disturbed_and_a_far_one_is_not(species):
    # Given a real flight, a koala on its path halfway through and one 1 km away
    from companion.logs import read_trajectory
    flight = read_trajectory(LOG)
    k = len(flight) // 2
    on_path = AnimalSpec("on", "koala", float(flight.north_m[k]), float(flight.east_m[k]))
    far = AnimalSpec("far", "koala", 1000.0, 1000.0)

    # When the flight's exposure is computed
    on, off = compute_exposure(flight, [on_path, far], species).animals

    # Then the koala on the path is disturbed and the far one is not
    assert on.disturbed and on.min_horizontal_m == pytest.approx(0.0, abs=1e-9)
    assert not off.disturbed and off.margin_m > 1000
