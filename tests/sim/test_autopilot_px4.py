"""The PX4 flavor of sim.autopilot.autopilot, message by message: what a MAVLink client
sends, what comes back, and how every SET_POSITION_TARGET_LOCAL_NED type_mask
is turned into a controller target (PX4 mavlink_receiver.cpp semantics)."""

import math
import struct

import pytest

from companion.core.frames import GeoOrigin
from companion.mavlink import dialect as d
from companion.mavlink.codec import Codec
from sim.autopilot.autopilot import Autopilot
from sim.autopilot.modes import Mode
from sim.autopilot.params import params_for
from sim.physics.dynamics import QuadState

ORIGIN = GeoOrigin(47.397742, 8.545594, 488.0)
CLIENT = (245, 191)          # the companion: system 245, MAV_COMP_ID_ONBOARD_COMPUTER
HOVER = QuadState(north_m=10.0, east_m=-4.0, down_m=-15.0, yaw_rad=0.5)


def wire(msg, src=CLIENT):
    """Encode and decode, so the message carries a real header (sender ids)."""
    tx, rx = Codec(*src), Codec(1, 1)
    (out,) = rx.decode(tx.encode(msg))
    return out


def autopilot(**overrides):
    overrides.setdefault("SIM_EKF_READY_T", 1.0)
    ap = Autopilot("px4", ORIGIN, params_for("px4", overrides))
    ap.add_link("api", "onboard")
    return ap


def ready(ap, state=None, t=2.0):
    ap.update(t, state or QuadState.landed(), 0.02)
    return ap


def send(ap, msg, now=2.0, src=CLIENT):
    return [o.message for o in ap.handle(wire(msg, src), now, "api")]


def command(cmd, *params, target=(1, 1)):
    p = list(params) + [0.0] * (7 - len(params))
    return d.MAVLink_command_long_message(target[0], target[1], cmd, 0, *p)


def of_type(messages, name):
    return [m for m in messages if m.get_type() == name]


def airborne_offboard(ap):
    ready(ap)
    send(ap, command(d.MAV_CMD_COMPONENT_ARM_DISARM, 1))
    ap.logic.has_taken_off = True
    ap.state = HOVER
    for i in range(30):
        send(ap, setpoint(3576, x=1.0, y=2.0, z=-3.0), now=2.0 + i * 0.05)
    assert ap.logic.set_mode(3.5, HOVER, Mode.OFFBOARD).accepted
    return ap


def setpoint(mask, frame=d.MAV_FRAME_LOCAL_NED, target=(1, 1), x=1.0, y=2.0, z=-3.0, vx=0.4,
             vy=0.5, vz=-0.6, ax=0.07, ay=0.08, az=-0.09, yaw=0.3, yaw_rate=0.2):
    return d.MAVLink_set_position_target_local_ned_message(
        1234, target[0], target[1], frame, mask, x, y, z, vx, vy, vz, ax, ay, az, yaw, yaw_rate)


# ---------------------------------------------------------------- identity and streams

def test_heartbeat_says_px4_quadrotor_with_custom_mode_and_armed_flags():
    # Given a PX4 autopilot, ready on the ground
    ap = ready(autopilot())

    # When it sends its heartbeat
    (hb,) = [o.message for o in ap.tick(2.0) if o.message.get_type() == "HEARTBEAT"]

    # Then it says PX4 quadrotor, custom mode enabled, disarmed, in Hold
    assert (hb.type, hb.autopilot) == (d.MAV_TYPE_QUADROTOR, d.MAV_AUTOPILOT_PX4)
    assert hb.base_mode & d.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
    assert not hb.base_mode & d.MAV_MODE_FLAG_SAFETY_ARMED
    assert hb.custom_mode == (4 << 16) | (3 << 24)        # AUTO / LOITER = Hold

    # And once armed, its next heartbeat says armed
    send(ap, command(d.MAV_CMD_COMPONENT_ARM_DISARM, 1))
    (hb,) = [o.message for o in ap.tick(3.0) if o.message.get_type() == "HEARTBEAT"]
    assert hb.base_mode & d.MAV_MODE_FLAG_SAFETY_ARMED


def count_streams(ap, seconds, dt=0.004, link="api"):
    counts, t = {}, 0.0
    while t < seconds - 1e-9:
        t += dt
        ap.update(t, ap.state, dt)
        for o in ap.tick(t):
            if o.link in (None, link):
                counts[o.message.get_type()] = counts.get(o.message.get_type(), 0) + 1
    return counts


