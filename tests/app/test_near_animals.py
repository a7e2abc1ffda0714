"""Flying near animals, sim and companion stepped together (companion.app.lockstep):
the altitude held inside a caution ring, and the escape from an approaching animal
with a second one walking. The SITL's ground truth judges. Given / When / Then."""

import dataclasses

from companion.app.lockstep import fly
from sim.scenario import scenario_from_mapping

ORIGIN = {"lat_deg": -19.285, "lon_deg": 23.437, "alt_m": 945}
DETECTOR = {"range_m": 400, "rate_hz": 5, "position_sigma_m": 2, "velocity_sigma_m_s": 0.1}


def hover_scenario(animals, seed=2):
    """The drone takes off at home to 30 m and keeps station there (final action hold)."""
    return scenario_from_mapping({
        "seed": seed, "origin": ORIGIN, "detector": DETECTOR, "animals": animals,
        "mission": {"takeoff_alt_m": 30, "cruise_speed_m_s": 5, "acceptance_radius_m": 3,
                    "arm_and_takeoff": True, "final_action": "hold",
                    "waypoints": [{"north_m": 0, "east_m": 0}]},
    })


def giraffe(north_m, east_m, to=None, speed_m_s=0.0, name="giraffe-1"):
    to = to or (north_m, east_m)
    return {"id": name, "species": "giraffe", "north_m": north_m, "east_m": east_m,
            "motion": {"model": "waypoints", "waypoints": [list(to)], "speed_m_s": speed_m_s}}


def test_upward_gusts_while_holding_inside_a_caution_ring_do_not_raise_the_altitude():
    # Given a drone keeping station at 30 m, 185 m from a resting giraffe (inside its 200 m caution ring)
    scenario = hover_scenario([giraffe(185, 0)])
    holding_since = None
    altitudes = []

    def gusts(world, node):
        # When an updraft kicks it upward by 1 m/s every 2 s while it keeps station
        nonlocal holding_since
        if node.phase.name != "HOLDING":
            return
        holding_since = world.now if holding_since is None else holding_since
        if round((world.now - holding_since) / 0.02) % 100 == 50:
            world.state = world.state.replace(v_down_m_s=world.state.v_down_m_s - 1.0)
        altitudes.append(-world.state.down_m)

    fly(scenario, "px4", time_limit_s=80, world_hook=gusts)

    # Then every wobble is taken back out: a minute later it is still at 30 m
    assert len(altitudes) > 2500                        # a minute of station keeping, gusts and all
    assert abs(sum(altitudes[-250:]) / 250 - 30.0) < 0.3


def elephant_walking_at_the_drone():
    return {"id": "elephant-1", "species": "african_elephant", "north_m": 300, "east_m": 0,
            "motion": {"model": "waypoints", "waypoints": [[-400, 0]], "speed_m_s": 1.5}}


def events(result):
    return [e["text"] for e in result.report["companion"]["events"]]


def test_the_escape_from_an_approaching_animal_turns_away_from_a_second_walkers_path():
    # Given a drone keeping station at home, an elephant walking straight at it from 300 m north,
    # and a giraffe walking south in parallel 350 m to the west (seen from 600 m)
    scenario = hover_scenario([elephant_walking_at_the_drone(),
                               giraffe(250, -350, to=(-600, -350), speed_m_s=1.5)], seed=3)
    scenario = dataclasses.replace(scenario, detector=dataclasses.replace(scenario.detector, range_m=600))
    east = []

    # When the companion keeps station there for 100 s
    result = fly(scenario, "px4", time_limit_s=100,
                 world_hook=lambda world, node: east.append(world.state.east_m))

    # Then it steps out of the elephant's way, saying so, on the side away from the giraffe's path,
    # and the giraffe never comes nearer than it was (the west side took it from 414 to 207 m)
    assert "Animal approaching: moving away" in events(result)
    assert min(east) > -5.0 and max(east) > 100.0
    giraffe_report = next(a for a in result.report["animals"] if a["id"] == "giraffe-1")
    assert giraffe_report["min_horizontal_m"] > 400.0
    assert result.report["disturbances"] == 0


def test_hovering_in_the_uncertainty_buffer_of_a_resting_animal_is_no_approaching_animal():
    # Given a drone keeping station 140 m from a resting giraffe: outside its 100 m keep-out
    # (+ sigmas and margin), inside the planner's buffer (uncertainty grown over the horizon, stopping distance)
    result = fly(hover_scenario([giraffe(140, 0)]), "px4", time_limit_s=45)

    # Then the plan leads it out of the buffer as a wait at a safe point, never as an animal approaching
    assert "Goal in animal zone: waiting at safe point" in events(result)
    assert "Animal approaching: moving away" not in events(result)
