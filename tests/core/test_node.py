"""The companion node as a pure state machine: values in, intents out.
Given an autopilot's telemetry / When the node ticks / Then it sends ..."""

import dataclasses

import pytest

from companion.configfiles.reader import load_species
from companion.core.config import CompanionConfig, MissionConfig, Waypoint
from companion.core.flavor import (
    MAV_CMD_COMPONENT_ARM_DISARM,
    MAV_CMD_DO_SET_MODE,
    MAV_CMD_NAV_TAKEOFF,
    MAV_CMD_SET_MESSAGE_INTERVAL,
)
from companion.core.messages import AnimalObservation, Command, OperatorText, OwnHeartbeat, Setpoint
from companion.core.node import ARM_TIMEOUT_S, TAKEOFF_TIMEOUT_S, Node, Phase
from companion.core.safety import Action, Reason, decision_for
from companion.core.state import NedState
from companion.core.telemetry import (
    MAV_AUTOPILOT_ARDUPILOTMEGA,
    MAV_AUTOPILOT_PX4,
    MAV_MODE_FLAG_SAFETY_ARMED,
    CopterMode,
    Heartbeat,
    Px4AutoSubMode,
    Px4MainMode,
    StatusText,
    px4_custom_mode,
)

SPECIES = load_species()
AUTOPILOT = (1, 1)


def config(**mission):
    defaults = dict(takeoff_alt_m=20.0, waypoints=(Waypoint(north_m=0.0, east_m=50.0),),
                    arm_and_takeoff=True, final_action="hold")
    return dataclasses.replace(CompanionConfig(), mission=MissionConfig(**{**defaults, **mission}))


def px4_heartbeat(main=Px4MainMode.AUTO, sub=Px4AutoSubMode.LOITER, armed=False, component=1):
    return Heartbeat(1, component, MAV_AUTOPILOT_PX4, 2, 1 | (MAV_MODE_FLAG_SAFETY_ARMED if armed else 0),
                     px4_custom_mode(main, sub), 3, armed, int(main), int(sub), None)


def copter_heartbeat(mode=CopterMode.STABILIZE, armed=False):
    return Heartbeat(1, 1, MAV_AUTOPILOT_ARDUPILOTMEGA, 2, 1 | (MAV_MODE_FLAG_SAFETY_ARMED if armed else 0),
                     int(mode), 3, armed, None, None, int(mode))


def position(t, north=0.0, east=0.0, down=0.0):
    return NedState(t, north, east, down, 0.0, 0.0, 0.0)


def run(node, hb, t0, t1, *, down=0.0, dt=0.02):
    """Tick from t0 to t1 with fresh telemetry; returns everything sent."""
    out, t = [], t0
    while t < t1:
        node.handle(hb(t) if callable(hb) else hb, t, AUTOPILOT)
        node.handle(position(t, down=down), t, AUTOPILOT)
        out += [(t, item) for item in node.tick(t)]
        node.replan_if_due(t)                              # as every driver does after sending
        t = round(t + dt, 6)
    return out


def commands(out, command):
    return [(t, item) for t, item in out if isinstance(item, Command) and item.command == command]


def texts(out):
    return [item for _, item in out if isinstance(item, OperatorText)]


def said(decision):
    """The STATUSTEXT the node sends for a safety decision."""
    return OperatorText(int(decision.severity), decision.text)


def flying_px4_mission():
    """A node flying its mission on PX4 in OFFBOARD, 20 m up, at t = 2 s."""
    node = Node(config(arm_and_takeoff=False), SPECIES)
    run(node, px4_heartbeat(), 0.0, 1.0, down=-20.0)
    run(node, px4_heartbeat(Px4MainMode.OFFBOARD, 0, armed=True), 1.0, 2.0, down=-20.0)
    assert node.phase is Phase.MISSION
    return node


def test_own_heartbeat_goes_out_at_1_hz_before_anything_is_heard():
    node = Node(config(), SPECIES)
    sent = [item for t in range(0, 300) for item in node.tick(t * 0.01)]
    assert sum(isinstance(i, OwnHeartbeat) for i in sent) == 3
    assert node.phase is Phase.WAIT_AUTOPILOT