def test_onboard_link_streams_px4_default_rates():
    # Given a PX4 autopilot with an onboard link
    ap = autopilot(SIM_EKF_READY_T=0.0)

    # When it runs for two seconds
    counts = count_streams(ap, 2.0)

    # Then the link gets PX4's default onboard rates, and every slow stream at least once
    assert counts["LOCAL_POSITION_NED"] == pytest.approx(60, abs=2)      # 30 Hz
    assert counts["ATTITUDE"] == pytest.approx(200, abs=3)               # 100 Hz
    assert counts["GLOBAL_POSITION_INT"] == pytest.approx(100, abs=2)    # 50 Hz
    assert counts["HEARTBEAT"] == pytest.approx(2, abs=1)
    assert counts["EXTENDED_SYS_STATE"] == pytest.approx(10, abs=1)
    for name in ("SYS_STATUS", "GPS_RAW_INT", "ALTITUDE", "HOME_POSITION", "BATTERY_STATUS"):
        assert counts.get(name, 0) >= 1, name


def test_a_ground_station_link_gets_the_slower_normal_profile():
    # Given a PX4 autopilot with a ground station link on the normal profile
    ap = autopilot(SIM_EKF_READY_T=0.0)
    ap.add_link("gcs", "normal")

    # When it runs for two seconds
    counts = count_streams(ap, 2.0, link="gcs")

    # Then the ground station gets the slower rates
    assert counts["LOCAL_POSITION_NED"] == pytest.approx(2, abs=1)
    assert counts["ATTITUDE"] == pytest.approx(40, abs=2)


def test_no_position_telemetry_before_the_estimator_is_ready():
    # Given a PX4 autopilot whose estimator is ready at 5 s
    ap = autopilot(SIM_EKF_READY_T=5.0)

    # When it runs for one second
    counts = count_streams(ap, 1.0)

    # Then it sends no position yet, but heartbeats and attitude
    assert "LOCAL_POSITION_NED" not in counts and "GLOBAL_POSITION_INT" not in counts
    assert counts["HEARTBEAT"] >= 1 and counts["ATTITUDE"] > 50


def test_telemetry_carries_sim_time_and_the_true_state():
    # Given a PX4 autopilot hovering, at sim time 12.345 s
    ap = ready(autopilot(), HOVER, t=12.345)

    # When it builds its position messages
    lpn = ap._build(d.MAVLINK_MSG_ID_LOCAL_POSITION_NED, 12.345)

    # Then they carry that time and the true position, local and global
    assert lpn.time_boot_ms == 12345
    assert (lpn.x, lpn.y, lpn.z) == pytest.approx((10.0, -4.0, -15.0))
    gpi = ap._build(d.MAVLINK_MSG_ID_GLOBAL_POSITION_INT, 12.345)
    lat, lon, _ = ORIGIN.to_geodetic(10.0, -4.0)
    assert gpi.lat == round(lat * 1e7) and gpi.lon == round(lon * 1e7)
    assert gpi.alt == round((488.0 + 15.0) * 1000)


def test_sys_status_reports_healthy_sensors_once_ready_for_mavsdk_health():
    # Given a PX4 autopilot, ready on the ground
    ap = ready(autopilot())

    # When it builds SYS_STATUS and GPS_RAW_INT
    status = ap._build(d.MAVLINK_MSG_ID_SYS_STATUS, 2.0)

    # Then every sensor MAVSDK checks is present, enabled and healthy, with a 3D fix
    for bit in (d.MAV_SYS_STATUS_SENSOR_3D_GYRO, d.MAV_SYS_STATUS_SENSOR_3D_ACCEL,
                d.MAV_SYS_STATUS_SENSOR_3D_MAG, d.MAV_SYS_STATUS_SENSOR_GPS, d.MAV_SYS_STATUS_PREARM_CHECK):
        assert status.onboard_control_sensors_present & bit
        assert status.onboard_control_sensors_enabled & bit
        assert status.onboard_control_sensors_health & bit
    gps = ap._build(d.MAVLINK_MSG_ID_GPS_RAW_INT, 2.0)
    assert gps.fix_type == d.GPS_FIX_TYPE_3D_FIX


# ---------------------------------------------------------------- commands

