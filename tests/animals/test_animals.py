"""Animal motion models: what the simulated (and replayed) animals do."""

import math

import numpy as np
import pytest

from companion.animals.field import AnimalField
from companion.animals.schema import animals_from_mapping
from companion.animals.specs import AnimalSpec, Bounds, Flee, Herd, RandomWalk, Static, WaypointWalk
from companion.configfiles.reader import load_species
from companion.core.errors import ConfigError, InvalidInput

DT = 1 / 250
FAR = (5000.0, 5000.0, -40.0)


@pytest.fixture(scope="module")
def species():
    return load_species()


def run(field, until_s, drone=FAR, dt=DT):
    t = field.t_s
    while t < until_s - 1e-12:
        t = min(until_s, t + dt)
        field.advance(t, drone)


def herd(n_members=4, motion=None, jitter_m=1.5, flee=None):
    motion = motion or WaypointWalk(((0.0, 300.0),), speed_m_s=1.2)
    offsets = [(0.0, 0.0), (8.0, 5.0), (-6.0, 7.0), (4.0, -9.0), (-3.0, -4.0), (10.0, 10.0)]
    specs = []
    for k in range(n_members):
        on, oe = offsets[k]
        specs.append(AnimalSpec(f"e{k}", "african_elephant" if k else "giraffe", 0.0 + on, 0.0 + oe, 0.0,
                                Herd("h", 0.0, 0.0, motion, on, oe, jitter_m, 4.0), flee))
    return specs


# --- static and waypoint walk -----------------------------------------------

def test_static_animal_never_moves():
    # Given a giraffe standing still
    field = AnimalField([AnimalSpec("g", "giraffe", 12.0, -7.0, 1.5)])

    # When half a minute passes
    run(field, 30.0)

    # Then it is where it was, without a speed
    assert field.positions().tolist() == [[12.0, -7.0, 1.5]]
    assert field.velocities().tolist() == [[0.0, 0.0, 0.0]]


def test_waypoint_walk_reaches_each_waypoint_at_speed_and_stops():
    # Given an impala walking 100 m east then 50 m north at 2 m/s
    walk = WaypointWalk(((0.0, 100.0), (50.0, 100.0)), speed_m_s=2.0)
    field = AnimalField([AnimalSpec("a", "impala", 0.0, 0.0, motion=walk)])

    # When 25 s pass
    run(field, 25.0)

    # Then it is halfway along the first leg, walking at 2 m/s
    assert field.positions()[0, :2] == pytest.approx([0.0, 50.0])
    assert field.velocities()[0, :2] == pytest.approx([0.0, 2.0])

    # And at 60 s it is 20 m up the second leg
    run(field, 60.0)
    assert field.positions()[0, :2] == pytest.approx([20.0, 100.0])

    # And once past the last waypoint it stops there
    run(field, 200.0)
    assert field.positions()[0, :2] == pytest.approx([50.0, 100.0])
    assert field.velocities()[0].tolist() == [0.0, 0.0, 0.0]


def test_waypoint_walk_with_loop_keeps_circling():
    # Given an impala walking a 40 m square loop at 1 m/s
    square = ((0.0, 10.0), (10.0, 10.0), (10.0, 0.0), (0.0, 0.0))
    field = AnimalField([AnimalSpec("a", "impala", 0.0, 0.0, motion=WaypointWalk(square, 1.0, loop=True))])

    # When one lap's time passes
    run(field, 40.0, dt=0.05)                         # exactly one lap of 40 m

    # Then it is back where it began
    assert field.positions()[0, :2] == pytest.approx([0.0, 0.0], abs=1e-9)

    # And 5 s later it is 5 m into its next lap
    run(field, 45.0, dt=0.05)
    assert field.positions()[0, :2] == pytest.approx([0.0, 5.0], abs=1e-9)


def test_waypoint_walk_waits_until_its_start_time():
    # Given a giraffe that starts walking north at 1.5 m/s at 120 s
    walk = WaypointWalk(((100.0, 0.0),), speed_m_s=1.5, start_time_s=120.0)
    field = AnimalField([AnimalSpec("g", "giraffe", 0.0, 0.0, motion=walk)])

    # When 119 s pass
    run(field, 119.0, dt=0.5)

    # Then it has not moved
    assert field.positions()[0, :2].tolist() == [0.0, 0.0]

    # And 10 s after it starts it has walked 15 m
    run(field, 130.0, dt=0.5)
    assert field.positions()[0, 0] == pytest.approx(15.0)


