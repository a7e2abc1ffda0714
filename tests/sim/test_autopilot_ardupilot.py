"""The ArduPilot Copter flavor of sim.autopilot.autopilot: quiet links until asked,
EKF-origin telemetry, GUIDED targets in all four frames, and every type_mask
as ArduCopter's GCS_Mavlink.cpp reads it (each group all-or-nothing)."""

import math

import pytest

from companion.core.frames import GeoOrigin
from companion.mavlink import dialect as d
from companion.mavlink.codec import Codec
from sim.autopilot.autopilot import Autopilot
from sim.autopilot.modes import Mode
from sim.autopilot.params import params_for
from sim.physics.dynamics import QuadState

ORIGIN = GeoOrigin(-35.363262, 149.165237, 584.0)
CLIENT = (245, 191)
HOVER = QuadState(north_m=10.0, east_m=-4.0, down_m=-15.0, yaw_rad=math.pi / 2)


def wire(msg, src=CLIENT):
    (out,) = Codec(1, 1).decode(Codec(*src).encode(msg))
    return out


def autopilot(**overrides):
    overrides.setdefault("SIM_EKF_READY_T", 1.0)
    ap = Autopilot("ardupilot", ORIGIN, params_for("ardupilot", overrides))
    ap.add_link("api")
    return ap


def send(ap, msg, now=2.0):
    return [o.message for o in ap.handle(wire(msg), now, "api")]


def command(cmd, *params, target=(1, 1)):
    p = list(params) + [0.0] * (7 - len(params))
    return d.MAVLink_command_long_message(target[0], target[1], cmd, 0, *p)


def of_type(messages, name):
    return [m for m in messages if m.get_type() == name]


def ticks(ap, t0, t1, dt=0.004):
    out, t = [], t0
    while t < t1 - 1e-9:
        t += dt
        ap.update(t, ap.state, dt)
        out += [o.message for o in ap.tick(t)]
    return out


def flying_guided(ap):
    ticks(ap, 0.0, 1.2)
    send(ap, command(d.MAV_CMD_DO_SET_MODE, 1, 4))
    send(ap, command(d.MAV_CMD_COMPONENT_ARM_DISARM, 1))
    ap.logic.has_taken_off = True
    ap.state = HOVER
    return ap


def setpoint(mask, frame=d.MAV_FRAME_LOCAL_NED, x=1.0, y=2.0, z=-3.0, vx=0.4, vy=0.5, vz=-0.6,
             ax=0.07, ay=0.08, az=-0.09, yaw=0.3, yaw_rate=0.2, target=(1, 1)):
    return d.MAVLink_set_position_target_local_ned_message(
        0, target[0], target[1], frame, mask, x, y, z, vx, vy, vz, ax, ay, az, yaw, yaw_rate)


# ---------------------------------------------------------------- identity and streams

def test_heartbeat_says_ardupilotmega_with_the_mode_number():
    # Given an ArduPilot autopilot
    ap = autopilot()

    # When it sends its first heartbeat
    hb = of_type(ticks(ap, 0.0, 0.1), "HEARTBEAT")[0]

    # Then it says ArduPilotMega quadrotor in STABILIZE (mode 0), custom mode enabled
    assert (hb.type, hb.autopilot, hb.custom_mode) == (d.MAV_TYPE_QUADROTOR,
                                                      d.MAV_AUTOPILOT_ARDUPILOTMEGA, 0)
    assert hb.base_mode & d.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED


def test_only_heartbeat_streams_until_a_client_asks_but_origin_and_home_are_announced_once():
    # Given an ArduPilot autopilot whose origin is set at 1 s, and a client that asks for nothing
    ap = autopilot(SIM_EKF_READY_T=1.0)

    # When it runs for three seconds
    names = [m.get_type() for m in ticks(ap, 0.0, 3.0)]

    # Then it sends only its 1 Hz heartbeat and status texts, and announces the origin and home once
    assert set(names) - {"HEARTBEAT", "STATUSTEXT", "GPS_GLOBAL_ORIGIN", "HOME_POSITION"} == set()
    assert names.count("GPS_GLOBAL_ORIGIN") == 1 and names.count("HOME_POSITION") == 1
    assert names.count("HEARTBEAT") == pytest.approx(3, abs=1)     # 1 Hz


