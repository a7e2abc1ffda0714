"""The pure codec: bytes <-> messages that never raises on bad input, signing,
and the translators between MAVLink messages and the companion's values."""

import itertools
import math
import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pymavlink.dialects.v20 import ardupilotmega

from companion.core.errors import InvalidInput
from companion.core.frames import GeoOrigin
from companion.core.messages import AnimalObservation, PositionFrame, Setpoint
from companion.core.telemetry import (
    CopterMode,
    LandedState,
    Px4AutoSubMode,
    Px4MainMode,
    Rejected,
    px4_custom_mode,
    px4_modes,
)
from companion.mavlink import codec as c
from companion.mavlink import dialect

ORIGIN = GeoOrigin(-2.3333, 34.8333, 1500.0)   # Serengeti
KEY = bytes(range(32))
NOW_UNIX_S = 1_765_000_000.0


def elephant(**changes):
    fields = dict(time_s=1_765_000_123.25, track_id=42, species="african_elephant",
                  north_m=120.5, east_m=-33.25, down_m=1.5, v_north_m_s=0.75, v_east_m_s=-0.5,
                  v_down_m_s=0.0, position_sigma_m=2.5, velocity_sigma_m_s=0.25, confidence=0.875,
                  alert_radius_override_m=150.0, lost=False)
    fields.update(changes)
    return AnimalObservation(**fields)


def wire(msg, sender=None, receiver=None):
    """Encode with `sender`, decode with a fresh receiver; return the one message."""
    sender = sender or c.Codec(1, 191)
    receiver = receiver or c.Codec(255, 190)
    [decoded] = receiver.decode(sender.encode(msg))
    return decoded


def track_message(**changes):
    msg = c.observation_to_animal_track(elephant())
    for name, value in changes.items():
        setattr(msg, name, value)
    return wire(msg)


# ---- ANIMAL_TRACK -----------------------------------------------------------

def test_animal_track_round_trips_every_field_on_the_wire():
    # Given an ANIMAL_TRACK with every field set
    sent = dialect.MAVLink_animal_track_message(
        1_765_000_123_456_789, 4_000_000_001, b"african_elephant", 1, 1.5, -2.5, 3.5,
        -23_333_000, 348_333_000, 1501.25, 0.5, -0.25, 0.125, 2.0, 0.75, 0.5, 99.5, 3)

    # When it goes over the wire
    got = wire(sent)

    # Then every field comes back as sent, from the sender's ids
    assert got.get_type() == "ANIMAL_TRACK"
    for name in dialect.MAVLink_animal_track_message.fieldnames:
        assert getattr(got, name) == getattr(sent, name), name
    assert got.get_srcSystem() == 1 and got.get_srcComponent() == 191


def test_observation_survives_encode_and_translate_back():
    # Given an elephant's observation
    obs = elephant()

    # When it is encoded, sent and translated back
    back = c.animal_track_to_observation(wire(c.observation_to_animal_track(obs)))

    # Then it is the same observation, now from the detector's component
    assert back == AnimalObservation(**{**obs.__dict__, "source_component": 191})


def test_lost_flag_and_no_override_translate_to_lost_and_none():
    # When a lost track without an override goes over the wire and back
    back = c.animal_track_to_observation(
        wire(c.observation_to_animal_track(elephant(lost=True, alert_radius_override_m=None))))

    # Then it is lost, and has no override
    assert back.lost is True
    assert back.alert_radius_override_m is None


def test_global_int_track_is_converted_to_local_ned_about_the_origin():
    # Given an observation in local NED
    local = elephant(north_m=300.0, east_m=-400.0, down_m=2.0)

    # When it is sent as GLOBAL_INT about an origin
    msg = wire(c.observation_to_animal_track(local, frame=PositionFrame.GLOBAL_INT, origin=ORIGIN))

    # Then the message carries latitude and longitude, not x
    assert msg.frame == 5 and msg.x == 0 and msg.lat != 0

    # And translated back about the same origin it is local NED again
    back = c.animal_track_to_observation(msg, ORIGIN)
    assert back.frame == PositionFrame.LOCAL_NED
    # degE7 is ~1 cm; float32 altitude about 1500 m is ~0.1 mm
    assert back.north_m == pytest.approx(300.0, abs=0.02)
    assert back.east_m == pytest.approx(-400.0, abs=0.02)
    assert back.down_m == pytest.approx(2.0, abs=0.01)