def test_trajectory_does_not_depend_on_the_step_size():
    # Given a herd on a random walk and a walker on a loop
    def final(dt):
        specs = herd(motion=RandomWalk(1.0, Bounds(-30, 30, -30, 30), 40.0, 1.5))
        specs.append(AnimalSpec("w", "impala", 0.0, 0.0,
                                motion=WaypointWalk(((7.0, 3.0), (-5.0, 9.0)), 0.7, loop=True)))
        field = AnimalField(specs, seed=11)

        # When the same field is stepped every 4 ms, or every 0.1 s, for a minute
        run(field, 60.0, dt=dt)
        return field.positions().copy()

    # Then it ends in the same place
    assert final(1 / 250) == pytest.approx(final(0.1), abs=1e-6)


# --- random walk ----------------------------------------------------------------

def random_walkers(seed, n=8):
    box = Bounds(-20.0, 20.0, 100.0, 160.0)
    specs = [AnimalSpec(f"r{i}", "impala", 0.0, 130.0, motion=RandomWalk(2.0, box, 45.0, 2.0))
             for i in range(n)]
    return AnimalField(specs, seed=seed), box


def test_random_walk_is_deterministic_for_a_seed_and_differs_between_seeds():
    # Given eight random walkers, seeded 42 twice and 43 once
    tracks = []
    for seed in (42, 42, 43):
        field, _ = random_walkers(seed)
        samples = []

        # When each field walks for a minute
        for k in range(1, 301):
            field.advance(k * 0.2)
            samples.append(field.positions().copy())
        tracks.append(np.array(samples))

    # Then the same seed walks the same tracks, and another seed others
    assert np.array_equal(tracks[0], tracks[1])
    assert not np.allclose(tracks[0], tracks[2])


def test_random_walk_stays_inside_its_bounds_and_keeps_moving():
    # Given eight random walkers in a box
    field, box = random_walkers(seed=5)
    start = field.positions().copy()
    travelled = np.zeros(len(field))

    # When they walk for ten minutes
    for k in range(1, 3001):                          # 10 minutes at 5 Hz
        before = field.positions().copy()
        field.advance(k * 0.2)
        pos = field.positions()
        travelled += np.hypot(*(pos[:, :2] - before[:, :2]).T)

        # Then they never leave the box
        assert np.all(pos[:, 0] >= box.north_min_m - 1e-6) and np.all(pos[:, 0] <= box.north_max_m + 1e-6)
        assert np.all(pos[:, 1] >= box.east_min_m - 1e-6) and np.all(pos[:, 1] <= box.east_max_m + 1e-6)

    # And each walks at its speed all the while, and ends away from where it began
    assert travelled == pytest.approx(np.full(len(field), 2.0 * 600.0), rel=0.02)
    assert np.all(np.hypot(*(field.positions()[:, :2] - start[:, :2]).T) > 0)


def test_random_walk_turns_no_faster_than_its_turn_rate():
    # Given an impala on a random walk, with walls out of reach
    box = Bounds(-1e4, 1e4, -1e4, 1e4)              # walls out of reach
    field = AnimalField([AnimalSpec("r", "impala", 0.0, 0.0, motion=RandomWalk(1.0, box, 10.0, 2.0))], seed=9)
    headings = []

    # When it walks for six minutes
    for k in range(1, 200):
        field.advance(k * 2.0 + 1.0)                # mid-segment
        v = field.velocities()[0]
        headings.append(math.atan2(v[1], v[0]))

    # Then no turn between its straight legs exceeds its turn rate, yet it turns
    turns = np.abs(np.angle(np.exp(1j * np.diff(headings))))
    assert turns.max() <= math.radians(10.0 * 2.0) + 1e-9
    assert turns.max() > math.radians(5.0)


# --- herds ----------------------------------------------------------------------

