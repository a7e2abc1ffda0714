"""The ground-truth judge: disturbances, protocol events, closest approaches."""

import math

import numpy as np
import pytest

from companion.animals.field import AnimalField
from companion.animals.specs import AnimalSpec, WaypointWalk
from companion.configfiles.reader import load_species
from sim.judge import DESCENDING, TOO_FAST, Judge

DT = 1 / 250


@pytest.fixture(scope="module")
def species():
    return load_species()


def fly(judge, animals, start, velocity, duration_s, t0=0.0, dt=DT):
    """Fly a straight line at constant velocity; animals: (N, 3) fixed positions."""
    animals = np.asarray(animals, dtype=float)
    steps = int(round(duration_s / dt))
    for k in range(steps + 1):
        t = t0 + k * dt
        pos = tuple(s + v * k * dt for s, v in zip(start, velocity))
        judge.step(t, pos, velocity, animals)
    return t0 + steps * dt


def one_animal(species, name="african_elephant", at=(0.0, 0.0, 0.0)):
    return Judge(["a1"], [name], species), [at]


# --- disturbances ------------------------------------------------------------

def test_flying_straight_through_a_keep_out_records_exactly_one_disturbance(species):
    # Given an elephant, whose keep-out radius is 100 m
    judge, animals = one_animal(species)

    # When the drone flies 40 m up, east at 5 m/s from 300 m west: the 100 m radius is crossed at t = 40 s
    fly(judge, animals, (0.0, -300.0, -40.0), (0.0, 5.0, 0.0), 120.0)

    # Then one disturbance names the animal, when and where the drone entered and left, and how close it came
    (event,) = judge.disturbances()
    assert event.animal_id == "a1" and event.species == "african_elephant"
    assert 40.0 < event.t_s <= 40.0 + DT + 1e-9
    assert event.horizontal_m == pytest.approx(100.0, abs=5.0 * DT + 1e-6)
    assert event.height_above_m == pytest.approx(40.0)
    assert event.distance_m == pytest.approx(math.hypot(100.0, 40.0), abs=0.05)
    assert 80.0 <= event.exit_t_s <= 80.0 + DT + 1e-9
    assert event.min_distance_m == pytest.approx(40.0, abs=1e-6)

    # And the closest approach is straight overhead, halfway through
    (closest,) = judge.closest()
    assert closest.min_distance_m == pytest.approx(40.0) and closest.min_distance_t_s == pytest.approx(60.0)
    assert closest.min_horizontal_m == pytest.approx(0.0, abs=1e-6)
    assert closest.disturbances == 1


def test_a_disturbance_and_a_closest_approach_say_where_drone_and_animal_were(species):
    # Given an elephant standing at north 50, east 20 (its keep-out radius is 100 m)
    judge, animals = one_animal(species, at=(50.0, 20.0, 0.0))

    # When the drone flies 40 m up, east at 5 m/s along north 50 from 280 m west of it
    fly(judge, animals, (50.0, -260.0, -40.0), (0.0, 5.0, 0.0), 120.0)

    # Then the disturbance says where the drone entered (100 m west of the animal) and where the animal was
    (event,) = judge.disturbances()
    assert event.drone_ned == pytest.approx((50.0, -80.0, -40.0), abs=5.0 * DT + 0.01)
    assert event.animal_ned == (50.0, 20.0, 0.0)

    # And the closest horizontal approach says where the animal was then (for the map's keep-out ring)
    (closest,) = judge.closest()
    assert closest.animal_at_min_horizontal_ned == (50.0, 20.0, 0.0)


def test_an_animal_never_judged_has_no_closest_position(species):
    # Given an elephant, When the judge is never stepped, Then its closest approach has no position
    judge, _ = one_animal(species)
    (closest,) = judge.closest()
    assert closest.animal_at_min_horizontal_ned is None and closest.min_horizontal_t_s is None


def test_every_new_entry_is_a_new_disturbance(species):
    # Given an elephant
    judge, animals = one_animal(species)

    # When the drone flies through its keep-out, out east, and back through
    t = fly(judge, animals, (0.0, -150.0, -40.0), (0.0, 5.0, 0.0), 60.0, dt=0.01)  # through, out east
    fly(judge, animals, (0.0, 150.0, -40.0), (0.0, -5.0, 0.0), 60.0, t0=t + 0.01, dt=0.01)  # and back

    # Then each entry is a disturbance of its own
    assert [round(e.t_s) for e in judge.disturbances()] == [10, 70]


def test_flying_above_the_min_altitude_of_an_overflight_species_disturbs_nothing(species):
    # Given colonial waterbirds, which the drone may overfly above 61 m
    judge, animals = one_animal(species, "colonial_waterbirds")      # 100 m below 61 m, overflight ok

    # When the drone passes straight over them at 62 m
    fly(judge, animals, (0.0, -300.0, -62.0), (0.0, 8.0, 0.0), 75.0, dt=0.01)

    # Then it disturbs nothing, though it came within 62 m
    assert judge.disturbances() == ()
    assert judge.closest()[0].min_distance_m == pytest.approx(62.0)

    # And the same pass 2 m lower is inside the cylinder: a disturbance
    judge, animals = one_animal(species, "colonial_waterbirds")
    fly(judge, animals, (0.0, -300.0, -60.0), (0.0, 8.0, 0.0), 75.0, dt=0.01)
    assert len(judge.disturbances()) == 1