def test_global_int_track_without_a_known_origin_is_rejected():
    # Given a track sent as GLOBAL_INT
    msg = wire(c.observation_to_animal_track(elephant(), frame=PositionFrame.GLOBAL_INT, origin=ORIGIN))

    # When no geo origin is known yet
    # Then it is rejected, saying so
    assert c.animal_track_to_observation(msg, None) == Rejected("GLOBAL_INT track but no geo origin known yet")


@pytest.mark.parametrize("field", ["x", "y", "z", "vx", "vy", "vz", "pos_std", "vel_std",
                                   "confidence", "alert_radius", "alt"])
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_track_field_is_rejected_naming_the_field(field, bad):
    result = c.animal_track_to_observation(track_message(**{field: bad}), ORIGIN)
    assert isinstance(result, Rejected)
    assert result.reason == f"non-finite {field}"


@pytest.mark.parametrize("frame", [0, 2, 3, 6, 7, 8, 255])
def test_unknown_frame_is_rejected(frame):
    result = c.animal_track_to_observation(track_message(frame=frame), ORIGIN)
    assert result == Rejected(f"unknown frame {frame} (want LOCAL_NED=1 or GLOBAL_INT=5)")


@pytest.mark.parametrize("confidence", [-0.01, 1.01, 100.0])
def test_confidence_outside_zero_to_one_is_rejected(confidence):
    result = c.animal_track_to_observation(track_message(confidence=confidence))
    assert isinstance(result, Rejected) and "confidence" in result.reason


@pytest.mark.parametrize("field", ["pos_std", "vel_std", "alert_radius"])
def test_negative_uncertainty_or_radius_is_rejected(field):
    result = c.animal_track_to_observation(track_message(**{field: -1.0}))
    assert result == Rejected(f"negative {field} -1.0")


def test_implausibly_fast_animal_is_rejected():
    assert "speed" in c.animal_track_to_observation(track_message(vx=60.0)).reason


@pytest.mark.parametrize("species, seen_as", [(b"African Elephant", "african_elephant"),
                                               (b"black-rhinoceros ", "black_rhinoceros")])
def test_species_name_is_normalised_to_the_species_table_key(species, seen_as):
    # Given a track whose species is spelt as a detector might
    msg = c.observation_to_animal_track(elephant())
    msg._species_raw = species

    # When it goes over the wire and is translated
    # Then the species is the table's key
    assert c.animal_track_to_observation(wire(msg)).species == seen_as


@pytest.mark.parametrize("species", [b"", b"lion\xff", b"\x01\x02"])
def test_unreadable_species_becomes_unknown_so_the_animal_is_still_avoided(species):
    # Given a track whose species cannot be read
    msg = c.observation_to_animal_track(elephant())
    msg._species_raw = species

    # When it goes over the wire and is translated
    back = c.animal_track_to_observation(wire(msg))

    # Then the species is unknown, and the animal is still placed, so it is still avoided
    assert back.species == "unknown" and back.north_m == 120.5


def test_zero_time_means_the_arrival_time():
    back = c.animal_track_to_observation(track_message(time_usec=0), received_time_s=77.5)
    assert back.time_s == 77.5


def test_observation_with_nan_cannot_be_encoded():
    with pytest.raises(InvalidInput):
        c.observation_to_animal_track(elephant(north_m=math.nan))


# ---- framing, bad bytes, stats ----------------------------------------------

def _stream(count):
    sender = c.Codec(1, 1)
    packets = [sender.encode(c.setpoint_to_message(Setpoint(i, i, -i, -10.0), 1)) for i in range(count)]
    return packets


def test_garbage_between_packets_is_counted_and_following_packets_decode():
    # Given 40 packets, each behind a run of garbage
    rng = random.Random(3)
    packets = _stream(40)
    data = bytearray()
    for packet in packets:
        # garbage that includes fake start bytes and fake lengths
        garbage = bytes(rng.choice([0xFD, 0xFE, rng.randrange(256)]) for _ in range(rng.randrange(1, 30)))
        data += garbage + packet

    # When the stream is decoded
    receiver = c.Codec(255, 190)
    decoded = receiver.decode(bytes(data))

    # Then every packet decodes, and each run of garbage is counted
    assert [m.x for m in decoded] == [float(i) for i in range(40)]
    assert receiver.stats["packets"] == 40
    assert receiver.stats["corrupt_chunks"] == 40
    assert receiver.stats["skipped_bytes"] > 0