def test_every_command_is_acked_to_its_sender():
    # Given a PX4 autopilot, ready on the ground
    ap = ready(autopilot())

    # When a client asks it to arm
    (ack,) = of_type(send(ap, command(d.MAV_CMD_COMPONENT_ARM_DISARM, 1)), "COMMAND_ACK")

    # Then the ack goes back to that client, accepted
    assert (ack.command, ack.result) == (d.MAV_CMD_COMPONENT_ARM_DISARM, d.MAV_RESULT_ACCEPTED)
    assert (ack.target_system, ack.target_component) == CLIENT


def test_unknown_commands_are_unsupported():
    # Given a PX4 autopilot, ready on the ground
    ap = ready(autopilot())

    # When a client sends a command it does not know
    (ack,) = of_type(send(ap, command(d.MAV_CMD_DO_SET_SERVO, 1, 1500)), "COMMAND_ACK")

    # Then it answers unsupported and counts it
    assert ack.result == d.MAV_RESULT_UNSUPPORTED and ap.counters["unsupported_command"] == 1


def test_arming_before_the_estimator_is_ready_is_temporarily_rejected_with_a_statustext():
    # Given a PX4 autopilot whose estimator is ready at 5 s
    ap = autopilot(SIM_EKF_READY_T=5.0)
    ap.update(1.0, QuadState.landed(), 0.02)

    # When a client asks it to arm at 1 s
    out = send(ap, command(d.MAV_CMD_COMPONENT_ARM_DISARM, 1), now=1.0)

    # Then it is temporarily rejected, with a warning that says arming is denied
    (ack,) = of_type(out, "COMMAND_ACK")
    assert ack.result == d.MAV_RESULT_TEMPORARILY_REJECTED
    (text,) = of_type(out, "STATUSTEXT")
    assert "Arming denied" in text.text and text.severity <= d.MAV_SEVERITY_WARNING


@pytest.mark.parametrize("target", [(2, 1), (1, 100)])
def test_commands_for_another_system_or_component_are_ignored_and_counted(target):
    # Given a PX4 autopilot, ready on the ground
    ap = ready(autopilot())

    # When an arm command comes for another system or component
    # Then there is no answer, it stays disarmed and the command is counted
    assert send(ap, command(d.MAV_CMD_COMPONENT_ARM_DISARM, 1, target=target)) == []
    assert not ap.logic.armed and ap.counters["ignored_wrong_target"] == 1


def test_do_set_mode_is_acked_once_by_default_and_twice_when_emulating_the_mavlink_layer():
    # Given PX4 set to ack DO_SET_MODE once, or twice as its MAVLink layer does
    for acks, expected in ((1, [d.MAV_RESULT_TEMPORARILY_REJECTED]),
                           (2, [d.MAV_RESULT_ACCEPTED, d.MAV_RESULT_TEMPORARILY_REJECTED])):
        ap = ready(autopilot(SIM_SETMODE_ACKS=acks))

        # When OFFBOARD is asked without setpoints
        out = send(ap, command(d.MAV_CMD_DO_SET_MODE, 1, 6, 0))     # OFFBOARD, no setpoints

        # Then the acks are as PX4 sends them, and it stays in Hold
        assert [a.result for a in of_type(out, "COMMAND_ACK")] == expected
        assert ap.logic.mode == Mode.HOLD


def test_request_message_answers_autopilot_version_and_home():
    # Given a PX4 autopilot, ready on the ground
    ap = ready(autopilot())

    # When AUTOPILOT_VERSION is requested
    out = send(ap, command(d.MAV_CMD_REQUEST_MESSAGE, d.MAVLINK_MSG_ID_AUTOPILOT_VERSION))

    # Then it says MAVLink 2, bytewise parameters and PX4 version 1
    (version,) = of_type(out, "AUTOPILOT_VERSION")
    assert version.capabilities & d.MAV_PROTOCOL_CAPABILITY_MAVLINK2
    assert version.capabilities & d.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE
    assert version.flight_sw_version >> 24 == 1

    # And HOME_POSITION is sent on request
    out = send(ap, command(d.MAV_CMD_REQUEST_MESSAGE, d.MAVLINK_MSG_ID_HOME_POSITION))
    assert of_type(out, "COMMAND_ACK")[0].result == d.MAV_RESULT_ACCEPTED
    assert len(of_type(out, "HOME_POSITION")) == 1

    # And a message it does not know is denied
    out = send(ap, command(d.MAV_CMD_REQUEST_MESSAGE, 9999))
    assert of_type(out, "COMMAND_ACK")[0].result == d.MAV_RESULT_DENIED


