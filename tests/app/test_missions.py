"""Whole missions, sim and companion stepped together (companion.app.lockstep): the
SITL's ground truth judges every flight, independent of what the companion
believes. Given a scenario / When the companion flies it / Then ...

The long missions fly `direct` (no MAVLink byte round-trip inbound): the same
setpoints and report as over bytes (tests/app/test_lockstep.py), a fifth less CPU."""

import dataclasses
import math

import pytest

from companion.app.lockstep import fly
from companion.core.node import Phase
from companion.core.telemetry import CopterMode, Px4AutoSubMode, Px4MainMode
from companion.mavlink import codec as mav
from companion.mavlink.codec import Codec
from sim.scenario import load_scenario, scenarios_dir


def scenario(name, **changes):
    sc = load_scenario(scenarios_dir() / f"{name}.yaml")
    return dataclasses.replace(sc, **changes) if changes else sc


def disturbed(report):
    return [(a["id"], a["min_horizontal_m"]) for a in report["animals"] if a["disturbances"]]


@pytest.mark.parametrize("flavor", ["px4", "ardupilot"])
def test_default_survey_completes_without_disturbing_any_animal(flavor):
    # When the companion flies the default survey past the elephant herd
    result = fly(scenario("default"), flavor, direct=True)

    # Then it completes the mission without disturbing any animal, and lands at home
    assert result.mission_complete, result.report["companion"]["events"][-5:]
    assert result.report["disturbances"] == 0, disturbed(result.report)
    assert result.node.phase is Phase.DONE           # landed at home, LAND mode in
    assert result.world.state.on_ground


BOTH = pytest.mark.parametrize("flavor", ["px4", "ardupilot"])


@BOTH
def test_classic_astar_of_the_paper_disturbs_the_herd(flavor):
    """The paper's point, measured: n = 0 plans through the alert distance."""
    # When the survey is flown with the paper's classic A* (n = 0)
    result = fly(scenario("default"), flavor, classic=True, direct=True)

    # Then it completes, but its path runs through the alert distance: the elephants are disturbed
    assert result.mission_complete
    assert result.report["disturbances"] > 0
    assert any(animal.startswith("elephant") for animal, _ in disturbed(result.report))

    # And each disturbance says where: the drone on the flight line, at its horizontal distance from the animal
    for event in result.report["events"]["disturbances"]:
        (dn, de, _), (an, ae, _) = event["drone_ned"], event["animal_ned"]
        assert abs(dn) < 5.0 and math.hypot(dn - an, de - ae) == pytest.approx(event["horizontal_m"], abs=0.02)


@BOTH
def test_animal_walking_at_the_hovering_drone_makes_it_retreat(flavor):
    # When an animal walks at the drone hovering on its waypoint
    result = fly(scenario("approaching_animal"), flavor, time_limit_s=300, direct=True)

    # Then the drone moves away, saying so, and never lets it within its alert radius
    assert result.report["disturbances"] == 0, disturbed(result.report)
    events = [e["text"] for e in result.report["companion"]["events"]]
    assert "Animal approaching: moving away" in events
    elephant = result.report["animals"][0]
    assert elephant["min_horizontal_m"] >= elephant["alert_radius_m"]


@BOTH
def test_goal_inside_an_alert_zone_waits_at_a_safe_point_then_completes(flavor):
    # When the survey's goal is inside an alert zone for a while
    result = fly(scenario("goal_in_zone"), flavor, direct=True)

    # Then the drone waits at a safe point, saying so, and completes once the zone clears, disturbing nobody
    events = [e["text"] for e in result.report["companion"]["events"]]
    assert "Goal in animal zone: waiting at safe point" in events
    assert result.mission_complete
    assert result.report["disturbances"] == 0, disturbed(result.report)