def test_packet_with_bad_crc_is_counted_and_the_next_one_still_decodes():
    # Given a packet with a flipped byte, then a good one
    first, second = _stream(2)
    corrupted = bytearray(first)
    corrupted[12] ^= 0x55

    # When both are decoded
    receiver = c.Codec(255, 190)
    decoded = receiver.decode(bytes(corrupted) + second)

    # Then only the good one comes out, and the bad CRC is counted
    assert [m.x for m in decoded] == [1.0]
    assert receiver.stats["bad_crc"] >= 1


def test_packets_split_across_reads_are_reassembled():
    # Given five packets
    data = b"".join(_stream(5))

    # When they arrive 7 bytes at a time
    receiver = c.Codec(255, 190)
    decoded = []
    for start in range(0, len(data), 7):
        decoded += receiver.decode(data[start:start + 7])

    # Then all five are reassembled, and no byte is skipped
    assert len(decoded) == 5
    assert receiver.stats["skipped_bytes"] == 0


def test_unknown_message_id_is_counted_and_kept_raw_but_not_decoded():
    # Given a packet of a message our dialect does not know, then a known one
    foreign = ardupilotmega.MAVLink(None, 1, 1)
    ahrs = foreign.ahrs_encode(0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7).pack(foreign)   # id 163, not in common
    known = _stream(1)[0]

    # When both are decoded
    receiver = c.Codec(255, 190)
    packets = receiver.decode_packets(bytes(ahrs) + known)

    # Then the unknown one is kept raw but not decoded, and counted
    assert [p.message is None for p in packets] == [True, False]
    assert packets[0].raw == bytes(ahrs)
    assert receiver.stats["unknown"] == 1 and receiver.stats["packets"] == 1


def test_mavlink1_packets_decode_too():
    # Given a heartbeat packed as MAVLink 1
    sender = c.Codec(1, 1)
    msg = dialect.MAVLink_heartbeat_message(2, 3, 81, 4, 4, 3)
    v1 = bytes(msg.pack(sender._mav, force_mavlink1=True))
    assert v1[0] == 0xFE

    # When it is decoded
    [got] = c.Codec(255, 190).decode(v1)

    # Then it is read like MAVLink 2
    assert got.get_type() == "HEARTBEAT" and got.custom_mode == 4


def test_raw_bytes_of_each_packet_are_exactly_what_was_sent():
    # Given three packets
    packets = _stream(3)

    # When they are decoded
    got = c.Codec(255, 190).decode_packets(b"".join(packets))

    # Then each keeps its raw bytes exactly as sent
    assert [p.raw for p in got] == packets
    assert [bytes(p.message.get_msgbuf()) for p in got] == packets


def test_encode_numbers_packets_from_our_ids():
    # Given a codec with our ids
    sender = c.Codec(7, 191)

    # When it encodes two heartbeats
    first, second = (sender.encode(c.heartbeat_onboard_controller()) for _ in range(2))

    # Then they are MAVLink 2, numbered 0 and 1, from our system and component
    assert first[0] == 0xFD and first[4] == 0 and second[4] == 1     # seq
    assert first[5] == 7 and first[6] == 191                           # sysid, compid


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=600))
def test_decode_never_raises_on_arbitrary_bytes(data):
    # When arbitrary bytes are decoded
    receiver = c.Codec(255, 190)
    receiver.decode(data)

    # Then nothing is raised, and a good packet after them still decodes
    receiver.decode(b"".join(_stream(1)))
    assert receiver.stats["packets"] >= 1


# ---- signing ----------------------------------------------------------------

def signed_codec(key=KEY, **options):
    return c.Codec(1, 191, signing=c.Signing(key, NOW_UNIX_S, **options))


def test_signed_packets_verify_with_the_shared_key():
    # Given a sender and a receiver sharing a key
    sender, receiver = signed_codec(), signed_codec()

    # When the sender signs a heartbeat
    raw = sender.encode(c.heartbeat_onboard_controller())

    # Then the packet carries a signature
    assert raw[2] & 0x01 and len(raw) == 12 + 9 + 13

    # And the receiver verifies it
    [msg] = receiver.decode(raw)
    assert msg._signed


def test_wrong_key_is_rejected_even_when_unsigned_is_accepted():
    # Given a sender with another key, and a receiver that accepts unsigned packets
    sender = signed_codec(key=bytes(32))
    receiver = signed_codec(accept_unsigned=True)

    # When the sender's signed packet arrives
    # Then it is rejected and counted
    assert receiver.decode(sender.encode(c.heartbeat_onboard_controller())) == []
    assert receiver.stats["bad_signature"] == 1