def test_set_message_interval_changes_a_stream_and_minus_one_stops_it():
    # Given a PX4 autopilot
    ap = autopilot(SIM_EKF_READY_T=0.0)

    # When EXTENDED_SYS_STATE is asked at 10 Hz
    send(ap, command(d.MAV_CMD_SET_MESSAGE_INTERVAL, d.MAVLINK_MSG_ID_EXTENDED_SYS_STATE, 100_000), now=0.0)

    # Then it streams at 10 Hz
    assert ap.stream_rate_hz("api", d.MAVLINK_MSG_ID_EXTENDED_SYS_STATE) == pytest.approx(10.0)

    # And an interval of -1 stops ATTITUDE
    send(ap, command(d.MAV_CMD_SET_MESSAGE_INTERVAL, d.MAVLINK_MSG_ID_ATTITUDE, -1), now=0.0)
    assert "ATTITUDE" not in count_streams(ap, 0.5)


def test_nav_takeoff_switches_to_takeoff_mode():
    # Given a PX4 autopilot, armed on the ground
    ap = ready(autopilot())
    send(ap, command(d.MAV_CMD_COMPONENT_ARM_DISARM, 1))

    # When NAV_TAKEOFF comes with every parameter left unset
    (ack,) = of_type(send(ap, command(d.MAV_CMD_NAV_TAKEOFF, *([math.nan] * 7))), "COMMAND_ACK")

    # Then it is accepted and PX4 is in Takeoff
    assert ack.result == d.MAV_RESULT_ACCEPTED and ap.logic.mode == Mode.TAKEOFF


# ---------------------------------------------------------------- parameters, mission, time

def test_param_request_list_sends_every_parameter_with_count_and_index():
    # Given a PX4 autopilot, ready on the ground
    ap = ready(autopilot())

    # When a client asks for every parameter
    values = of_type(send(ap, d.MAVLink_param_request_list_message(1, 1)), "PARAM_VALUE")

    # Then each comes once, with the count and its index, and a float one as a float
    assert len(values) == len(ap.params) and {v.param_count for v in values} == {len(ap.params)}
    assert sorted(v.param_index for v in values) == list(range(len(ap.params)))
    loss = next(v for v in values if v.param_id == "COM_OF_LOSS_T")
    assert loss.param_value == pytest.approx(1.0) and loss.param_type == d.MAV_PARAM_TYPE_REAL32


def test_int_params_are_encoded_bytewise_like_px4_and_param_set_changes_behaviour():
    # Given a PX4 autopilot, ready on the ground
    ap = ready(autopilot())

    # When an integer parameter is read
    (value,) = of_type(send(ap, d.MAVLink_param_request_read_message(1, 1, b"COM_OBL_RC_ACT", -1)),
                       "PARAM_VALUE")

    # Then its bits are the integer's, as PX4 encodes them
    assert struct.unpack("<i", struct.pack("<f", value.param_value))[0] == 0

    # And when it is set the same way, the value changes and is echoed
    raw = struct.unpack("<f", struct.pack("<i", 5))[0]
    (echo,) = of_type(send(ap, d.MAVLink_param_set_message(1, 1, b"COM_OBL_RC_ACT", raw,
                                                           d.MAV_PARAM_TYPE_INT32)), "PARAM_VALUE")
    assert ap.params["COM_OBL_RC_ACT"] == 5 and echo.param_value == raw


def test_param_set_out_of_range_keeps_the_old_value():
    # Given a PX4 autopilot, ready on the ground
    ap = ready(autopilot())

    # When a parameter is set out of its range
    (echo,) = of_type(send(ap, d.MAVLink_param_set_message(1, 1, b"COM_OF_LOSS_T", -3.0,
                                                           d.MAV_PARAM_TYPE_REAL32)), "PARAM_VALUE")

    # Then the old value stays, is echoed back and the rejection counted
    assert echo.param_value == pytest.approx(1.0) and ap.counters["rejected_param"] == 1


def test_mission_request_list_answers_an_empty_mission_to_the_sender():
    # Given a PX4 autopilot, ready on the ground
    ap = ready(autopilot())

    # When a client asks for the mission
    (count,) = of_type(send(ap, d.MAVLink_mission_request_list_message(1, 1, 0)), "MISSION_COUNT")

    # Then it answers an empty mission to that client
    assert count.count == 0 and (count.target_system, count.target_component) == CLIENT