def test_herd_members_keep_formation_around_the_moving_centre():
    # Given a herd of five walking east in formation around its centre
    jitter = 1.5
    specs = herd(n_members=5, jitter_m=jitter)
    field = AnimalField(specs, seed=3)
    offsets = np.array([[s.motion.offset_north_m, s.motion.offset_east_m] for s in specs])

    # When it walks for four minutes
    for k in range(1, 1201):                         # 4 minutes at 5 Hz
        field.advance(k * 0.2)
        t = field.t_s
        centre = np.array([0.0, min(1.2 * t, 300.0)])
        deviation = field.positions()[:, :2] - centre - offsets

        # Then every member stays within its jitter of its place around the moving centre
        assert np.all(np.hypot(*deviation.T) <= jitter + 1e-9)

    # And the herd moves at the centre's speed
    v = field.velocities()[:, :2]
    assert np.allclose(v.mean(axis=0), [0.0, 1.2], atol=jitter / 4.0 * 2)


def test_herd_may_mix_species_and_reports_each_member():
    # When a herd mixes a giraffe and elephants
    field = AnimalField(herd(n_members=3))

    # Then each member keeps its species, and reports its own state
    assert field.species == ("giraffe", "african_elephant", "african_elephant")
    states = field.states()
    assert [s.id for s in states] == ["e0", "e1", "e2"]


def test_herd_members_must_agree_on_the_herd():
    # Given a herd member that walks elsewhere than its herd
    specs = herd(n_members=2)
    m = specs[1].motion
    bad = Herd("h", 0.0, 0.0, WaypointWalk(((0.0, 50.0),), 3.0), m.offset_north_m, m.offset_east_m)
    specs[1] = AnimalSpec("e1", "african_elephant", specs[1].north_m, specs[1].east_m, 0.0, bad)

    # Then the field refuses it, naming the disagreement
    with pytest.raises(InvalidInput, match="disagrees"):
        AnimalField(specs)


# --- flee when disturbed --------------------------------------------------------

def test_disturbed_animal_runs_directly_away_then_resumes():
    # Given an elephant that flees drones within 100 m below 60 m
    flee = Flee(speed_m_s=5.0, duration_s=10.0, radius_m=100.0, min_altitude_m=60.0)
    field = AnimalField([AnimalSpec("e", "african_elephant", 0.0, 0.0, flee=flee)])

    # When a drone comes within its radius
    field.advance(0.5, (-50.0, -50.0, -30.0))        # 70.7 m south-west, 30 m up: inside

    # Then it runs directly away at its flee speed
    assert field.fleeing() == (True,)
    v = field.velocities()[0, :2]
    assert np.linalg.norm(v) == pytest.approx(5.0)
    assert v / 5.0 == pytest.approx(np.array([1.0, 1.0]) / math.sqrt(2))

    # And once the drone is gone it stops, after its flee time, where it ran to
    run(field, 30.0, drone=FAR)
    assert field.fleeing() == (False,)
    assert field.velocities()[0].tolist() == [0.0, 0.0, 0.0]   # static again, where it ran to
    assert field.positions()[0, :2] == pytest.approx(np.array([50.0, 50.0]) / math.sqrt(2))


def test_an_animal_keeps_running_while_the_drone_stays_close():
    # Given an elephant that flees drones for 10 s
    flee = Flee(speed_m_s=5.0, duration_s=10.0, radius_m=100.0, min_altitude_m=60.0)
    field = AnimalField([AnimalSpec("e", "african_elephant", 0.0, 0.0, flee=flee)])

    # When the drone chases it
    for k in range(1, 41):                           # the drone chases it for 8 s, 40 m behind
        t = k * 0.2
        n = field.positions()[0, 0]
        field.advance(t, (n - 40.0, 0.0, -20.0))
        # Then it keeps running all the while
        assert field.velocities()[0, 0] == pytest.approx(5.0)

    # And 10 s after the chase ends it stops
    run(field, 8.0 + 10.0 + 0.5)
    assert field.fleeing() == (False,)


def test_drone_above_the_trigger_height_or_outside_the_radius_causes_no_flight():
    # Given an elephant that flees drones within 100 m below 60 m
    flee = Flee(5.0, 10.0, radius_m=100.0, min_altitude_m=60.0)
    field = AnimalField([AnimalSpec("e", "african_elephant", 0.0, 0.0, flee=flee)])

    # When the drone passes straight overhead above 60 m, then low but just outside 100 m
    run(field, 5.0, drone=(0.0, 0.0, -61.0))         # straight overhead, above 60 m
    run(field, 10.0, drone=(0.0, 100.5, -20.0))      # low but just outside 100 m

    # Then it never flees, nor moves
    assert field.fleeing() == (False,)
    assert field.positions()[0].tolist() == [0.0, 0.0, 0.0]


