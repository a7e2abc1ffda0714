"""Flying near animals, sim and companion stepped together (companion.app.lockstep):
the altitude held inside a caution ring, and the escape from an approaching animal
with a second one walking. The SITL's ground truth judges. Given / When / Then."""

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