def test_unsigned_packets_are_rejected_unless_configured_or_allowlisted():
    # Given an unsigned heartbeat and an unsigned radio status
    plain = c.Codec(1, 1)
    heartbeat = plain.encode(c.heartbeat_onboard_controller())
    radio = plain.encode(dialect.MAVLink_radio_status_message(200, 190, 90, 80, 70, 0, 0))

    # When a receiver that wants signatures decodes them
    strict = signed_codec()

    # Then only the radio status, which is allowlisted, comes through, and the heartbeat is counted
    assert [m.get_type() for m in strict.decode(heartbeat + radio)] == ["RADIO_STATUS"]
    assert strict.stats["unsigned_rejected"] == 1

    # And a receiver that accepts unsigned packets takes both
    lenient = signed_codec(accept_unsigned=True)
    assert len(lenient.decode(heartbeat + radio)) == 2


def test_replayed_signed_packet_is_rejected():
    # Given a signed packet the receiver has already accepted
    sender, receiver = signed_codec(), signed_codec()
    raw = sender.encode(c.heartbeat_onboard_controller())
    assert len(receiver.decode(raw)) == 1

    # When the same packet arrives again
    # Then it is rejected as a replay and counted
    assert receiver.decode(raw) == []
    assert receiver.stats["bad_signature"] == 1


def test_signing_clock_follows_wall_time_and_never_goes_back():
    # Given a signing codec
    codec = signed_codec()

    # When its clock is moved 10 s ahead, then back
    codec.advance_signing_clock(NOW_UNIX_S + 10)
    later = codec._mav.signing.timestamp
    codec.advance_signing_clock(NOW_UNIX_S)

    # Then its signing timestamp stays at the later time
    assert codec._mav.signing.timestamp == later == (NOW_UNIX_S + 10 - 1420070400) * 100_000


def test_signing_key_must_be_32_bytes():
    with pytest.raises(InvalidInput):
        c.Signing(b"short", NOW_UNIX_S)


# ---- setpoints --------------------------------------------------------------

OPTIONAL = ["v_north_m_s", "v_east_m_s", "v_down_m_s", "yaw_rad", "yaw_rate_rad_s"]
IGNORE_BIT = {"v_north_m_s": 8, "v_east_m_s": 16, "v_down_m_s": 32, "yaw_rad": 1024, "yaw_rate_rad_s": 2048}


@pytest.mark.parametrize("present", list(itertools.product([False, True], repeat=5)))
def test_setpoint_type_mask_ignores_exactly_the_none_fields_and_every_value_is_finite(present):
    # Given a setpoint with this pattern of optional fields set
    values = {name: (0.5 + k if on else None) for k, (name, on) in enumerate(zip(OPTIONAL, present))}
    sp = Setpoint(time_s=12.345, north_m=10.0, east_m=-5.0, down_m=-20.0, **values)

    # When it goes over the wire
    msg = wire(c.setpoint_to_message(sp, target_system=1, target_component=1))

    # Then position is used, acceleration ignored, never FORCE_SET, each unset field ignored, every value finite
    assert msg.coordinate_frame == dialect.MAV_FRAME_LOCAL_NED
    assert msg.type_mask & 0b111 == 0                  # position always used
    assert msg.type_mask & (64 | 128 | 256) == 448     # acceleration always ignored
    assert msg.type_mask & 512 == 0                    # never FORCE_SET
    for name, on in zip(OPTIONAL, present):
        assert bool(msg.type_mask & IGNORE_BIT[name]) is (not on), name
    fields = [msg.x, msg.y, msg.z, msg.vx, msg.vy, msg.vz, msg.afx, msg.afy, msg.afz, msg.yaw, msg.yaw_rate]
    assert all(math.isfinite(v) for v in fields)
    assert (msg.x, msg.y, msg.z) == (10.0, -5.0, -20.0)
    assert msg.time_boot_ms == 12345


@pytest.mark.parametrize("optional, mask", [({}, 3576), ({"yaw_rad": 1.0}, 2552),
                                            ({"v_north_m_s": 1, "v_east_m_s": 0, "v_down_m_s": 0}, 3520)])
def test_setpoint_masks_match_the_documented_values(optional, mask):
    assert c.setpoint_type_mask(Setpoint(0, 1, 2, -3, **optional)) == mask


def test_setpoint_with_nan_is_refused_at_the_boundary():
    with pytest.raises(InvalidInput):
        c.setpoint_to_message(Setpoint(0, math.nan, 0, -5), 1)