def test_an_animal_on_raised_ground_measures_height_from_the_animal(species):
    # Given an elephant on a 30 m hill (down = -30)
    judge, animals = one_animal(species, "african_elephant", at=(0.0, 0.0, -30.0))

    # When the drone passes over at 80 m above the origin
    fly(judge, animals, (0.0, -200.0, -80.0), (0.0, 5.0, 0.0), 80.0, dt=0.01)

    # Then the disturbance records it 50 m above the animal
    (event,) = judge.disturbances()
    assert event.height_above_m == pytest.approx(50.0)


@pytest.mark.parametrize("elevation_deg", [0.0, 30.0, 60.0, 90.0])
def test_a_sphere_species_is_disturbed_from_any_direction(species, elevation_deg):
    # Given a humpback, a species disturbed within a sphere
    judge, animals = one_animal(species, "humpback_hawaii")          # 305 m in any direction

    # When the drone comes straight in at 2 m/s from 400 m out, at this elevation
    e = math.radians(elevation_deg)
    unit = (0.0, math.cos(e), -math.sin(e))                          # from the east, going up
    start = tuple(400.0 * u for u in unit)
    velocity = tuple(-2.0 * u for u in unit)                         # straight in at 2 m/s
    fly(judge, animals, start, velocity, 60.0, dt=0.02)              # ends 280 m out

    # Then it disturbs the whale at 305 m, whatever the elevation
    (event,) = judge.disturbances()
    assert event.distance_m == pytest.approx(305.0, abs=0.05)
    assert event.t_s == pytest.approx(47.5, abs=0.03)


def test_a_sphere_species_is_not_disturbed_just_outside_its_radius_above_a_cylinder_lid(species):
    # Given a humpback: 306 m straight up is outside its sphere (a cylinder of 305 m with a 305 m lid agrees)
    # but 300 m east at 250 m up is outside the sphere while inside a cylinder
    judge, animals = one_animal(species, "humpback_hawaii")

    # When the drone hovers 300 m east at 250 m up
    fly(judge, animals, (0.0, 300.0, -250.0), (0.0, 0.0, 0.0), 5.0)

    # Then it disturbs nothing
    assert judge.disturbances() == ()


def test_an_animal_walking_into_a_hovering_drone_is_a_disturbance(species):
    # Given an elephant walking at 1.5 m/s toward a drone hovering 250 m away
    walk = WaypointWalk(((-300.0, 0.0),), speed_m_s=1.5)
    field = AnimalField([AnimalSpec("e", "african_elephant", 250.0, 0.0, motion=walk)])
    judge = Judge.for_field(field, species)
    drone = (0.0, 0.0, -30.0)

    # When the drone hovers for 200 s
    t = 0.0
    for k in range(1, int(200 / 0.02) + 1):
        t = k * 0.02
        field.advance(t, drone)
        judge.step(t, drone, (0.0, 0.0, 0.0), field.positions())

    # Then it is a disturbance once the animal walks within 100 m, yet hovering breaks no protocol
    (event,) = judge.disturbances()
    assert event.t_s == pytest.approx(100.0, abs=0.03)              # 150 m walked at 1.5 m/s
    assert judge.protocol_events() == ()                             # hovering breaks no protocol


def test_the_judge_agrees_with_the_species_ground_truth_rule_everywhere(species):
    # Given every species at the origin, and the drone at random ranges and heights
    rng = np.random.default_rng(1)
    names = species.names()
    judge = Judge([f"a{i}" for i in range(len(names))], names, species)
    animals = np.zeros((len(names), 3))

    # When the judge steps through each
    for k in range(400):
        h = rng.uniform(0.0, 400.0)
        z = rng.uniform(-20.0, 400.0)
        judge.step(float(k), (h, 0.0, -z), (0.0, 0.0, 0.0), animals)

        # Then the animals it counts disturbed are the ones the species rule says
        expected = sorted(n for n in names if species.get(n).disturbs(h, z))
        inside = sorted(names[i] for i in judge._open)
        assert inside == expected, (h, z)


# --- protocol events ----------------------------------------------------------

def test_too_fast_inside_the_caution_ring_is_one_protocol_event(species):
    # Given an elephant
    judge, animals = one_animal(species)          # caution ring 200 m, cap 2 m/s

    # When the drone makes a level pass at 5 m/s that stays 150 m south: never inside the keep-out
    fly(judge, animals, (-150.0, -400.0, -40.0), (0.0, 5.0, 0.0), 160.0)

    # Then there is no disturbance but one too-fast event, from entering the ring to leaving it
    assert judge.disturbances() == ()
    (event,) = judge.protocol_events()
    assert event.kind == TOO_FAST and event.limit == 2.0 and event.value == pytest.approx(5.0)
    ring_entry_s = (400.0 - math.sqrt(200.0 ** 2 - 150.0 ** 2)) / 5.0
    assert event.t_s == pytest.approx(ring_entry_s, abs=DT + 1e-6)
    assert event.end_t_s == pytest.approx((400.0 + math.sqrt(200.0 ** 2 - 150.0 ** 2)) / 5.0, abs=DT + 1e-6)


