"""The lockstep world (sim.world): real MAVLink bytes in and out, no sockets,
no clock. Flights, failsafes, the detector and hostile bytes, judged from what
a client receives on the wire."""

import math
import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from companion.configfiles.reader import load_species
from companion.core.frames import GeoOrigin
from companion.mavlink import dialect as d
from companion.mavlink.codec import Codec
from sim.scenario import scenario_from_mapping
from sim.world import World

ORIGIN = GeoOrigin(47.397742, 8.545594, 488.0)
PX4_OFFBOARD = (6 << 16)
PX4_RTL = (4 << 16) | (5 << 24)
PX4_HOLD = (4 << 16) | (3 << 24)


class Client:
    """A lockstep MAVLink peer: encodes what it sends, decodes what the world sends."""

    def __init__(self, world, name="companion", profile="onboard", ids=(245, 191)):
        self.world, self.name = world, name
        world.add_endpoint(name, profile)
        self.tx, self.rx = Codec(*ids), Codec(*ids)
        self.inbox = []
        self.heartbeat = None
        self.position = None

    def send(self, msg):
        self.world.feed(self.tx.encode(msg), self.name)

    def command(self, cmd, *params):
        p = list(params) + [0.0] * (7 - len(params))
        self.send(d.MAVLink_command_long_message(1, 1, cmd, 0, *p))

    def setpoint(self, north, east, down, yaw=0.0):
        self.send(d.MAVLink_set_position_target_local_ned_message(
            int(self.world.now * 1000), 1, 1, d.MAV_FRAME_LOCAL_NED, 2552, north, east, down,
            0, 0, 0, 0, 0, 0, yaw, 0))

    def pump(self, seconds, setpoint=None, rate_hz=20.0, until=None):
        """Step the world; optionally stream a setpoint at rate_hz. Bounded by `seconds`."""
        end, next_sp = self.world.now + seconds, self.world.now
        while self.world.now < end - 1e-9:
            if setpoint is not None and self.world.now >= next_sp - 1e-9:
                self.setpoint(*setpoint)
                next_sp += 1.0 / rate_hz
            self.world.step()
            for msg in self.rx.decode(self.world.drain(self.name)):
                self.inbox.append((self.world.now, msg))
                if msg.get_type() == "HEARTBEAT":
                    self.heartbeat = msg
                elif msg.get_type() == "LOCAL_POSITION_NED":
                    self.position = msg
            if until is not None and until(self):
                return True
        return False

    def messages(self, name):
        return [m for _, m in self.inbox if m.get_type() == name]

    def acks(self, command):
        return [m.result for m in self.messages("COMMAND_ACK") if m.command == command]


def px4_world(**params):
    params.setdefault("SIM_EKF_READY_T", 2.0)
    return World("px4", ORIGIN, param_overrides=params)