def test_timesync_requests_are_answered_in_sim_time():
    # Given a PX4 autopilot, ready on the ground
    ap = ready(autopilot())

    # When a client sends a time-sync request at 3.5 s
    (reply,) = of_type(send(ap, d.MAVLink_timesync_message(0, 777), now=3.5), "TIMESYNC")

    # Then the answer carries its timestamp and the sim time
    assert reply.ts1 == 777 and reply.tc1 == 3_500_000_000

    # And a time-sync answer gets no answer
    assert send(ap, d.MAVLink_timesync_message(5, 777)) == []   # an answer, not a request


# ---------------------------------------------------------------- SET_POSITION_TARGET_LOCAL_NED

AXES = (("north_m", 1, "x"), ("east_m", 2, "y"), ("down_m", 4, "z"), ("v_north_m_s", 8, "vx"),
        ("v_east_m_s", 16, "vy"), ("v_down_m_s", 32, "vz"), ("a_north_m_s2", 64, "ax"),
        ("a_east_m_s2", 128, "ay"), ("a_down_m_s2", 256, "az"), ("yaw_rad", 1024, "yaw"),
        ("yaw_rate_rad_s", 2048, "yaw_rate"))
VALUES = dict(x=1.0, y=2.0, z=-3.0, vx=0.4, vy=0.5, vz=-0.6, ax=0.07, ay=0.08, az=-0.09, yaw=0.3,
              yaw_rate=0.2)


def px4_expected_local_ned(mask):
    """PX4's documented rule for LOCAL_NED: each ignore bit blanks its own field;
    FORCE with any acceleration, or nothing among pos/vel/acc, is refused."""
    fields = {name: (None if mask & bit else VALUES[key]) for name, bit, key in AXES}
    has_acc = any(fields[n] is not None for n in ("a_north_m_s2", "a_east_m_s2", "a_down_m_s2"))
    if has_acc and mask & 512:
        return None
    if all(fields[n] is None for n, _, _ in AXES[:9]):
        return None
    return fields


@pytest.mark.parametrize("high", range(0, 4096, 512))
def test_every_local_ned_type_mask_maps_onto_the_target_axis_by_axis(high):
    # Given PX4 airborne in OFFBOARD
    ap = airborne_offboard(autopilot())

    # When each of 512 type masks comes in a setpoint
    for mask in range(high, high + 512):
        before = ap.counters["setpoints"]
        send(ap, setpoint(mask), now=3.6)
        expected = px4_expected_local_ned(mask)

        # Then a mask PX4 refuses changes nothing, and any other sets each field it uses and blanks each it ignores
        if expected is None:
            assert ap.counters["setpoints"] == before, mask
            continue
        assert ap.counters["setpoints"] == before + 1, mask
        target = ap.logic.offboard_target
        for name, value in expected.items():
            got = getattr(target, name)
            assert (got is None) == (value is None), (mask, name)
            if value is not None:
                assert got == pytest.approx(value, abs=1e-6), (mask, name)


@pytest.mark.parametrize("mask", [0b110111000111, 0b110000111111, 0b110000000111, 0])
def test_body_ned_rotates_velocity_and_acceleration_by_the_attitude_and_ignores_position(mask):
    # Given PX4 airborne in OFFBOARD, heading 0.5 rad
    ap = airborne_offboard(autopilot())

    # When a body-frame setpoint comes
    send(ap, setpoint(mask, frame=d.MAV_FRAME_BODY_NED, vx=2.0, vy=0.0, vz=0.0, ax=1.0, ay=0.0,
                      az=0.0), now=3.6)

    # Then position is never read, and a velocity used is turned from body axes to north and east
    target = ap.logic.offboard_target
    assert target.north_m is None and target.east_m is None and target.down_m is None
    if not mask & 0x38:
        # 2 m/s forward at yaw 0.5 rad, level
        assert (target.v_north_m_s, target.v_east_m_s) == pytest.approx((2 * math.cos(0.5), 2 * math.sin(0.5)))
    else:
        assert target.v_north_m_s is None


def test_body_ned_position_only_is_invalid_because_px4_never_reads_body_positions():
    # Given PX4 airborne in OFFBOARD
    ap = airborne_offboard(autopilot())
    before = ap.logic.offboard_target

    # When a body-frame setpoint with only a position comes
    out = send(ap, setpoint(3576, frame=d.MAV_FRAME_BODY_NED), now=3.6)

    # Then it is refused as invalid, and the target flown stays
    assert of_type(out, "STATUSTEXT")[0].text == "SET_POSITION_TARGET_LOCAL_NED invalid"
    assert ap.logic.offboard_target is before