def test_set_message_interval_starts_local_position_ned_after_the_origin_is_set():
    # Given an ArduPilot autopilot whose origin is set at 1 s
    ap = autopilot(SIM_EKF_READY_T=1.0)

    # When a client asks for LOCAL_POSITION_NED at 20 Hz
    ack = of_type(send(ap, command(d.MAV_CMD_SET_MESSAGE_INTERVAL,
                                   d.MAVLINK_MSG_ID_LOCAL_POSITION_NED, 50_000), now=0.0), "COMMAND_ACK")[0]

    # Then it is accepted, but no position flows until the origin is set, then 20 a second
    assert ack.result == d.MAV_RESULT_ACCEPTED
    assert of_type(ticks(ap, 0.0, 0.9), "LOCAL_POSITION_NED") == []        # no origin yet
    assert len(of_type(ticks(ap, 0.9, 1.9), "LOCAL_POSITION_NED")) == pytest.approx(18, abs=2)


def test_request_data_stream_position_group_streams_global_and_local_position():
    # Given an ArduPilot autopilot whose origin is set at boot
    ap = autopilot(SIM_EKF_READY_T=0.0)

    # When a client asks for the position stream group at 10 Hz
    send(ap, d.MAVLink_request_data_stream_message(1, 1, d.MAV_DATA_STREAM_POSITION, 10, 1), now=0.0)

    # Then global and local positions come at 10 Hz
    names = [m.get_type() for m in ticks(ap, 0.0, 1.0)]
    assert names.count("GLOBAL_POSITION_INT") == pytest.approx(10, abs=1)
    assert names.count("LOCAL_POSITION_NED") == pytest.approx(10, abs=1)

    # And asking for rate zero stops them
    send(ap, d.MAVLink_request_data_stream_message(1, 1, d.MAV_DATA_STREAM_POSITION, 0, 0), now=1.0)
    assert "LOCAL_POSITION_NED" not in [m.get_type() for m in ticks(ap, 1.0, 2.0)]


def test_int_params_are_plain_float_casts_like_ardupilot():
    # Given an ArduPilot autopilot
    ap = autopilot()

    # When an integer parameter is read
    (value,) = of_type(send(ap, d.MAVLink_param_request_read_message(1, 1, b"SYSID_THISMAV", -1)),
                       "PARAM_VALUE")

    # Then its value is a plain float of the integer, typed as an integer
    assert value.param_value == 1.0 and value.param_type == d.MAV_PARAM_TYPE_INT32


# ---------------------------------------------------------------- commands

def test_arming_before_the_origin_fails_with_prearm_need_position_estimate():
    # Given an ArduPilot autopilot whose origin is set at 5 s
    ap = autopilot(SIM_EKF_READY_T=5.0)
    ticks(ap, 0.0, 1.0)

    # When a client asks it to arm at 1 s
    out = send(ap, command(d.MAV_CMD_COMPONENT_ARM_DISARM, 1), now=1.0)

    # Then it fails with ArduPilot's pre-arm message
    assert of_type(out, "COMMAND_ACK")[0].result == d.MAV_RESULT_FAILED
    assert of_type(out, "STATUSTEXT")[0].text == "PreArm: Need Position Estimate"


def test_guided_arm_takeoff_sequence_is_acked_to_the_sender():
    # Given an ArduPilot autopilot with its origin set
    ap = autopilot()
    ticks(ap, 0.0, 1.2)

    # When a client selects GUIDED, arms and takes off
    for cmd, params in ((d.MAV_CMD_DO_SET_MODE, (1, 4)), (d.MAV_CMD_COMPONENT_ARM_DISARM, (1,)),
                        (d.MAV_CMD_NAV_TAKEOFF, (0, 0, 0, 0, 0, 0, 10.0))):
        # Then each command is acked to it, accepted
        (ack,) = of_type(send(ap, command(cmd, *params), now=1.3), "COMMAND_ACK")
        assert (ack.command, ack.result) == (cmd, d.MAV_RESULT_ACCEPTED)
        assert (ack.target_system, ack.target_component) == CLIENT

    # And the vehicle is in GUIDED, armed and taking off
    assert ap.logic.mode == Mode.GUIDED and ap.logic.armed and ap.logic._taking_off