# ---- modes and commands ---------------------------------------------------

@pytest.mark.parametrize("main, sub, value", [
    (Px4MainMode.OFFBOARD, 0, 393216), (Px4MainMode.AUTO, Px4AutoSubMode.LOITER, 50593792),
    (Px4MainMode.AUTO, Px4AutoSubMode.LAND, 100925440), (Px4MainMode.AUTO, Px4AutoSubMode.TAKEOFF, 33816576),
    (Px4MainMode.AUTO, Px4AutoSubMode.RTL, 84148224), (Px4MainMode.POSCTL, 0, 196608)])
def test_px4_custom_mode_packs_main_in_bits_16_to_23_and_sub_in_24_to_31(main, sub, value):
    assert px4_custom_mode(main, sub) == value
    assert px4_modes(value) == (main, sub)


def test_px4_heartbeat_decodes_armed_flag_and_main_sub_mode():
    # Given a PX4 heartbeat, armed, in AUTO LOITER
    msg = dialect.MAVLink_heartbeat_message(2, 12, 128 | 1 | 16, px4_custom_mode(4, 3), 4, 3)

    # When it is translated
    hb = c.translate(wire(msg))

    # Then it says PX4, armed, and the main and sub mode
    assert hb.is_px4 and hb.armed
    assert (hb.px4_main_mode, hb.px4_sub_mode) == (Px4MainMode.AUTO, Px4AutoSubMode.LOITER)
    assert hb.copter_mode is None and (hb.system_id, hb.component_id) == (1, 191)


def test_ardupilot_heartbeat_decodes_copter_mode_and_disarmed():
    # When an ArduPilot heartbeat in GUIDED, disarmed, is translated
    hb = c.translate(wire(dialect.MAVLink_heartbeat_message(2, 3, 1 | 16, CopterMode.GUIDED, 3, 3)))

    # Then it says ArduPilot, disarmed, in GUIDED, with no PX4 mode
    assert hb.is_ardupilot and not hb.armed and hb.copter_mode == CopterMode.GUIDED
    assert hb.px4_main_mode is None


def test_do_set_mode_px4_offboard_is_command_176_with_1_6_0():
    msg = wire(c.do_set_mode_px4(1, 1, Px4MainMode.OFFBOARD))
    assert (msg.command, msg.param1, msg.param2, msg.param3) == (176, 1, 6, 0)
    assert (msg.target_system, msg.target_component) == (1, 1)


def test_do_set_mode_ardupilot_guided_is_command_176_with_1_4():
    msg = wire(c.do_set_mode_ardupilot(1, 1, CopterMode.GUIDED))
    assert (msg.command, msg.param1, msg.param2) == (176, 1, 4)


def test_arm_is_command_400_and_a_forced_disarm_carries_21196():
    assert (wire(c.arm(1)).param1, wire(c.arm(1)).param2) == (1, 0)
    assert (wire(c.disarm(1, force=True)).param1, wire(c.disarm(1, force=True)).param2) == (0, 21196)
    assert wire(c.arm(1)).command == 400


def test_set_message_interval_converts_rate_to_microseconds_and_zero_disables():
    msg = wire(c.set_message_interval(1, 1, dialect.MAVLINK_MSG_ID_LOCAL_POSITION_NED, 50))
    assert (msg.command, msg.param1, msg.param2) == (511, 32, 20000)
    assert wire(c.set_message_interval(1, 1, 32, 0)).param2 == -1
    with pytest.raises(InvalidInput):
        c.set_message_interval(1, 1, 32, -5)


def test_nav_takeoff_puts_altitude_in_param7():
    msg = wire(c.nav_takeoff(1, 1, 12.5))
    assert msg.command == 22 and msg.param7 == 12.5 and math.isnan(msg.param4)


def test_own_heartbeat_is_an_onboard_controller_not_an_autopilot():
    hb = c.translate(wire(c.heartbeat_onboard_controller()))
    assert hb.vehicle_type == 18 and hb.autopilot == 8 and not hb.is_autopilot


# ---- telemetry ----------------------------------------------------------------

def test_local_position_ned_becomes_local_position_in_seconds():
    pos = c.translate(wire(dialect.MAVLink_local_position_ned_message(12_500, 1, 2, -3, 0.5, -0.5, 0.25)))
    assert (pos.time_s, pos.north_m, pos.east_m, pos.down_m) == (12.5, 1, 2, -3)
    assert (pos.v_north_m_s, pos.v_east_m_s, pos.v_down_m_s) == (0.5, -0.5, 0.25)