@pytest.mark.parametrize("frame", [d.MAV_FRAME_LOCAL_OFFSET_NED, d.MAV_FRAME_BODY_OFFSET_NED,
                                   d.MAV_FRAME_GLOBAL, d.MAV_FRAME_LOCAL_ENU])
def test_frames_px4_does_not_support_are_refused_with_a_statustext(frame):
    # Given PX4 airborne in OFFBOARD
    ap = airborne_offboard(autopilot())
    before = ap.logic.offboard_target

    # When a setpoint comes in a frame PX4 does not support
    out = send(ap, setpoint(3576, frame=frame), now=3.6)

    # Then it is refused as unsupported, counted, and the target flown stays
    assert "unsupported" in of_type(out, "STATUSTEXT")[0].text
    assert ap.logic.offboard_target is before and ap.counters["ignored_bad_frame"] == 1


def test_a_setpoint_for_another_system_is_ignored_and_is_no_proof_of_life():
    # Given a PX4 autopilot, ready on the ground
    ap = ready(autopilot())

    # When a setpoint comes for another system
    send(ap, setpoint(3576, target=(7, 1)))

    # Then it is counted and not taken as the companion's proof of life
    assert ap.logic.last_setpoint_s is None and ap.counters["ignored_wrong_target"] == 1


def test_broadcast_target_zero_is_accepted():
    # Given a PX4 autopilot, ready on the ground
    ap = ready(autopilot())

    # When a setpoint comes to everyone
    send(ap, setpoint(3576, target=(0, 0)))

    # Then it counts as proof of life
    assert ap.logic.last_setpoint_s == 2.0


def test_nan_in_a_used_field_drops_the_setpoint_but_nan_in_an_ignored_field_does_not():
    # Given a PX4 autopilot, ready on the ground
    ap = ready(autopilot())

    # When a setpoint has NaN in a field it uses
    send(ap, setpoint(3576, x=math.nan))                 # position used: dropped

    # Then it is dropped and counted
    assert ap.logic.last_setpoint_s is None and ap.counters["ignored_nan_setpoint"] == 1

    # And with NaN only in fields it ignores, it is taken
    send(ap, setpoint(3576, vx=math.nan, yaw=math.nan))  # velocity and yaw ignored: fine
    assert ap.logic.last_setpoint_s == 2.0


def test_position_target_echo_reports_what_is_being_flown():
    # Given PX4 airborne in OFFBOARD
    ap = airborne_offboard(autopilot())

    # When a position and yaw setpoint is flown
    send(ap, setpoint(3576 & ~1024, x=7.0, y=8.0, z=-9.0, yaw=1.0), now=3.6)
    ap.update(3.62, HOVER, 0.02)

    # Then POSITION_TARGET_LOCAL_NED echoes that position and yaw, with the rest masked out
    echo = ap._build(d.MAVLINK_MSG_ID_POSITION_TARGET_LOCAL_NED, 3.62)
    assert (echo.x, echo.y, echo.z, echo.yaw) == pytest.approx((7.0, 8.0, -9.0, 1.0))
    assert echo.type_mask & 0x1F8 == 0x1F8 and not echo.type_mask & 0x7 and not echo.type_mask & 1024


def test_a_param_request_for_a_garbled_name_is_counted_not_answered():
    # Given a PX4 autopilot, ready on the ground
    ap = ready(autopilot())

    # When parameters are asked by a garbled name or a wrong index
    # Then nothing is answered, and each is counted
    assert send(ap, d.MAVLink_param_request_read_message(1, 1, b"\xff\xfeNOPE", -1)) == []
    assert send(ap, d.MAVLink_param_request_read_message(1, 1, b"", 999)) == []
    assert ap.counters["unknown_param"] == 2


def test_command_int_is_handled_like_command_long_and_acked_to_the_sender():
    # Given a PX4 autopilot, ready on the ground
    ap = ready(autopilot())

    # When an arm command comes as COMMAND_INT
    msg = d.MAVLink_command_int_message(1, 1, d.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
                                        d.MAV_CMD_COMPONENT_ARM_DISARM, 0, 0, 1, 0, 0, 0, 0, 0, 0)

    # Then it is acked to the sender, accepted, and the vehicle arms
    (ack,) = of_type(send(ap, msg), "COMMAND_ACK")
    assert (ack.command, ack.result, ack.target_system, ack.target_component) == \
        (d.MAV_CMD_COMPONENT_ARM_DISARM, d.MAV_RESULT_ACCEPTED, *CLIENT)
    assert ap.logic.armed