def test_takeoff_outside_guided_fails_with_a_reason():
    # Given an ArduPilot autopilot armed in LOITER
    ap = autopilot()
    ticks(ap, 0.0, 1.2)
    send(ap, command(d.MAV_CMD_DO_SET_MODE, 1, 5), now=1.3)      # LOITER
    send(ap, command(d.MAV_CMD_COMPONENT_ARM_DISARM, 1), now=1.3)

    # When a client asks for a take-off
    out = send(ap, command(d.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 10.0), now=1.3)

    # Then it fails, naming GUIDED
    assert of_type(out, "COMMAND_ACK")[0].result == d.MAV_RESULT_FAILED
    assert "GUIDED" in of_type(out, "STATUSTEXT")[0].text


def test_set_mode_message_is_acked_with_command_ack_11():
    # Given an ArduPilot autopilot with its origin set
    ap = autopilot()
    ticks(ap, 0.0, 1.2)

    # When a client sends SET_MODE for GUIDED
    out = send(ap, d.MAVLink_set_mode_message(1, 1, 4), now=1.3)

    # Then it is acked as a COMMAND_ACK for message 11, accepted, and the vehicle is in GUIDED
    (ack,) = of_type(out, "COMMAND_ACK")
    assert (ack.command, ack.result) == (d.MAVLINK_MSG_ID_SET_MODE, d.MAV_RESULT_ACCEPTED)
    assert ap.logic.mode == Mode.GUIDED


# ---------------------------------------------------------------- SET_POSITION_TARGET_LOCAL_NED

FRAMES = (d.MAV_FRAME_LOCAL_NED, d.MAV_FRAME_LOCAL_OFFSET_NED, d.MAV_FRAME_BODY_NED,
          d.MAV_FRAME_BODY_OFFSET_NED)
V = dict(x=1.0, y=2.0, z=-3.0, vx=0.4, vy=0.5, vz=-0.6, ax=0.07, ay=0.08, az=-0.09, yaw=0.3, yaw_rate=0.2)


def rot(x, y, yaw):
    return x * math.cos(yaw) - y * math.sin(yaw), x * math.sin(yaw) + y * math.cos(yaw)


def ardupilot_expected(mask, frame, s):
    """GCS_Mavlink.cpp: any bit of a group ignores the group; BODY_* rotate by heading;
    *_OFFSET_* and BODY_NED positions are added to the current position."""
    pos_i, vel_i, acc_i = bool(mask & 7), bool(mask & 0x38), bool(mask & 0x1C0)
    if mask & 512 and not acc_i:
        return "hold"
    valid = (not pos_i and not vel_i) or (pos_i and not vel_i) or (pos_i and vel_i and not acc_i) \
        or (not pos_i and vel_i and acc_i)
    if not valid:
        return "hold"
    body = frame in (8, 9)
    out = {}
    if not pos_i:
        n, e = rot(V["x"], V["y"], s.yaw_rad) if body else (V["x"], V["y"])
        z = V["z"]
        if frame != 1:
            n, e, z = n + s.north_m, e + s.east_m, z + s.down_m
        out.update(north_m=n, east_m=e, down_m=z)
    if not vel_i:
        vn, ve = rot(V["vx"], V["vy"], s.yaw_rad) if body else (V["vx"], V["vy"])
        out.update(v_north_m_s=vn, v_east_m_s=ve, v_down_m_s=V["vz"])
    if not acc_i:
        an, ae = rot(V["ax"], V["ay"], s.yaw_rad) if body else (V["ax"], V["ay"])
        out.update(a_north_m_s2=an, a_east_m_s2=ae, a_down_m_s2=V["az"])
    if not mask & 1024:
        yaw = V["yaw"] + (s.yaw_rad if body else 0.0)
        out["yaw_rad"] = math.atan2(math.sin(yaw), math.cos(yaw))
    if not mask & 2048:
        out["yaw_rate_rad_s"] = V["yaw_rate"]
    if "yaw_rad" not in out and "yaw_rate_rad_s" not in out:
        out["yaw_rad"] = s.yaw_rad
    return out


FIELDS = ("north_m", "east_m", "down_m", "v_north_m_s", "v_east_m_s", "v_down_m_s", "a_north_m_s2",
          "a_east_m_s2", "a_down_m_s2", "yaw_rad", "yaw_rate_rad_s")