@BOTH
def test_noisy_late_and_dropping_detector_still_disturbs_nobody(flavor):
    # Given a detector that is noisy, a second late and drops 40 % of its reports
    base = scenario("approaching_animal")
    harsh = dataclasses.replace(base.detector, position_sigma_m=6.0, velocity_sigma_m_s=0.6,
                                latency_s=1.0, dropout_probability=0.4)

    # When an animal walks at the hovering drone
    result = fly(dataclasses.replace(base, detector=harsh), flavor, time_limit_s=300, direct=True)

    # Then nobody is disturbed, the drone stepped aside early enough to need no emergency and
    # kept the ring's speed, and it did not flip between escaping, waiting and following
    assert result.report["disturbances"] == 0, disturbed(result.report)
    assert result.report["companion"]["keepout_emergencies"] == []
    assert result.report["protocol_events"] == 0, result.report["events"]["protocol"]
    minutes = result.report["sim_time_s"] / 60.0
    assert result.report["companion"]["decision_changes"] / minutes <= 8.0


@BOTH
def test_telemetry_loss_makes_the_companion_hold_position(flavor):
    # Given telemetry lost for three seconds in the middle of the survey
    gap = (60.0, 63.0)
    positions = []

    def watch(world, node):
        if gap[0] + 0.6 <= world.now <= gap[1] and node.last_setpoint is not None:
            sp = node.last_setpoint
            positions.append((sp.north_m, sp.east_m, sp.down_m))

    # When the companion flies it
    result = fly(scenario("default"), flavor, time_limit_s=70,
                 drop_telemetry=lambda t: gap[0] <= t < gap[1], world_hook=watch)

    # Then it says so and holds one fixed point while blind, and the survey resumes after
    events = [e["text"] for e in result.report["companion"]["events"]]
    assert "Telemetry lost: holding position" in events
    assert positions and len(set(positions)) == 1       # one fixed hold point, no path progress
    assert result.node.phase is Phase.MISSION           # and the survey resumes after it


@pytest.mark.parametrize("flavor, pilot_mode", [("px4", (Px4MainMode.AUTO, Px4AutoSubMode.LOITER)),
                                                ("ardupilot", (CopterMode.LOITER, None))])
def test_pilot_mode_change_stops_the_companion_for_good(flavor, pilot_mode):
    # Given a pilot who selects the autopilot's own hold mode 50 s into the survey, from a ground station
    gcs = Codec(255, 190)
    sent_after = []

    def pilot(world, node):
        if "gcs" not in world.endpoints:
            world.add_endpoint("gcs", "normal")
        if abs(world.now - 50.0) < 0.01:
            main, sub = pilot_mode
            msg = (mav.do_set_mode_px4(1, 1, main, sub) if flavor == "px4"
                   else mav.do_set_mode_ardupilot(1, 1, main))
            world.feed(gcs.encode(msg), "gcs")
        world.drain("gcs")
        if world.now > 52.0 and node.phase is Phase.STOPPED:
            sent_after.append(node.last_setpoint)

    # When the companion flies it
    result = fly(scenario("default"), flavor, time_limit_s=80, world_hook=pilot)

    # Then the companion stops, says so, and sends no new setpoint after the takeover, nor takes control back
    assert result.node.phase is Phase.STOPPED
    assert any("companion stopped" in e["text"] for e in result.report["companion"]["events"])
    assert len(set(map(id, sent_after))) <= 1           # no new setpoint after the takeover
    assert result.world.autopilot.logic.mode.value != ("offboard" if flavor == "px4" else "guided")


def test_px4_acking_every_mode_change_twice_changes_nothing():
    """Some PX4 releases ack DO_SET_MODE twice (the MAVLink layer's ACCEPTED,
    then the commander's answer): the node judges modes by HEARTBEAT only."""
    # When the companion flies against a PX4 that acks every mode change twice
    result = fly(scenario("approaching_animal"), "px4", time_limit_s=40,
                 param_overrides={"SIM_SETMODE_ACKS": 2})

    # Then it engages and never stops: it judges modes by HEARTBEAT only
    assert result.node.phase in (Phase.MISSION, Phase.HOLDING)     # engaged, never stopped
    assert result.world.autopilot.logic.mode.value == "offboard"