def test_a_disturbed_herd_flees_together_and_then_walks_on():
    # Given a herd walking east, whose members flee drones
    flee = Flee(4.0, 20.0, radius_m=100.0, min_altitude_m=60.0)
    field = AnimalField(herd(n_members=4, flee=flee), seed=1)

    # When, 10 s into its walk, the drone comes within 90 m of its centre
    run(field, 10.0)
    before = field.positions().copy()
    run(field, 11.0, drone=(0.0, 12.0 + 90.0, -40.0))   # 90 m east of the centre (at 12 m)

    # Then all run together, west, away from the drone
    assert all(field.fleeing())
    assert np.all(field.velocities()[:, 1] < -3.0)       # all run west, away from the drone

    # And after their flee time they walk east to the waypoint again, from farther back
    run(field, 40.0)
    assert not any(field.fleeing())
    assert np.all(field.velocities()[:, 1] > 0.5)        # walking east to the waypoint again
    assert np.all(field.positions()[:, 1] < before[:, 1])


# --- stepping contract and speed -----------------------------------------------

def test_time_never_runs_backwards():
    # Given a field at 2 s
    field = AnimalField([AnimalSpec("g", "giraffe", 0.0, 0.0)])
    field.advance(2.0)

    # Then stepping it back to 1 s is refused
    with pytest.raises(InvalidInput):
        field.advance(1.0)

    # And so is a step to a time that is not finite
    for bad in (float("nan"), float("inf")):
        with pytest.raises(InvalidInput):
            field.advance(bad)


def test_positions_are_read_only_views():
    field = AnimalField([AnimalSpec("g", "giraffe", 0.0, 0.0)])
    with pytest.raises(ValueError):
        field.positions()[0, 0] = 5.0


def test_duplicate_ids_are_rejected():
    with pytest.raises(InvalidInput, match="unique"):
        AnimalField([AnimalSpec("g", "giraffe", 0.0, 0.0), AnimalSpec("g", "impala", 1.0, 0.0)])


# --- the scenario's animals: list ------------------------------------------------

def test_animals_list_parses_every_motion_model_and_fills_flee_from_the_species(species):
    # Given an animals list with every motion model, flee settings and a mixed herd
    data = [
        {"id": "g1", "species": "giraffe", "north_m": 10, "east_m": 20},
        {"id": "w1", "species": "impala", "north_m": 0, "east_m": 0, "down_m": 2.5,
         "motion": {"model": "waypoints", "waypoints": [[5, 5], [0, 0]], "speed_m_s": 1, "loop": True}},
        {"id": "r1", "species": "moose", "north_m": 0, "east_m": 0,
         "motion": {"model": "random_walk", "speed_m_s": 0.5,
                    "bounds": {"north_min_m": -10, "north_max_m": 10, "east_min_m": -10, "east_max_m": 10}},
         "flee": {"speed_m_s": 6, "duration_s": 15}},
        {"herd": "h", "north_m": 100, "east_m": 0, "jitter_m": 2,
         "motion": {"model": "waypoints", "waypoints": [[-100, 0]], "speed_m_s": 1.2},
         "flee": {"speed_m_s": 4, "duration_s": 30},
         "members": [{"id": "e1", "species": "african_elephant"},
                     {"id": "e2", "species": "geese", "offset_north_m": 5, "offset_east_m": -3}]},
    ]

    # When it is parsed
    specs = animals_from_mapping(data, "x.yaml", species)

    # Then every animal is made, its motion as written, flee radius and height filled from its species row
    assert [s.id for s in specs] == ["g1", "w1", "r1", "e1", "e2"]
    assert isinstance(specs[0].motion, Static)
    assert specs[1].motion.loop and specs[1].down_m == 2.5
    assert specs[2].flee == Flee(6.0, 15.0, 100.0, 60.0)          # moose row: 100 m below 60 m
    assert specs[4].flee == Flee(4.0, 30.0, 300.0, 100.0)         # geese row
    assert (specs[4].north_m, specs[4].east_m) == (105.0, -3.0)

    # And a species written as a person would is the table's key
    spelled = [{"id": "x", "species": "African Elephant", "north_m": 0, "east_m": 0}]
    assert animals_from_mapping(spelled, "x.yaml", species)[0].species == "african_elephant"

    # And the animals run
    AnimalField(specs)                                              # and they run