def airborne_px4(**params):
    world = px4_world(**params)
    c = Client(world)
    c.pump(2.5)
    c.command(d.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    c.pump(1.5, setpoint=(0.0, 0.0, -10.0))
    c.command(d.MAV_CMD_DO_SET_MODE, 1, 6, 0)
    assert c.pump(15.0, setpoint=(0.0, 0.0, -10.0),
                  until=lambda c: c.position is not None and c.position.z < -9.5)
    assert c.heartbeat.custom_mode == PX4_OFFBOARD
    return world, c


def test_px4_offboard_flight_to_a_point_and_land_over_bytes():
    # Given PX4 airborne in OFFBOARD, fed and read as bytes
    world, c = airborne_px4()

    # When the client streams a setpoint 30 m north, 20 m east
    # Then the vehicle gets there
    assert c.pump(30.0, setpoint=(30.0, 20.0, -10.0),
                  until=lambda c: abs(c.position.x - 30) < 0.5 and abs(c.position.y - 20) < 0.5)

    # When the client then commands a landing
    c.command(d.MAV_CMD_NAV_LAND)

    # Then the vehicle lands there and disarms, says it is on the ground, and the report counts the flight
    assert c.pump(40.0, until=lambda c: not c.heartbeat.base_mode & d.MAV_MODE_FLAG_SAFETY_ARMED)
    assert world.state.on_ground and abs(world.state.north_m - 30) < 1.0
    landed = c.messages("EXTENDED_SYS_STATE")[-1]
    assert landed.landed_state == d.MAV_LANDED_STATE_ON_GROUND
    assert world.report_dict()["flight_time_s"] > 10


def test_px4_offboard_loss_reaches_the_failsafe_mode_within_com_of_loss_t_plus_0_2_s():
    # Given PX4 airborne in OFFBOARD, with no failsafe delay and a 15 m return altitude (no cone:
    # the default RTL_CONE_ANG 45 would keep a return that starts over home from climbing)
    world, c = airborne_px4(COM_FAIL_ACT_T=0.0, RTL_RETURN_ALT=15.0, RTL_CONE_ANG=0)

    # When the client streams setpoints one more second, then stops
    c.pump(1.0, setpoint=(0.0, 0.0, -10.0))
    stop = world.now

    # Then the autopilot switches to RTL within COM_OF_LOSS_T plus 0.2 s
    assert c.pump(1.2, until=lambda c: c.world.autopilot.logic.mode.value == "rtl")
    assert world.autopilot.logic.failsafes[0][0] - stop <= 1.0 + 0.2

    # And the next 1 Hz HEARTBEAT says so, and the report lists the failsafe
    assert c.pump(1.0, until=lambda c: c.heartbeat.custom_mode == PX4_RTL)
    report = world.report_dict()
    assert report["failsafes"] == 1 and report["events"]["failsafes"][0]["mode"] == "rtl"

    # And RTL climbs to RTL_RETURN_ALT, comes home, lands and disarms
    assert c.pump(60.0, until=lambda c: not c.heartbeat.base_mode & d.MAV_MODE_FLAG_SAFETY_ARMED)
    assert report_alt_max(world) >= 14.0
    assert abs(world.state.north_m) < 1.5 and abs(world.state.east_m) < 1.5


def report_alt_max(world):
    return world.report_dict()["path"]["max_altitude_m"]


def test_px4_offboard_loss_with_the_default_failsafe_delay_returns_at_once():
    # Given PX4 airborne in OFFBOARD, with the default failsafe delay (which offboard loss skips)
    world, c = airborne_px4()

    # When the setpoints stop
    stop = world.now
    c.pump(1.2)

    # Then it returns within 1.2 s, saying so in a STATUSTEXT
    assert world.autopilot.logic.mode.value == "rtl"
    assert world.autopilot.logic.failsafes[0][0] - stop <= 1.2
    said = [m.text for m in c.messages("STATUSTEXT") if "Failsafe" in m.text]
    assert said

    # And the report's failsafe says what was said then and where the drone was (10 m up, over the origin)
    (failsafe,) = world.report_dict()["events"]["failsafes"]
    assert failsafe["statustext"] == said[0] == "Failsafe: offboard control lost, rtl"
    where = failsafe["position"]
    assert abs(where["north_m"]) < 1.0 and abs(where["east_m"]) < 1.0 and where["alt_m"] == pytest.approx(10.0, abs=0.5)


def test_px4_offboard_loss_action_hold_is_a_parameter_away():
    # Given PX4 airborne in OFFBOARD, with the RC-loss action set to hold
    world, c = airborne_px4(NAV_RCL_ACT=1)

    # When the setpoints stop
    c.pump(8.0)

    # Then it holds where it was
    assert c.heartbeat.custom_mode == PX4_HOLD and world.autopilot.logic.mode.value == "hold"
    assert world.state.down_m == pytest.approx(-10.0, abs=0.5)


def test_px4_takes_nav_takeoff_altitude_as_amsl_so_mavproxys_takeoff_15_stays_on_the_ground():
    """Real PX4 v1.17 (navigator/takeoff.cpp): 15 m AMSL under a 488 m home is below the
    vehicle, "Already higher than takeoff altitude", no climb, auto-disarm (COM_DISARM_PRFLT)."""
    # Given PX4 ready on the ground at 488 m AMSL, armed in Hold
    world = px4_world()
    c = Client(world)
    c.pump(2.5)
    c.command(d.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    c.pump(0.1)

    # When a client sends MAVProxy's `takeoff 15`: NAV_TAKEOFF with param7 = 15
    c.command(d.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 15.0)
    c.pump(5.0)

    # Then PX4 accepts it, says it is already higher, and does not climb
    assert c.acks(d.MAV_CMD_NAV_TAKEOFF) == [d.MAV_RESULT_ACCEPTED]
    texts = [(m.severity, m.text) for m in c.messages("STATUSTEXT")]
    assert (d.MAV_SEVERITY_CRITICAL, "Already higher than takeoff altitude") in texts
    assert world.state.on_ground and not any("Takeoff complete" in t for _, t in texts)

    # And it disarms itself COM_DISARM_PRFLT (10 s) after arming
    assert world.autopilot.logic.armed
    assert c.pump(6.0, until=lambda c: not c.world.autopilot.logic.armed)
    assert any("auto preflight disarming" in m.text for m in c.messages("STATUSTEXT"))


def test_px4_climbs_to_an_amsl_takeoff_altitude_and_holds_there():
    # Given PX4 ready on the ground at 488 m AMSL, armed
    world = px4_world()
    c = Client(world)
    c.pump(2.5)
    c.command(d.MAV_CMD_COMPONENT_ARM_DISARM, 1)

    # When a client asks for 488 + 15 m AMSL
    c.command(d.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, ORIGIN.alt_m + 15.0)

    # Then it climbs to 15 m above home, and holds there
    assert c.pump(30.0, until=lambda c: c.world.state.down_m < -14.7)
    c.pump(3.0)
    assert c.heartbeat.custom_mode == PX4_HOLD
    assert world.state.down_m == pytest.approx(-15.0, abs=0.4)


def test_ardupilot_guided_arm_takeoff_and_position_target_over_bytes():
    # Given ArduPilot with its position estimate ready at 2 s, asked for local position at 10 Hz
    world = World("ardupilot", ORIGIN, param_overrides={"SIM_EKF_READY_T": 2.0})
    c = Client(world)
    c.command(d.MAV_CMD_SET_MESSAGE_INTERVAL, d.MAVLINK_MSG_ID_LOCAL_POSITION_NED, 100_000)

    # When the origin is not yet set
    c.pump(1.5)

    # Then no position is sent
    assert c.messages("LOCAL_POSITION_NED") == []          # no origin yet

    # And once it is set, the origin is announced once and positions flow
    c.pump(1.0)
    assert len(c.messages("GPS_GLOBAL_ORIGIN")) == 1 and c.messages("LOCAL_POSITION_NED")

    # When the client selects GUIDED, arms and asks for a 10 m take-off
    c.command(d.MAV_CMD_DO_SET_MODE, 1, 4)
    c.command(d.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    c.command(d.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 10.0)
    c.pump(0.01)

    # Then the take-off is accepted and the vehicle climbs to 10 m
    assert c.acks(d.MAV_CMD_NAV_TAKEOFF) == [d.MAV_RESULT_ACCEPTED]
    assert c.pump(20.0, until=lambda c: c.position.z < -9.7)

    # And a position target sent once is flown to and held there
    c.setpoint(20.0, -10.0, -12.0)                          # sent once: GUIDED holds it
    assert c.pump(30.0, until=lambda c: abs(c.position.x - 20) < 0.5 and abs(c.position.y + 10) < 0.5)
    c.pump(5.0)
    assert (world.state.north_m, world.state.east_m) == pytest.approx((20.0, -10.0), abs=0.5)

    # And LAND lands and disarms it
    c.command(d.MAV_CMD_DO_SET_MODE, 1, 9)                  # LAND
    assert c.pump(60.0, until=lambda c: not c.heartbeat.base_mode & d.MAV_MODE_FLAG_SAFETY_ARMED)


def test_ardupilot_disarms_itself_when_takeoff_does_not_follow_arming():
    # Given ArduPilot ready
    world = World("ardupilot", ORIGIN, param_overrides={"SIM_EKF_READY_T": 1.0})
    c = Client(world)
    c.pump(1.5)

    # When the client arms it in GUIDED and never asks for a take-off
    c.command(d.MAV_CMD_DO_SET_MODE, 1, 4)
    c.command(d.MAV_CMD_COMPONENT_ARM_DISARM, 1)

    # Then it stays armed for ten seconds, then disarms itself
    c.pump(9.5)
    assert world.autopilot.logic.armed
    c.pump(1.0)
    assert not world.autopilot.logic.armed


def test_garbage_truncated_and_corrupted_bytes_are_counted_and_never_stop_the_world():
    # Given PX4 and a client
    world = px4_world()
    c = Client(world)
    rng = random.Random(1)
    good = c.tx.encode(d.MAVLink_command_long_message(1, 1, d.MAV_CMD_REQUEST_MESSAGE, 0,
                                                      d.MAVLINK_MSG_ID_AUTOPILOT_VERSION, 0, 0, 0, 0, 0, 0))

    # When random bytes, a truncated packet, a corrupted one and runs of start bytes arrive
    corrupted = bytearray(good)
    corrupted[12] ^= 0xFF
    for chunk in (bytes(rng.randrange(256) for _ in range(2000)), good[:7], bytes(corrupted),
                  b"\xfd" * 300, b"\xfe\x09" + bytes(20)):
        world.feed(chunk, "companion")
        c.pump(0.05)

    # Then the bad bytes are counted against the link
    counters = world.counters()
    assert sum(v for k, v in counters.items() if k.startswith("companion.") and k != "companion.packets") > 0

    # And a good packet after them is still answered, and heartbeats still flow
    world.feed(good, "companion")                           # the link still works
    c.pump(0.1)
    assert c.messages("AUTOPILOT_VERSION")
    assert c.messages("HEARTBEAT")


def test_hostile_field_values_are_counted_not_fatal():
    # Given PX4 and a client
    world = px4_world()
    c = Client(world)
    nan = float("nan")

    # When setpoints, commands and a parameter carry NaN or infinity
    c.send(d.MAVLink_set_position_target_local_ned_message(0, 1, 1, 1, 3576, nan, 0, 0, 0, 0, 0, 0, 0, 0,
                                                           0, 0))
    c.send(d.MAVLink_set_position_target_local_ned_message(0, 1, 1, 1, 3576, float("inf"), 0, 0, 0, 0,
                                                           0, 0, 0, 0, 0, 0))
    c.command(d.MAV_CMD_COMPONENT_ARM_DISARM, nan, nan)
    c.command(d.MAV_CMD_DO_SET_MODE, nan, 6)
    c.send(d.MAVLink_param_set_message(1, 1, b"COM_OF_LOSS_T", nan, d.MAV_PARAM_TYPE_REAL32))
    c.pump(0.1)

    # Then each is counted and ignored: no parameter changes, nothing arms
    counters = world.counters()
    assert counters["ignored_nan_setpoint"] == 2 and counters["rejected_param"] == 1
    assert world.params["COM_OF_LOSS_T"] == 1.0 and not world.autopilot.logic.armed


def test_every_timestamp_is_sim_time_from_boot():
    # Given PX4 and a client
    world = px4_world()
    c = Client(world)

    # When three seconds of sim time pass
    c.pump(3.0)

    # Then the timestamps say three seconds from boot
    attitude = c.messages("ATTITUDE")[-1]
    assert attitude.time_boot_ms == pytest.approx(3000, abs=12)


def detector_world():
    scenario = scenario_from_mapping({
        "origin": {"lat_deg": -19.2, "lon_deg": 23.4, "alt_m": 950},
        "detector": {"range_m": 300, "rate_hz": 5, "dropout_probability": 0, "latency_s": 0.2},
        "animals": [{"id": "ele-1", "species": "african_elephant", "north_m": 120, "east_m": 0}],
    }, file="t.yaml")
    return World.from_scenario(scenario, "px4", param_overrides={"SIM_EKF_READY_T": 1.0})


def test_the_detector_publishes_animal_track_from_its_own_component_on_every_endpoint():
    # Given a world with an elephant 120 m from the drone, an API client and a ground station
    world = detector_world()
    api, gcs = Client(world), Client(world, "gcs", "normal", ids=(255, 190))
    seen = []

    # When the world runs for two seconds
    for _ in range(500):
        world.step()
        for client in (api, gcs):
            for packet in client.rx.decode_packets(world.drain(client.name)):
                if packet.message is not None and packet.message.get_type() == "ANIMAL_TRACK":
                    seen.append((client.name, packet.message.get_srcComponent(), packet.message))

    # Then both endpoints hear ANIMAL_TRACK from the detector's own component, not the autopilot's
    assert {name for name, _, _ in seen} == {"companion", "gcs"}
    assert {comp for _, comp, _ in seen} == {world.detector_component_id} and world.detector_component_id != 1

    # And the track places the elephant where it is
    track = seen[-1][2]
    assert track.species == "african_elephant"
    assert (track.x, track.y) == pytest.approx((120.0, 0.0), abs=15.0)


def test_a_packet_from_the_sims_own_ids_is_not_obeyed():
    # Given PX4 and a client sending with the sim's own ids
    world = px4_world()
    c = Client(world, ids=(1, 1))                 # a looped-back broadcast of our own bytes
    c.pump(2.5)

    # When it asks to arm
    c.command(d.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    c.pump(0.1)

    # Then the sim ignores it as its own echo
    assert not world.autopilot.logic.armed


def test_the_sims_fast_framing_is_byte_identical_to_pymavlink_for_every_message_it_sends():
    # Given a world with a detector, and a client asking for a version, a parameter and a refused arm
    world = detector_world()
    c = Client(world)
    c.command(d.MAV_CMD_REQUEST_MESSAGE, d.MAVLINK_MSG_ID_AUTOPILOT_VERSION)
    c.send(d.MAVLink_param_request_read_message(1, 1, b"COM_OF_LOSS_T", -1))
    c.command(d.MAV_CMD_COMPONENT_ARM_DISARM, 1)           # refused: a STATUSTEXT too

    # When the world runs for a few seconds
    seen = {}
    for _ in range(600):
        world.step()
        for packet in c.rx.decode_packets(world.drain("companion")):
            seen.setdefault(packet.message.get_type(), packet)

    # Then it has sent every kind of message it speaks
    assert {"HEARTBEAT", "ATTITUDE", "STATUSTEXT", "BATTERY_STATUS", "PARAM_VALUE", "AUTOPILOT_VERSION",
            "ANIMAL_TRACK", "COMMAND_ACK", "GLOBAL_POSITION_INT"} <= set(seen)
    # And each packet's bytes are those pymavlink packs from the same message
    for name, packet in seen.items():
        raw = packet.raw
        mav = d.MAVLink(None, srcSystem=raw[5], srcComponent=raw[6])
        mav.seq = raw[4]
        assert packet.message.pack(mav) == raw, name


def test_ardupilot_rtl_climbs_to_rtl_alt_returns_home_lands_and_disarms():
    # Given ArduPilot with a 15 m return altitude, airborne in GUIDED at 25 m north, 15 m east
    world = World("ardupilot", ORIGIN, param_overrides={"SIM_EKF_READY_T": 1.0, "RTL_ALT": 1500.0,
                                                       "RTL_LOIT_TIME": 1000.0})
    c = Client(world)
    c.pump(1.5)
    c.command(d.MAV_CMD_DO_SET_MODE, 1, 4)
    c.command(d.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    c.command(d.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 6.0)
    c.pump(6.0)
    c.setpoint(25.0, 15.0, -6.0)
    c.pump(15.0)
    assert (world.state.north_m, world.state.east_m) == pytest.approx((25.0, 15.0), abs=1.0)

    # When the client commands RTL
    c.command(d.MAV_CMD_NAV_RETURN_TO_LAUNCH)

    # Then it climbs to the return altitude, comes home, lands and disarms, in RTL
    assert c.pump(80.0, until=lambda c: not c.world.autopilot.logic.armed)
    assert c.heartbeat.custom_mode == 6
    assert world.report_dict()["path"]["max_altitude_m"] >= 14.5        # climbed to RTL_ALT first
    assert abs(world.state.north_m) < 1.5 and abs(world.state.east_m) < 1.5 and world.state.on_ground


FLOATS = st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=32),
                   st.sampled_from([0.0, 1.0, -1.0, 21196.0, 4.0, 6.0, 1e30]))


SPECIES = load_species()


@settings(max_examples=40, deadline=None)
@given(flavor=st.sampled_from(["px4", "ardupilot"]), command=st.integers(0, 65535),
       params=st.lists(FLOATS, min_size=7, max_size=7), mask=st.integers(0, 65535),
       frame=st.integers(0, 255), values=st.lists(FLOATS, min_size=11, max_size=11),
       target=st.sampled_from([(1, 1), (0, 0), (1, 0), (2, 1), (1, 200)]))
def test_arbitrary_field_values_never_raise_inside_the_autopilot(flavor, command, params, mask, frame,
                                                                  values, target):
    # Given a world of either flavor, a few moments after boot
    world = World(flavor, ORIGIN, param_overrides={"SIM_EKF_READY_T": 0.0}, species_table=SPECIES)
    c = Client(world)
    c.pump(0.02)

    # When arbitrary commands, setpoints, mode and parameter requests arrive
    c.send(d.MAVLink_command_long_message(*target, command, 0, *params))
    c.send(d.MAVLink_command_int_message(*target, frame, command, 0, 0, *params[:4], 0, 0, params[6]))
    c.send(d.MAVLink_set_position_target_local_ned_message(0, *target, frame, mask, *values))
    c.send(d.MAVLink_set_mode_message(target[0], mask & 0xFF, int(mask) << 8))
    c.send(d.MAVLink_param_set_message(*target, b"COM_OF_LOSS_T", params[0], d.MAV_PARAM_TYPE_REAL32))
    c.pump(0.1)

    # Then no handler raised, and heartbeats flow
    assert world.counters().get("handler_errors", 0) == 0
    assert c.messages("HEARTBEAT") or world.now < 1.0


def test_px4_do_reposition_flies_to_the_point_in_hold_like_mavsdk_goto_location():
    # Given PX4 airborne in OFFBOARD
    world, c = airborne_px4()

    # When the client sends DO_REPOSITION to a point 30 m north, 20 m west, 15 m up
    lat, lon, _ = ORIGIN.to_geodetic(30.0, -20.0)
    c.send(d.MAVLink_command_int_message(1, 1, d.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, d.MAV_CMD_DO_REPOSITION,
                                         0, 0, -1, 0, 0, float("nan"), round(lat * 1e7), round(lon * 1e7), 15.0))

    # Then the vehicle flies there, having accepted it, and holds
    assert c.pump(25.0, until=lambda c: math.dist((c.position.x, c.position.y, c.position.z), (30, -20, -15)) < 0.5)
    assert c.acks(d.MAV_CMD_DO_REPOSITION) == [d.MAV_RESULT_ACCEPTED]
    assert world.autopilot.logic.mode.value == "hold"
