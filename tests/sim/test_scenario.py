"""Scenario files: the shipped scenarios load and are solvable; typos are named."""

import math
import re

import numpy as np
import pytest
import yaml

from companion.animals.field import AnimalField
from companion.animals.specs import Herd, RandomWalk
from companion.configfiles.reader import load_species
from companion.core.errors import ConfigError, NoPath
from companion.core.search import astar
from sim.scenario import default_scenario_path, load_scenario, scenario_from_mapping, scenarios_dir


@pytest.fixture(scope="module")
def species():
    return load_species()


@pytest.fixture(scope="module")
def default(species):
    return load_scenario(default_scenario_path(), species)


def snapshots(scenario, every_s=5.0):
    field = AnimalField(scenario.animals, seed=scenario.seed)
    t = 0.0
    while t <= scenario.time_limit_s:
        field.advance(t)
        yield t, field.positions().copy()
        t += every_s


def keep_out_m(scenario, species, margin_m=0.0):
    return np.array([species.get(a.species).alert_radius_m + margin_m for a in scenario.animals])


def caution_m(scenario, species):
    return np.array([species.get(a.species).caution_radius_m for a in scenario.animals])


# --- the demo scenario ----------------------------------------------------------

def test_default_scenario_is_a_survey_line_over_botswana_at_40_m(default):
    assert default.name == "default" and default.flavor == "px4"
    assert -27.0 < default.origin.lat_deg < -17.0 and 20.0 < default.origin.lon_deg < 29.5
    m = default.mission
    assert m.takeoff_alt_m == 40.0 and m.arm_and_takeoff and m.final_action == "land"
    points = [(w.north_m, w.east_m) for w in m.waypoints]
    longest = max(math.dist(a, b) for a, b in zip(points, points[1:]))
    assert 600.0 <= longest <= 800.0


def test_default_scenario_has_an_elephant_herd_and_other_species(default):
    herds = {}
    for a in default.animals:
        if isinstance(a.motion, Herd):
            herds.setdefault(a.motion.herd_id, []).append(a.species)
    elephants = [h for h in herds.values() if set(h) == {"african_elephant"}]
    assert len(elephants) == 1 and 5 <= len(elephants[0]) <= 8
    speed = next(a.motion.centre_motion.speed_m_s for a in default.animals if a.species == "african_elephant")
    assert 1.0 <= speed <= 1.5
    others = {a.species for a in default.animals} - {"african_elephant"}
    assert len(others) >= 2


def test_the_elephants_cross_the_survey_line_while_the_drone_is_on_it(default, species):
    # Given the demo's survey line and its elephants
    line_north = default.mission.waypoints[1].north_m
    elephant = [i for i, a in enumerate(default.animals) if a.species == "african_elephant"]

    # When the animals move, second by second
    crossing = [t for t, pos in snapshots(default, 1.0) if abs(pos[elephant, 0].mean() - line_north) < 2.0]

    # Then the herd crosses the line between one and five minutes in, while the drone is on it
    assert crossing and 60.0 <= crossing[0] <= 300.0


def test_takeoff_and_landing_point_stays_outside_every_caution_ring(default, species):
    # Given the demo's home point and every animal's caution ring
    home = np.array([default.vehicle.north_m, default.vehicle.east_m])
    ring = caution_m(default, species)

    # When the animals move through the whole flight
    for t, pos in snapshots(default):
        # Then home stays outside every ring, and at least 100 m from every animal
        clearance = np.hypot(*(pos[:, :2] - home).T)
        assert np.all(clearance >= np.maximum(ring, 100.0)), t


def rasterize(pos, radius, north0, east0, cell, shape):
    rows = north0 + (np.arange(shape[0]) + 0.5) * cell
    cols = east0 + (np.arange(shape[1]) + 0.5) * cell
    d2 = (rows[None, :, None] - pos[:, 0, None, None]) ** 2 + (cols[None, None, :] - pos[:, 1, None, None]) ** 2
    return np.any(d2 <= (radius[:, None, None] + cell) ** 2, axis=0)