@pytest.mark.parametrize("entry, key, why", [
    ({"id": "a", "species": "giraffe", "north_m": 0, "east_m": 0,
      "motion": {"model": "waypoints", "waypoints": [[1, 1]], "speed_m_s": -1}},
     "animals[1].motion.speed_m_s", "must be >= 0"),
    ({"id": "a", "species": "girafe", "north_m": 0, "east_m": 0}, "animals[1].species", "unknown species"),
    ({"id": "a", "species": "giraffe", "north": 0, "east_m": 0}, "animals[1].north_m", "missing"),
    ({"id": "a", "species": "giraffe", "north_m": 0, "east_m": 0, "speed": 3}, "animals[1].speed", "unknown key"),
    ({"id": "a", "species": "chinstrap_penguin_fur_seal_leopard_seal", "north_m": 0, "east_m": 0},
     "animals[1].species", "use an alias (chinstrap_penguin"),
    ({"id": "a", "species": "giraffe", "north_m": 0, "east_m": 0, "motion": {"model": "teleport"}},
     "animals[1].motion.model", "must be one of"),
    ({"id": "a", "species": "giraffe", "north_m": 0, "east_m": 0,
      "motion": {"model": "random_walk", "speed_m_s": 1,
                 "bounds": {"north_min_m": 5, "north_max_m": 10, "east_min_m": -1, "east_max_m": 1}}},
     "animals[1].motion.bounds", "outside the bounds"),
    ({"id": "a", "species": "giraffe", "north_m": 0, "east_m": 0,
      "motion": {"model": "waypoints", "waypoints": [[1, "x"]], "speed_m_s": 1}},
     "animals[1].motion.waypoints[0]", "[north_m, east_m]"),
    ({"id": "g0", "species": "giraffe", "north_m": 1, "east_m": 0}, "animals[1].id", "duplicate animal id"),
    ({"herd": "h", "north_m": 0, "east_m": 0, "members": [{"id": "m", "species": "giraffe", "offset_n": 1}]},
     "animals[1].members[0].offset_n", "unknown key"),
    ({"id": "a", "species": "giraffe", "north_m": 0, "east_m": 0, "flee": {"speed_m_s": 3, "duration_s": 0}},
     "animals[1].flee.duration_s", "must be > 0"),
])
def test_animals_list_errors_name_the_file_and_the_key(species, entry, key, why):
    # Given an animals list with this bad entry after a good one
    data = [{"id": "g0", "species": "giraffe", "north_m": 0, "east_m": 0}, entry]

    # When it is parsed
    # Then the error names the file, the key and why
    with pytest.raises(ConfigError) as err:
        animals_from_mapping(data, "default.yaml", species)
    assert err.value.file == "default.yaml"
    assert err.value.key == key
    assert why in err.value.why
    assert str(err.value).startswith(f"default.yaml: {key}: ")


def test_a_random_walker_that_fled_out_of_its_bounds_walks_back_in():
    # Given an impala on a random walk in a 20 m box, which flees drones
    box = Bounds(-10.0, 10.0, -10.0, 10.0)
    flee = Flee(speed_m_s=6.0, duration_s=10.0, radius_m=50.0)
    field = AnimalField([AnimalSpec("r", "impala", 0.0, 0.0, motion=RandomWalk(1.0, box, 30.0, 2.0), flee=flee)],
                        seed=2)

    # When a drone chases it north, out of the box
    field.advance(0.5, (-20.0, 0.0, -10.0))           # chased north, out of the box
    run(field, 11.0)

    # Then it runs far out of it
    assert field.positions()[0, 0] > 50.0

    # And after three minutes it has walked back in
    run(field, 200.0)                                # ~55 m back at 1 m/s, then wanders inside
    n, e = field.positions()[0, :2]
    assert box.contains(n, e)

    # And it stays inside from then on
    for k in range(1, 300):
        field.advance(200.0 + k)
        assert box.contains(*field.positions()[0, :2])