def test_binds_only_to_the_autopilot_component_and_ignores_others():
    node = Node(config(), SPECIES)
    node.handle(px4_heartbeat(component=100), 0.0, (1, 100))        # a camera
    assert node.autopilot is None
    node.handle(px4_heartbeat(), 0.0, AUTOPILOT)
    assert node.autopilot == AUTOPILOT and node.flavor.name == "px4"
    node.handle(position(0.0, 5.0), 0.1, (1, 100))                  # telemetry from a stranger
    assert node.position is None and node.counters["ignored_not_from_autopilot"] == 1


def test_asks_for_telemetry_streams_until_position_flows():
    node = Node(config(), SPECIES)
    node.handle(px4_heartbeat(), 0.0, AUTOPILOT)
    sent = [item for t in range(0, 500) for item in node.tick(t * 0.01)]
    requests = [i for i in sent if isinstance(i, Command) and i.command == MAV_CMD_SET_MESSAGE_INTERVAL]
    assert len(requests) >= 2 * 2 and all(i.target_component == 1 for i in requests)
    assert node.phase is Phase.WAIT_POSITION


def test_px4_streams_setpoints_for_a_second_before_requesting_offboard():
    node = Node(config(), SPECIES)
    out = run(node, px4_heartbeat(), 0.0, 3.0)
    setpoints = [t for t, i in out if isinstance(i, Setpoint)]
    offboard = [t for t, c in commands(out, MAV_CMD_DO_SET_MODE) if c.params[1] == Px4MainMode.OFFBOARD]
    assert setpoints and offboard
    assert offboard[0] - setpoints[0] >= 1.0
    rate = (len([t for t in setpoints if t < offboard[0]]) - 1) / (offboard[0] - setpoints[0])
    assert 18.0 <= rate <= 21.0                           # setpoint_rate_hz = 20


def test_px4_arms_only_once_in_offboard_then_climbs_on_setpoints():
    node = Node(config(), SPECIES)
    run(node, px4_heartbeat(), 0.0, 2.0)
    out = run(node, px4_heartbeat(Px4MainMode.OFFBOARD, 0), 2.0, 3.0)
    assert commands(out, MAV_CMD_COMPONENT_ARM_DISARM)
    out = run(node, px4_heartbeat(Px4MainMode.OFFBOARD, 0, armed=True), 3.0, 4.0)
    assert node.phase is Phase.TAKEOFF
    climbs = [i for _, i in out if isinstance(i, Setpoint)]
    assert climbs and climbs[-1].down_m == pytest.approx(-20.0)
    assert not commands(out, MAV_CMD_NAV_TAKEOFF)         # PX4 climbs on our setpoints


def test_ardupilot_takes_off_by_command_straight_after_arming():
    node = Node(config(), SPECIES)
    out = run(node, copter_heartbeat(), 0.0, 1.0)
    assert [c for _, c in commands(out, MAV_CMD_DO_SET_MODE) if c.params[1] == CopterMode.GUIDED]
    assert not [i for _, i in out if isinstance(i, Setpoint)]   # GUIDED needs no proof of life
    run(node, copter_heartbeat(CopterMode.GUIDED), 1.0, 2.0)
    out = run(node, copter_heartbeat(CopterMode.GUIDED, armed=True), 2.0, 2.1)
    takeoff = commands(out, MAV_CMD_NAV_TAKEOFF)
    assert takeoff and takeoff[0][1].params[6] == 20.0           # metres above home (ArduPilot)


def test_no_arming_while_an_animal_is_near_the_launch_point():
    node = Node(config(), SPECIES)
    elephant = AnimalObservation(0.0, 1, "african_elephant", 60.0, 0.0, 0.0, confidence=1.0,
                                 source_component=100)

    def heard(t):
        node.handle(dataclasses.replace(elephant, time_s=t), t, (1, 100))
        return copter_heartbeat(CopterMode.GUIDED)

    out = run(node, heard, 0.0, 5.0)
    assert not commands(out, MAV_CMD_COMPONENT_ARM_DISARM)
    assert any(isinstance(i, OperatorText) and "no climb" in i.text for _, i in out)