@pytest.mark.parametrize("frame", FRAMES)
def test_every_type_mask_in_every_guided_frame_does_what_arducopter_does(frame):
    # Given ArduPilot flying in GUIDED
    ap = flying_guided(autopilot())
    s = ap.state

    # When each of the 4096 type masks comes in a setpoint in this frame
    for mask in range(4096):
        ap.logic.guided_target = None
        send(ap, setpoint(mask, frame), now=2.0)

        # Then a mask ArduCopter refuses holds where the vehicle is, and any other sets each group it uses
        expected = ardupilot_expected(mask, frame, s)
        target = ap.logic.guided_target
        if expected == "hold":
            assert (target.north_m, target.east_m, target.down_m) == (s.north_m, s.east_m, s.down_m), mask
            assert target.v_north_m_s == 0.0, mask
            continue
        for name in FIELDS:
            got, want = getattr(target, name), expected.get(name)
            assert (got is None) == (want is None), (mask, name)
            if want is not None:
                assert got == pytest.approx(want, abs=1e-6), (mask, name)


@pytest.mark.parametrize("frame", [0, 5, 12, 21])
def test_an_unsupported_frame_makes_guided_stop_and_hold_where_it_is(frame):
    # Given ArduPilot flying in GUIDED
    ap = flying_guided(autopilot())

    # When a setpoint comes in a frame it does not support
    send(ap, setpoint(3576, frame), now=2.0)

    # Then GUIDED holds where the vehicle is, and the frame is counted
    target = ap.logic.guided_target
    assert (target.north_m, target.east_m, target.down_m) == (10.0, -4.0, -15.0)
    assert ap.counters["ignored_bad_frame"] == 1


def test_position_targets_are_ignored_outside_guided():
    # Given ArduPilot in LOITER
    ap = autopilot()
    ticks(ap, 0.0, 1.2)
    send(ap, d.MAVLink_set_mode_message(1, 1, 5))

    # When a position target comes
    send(ap, setpoint(3576))

    # Then it is counted and not taken
    assert ap.logic.guided_target is None and ap.counters["ignored_not_guided"] == 1


def test_nan_and_wrong_targets_are_counted_and_change_nothing():
    # Given ArduPilot flying in GUIDED to a target
    ap = flying_guided(autopilot())
    send(ap, setpoint(3576, x=1.0))
    kept = ap.logic.guided_target

    # When targets come with NaN, or for another system or component
    send(ap, setpoint(3576, z=math.nan))
    send(ap, setpoint(3576, x=50.0, target=(9, 1)))
    send(ap, setpoint(3576, x=50.0, target=(1, 154)))

    # Then the target flown stays, and each is counted
    assert ap.logic.guided_target is kept
    assert ap.counters["ignored_nan_setpoint"] == 1 and ap.counters["ignored_wrong_target"] == 2


def test_global_int_targets_are_converted_about_the_ekf_origin():
    # Given ArduPilot flying in GUIDED
    ap = flying_guided(autopilot())

    # When a global target 30 m north, 40 m east, 25 m above home comes
    lat, lon, _ = ORIGIN.to_geodetic(30.0, 40.0)
    msg = d.MAVLink_set_position_target_global_int_message(
        0, 1, 1, d.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, 3576, round(lat * 1e7), round(lon * 1e7), 25.0,
        0, 0, 0, 0, 0, 0, 0, 0)
    send(ap, msg)

    # Then it is flown as that point about the EKF origin
    t = ap.logic.guided_target
    assert (t.north_m, t.east_m) == pytest.approx((30.0, 40.0), abs=0.02)
    assert t.down_m == pytest.approx(ap.logic.home_ned[2] - 25.0)


def test_home_position_is_sent_again_when_arming_moves_home():
    # Given an ArduPilot autopilot with its origin set, the vehicle moved 3 m north, 4 m east
    ap = autopilot(SIM_EKF_READY_T=1.0)
    ticks(ap, 0.0, 1.5)
    ap.state = QuadState.landed(north_m=3.0, east_m=4.0)

    # When it is armed in GUIDED
    out = send(ap, command(d.MAV_CMD_DO_SET_MODE, 1, 4), now=1.5)
    out += send(ap, command(d.MAV_CMD_COMPONENT_ARM_DISARM, 1), now=1.5)

    # Then HOME_POSITION is sent once more, at the new home
    homes = [m for m in out + ticks(ap, 1.5, 2.0) if m.get_type() == "HOME_POSITION"]
    assert len(homes) == 1 and (homes[0].x, homes[0].y) == pytest.approx((3.0, 4.0))