def test_a_safe_path_between_every_pair_of_mission_points_exists_at_all_times(default, species):
    """Every keep-out grown by 20 m (track noise + stopping distance): home and
    every waypoint are free, and connected, at every moment of the flight."""

    # Given every keep-out grown by 20 m, home and the waypoints, on a 10 m grid
    cell, north0, east0, shape = 10.0, -900.0, -400.0, (190, 170)
    radius = keep_out_m(default, species, margin_m=20.0)
    points = [(default.vehicle.north_m, default.vehicle.east_m)]
    points += [(w.north_m, w.east_m) for w in default.mission.waypoints]
    cells = [(int((n - north0) // cell), int((e - east0) // cell)) for n, e in points]

    # When the animals move through the whole flight
    for t, pos in snapshots(default, 10.0):
        # Then each leg's ends stay free and A* finds a safe path between them
        blocked = rasterize(pos, radius, north0, east0, cell, shape)
        for a, b in zip(cells, cells[1:]):
            assert not blocked[a] and not blocked[b], t
            try:
                astar(blocked, a, b, escape=False)
            except NoPath:
                pytest.fail(f"no safe path {a} -> {b} at t = {t} s")


def test_random_walkers_of_the_default_scenario_start_inside_their_bounds(default):
    for a in default.animals:
        motion = a.motion.centre_motion if isinstance(a.motion, Herd) else a.motion
        if isinstance(motion, RandomWalk):
            start = (a.motion.centre_north_m, a.motion.centre_east_m) if isinstance(a.motion, Herd) \
                else (a.north_m, a.east_m)
            assert motion.bounds.contains(*start)


# --- the test scenarios -----------------------------------------------------------

def test_approaching_animal_walks_through_the_hover_point(species):
    # Given the approaching-animal scenario and its hover point
    s = load_scenario(scenarios_dir() / "approaching_animal.yaml", species)
    hover = np.array([s.mission.waypoints[0].north_m, s.mission.waypoints[0].east_m])

    # When its animal walks
    distances = [float(np.hypot(*(pos[0, :2] - hover))) for _, pos in snapshots(s, 1.0)]

    # Then it starts outside the caution ring and would walk straight through the drone
    assert distances[0] >= 200.0                      # starts outside the caution ring
    assert min(distances) < 2.0                       # would walk straight through the drone


def test_goal_in_zone_blocks_a_waypoint_for_a_while_then_clears_it(species):
    # Given the goal-in-zone scenario and its second waypoint
    s = load_scenario(scenarios_dir() / "goal_in_zone.yaml", species)
    goal = np.array([s.mission.waypoints[1].north_m, s.mission.waypoints[1].east_m])
    radius = species.get(s.animals[0].species).alert_radius_m

    # When its animal moves
    inside = [(t, float(np.hypot(*(pos[0, :2] - goal))) < radius) for t, pos in snapshots(s, 1.0)]

    # Then the waypoint starts inside the keep-out, is blocked for a few minutes, and stays clear after
    blocked_until = max(t for t, blocked in inside if blocked)
    assert inside[0][1] and 150.0 <= blocked_until <= 300.0
    assert not any(blocked for t, blocked in inside if t > blocked_until)


@pytest.mark.parametrize("name", ["default", "approaching_animal", "goal_in_zone"])
def test_each_shipped_scenario_starts_at_least_100_m_from_every_animal(species, name):
    s = load_scenario(scenarios_dir() / f"{name}.yaml", species)
    home = np.array([s.vehicle.north_m, s.vehicle.east_m])
    assert min(math.dist(home, (a.north_m, a.east_m)) for a in s.animals) >= 100.0
    assert s.mission is not None and s.detector.enabled


# --- schema errors -----------------------------------------------------------------

BASE = {"origin": {"lat_deg": -19.0, "lon_deg": 23.0},
        "animals": [{"id": "g", "species": "giraffe", "north_m": 200, "east_m": 0}]}


def with_(path, value):
    data = yaml.safe_load(yaml.safe_dump(BASE))
    *parents, last = path
    node = data
    for key in parents:
        node = node.setdefault(key, {}) if isinstance(key, str) else node[key]
    node[last] = value
    return data


def test_a_minimal_scenario_gets_defaults(species):
    s = scenario_from_mapping(BASE, "min.yaml", species)
    assert s.flavor == "px4" and s.mission is None and s.wind.gust_sigma_m_s == 0.0
    assert s.vehicle.north_m == 0.0 and s.detector.rate_hz == 5.0 and len(s.animals) == 1


def test_a_10_m_s_survey_is_accepted_under_the_default_12_m_s_ceiling(species):
    # Given a scenario whose mission cruises at 10 m/s (PX4's MPC_XY_VEL_MAX default is 12)
    s = scenario_from_mapping(with_(("mission",), {"cruise_speed_m_s": 10.0,
                                                   "waypoints": [{"north_m": 0, "east_m": 500}]}),
                              "fast.yaml", species)
    # Then it loads with that cruise speed, and 13 m/s is still refused
    assert s.mission.cruise_speed_m_s == 10.0
    with pytest.raises(ConfigError) as err:
        scenario_from_mapping(with_(("mission",), {"cruise_speed_m_s": 13.0}), "too_fast.yaml", species)
    assert err.value.key == "mission.cruise_speed_m_s" and "12" in str(err.value)


@pytest.mark.parametrize("path, value, key", [
    (("animal",), [], "animal"),
    (("origin", "lat"), 3, "origin.lat"),
    (("origin", "lat_deg"), 95, "origin.lat_deg"),
    (("flavor",), "px5", "flavor"),
    (("seed",), 1.5, "seed"),
    (("vehicle", "yaw"), 3, "vehicle.yaw"),
    (("wind", "gust_sigma_m_s"), -1, "wind.gust_sigma_m_s"),
    (("detector", "rnge_m"), 100, "detector.rnge_m"),
    (("detector", "dropout_probability"), 1.5, "detector.dropout_probability"),
    (("detector", "enabled"), "yes", "detector.enabled"),
    (("animals", 0, "north_m"), "far", "animals[0].north_m"),
    (("mission",), {"waypoint": []}, "mission.waypoint"),
    (("mission",), {"final_action": "crash"}, "mission.final_action"),
])
def test_scenario_typos_and_bad_values_name_the_file_and_key(species, path, value, key):
    with pytest.raises(ConfigError) as err:
        scenario_from_mapping(with_(path, value), "bad.yaml", species)
    assert err.value.file == "bad.yaml" and err.value.key == key, str(err.value)


def test_a_bad_scenario_file_is_refused_naming_the_file_key_and_why(tmp_path, species):
    # Given a scenario file with a negative walking speed
    path = tmp_path / "typo.yaml"
    path.write_text(yaml.safe_dump(with_(("animals", 0, "motion"), {"model": "waypoints", "speed_m_s": -2,
                                                                      "waypoints": [[0, 0]]})))

    # Then loading it fails, naming the file, the key and why
    with pytest.raises(ConfigError, match=r"^" + re.escape(str(path)) + r": animals\[0\]\.motion\.speed_m_s: must be >= 0"):
        load_scenario(path, species)

    # And a file that is not YAML fails as invalid YAML
    (tmp_path / "broken.yaml").write_text("origin: {lat_deg: [\n")
    with pytest.raises(ConfigError, match="invalid YAML"):
        load_scenario(tmp_path / "broken.yaml", species)


def test_flying_the_default_survey_straight_through_disturbs_the_elephants(default, species):
    """The classic-A* case the demo compares against: climb at home, then fly
    the waypoints in straight lines at cruise speed, ignoring the animals."""
    from sim.judge import Judge

    # Given the demo scenario, its animals and the judge
    m = default.mission
    field = AnimalField(default.animals, seed=default.seed)
    judge = Judge.for_field(field, species)
    legs = [(default.vehicle.north_m, default.vehicle.east_m)] + [(w.north_m, w.east_m) for w in m.waypoints]
    t, dt, pos = 0.0, 0.05, [legs[0][0], legs[0][1], 0.0]

    def advance(vel):
        nonlocal t
        t += dt
        for k in range(3):
            pos[k] += vel[k] * dt
        field.advance(t, pos)
        judge.step(t, pos, vel, field.positions())

    # When the drone climbs at home, then flies the waypoints in straight lines at cruise speed
    while pos[2] > -m.takeoff_alt_m:
        advance((0.0, 0.0, -2.0))
    for (n0, e0), (n1, e1) in zip(legs, legs[1:]):
        length = math.hypot(n1 - n0, e1 - e0)
        vel = (m.cruise_speed_m_s * (n1 - n0) / length, m.cruise_speed_m_s * (e1 - e0) / length, 0.0)
        for _ in range(int(length / m.cruise_speed_m_s / dt)):
            advance(vel)

    # Then it disturbs the elephants
    disturbed = {e.species for e in judge.disturbances()}
    assert "african_elephant" in disturbed
    assert judge.protocol_events()                      # and far too fast in the rings


def test_an_unknown_species_in_a_scenario_file_names_the_file_by_its_full_path(tmp_path, species):
    # Given a scenario file in a folder, one of whose animals is of no known species
    path = tmp_path / "site" / "s.yaml"
    path.parent.mkdir()
    path.write_text(yaml.safe_dump(with_(("animals", 0), {"id": "x-1", "species": "dodo",
                                                          "north_m": 0, "east_m": 0})))
    # When it is loaded, Then the error names the whole path (not only s.yaml) and the key
    with pytest.raises(ConfigError) as err:
        load_scenario(path, species)
    assert err.value.file == str(path) and err.value.key == "animals[0].species"
    assert str(err.value).startswith(f"{path}: animals[0].species: unknown species 'dodo'")