def test_a_mode_the_pilot_selects_stops_the_companion_and_it_never_takes_over_again():
    # Given a node the pilot engaged (it waited in WAIT_PILOT) flying its mission
    node = Node(config(arm_and_takeoff=False), SPECIES)
    run(node, px4_heartbeat(), 0.0, 1.0, down=-20.0)
    assert node.phase is Phase.WAIT_PILOT
    run(node, px4_heartbeat(Px4MainMode.OFFBOARD, 0, armed=True), 1.0, 2.0, down=-20.0)
    assert node.phase is Phase.MISSION

    # When the pilot selects POSCTL
    out = run(node, px4_heartbeat(Px4MainMode.POSCTL, 0, armed=True), 2.0, 2.1, down=-20.0)

    # Then the node stops, in the safety table's words and severity
    stop = decision_for(Reason.PILOT_MODE_CHANGE, mode="POSCTL")
    assert stop.action is Action.STOP_COMMANDING and node.phase is Phase.STOPPED
    assert said(stop) in texts(out) and stop.text == "Mode POSCTL: companion stopped"

    # And when OFFBOARD comes back, it never takes over again by itself
    out = run(node, px4_heartbeat(Px4MainMode.OFFBOARD, 0, armed=True), 2.1, 5.0, down=-20.0)
    assert not [i for _, i in out if isinstance(i, (Setpoint, Command))]
    assert node.phase is Phase.STOPPED


def test_every_stop_and_autopilot_statustext_is_kept_with_its_reason_and_where_the_vehicle_was():
    # Given a node flying its mission 20 m up, over a position 1 s old
    node = flying_px4_mission()
    node.handle(position(1.9, north=3.0, east=40.0, down=-20.0), 2.0, AUTOPILOT)

    # When the autopilot says it takes a failsafe, and then switches to its hold
    node.handle(StatusText(2, "Failsafe: offboard control lost, rtl"), 3.0, AUTOPILOT)
    node.handle(px4_heartbeat(armed=True), 3.0, AUTOPILOT)

    # Then the node keeps the autopilot's words, then its own stop with the safety table's reason,
    # each where the vehicle was and on the autopilot's clock (the position's time plus its age)
    heard, stop = node.events[-2:]
    assert (heard.text, heard.autopilot, heard.reason) == ("Failsafe: offboard control lost, rtl", True, None)
    assert (stop.text, stop.autopilot, stop.reason) == ("Mode AUTO.LOITER: companion stopped", False,
                                                        Reason.PILOT_MODE_CHANGE)
    for event in (heard, stop):
        assert (event.position.north_m, event.position.east_m, event.position.down_m) == (3.0, 40.0, -20.0)
        assert event.autopilot_time_s == pytest.approx(2.9)


def test_track_from_an_unconfigured_component_is_counted_and_never_used():
    node = Node(config(), SPECIES)
    obs = AnimalObservation(0.0, 1, "moose", 10.0, 10.0, 0.0, source_component=42)
    node.handle(obs, 0.0, (1, 42))
    assert len(node.tracks) == 0 and node.counters["track_from_unknown_component"] == 1


def test_detector_clock_offset_is_learned_from_the_earliest_arrival():
    node = Node(config(), SPECIES)
    for k, latency in enumerate([0.3, 0.1, 0.5]):
        sent = 1000.0 + k                                  # the detector's own clock
        now = 5.0 + k + latency                            # ours
        node.handle(AnimalObservation(sent, 1, "moose", 10.0 + k, 0.0, 0.0, source_component=100), now, (1, 100))
    (animal,) = node.tracks.predict(7.5)
    # the last report (sent at 1002 = our 7.0 with the 0.1 s least latency seen) is 0.4 s old at 7.5
    assert animal.age_s == pytest.approx(0.4)


def test_shutdown_leaves_the_vehicle_holding_and_says_so():
    # Given a node flying its mission
    node = flying_px4_mission()

    # When the daemon shuts it down
    out = node.shutdown(2.0)

    # Then it hands the vehicle to the autopilot's hold and stops, as the table says
    hold = [i for i in out if isinstance(i, Command) and i.command == MAV_CMD_DO_SET_MODE]
    assert hold and hold[0].params[1:] == (Px4MainMode.AUTO, Px4AutoSubMode.LOITER)
    assert said(decision_for(Reason.SHUTTING_DOWN)) in out and node.phase is Phase.STOPPED