def test_slow_level_flight_inside_the_caution_ring_breaks_no_protocol(species):
    # Given an elephant
    judge, animals = one_animal(species)

    # When the drone flies level at 1.9 m/s through its caution ring
    fly(judge, animals, (-150.0, -250.0, -40.0), (0.0, 1.9, 0.0), 250.0, dt=0.02)

    # Then no protocol is broken
    assert judge.protocol_events() == ()


def test_the_speed_limit_is_on_3d_speed_so_a_fast_climb_counts(species):
    # Given an elephant
    judge, animals = one_animal(species)

    # When the drone climbs at 3 m/s inside its caution ring
    fly(judge, animals, (-150.0, 0.0, -10.0), (0.0, 0.0, -3.0), 5.0)   # climbing at 3 m/s

    # Then that is too fast, though it flies no speed across the ground
    (event,) = judge.protocol_events()
    assert event.kind == TOO_FAST


def test_descending_inside_the_caution_ring_is_a_protocol_event(species):
    # Given an elephant
    judge, animals = one_animal(species)

    # When the drone sinks at 0.5 m/s inside its caution ring
    fly(judge, animals, (-150.0, 0.0, -50.0), (0.0, 0.0, 0.5), 10.0)    # sinking at 0.5 m/s

    # Then it is a descending event against the 0.2 m/s limit
    (event,) = judge.protocol_events()
    assert event.kind == DESCENDING and event.value == pytest.approx(0.5) and event.limit == 0.2


def test_a_slow_sink_or_a_descent_outside_the_ring_is_not_an_event(species):
    # Given an elephant
    judge, animals = one_animal(species)

    # When the drone sinks slowly inside its ring and fast outside it
    fly(judge, animals, (-150.0, 0.0, -50.0), (0.0, 0.0, 0.15), 10.0)   # below 0.2 m/s
    fly(judge, animals, (-250.0, 0.0, -50.0), (0.0, 0.0, 1.5), 10.0, t0=20.0)  # outside 200 m

    # Then neither is an event
    assert judge.protocol_events() == ()


def test_a_speed_flickering_about_the_limit_is_one_event_not_dozens(species):
    # Given an elephant
    judge, animals = one_animal(species)

    # When the drone flies 150 m off it at a speed flickering between 1.9 and 2.1 m/s for 10 s
    for k in range(2500):                               # 10 s, speed 1.9 / 2.1 every 0.1 s
        t = k * DT
        speed = 2.1 if int(t * 10) % 2 else 1.9
        judge.step(t, (-150.0, speed * t, -40.0), (0.0, speed, 0.0), np.zeros((1, 3)))

    # Then that is one too-fast event, peaking at 2.1 m/s
    (event,) = judge.protocol_events()
    assert event.peak_value == pytest.approx(2.1)


def test_each_animal_whose_caution_ring_is_entered_gets_its_own_event(species):
    # Given an elephant and a giraffe 600 m apart
    judge = Judge(["e", "g"], ["african_elephant", "giraffe"], species)
    animals = [(0.0, 0.0, 0.0), (0.0, 600.0, 0.0)]

    # When the drone flies fast through both caution rings
    fly(judge, animals, (-150.0, -300.0, -40.0), (0.0, 6.0, 0.0), 200.0, dt=0.01)

    # Then each animal gets its own event
    assert [(e.animal_id, e.kind) for e in judge.protocol_events()] == [("e", TOO_FAST), ("g", TOO_FAST)]


# --- closest approaches -------------------------------------------------------------

def test_closest_approach_is_exact_even_far_outside_every_ring(species):
    # Given a giraffe near the track and geese far from it
    judge = Judge(["near", "far"], ["giraffe", "geese"], species)
    animals = [(0.0, 0.0, 0.0), (900.0, 0.0, 0.0)]

    # When the drone flies past both, outside every ring
    fly(judge, animals, (-250.0, -500.0, -40.0), (0.0, 10.0, 0.0), 100.0)

    # Then each closest approach is exact, with its time and the animal's alert radius, and nothing else is recorded
    near, far = judge.closest()
    assert near.min_horizontal_m == pytest.approx(250.0, abs=1e-3)
    assert near.min_distance_m == pytest.approx(math.hypot(250.0, 40.0), abs=1e-3)
    assert near.min_distance_t_s == pytest.approx(50.0, abs=0.11)
    assert far.min_horizontal_m == pytest.approx(1150.0, abs=1e-3)
    assert near.alert_radius_m == 100.0 and far.alert_radius_m == 300.0
    assert judge.disturbances() == () and judge.protocol_events() == ()