def test_local_position_with_nan_is_rejected():
    msg = wire(dialect.MAVLink_local_position_ned_message(1, math.nan, 2, -3, 0, 0, 0))
    assert isinstance(c.translate(msg), Rejected)


def test_attitude_gives_yaw():
    att = c.translate(wire(dialect.MAVLink_attitude_message(1000, 0.1, 0.2, -1.5, 0, 0, 0.25)))
    assert att.yaw_rad == pytest.approx(-1.5) and att.yaw_rate_rad_s == 0.25 and att.time_s == 1.0


def test_extended_sys_state_gives_landed_state():
    state = c.translate(wire(dialect.MAVLink_extended_sys_state_message(0, 2)))
    assert state.landed_state is LandedState.IN_AIR


def test_gps_global_origin_gives_the_geo_origin():
    got = c.translate(wire(dialect.MAVLink_gps_global_origin_message(-23_333_000, 348_333_000, 1_500_250)))
    assert got.origin == GeoOrigin(pytest.approx(-2.3333), pytest.approx(34.8333), 1500.25)
    assert isinstance(c.translate(wire(dialect.MAVLink_gps_global_origin_message(0, 0, 0))), Rejected)


def test_home_position_gives_home_and_the_implied_ekf_origin():
    # Given the home position 100 m north, 50 m west and 2 m up of the EKF origin
    lat, lon, alt = ORIGIN.to_geodetic(100.0, -50.0, -2.0)
    msg = dialect.MAVLink_home_position_message(round(lat * 1e7), round(lon * 1e7), round(alt * 1000),
                                                100.0, -50.0, -2.0, [1, 0, 0, 0], 0, 0, 0)

    # When it is translated
    home = c.translate(wire(msg))

    # Then the EKF origin it implies is the origin, within 5 cm
    origin = home.ekf_origin()
    assert ORIGIN.to_ned(origin.lat_deg, origin.lon_deg, origin.alt_m) == pytest.approx((0, 0, 0), abs=0.05)


@pytest.mark.parametrize("lat_e7,lon_e7", [(900_000_001, 0), (-900_000_001, 10), (10, 1_800_000_001),
                                           (-2_000_000_000, -2_000_000_000)])
def test_origin_outside_the_globe_is_rejected_not_used_as_the_frame(lat_e7, lon_e7):
    # When a GPS_GLOBAL_ORIGIN off the globe arrives
    got = c.translate(wire(dialect.MAVLink_gps_global_origin_message(lat_e7, lon_e7, 0)))

    # Then it is rejected as out of range, naming the message
    assert isinstance(got, Rejected) and "out of range" in got.reason and "GPS_GLOBAL_ORIGIN" in got.reason

    # And a HOME_POSITION off the globe is rejected the same way
    home = dialect.MAVLink_home_position_message(lat_e7, lon_e7, 0, 0.0, 0.0, 0.0, [1, 0, 0, 0], 0, 0, 0)
    got = c.translate(wire(home))
    assert isinstance(got, Rejected) and "out of range" in got.reason and "HOME_POSITION" in got.reason


def test_origin_on_the_poles_and_the_antimeridian_is_accepted():
    # When an origin on the south pole and the antimeridian arrives
    got = c.translate(wire(dialect.MAVLink_gps_global_origin_message(-900_000_000, 1_800_000_000, 0)))

    # Then it is accepted
    assert got.origin.lat_deg == pytest.approx(-90.0) and got.origin.lon_deg == pytest.approx(180.0)

    # And so is a home on the north pole
    home = dialect.MAVLink_home_position_message(900_000_000, -1_800_000_000, 0, 0.0, 0.0, 0.0,
                                                 [1, 0, 0, 0], 0, 0, 0)
    assert not isinstance(c.translate(wire(home)), Rejected)


def test_command_ack_and_statustext_translate():
    ack = c.translate(wire(dialect.MAVLink_command_ack_message(176, 1, 0, 0, 255, 190)))
    assert (ack.command, ack.result, ack.target_system, ack.target_component) == (176, 1, 255, 190)
    text = c.translate(wire(c.statustext("Wildlife: holding, elephant ahead", 4)))
    assert (text.severity, text.text) == (4, "Wildlife: holding, elephant ahead")


def test_messages_the_core_does_not_use_translate_to_none():
    assert c.translate(wire(dialect.MAVLink_vfr_hud_message(1, 2, 3, 4, 5, 6))) is None