def test_a_mission_without_waypoints_keeps_station_where_it_was_engaged():
    node = Node(config(arm_and_takeoff=False, waypoints=()), SPECIES)
    run(node, px4_heartbeat(), 0.0, 1.0, down=-20.0)
    out = run(node, px4_heartbeat(Px4MainMode.OFFBOARD, 0, armed=True), 1.0, 3.0, down=-20.0)
    assert node.phase is Phase.HOLDING
    last = [i for _, i in out if isinstance(i, Setpoint)][-1]
    assert (last.north_m, last.east_m, last.down_m) == pytest.approx((0.0, 0.0, -20.0), abs=0.1)


def test_a_detector_on_our_clock_keeps_its_latency():
    node = Node(config(), SPECIES)
    node.handle(AnimalObservation(100.0, 1, "moose", 10.0, 0.0, 0.0, source_component=100), 101.0, (1, 100))
    (animal,) = node.tracks.predict(101.0)
    assert animal.age_s == pytest.approx(1.0)            # observed a second before it arrived


def test_ardupilot_repeats_nav_takeoff_until_the_climb_shows():
    node = Node(config(), SPECIES)
    run(node, copter_heartbeat(CopterMode.GUIDED), 0.0, 1.0)
    out = run(node, copter_heartbeat(CopterMode.GUIDED, armed=True), 1.0, 4.0)    # still on the ground
    assert len(commands(out, MAV_CMD_NAV_TAKEOFF)) >= 3                          # one a second
    out = run(node, copter_heartbeat(CopterMode.GUIDED, armed=True), 4.0, 6.0, down=-5.0)
    assert not commands(out, MAV_CMD_NAV_TAKEOFF)                                # climbing: done asking


def test_a_disarm_while_commanding_stops_the_companion():
    # Given a node flying its mission
    node = flying_px4_mission()

    # When the vehicle disarms
    out = run(node, px4_heartbeat(Px4MainMode.OFFBOARD, 0, armed=False), 2.0, 2.5, down=-20.0)

    # Then the node stops and says so in the table's words
    assert node.phase is Phase.STOPPED
    assert said(decision_for(Reason.VEHICLE_DISARMED)) in texts(out)
    assert "disarmed" in decision_for(Reason.VEHICLE_DISARMED).text


def test_an_autopilot_that_never_arms_stops_the_companion_after_the_arming_timeout():
    # Given ArduPilot in GUIDED that ignores every ARM command
    node = Node(config(), SPECIES)

    # When the arming timeout passes
    out = run(node, copter_heartbeat(CopterMode.GUIDED), 0.0, ARM_TIMEOUT_S + 1.0, dt=0.1)

    # Then the node gives up and stops, as the table says
    assert commands(out, MAV_CMD_COMPONENT_ARM_DISARM) and node.phase is Phase.STOPPED
    assert texts(out)[-1] == said(decision_for(Reason.ARM_TIMED_OUT))


def test_a_take_off_that_never_climbs_stops_the_companion_after_the_take_off_timeout():
    # Given ArduPilot armed in GUIDED that never leaves the ground
    node = Node(config(), SPECIES)
    run(node, copter_heartbeat(CopterMode.GUIDED), 0.0, 1.0)
    run(node, copter_heartbeat(CopterMode.GUIDED, armed=True), 1.0, 1.1)
    assert node.phase is Phase.TAKEOFF

    # When the take-off timeout passes
    out = run(node, copter_heartbeat(CopterMode.GUIDED, armed=True), 1.1, 1.1 + TAKEOFF_TIMEOUT_S + 1.0, dt=0.1)

    # Then the node stops, as the table says
    assert node.phase is Phase.STOPPED
    assert texts(out)[-1] == said(decision_for(Reason.TAKEOFF_TIMED_OUT))


def test_messages_the_codec_rejects_are_counted_by_type_and_logged_sparingly(caplog):
    node = Node(config(), SPECIES)
    for k in range(50):
        node.handle_rejected("ANIMAL_TRACK", "non-finite x", k * 0.1)
    assert node.counters["rejected_ANIMAL_TRACK"] == 50
    assert len([r for r in caplog.records if "rejected ANIMAL_TRACK" in r.getMessage()]) == 1
